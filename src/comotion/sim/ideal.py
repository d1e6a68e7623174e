"""Ideal plants: the papers' own simulations (perfect tracking, virtual walls and springs).

An :class:`IdealPlant` places each agent exactly where it is commanded (plus an optional
systematic offset such as a drifting leader), measures positions with optional uniform noise,
and measures the external forces of virtual walls (eq 10) and of a virtual spring between two
agents (eq 15). It implements :class:`comotion.sim.Plant`, and also hands a learner the whole
epoch's noise and offsets at once (:meth:`IdealPlant.epoch_arrays`) so that an epoch can run
in one compiled loop with exactly the same numbers as stepping it.

An :class:`IdealPosePlant` does the same for two tools' full poses (x, y, z, qw, qx, qy, qz)
coupled by a virtual 6-D :class:`PoseSpring`, measuring wrenches (force and torque).

The virtual objects (:class:`VirtualWall`, :class:`VirtualSpring`, :class:`PoseSpring`) and
the potential-field obstacle avoidance the paper combines with coupling
(:class:`ObstacleAvoidance`, a DMP coupling term, not a plant) live in
:mod:`comotion.coupling` and are re-exported here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..coupling import ObstacleAvoidance, PoseSpring, VirtualSpring, VirtualWall
from ..coupling.kernels import LinkSlot, Source, ideal_measure
from ..dmp import check_pose
from ..dmp import kernels as DK
from ..plant import Measurement
from ..validation import check_array, check_int, check_number

__all__ = ["IdealPlant", "IdealPosePlant", "LeaderDrift", "ObstacleAvoidance", "Offset",
           "PoseSpring", "VirtualSpring", "VirtualWall"]

Offset = Callable[[NDArray[np.float64], int], NDArray[np.float64]]


@dataclass(frozen=True)
class LeaderDrift:
    """Systematic drift of one agent over epochs (G-fig12-13).

    In epoch ``i`` (1-based) the agent is displaced along ``axis`` by
    ``(m - 1) (rate t + amplitude sin(omega t))`` with ``m = min(i, last_epoch)``: it drifts
    in epochs 1..last_epoch and then stays where the drift left it.

    Parameters
    ----------
    n_agents, n_dims : int
    agent : int, default=0
    axis : int, default=1
    rate : float, default=0.005
        m/s per epoch.
    amplitude : float, default=0.002
        m per epoch.
    omega : float, default=pi/2
        rad/s.
    last_epoch : int, default=5
    """

    n_agents: int
    n_dims: int
    agent: int = 0
    axis: int = 1
    rate: float = 0.005
    amplitude: float = 0.002
    omega: float = math.pi / 2
    last_epoch: int = 5

    def __post_init__(self) -> None:
        check_int("n_agents", self.n_agents, minimum=1)
        check_int("n_dims", self.n_dims, minimum=1)
        check_int("agent", self.agent, minimum=0, maximum=self.n_agents - 1)
        check_int("axis", self.axis, minimum=0, maximum=self.n_dims - 1)
        check_number("rate", self.rate)
        check_number("amplitude", self.amplitude)
        check_number("omega", self.omega)
        check_int("last_epoch", self.last_epoch, minimum=1)

    def __call__(self, t: NDArray[np.float64], epoch: int) -> NDArray[np.float64]:
        """Offsets at times ``t`` (n,), s, of epoch ``epoch``: shape (n, n_agents, n_dims), m."""
        offsets = np.zeros((len(t), self.n_agents, self.n_dims))
        scale = min(epoch, self.last_epoch) - 1
        offsets[:, self.agent, self.axis] = scale * (
            self.rate * t + self.amplitude * np.sin(self.omega * t))
        return offsets


class IdealPlant:
    """Perfect-tracking agents with virtual walls, a virtual spring link and position noise.

    Parameters
    ----------
    n_agents : {1, 2}
    n_dims : int
    dt : float, default=0.005
        Control period, s (200 Hz).
    walls : sequence of VirtualWall, optional
        Virtual objects with stiffness; each acts on every agent.
    link : VirtualSpring, optional
        A virtual spring between agents 1 and 2 (an object both hold); its force is measured
        by both agents' sensors, +F_12 on agent 1 and -F_12 on agent 2.
    noise : float, default=0.0
        Amplitude of the uniform noise on measured positions, m (true positions are in
        ``Measurement.extra["true_position"]``).
    offset : callable, optional
        ``offset(t, epoch) -> (n, n_agents, n_dims)``: systematic position error, m
        (e.g. :class:`LeaderDrift`). ``epoch`` counts resets, from 1.
    rng : numpy.random.Generator, optional
        Source of the noise (required when ``noise > 0``).

    Attributes
    ----------
    epoch : int
        Resets so far (the epoch now running).
    """

    def __init__(
        self,
        n_agents: int,
        n_dims: int,
        dt: float = 0.005,
        *,
        walls: Sequence[VirtualWall] = (),
        link: VirtualSpring | None = None,
        noise: float = 0.0,
        offset: Offset | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.n_agents = check_int("n_agents", n_agents, minimum=1, maximum=2)
        self.n_dims = check_int("n_dims", n_dims, minimum=1)
        self.dt = check_number("dt", dt, minimum=0.0, exclusive_minimum=True)
        self.noise = check_number("noise", noise, minimum=0.0)
        if self.noise > 0.0 and not isinstance(rng, np.random.Generator):
            raise InvalidInputError("rng must be a numpy.random.Generator when noise > 0")
        self.rng = rng
        self.walls = tuple(walls)
        for wall in self.walls:
            if not isinstance(wall, VirtualWall) or wall.n_dims != self.n_dims:
                raise InvalidInputError(f"walls must be VirtualWalls of {self.n_dims} dims")
        if link is not None and (not isinstance(link, VirtualSpring) or self.n_agents != 2
                                 or link.n_dims != self.n_dims):
            raise InvalidInputError(
                f"link must be a VirtualSpring of {self.n_dims} dims between 2 agents")
        self.link = link
        if offset is not None and not callable(offset):
            raise InvalidInputError("offset must be callable as offset(t, epoch)")
        self.offset = offset
        self.epoch = 0
        self.t = 0.0
        self._walls = self._pack_walls()
        self._link = self._pack_link()
        self._shape = (self.n_agents, self.n_dims)

    def _pack_walls(self) -> NDArray[np.float64]:
        packed = np.zeros((len(self.walls), 3, self.n_dims))
        for w, wall in enumerate(self.walls):
            packed[w, 0] = wall.position
            packed[w, 1] = wall.normal
            packed[w, 2, 0] = wall.stiffness
        return packed

    def _pack_link(self) -> NDArray[np.float64]:
        packed = np.zeros(LinkSlot.DISTANCE + self.n_dims)
        if self.link is not None:
            packed[LinkSlot.STIFFNESS] = self.link.stiffness
            packed[LinkSlot.MODE] = (Source.SPRING_VECTOR if self.link.mode == "vector"
                                     else Source.SPRING_NORM)
            packed[LinkSlot.DISTANCE:] = self.link.desired_distance
        return packed

    def _offsets(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.offset is None:
            return np.zeros((len(t), *self._shape))
        offsets = np.asarray(self.offset(t, self.epoch), dtype=np.float64)
        if offsets.shape != (len(t), *self._shape) or not np.all(np.isfinite(offsets)):
            raise InvalidInputError(
                f"offset must return finite values of shape {(len(t), *self._shape)},"
                f" got {offsets.shape}")
        return offsets

    def _noise(self, n: int) -> NDArray[np.float64]:
        if self.noise == 0.0:
            return np.zeros((n, *self._shape))
        assert self.rng is not None
        return self.rng.uniform(-self.noise, self.noise, size=(n, *self._shape))

    def _measure(self, command: NDArray[np.float64], offset: NDArray[np.float64],
                 noise: NDArray[np.float64]) -> Measurement:
        true_position = np.empty(self._shape)
        position = np.empty(self._shape)
        force = np.empty(self._shape)
        ideal_measure(command, offset, noise, self._walls, self._link, true_position,
                      position, force)
        return Measurement(self.t, position, force,
                           MappingProxyType({"true_position": true_position}))

    def _check_command(self, name: str, value: ArrayLike) -> NDArray[np.float64]:
        return check_array(name, value, shape=self._shape)

    def reset(self, position: ArrayLike) -> Measurement:
        """Start a new epoch with the agents at ``position`` (n_agents, n_dims), m."""
        position = self._check_command("position", position)
        self.epoch += 1
        self.t = 0.0
        return self._measure(position, self._offsets(np.zeros(1))[0], self._noise(1)[0])

    def step(self, command: ArrayLike) -> Measurement:
        """Move exactly to ``command`` (n_agents, n_dims), m, and measure."""
        command = self._check_command("command", command)
        self.t += self.dt
        return self._measure(command, self._offsets(np.array([self.t]))[0], self._noise(1)[0])

    def epoch_arrays(
        self, position: ArrayLike, n_steps: int
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
               NDArray[np.float64]]:
        """Reset for an epoch of ``n_steps`` steps and return everything a compiled loop needs.

        Returns offsets and noise of shape (n_steps + 1, n_agents, n_dims), the packed walls
        and link (see :func:`comotion.coupling.kernels.ideal_measure`). Draws the same random
        numbers, in the same order, as :meth:`reset` followed by ``n_steps`` :meth:`step` calls.
        """
        self._check_command("position", position)
        n_steps = check_int("n_steps", n_steps, minimum=0)
        self.epoch += 1
        t = np.arange(n_steps + 1) * self.dt
        return self._offsets(t), self._noise(n_steps + 1), self._walls, self._link

    def finish_epoch_arrays(self, n_steps: int) -> None:
        """Called after a compiled epoch of :meth:`epoch_arrays`: the clock moves to its end."""
        self.t = check_int("n_steps", n_steps, minimum=0) * self.dt

    def __repr__(self) -> str:
        return (f"IdealPlant(n_agents={self.n_agents}, n_dims={self.n_dims}, dt={self.dt:g},"
                f" walls={len(self.walls)}, link={self.link is not None}, noise={self.noise:g})")


class IdealPosePlant:
    """Two perfect-tracking tools whose full poses are coupled by a virtual 6-D spring.

    Each tool is placed exactly at its commanded pose, displaced by an optional systematic
    offset: ``offset(t, epoch) -> (n, 2, 6)`` of position (m) and rotation-vector (rad, world
    frame) displacements, e.g. ``LeaderDrift(2, 6, axis=5)`` for a leader whose orientation
    drifts about z. The measured wrenches are the spring's, ``+W_12`` on tool 1 and ``-W_12``
    on tool 2.

    Parameters
    ----------
    link : PoseSpring
    dt : float, default=0.005
        Control period, s.
    offset : callable, optional

    Attributes
    ----------
    n_agents : int
        2.
    n_dims : int
        7, the pose entries of a command and of a measured position.
    epoch : int
        Resets so far.
    """

    n_agents = 2
    n_dims = 7

    def __init__(self, link: PoseSpring, dt: float = 0.005, *,
                 offset: Offset | None = None) -> None:
        if not isinstance(link, PoseSpring):
            raise InvalidInputError(f"link must be a PoseSpring, got {type(link).__name__}")
        self.link = link
        self.dt = check_number("dt", dt, minimum=0.0, exclusive_minimum=True)
        if offset is not None and not callable(offset):
            raise InvalidInputError("offset must be callable as offset(t, epoch)")
        self.offset = offset
        self.epoch = 0
        self.t = 0.0

    def _offset(self) -> NDArray[np.float64]:
        if self.offset is None:
            return np.zeros((2, 6))
        offsets = np.asarray(self.offset(np.array([self.t]), self.epoch), dtype=np.float64)
        if offsets.shape != (1, 2, 6) or not np.all(np.isfinite(offsets)):
            raise InvalidInputError(
                f"offset must return finite values of shape (1, 2, 6), got {offsets.shape}")
        return offsets[0]

    @staticmethod
    def _check_poses(name: str, value: ArrayLike) -> NDArray[np.float64]:
        poses = check_array(name, value, shape=(2, 7))
        return np.array([check_pose(f"{name}[{a}]", poses[a]) for a in range(2)])

    def _measure(self, poses: NDArray[np.float64]) -> Measurement:
        offset = self._offset()
        for a in range(2):
            poses[a, :3] += offset[a, :3]
            moved = np.empty(4)
            DK.rotate_by_vector(offset[a, 3], offset[a, 4], offset[a, 5], poses[a, 3:], moved)
            poses[a, 3:] = moved
        wrench = self.link.checked_wrench(poses[0], poses[1])
        force = np.array([wrench, -wrench])
        return Measurement(self.t, poses, force, MappingProxyType({"true_position": poses}))

    def reset(self, position: ArrayLike) -> Measurement:
        """Start a new epoch with the tools at the poses ``position`` (2, 7)."""
        poses = self._check_poses("position", position)
        self.epoch += 1
        self.t = 0.0
        return self._measure(poses)

    def step(self, command: ArrayLike) -> Measurement:
        """Move exactly to the poses ``command`` (2, 7) and measure."""
        poses = self._check_poses("command", command)
        self.t += self.dt
        return self._measure(poses)

    def __repr__(self) -> str:
        return f"IdealPosePlant(dt={self.dt:g}, link={self.link!r})"
