"""Inverse kinematics: comotion's multi-start ``solve_ik`` beside ``mink``.

mink (PyPI ``mink``) is MuJoCo-based differential IK: each iteration solves a small QP (here
with the ``daqp`` solver) for a joint step that reduces the task error within the joint limits
(``ConfigurationLimit``). Both solvers run on the same targets to the same stopping rule (norm of
the 6-D pose error, position in m and rotation vector in rad, below 1e-5, at most 300 iterations
per start):

- LWR "near": targets of random joint angles (within 80 % of the limits), seeded 0.2 rad
  (normal, per joint) away from them, the differential-IK use (a joint-space command close to
  the current posture);
- LWR "far": the same targets seeded at the zero posture;
- third-party arms (pybullet_data's KUKA iiwa and Franka Panda, airo-models' UR5e), "no seed":
  targets of random joint angles within the full limits (reachable by construction); ours
  without a seed (multi-start: keyframes, zero posture, seeded random postures), mink from the
  zero posture (one start: it is a local solver).

Rows: median wall time per solve, ours beside mink's; the notes give the success rate, median
iterations and median final pose error of each.
"""

from __future__ import annotations

import shutil
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import airo_models
import mink
import mujoco
import numpy as np
import pybullet_data

from _timing import row
from comotion.sim.mujoco import MujocoPlant, ik_solution

_PYBULLET = Path(pybullet_data.getDataPath())
THIRD_PARTY = {
    "iiwa": (_PYBULLET / "kuka_iiwa" / "model.urdf", "lbr_iiwa_link_7"),
    "panda": (_PYBULLET / "franka_panda" / "panda.urdf", "panda_grasptarget"),
    "ur5e": (Path(airo_models.__file__).parent / "arms" / "ur5e" / "ur5e.urdf", "tool0"),
}

TOLERANCE = 1e-5
MAX_ITERATIONS = 300


def _pose_error(data: mujoco.MjData, site: int, target: np.ndarray,
                rotation: np.ndarray) -> float:
    position = target - data.site_xpos[site]
    error = np.empty(4)
    current = np.empty(4)
    mujoco.mju_mat2Quat(current, data.site_xmat[site])
    wanted = np.empty(4)
    mujoco.mju_mat2Quat(wanted, rotation.ravel())
    inverse = np.empty(4)
    mujoco.mju_negQuat(inverse, current)
    mujoco.mju_mulQuat(error, wanted, inverse)
    vector = np.empty(3)
    mujoco.mju_quat2Vel(vector, error, 1.0)
    return float(np.linalg.norm(np.concatenate((position, vector))))


