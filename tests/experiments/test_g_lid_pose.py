"""G-lid-pose: full-pose coupling turns the lid to the box's yaw; position-only coupling cannot."""

from __future__ import annotations

import numpy as np
import pytest
from pytransform3d import rotations as pr

from comotion.experiments import get_experiment, run_experiment
from comotion.experiments.g_lid_pose import yaw_deg


@pytest.mark.parametrize("angle", [-170.0, -8.0, 0.0, 8.0, 90.0])
def test_yaw_of_rotations_about_z(angle) -> None:
    q = pr.quaternion_from_compact_axis_angle([0.0, 0.0, np.radians(angle)])
    assert yaw_deg(q) == pytest.approx(angle, abs=1e-9)


@pytest.mark.quick_experiment("G-lid-pose")
def test_the_follower_learns_to_turn_the_lid_and_the_torque_vanishes(quick_record) -> None:
    record = quick_record("G-lid-pose")
    measured = record.metrics["measured"]
    errors = measured["follower_final_yaw_error_per_epoch_deg"]
    torque = measured["rms_torque_z_per_epoch_Nm"]
    assert errors[-1] < 0.5 < errors[0]
    assert torque[-1] < torque[0] / 5.0
    # without rotational coupling the follower keeps the demonstrated yaw: 8 deg off the box
    assert measured["position_only_follower_final_yaw_error_last_epoch_deg"] == pytest.approx(
        8.0, abs=1e-9)
    assert measured["max_quaternion_norm_deviation"] < 1e-12
    assert record.metrics["holds"] is True


def test_too_few_epochs_is_reported_as_not_met() -> None:
    record = run_experiment(get_experiment("G-lid-pose"), quick=True,
                            overrides={"epochs": 2})
    assert record.metrics["holds"] is False
    assert "Not met: last epoch: follower's final yaw error" in record.metrics["notes"]
