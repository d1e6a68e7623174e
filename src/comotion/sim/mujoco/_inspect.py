"""What would break a run of a scene, found before it runs (``comotion sim inspect``).

Per arm: is home inside the workspace and reachable by IK (no seed needed), which fraction of
the workspace's eight corners the tool reaches at its orientation, how far the joints are from
their limits at home; then, with the arms placed at home and holding still, the wrist force
beside the load the arm should carry (its share of the objects it holds) and every contact and
its normal force. Errors make a run fail; warnings point at hidden forces and thin margins.
"""

from __future__ import annotations

import itertools
from typing import Any

import mujoco
import numpy as np

from ..._errors import ComotionError
from ._ik import ik_solution
from ._plant import MujocoPlant
from ._scene import Scene

__all__ = ["check_scene"]

_HOLD_PERIODS = 40  # control periods held at home before reading forces (0.2 s)
_LOAD_TOLERANCE_N = 1.0  # wrist force above the carried weight that warns, N ...
_LOAD_TOLERANCE = 0.25  # ... or this fraction of it, whichever is larger
_THIN_MARGIN_RAD = 0.1  # joint-limit margin at home that warns, rad
_CONTACT_FLOOR_N = 0.01  # contacts with a smaller normal force are not listed, N


def check_scene(scene: Scene, *, corners: bool = True) -> dict[str, Any]:
    """Check a loaded scene before a run; plain data (``sim inspect --json``'s ``checks``).

    ``corners=False`` skips the workspace corners (eight IK problems per arm, the slow part),
    for a quick look before serving or rendering.

    Returns
    -------
    dict
        ``arms``: per arm (by name) ``home_inside_workspace``, ``home_reachable``,
        ``home_pose_error`` (of the best IK found), ``workspace_corners_reachable`` (fraction
        of the 8 corners), ``joint_limit_margin`` (rad) and ``nearest_limit_joint`` at home,
        ``wrist_force`` (N, world frame, at home) and ``carried_weight`` (N, its share of the
        held objects' weight), ``added_armature`` (kg m^2 per joint, see
        :func:`stabilising_armature`); ``contacts``: body pairs touching at home with their normal
        force, N; ``errors`` and ``warnings``: one line each, naming the arm.
    """
    plant = MujocoPlant(scene)
    errors: list[str] = []
    warnings: list[str] = []
    arms = [_arm_checks(plant, i, errors, warnings, corners) for i in range(plant.n_agents)]
    contacts: list[dict[str, Any]] = []
    if not errors:
        _hold_home(plant, arms, contacts, errors, warnings)
    return {"arms": arms, "contacts": contacts, "errors": errors, "warnings": warnings}


def _arm_checks(plant: MujocoPlant, index: int, errors: list[str], warnings: list[str],
                with_corners: bool) -> dict[str, Any]:
    config, arm = plant.scene.arms[index], plant.arms[index]
    rotation = plant.scene.rotations()[index]
    home = np.array(config.home)
    low, high = np.array(plant.scene.workspace_low), np.array(plant.scene.workspace_high)
    inside = bool(np.all(home >= low) and np.all(home <= high))
    data = mujoco.MjData(plant.model)
    seed = None if config.ik_seed is None else np.array(config.ik_seed)
    solution = ik_solution(plant.model, data, arm, home, rotation, seed)
    corners = [ik_solution(plant.model, data, arm, np.array(c), rotation, seed).converged
               for c in itertools.product(*zip(low, high, strict=True))] if with_corners else []
    margins = np.minimum(solution.joints - arm.joint_low, arm.joint_high - solution.joints)
    nearest = plant.model.joint(int(arm.joints[int(np.argmin(margins))])).name
    label = f"arm {config.name!r}"
    if not inside:
        errors.append(f"{label}: home {list(config.home)} m is outside the workspace "
                      f"[{low.tolist()}, {high.tolist()}] m")
    if not solution.converged:
        errors.append(f"{label}: home {list(config.home)} m is out of reach within the joint "
                      f"limits (pose error {solution.error:.3g}; nearest tool position "
                      f"{np.round(solution.position, 4).tolist()} m)")
    elif float(np.min(margins)) < _THIN_MARGIN_RAD:
        warnings.append(f"{label}: joint {nearest!r} is {float(np.min(margins)):.3f} rad from "
                        "its limit at home")
    if with_corners and not all(corners):
        warnings.append(f"{label}: the tool reaches {sum(corners)} of the workspace's 8 corners "
                        "at its orientation (commands beyond are refused)")
    return {
        "name": config.name,
        "home_inside_workspace": inside,
        "home_reachable": solution.converged,
        "home_pose_error": solution.error,
        "workspace_corners_reachable": sum(corners) / len(corners) if corners else None,
        "joint_limit_margin": float(np.min(margins)),
        "nearest_limit_joint": nearest,
        "added_armature": [round(float(a), 6) for a in plant.added_armature[index]],
    }


def _hold_home(plant: MujocoPlant, arms: list[dict[str, Any]], contacts: list[dict[str, Any]],
               errors: list[str], warnings: list[str]) -> None:
    """Place the arms at home, hold still, and read the wrist forces and the contacts."""
    home = np.array(plant.scene.home)
    try:
        plant.reset(home)
        for _ in range(_HOLD_PERIODS):
            plant.step(home)
    except ComotionError as error:
        errors.append(f"holding home fails: {error}")
        return
    forces, _ = plant.wrist_wrenches()
    carried = _carried_weights(plant)
    for arm, force, weight in zip(arms, forces, carried, strict=True):
        arm["wrist_force"] = [round(float(f), 4) for f in force]
        arm["carried_weight"] = round(weight, 4)
        excess = float(np.linalg.norm(force)) - weight
        if excess > max(_LOAD_TOLERANCE_N, _LOAD_TOLERANCE * weight):
            warnings.append(
                f"arm {arm['name']!r}: {np.linalg.norm(force):.3g} N on the wrist at home, but "
                f"it carries {weight:.3g} N: a contact or a constraint pushes on it")
    contacts.extend(_contacts(plant.model, plant.data))


def _carried_weights(plant: MujocoPlant) -> list[float]:
    """Each arm's share of the weight of the objects it holds, N."""
    gravity = float(np.linalg.norm(plant.model.opt.gravity))
    shares = dict.fromkeys((a.name for a in plant.scene.arms), 0.0)
    closed = [g for g in plant.scene.grasps if plant.grasp_closed(g.weld)]
    for name in dict.fromkeys(g.object for g in closed):
        holders = [g.arm for g in closed if g.object == name]
        mass = float(plant.model.body_subtreemass[plant.model.body(name).id])
        for arm in holders:
            shares[arm] += mass * gravity / len(holders)
    return list(shares.values())


def _contacts(model: mujoco.MjModel, data: mujoco.MjData) -> list[dict[str, Any]]:
    """Body pairs in contact, with the summed normal force, N."""
    pairs: dict[tuple[str, str], float] = {}
    wrench = np.empty(6)
    for i in range(data.ncon):
        contact = data.contact[i]
        mujoco.mj_contactForce(model, data, i, wrench)
        bodies = tuple(sorted(model.body(int(model.geom_bodyid[g])).name
                              for g in (contact.geom1, contact.geom2)))
        pairs[bodies] = pairs.get(bodies, 0.0) + abs(float(wrench[0]))  # type: ignore[index]
    return [{"bodies": list(pair), "normal_force": round(force, 4)}
            for pair, force in sorted(pairs.items(), key=lambda item: -item[1])
            if force >= _CONTACT_FLOOR_N]
