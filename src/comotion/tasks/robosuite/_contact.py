"""Wrenches on objects robosuite fixes to the hands, which the wrist sensors do not feel.

In TwoArmPegInHole robosuite attaches the peg and the plate to each arm's hand body beside the
(null) gripper, whose force-torque sensor therefore reads nothing of them: 10 N applied to the
peg changes that reading by 0.02 N. :class:`HeldObjectWrenches` measures instead what a
force-torque sensor between hand and object would: the sum of MuJoCo's contact wrenches on the
object's geoms, world frame, the torque about the tool site. :func:`line_of_action` finds from
such a wrench where the contact pushes (a peg's tip on the plate's edge: on which side).
"""

from __future__ import annotations

from collections.abc import Sequence
from types import MappingProxyType
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...plant import Measurement

__all__ = ["HeldObjectWrenches", "contact_wrench", "line_of_action"]


def contact_wrench(model: Any, data: Any, body: int, point: ArrayLike) -> NDArray[np.float64]:
    """The external contact wrench (6,) on body ``body`` of ``model``: force (N) and torque
    about ``point`` (3,), m (N m), world frame, summed over its active contacts with bodies
    outside its own tree (not the arm that holds it)."""
    point = np.asarray(point, dtype=float)
    own = model.body_rootid[body]
    wrench = np.zeros(6)
    local = np.zeros(6)
    for i in range(data.ncon):
        contact = data.contact[i]
        bodies = (model.geom_bodyid[contact.geom1], model.geom_bodyid[contact.geom2])
        if body not in bodies or all(model.body_rootid[b] == own for b in bodies):
            continue
        mujoco.mj_contactForce(model, data, i, local)
        rotation = contact.frame.reshape(3, 3).T  # columns: the contact frame's axes
        force = rotation @ local[:3]  # on geom2 by geom1, world frame
        if bodies[0] == body:
            force = -force
        wrench[:3] += force
        wrench[3:] += np.cross(contact.pos - point, force)
    return wrench


def line_of_action(wrench: ArrayLike, point: ArrayLike, min_force: float = 1e-6
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """The line of action of ``wrench`` (6,): force (N) and torque (N m) about ``point`` (3,),
    m, as its point nearest ``point`` (3,), m, and its unit direction (3,); None for a force
    below ``min_force`` N (no line to find).

    A single contact force F at p gives the torque (p - point) x F about ``point``, and
    F x ((p - point) x F) / |F|^2 is the part of p - point across F: p lies on the line, where
    along it a wrench cannot say (a surface it lies on can).
    """
    wrench = np.asarray(wrench, dtype=float)
    force, torque = wrench[:3], wrench[3:]
    squared = float(force @ force)
    if squared < min_force ** 2:
        return None
    return (np.asarray(point, dtype=float) + np.cross(force, torque) / squared,
            force / np.sqrt(squared))


class HeldObjectWrenches:
    """A two-arm robosuite plant whose measured wrenches include the contact wrenches on the
    objects fixed to the hands (``bodies[arm]``, a body name or None for none).

    Everything else passes through to ``plant`` (a :class:`comotion.sim.robosuite.
    RobosuitePlant`); ``force`` and ``extra["torque_3d"]`` become the wrist reading plus the
    held object's contact wrench.
    """

    def __init__(self, plant: Any, bodies: Sequence[str | None]) -> None:
        self.plant = plant
        self.bodies = tuple(bodies)
        self.dt = plant.dt
        self.n_agents = plant.n_agents
        self.n_dims = plant.n_dims

    def __getattr__(self, name: str) -> Any:
        return getattr(self.plant, name)

    def new_episode(self) -> Measurement:
        return self._with_contacts(self.plant.new_episode())

    def step(self, command: ArrayLike, orientations: ArrayLike | None = None,
             joints: ArrayLike | None = None) -> Measurement:
        return self._with_contacts(self.plant.step(command, orientations, joints))

    def _with_contacts(self, m: Measurement) -> Measurement:
        model, data = self.plant.model, self.plant.data
        force, torque = m.force.copy(), np.array(m.extra["torque_3d"], dtype=float)
        for arm, name in enumerate(self.bodies):
            if name is None:
                continue
            wrench = contact_wrench(model, data, model.body(name).id, m.position[arm])
            force[arm] += wrench[:3]
            torque[arm] += wrench[3:]
        extra = dict(m.extra)
        extra["force_3d"], extra["torque_3d"] = force, torque
        return Measurement(t=m.t, position=m.position, force=force,
                           extra=MappingProxyType(extra))
