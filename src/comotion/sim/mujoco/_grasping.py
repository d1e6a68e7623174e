"""Grasps at run time: weld constraints of a tool to an object, closed and opened by name.

A grasp is a weld equality between the holding arm's tool body and a free object. Closing it
stores the relative pose of the two bodies measured at that instant as the weld's target, so
the object is held where it is (not pulled to a stored pose); opening it deactivates the weld
(``data.eq_active``) and the object moves by physics alone from then on.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._errors import InvalidInputError, UnknownNameError
from ...validation import check_array
from ._scene import Grasp, Scene

__all__ = ["GraspHandles", "closed_grasps", "free_joint_of", "held_by", "lookup", "object_pose",
           "place_free_body", "set_weld_relpose", "tip_distance"]

_UNIT_TOLERANCE = 1e-3  # accepted deviation of a quaternion's norm from 1 (renormalised)


@dataclass(frozen=True)
class GraspHandles:
    """Where a grasp lives in the compiled model.

    Attributes
    ----------
    grasp : Grasp
        The grasp as the scene declares it.
    arm : int
        Index of the holding arm.
    equality : int
        Id of its weld constraint.
    site : int
        Id of the grasp site on the object.
    body : int
        Id of the object's body.
    """

    grasp: Grasp
    arm: int
    equality: int
    site: int
    body: int

    @classmethod
    def find(cls, model: mujoco.MjModel, scene: Scene) -> dict[str, GraspHandles]:
        """The handles of every grasp of ``scene``, by grasp name."""
        arms = [arm.name for arm in scene.arms]
        return {g.weld: cls(g, arms.index(g.arm), model.equality(g.weld).id,
                            model.site(g.site).id, model.body(g.object).id)
                for g in scene.grasps}


def lookup(handles: dict[str, GraspHandles], name: object, scene: str) -> GraspHandles:
    """The handles of grasp ``name``; an unknown name lists the scene's grasps."""
    if not isinstance(name, str) or name not in handles:
        known = ", ".join(handles) or "none"
        raise UnknownNameError(f"unknown grasp {name!r}; grasps of scene {scene!r}: {known}")
    return handles[name]


def set_weld_relpose(model: mujoco.MjModel, data: mujoco.MjData, eq: int) -> None:
    """Set weld ``eq``'s target to the relative pose of its two bodies now (anchor at the
    first body's origin)."""
    b1 = int(model.eq_obj1id[eq])
    b2 = int(model.eq_obj2id[eq])
    r1 = data.xmat[b1].reshape(3, 3)
    model.eq_data[eq, 0:3] = 0.0
    model.eq_data[eq, 3:6] = r1.T @ (data.xpos[b2] - data.xpos[b1])
    inverse = np.empty(4)
    mujoco.mju_negQuat(inverse, data.xquat[b1])
    relative = np.empty(4)
    mujoco.mju_mulQuat(relative, inverse, data.xquat[b2])
    model.eq_data[eq, 6:10] = relative


def free_joint_of(model: mujoco.MjModel, name: object) -> int:
    """Id of the free joint of body ``name``; refused when there is no such free body."""
    if not isinstance(name, str):
        raise InvalidInputError(f"object must be a body name, got {name!r}")
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    free = [model.body(b).name for b in range(1, model.nbody) if model.body_jntnum[b] == 1
            and model.jnt_type[model.body_jntadr[b]] == mujoco.mjtJoint.mjJNT_FREE]
    if body < 0 or name not in free:
        raise UnknownNameError(
            f"no free object {name!r} in the scene; free objects: {', '.join(free) or 'none'}")
    return int(model.body_jntadr[body])


def place_free_body(model: mujoco.MjModel, data: mujoco.MjData, joint: int,
                    position: ArrayLike, quaternion: ArrayLike | None) -> None:
    """Put the free body of ``joint`` at ``position`` (m) and ``quaternion`` (w, x, y, z;
    None: keep its orientation), at rest, and update the kinematics."""
    where = check_array("position", position, shape=(3,))
    adr = int(model.jnt_qposadr[joint])
    quat = data.qpos[adr + 3:adr + 7].copy()
    if quaternion is not None:
        quat = check_array("quaternion", quaternion, shape=(4,))
        norm = float(np.linalg.norm(quat))
        if abs(norm - 1.0) > _UNIT_TOLERANCE:
            raise InvalidInputError(
                f"quaternion must be a unit quaternion (qw, qx, qy, qz), got norm {norm:.4g}")
        quat = quat / norm
    data.qpos[adr:adr + 3] = where
    data.qpos[adr + 3:adr + 7] = quat
    dof = int(model.jnt_dofadr[joint])
    data.qvel[dof:dof + 6] = 0.0
    data.qacc_warmstart[dof:dof + 6] = 0.0
    mujoco.mj_forward(model, data)


def tip_distance(data: mujoco.MjData, handle: GraspHandles, tool_site: int) -> float:
    """Distance of the holding arm's tool tip from the grasp site, m."""
    return float(np.linalg.norm(data.site_xpos[tool_site] - data.site_xpos[handle.site]))


def held_by(handles: dict[str, GraspHandles], data: mujoco.MjData, arm: int) -> list[str]:
    """Names of the closed grasps of arm ``arm``."""
    return [name for name, h in handles.items()
            if h.arm == arm and data.eq_active[h.equality]]


def closed_grasps(handles: dict[str, GraspHandles], data: mujoco.MjData) -> tuple[str, ...]:
    """Names of the grasps closed now, in the scene's order."""
    return tuple(name for name, h in handles.items() if data.eq_active[h.equality])


def object_pose(data: mujoco.MjData, body: int) -> tuple[NDArray[np.float64],
                                                         NDArray[np.float64]]:
    """Position (m) and orientation quaternion (w, x, y, z) of ``body`` in the world."""
    return data.xpos[body].copy(), data.xquat[body].copy()
