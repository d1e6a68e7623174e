"""X-bar's quick form: the episodes, the ablations beside them, the checks of the targets."""

from __future__ import annotations

import math

import pytest

from comotion.experiments import get_experiment

pytestmark = pytest.mark.quick_experiment("X-bar")


@pytest.fixture(scope="module")
def record(quick_record):
    return quick_record("X-bar")


def test_quick_form_reports_every_episode_and_ablation(record):
    result = record.result
    assert result is not None
    measured = result.measured
    n = get_experiment("X-bar").quick.episodes
    for key in ("success", "plan", "depth_mm", "internal_rms_N", "insertion_peak_N"):
        assert len(measured[key]) == n, key
    assert set(measured["ablations"]) == {"no_ilc_learning", "no_coupling", "misaligned_guided",
                                          "misaligned_no_force_guidance", "bumped_fixture"}
    assert all(math.isfinite(v) for v in measured["internal_rms_N"])
    assert "learning" in result.figures


def test_the_ablations_measure_what_they_take_away(record):
    measured = record.result.measured
    ablations = measured["ablations"]
    # same seed: the first carry is the same until learning (or coupling) changes it
    assert ablations["no_ilc_learning"]["internal_rms_N"][0] == pytest.approx(
        measured["internal_rms_N"][0], rel=0.02)
    assert ablations["no_coupling"]["internal_rms_N"][0] > 3 * measured["internal_rms_N"][0]
    unguided = ablations["misaligned_no_force_guidance"]["mean_insertion_peak_N"]
    assert ablations["misaligned_guided"]["mean_insertion_peak_N"] < unguided
    assert ablations["bumped_fixture"]["first_insertion_failure"] == ["jammed"]


def test_the_checks_are_the_stated_targets(record):
    checks = {c.name: c for c in record.result.checks}
    assert len(checks) == 8
    assert checks["success rate"].reported == ">= 90%"
    ratio = checks["RMS internal force through the bar, last 3 episodes / first"]
    assert ratio.reported == "<= 0.3" and ratio.holds == (
        record.result.measured["internal_ratio_last3_over_first"] <= 0.3)
