"""The G-fig reproductions (quick form) hold, also under changed trajectory/coupling params;
G-fig17-18's forces do not match, and it says so."""

import numpy as np
import pytest

from comotion.dmp import minimum_jerk
from comotion.experiments import run_experiment

IDS = ["G-fig1", "G-fig2", "G-fig5", "G-fig7", "G-fig12-13", "G-fig14", "G-fig15-16"]


@pytest.mark.parametrize("experiment_id", IDS)
def test_quick_reproduction_holds(experiment_id, quick_record):
    record = quick_record(experiment_id)
    failed = [c["name"] for c in record.metrics["checks"] if not c["holds"]]
    assert record.holds, failed


@pytest.mark.parametrize(("experiment_id", "overrides"), [
    ("G-fig7", {"k": "30.0", "amplitude": "0.15"}),
    ("G-fig7", {"z_rate_right": "0.10", "distance": "0.6"}),
    ("G-fig12-13", {"distance": "0.5", "drift_rate": "0.008"}),
    ("G-fig5", {"desired_force": "10.0", "surface": "0.7"}),
    ("G-fig1", {"limit": "1.0", "gamma": "1e4"}),
])
def test_reproduction_holds_for_other_settings(experiment_id, overrides):
    record = run_experiment(experiment_id, quick=True, overrides=overrides)
    failed = [c["name"] for c in record.metrics["checks"] if not c["holds"]]
    assert record.holds, failed


def test_acceleration_gain_check_fails_when_alpha_z_is_not_36():
    record = run_experiment("G-fig2", quick=True, overrides={"alpha_z": "48.0"})
    ratio = record.metrics["measured"]["acceleration_gain_ratio_for_equal_steady_state"]
    assert ratio == pytest.approx(48.0, rel=0.02)
    assert not record.holds


@pytest.mark.parametrize("overrides", [{}, {"surface": "1.1", "duration": "5.0"}])
def test_g_fig17_18_paths_match_after_time_scaling_but_the_small_learned_forces_do_not(
        overrides):
    record = run_experiment("G-fig17-18", quick=True, overrides=overrides)
    checks = {c["name"]: c for c in record.metrics["checks"]}
    assert checks["learned F_c: path mismatch / path range"]["holds"]
    assert checks["without the c2 scaling the learned forces match worse"]["holds"]
    force = checks["learned F_c: force mismatch / learned force range"]
    assert not force["holds"] and force["measured"] > 0.1
    measured = record.metrics["measured"]
    # learning with F_d = 0 leaves a force a hundredth of the unlearned contact force
    assert measured["learned_force_range_N"] < 0.05 * measured["feedback_only_force_range_N"]
    assert measured["learned_force_mismatch_over_contact_force_range"] < 0.01
    # without the c2 scaling the path no longer matches
    assert measured["learned_path_mismatch_without_c2_scaling_over_range"] > 0.01
    assert not record.holds
    assert "The forces do not match" in record.metrics["notes"]


def test_minimum_jerk_runs_from_start_to_goal_and_holds_it():
    T = np.linspace(1.0, 3.0, 201)
    y = minimum_jerk(T, 1.3, 0.9, duration=1.0)
    assert y.shape == (201,)
    assert y[0] == 1.3 and y[100] == pytest.approx(0.9) and np.all(y[100:] == pytest.approx(0.9))
    assert np.all(np.diff(y) <= 0.0)
    assert y[50] == pytest.approx(1.1)  # half-way in time, half-way in space (symmetric)
    np.testing.assert_allclose(minimum_jerk(T, 0.0, 1.0), minimum_jerk(T, 0.0, 1.0, 2.0))
