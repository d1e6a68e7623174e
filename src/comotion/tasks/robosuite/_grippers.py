"""Grasp geometry of a robosuite gripper, measured from the live model, and a grasp chosen from it.

:func:`measure_gripper` closes a gripper in a scratch copy of the simulation (every joint but
the gripper's pinned where it is, the live episode untouched) and reads its finger pads in the
tool (grip site) frame along the way: the axis from one pad to the other, the gap between the
pads' inner faces, from open to where the fingers stop, and the pads' centre at every gap (the
fingers of a linkage gripper, the Robotiq's, swing up as they close). :func:`choose_grasp`
picks the first part of an object whose width the gripper can close on, and the tool offset
that puts the pads' centre, at that width, on the part's centre; a gripper that can hold no
part is refused with :class:`GraspGeometryError` naming it, its closing range and the parts.
The parts of robosuite's objects: :func:`pot_handle_parts` (TwoArmLift's pot) and
:func:`hammer_handle_part` (TwoArmHandover's hammer). :func:`object_boxes` reads an object's
collision boxes and :func:`clearance_height` the least tool height at which the open gripper
(its measured shape) passes over them.
"""

from __future__ import annotations

import copy
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any
from weakref import WeakKeyDictionary

import numpy as np
import pytransform3d.rotations as pr
from numpy.typing import NDArray

from ..._errors import InvalidInputError
from ...validation import check_array

__all__ = ["GraspChoice", "GraspGeometryError", "GraspPart", "GripperGeometry", "choose_grasp",
           "clearance_height", "hammer_handle_part", "measure_gripper", "object_boxes",
           "pad_gap", "pot_handle_parts"]

_SETTLE_S = 0.5          # after its commands reach their end, the fingers are given this, s
_MAX_PERIODS = 1000      # bound on the periods a gripper's commands take to reach their end
_SQUEEZE_M = 0.004       # the pads must be able to close this far past a part's faces, m
_CLEARANCE_M = 0.01      # and open this much wider than the part, m


_MEASURED: WeakKeyDictionary[Any, GripperGeometry] = WeakKeyDictionary()


class GraspGeometryError(InvalidInputError):
    """A gripper cannot hold any part of an object offered to it."""


@dataclass(frozen=True)
class GripperGeometry:
    """A parallel (or three-finger) gripper's pads, measured in its tool (grip site) frame.

    Attributes
    ----------
    gripper : str
        robosuite's gripper class, e.g. ``"Robotiq85Gripper"``.
    pad_axis : ndarray (3,)
        Unit vector in the tool frame from the left pad(s) to the right pad(s), open.
    widths_m : ndarray (n,)
        The gap between the pads' inner faces along ``pad_axis`` while closing in free space,
        from open (first) to where the fingers stopped (last), m.
    centres_m : ndarray (n, 3)
        The midpoint between the pads' inner faces at each of ``widths_m``, tool frame, m
        (z along the tool's approach: positive beyond the grip site).
    pad_height_m : float
        The pads' extent along the tool's z axis (the smallest of the pads'), m.
    closing_periods : int
        Control periods robosuite's commands take from open to closed (it ramps some grippers'
        commands: a grasp must be held at least this long, plus the fingers' travel).
    open_extent_m : ndarray (k, 2)
        The open gripper's shape: for each corner of its collision geoms' bounding boxes, its
        distance from the tool's z axis and how far it lies beyond the grip site along that
        axis (negative: above the grip site, towards the wrist), m. Its default, one corner
        at the grip site, describes a gripper with nothing around or beyond that point
        (:func:`measure_gripper` always measures it).
    """

    gripper: str
    pad_axis: NDArray[np.float64]
    widths_m: NDArray[np.float64]
    centres_m: NDArray[np.float64]
    pad_height_m: float
    closing_periods: int = 1
    open_extent_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros((1, 2)))

    @property
    def finger_depth_m(self) -> float:
        """How far the open fingers reach beyond the grip site along the tool's z axis, m."""
        return float(self.open_extent_m[:, 1].max())

    @property
    def open_width_m(self) -> float:
        """The gap between the pads' faces open, m."""
        return float(self.widths_m[0])

    @property
    def closed_width_m(self) -> float:
        """The gap between the pads' faces closed on nothing, m."""
        return float(self.widths_m[-1])

    def centre_at(self, width_m: float) -> NDArray[np.float64]:
        """The pads' midpoint (3,) in the tool frame when their faces are ``width_m`` apart, m
        (interpolated along the measured closing)."""
        order = np.argsort(self.widths_m)
        widths = self.widths_m[order]
        return np.array([np.interp(width_m, widths, self.centres_m[order, k])
                         for k in range(3)])


