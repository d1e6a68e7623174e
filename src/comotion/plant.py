"""The plant contract: what skills, learners, the safety filter and the robot server rely on.

A plant takes task-space position commands for every agent once per control period and returns
what was measured. Ideal plants (the papers' own simulations, :mod:`comotion.sim.ideal`), MuJoCo
scenes (:mod:`comotion.sim.mujoco`), the UDP robot client (:mod:`comotion.robot`) and a real
arm's driver all implement it, so the same skill and the same learner run unchanged against
each of them. This module is a seam of its own (numpy only): the science subpackages and the
robot loop may both import it.

The contract has one required part and two declared capabilities:

:class:`Plant` (required)
    ``dt`` (control period, s), ``n_agents``, ``n_dims``, ``reset(position)`` and
    ``step(command)``, each returning a :class:`Measurement` of shape (n_agents, n_dims).
:class:`BoundedPlant` (the workspace)
    ``workspace``: the box ``(low, high)``, m, that commands must stay in, or None for a plant
    that states it has none. The safety filter brakes for the box's walls; the robot server
    refuses to serve a plant that declares no box unless it is told ``workspace=None``.
:class:`PosePlant` (pose targets)
    ``n_joints`` and ``reset(position, orientations=None)``, ``step(command, orientations=None,
    joints=None)``: full tool poses and joint-space postures (protocol version 2).

:func:`check_plant` exercises a plant against the contract (as scikit-learn's
``check_estimator`` does for estimators) and raises :class:`PlantContractError` naming the first
violation; a driver author runs it before serving a driver.
"""

from __future__ import annotations

import inspect
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal, Protocol, TypeAlias, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._errors import InvalidInputError
from .validation import check_array, check_int

__all__ = ["POSE_DIMS", "WRENCH_DIMS", "BoundedPlant", "Measurement", "Plant",
           "PlantContractError", "PosePlant", "Workspace", "WorkspaceChoice", "check_plant",
           "plant_workspace", "resolve_workspace", "takes_poses"]

Workspace: TypeAlias = tuple[NDArray[np.float64], NDArray[np.float64]]
#: What a safety layer is told about the workspace: ``"plant"`` (the plant's declared box,
#: required), a box ``(low, high)`` in m, or None (no workspace limits, said explicitly).
WorkspaceChoice: TypeAlias = Workspace | tuple[ArrayLike, ArrayLike] | Literal["plant"] | None
POSE_DIMS = 7  # a pose: position (m) and unit quaternion (qw, qx, qy, qz)
WRENCH_DIMS = 6  # a wrench: force (N) and torque (N m), what a plant of poses measures

# Tolerance of a measurement's time against k * dt, s: the float rounding of k additions.
_TIME_TOLERANCE_S = 1e-9


class PlantContractError(InvalidInputError):
    """A plant that does not keep the :class:`Plant` contract (see :func:`check_plant`)."""


@dataclass(frozen=True)
class Measurement:
    """What a plant measured at time ``t``.

    Attributes
    ----------
    t : float
        Time since the plant's last reset, s.
    position : ndarray, shape (n_agents, n_dims)
        Measured task-space positions of the agents' end effectors, m (poses for a plant of
        poses, ``n_dims == 7``).
    force : ndarray, shape (n_agents, n_dims)
        Measured external force on each end effector, N (zeros where nothing touches); a plant
        of poses measures wrenches, shape (n_agents, 6), force N then torque N m.
    extra : mapping
        Plant-specific measurements (orientations, torques, contact flags, ...), by name.
    """

    t: float
    position: NDArray[np.float64]
    force: NDArray[np.float64]
    extra: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))


@runtime_checkable
class Plant(Protocol):
    """A system that executes position commands at a fixed control period.

    Attributes
    ----------
    dt : float
        Control period, s (0.005 s for the papers' 200 Hz skills).
    n_agents : int
        Number of agents (1 for environment contact, 2 for cooperative tasks).
    n_dims : int
        Task-space dimensions per agent (1 or 3 positions, 7 for poses).
    """

    dt: float
    n_agents: int
    n_dims: int

    def reset(self, position: NDArray[np.float64]) -> Measurement:
        """Place the agents at ``position`` (n_agents, n_dims), at rest, and measure (t = 0)."""
        ...

    def step(self, command: NDArray[np.float64]) -> Measurement:
        """Execute one control period towards ``command`` (n_agents, n_dims) and measure; a
        non-finite or misshapen command (or one outside the workspace) raises ValueError and
        changes nothing."""
        ...


