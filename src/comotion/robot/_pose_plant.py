"""A plant in full poses over a plant that takes positions with tool orientations."""

from __future__ import annotations

from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..sim import Measurement

__all__ = ["PosePlant"]


class PosePlant:
    """The Plant protocol in poses (n_agents, 7) and wrenches (n_agents, 6).

    Wraps a plant whose ``reset`` and ``step`` take positions (n_agents, 3) with
    ``orientations`` (n_agents, 4) and whose measurements report ``extra["orientation"]`` and
    ``extra["torque_3d"]``: a :class:`UdpPlant` of protocol version 2, or a MuJoCo scene
    (behind :class:`SafePlant`). Measurements come back with the pose (x, y, z, qw, qx, qy,
    qz) as ``position`` and the wrench (force N, torque N m) as ``force``, what
    :class:`comotion.dmp.CartesianDMP` and :class:`comotion.coupling.CooperativePoseDMP`
    step on.
    """

    n_dims = 7

    def __init__(self, plant: Any) -> None:
        self.plant = plant
        self.dt = plant.dt
        self.n_agents = plant.n_agents

    def reset(self, poses: ArrayLike) -> Measurement:
        """Place the tools at ``poses`` (n_agents, 7), at rest."""
        poses = np.asarray(poses, dtype=np.float64)
        return self._measure(self.plant.reset(poses[:, :3], orientations=poses[:, 3:]))

    def step(self, poses: ArrayLike) -> Measurement:
        """Command ``poses`` (n_agents, 7) for one control period."""
        poses = np.asarray(poses, dtype=np.float64)
        return self._measure(self.plant.step(poses[:, :3], orientations=poses[:, 3:]))

    @staticmethod
    def _measure(m: Measurement) -> Measurement:
        position = np.hstack([m.position, m.extra["orientation"]])
        force = np.hstack([m.force, m.extra["torque_3d"]])
        return Measurement(m.t, position, force, MappingProxyType(dict(m.extra)))