@dataclass(frozen=True)
class GraspPart:
    """A part of an object a gripper may close on, world frame.

    Attributes
    ----------
    name : str
        What it is, e.g. ``"handle bar"``.
    width_m : float
        Its width across the pads, m.
    centre : ndarray (3,)
        The point the pads' midpoint goes to, m.
    closing : ndarray (3,)
        Unit vector the pads close along (either sign).
    """

    name: str
    width_m: float
    centre: NDArray[np.float64]
    closing: NDArray[np.float64]


@dataclass(frozen=True)
class GraspChoice:
    """The part a gripper takes and its tool pose there.

    Attributes
    ----------
    part : GraspPart
        The part chosen.
    pose : ndarray (7,)
        The tool (grip site) pose, position m and unit quaternion (qw, qx, qy, qz), world
        frame: pointing along the approach, the pads closing along ``part.closing``, their
        midpoint at the part's width on ``part.centre``.
    """

    part: GraspPart
    pose: NDArray[np.float64]


def measure_gripper(plant: Any, arm: int) -> GripperGeometry:
    """The pad geometry of arm ``arm``'s gripper on ``plant`` (a :class:`~comotion.sim.
    robosuite.RobosuitePlant` after a reset), measured in a scratch copy of the simulation:
    the gripper told to open until it is open, then to close (its own commands, period by
    period, as robosuite's controller sends them) until it stops; the plant's state is not
    changed. Measured once per gripper (the result is kept with robosuite's gripper model).

    Raises
    ------
    InvalidInputError
        For an arm index outside the plant's arms, or a gripper without finger pads (robosuite's
        null gripper of TwoArmPegInHole).
    """
    if (isinstance(arm, bool) or not isinstance(arm, (int, np.integer))
            or not 0 <= arm < len(plant.env.robots)):
        raise InvalidInputError(
            f"arm must be an arm index 0 to {len(plant.env.robots) - 1}, got {arm!r}")
    gripper = plant.env.robots[arm].gripper["right"]
    known = _MEASURED.get(gripper)
    if known is None:
        known = _MEASURED[gripper] = _measure(plant, plant.env.robots[arm])
    return known


def _measure(plant: Any, robot: Any) -> GripperGeometry:
    """Open, then close, ``robot``'s gripper in a scratch copy of the plant's simulation."""
    import mujoco  # robosuite's own (the plant exists, so it is importable)

    gripper = robot.gripper["right"]
    model = plant.model
    pads = _pad_geoms(model, gripper, type(gripper).__name__)
    data = mujoco.MjData(model)
    mujoco.mj_copyData(data, model, plant.data)
    site = robot.eef_site_id["right"]
    drive = _Drive(mujoco, model, data, robot, plant.dt)
    drive.run(-1.0)
    axis = _axis(data, site, pads)
    corners = _tool_corners(model, data, site, [model.geom(g).id for g in gripper.contact_geoms])
    samples = [_sample(model, data, site, pads, axis)]
    samples += [_sample(model, data, site, pads, axis) for _ in drive.periods(1.0)]
    z = data.site_xmat[site].reshape(3, 3)[:, 2]
    height = 2.0 * min(_extent(model, data, g, z) for side in pads for g in side)
    return GripperGeometry(type(gripper).__name__, axis, np.array([s[0] for s in samples]),
                           np.array([s[1] for s in samples]), float(height),
                           _periods(gripper, 1.0),
                           np.column_stack([np.linalg.norm(corners[:, :2], axis=1),
                                            corners[:, 2]]))