@runtime_checkable
class BoundedPlant(Plant, Protocol):
    """A plant that declares the box its commands must stay in.

    Attributes
    ----------
    workspace : (low, high) or None
        Corners of the box, m, arrays broadcastable to (n_agents, n_dims) with low < high; None
        states that the plant has no workspace limits.
    """

    @property
    def workspace(self) -> Workspace | None: ...


@runtime_checkable
class PosePlant(Plant, Protocol):
    """A plant that also takes tool orientations and joint-space postures.

    Attributes
    ----------
    n_joints : int
        Joints of each arm (the width of joint targets and joint states).
    """

    @property
    def n_joints(self) -> int: ...

    def reset(self, position: NDArray[np.float64],
              orientations: NDArray[np.float64] | None = None) -> Measurement:
        """Place the tools at ``position`` with ``orientations`` (n_agents, 4), unit
        quaternions (qw, qx, qy, qz), world frame."""
        ...

    def step(self, command: NDArray[np.float64], orientations: NDArray[np.float64] | None = None,
             joints: NDArray[np.float64] | None = None) -> Measurement:
        """One period towards the poses; ``joints`` (n_agents, n_joints), rad, the posture."""
        ...


def takes_poses(plant: Any) -> bool:
    """Whether ``plant`` declares pose targets (:class:`PosePlant`): a positive int
    ``n_joints``."""
    n_joints = getattr(plant, "n_joints", None)
    return isinstance(n_joints, int) and not isinstance(n_joints, bool) and n_joints >= 1


def plant_workspace(plant: Any) -> Workspace | None:
    """The box ``plant`` declares (:class:`BoundedPlant`), (low, high) in its commanded axes,
    m, validated; None when it declares none (no ``workspace`` attribute, or None).

    Raises
    ------
    InvalidInputError
        When the declared box is not two finite arrays broadcastable to (n_agents, n_dims) with
        low < high.
    """
    box = getattr(plant, "workspace", None)
    if box is None:
        return None
    return _checked_box(f"{type(plant).__name__}.workspace", box, _shape(plant))


def resolve_workspace(plant: Any, workspace: WorkspaceChoice) -> Workspace | None:
    """The workspace a safety layer enforces for ``plant``, from what it was told.

    ``"plant"`` takes the plant's declared box and refuses a plant that declares none; a box
    ``(low, high)``, m, is used instead of the plant's; None runs without workspace limits.
    """
    if isinstance(workspace, str) and workspace == "plant":
        box = plant_workspace(plant)
        if box is None:
            raise InvalidInputError(
                f"plant {type(plant).__name__} declares no workspace, so no wall would be "
                "braked for: give workspace=(low, high) in m, or workspace=None to run without "
                "workspace limits")
        return box
    if workspace is None:
        return None
    if not isinstance(workspace, tuple):
        raise InvalidInputError(
            f"workspace must be 'plant', a (low, high) tuple in m, or None, got {workspace!r}")
    return _checked_box("workspace", workspace, _shape(plant))


def _shape(plant: Any) -> tuple[int, int] | None:
    n_agents, n_dims = getattr(plant, "n_agents", None), getattr(plant, "n_dims", None)
    if isinstance(n_agents, int) and isinstance(n_dims, int):
        return n_agents, n_dims
    return None


def _checked_box(name: str, box: Any, shape: tuple[int, int] | None) -> Workspace:
    if not isinstance(box, (tuple, list)) or len(box) != 2:
        raise InvalidInputError(f"{name} must be a (low, high) pair of arrays in m, got "
                                f"{type(box).__name__}")
    low, high = (check_array(f"{name} {end}", value) for end, value in zip(
        ("low", "high"), box, strict=True))
    try:
        if shape is not None:
            np.broadcast_to(low, shape)
            np.broadcast_to(high, shape)
        low_b, high_b = np.broadcast_arrays(low, high)
    except ValueError:
        raise InvalidInputError(
            f"{name} low and high must broadcast to (n_agents, n_dims) = {shape}, got shapes "
            f"{low.shape} and {high.shape}") from None
    if np.any(low_b >= high_b):
        raise InvalidInputError(f"{name} must have low < high, got {low.tolist()} and "
                                f"{high.tolist()}")
    return low, high


