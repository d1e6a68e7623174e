"""Third-party arms from two model collections (pybullet_data, airo-models) with no tuning:
each loads without a seed, holds home, lifts a held bar 8 cm and learns a cooperative skill
through the UDP robot loop."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from comotion.coupling import (
    CooperativeDMP,
    CouplingILC,
    LearnedCouplingTerm,
    MeasuredForce,
)
from comotion.dmp import DMP
from comotion.robot import run_skill
from comotion.sim.mujoco import MujocoPlant

ARMS = ["iiwa", "panda", "ur5e", "ur3e"]  # pybullet_data: KUKA iiwa, Franka Panda (7 DOF);
BAR_WEIGHT_N = 0.3 * 9.81                 # airo-models: UR5e, UR3e (6 DOF)
LIFT_M = 0.08
TOLERANCE_M = 3e-3
SKILL_S = 2.0  # the quick variant of the cooperative skill
EPOCHS = 3


def lift(plant: MujocoPlant, height: float = LIFT_M) -> dict[str, float]:
    """Lift the held bar ``height`` m in 1 s, hold 0.5 s; tracking, bar rise and wrist load."""
    home = np.array(plant.scene.home)
    first = plant.reset(home)
    bar0 = first.extra["object_position"].copy()
    errors = []
    for k in range(300):
        target = home + [0.0, 0.0, height * min(1.0, (k + 1) / 200)]
        measurement = plant.step(target)
        errors.append(np.linalg.norm(measurement.position - target, axis=1))
    return {"tracking_rms_m": float(np.sqrt(np.mean(np.square(errors)))),
            "final_error_m": float(np.max(errors[-1])),
            "bar_rise_m": float(measurement.extra["object_position"][2] - bar0[2]),
            "wrist_fz_N": float(np.mean(measurement.force[:, 2])),
            "joint_speed": float(np.max(np.abs(measurement.extra["joint_velocity"])))}


def cooperative_skill(plant: MujocoPlant, duration: float = SKILL_S) -> CouplingILC:
    """Both arms raise the bar 4 cm while the left one sways 3 cm along it (one sine period):
    the bar is rigid, so the sway pulls on it; the ILC learns to cut that axial force (the G6
    set-up of G-fig8-9-physics in 2 s instead of 10 s: c and c2 are scaled down with tau, as
    they act on dy/dt = (z + C) / tau)."""
    dt = plant.dt
    T = np.arange(int(round(duration / dt)) + 1) * dt
    home = np.array(plant.scene.home)
    rise = 0.04 * T / duration
    sway = 0.03 * np.sin(2.0 * np.pi * T / duration)
    paths = [home[0] + np.c_[np.zeros_like(T), sway, rise],
             home[1] + np.c_[np.zeros_like(T), np.zeros_like(T), rise]]
    dmps = [DMP(3, duration, dt, 20).imitate(T, Y, allow_final_velocity=True) for Y in paths]
    learned = LearnedCouplingTerm(3, 20, duration, dmps[0].alpha_x)
    coupled = CooperativeDMP(dmps, MeasuredForce(2, 3), c=0.05 * duration / 10.0,
                             c2=0.3 * duration / 10.0, learned=learned,
                             leader_follower=(1.0, 1.0))
    return CouplingILC(coupled, q=0.99, l=1.0)


def axial_force_rms(run: object) -> list[float]:
    """RMS of the left wrist's force along the bar (y), N, per epoch."""
    return [float(np.sqrt(np.mean(r.force[:, 0, 1] ** 2))) for r in run.records]  # type: ignore[attr-defined]


@pytest.mark.slow
@pytest.mark.parametrize("arm", ARMS)
def test_a_third_party_arm_pair_carries_and_learns_with_no_tuning(
        third_party_scene: Callable[..., Path], arm: str) -> None:
    scene = third_party_scene(arm)
    plant = MujocoPlant(scene)
    assert all(a.ik_seed is None and a.gains == type(a.gains)() for a in plant.scene.arms)
    home = np.array(plant.scene.home)
    held = plant.reset(home)
    for _ in range(40):
        held = plant.step(home)
    sag = np.abs(held.position - home)
    assert np.max(sag) < TOLERANCE_M  # holds home (the bar's half weight: < 1 mm of sag)
    lifted = lift(plant)
    assert lifted["final_error_m"] < TOLERANCE_M and lifted["joint_speed"] < 0.05
    assert lifted["bar_rise_m"] == pytest.approx(LIFT_M, abs=TOLERANCE_M)
    assert lifted["wrist_fz_N"] == pytest.approx(-BAR_WEIGHT_N / 2, rel=0.1)
    run = run_skill(cooperative_skill(plant), scene, epochs=EPOCHS)
    assert run.server_stats["accepted"] == EPOCHS * int(round(SKILL_S / plant.dt))
    axial = axial_force_rms(run)
    assert axial[0] > 1.0  # the sway pulls on the rigid bar ...
    assert axial[-1] < 0.5 * axial[0]  # ... and the learned coupling cuts that force