class _Drive:
    """A scratch simulation driven period by period with the gripper's own commands, every
    joint but the gripper's pinned where it started."""

    def __init__(self, mujoco: Any, model: Any, data: Any, robot: Any, dt: float) -> None:
        self._mujoco, self._model, self._data, self._dt = mujoco, model, data, dt
        self._gripper = copy.copy(robot.gripper["right"])  # format_action keeps state
        self._actuators = robot._ref_joint_gripper_actuator_indexes["right"]
        self._pinned = _pinned(model, [model.joint(j).id for j in self._gripper.joints])
        self._q0 = data.qpos.copy()
        self._substeps = max(1, int(round(dt / model.opt.timestep)))
        data.ctrl[:] = 0.0

    def run(self, command: float) -> None:
        """Every period of :meth:`periods` (the gripper opened or closed to its end)."""
        deque(self.periods(command), maxlen=0)  # consumed for its effect on the simulation

    def periods(self, command: float) -> Iterator[None]:
        """Tell the gripper ``command`` (-1 open, +1 close) each period until its commands
        reach their end and ``_SETTLE_S`` more; yields after each period (forward computed)."""
        q, v = self._pinned
        n = _periods(self._gripper, command) + int(np.ceil(_SETTLE_S / self._dt))
        for _ in range(n):
            self._data.ctrl[self._actuators] = _control(self._model, self._gripper,
                                                        self._actuators, command)
            for _ in range(self._substeps):
                self._mujoco.mj_step(self._model, self._data)
                self._data.qpos[q] = self._q0[q]
                self._data.qvel[v] = 0.0
            self._mujoco.mj_forward(self._model, self._data)
            yield


def pad_gap(plant: Any, arm: int) -> float:
    """The gap between arm ``arm``'s pads' inner faces now, m, along its measured pad axis."""
    geometry = measure_gripper(plant, arm)
    robot = plant.env.robots[arm]
    pads = _pad_geoms(plant.model, robot.gripper["right"], geometry.gripper)
    return _sample(plant.model, plant.data, robot.eef_site_id["right"], pads,
                   geometry.pad_axis)[0]


def choose_grasp(geometry: GripperGeometry, parts: tuple[GraspPart, ...] | list[GraspPart],
                 approach: NDArray[np.float64], current: NDArray[np.float64]) -> GraspChoice:
    """The first of ``parts`` the gripper can hold (its pads open at least 1 cm wider than the
    part and close at least 4 mm narrower) and the tool pose that grasps it: the tool's z axis
    along ``approach`` (3,), the pads closing along the part's ``closing``, the fingers the way
    round nearer the ``current`` tool orientation (unit quaternion (4,)), the pads' midpoint at
    the part's width on its centre (so the pads, not the fingertips, meet it).

    Raises
    ------
    GraspGeometryError
        When it can hold none of them: the message names the gripper, its open and closed
        widths and every part's width.
    InvalidInputError
        For no parts, a part of non-positive width, a closing direction within 30 degrees of
        ``approach``, or a misshapen or zero ``approach`` or ``current``.
    """
    if not parts:
        raise InvalidInputError("parts must name at least one part to grasp")
    approach = check_array("approach", approach, shape=(3,))
    current = check_array("current", current, shape=(4,))
    if np.linalg.norm(approach) < 1e-9 or np.linalg.norm(current) < 1e-9:
        raise InvalidInputError("approach and current must be non-zero (a direction and a "
                                "unit quaternion)")
    current = current / np.linalg.norm(current)
    z = approach / np.linalg.norm(approach)
    for part in parts:
        if not np.isfinite(part.width_m) or part.width_m <= 0.0:
            raise InvalidInputError(
                f"part {part.name!r} must have a positive width, got {part.width_m!r} m")
        if np.linalg.norm(np.cross(z, part.closing)) < 0.5:
            raise InvalidInputError(
                f"part {part.name!r} closes along {np.round(part.closing, 3).tolist()}, within "
                f"30 degrees of the approach {np.round(z, 3).tolist()}")
    for part in parts:
        if (geometry.closed_width_m <= part.width_m - _SQUEEZE_M
                and geometry.open_width_m >= part.width_m + _CLEARANCE_M):
            rotation = _rotation(geometry.pad_axis, z, part.closing,
                                 pr.matrix_from_quaternion(current))
            position = part.centre - rotation @ geometry.centre_at(part.width_m)
            return GraspChoice(part, np.concatenate([position,
                                                     pr.quaternion_from_matrix(rotation)]))
    offered = ", ".join(f"{p.name} {1000 * p.width_m:.1f} mm" for p in parts)
    raise GraspGeometryError(
        f"the {geometry.gripper} cannot hold any part offered: its pads open to "
        f"{1000 * geometry.open_width_m:.1f} mm and close to {1000 * geometry.closed_width_m:.1f}"
        f" mm (a part must be at least {1000 * _SQUEEZE_M:.0f} mm wider than closed and "
        f"{1000 * _CLEARANCE_M:.0f} mm narrower than open); offered: {offered}")


