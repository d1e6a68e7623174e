"""Experiment parameters with physical bounds, and criteria that do not scale with the input.

``comotion reproduce K-dmp --quick --set start_cm=1e308`` said "reproduces": the goal
tolerance was 1 % of |g - s|, so an error of 7.3e292 cm held against ``<= 1e+306``; and
``smoothing_window=-5`` was accepted. Every numeric parameter of every experiment now has a
lower and an upper bound and a unit, refused at ``--set`` with exit 2.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from comotion.cli import main
from comotion.experiments import get_experiment, list_experiments


def _ids() -> list[str]:
    return [e if isinstance(e, str) else e.id for e in list_experiments()]


def _numeric_fields(params: object) -> list[dataclasses.Field]:
    def numeric(value: object) -> bool:
        if isinstance(value, bool):
            return False
        if isinstance(value, (int, float)):
            return True
        return isinstance(value, (list, tuple)) and any(numeric(v) for v in value)
    return [f for f in dataclasses.fields(params) if numeric(getattr(params, f.name))]


def test_there_are_37_experiments() -> None:
    assert len(_ids()) == 37


@pytest.mark.parametrize("experiment_id", _ids())
def test_every_numeric_parameter_has_two_bounds_and_a_unit(experiment_id: str) -> None:
    params = get_experiment(experiment_id).params
    loose = []
    for f in _numeric_fields(params):
        bounds = f.metadata.get("bounds")
        if (bounds is None or (bounds.ge is None and bounds.gt is None)
                or (bounds.le is None and bounds.lt is None) or not bounds.unit):
            loose.append(f.name)
    assert loose == []


@pytest.mark.parametrize("experiment_id", _ids())
def test_defaults_and_quick_values_lie_within_their_bounds(experiment_id: str) -> None:
    experiment = get_experiment(experiment_id)
    assert experiment.resolve_params(quick=True) is not None  # checks the bounds
    assert experiment.resolve_params(quick=False) == experiment.params


@pytest.mark.parametrize(("args", "message"), [
    (["K-dmp", "--set", "start_cm=1e308"],
     "parameter start_cm of K-dmp must be >= -1000 and <= 1000 cm, got 1e+308"),
    (["DMP-imitation", "--set", "smoothing_window=-5"],
     "parameter smoothing_window of DMP-imitation must be >= 1 and <= 1001 samples, got -5"),
    (["G-fig5", "--set", "desired_force=1e6"],
     "parameter desired_force of G-fig5 must be > 0 and <= 100 N, got 1000000.0"),
    (["G-lid-pose", "--set", "fit_tolerance_deg=1e9"],
     "parameter fit_tolerance_deg of G-lid-pose must be > 0 and <= 5 deg, got 1000000000.0"),
])
def test_set_outside_the_bounds_exits_2_naming_param_bounds_and_unit(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str],
        message: str) -> None:
    assert main(["reproduce", *args, "--quick", "--out", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert captured.err == f"comotion: error: {message}\n"
    assert not (tmp_path / args[0]).exists()  # nothing ran


def test_the_goal_criterion_of_k_dmp_does_not_grow_with_the_input(tmp_path: Path) -> None:
    assert main(["reproduce", "K-dmp", "--quick", "--set", "start_cm=-1000", "--out",
                 str(tmp_path)]) == 0
    checks = json.loads((tmp_path / "K-dmp" / "metrics.json").read_text())["checks"]
    assert checks[0]["criterion"] == "measured <= 0.1"  # 1 mm, whatever |g - s| is
