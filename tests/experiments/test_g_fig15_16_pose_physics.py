"""G-fig15-16-pose-physics: the obstacle run in full pose through protocol version 2."""

from __future__ import annotations

import numpy as np
import pytest

from comotion.experiments import get_experiment, run_experiment


@pytest.mark.slow
@pytest.mark.quick_experiment("G-fig15-16-pose-physics")
def test_full_pose_run_through_the_udp_loop(quick_record) -> None:
    record = quick_record("G-fig15-16-pose-physics")
    measured = record.metrics["measured"]
    assert measured["through_udp_loop"] is True
    assert measured["server_stats"]["resets"] == 2  # one per epoch, in protocol version 2
    assert measured["peak_abs_stick_yaw_per_epoch_deg"][-1] >= 2.0
    # the welded stick turns the follower's tool with it
    np.testing.assert_allclose(measured["peak_abs_follower_tool_yaw_change_per_epoch_deg"],
                               measured["peak_abs_stick_yaw_per_epoch_deg"], atol=0.1)
    # the stick's weight twists the wrists oppositely about x: F_d holds that at rest
    assert measured["desired_torque_difference_Nm"][0] > 0.1
    assert abs(measured["desired_torque_difference_Nm"][2]) < 0.01
    checks = {c["name"]: c for c in record.metrics["checks"]}
    wobble = checks["follower wobble, last / first epoch"]
    assert wobble["holds"] or "Not met: follower wobble" in record.metrics["notes"]


@pytest.mark.slow
def test_without_rotational_coupling_it_is_the_position_only_experiment() -> None:
    overrides = {"epochs": 1, "duration": 4.0}
    pose = run_experiment(get_experiment("G-fig15-16-pose-physics"), quick=True, network=False,
                          overrides={**overrides, "c_rotation": 0.0}).metrics["measured"]
    position = run_experiment(get_experiment("G-fig15-16-physics"), quick=True, network=False,
                              overrides=overrides).metrics["measured"]
    for key in ("peak_abs_stick_yaw_per_epoch_deg", "follower_wobble_per_epoch_m",
                "rms_coupling_force_per_epoch_N", "follower_clearance_per_epoch_m",
                "max_abs_torque_z_per_epoch_Nm"):
        np.testing.assert_allclose(pose[key], position[key], rtol=1e-6, err_msg=key)
