"""Shared quick runs: each experiment's quick form runs at most once per test process."""

from __future__ import annotations

import functools

import pytest

from comotion.experiments import RunRecord, run_experiment


@functools.cache
def _quick_record(experiment_id: str) -> RunRecord:
    return run_experiment(experiment_id, quick=True)


# Quick runs that share one worker: X-bar's and X-kitchen's both compile the MuJoCo arms'
# control and the coupling step cold (about 25 s of their 57 s CPU each): on two workers at
# once they compiled them twice; on one, the other worker runs other tests meanwhile.
SHARED_WORKER = {"X-bar": "X-kitchen"}


def quick_group(experiment_id: str) -> str:
    """The xdist group of ``experiment_id``'s quick record."""
    return f"quick-{SHARED_WORKER.get(experiment_id, experiment_id)}"


def pytest_collection_modifyitems(items) -> None:
    """Every test of one experiment's quick record goes to one xdist worker (``make test``
    runs ``--dist loadgroup``), so the record is made once, not once per worker: the
    experiment is the ``experiment_id`` parameter or the ``quick_experiment`` mark (those of
    :data:`SHARED_WORKER` with another experiment's)."""
    for item in items:
        if "quick_record" not in item.fixturenames:
            continue
        ids = {mark.args[0] for mark in item.iter_markers("quick_experiment")}
        callspec = getattr(item, "callspec", None)
        if callspec is not None and "experiment_id" in callspec.params:
            ids.add(callspec.params["experiment_id"])
        for experiment_id in ids:
            item.add_marker(pytest.mark.xdist_group(quick_group(experiment_id)))


@pytest.fixture(autouse=True)
def _close_figures():
    """Close the figures a test made by calling ``experiment.run`` directly (not via the runner)."""
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture(scope="session")
def quick_record():
    """``quick_record(id)``: the record of the default quick run of ``id`` (run once, reused)."""
    return _quick_record
