"""Every experiment's quick form measures what was recorded in data/measured_quick.json.

The file records, beside the measured values and each check's verdict, the environment they
were measured in: the versions of Python and of the libraries whose releases move floats
(:data:`comotion.RESULT_DEPENDENCIES`) and the processor that Numba compiles for and NumPy
dispatches its SIMD kernels by. In that environment values are compared to rounding (relative
1e-9, absolute 1e-12: a refactoring guard, since a refactoring must not change a measured
value beyond the order in which it adds floats). In any other environment:

- every check must keep its recorded verdict, so physics that goes wrong still fails;
- a float may move in its last digits, and an experiment's iterations can grow that by a few
  orders, so floats are compared to :data:`DRIFT_REL` and integers exactly, except in the
  experiments of :data:`ROUNDING_SENSITIVE`, whose measured spread under rounding-level
  perturbations sets their tolerance;
- under another MuJoCo release, the experiments simulated with MuJoCo (:func:`simulated`) are
  held to their checks and to the shape of their values (keys, types, lengths) only: MuJoCo's
  releases change its contact solver, and between 3.3.7 and 4.2.0 peak contact torques of
  G-fig15-16-physics move by 24 % while every check keeps its verdict; what those experiments
  claim is what their checks test, with the papers' tolerances.

The test output says which comparison ran. robosuite's experiments (``RS-``) are recorded in
``.venv-robosuite``, in ``measured_quick_robosuite.json`` (``make test`` runs this file there too).

Regenerate the data file with ``tests/experiments/data/update_measured_quick.py`` only when a
change is intended, or in a new environment (the locked one of ``locks/``).
"""

from __future__ import annotations

import json
import math
from typing import Any

import pytest
from measured_environment import data_file, environment, environment_differences, recorded_here

DATA = json.loads(data_file().read_text())
RECORDED: dict[str, Any] = DATA["experiments"]
RECORDED_VERDICTS: dict[str, list[list[Any]]] = DATA["verdicts"]
RECORDED_ENVIRONMENT: dict[str, str] = DATA["environment"]
# Datagram counts of the real UDP loop (duplicates, resets, and which counters appear at all)
# depend on the machine's load; only their presence is compared.
LOAD_DEPENDENT = {"server_stats"}
EXACT = (1e-9, 1e-12)
# A dependency that moves a float in its 7th digit must not fail the test; a changed gain,
# sign or term moves the measured values by far more than this.
DRIFT_REL, DRIFT_ABS = 1e-5, 1e-9
# Relative tolerance for experiments whose results amplify rounding, from their measured
# spread: G-fig8-9-physics's ILC learns through 500 acceleration clamps of the safety filter,
# and a change of its coupling gain c by one part in 1e13 moves its force reduction between
# 6.65 and 6.92 (the clamp count 498 to 527, the RMS force of epoch 2 1.32 to 1.43 N).
ROUNDING_SENSITIVE = {"G-fig8-9-physics": 0.15}


def simulated(experiment_id: str) -> bool:
    """Whether the experiment's values come out of a MuJoCo simulation."""
    return (experiment_id.endswith("-physics") or experiment_id.startswith("RS-")
            or experiment_id in ("X-kitchen", "X-bar"))


def shape(value: Any) -> Any:
    """``value`` with every number replaced by its type: what is compared across MuJoCo
    releases for a simulated experiment."""
    if isinstance(value, dict):
        return {key: shape(item) for key, item in value.items()}
    if isinstance(value, list):
        return [shape(item) for item in value]
    number = isinstance(value, int | float) and not isinstance(value, bool)
    return type(value).__name__ if number else value


def deterministic(measured: dict[str, Any]) -> dict[str, Any]:
    """``measured`` with the load-dependent values reduced to "present"."""
    return {key: "present" if key in LOAD_DEPENDENT else value
            for key, value in measured.items()}


def differences(measured: Any, recorded: Any, where: str = "measured", *,
                rel: float = EXACT[0], abs_: float = EXACT[1],
                int_rel: float = 0.0) -> list[str]:
    """Where ``measured`` differs from ``recorded``: floats beyond ``rel``/``abs_``, integers
    beyond ``int_rel`` (relative), anything else when not equal and of the same type."""
    tolerances = {"rel": rel, "abs_": abs_, "int_rel": int_rel}
    if isinstance(recorded, dict) and isinstance(measured, dict):
        if set(measured) != set(recorded):
            return [f"{where}: keys {sorted(set(measured) ^ set(recorded))} differ"]
        return [d for key in recorded
                for d in differences(measured[key], recorded[key], f"{where}[{key!r}]",
                                     **tolerances)]
    if isinstance(recorded, list) and isinstance(measured, list):
        if len(measured) != len(recorded):
            return [f"{where}: length {len(measured)} != {len(recorded)}"]
        return [d for i, (m, r) in enumerate(zip(measured, recorded, strict=True))
                for d in differences(m, r, f"{where}[{i}]", **tolerances)]
    if isinstance(recorded, float) and type(measured) in (float, int):
        if math.isclose(measured, recorded, rel_tol=rel, abs_tol=abs_) or (
                math.isnan(recorded) and math.isnan(measured)):
            return []
    elif type(recorded) is int and type(measured) is int:
        if abs(measured - recorded) <= int_rel * abs(recorded):
            return []
    elif type(measured) is type(recorded) and measured == recorded:
        return []
    return [f"{where}: {measured!r} != recorded {recorded!r}"]