def _targets(plant: MujocoPlant, n: int, rng: np.random.Generator, fraction: float = 0.8
             ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(joint angles, tool position, tool rotation) of ``n`` random postures, the joints within
    ``fraction`` of their limits (unlimited ones within +-pi)."""
    arm, data = plant.arms[0], mujoco.MjData(plant.model)
    low = np.where(np.isfinite(arm.joint_low), arm.joint_low, -np.pi)
    high = np.where(np.isfinite(arm.joint_high), arm.joint_high, np.pi)
    out = []
    for _ in range(n):
        q = rng.uniform(fraction * low, fraction * high)
        data.qpos[arm.qpos] = q
        mujoco.mj_kinematics(plant.model, data)
        out.append((q, data.site_xpos[arm.site].copy(),
                    data.site_xmat[arm.site].reshape(3, 3).copy()))
    return out


def _ours(plant: MujocoPlant, target: np.ndarray, rotation: np.ndarray,
          seed: np.ndarray | None) -> tuple[bool, int, float, float]:
    """(converged, iterations over all starts, final pose error, seconds) of ik_solution."""
    arm, data = plant.arms[0], mujoco.MjData(plant.model)
    start = time.perf_counter()
    solution = ik_solution(plant.model, data, arm, target, rotation, seed,
                           tolerance=TOLERANCE, max_iterations=MAX_ITERATIONS)
    seconds = time.perf_counter() - start
    return (solution.converged, solution.iterations,
            _pose_error(data, arm.site, target, rotation), seconds)


def _mink(plant: MujocoPlant, target: np.ndarray, rotation: np.ndarray,
          seed: np.ndarray | None) -> tuple[bool, int, float, float]:
    """(converged, iterations, final pose error, seconds) of mink from ``seed``."""
    model, arm = plant.model, plant.arms[0]
    start = time.perf_counter()
    q = np.zeros(model.nq)
    q[arm.qpos] = np.clip(np.zeros(len(arm.joints)) if seed is None else seed, arm.joint_low,
                          arm.joint_high)
    configuration = mink.Configuration(model, q)
    task = mink.FrameTask(model.site(arm.site).name, "site", position_cost=1.0,
                          orientation_cost=1.0)
    task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rotation),
                                                           target))
    limits = [mink.ConfigurationLimit(model)]
    error = _pose_error(configuration.data, arm.site, target, rotation)
    iterations = 0
    while error >= TOLERANCE and iterations < MAX_ITERATIONS:
        velocity = mink.solve_ik(configuration, [task], 1.0, "daqp", damping=1e-4,
                                 limits=limits)
        configuration.integrate_inplace(velocity, 1.0)
        iterations += 1
        error = _pose_error(configuration.data, arm.site, target, rotation)
    return error < TOLERANCE, iterations, error, time.perf_counter() - start


def _case(plant: MujocoPlant, cases: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
          seeds: list[np.ndarray | None], label: str) -> dict[str, Any]:
    ours = [_ours(plant, p, r, s) for (_, p, r), s in zip(cases, seeds, strict=True)]
    theirs = [_mink(plant, p, r, s) for (_, p, r), s in zip(cases, seeds, strict=True)]

    def summary(results: list[tuple[Any, ...]]) -> str:
        solved = [r for r in results if r[0]]
        return (f"{len(solved)}/{len(results)} solved, median "
                f"{statistics.median(r[1] for r in solved) if solved else float('nan'):g} "
                f"iterations, median error {statistics.median(r[2] for r in results):.1e}")

    return row(f"IK solve, {label} ({len(cases)} poses): s per solve",
               statistics.median(r[3] for r in ours),
               peer="mink 1.3 (daqp QP, ConfigurationLimit)",
               peer_seconds=statistics.median(r[3] for r in theirs),
               target="accurate to 1e-5 within the joint limits",
               notes=f"solve_ik: {summary(ours)}; mink: {summary(theirs)}")


def _third_party(arm: str, n: int, rng: np.random.Generator) -> dict[str, Any]:
    folder = Path(tempfile.mkdtemp())
    try:
        path = folder / f"{arm}.toml"
        path.write_text(_one_arm_scene(arm), encoding="utf-8")
        plant = MujocoPlant(path)
    finally:
        shutil.rmtree(folder)
    cases = _targets(plant, n, rng, fraction=1.0)
    dof = len(plant.arms[0].joints)
    return _case(plant, cases, [None] * n, f"{arm} ({dof} DOF), no seed")


def _one_arm_scene(arm: str) -> str:
    model, tip = THIRD_PARTY[arm]
    return f"""
package_paths = ["{model.parent}"]
[workspace]
low = [-1.0, -1.0, -1.0]
high = [1.0, 1.0, 1.5]
[[arms]]
name = "arm"
model = "{model}"
end_effector = "{tip}"
home = [0.4, 0.0, 0.4]
"""


def run(quick: bool) -> list[dict[str, Any]]:
    n = 20 if quick else 100
    plant = MujocoPlant("table-contact")
    rng = np.random.default_rng(7)
    cases = _targets(plant, n, rng)
    near = [q + rng.normal(0.0, 0.2, q.shape) for q, _, _ in cases]
    far = [np.zeros(len(plant.arms[0].joints)) for _ in cases]
    _mink(plant, cases[0][1], cases[0][2], near[0])  # warm (imports, first QP)
    rows = [_case(plant, cases, near, "LWR, near seeds"),
            _case(plant, cases, far, "LWR, far seeds")]
    return rows + [_third_party(arm, n, rng) for arm in THIRD_PARTY]
