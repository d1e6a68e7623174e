"""TwoArmPegInHole: both arms bring peg and hole together by cooperative Cartesian DMPs.

Arm 0 holds the peg, arm 1 the plate with the square hole, both fixed in the hands from the
start. Each episode the skill reads the peg's and the hole's poses (the hole's with a drawn
perception error, :class:`PegInHoleParameters`), splits the motion that puts the peg's axis
through the hole's centre evenly between the arms (half the screw each, :func:`half_screw`) and
runs it in two parts: an approach to a stand-off before the hole (each arm a demonstrated move,
:class:`DemonstratedMove`), then the insertion along the hole's normal by a
:class:`comotion.coupling.CooperativePoseDMP` coupled through the wrenches measured on peg and
plate (:class:`HeldObjectWrenches`), ``C = c (W_peg - W_plate) + F_c``: a contact moves both
tools apart along it and turns them against its torque, and with ``learner="ilc"``
:class:`comotion.coupling.CouplingILC` learns F_c from episode to episode. After it the depth
is checked by robosuite's own ``t`` on the observed poses, and a peg short of it is advanced
further or, with its tip blocked on the plate, the hole searched for (:class:`HoleSearch`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from ..._errors import InvalidInputError
from ...coupling import CooperativePoseDMP, CouplingILC, MeasuredForce
from ...plant import Measurement
from ...validation import check_array, check_number
from ._contact import HeldObjectWrenches
from ._frames import frame_to_pose, half_screw, inverse, pose_to_frame
from ._hole_search import HoleSearch, HoleSearcher
from ._scoring import EpisodeTrace
from ._skills import (
    DemonstratedMove,
    ObjectFrame,
    Phase,
    PhaseSequencer,
    check_period,
    check_skill,
    demo_line,
    follow,
    hold,
    pose_measurement,
    run_coupled_epoch,
    steps_in,
)

__all__ = ["PegInHoleParameters", "PegInHoleSkill", "UnreachableGoalError", "check_reachable",
           "peg_in_hole_skill"]

# The centre of the plate's square hole (0.1 m wide) in the plate body's frame, m (robosuite's
# plate-with-hole.xml; its success check measures from (0.1, 0, 0)).
HOLE_CENTRE = np.array([0.11, 0.0, 0.0])
HOLE_HALF_WIDTH = 0.05  # m, across the square hole both ways
PLATE_HALF_THICKNESS = 0.01  # m
_HELD = ("peg_main", "hole_main")
# An insertion without contact has a nearly zero wrench error; the ILC's divergence stop
# compares later epochs with the first, so it allows more than its default factor.
DIVERGENCE_FACTOR = 1e4  # the bodies robosuite fixes to arm 0's and arm 1's hands


class UnreachableGoalError(InvalidInputError):
    """A skill's next goal lies outside the plant's workspace (the episode ends there)."""


def check_reachable(plant: Any, poses: NDArray[np.float64], phase: str) -> None:
    """Raise :class:`UnreachableGoalError` naming ``phase`` when a tool position of ``poses`` (2, 7)
    lies outside ``plant.workspace`` (low, high), m."""
    box = getattr(plant, "workspace", None)
    if box is None:
        return
    low, high = (np.broadcast_to(np.asarray(b, dtype=float), (len(poses), 3)) for b in box)
    outside = np.any((poses[:, :3] < low) | (poses[:, :3] > high), axis=1)
    if np.any(outside):
        raise UnreachableGoalError(f"{phase}: goal of arm {int(np.argmax(outside))} outside the "
                          "workspace")


@dataclass(frozen=True)
class PegInHoleParameters:
    """The peg-in-hole skill's demonstration, coupling and perception error.

    Attributes
    ----------
    settle_s, approach_s, insert_s, hold_s : float
        Durations, s: holding still at the start, the approach, the insertion (the DMP's
        execution time) and the time after it within the same coupled epoch (the DMP
        converging).
    standoff_m : float
        Distance of the peg's centre before the plate along the hole's normal after the
        approach, m (robosuite's peg is 0.26 m long, so its tip stops 0.07 m short).
    c : float
        Translational coupling gain, m/N (0 with ``learner="none"``).
    c_rotation : float
        Rotational coupling gain, rad/(N m).
    ilc_q, ilc_l : float
        The ILC's filter Q and learning gain L.
    hole_noise_m : float
        Standard deviation of the error of the observed hole position, per axis, m.
    hole_tilt_rad : float
        Standard deviation of the observed hole orientation's error, per axis, rad.
    hole_bias_m : tuple of 3 float
        A fixed error of the observed hole position in the plate's frame, m (a calibration
        error; added to the drawn one).
    search : HoleSearch
        The depth check after the insertion and the search for the hole when the tip lands
        on the plate.
    """

    settle_s: float = 0.25
    approach_s: float = 3.0
    insert_s: float = 2.5
    hold_s: float = 1.25
    standoff_m: float = 0.20
    c: float = 0.004
    c_rotation: float = 0.02
    ilc_q: float = 0.99
    ilc_l: float = 0.5
    hole_noise_m: float = 0.015
    hole_tilt_rad: float = 0.03
    hole_bias_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    search: HoleSearch = field(default_factory=HoleSearch)

    def __post_init__(self) -> None:
        check_array("hole_bias_m", self.hole_bias_m, shape=(3,))
        if not isinstance(self.search, HoleSearch):
            raise InvalidInputError(f"search must be a HoleSearch, got "
                                    f"{type(self.search).__name__}")
        for name in ("settle_s", "approach_s", "insert_s", "hold_s", "standoff_m"):
            check_number(name, getattr(self, name), minimum=0.0, exclusive_minimum=True)
        for name in ("c", "c_rotation", "ilc_l", "hole_noise_m", "hole_tilt_rad"):
            check_number(name, getattr(self, name), minimum=0.0)
        check_number("ilc_q", self.ilc_q, minimum=0.0, maximum=1.0, exclusive_minimum=True)


class PegInHoleSkill:
    """The TwoArmPegInHole skill (see the module); ``learner`` is ``none``, ``coupled`` or
    ``ilc``; ``seed`` seeds the perception error.

    Attributes
    ----------
    phases_ : list of str
        Per episode, the last phase begun (``"insert"`` when the insertion needed no more, else
        ``"deepen"`` or the search's last, :class:`HoleSearch`); an episode whose next goal lies
        outside the plant's workspace ends with that goal's message.
    phase_names_ : list of list of str
        Per episode, the phases begun, in order.
    searches_ : list of (str, int)
        Per episode that reached the insertion's end, how the depth check and search ended
        (``"inserted"``: deep enough at once, ``"deepened"``, ``"found"``, ``"gave up"``) and
        the tries the search took.
    geometry_ : list of dict
        Per episode, robosuite's measure of the insertion at its end: ``t`` (m, the hole's
        centre along the peg's axis from the peg's centre), ``d`` (m, the hole's centre from
        the axis), ``cos`` (of the angle between the axis and the hole's normal); success
        needs ``d < 0.06``, ``-0.12 <= t <= 0.14`` and ``cos > 0.95``.
    """

    def __init__(self, learner: str, dt: float, seed: int = 0,
                 parameters: PegInHoleParameters | None = None) -> None:
        learner, dt = check_skill(learner, dt)
        self.learner = learner
        self.parameters = p = parameters or PegInHoleParameters()
        self.dt = dt
        self.rng = np.random.default_rng(seed)
        self._approach = DemonstratedMove(demo_line(0.3, steps_in(p.approach_s, dt) + 1),
                                          p.approach_s, dt)
        # in the insertion frame (x along the insertion) the peg moves +x, the plate -x
        insert = [DemonstratedMove(demo_line(sign * p.standoff_m / 2.0,
                                              steps_in(p.insert_s, dt) + 1), p.insert_s, dt).dmp
                  for sign in (1.0, -1.0)]
        coupled = learner != "none"
        self.coupled = CooperativePoseDMP(
            insert, MeasuredForce(2, 6), c=p.c if coupled else 0.0,
            c_rotation=p.c_rotation if coupled else 0.0, epoch_time=p.insert_s + p.hold_s)
        self.ilc = (CouplingILC(self.coupled, q=p.ilc_q, l=p.ilc_l,
                                divergence_factor=DIVERGENCE_FACTOR)
                    if learner == "ilc" else None)
        self.geometry_: list[dict[str, float]] = []
        self.phases_: list[str] = []
        self.searches_: list[tuple[str, int]] = []
        self.phase_names_: list[list[str]] = []

    def run_episode(self, plant: Any, on_step: Callable[[Measurement], None] | None = None
                    ) -> EpisodeTrace:
        """One episode from ``plant.new_episode()``: settle, approach, insert (coupled)."""
        check_period(self.dt, plant)
        plant = HeldObjectWrenches(plant, _HELD)
        sequencer = PhaseSequencer(plant, on_step)
        m = sequencer.start(plant.new_episode())
        try:
            self._sequence(plant, sequencer, m)
            self.phases_.append(sequencer.last_phase)
        except UnreachableGoalError as stop:
            self.phases_.append(str(stop))
        self.phase_names_.append(list(sequencer.phase_starts))
        t, d, cos = plant.env._compute_orientation()
        geometry = {"t": float(t), "d": float(d), "cos": float(cos)}
        self.geometry_.append(geometry)
        return sequencer.trace(plant.success(), task_measures=geometry)

    def _sequence(self, plant: Any, sequencer: PhaseSequencer, m: Measurement) -> None:
        p = self.parameters
        start = pose_measurement(m).position
        m = sequencer.run(Phase("settle", steps_in(p.settle_s, self.dt), hold(start)), m)
        clear, standoff, inserted, frame, centre = self._goals(pose_measurement(m))
        for name, goal in (("clear", clear), ("approach", standoff), ("insert", inserted)):
            check_reachable(plant, goal, name)
        for name, goal in (("clear", clear), ("approach", standoff)):
            start = pose_measurement(m).position
            path = np.stack([self._approach.generalise(start[i], goal[i]) for i in range(2)],
                            axis=1)
            m = sequencer.run(Phase(name, len(path) - 1, follow(path)), m)
            m = sequencer.run(Phase(f"{name} hold", steps_in(p.settle_s, self.dt), hold(goal)),
                              m)
        m = self._insert(sequencer, m, frame, frame.poses_in(standoff),
                         frame.poses_in(inserted))
        radius, half_length = _peg_size(plant)
        searcher = HoleSearcher(p.search, frame, frame.poses_in(inserted), centre, radius,
                                half_length, HOLE_HALF_WIDTH - radius,
                                half_length + PLATE_HALF_THICKNESS, self.dt,
                                lambda poses, name: check_reachable(plant, poses, name))
        searcher.run(sequencer, m)
        self.searches_.append((searcher.outcome_, searcher.tries_))

    def _goals(self, m: Measurement) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                              NDArray[np.float64], ObjectFrame,
                                              NDArray[np.float64]]:
        """Tool poses (2, 7) clear of the plate (the peg turned, out of the plate's plane
        beside it), at the stand-off (before the hole) and inserted, from the observed poses;
        the insertion frame (at the peg's inserted position, x along the insertion); the
        perceived hole centre's frame in arm 1's tool frame."""
        p = self.parameters
        tools = [pose_to_frame(pose) for pose in m.position]
        peg = pose_to_frame(m.extra["objects"]["peg"])
        plate = _perceived(pose_to_frame(m.extra["objects"]["hole"]), p, self.rng)
        centre = plate.copy()
        centre[:3, 3] = plate[:3, 3] + plate[:3, :3] @ HOLE_CENTRE
        peg_in_tool, centre_in_tool = inverse(tools[0]) @ peg, inverse(tools[1]) @ centre
        beside = inverse(centre)[:3, :3] @ (peg[:3, 3] - centre[:3, 3])
        beside[2] = 0.0  # where the peg is in the plate's plane, in the plate's frame
        goals, along = [], np.zeros(3)
        for lateral in (beside, None):
            half = half_screw(_peg_target(peg, centre, p.standoff_m, lateral) @ inverse(peg))
            goals.append(np.array([
                frame_to_pose(half @ peg @ inverse(peg_in_tool)),
                frame_to_pose(inverse(half) @ centre @ inverse(centre_in_tool))]))
            along = (inverse(half) @ centre)[:3, 3] - (half @ peg)[:3, 3]
        # inserted: each tool the stand-off's half of the remaining way along the hole's normal
        along /= np.linalg.norm(along)
        inserted = goals[1].copy()
        inserted[0, :3] += along * p.standoff_m / 2.0
        inserted[1, :3] -= along * p.standoff_m / 2.0
        return (goals[0], goals[1], inserted,
                ObjectFrame(inserted[0, :3].copy(), _frame_along(along)), centre_in_tool)

    def _insert(self, sequencer: PhaseSequencer, m: Measurement, frame: ObjectFrame,
                standoff: NDArray[np.float64], inserted: NDArray[np.float64]) -> Measurement:
        """The coupled insertion in the insertion frame (tool poses given in it)."""
        for dmp, start, goal in zip(self.coupled.dmps, standoff, inserted, strict=True):
            dmp.start_y, dmp.start_yd, dmp.goal_y = start, np.zeros(6), goal
        return run_coupled_epoch(sequencer, "insert", self.coupled, self.ilc,
                                 lambda measurement: frame.measurement_in(
                                     pose_measurement(measurement)),
                                 frame.poses_out, m)


def peg_in_hole_skill(config: Any) -> PegInHoleSkill:
    """The TwoArmPegInHole skill of a :class:`SkillConfig` (control period 0.05 s, robosuite's
    20 Hz; the perception error seeded by ``config.seed``)."""
    return PegInHoleSkill(config.learner, 0.05, seed=config.seed)


def _peg_size(plant: Any) -> tuple[float, float]:
    """The peg's radius (robosuite draws it when it builds the model, once per plant) and half
    length, m: its cylinder's size."""
    model = plant.model
    body = model.body(_HELD[0]).id
    geom = next(g for g in range(model.ngeom) if model.geom_bodyid[g] == body)
    return float(model.geom_size[geom][0]), float(model.geom_size[geom][1])


def _perceived(plate: NDArray[np.float64], p: PegInHoleParameters,
               rng: np.random.Generator) -> NDArray[np.float64]:
    """The plate's pose as perceived: robosuite's exact pose with a drawn error."""
    seen = plate.copy()
    seen[:3, 3] += rng.normal(0.0, p.hole_noise_m, 3) + plate[:3, :3] @ np.asarray(
        p.hole_bias_m)
    tilt = Rotation.from_rotvec(rng.normal(0.0, p.hole_tilt_rad, 3)).as_matrix()
    seen[:3, :3] = tilt @ plate[:3, :3]
    return seen


def _peg_target(peg: NDArray[np.float64], centre: NDArray[np.float64], offset: float,
                lateral: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """Where the peg frame must be for its axis to run through the hole's centre along the
    hole's normal, its centre ``offset`` m before the plate (on the side it is on), or
    parallel to that axis through ``lateral`` (3,), m in the hole's frame, beside the hole."""
    axis, normal = peg[:3, 2], centre[:3, 2]
    # the peg comes in from the side of the plate it is on
    direction = -normal if (peg[:3, 3] - centre[:3, 3]) @ normal > 0.0 else normal
    align = Rotation.align_vectors([direction], [axis])[0].as_matrix()
    target = np.eye(4)
    target[:3, :3] = align @ peg[:3, :3]
    target[:3, 3] = centre[:3, 3] - direction * offset
    if lateral is not None:
        target[:3, 3] += centre[:3, :3] @ lateral
    return target


def _frame_along(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """A rotation matrix whose x axis is along ``x``."""
    x = x / np.linalg.norm(x)
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    y = np.cross(helper, x)
    y /= np.linalg.norm(y)
    return np.column_stack([x, y, np.cross(x, y)])


