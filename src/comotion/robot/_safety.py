"""Safety limits between a skill and the arms: velocity, acceleration, workspace and force.

:class:`SafetyFilter` turns each commanded position into one the arms may follow: the commanded
velocity is clamped, and so is the acceleration, with a braking bound (a velocity never larger
than the one from which the limit deceleration stops at the target) so the clamped motion does not
overshoot. Given a workspace box, the filter also brakes in time for its walls, so a filtered
position never leaves the box. Every stop the filter makes (:meth:`SafetyFilter.hold`) brakes
within the acceleration limit; a measured force beyond the limit is an emergency stop, braking at
``limits.emergency_deceleration``, and the arms stay stopped until the next reset.

Tool orientations (protocol version 2, :meth:`SafetyFilter.filter_pose`) follow the same rules in
rotation space: the angular velocity (the rotation vector of one period's turn over dt, world
frame) is clamped to ``max_angular_velocity`` with the same braking bound towards the commanded
orientation, its change to ``max_angular_acceleration``, and every stop brakes the turning within
``max_angular_acceleration`` (a force stop within ``emergency_angular_deceleration``).
:class:`SafePlant` applies the filter to any plant in-process; the robot server applies the same
filter before its plant, so both paths behave alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError, SafetyError
from ..plant import (
    Measurement,
    Plant,
    Workspace,
    WorkspaceChoice,
    plant_workspace,
    resolve_workspace,
    takes_poses,
)
from ..validation import check_array, check_int, check_positive
from ._protocol import Flag

__all__ = ["SafePlant", "SafetyFilter", "SafetyLimits", "check_command",
           "check_unit_quaternions", "plant_workspace", "quaternion_conjugate", "quaternion_exp",
           "quaternion_log", "quaternion_multiply", "takes_poses"]

# Distance kept from a workspace wall for floating-point rounding of p + v dt, m.
_WALL_EPS_M = 1e-9


@dataclass(frozen=True)
class SafetyLimits:
    """Limits the server enforces.

    Attributes
    ----------
    max_velocity : float
        Largest task-space speed of a commanded position, m/s (per arm, vector norm).
    max_acceleration : float
        Largest task-space acceleration of a commanded position, m/s^2; also the deceleration of
        every stop the server makes on its own (watchdog, lost stream, refused command,
        shutdown).
    max_force : float
        Largest measured external force on a tool, N; beyond it the arms stop.
    watchdog_s : float
        Time without a valid command after which the server holds position, s.
    max_packet_age_s : float
        A command older than this (one-way delay above the lowest seen) is stale, s; one whose
        delay is this much *below* the lowest seen (stamped in the future) is implausible and
        refused, not adopted as the new lowest.
    emergency_deceleration : float
        Deceleration of the emergency stop after a force above ``max_force``, m/s^2 (at least
        ``max_acceleration``; 100 m/s^2 stops 0.5 m/s within 1.3 mm).
    max_seq_jump : int
        Largest step of a client's sequence number from one accepted packet to the next (a
        larger jump is refused, not adopted; 1000 is 5 s of lost packets at 200 Hz).
    max_angular_velocity : float
        Largest angular speed of a commanded tool orientation, rad/s (per arm).
    max_angular_acceleration : float
        Largest angular acceleration of a commanded orientation, rad/s^2; also the angular
        deceleration of every stop the server makes on its own.
    emergency_angular_deceleration : float
        Angular deceleration of the emergency stop, rad/s^2 (at least
        ``max_angular_acceleration``).
    """

    max_velocity: float = 0.5
    max_acceleration: float = 20.0
    max_force: float = 250.0
    watchdog_s: float = 0.05
    max_packet_age_s: float = 0.1
    emergency_deceleration: float = 100.0
    max_seq_jump: int = 1000
    max_angular_velocity: float = 1.5
    max_angular_acceleration: float = 30.0
    emergency_angular_deceleration: float = 150.0

    def __post_init__(self) -> None:
        for name in ("max_velocity", "max_acceleration", "max_force", "watchdog_s",
                     "max_packet_age_s", "emergency_deceleration", "max_angular_velocity",
                     "max_angular_acceleration", "emergency_angular_deceleration"):
            check_positive(f"limits.{name}", getattr(self, name))
        check_int("limits.max_seq_jump", self.max_seq_jump, minimum=1)
        if self.emergency_deceleration < self.max_acceleration:
            raise InvalidInputError(
                f"limits.emergency_deceleration must be >= limits.max_acceleration "
                f"({self.max_acceleration:g} m/s^2), got {self.emergency_deceleration:g}")
        if self.emergency_angular_deceleration < self.max_angular_acceleration:
            raise InvalidInputError(
                f"limits.emergency_angular_deceleration must be >= "
                f"limits.max_angular_acceleration ({self.max_angular_acceleration:g} rad/s^2), "
                f"got {self.emergency_angular_deceleration:g}")


@dataclass
class SafetyFilter:
    """Clamps commanded positions to the velocity, acceleration and workspace limits.

    Parameters
    ----------
    limits : SafetyLimits
    dt : float
        Control period, s.
    workspace : (low, high), optional
        Box the filtered positions must stay in, m: arrays broadcastable to
        (n_agents, n_dims). The filter brakes for each wall at ``max_acceleration /
        sqrt(n_dims)`` per axis, so that braking in every axis at once stays within the limit.

    Notes
    -----
    Building a filter compiles (or loads from numba's cache) the kernels of its translation and
    rotation steps, seconds on a cold cache, so that no control period compiles.
    """

    limits: SafetyLimits
    dt: float
    workspace: tuple[ArrayLike, ArrayLike] | None = None
    counts: dict[str, int] = field(default_factory=lambda: {
        "velocity_clamped": 0, "acceleration_clamped": 0, "workspace_limited": 0,
        "force_stops": 0})
    _position: NDArray[np.float64] | None = field(default=None, repr=False)
    _velocity: NDArray[np.float64] | None = field(default=None, repr=False)
    _command: NDArray[np.float64] | None = field(default=None, repr=False)
    _rotation: NDArray[np.float64] | None = field(default=None, repr=False)
    _angular_velocity: NDArray[np.float64] | None = field(default=None, repr=False)
    _rotation_command: NDArray[np.float64] | None = field(default=None, repr=False)
    _box: tuple[NDArray[np.float64], NDArray[np.float64]] | None = field(default=None,
                                                                          repr=False)
    stopped: bool = False

    def __post_init__(self) -> None:
        check_positive("dt", self.dt)
        _compile_kernels()
        if self.workspace is not None:
            low = check_array("workspace low", self.workspace[0])
            high = check_array("workspace high", self.workspace[1])
            if low.shape != high.shape or np.any(low >= high):
                raise InvalidInputError(
                    f"workspace must be (low, high) with low < high, got {low.tolist()}, "
                    f"{high.tolist()}")
            self.workspace = (low, high)

    def reset(self, position: NDArray[np.float64],
              orientation: NDArray[np.float64] | None = None) -> None:
        """Start from ``position`` (n_agents, n_dims), m, at rest; clears a force stop.

        With ``orientation`` (n_agents, 4), unit quaternions (qw, qx, qy, qz), the filter also
        tracks tool orientations (:meth:`filter_pose`); without, it forgets them.
        """
        start = np.array(position, dtype=np.float64, order="C")  # as compiled for
        box = self._workspace_box(start.shape)
        rotation = (None if orientation is None
                    else _rotations("orientation", orientation, len(start)))
        # everything is checked: now the state changes
        self._position, self._velocity, self._command = start, np.zeros_like(start), start.copy()
        self._box = box
        self.stopped = False
        if rotation is None:
            self._rotation = self._angular_velocity = self._rotation_command = None
        else:
            self._rotation = rotation * np.where(rotation[:, :1] < 0.0, -1.0, 1.0)  # qw >= 0
            self._angular_velocity = np.zeros((len(start), 3))
            self._rotation_command = self._rotation

    @property
    def position(self) -> NDArray[np.float64]:
        """The last position handed to the arms (n_agents, n_dims), m."""
        self._check_reset()
        return self._position.copy()

    @property
    def velocity(self) -> NDArray[np.float64]:
        """The velocity of the last filtered step (n_agents, n_dims), m/s."""
        self._check_reset()
        return self._velocity.copy()

    @property
    def orientation(self) -> NDArray[np.float64] | None:
        """The last tool orientations handed to the arms (n_agents, 4), unit quaternions
        (qw, qx, qy, qz) with qw >= 0, or None when the filter does not track orientations."""
        if self._rotation is None:
            return None
        return self._rotation.copy()

    @property
    def angular_velocity(self) -> NDArray[np.float64] | None:
        """The angular velocity of the last filtered step (n_agents, 3), rad/s, world frame."""
        return None if self._angular_velocity is None else self._angular_velocity.copy()

    @property
    def moving(self) -> bool:
        """Whether the last filtered step moved or turned (a stop is still braking)."""
        turning = self._angular_velocity is not None and bool(
            np.any(self._angular_velocity != 0.0))
        return turning or (self._velocity is not None and bool(np.any(self._velocity != 0.0)))

    def filter_pose(self, command: NDArray[np.float64], orientation: NDArray[np.float64]
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64], Flag]:
        """The position and orientation (unit quaternions) to apply this period, and which
        limits acted; the filter must have been reset with an orientation."""
        self._check_reset()
        if self._rotation is None:
            raise InvalidInputError("the safety filter was reset without an orientation: "
                                    "reset(position, orientation) to filter poses")
        command = check_array("command", command, shape=self._position.shape)
        return self._filter_pose(command,
                                 _rotations("orientation", orientation, len(self._position)))

    def _filter_pose(self, command: NDArray[np.float64], target: NDArray[np.float64]
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64], Flag]:
        """:meth:`filter_pose` of a command and ``target``, (n_agents, 4) unit quaternions,
        already checked (the server and :class:`SafePlant` check them when a command
        arrives), on a filter reset with an orientation."""
        position, flags = self._filter(command)
        if self.stopped:  # filter() braked the translation: brake the rotation alike
            self._brake_rotation(self.limits.emergency_angular_deceleration)
            return position, self.orientation, flags
        flags |= self._turn(target)
        return position, self.orientation, flags

    def hold(self) -> NDArray[np.float64]:
        """Stop commanding motion: brake at ``max_acceleration``, one period per call.

        Returns the position to apply this period; once the filter is at rest it stays put.
        A tracked orientation brakes at ``max_angular_acceleration`` (see :attr:`orientation`).
        """
        self._check_reset()
        if self._rotation is not None:
            self._brake_rotation(self.limits.max_angular_acceleration)
        return self._brake(self.limits.max_acceleration)

    def filter(self, command: ArrayLike) -> tuple[NDArray[np.float64], Flag]:
        """The position to apply this period, and which limits acted."""
        self._check_reset()
        return self._filter(check_array("command", command, shape=self._position.shape))

    def _filter(self, command: NDArray[np.float64]) -> tuple[NDArray[np.float64], Flag]:
        """:meth:`filter` of a command already checked (shape (n_agents, n_dims), finite)."""
        self._check_reset()
        if self.stopped:
            return self._brake(self.limits.emergency_deceleration), Flag.FORCE_STOP
        acted = self._advance(command, float(self.limits.max_acceleration))
        flags = Flag.NONE
        for bit, flag, name in _TRANSLATION_FLAGS:
            if acted & bit:
                flags |= flag
                self.counts[name] += 1
        return self._position.copy(), flags

    def snapshot(self) -> tuple[Any, ...]:
        """The filter's state, to :meth:`restore` if the filtered command is then refused."""
        arrays = (self._position, self._velocity, self._command, self._angular_velocity,
                  self._rotation, self._rotation_command)
        return tuple(None if a is None else a.copy() for a in arrays) + (self.stopped,)

    def restore(self, state: tuple[Any, ...]) -> None:
        """Return to a :meth:`snapshot` (which stays as it was: the kernels step in place)."""
        (self._position, self._velocity, self._command, self._angular_velocity,
         self._rotation, self._rotation_command) = (
            None if a is None else a.copy() for a in state[:-1])
        self.stopped = state[-1]

    def check_force(self, measurement: Measurement) -> bool:
        """Emergency stop (until the next reset) if any measured force exceeds the limit or is
        not finite (a NaN reading is no evidence of safety).

        From the next period on, :meth:`filter` brakes at ``emergency_deceleration`` and then
        stays where braking ended. Returns True if stopped.
        """
        force = np.asarray(measurement.extra.get("force_3d", measurement.force))
        largest = np.sqrt(np.max(np.sum(force * force, axis=-1)))
        if not self.stopped and not largest <= self.limits.max_force:  # NaN stops too
            self.stopped = True
            self.counts["force_stops"] += 1
        return self.stopped

    # -- internals -------------------------------------------------------------------------------
    def _check_reset(self) -> None:
        if self._position is None or self._velocity is None:
            raise InvalidInputError("the safety filter has not been reset")

    def _turn(self, target: NDArray[np.float64]) -> Flag:
        """One period of rotation towards ``target``: the translation rules in rotation space."""
        limits = self.limits
        # floats, as compiled at construction (an int limit would compile anew in the loop)
        acted = _rotation_step(self._rotation, self._angular_velocity, self._rotation_command,
                               target, float(limits.max_angular_velocity),
                               float(limits.max_angular_acceleration), float(self.dt), True)
        self._rotation_command = target
        flags = Flag.ANGULAR_VELOCITY_CLAMPED if acted & 1 else Flag.NONE
        return flags | (Flag.ANGULAR_ACCELERATION_CLAMPED if acted & 2 else Flag.NONE)

    def _brake_rotation(self, deceleration: float) -> None:
        _rotation_step(self._rotation, self._angular_velocity, self._rotation, self._rotation,
                       0.0, float(deceleration), float(self.dt), False)
        self._rotation_command = self._rotation.copy()

    def _brake(self, deceleration: float) -> NDArray[np.float64]:
        self._advance(None, float(deceleration))
        self._command[:] = self._position
        return self._position.copy()

    def _advance(self, command: NDArray[np.float64] | None, deceleration: float) -> int:
        """One period of :func:`_translation_step` towards ``command`` (None: braking).

        Every array the kernels get is a writable C-contiguous float64 array (copies where
        needed), the type they are compiled for at construction: any other layout would
        compile them anew inside a control period."""
        low, high = self._box
        track = command is not None
        return _translation_step(
            self._position, self._velocity, self._command,
            np.array(command, dtype=np.float64, order="C") if track else self._position,
            track, float(self.limits.max_velocity), float(self.limits.max_acceleration),
            deceleration, float(self.dt), low, high, self.workspace is not None)

    def _workspace_box(self, shape: tuple[int, ...]
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The workspace walls per arm and axis for positions of ``shape`` (n_agents, n_dims)
        (unbounded without a workspace)."""
        if self.workspace is None:
            return np.full(shape, -np.inf), np.full(shape, np.inf)
        try:
            return tuple(np.array(np.broadcast_to(wall, shape), dtype=np.float64, order="C")
                         for wall in self.workspace)
        except ValueError:
            raise InvalidInputError(
                f"workspace of shape {np.shape(self.workspace[0])} does not fit positions of "
                f"shape {shape}") from None


# Bits of _translation_step's result: the flag each stands for and the count it adds to.
_TRANSLATION_FLAGS = ((1, Flag.VELOCITY_CLAMPED, "velocity_clamped"),
                      (2, Flag.ACCELERATION_CLAMPED, "acceleration_clamped"),
                      (4, Flag.WORKSPACE_LIMITED, "workspace_limited"))


@numba.njit(cache=True)
def _braking_speed(distance: float, deceleration: float, dt: float) -> float:
    """The largest speed from which braking at ``deceleration`` (one velocity step per period)
    stops within ``distance``, m; 0 for distances too short or negative.

    Solves v^2 / (2a) + v dt / 2 = distance - a dt^2 / 8: the discrete braking travel exceeds the
    continuous-looking left side by at most a dt^2 / 8.
    """
    step = 0.5 * deceleration * dt
    usable = distance - deceleration * dt**2 / 8.0
    return max(np.sqrt(max(2.0 * deceleration * usable + step**2, 0.0)) - step, 0.0)


@numba.njit(cache=True)
def _translation_step(position: NDArray[np.float64], velocity: NDArray[np.float64],
                      previous: NDArray[np.float64], command: NDArray[np.float64],
                      track: bool, max_speed: float, acceleration: float,
                      deceleration: float, dt: float, low: NDArray[np.float64],
                      high: NDArray[np.float64], boxed: bool) -> int:
    """Move ``position`` (n, d) one period in place, and update ``velocity`` (n, d) in place:
    towards ``command`` (``track``; ``previous`` is the last command, set to this one) within
    ``max_speed`` and the braking bound of :func:`_braking_speed` at ``acceleration`` (a
    moving command may be followed at its own speed on top of it), else braking to rest; the
    velocity changing by at most ``deceleration * dt``. With ``boxed``, each axis keeps a
    velocity from which the walls ``low``/``high`` can still be braked for at ``acceleration /
    sqrt(d)``, so that braking in every axis at once stays within the limit.

    Invariant of the box: the previous velocity met these bounds at the previous position, so
    clipping it into the new bounds changes each axis by at most that per-axis deceleration
    times dt, i.e. by at most ``acceleration * dt`` in norm: a feasible point always exists.

    Returns bit 1 if the speed was clamped, bit 2 if the acceleration was, bit 4 if a wall was
    braked for."""
    acted = 0
    n, d = position.shape
    reach = deceleration * dt
    per_axis = acceleration / np.sqrt(d)
    for i in range(n):
        desired = np.zeros(d)
        if track:
            desired = (command[i] - position[i]) / dt
            remaining = np.sqrt(np.sum((command[i] - position[i]) ** 2))
            moved = np.sqrt(np.sum((command[i] - previous[i]) ** 2))
            previous[i] = command[i]
            cap = min(max_speed, _braking_speed(remaining, acceleration, dt) + moved / dt)
            speed = np.sqrt(np.sum(desired**2))
            if speed > cap * (1.0 + 1e-9):
                desired = desired * (cap / max(speed, 1e-300))
                acted |= 1
        change = desired - velocity[i]
        size = np.sqrt(np.sum(change**2))
        if size > reach * (1.0 + 1e-9):
            change = change * (reach / max(size, 1e-300))
            acted |= 2
        new = velocity[i] + change
        if boxed:
            up = np.empty(d)
            down = np.empty(d)
            for k in range(d):
                up[k] = _braking_speed(high[i, k] - position[i, k] - _WALL_EPS_M, per_axis, dt)
                down[k] = _braking_speed(position[i, k] - low[i, k] - _WALL_EPS_M, per_axis,
                                         dt)
            inside = np.minimum(np.maximum(new, -down), up)
            if np.any(inside != new):
                acted |= 4
                feasible = np.minimum(np.maximum(velocity[i], -down), up)
                # the largest step from `feasible` towards `inside` within `reach` of the old
                # velocity
                towards = inside - feasible
                offset = feasible - velocity[i]
                dd = np.sum(towards * towards)
                ed = np.sum(offset * towards)
                ee = np.sum(offset * offset)
                root = np.sqrt(max(ed**2 - dd * (ee - reach**2), 0.0))
                t = (root - ed) / dd if dd > 0.0 else 0.0
                new = feasible + min(max(t, 0.0), 1.0) * towards
        velocity[i] = new
        position[i] += new * dt
    return acted


def _rotations(name: str, quaternions: ArrayLike, n_agents: int) -> NDArray[np.float64]:
    """Unit quaternions (n_agents, 4), (qw, qx, qy, qz), normalised (norms within 1e-3 of 1
    are accepted; others are refused)."""
    return _normalised(name, check_array(name, quaternions, shape=(n_agents, 4)))


# Quaternion algebra on (n, 4) arrays (qw, qx, qy, qz), compiled: scipy's Rotation and
# pytransform3d's batch functions cost 50-150 us a call on two quaternions, and the filter needs
# several per 5 ms control period; these cost about a microsecond.
@numba.njit(cache=True)
def quaternion_multiply(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Hamilton products a * b, row by row (rotation b first, then a)."""
    out = np.empty((a.shape[0], 4))
    for i in range(a.shape[0]):
        aw, ax, ay, az = a[i, 0], a[i, 1], a[i, 2], a[i, 3]
        bw, bx, by, bz = b[i, 0], b[i, 1], b[i, 2], b[i, 3]
        out[i, 0] = aw * bw - ax * bx - ay * by - az * bz
        out[i, 1] = aw * bx + ax * bw + ay * bz - az * by
        out[i, 2] = aw * by - ax * bz + ay * bw + az * bx
        out[i, 3] = aw * bz + ax * by - ay * bx + az * bw
    return out


@numba.njit(cache=True)
def quaternion_conjugate(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Inverse rotations of unit quaternions."""
    out = -q
    out[:, 0] = q[:, 0]
    return out


@numba.njit(cache=True)
def quaternion_log(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vectors (n, 3), rad, of unit quaternions, the shorter way round (angle <= pi)."""
    out = np.empty((q.shape[0], 3))
    for i in range(q.shape[0]):
        sign = -1.0 if q[i, 0] < 0.0 else 1.0
        sine = np.sqrt(q[i, 1] ** 2 + q[i, 2] ** 2 + q[i, 3] ** 2)
        scale = 2.0 * np.arctan2(sine, sign * q[i, 0]) / sine if sine > 1e-12 else 2.0
        for k in range(3):
            out[i, k] = sign * scale * q[i, k + 1]
    return out


@numba.njit(cache=True)
def quaternion_exp(rotvec: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternions of rotation vectors (n, 3), rad."""
    out = np.empty((rotvec.shape[0], 4))
    for i in range(rotvec.shape[0]):
        angle = np.sqrt(rotvec[i, 0] ** 2 + rotvec[i, 1] ** 2 + rotvec[i, 2] ** 2)
        scale = np.sin(0.5 * angle) / angle if angle > 1e-12 else 0.5
        out[i, 0] = np.cos(0.5 * angle)
        for k in range(3):
            out[i, k + 1] = scale * rotvec[i, k]
    return out


@numba.njit(cache=True)
def _rotation_step(rotation: NDArray[np.float64], velocity: NDArray[np.float64],
                   previous: NDArray[np.float64], target: NDArray[np.float64],
                   max_speed: float, acceleration: float, dt: float, track: bool) -> int:
    """Turn ``rotation`` (n, 4) one period in place, and update the angular ``velocity`` (n, 3)
    in place: towards ``target`` (``track``; ``previous`` is the last target) within
    ``max_speed`` and the braking bound of :func:`_braking_speed`, else braking to rest; the
    velocity changing by at most ``acceleration * dt``. Returns bit 1 if the speed was clamped,
    bit 2 if the acceleration was."""
    acted = 0
    reach = acceleration * dt
    error = quaternion_log(quaternion_multiply(target, quaternion_conjugate(rotation)))
    moved = quaternion_log(quaternion_multiply(target, quaternion_conjugate(previous)))
    for i in range(rotation.shape[0]):
        desired = np.zeros(3)
        if track:
            braking = _braking_speed(np.sqrt(np.sum(error[i] ** 2)), acceleration, dt)
            cap = min(max_speed, braking + np.sqrt(np.sum(moved[i] ** 2)) / dt)
            desired = error[i] / dt
            speed = np.sqrt(np.sum(desired**2))
            if speed > cap * (1.0 + 1e-9):
                desired = desired * (cap / speed)
                acted |= 1
        change = desired - velocity[i]
        size = np.sqrt(np.sum(change**2))
        if size > reach * (1.0 + 1e-9):
            change = change * (reach / size)
            acted |= 2
        velocity[i] += change
    turned = quaternion_multiply(quaternion_exp(velocity * dt), rotation)
    for i in range(rotation.shape[0]):  # renormalised every period, qw >= 0: no drift
        norm = np.sqrt(np.sum(turned[i] ** 2))
        rotation[i] = turned[i] / (-norm if turned[i, 0] < 0.0 else norm)
    return acted


def _compile_kernels() -> None:
    """Compile (or load from numba's cache) every kernel the filter calls, with the argument
    types it calls them with, now, at construction: on a cold cache compiling them takes
    seconds (``_rotation_step`` alone 4 s on this machine), which inside the first control
    period of a server stalls the loop past its clients' timeouts."""
    q = np.array([[1.0, 0.0, 0.0, 0.0]])
    quaternion_exp(quaternion_log(quaternion_multiply(q, quaternion_conjugate(q))))
    _rotation_step(q.copy(), np.zeros((1, 3)), q, q, 1.0, 1.0, 0.005, True)
    p = np.zeros((1, 1))
    _translation_step(p, p.copy(), p.copy(), p.copy(), True, 1.0, 1.0, 1.0, 0.005, p - 1.0,
                      p + 1.0, True)


def check_unit_quaternions(name: str, quaternions: ArrayLike) -> NDArray[np.float64]:
    """Check that every row of ``quaternions`` (shape (..., 4), finite) is a unit quaternion
    within 1e-3; returns them normalised."""
    quaternions = check_array(name, quaternions)
    if quaternions.ndim == 0 or quaternions.shape[-1] != 4:
        raise InvalidInputError(f"{name} must be an array of shape (..., 4), got an array of "
                                f"shape {quaternions.shape}")
    return _normalised(name, quaternions)


def _normalised(name: str, quaternions: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`check_unit_quaternions` on a finite array already of shape (..., 4)."""
    norms = np.sqrt(np.sum(quaternions * quaternions, axis=-1))
    bad = np.abs(norms - 1.0) > 1e-3
    if np.any(bad):
        row = int(np.argmax(bad))
        raise InvalidInputError(
            f"{name} of arm {row} must be a unit quaternion (qw, qx, qy, qz), got norm "
            f"{norms.flat[row]:.4g}")
    # a new C-contiguous array, whatever the input's layout: the type the kernels compiled for
    return np.ascontiguousarray(quaternions / norms[..., None])


class SafePlant:
    """A plant behind a :class:`SafetyFilter`: the in-process twin of the robot server.

    Measurements carry ``extra["flags"]`` (a :class:`Flag`) saying which limits acted. After a
    force stop the plant holds and :meth:`step` raises :class:`SafetyError` until the next
    reset. A plant that takes pose targets (:func:`takes_poses`) may be reset with
    ``orientations`` and stepped with ``orientations`` and ``joints``, filtered as by the
    server in a version-2 session.

    ``workspace`` is what the filter keeps commands in, as for :class:`RobotServer`: by
    default (``"plant"``) the plant's declared box (:class:`comotion.sim.BoundedPlant`), and a
    plant that declares none is refused; a ``(low, high)`` box, m, instead; or None to run
    without workspace limits, said explicitly. The wrapper declares the box it enforces, so a
    server or another wrapper around it brakes for the same walls.
    """

    def __init__(self, plant: Plant, limits: SafetyLimits | None = None, *,
                 workspace: WorkspaceChoice = "plant") -> None:
        if not isinstance(plant, Plant):
            raise InvalidInputError("plant must implement comotion.sim.Plant")
        box = resolve_workspace(plant, workspace)
        self.plant = plant
        self.limits = limits if limits is not None else SafetyLimits()
        self.dt = plant.dt
        self.n_agents = plant.n_agents
        self.n_dims = plant.n_dims
        self.filter = SafetyFilter(self.limits, plant.dt, box)

    @property
    def workspace(self) -> Workspace | None:
        """The box the filter keeps commands in, (low, high), m (None: told to run without)."""
        box = self.filter.workspace
        return None if box is None else (np.array(box[0]), np.array(box[1]))

    def reset(self, position: ArrayLike, orientations: ArrayLike | None = None) -> Measurement:
        if orientations is None:
            measurement = self.plant.reset(position)
            self.filter.reset(measurement.position)
        else:
            if not takes_poses(self.plant):
                raise InvalidInputError("the plant takes positions only, not orientations")
            orientations = _rotations("orientations", orientations, self.n_agents)
            measurement = self.plant.reset(position, orientations=orientations)
            self.filter.reset(measurement.position, measurement.extra["target_orientation"])
        return _with_flags(measurement, Flag.NONE)

    def step(self, command: ArrayLike, orientations: ArrayLike | None = None,
             joints: ArrayLike | None = None) -> Measurement:
        if orientations is not None:
            orientations = _rotations("orientations", orientations, self.n_agents)
        command = check_command(self.plant, command, orientations, joints)
        if self.filter.stopped:
            raise SafetyError("the arms are stopped after a force above "
                              f"{self.limits.max_force:g} N; reset to continue")
        before = self.filter.snapshot()
        held = self.filter.orientation
        if held is None:
            if orientations is not None or joints is not None:
                raise InvalidInputError("reset(position, orientations) before stepping with "
                                        "orientations or joints")
            applied, flags = self.filter._filter(command)  # checked above
        else:
            applied, turned, flags = self.filter._filter_pose(
                command, held if orientations is None else orientations)
        try:
            measurement = (self.plant.step(applied) if held is None
                           else self.plant.step(applied, orientations=turned, joints=joints))
        except Exception:
            self.filter.restore(before)
            raise
        if self.filter.check_force(measurement):
            flags |= Flag.FORCE_STOP
        return _with_flags(measurement, flags)


def check_command(plant: Plant, command: ArrayLike, orientations: ArrayLike | None = None,
                  joints: ArrayLike | None = None) -> NDArray[np.float64]:
    """Validate ``command`` for ``plant``: shape, finiteness and, where the plant says, its
    workspace and reach (plants with a ``check_command`` method); with ``orientations`` or
    ``joints``, the plant must take pose targets (:func:`takes_poses`) and check them too."""
    array = check_array("command", command, shape=(plant.n_agents, plant.n_dims))
    if (orientations is not None or joints is not None) and not takes_poses(plant):
        raise InvalidInputError("the plant takes positions only, not orientations or joints")
    checker = getattr(plant, "check_command", None)
    if orientations is None and joints is None:
        if checker is not None:
            checker(array)
        return array
    if joints is not None:
        check_array("joints", joints, shape=(plant.n_agents, plant.n_joints))
    if checker is not None:
        checker(array, orientations=orientations, joints=joints)
    return array


def _with_flags(measurement: Measurement, flags: Flag) -> Measurement:
    extra = dict(measurement.extra)
    extra["flags"] = flags
    return Measurement(measurement.t, measurement.position, measurement.force,
                       MappingProxyType(extra))