def pot_handle_parts(plant: Any, handle: int) -> list[GraspPart]:
    """The parts of TwoArmLift's pot handle ``handle`` (0 or 1) a gripper may close on, read
    from the live model's geoms, pointing down onto them: the bar (across its thinner
    horizontal side), then the U's two side bars together, from outside.

    Raises
    ------
    InvalidInputError
        For a handle other than 0 or 1.
    """
    if isinstance(handle, bool) or handle not in (0, 1):
        raise InvalidInputError(f"handle must be 0 or 1, got {handle!r}")
    model, data = plant.model, plant.data
    names = getattr(plant.env.pot, f"handle{handle}_geoms")
    bar = model.geom(next(n for n in names if n.endswith("_c"))).id
    sides = [model.geom(n).id for n in names if not n.endswith("_c")]
    axes = data.geom_xmat[bar].reshape(3, 3)
    horizontal = [k for k in range(3) if abs(axes[2, k]) < 0.5]
    k = min(horizontal, key=lambda k: model.geom_size[bar, k])
    parts = [GraspPart("handle bar", 2.0 * float(model.geom_size[bar, k]),
                       data.geom_xpos[bar].copy(), axes[:, k].copy())]
    across = data.geom_xpos[sides[1]] - data.geom_xpos[sides[0]]
    closing = across / np.linalg.norm(across)
    width = (float(np.linalg.norm(across)) + _extent(model, data, sides[0], closing)
             + _extent(model, data, sides[1], closing))
    parts.append(GraspPart("handle's side bars, from outside", width,
                           0.5 * (data.geom_xpos[sides[0]] + data.geom_xpos[sides[1]]),
                           closing))
    return parts


def _rotation(pad_axis: NDArray[np.float64], approach: NDArray[np.float64],
              closing: NDArray[np.float64], current: NDArray[np.float64]) -> NDArray[np.float64]:
    """The tool rotation (world from tool) whose z axis is ``approach`` and whose pad axis
    (tool frame) lies along +-``closing`` (made perpendicular to ``approach``), the sign whose
    rotation is nearer ``current``."""
    x = closing - (closing @ approach) * approach
    x /= np.linalg.norm(x)
    f = pad_axis - pad_axis[2] * np.array([0.0, 0.0, 1.0])
    f /= np.linalg.norm(f)
    tool = np.column_stack([f, np.cross([0.0, 0.0, 1.0], f), [0.0, 0.0, 1.0]])
    options = []
    for sign in (1.0, -1.0):
        world = np.column_stack([sign * x, np.cross(approach, sign * x), approach])
        options.append(world @ tool.T)
    turns = [np.trace(current.T @ r) for r in options]  # larger trace: the smaller angle
    return options[int(np.argmax(turns))]


# -- the measurement's parts --------------------------------------------------------------------
def _pad_geoms(model: Any, gripper: Any, name: str) -> tuple[list[int], list[int]]:
    """The ids of the left and the right pad geoms (robosuite's grasp check's two groups)."""
    groups = gripper.important_geoms
    sides = [groups.get(side, []) for side in ("left_fingerpad", "right_fingerpad")]
    if not sides[0] or not sides[1]:
        raise InvalidInputError(f"the {name} has no finger pads to grasp with")
    return tuple([model.geom(g).id for g in side] for side in sides)  # type: ignore[return-value]