# -- the conformance check ---------------------------------------------------------------------
def check_plant(plant: Any, position: ArrayLike | None = None, *, n_steps: int = 3) -> None:
    """Exercise ``plant`` against the :class:`Plant` contract; raise on the first violation.

    In order: the attributes (``dt`` a finite number > 0, s; ``n_agents`` and ``n_dims``
    positive ints; callable ``reset`` and ``step``), the declared capabilities (a
    ``workspace`` box, validated; ``n_joints`` with ``reset``/``step`` taking
    ``orientations``/``joints``), then a run: ``reset(position)`` measures at t = 0 with
    finite arrays of shape (n_agents, n_dims) (a plant of poses measures wrenches, (n_agents,
    6)); ``n_steps`` steps to ``position`` each advance t by ``dt``; a non-finite command, a
    misshapen one and, with a workspace, one outside it raise ValueError and change nothing
    (the next step is still one ``dt`` on); ``dt`` stays what it was; a second reset starts
    again at t = 0.

    Parameters
    ----------
    plant : object
        The plant (a driver) to check. It is reset and stepped: run it on a simulated or a
        safely placed arm.
    position : array_like, shape (n_agents, n_dims), optional
        Where to reset and hold, m (default: the workspace's centre, or zeros without one).
    n_steps : int
        Control periods to step after the reset.

    Raises
    ------
    PlantContractError
        Naming the plant and the first violation.
    InvalidInputError
        For a ``position`` of the wrong shape or outside the plant's workspace.
    """
    n_steps = check_int("n_steps", n_steps, minimum=1, maximum=1000)
    name = type(plant).__name__
    shape = _check_attributes(name, plant)
    box = _check_capabilities(name, plant, shape)
    start = _start(position, shape, box)
    dt = float(plant.dt)
    measurement = _call(name, "reset(position)", plant.reset, start)
    _check_measurement(name, "reset(position)", measurement, shape, 0.0)
    t = 0.0
    for _ in range(n_steps):
        t += dt
        measurement = _call(name, "step(command)", plant.step, start)
        _check_measurement(name, "step(command)", measurement, shape, t)
    for label, bad in _bad_commands(start, box):
        _check_refused(name, plant, label, bad)
        t += dt
        measurement = _call(name, "step(command)", plant.step, start)
        _check_measurement(name, f"step(command) after the refused {label}", measurement,
                           shape, t)
    if plant.dt != dt:
        _fail(name, f"dt changed from {dt:g} s to {plant.dt!r} while running")
    measurement = _call(name, "a second reset(position)", plant.reset, start)
    _check_measurement(name, "a second reset(position)", measurement, shape, 0.0)


def _fail(name: str, what: str) -> None:
    raise PlantContractError(f"plant {name} violates the Plant contract: {what}")


def _check_attributes(name: str, plant: Any) -> tuple[int, int]:
    for attribute in ("dt", "n_agents", "n_dims", "reset", "step"):
        if not hasattr(plant, attribute):
            _fail(name, f"it has no {attribute!r}")
    for method in ("reset", "step"):
        if not callable(getattr(plant, method)):
            _fail(name, f"{method} is not callable")
    for attribute in ("n_agents", "n_dims"):
        value = getattr(plant, attribute)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            _fail(name, f"{attribute} must be an int >= 1, got {value!r}")
    dt = plant.dt
    if (isinstance(dt, bool) or not isinstance(dt, numbers.Real) or not math.isfinite(dt)
            or dt <= 0.0):
        _fail(name, f"dt must be a finite number > 0 (the control period, s), got {dt!r}")
    return plant.n_agents, plant.n_dims


