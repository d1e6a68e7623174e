"""X-kitchen's quick form: episodes, ablations beside them, honest checks."""

from __future__ import annotations

import math

import pytest

from comotion.experiments import get_experiment

pytestmark = pytest.mark.quick_experiment("X-kitchen")


@pytest.fixture(scope="module")
def record(quick_record):
    return quick_record("X-kitchen")


def test_quick_form_reports_every_episode_and_ablation(record):
    result = record.result
    assert result is not None
    measured = result.measured
    n = get_experiment("X-kitchen").quick.episodes
    for key in ("success", "plan", "replans", "head_movements", "grasp_errors_mm",
                "wrench_rms_N", "wrench_peak_N"):
        assert len(measured[key]) == n, key
    assert set(measured["ablations"]) == {"gaze_entropy", "no_coupling_learning",
                                          "uniform_common_sense"}
    assert measured["person_moved"][1]  # episode 2: the person always moves the milk
    assert all(math.isfinite(v) for v in measured["wrench_rms_N"])
    assert "learning" in result.figures


def test_the_person_moving_the_milk_is_noticed_and_recovered(record):
    measured = record.result.measured
    assert measured["replans"][1] >= 1 and measured["success"][1]
    check = next(c for c in record.result.checks if "moved" in c.name)
    assert check.holds


def test_coupling_learning_beats_its_ablation(record):
    measured = record.result.measured
    without = measured["ablations"]["no_coupling_learning"]
    # the same seed: the first episodes are the same carry, learning then lowers the force
    assert without["wrench_rms_N"][0] == pytest.approx(measured["wrench_rms_N"][0], rel=0.05)
    assert measured["wrench_rms_N"][-1] < 0.6 * measured["wrench_rms_N"][0]
    assert without["wrench_rms_N"][-1] > 0.8 * without["wrench_rms_N"][0]


def test_checks_compare_the_targets_and_say_why_when_missed(record):
    result = record.result
    names = {c.name: c for c in result.checks}
    ratio = names["RMS interaction force, last 3 episodes / first"]
    assert ratio.holds == (result.measured["force_ratio_last3_over_first"] <= 0.2)
    if not ratio.holds:
        assert "Force target missed" in result.notes
    rate = names["success rate"]
    assert rate.holds == (result.measured["success_rate"] >= 0.9)


def test_without_common_sense_every_episode_is_refused_as_ambiguous(record):
    uniform = record.result.measured["ablations"]["uniform_common_sense"]
    assert uniform["grounding_ambiguous"] == ["fridge", "table"]
    assert set(uniform["status"]) == {"ambiguous"} and uniform["success_rate"] == 0.0
    assert all(e == [] for e in uniform["grasp_errors_mm"])  # nothing was commanded
    n = len(uniform["status"])
    assert (f"{n} of {n} episodes refused with status ambiguous, success 0%"
            in record.result.notes)


def test_a_gaze_ablation_that_does_not_hurt_says_the_measured_reason(record):
    measured = record.result.measured
    entropy = measured["ablations"]["gaze_entropy"]
    for summary in (measured, entropy):
        assert 0.0 <= summary["acuity_silenced_hands"] <= 1.0
        assert 0.0 <= summary["acuity_silenced_handles"] <= 1.0
        assert all(len(e) % 2 == 0 for e in summary["handle_errors_mm"])  # two per approach
    hurts = (entropy["mean_head_movements"] > measured["mean_head_movements"]
             or entropy["tray_approach_success"] < measured["tray_approach_success"])
    notes = record.result.notes
    # measured beside the main run whether it hurts or not
    assert (f"the acuity silenced the hands during {measured['acuity_silenced_hands']:.0%}"
            f" and the handles during {measured['acuity_silenced_handles']:.0%}") in notes
    assert ("Ablation gaze_entropy does not hurt here" in notes) == (not hurts)
    assert ("Measured reason: the hands" in notes) == (not hurts)
    assert "why was not investigated" not in notes
