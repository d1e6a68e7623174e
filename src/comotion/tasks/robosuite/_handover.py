"""TwoArmHandover: arm 0 picks the hammer up, both arms meet, arm 1 takes it, arm 0 lets go.

A phase sequence (:class:`PhaseSequencer`): reach (arm 0 above the handle by the head, then
down), grasp (arm 0 closes), lift (the hammer raised straight up to the meeting height), turn
(in place about the vertical, so that its free handle end points at arm 1, the orientation
slerped by the move's minimum-jerk profile), carry (to the meeting point), meet (arm 1 comes
in along the handle, end on, pitched down), grasp (arm 1 closes: both hold the hammer), hold
(the double hold), release (arm 0 opens and backs off upwards). Each grasp puts the pads'
midpoint on the handle's axis, from the arm's gripper measured in the live model
(:func:`measure_gripper`, :func:`choose_grasp`); a gripper that cannot hold the handle is
refused before anything moves. Each grasp is checked by robosuite's own grasp check; a failed
one is retried a bounded number of times (the gripper opened, backed off, the hammer measured
again), each try's phases named with its number (``"handover grasp 2"``). Every move is a
demonstrated minimum-jerk line (:class:`DemonstratedMove`) generalised to the phase's start and
goal, held after it until the moved tools arrive. During the double hold
the arms are a :class:`comotion.coupling.CooperativePoseDMP` coupled through the horizontal
wrist forces, the squeeze or pull through the hammer (its weight, shared unequally because the
head is heavy, loads the vertical); with ``learner="ilc"`` G's ILC learns F_c from episode to
episode.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import pytransform3d.rotations as pr
from numpy.typing import NDArray

from ...coupling import CooperativePoseDMP, CouplingILC, MeasuredForce
from ...dmp import CartesianDMP
from ...plant import Measurement
from ...validation import check_int, check_number
from ._frames import frame, frame_to_pose, pose_to_frame
from ._grippers import GraspPart, choose_grasp, hammer_handle_part, measure_gripper
from ._peg_in_hole import (
    DIVERGENCE_FACTOR,
    UnreachableGoalError,
    check_reachable,
)
from ._scoring import EpisodeTrace
from ._skills import (
    DemonstratedMove,
    Phase,
    PhaseSequencer,
    check_period,
    check_skill,
    demo_line,
    follow,
    hold,
    minimum_jerk,
    pose_measurement,
    run_coupled_epoch,
    steps_in,
)

__all__ = ["HandoverParameters", "HandoverSkill", "handover_skill"]

DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class HandoverParameters:
    """The handover skill's geometry, timing and coupling.

    Attributes
    ----------
    move_s : float
        Duration of each move, s.
    settle_s : float
        Holding still after each move and at the start, s.
    arrive_s : float
        How much longer a hold after a move lasts at most while a moved tool is still more
        than ``arrive_m`` or ``arrive_rad`` from its goal, s (an arm whose controller lags, a
        Sawyer's, arrives before its gripper closes or the next move starts from it).
    arrive_m : float
        A moved tool within this of its goal position (and ``arrive_rad`` of its goal
        orientation) has arrived, m.
    arrive_rad : float
        A moved tool's largest orientation error to have arrived, rad (the turn in place ends
        where a lagging wrist has followed it).
    grasp_s : float
        Time a gripper is given to close or open, s.
    hold_s : float
        Duration of the double hold (both arms holding, the coupling acting), s.
    above_m : float
        Height of arm 0's pre-grasp pose above its grasp, m.
    lift_m : float
        Height of the meeting point above the table, m.
    head_gap_m : float
        Distance of arm 0's grasp from the handle's end at the head, m.
    end_depth_m : float
        How far arm 1's grip site reaches in from the handle's free end, m.
    before_m : float
        Distance along the handle of arm 1's pose before its grasp, m.
    pitch_rad : float
        Angle below the horizontal at which arm 1's tool points along the handle, rad.
    back_off_m : float
        How far arm 0 backs off upwards after letting go, m.
    tries : int
        Attempts at each arm's grasp (arm 0's pick and lift, arm 1's handover grasp).
    c : float
        Force-coupling gain, m/N (0 with ``learner="none"``).
    ilc_q, ilc_l : float
        The ILC's filter Q and learning gain L.
    """

    move_s: float = 2.0
    settle_s: float = 0.15
    arrive_s: float = 1.0
    arrive_m: float = 0.005
    arrive_rad: float = float(np.radians(3.0))
    grasp_s: float = 0.6
    hold_s: float = 2.0
    above_m: float = 0.10
    lift_m: float = 0.25
    head_gap_m: float = 0.03
    end_depth_m: float = 0.035
    before_m: float = 0.12
    pitch_rad: float = float(np.radians(45.0))
    back_off_m: float = 0.12
    tries: int = 3
    c: float = 0.002
    ilc_q: float = 0.99
    ilc_l: float = 0.5

    def __post_init__(self) -> None:
        for name in ("move_s", "settle_s", "arrive_m", "arrive_rad", "grasp_s", "hold_s",
                     "above_m", "lift_m", "head_gap_m", "end_depth_m", "before_m", "back_off_m"):
            check_number(name, getattr(self, name), minimum=0.0, exclusive_minimum=True)
        check_number("arrive_s", self.arrive_s, minimum=0.0)
        check_number("pitch_rad", self.pitch_rad, minimum=0.0, maximum=np.pi / 2)
        check_int("tries", self.tries, minimum=1, maximum=10)
        for name in ("c", "ilc_l"):
            check_number(name, getattr(self, name), minimum=0.0)
        check_number("ilc_q", self.ilc_q, minimum=0.0, maximum=1.0, exclusive_minimum=True)


class HandoverSkill:
    """The TwoArmHandover skill (see the module); ``learner`` is ``none``, ``coupled`` or
    ``ilc``.

    Attributes
    ----------
    phases_ : list of str
        Per episode, how it ended: ``"release"`` when the sequence ran through, ``"lift"``
        when every try of arm 0's pick failed, ``"meet"`` when every try of arm 1's grasp
        did, else the unreachable goal's message. (The episode's last phase begun, numbered
        by try, is in its trace's ``last_phase``.)
    phase_names_ : list of list of str
        Per episode, the phases begun, in order.
    phase_starts_ : list of dict
        Per episode, each phase's first row in the episode's trace (by name).
    """

    def __init__(self, learner: str, dt: float, parameters: HandoverParameters | None = None
                 ) -> None:
        learner, dt = check_skill(learner, dt)
        self.learner = learner
        self.parameters = p = parameters or HandoverParameters()
        self.dt = dt
        self._move = DemonstratedMove(demo_line(0.3, steps_in(p.move_s, dt) + 1), p.move_s, dt)
        # holding still: no forcing term (this DMP's forcing is not scaled by goal - start,
        # so a demonstrated move's weights would carry the tools away and back)
        holding = [CartesianDMP(execution_time=p.hold_s, dt=dt) for _ in range(2)]
        c = 0.0 if learner == "none" else p.c
        self.coupled = CooperativePoseDMP(holding, MeasuredForce(2, 6), c=c, c_rotation=0.0)
        self.ilc = (CouplingILC(self.coupled, q=p.ilc_q, l=p.ilc_l,
                                divergence_factor=DIVERGENCE_FACTOR)
                    if learner == "ilc" else None)
        self.phases_: list[str] = []
        self.phase_names_: list[list[str]] = []
        self.phase_starts_: list[dict[str, int]] = []

    def run_episode(self, plant: Any, on_step: Callable[[Measurement], None] | None = None
                    ) -> EpisodeTrace:
        """One episode from ``plant.new_episode()`` (see the module for the phases); an
        episode whose next goal lies outside the plant's workspace, or whose grasps failed in
        every try, ends there (a failure, how in :attr:`phases_`)."""
        check_period(self.dt, plant)
        self._plant = plant
        sequencer = PhaseSequencer(plant, on_step)
        m = sequencer.start(plant.new_episode())
        self._grippers = [measure_gripper(plant, arm) for arm in range(2)]
        self._check_grippers(m)
        try:
            self.phases_.append(self._sequence(sequencer, m))
        except UnreachableGoalError as stop:
            self.phases_.append(str(stop))
        self.phase_names_.append(list(sequencer.phase_starts))
        self.phase_starts_.append(dict(sequencer.phase_starts))
        return sequencer.trace(plant.success())

    def _check_grippers(self, m: Measurement) -> None:
        """Refuse (:class:`GraspGeometryError`) a gripper that cannot hold the handle, before
        anything moves: each arm's grasp chosen on the hammer as it lies."""
        self._home = pose_to_frame(self._poses(m)[0])[:3, :3]
        for arm, (part, approach) in enumerate((self._arm0_part(), self._arm1_part())):
            choose_grasp(self._grippers[arm], [part], approach, self._poses(m)[arm, 3:])

    def _sequence(self, sequencer: PhaseSequencer, m: Measurement) -> str:
        """The phases; returns how the episode ended (see :attr:`phases_`)."""
        p, dt = self.parameters, self.dt
        m = self._moves(sequencer, m, "settle", {})
        m, held = self._pick(sequencer, m)
        if not held:
            return "lift"
        m, held = self._take(sequencer, m)
        if not held:
            return "meet"
        m = self._double_hold(sequencer, m)
        m = sequencer.run(Phase("release", steps_in(p.grasp_s, dt), hold(self._poses(m)),
                                grip=(False, True)), m)
        self._moves(sequencer, m, "back off", {0: self._raised_by(m, 0, p.back_off_m)})
        return "release"

    def _pick(self, sequencer: PhaseSequencer, m: Measurement) -> tuple[Measurement, bool]:
        """Arm 0 picks the hammer up and brings it to the meeting point, up to ``tries``
        times; whether it holds the hammer at the end."""
        p, dt, plant = self.parameters, self.dt, self._plant
        geoms = plant.env.hammer.contact_geoms
        for attempt in range(1, p.tries + 1):
            grasp0 = self._arm0_grasp(m)
            above = grasp0.copy()
            above[2] += p.above_m
            m = self._moves(sequencer, m, _named("reach", attempt), {0: above})
            m = self._moves(sequencer, m, _named("descend", attempt), {0: grasp0})
            m = sequencer.run(Phase(_named("grasp", attempt), steps_in(p.grasp_s, dt),
                                    hold(self._poses(m)), grip=(True, False)), m)
            failed = _named("grasp", attempt)
            if _holds(plant, 0, geoms):
                m = self._moves(sequencer, m, _named("lift", attempt), {0: self._raised(m)})
                in_place = np.concatenate([self._poses(m)[0, :3], self._turned(m)[3:]])
                m = self._moves(sequencer, m, _named("turn", attempt), {0: in_place},
                                turn=True)
                failed = _named("carry", attempt)
                m = self._moves(sequencer, m, failed, {0: self._turned(m)})
                if _holds(plant, 0, geoms):
                    return m, True
            m = self._let_go(sequencer, m, 0, failed, self._raised_by(m, 0, p.above_m))
        return m, False

    def _take(self, sequencer: PhaseSequencer, m: Measurement) -> tuple[Measurement, bool]:
        """Arm 1 grasps the handle's free end, up to ``tries`` times, each from the hammer
        measured anew while arm 0 still holds it; whether arm 1 holds the handle at the end."""
        p, dt, plant = self.parameters, self.dt, self._plant
        for attempt in range(1, p.tries + 1):
            if not _holds(plant, 0, plant.env.hammer.contact_geoms):
                break  # a failed try knocked the hammer out of arm 0's hand
            before, grasp1 = self._arm1_grasp(m)
            m = self._moves(sequencer, m, _named("meet", attempt), {1: before})
            m = self._moves(sequencer, m, _named("approach", attempt), {1: grasp1})
            name = _named("handover grasp", attempt)
            m = sequencer.run(Phase(name, steps_in(p.grasp_s, dt), hold(self._poses(m)),
                                    grip=(True, True)), m)
            if _holds(plant, 1, plant.env.hammer.handle_geoms):
                return m, True
            m = self._let_go(sequencer, m, 1, name, before)
        return m, False

    def _let_go(self, sequencer: PhaseSequencer, m: Measurement, arm: int, failed: str,
                away: NDArray[np.float64]) -> Measurement:
        """Arm ``arm`` opens its gripper and backs off to ``away`` after the failed grasp
        phase ``failed`` (the other arm keeps its grip)."""
        grip = (False, False) if arm == 0 else (True, False)
        m = sequencer.run(Phase(f"open after {failed}", steps_in(self.parameters.grasp_s,
                                                                 self.dt),
                                hold(self._poses(m)), grip=grip), m)
        return self._moves(sequencer, m, f"back away after {failed}", {arm: away})

    def _raised_by(self, m: Measurement, arm: int, height_m: float) -> NDArray[np.float64]:
        """Arm ``arm``'s tool pose ``height_m`` above where it is."""
        pose = self._poses(m)[arm].copy()
        pose[2] += height_m
        return pose

    # -- where the tools go --------------------------------------------------------------
    @staticmethod
    def _poses(m: Measurement) -> NDArray[np.float64]:
        return pose_measurement(m).position

    def _hammer(self) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """The handle's centre (3,), its axis pointing at the head (3,) and half length, m."""
        model, data, env = self._plant.model, self._plant.data, self._plant.env
        centre = data.geom_xpos[env.hammer_handle_geom_id].copy()
        axis = data.geom_xmat[env.hammer_handle_geom_id].reshape(3, 3)[:, 2].copy()
        head = data.geom_xpos[model.geom(env.hammer.head_geoms[0]).id]
        if (head - centre) @ axis < 0.0:
            axis = -axis
        return centre, axis, env.hammer.handle_length / 2.0

    def _arm0_grasp(self, m: Measurement) -> NDArray[np.float64]:
        """Arm 0's tool pose on the handle by the head, top down, the pads closing across the
        handle with their midpoint on its axis (:func:`choose_grasp` on the measured gripper):
        of the two (the fingers either way round), the one whose wrist turns least from the
        episode's start, both at the grasp and after the turn towards arm 1 (the turn taken
        the short way, up to half a revolution, so the yaw is counted unwrapped)."""
        part, _ = self._arm0_part()
        now = self._poses(m)
        turn = self._turn(now[1, :2] - part.centre[:2], self._hammer()[1])
        options = [choose_grasp(self._grippers[0], [part], DOWN,
                                pr.quaternion_from_matrix(_yaw(angle) @ self._home)).pose
                   for angle in (0.0, np.pi)]
        yaws = [_yaw_of(pose_to_frame(g)[:3, :3] @ self._home.T) for g in options]
        cost = [max(abs(y), abs(y + turn)) for y in yaws]
        return options[int(np.argmin(cost))]

    @staticmethod
    def _turn(towards: NDArray[np.float64], axis: NDArray[np.float64]) -> float:
        """The turn about the vertical (rad) that points the handle's free end (against
        ``axis``) along ``towards`` (2,)."""
        free = -axis[:2]
        angle = np.arctan2(towards[1], towards[0]) - np.arctan2(free[1], free[0])
        return float(np.arctan2(np.sin(angle), np.cos(angle)))

    def _raised(self, m: Measurement) -> NDArray[np.float64]:
        """Arm 0's tool pose straight above where it is, the handle's centre at the meeting
        height (the turn comes after, with the wrist away from the table)."""
        centre, _, _ = self._hammer()
        goal = self._poses(m)[0].copy()
        goal[2] += self._table_z() + self.parameters.lift_m - centre[2]
        return goal

    def _turned(self, m: Measurement) -> NDArray[np.float64]:
        """Arm 0's tool pose with the hammer's handle centre midway between the tools at the
        meeting height, its free end turned (about the vertical) towards arm 1."""
        centre, axis, _ = self._hammer()
        poses = self._poses(m)
        tool = pose_to_frame(poses[0])
        yaw = _yaw(self._turn(poses[1, :2] - poses[0, :2], axis))
        goal = frame(tool[:3, 3], yaw @ tool[:3, :3])
        offset = yaw @ (centre - tool[:3, 3])
        goal[:2, 3] = 0.5 * (poses[0, :2] + poses[1, :2]) - offset[:2]
        goal[2, 3] = self._table_z() + self.parameters.lift_m - offset[2]
        return frame_to_pose(goal)

    def _table_z(self) -> float:
        """The table top's height, m."""
        return float(self._plant.data.site_xpos[self._plant.env.table_top_id][2])

    def _arm1_grasp(self, m: Measurement) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Arm 1's tool poses before and on the handle's free end, coming in along it, the pads
        closing across the handle with their midpoint on its axis (:func:`choose_grasp` on the
        measured gripper), the fingers the way round nearer arm 1's orientation now."""
        part, approach = self._arm1_part()
        grasp = choose_grasp(self._grippers[1], [part], approach, self._poses(m)[1, 3:]).pose
        along = approach - approach[2] * np.array([0.0, 0.0, 1.0])
        before = grasp.copy()
        before[:3] -= along / np.linalg.norm(along) * self.parameters.before_m
        return before, grasp

    def _arm0_part(self) -> tuple[GraspPart, NDArray[np.float64]]:
        """Where arm 0 takes the handle (by the head, closing across it) and its approach."""
        centre, axis, half = self._hammer()
        return (hammer_handle_part(self._plant,
                                   centre + axis * (half - self.parameters.head_gap_m),
                                   np.cross(axis, DOWN)), DOWN)

    def _arm1_part(self) -> tuple[GraspPart, NDArray[np.float64]]:
        """Where arm 1 takes the handle (in from its free end, closing across it) and its
        approach: along the handle towards the head, pitched down by ``pitch_rad``."""
        p = self.parameters
        centre, axis, half = self._hammer()
        along = axis - axis[2] * np.array([0.0, 0.0, 1.0])  # horizontal, towards the head
        along /= np.linalg.norm(along)
        approach = np.cos(p.pitch_rad) * along + np.sin(p.pitch_rad) * DOWN
        return (hammer_handle_part(self._plant, centre - axis * (half - p.end_depth_m),
                                   np.cross(along, DOWN)), approach)

    # -- motions -------------------------------------------------------------------------
    def _moves(self, sequencer: PhaseSequencer, m: Measurement, name: str,
               goals: dict[int, NDArray[np.float64]], turn: bool = False) -> Measurement:
        """The arms in ``goals`` move by their demonstrated moves (a ``turn`` with the
        orientation slerped by their minimum-jerk profile, :func:`_turning`), the others hold;
        then all hold their goals for ``settle_s``, longer (up to ``arrive_s``) while a moved
        tool is still more than ``arrive_m`` or ``arrive_rad`` from its goal."""
        start = self._poses(m)
        targets = start.copy()
        for arm, goal in goals.items():
            targets[arm] = goal
        check_reachable(self._plant, targets, name)
        if goals:
            n = steps_in(self.parameters.move_s, self.dt) + 1
            path = np.repeat(start[np.newaxis], n, axis=0)
            for arm, goal in goals.items():
                path[:, arm] = self._move.generalise(start[arm], goal)
                if turn:
                    path[:, arm, 3:] = _turning(start[arm, 3:], goal[3:], n)
            m = sequencer.run(Phase(name, n - 1, follow(path)), m)
        p = self.parameters
        return sequencer.run(_arrival(f"{name} hold", targets, list(goals),
                                      steps_in(p.settle_s, self.dt),
                                      int(round(p.arrive_s / self.dt)), p.arrive_m,
                                      p.arrive_rad), m)

    def _double_hold(self, sequencer: PhaseSequencer, m: Measurement) -> Measurement:
        """Both hold the hammer for ``hold_s``, coupled through the horizontal wrist forces."""
        poses = self._poses(m)
        for dmp, pose in zip(self.coupled.dmps, poses, strict=True):
            dmp.start_y, dmp.start_yd, dmp.goal_y = pose, np.zeros(6), pose
        return run_coupled_epoch(sequencer, "double hold", self.coupled, self.ilc,
                                 _horizontal, lambda poses: poses, m)