def _check_capabilities(name: str, plant: Any, shape: tuple[int, int]) -> Workspace | None:
    try:
        box = plant_workspace(plant)
    except InvalidInputError as error:
        _fail(name, str(error))
    if hasattr(plant, "n_joints"):
        if not takes_poses(plant):
            _fail(name, f"n_joints must be an int >= 1, got {plant.n_joints!r}")
        for method, keywords in (("reset", ("orientations",)),
                                 ("step", ("orientations", "joints"))):
            missing = [k for k in keywords if not _takes(getattr(plant, method), k)]
            if missing:
                _fail(name, f"it declares n_joints (pose targets), but {method} takes no "
                            f"{', '.join(missing)}")
    return box


def _takes(method: Any, keyword: str) -> bool:
    try:
        parameters = inspect.signature(method).parameters
    except (TypeError, ValueError):  # not introspectable (a builtin): trust it
        return True
    return keyword in parameters or any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values())


def _start(position: ArrayLike | None, shape: tuple[int, int],
           box: Workspace | None) -> NDArray[np.float64]:
    if position is not None:
        start = check_array("position", position, shape=shape)
        if box is not None and np.any((start < box[0]) | (start > box[1])):
            raise InvalidInputError(f"position must be inside the plant's workspace "
                                    f"[{box[0].tolist()}, {box[1].tolist()}] m, got "
                                    f"{start.tolist()}")
        return start
    if box is None:
        return np.zeros(shape)
    return np.broadcast_to((box[0] + box[1]) / 2.0, shape).copy()


def _bad_commands(start: NDArray[np.float64], box: Workspace | None
                  ) -> list[tuple[str, NDArray[np.float64]]]:
    nan = start.copy()
    nan[0, 0] = np.nan
    bad = [("non-finite command (NaN)", nan),
           ("misshapen command", np.zeros((start.shape[0], start.shape[1] + 1)))]
    if box is not None:
        low, high = np.broadcast_arrays(*box)
        outside = start.copy()
        outside[0, 0] = np.broadcast_to(high + (high - low), start.shape)[0, 0]
        bad.append(("command outside the workspace", outside))
    return bad


def _check_refused(name: str, plant: Any, label: str, command: NDArray[np.float64]) -> None:
    try:
        plant.step(command)
    except ValueError:
        return
    except Exception as error:
        _fail(name, f"step refused a {label} with {type(error).__name__}, not a ValueError "
                    f"(such as comotion.InvalidInputError): {error}")
    _fail(name, f"step accepted a {label}: {command.tolist()}")


def _call(name: str, label: str, method: Any, argument: NDArray[np.float64]) -> Any:
    try:
        return method(argument.copy())
    except Exception as error:
        _fail(name, f"{label} raised {type(error).__name__}: {error}")


def _check_measurement(name: str, label: str, measurement: Any, shape: tuple[int, int],
                       t: float) -> None:
    if not isinstance(measurement, Measurement):
        _fail(name, f"{label} returned {type(measurement).__name__}, not a Measurement")
    forces = [shape, (shape[0], WRENCH_DIMS)] if shape[1] == POSE_DIMS else [shape]
    for field_name, shapes in (("position", [shape]), ("force", forces)):
        value = np.asarray(getattr(measurement, field_name))
        if value.shape not in shapes:
            _fail(name, f"{label} measured {field_name} of shape {value.shape}, expected "
                        f"{' or '.join(map(str, shapes))}")
        if not np.issubdtype(value.dtype, np.number) or not np.all(np.isfinite(value)):
            _fail(name, f"{label} measured a non-finite {field_name}")
    if not isinstance(measurement.extra, Mapping):
        _fail(name, f"{label} returned extra of type {type(measurement.extra).__name__}, not "
                    "a mapping")
    measured_t = measurement.t
    if isinstance(measured_t, bool) or not isinstance(measured_t, numbers.Real):
        _fail(name, f"{label} measured t = {measured_t!r}, not a number of seconds")
    if not abs(float(measured_t) - t) <= _TIME_TOLERANCE_S * max(1.0, t):
        _fail(name, f"{label} measured t = {float(measured_t):.9g} s, expected {t:.9g} s (t "
                    "restarts at 0 on reset and advances by dt each step)")