def tolerances(experiment_id: str, exact: bool) -> dict[str, float]:
    """The comparison's tolerances for ``experiment_id``, exact or across environments."""
    if exact:
        return {"rel": EXACT[0], "abs_": EXACT[1]}
    sensitive = ROUNDING_SENSITIVE.get(experiment_id)
    if sensitive is not None:
        return {"rel": sensitive, "abs_": DRIFT_ABS, "int_rel": sensitive}
    return {"rel": DRIFT_REL, "abs_": DRIFT_ABS}


def verdicts(metrics: dict[str, Any]) -> list[list[Any]]:
    """Each check's name and whether it holds, in order."""
    return [[check["name"], bool(check["holds"])] for check in metrics["checks"]]


def test_differences_finds_changes_and_tolerates_rounding() -> None:
    assert differences({"a": [1.0, 2, "x"]}, {"a": [1.0 + 1e-12, 2, "x"]}) == []
    assert differences({"a": [1.0, 2]}, {"a": [1.001, 2]}) == [
        "measured['a'][0]: 1.0 != recorded 1.001"]
    assert differences({"a": True}, {"a": 1}) == ["measured['a']: True != recorded 1"]
    assert differences({"a": 1}, {"b": 1}) == ["measured: keys ['a', 'b'] differ"]
    assert differences([1, 2], [1]) == ["measured: length 2 != 1"]
    assert differences(float("nan"), float("nan")) == []


def test_drift_tolerance_passes_last_digits_and_fails_physics() -> None:
    drift = tolerances("K-dmp", exact=False)
    assert differences(0.1234567, 0.1234568, **drift) == []          # the 7th digit moved
    assert differences(0.1234567, 0.1234567 * 1.01, **drift) != []    # a 1 % change
    assert differences(498, 497, **drift) == ["measured: 498 != recorded 497"]
    sensitive = tolerances("G-fig8-9-physics", exact=False)
    assert differences([6.65, 527], [6.92, 498], **sensitive) == []
    assert differences([3.2, 498], [6.92, 498], **sensitive) != []    # half the reduction
    assert tolerances("G-fig8-9-physics", exact=True) == {"rel": 1e-9, "abs_": 1e-12}


def test_across_mujoco_releases_a_simulated_experiment_keeps_its_shape() -> None:
    assert simulated("G-fig8-9-physics") and simulated("X-kitchen")
    assert not simulated("G-fig7")
    recorded = {"force": [0.15, 0.2], "count": 3, "loop": True}
    assert differences(shape({"force": [0.19, 0.1], "count": 4, "loop": True}),
                       shape(recorded)) == []
    assert differences(shape({"force": [0.19], "count": 4, "loop": True}),
                       shape(recorded)) == ["measured['force']: length 1 != 2"]
    assert differences(shape({"force": [0.19, 0.1], "count": 4, "loop": False}),
                       shape(recorded)) == ["measured['loop']: False != recorded True"]


def test_the_recorded_environment_names_every_result_dependency() -> None:
    assert set(RECORDED_ENVIRONMENT) == set(environment())


def _long(experiment_id: str) -> bool:
    """Whether the quick run takes long (a simulation, or K-stats' many trials): marked
    ``slow``, such runs start first under ``make test``."""
    return simulated(experiment_id) or experiment_id == "K-stats"


@pytest.mark.parametrize("experiment_id", [
    pytest.param(i, marks=pytest.mark.slow) if _long(i) else i for i in sorted(RECORDED)])
def test_quick_measured_values_are_unchanged(experiment_id: str, quick_record,
                                             record_property) -> None:
    record = quick_record(experiment_id)
    assert not record.failed, record.metrics.get("error")
    changed = environment_differences(RECORDED_ENVIRONMENT)
    exact = not changed
    record_property("comparison", "exact" if exact else f"within tolerances ({changed})")
    measured = deterministic(record.metrics["measured"])
    recorded = deterministic(RECORDED[experiment_id])
    # robosuite's episodes amplify rounding through contact and 20 learning episodes: in
    # another environment (a processor too) they keep their checks and shape only
    if (experiment_id.startswith("RS-") and changed) or (simulated(experiment_id) and (
            environment_differences({"mujoco": RECORDED_ENVIRONMENT["mujoco"]}))):
        measured, recorded = shape(measured), shape(recorded)
    found = differences(measured, recorded, **tolerances(experiment_id, exact))
    if changed and found:
        found.insert(0, f"compared within tolerances, since the environment differs from "
                        f"the recorded one: {changed}")
    assert found == []
    assert verdicts(record.metrics) == RECORDED_VERDICTS[experiment_id]


def test_every_experiment_has_recorded_values() -> None:
    from comotion.experiments import list_experiments

    ids = sorted(e.id for e in list_experiments() if recorded_here(e.id))
    assert ids == sorted(RECORDED) == sorted(RECORDED_VERDICTS)