def _arrival(name: str, targets: NDArray[np.float64], arms: list[int], settle: int,
             longer: int, within_m: float, within_rad: float) -> Phase:
    """The hold of tool poses ``targets`` (2, 7) after a move of the arms ``arms``: ``settle``
    periods, then until each of those tools is within ``within_m`` m and ``within_rad`` rad
    of its target, at most ``longer`` periods more."""
    def arrived(k: int, now: Measurement) -> bool:
        off = np.linalg.norm(now.position[arms] - targets[arms, :3], axis=1)
        turned = [pr.quaternion_dist(now.extra["orientation"][arm], targets[arm, 3:])
                  for arm in arms]
        return (k + 1 >= settle and bool(np.all(off <= within_m))
                and all(angle <= within_rad for angle in turned))
    return Phase(name, settle + longer, hold(targets), until=arrived)


def _named(phase: str, attempt: int) -> str:
    """A phase's name in try ``attempt`` (from 1): the first try's has no number."""
    return phase if attempt == 1 else f"{phase} {attempt}"


def _holds(plant: Any, arm: int, geoms: Any) -> bool:
    """Whether arm ``arm``'s fingers hold ``geoms`` (robosuite's grasp check)."""
    return bool(plant.env._check_grasp(gripper=plant.env.robots[arm].gripper["right"],
                                       object_geoms=geoms))