def _pinned(model: Any, free: list[int]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The qpos and qvel addresses of every joint not in ``free``."""
    q, v = [], []
    sizes = {0: (7, 6), 1: (4, 3), 2: (1, 1), 3: (1, 1)}  # free, ball, slide, hinge
    for j in range(model.njnt):
        if j in free:
            continue
        nq, nv = sizes[int(model.jnt_type[j])]
        q += range(model.jnt_qposadr[j], model.jnt_qposadr[j] + nq)
        v += range(model.jnt_dofadr[j], model.jnt_dofadr[j] + nv)
    return np.array(q, dtype=np.int64), np.array(v, dtype=np.int64)


def _periods(gripper: Any, command: float) -> int:
    """How many control periods the gripper's commands take to get from one end to the other
    when told ``command`` (-1 open, +1 close) each period (robosuite ramps some grippers)."""
    scratch = copy.copy(gripper)
    action = np.full(gripper.dof, -command)
    for _ in range(_MAX_PERIODS):
        scratch.format_action(action)
    last = np.asarray(scratch.format_action(action), dtype=float)
    for n in range(1, _MAX_PERIODS + 1):
        now = np.asarray(scratch.format_action(np.full(gripper.dof, command)), dtype=float)
        if n > 1 and np.array_equal(now, last):
            return n - 1
        last = now
    return _MAX_PERIODS


def _control(model: Any, gripper: Any, actuators: list[int], command: float
             ) -> NDArray[np.float64]:
    """The actuator controls of one period's command (-1 open, +1 close): the gripper's own
    ``format_action``, scaled to the actuators' control ranges as robosuite's gripper
    controller does."""
    formatted = np.asarray(gripper.format_action(np.full(gripper.dof, command)), dtype=float)
    ranges = model.actuator_ctrlrange[actuators]
    return 0.5 * (ranges[:, 1] + ranges[:, 0]) + 0.5 * (ranges[:, 1] - ranges[:, 0]) * formatted


def _extent(model: Any, data: Any, geom: int, direction: NDArray[np.float64]) -> float:
    """Half the extent of a geom's bounding box along a world ``direction`` (unit), m."""
    half = model.geom_aabb[geom, 3:]
    rotation = data.geom_xmat[geom].reshape(3, 3)
    return float(np.sum(np.abs(rotation.T @ direction) * half))


def _corners(model: Any, data: Any, geom: int) -> NDArray[np.float64]:
    """The eight corners (8, 3) of a geom's bounding box, world frame, m."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    local = model.geom_aabb[geom, :3] + signs * model.geom_aabb[geom, 3:]
    return data.geom_xpos[geom] + local @ data.geom_xmat[geom].reshape(3, 3).T


def _tool_corners(model: Any, data: Any, site: int, geoms: list[int]) -> NDArray[np.float64]:
    """The bounding-box corners (8 n, 3) of ``geoms`` in the tool (site) frame, m."""
    rotation = data.site_xmat[site].reshape(3, 3)
    world = np.concatenate([_corners(model, data, g) for g in geoms])
    return (world - data.site_xpos[site]) @ rotation


def _aabb_centre(model: Any, data: Any, geom: int) -> NDArray[np.float64]:
    """The world position of a geom's bounding-box centre, m."""
    return data.geom_xpos[geom] + data.geom_xmat[geom].reshape(3, 3) @ model.geom_aabb[geom, :3]


def _axis(data: Any, site: int, pads: tuple[list[int], list[int]]) -> NDArray[np.float64]:
    """The unit vector, tool frame, from the left pads' mean position to the right pads'."""
    left, right = (np.mean([data.geom_xpos[g] for g in side], axis=0) for side in pads)
    axis = data.site_xmat[site].reshape(3, 3).T @ (right - left)
    return axis / np.linalg.norm(axis)


def _sample(model: Any, data: Any, site: int, pads: tuple[list[int], list[int]],
            axis: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
    """The gap between the pads' inner faces along ``axis`` (m) and its midpoint (3,), tool
    frame."""
    rotation = data.site_xmat[site].reshape(3, 3)
    world_axis = rotation @ axis
    origin = data.site_xpos[site]
    faces = []
    for side, sign in zip(pads, (1.0, -1.0), strict=True):
        points = []
        for g in side:
            centre = _aabb_centre(model, data, g)
            points.append(centre + sign * _extent(model, data, g, world_axis) * world_axis)
        faces.append(np.mean(points, axis=0))
    width = float((faces[1] - faces[0]) @ world_axis)
    return width, rotation.T @ (0.5 * (faces[0] + faces[1]) - origin)


def hammer_handle_part(plant: Any, centre: NDArray[np.float64],
                       closing: NDArray[np.float64]) -> GraspPart:
    """TwoArmHandover's hammer handle as a part to close on at ``centre`` (3,), m, on its axis,
    the pads closing along ``closing`` (3,): its width across ``closing``, read from the live
    model's handle geom (a box or a cylinder).

    Raises
    ------
    InvalidInputError
        For a misshapen or zero ``centre`` or ``closing``.
    """
    centre = check_array("centre", centre, shape=(3,))
    closing = check_array("closing", closing, shape=(3,))
    size = float(np.linalg.norm(closing))
    if size < 1e-9:
        raise InvalidInputError("closing must be a non-zero direction")
    closing = closing / size
    geom = plant.model.geom(plant.env.hammer.handle_geoms[0]).id
    width = 2.0 * _extent(plant.model, plant.data, geom, closing)
    return GraspPart("hammer handle", width, centre.copy(), closing)


def object_boxes(plant: Any, obj: Any) -> NDArray[np.float64]:
    """The bounding boxes of a robosuite object's collision geoms (``obj.contact_geoms``) now:
    (n, 15) rows of centre (3), rotation (9, row-major, world from box) and half sizes (3), m."""
    model, data = plant.model, plant.data
    rows = []
    for name in obj.contact_geoms:
        g = model.geom(name).id
        rotation = data.geom_xmat[g].reshape(3, 3)
        rows.append(np.concatenate([_aabb_centre(model, data, g), rotation.ravel(),
                                    model.geom_aabb[g, 3:]]))
    return np.array(rows)


def clearance_height(geometry: GripperGeometry, start: NDArray[np.float64],
                     goal: NDArray[np.float64], boxes: NDArray[np.float64],
                     margin_m: float = 0.01, samples: int = 200) -> float:
    """The least tool height (world z, m) at which the open gripper, pointing down, passes at
    least ``margin_m`` above every box (:func:`object_boxes`) on a horizontal move of the tool
    from ``start`` (3,) to ``goal`` (3,) (their x, y; ``-inf`` when it passes over none).

    Each corner of the open gripper (``geometry.open_extent_m``) may be turned anywhere about
    the tool's axis on the way, so it sweeps a disc of its distance from the axis: where that
    disc, ``margin_m`` wider, overlaps a box's footprint, the corner must pass ``margin_m``
    above the box's top.
    """
    start = check_array("start", start, shape=(3,))
    goal = check_array("goal", goal, shape=(3,))
    boxes = check_array("boxes", boxes, shape=(None, 15))
    s = np.linspace(0.0, 1.0, samples + 1)
    path = start[:2] + s[:, None] * (goal[:2] - start[:2])
    radius, depth = geometry.open_extent_m.T
    height = -np.inf
    for box in boxes:
        centre, rotation, half = box[:3], box[3:12].reshape(3, 3), box[12:]
        top = centre[2] + float(np.abs(rotation[2]) @ half)
        local = (np.column_stack([path, np.full(len(path), centre[2])]) - centre) @ rotation
        outside = (local - np.clip(local, -half, half)) @ rotation.T
        nearest = float(np.linalg.norm(outside[:, :2], axis=1).min())
        over = radius + margin_m > nearest
        if over.any():
            height = max(height, top + margin_m + float(depth[over].max()))
    return height