def handover_skill(config: Any) -> HandoverSkill:
    """The TwoArmHandover skill of a :class:`SkillConfig` (control period 0.05 s, robosuite's
    20 Hz)."""
    return HandoverSkill(config.learner, 0.05)


def _horizontal(m: Measurement) -> Measurement:
    """The pose measurement with only the horizontal wrist forces (the coupling's signal)."""
    pose = pose_measurement(m)
    wrench = np.zeros((2, 6))
    wrench[:, :2] = pose.force[:, :2]
    return Measurement(pose.t, pose.position, wrench, MappingProxyType(dict(pose.extra)))


def _turning(start: NDArray[np.float64], goal: NDArray[np.float64], n: int
             ) -> NDArray[np.float64]:
    """``n`` orientations (unit quaternions) from ``start`` to ``goal``, the short way, by the
    minimum-jerk profile of the moves' positions. The demonstrated move's orientation (its
    demonstration has none) converges like a spring, most of a turn in the first periods:
    100 degrees in 0.2 s of arm 0's turn towards arm 1, which a Sawyer's wrist did not follow
    (it lagged by up to 107 degrees and its tool ended 25 cm off, 12 cm low). Turned so while
    carried, a Panda's wrist ran into joint 6's limit: the turn is made in place, then the
    hammer carried."""
    return np.array([pr.quaternion_slerp(start, goal, s, shortest_path=True)
                     for s in minimum_jerk(n)])


def _yaw(angle: float) -> NDArray[np.float64]:
    """The rotation matrix of ``angle`` rad about the vertical."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _yaw_of(rotation: NDArray[np.float64]) -> float:
    """The angle (rad, -pi to pi) of ``rotation``, a turn about the vertical, about it."""
    return float(np.arctan2(rotation[1, 0], rotation[0, 0]))
