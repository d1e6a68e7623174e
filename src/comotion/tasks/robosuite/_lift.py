"""TwoArmLift: both arms reach the pot's handles, grasp, settle, lift it together and hold it.

Each arm's reach and descent are DMPs demonstrated once (minimum-jerk paths) and generalised
per episode to the observed handle poses; the pre-grasp height comes from the open gripper's
measured shape (an arm starting too low rises first), and above the handles and at the grasp
poses an outer tracking loop takes each tool onto its target before the grippers close.
Closing the grippers pulls each tool off its commanded pose and leaves a squeeze in the
handles that changes with the placement; in the settle each tool yields to the force on it
(the pot still on the table) until it is relieved, and the lift starts from the settled
commands. The lift-and-hold is a
:class:`CooperativePoseDMP` of both arms in the pot's frame at the end of the settle, so the
demonstration and whatever is learned carry over to every placement of the pot; the arms are
coupled through the measured wrist wrenches (W_1 - W_2, translation only) and, with
``learner="ilc"``, the coupling term is learned by :class:`CouplingILC` from episode to
episode. How much the arms pull on the handles as they take the pot's weight depends on the
placement (each arm's operational-space compliance changes with its configuration, set by where
the handles are): the ILC's learned term is therefore kept as a function of the placement, its
weights linear in features of the grasp line's yaw (1, its change and the change squared from
the first episode's), fitted over the episodes by recursive least squares to what the ILC
learned in each; every episode starts from the term that fit predicts for its placement (within
the yaws learned from so far).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...coupling import CooperativePoseDMP, CouplingILC, MeasuredForce
from ...plant import Measurement
from ...validation import check_array, check_int, check_number
from ._grippers import (
    choose_grasp,
    clearance_height,
    measure_gripper,
    object_boxes,
    pot_handle_parts,
)
from ._scoring import EpisodeTrace
from ._skills import (
    DemonstratedMove,
    ObjectFrame,
    Phase,
    PhaseSequencer,
    check_period,
    check_skill,
    demo_line,
    hold,
    minimum_jerk,
    pose_measurement,
    run_coupled_epoch,
    steps_in,
)
from ._tracking import TrackingCorrection

__all__ = ["LiftParameters", "LiftSkill", "PlacementFit", "lift_skill"]


@dataclass(frozen=True)
class LiftParameters:
    """The lift skill's demonstration and coupling.

    Attributes
    ----------
    approach_m : float
        Least height of the pre-grasp pose above each grasp, m (higher where the straight
        reach to it would bring the open fingers within 1 cm of the pot).
    align_s, align_tolerance_m : float
        At the pre-grasp and at the grasp pose, the tools are held (the tracking loop
        integrating) until each is within ``align_tolerance_m`` (m) of its target, at most
        ``align_s`` (s).
    tracking_gain, tracking_bound_m : float
        The tracking loop's (:class:`TrackingCorrection`) share of the error integrated per
        period and the bound of its offsets, m.
    lift_m : float
        Height the pot is lifted by, m.
    reach_s, descend_s, grasp_s, lift_s, hold_s : float
        Durations of the phases, s (the grasp held longer when a gripper's commands take
        longer to close it, as robosuite ramps the Jaco's over 10 s).
    settle_s : float
        Duration of the compliant settle between the grasp and the lift, s.
    settle_gain : float
        How fast each tool yields to the external force on it in the settle, m/s per N.
    c : float
        Force-coupling gain, m/N (0 leaves the arms uncoupled).
    ilc_q, ilc_l : float
        The ILC's filter Q and learning gain L.
    placement_forgetting : float
        Forgetting factor of the recursive least-squares fit of the learned term over the
        placements, in (0, 1] (1 keeps every episode alike).
    """

    approach_m: float = 0.10
    align_s: float = 3.0
    align_tolerance_m: float = 0.003
    tracking_gain: float = 0.3
    tracking_bound_m: float = 0.15
    lift_m: float = 0.20
    reach_s: float = 2.0
    descend_s: float = 1.0
    grasp_s: float = 0.75
    settle_s: float = 1.0
    settle_gain: float = 0.006
    lift_s: float = 2.5
    hold_s: float = 1.0
    c: float = 0.01
    ilc_q: float = 0.99
    ilc_l: float = 1.0
    placement_forgetting: float = 0.9

    def __post_init__(self) -> None:
        for name in ("approach_m", "align_s", "align_tolerance_m", "tracking_bound_m",
                     "lift_m", "reach_s", "descend_s", "grasp_s", "settle_s",
                     "lift_s", "hold_s"):
            check_number(name, getattr(self, name), minimum=0.0, exclusive_minimum=True)
        for name in ("settle_gain", "c", "ilc_l"):
            check_number(name, getattr(self, name), minimum=0.0)
        check_number("tracking_gain", self.tracking_gain, minimum=0.0, maximum=1.0,
                     exclusive_minimum=True)
        check_number("ilc_q", self.ilc_q, minimum=0.0, maximum=1.0, exclusive_minimum=True)
        check_number("placement_forgetting", self.placement_forgetting, minimum=0.0,
                     maximum=1.0, exclusive_minimum=True)


class LiftSkill:
    """The TwoArmLift skill (see the module); ``learner`` is ``none``, ``coupled`` or ``ilc``."""

    def __init__(self, learner: str, dt: float, parameters: LiftParameters | None = None
                 ) -> None:
        learner, dt = check_skill(learner, dt)
        self.learner = learner
        self.parameters = p = parameters or LiftParameters()
        self.dt = dt
        self._reach = DemonstratedMove(demo_line(0.3, steps_in(p.reach_s, dt) + 1), p.reach_s,
                                       dt)
        self._descend = DemonstratedMove(demo_line(p.approach_m, steps_in(p.descend_s, dt) + 1),
                                         p.descend_s, dt)
        lift_dmps = [DemonstratedMove(_demo_lift(p, dt), p.lift_s + p.hold_s, dt).dmp
                     for _ in range(2)]
        c = 0.0 if learner == "none" else p.c
        self.coupled = CooperativePoseDMP(lift_dmps, MeasuredForce(2, 6), c=c, c_rotation=0.0)
        self.ilc = CouplingILC(self.coupled, q=p.ilc_q, l=p.ilc_l) if learner == "ilc" else None
        self.placement = PlacementFit(self.coupled.learned.weights_.shape, 3,
                                      p.placement_forgetting)
        self._reference_yaw: float | None = None
        self._seen_yaw_changes = (0.0, 0.0)

    def run_episode(self, plant: Any, on_step: Callable[[Measurement], None] | None = None
                    ) -> EpisodeTrace:
        """One episode from ``plant.new_episode()``: rise (for an arm starting below what its
        open fingers need to pass over the pot), reach, align above the handles, descend, align
        at the grasp poses, grasp, settle, lift, hold. The trace's ``task_measures`` hold
        ``tracking_error_m``, the largest tool error left when the grippers close, m."""
        check_period(self.dt, plant)
        p = self.parameters
        sequencer = PhaseSequencer(plant, on_step)
        m = sequencer.start(plant.new_episode())
        start = pose_measurement(m).position
        grasps = _grasp_poses(plant, start)
        rise, above = _approach(plant, start, grasps, p.approach_m)
        tracking = TrackingCorrection(gain=p.tracking_gain, bound_m=p.tracking_bound_m)
        if not np.array_equal(rise, start):
            up = np.stack([self._descend.generalise(start[i], rise[i]) for i in range(2)],
                          axis=1)
            m = sequencer.run(Phase("rise", len(up) - 1, tracking.following(up)), m)
        reach = np.stack([self._reach.generalise(rise[i], above[i]) for i in range(2)], axis=1)
        descend = np.stack([self._descend.generalise(above[i], grasps[i]) for i in range(2)],
                           axis=1)
        m = sequencer.run(Phase("reach", len(reach) - 1, tracking.following(reach)), m)
        m = self._align(sequencer, "align above", tracking, above, m)
        m = sequencer.run(Phase("descend", len(descend) - 1, tracking.following(descend)), m)
        m = self._align(sequencer, "align", tracking, grasps, m)
        error = float(tracking.errors(grasps, m).max())
        tracking.freeze()
        settled = tracking.corrected(grasps)
        closing = max(measure_gripper(plant, arm).closing_periods for arm in range(2))
        m = sequencer.run(Phase("grasp", max(steps_in(p.grasp_s, self.dt), closing),
                                hold(settled.copy()), grip=(True, True)), m)
        m = sequencer.run(Phase("settle", steps_in(p.settle_s, self.dt),
                                self._yielding(settled)), m)
        frame = ObjectFrame.from_pose(np.concatenate([m.extra["object_position"],
                                                      m.extra["object_orientation"]]))
        features = self.begin_lift(grasps)
        m = self._lift(sequencer, m, frame, frame.poses_in(settled))
        self.end_lift(features)
        return sequencer.trace(plant.success(), task_measures={"tracking_error_m": error})

    def _align(self, sequencer: PhaseSequencer, name: str, tracking: TrackingCorrection,
               poses: NDArray[np.float64], m: Measurement) -> Measurement:
        """Hold ``poses`` with the tracking loop integrating until every tool is within
        ``align_tolerance_m`` of its target (at most ``align_s``)."""
        p = self.parameters
        return sequencer.run(Phase(name, steps_in(p.align_s, self.dt), tracking.holding(poses),
                                   until=tracking.settled(poses, p.align_tolerance_m)), m)

    def begin_lift(self, grasps: ArrayLike) -> NDArray[np.float64]:
        """Before the lift from ``grasps`` (2, 7), world: with ILC, the coupling's learned term
        becomes the one the placement fit gives this placement, its yaw change held within
        those learned from so far (the quadratic fit is not extrapolated). Returns its features
        (:meth:`placement_features`)."""
        features = self.placement_features(grasps)
        if self.ilc is not None:
            low, high = self._seen_yaw_changes
            change = min(max(float(features[1]), low), high)
            self.coupled.learned.weights_ = self.placement.predict(_yaw_features(change))
        return features

    def end_lift(self, features: ArrayLike) -> None:
        """After the lift's epoch (the ILC has learned from it): the placement fit takes what
        was learned at the placement of ``features``; nothing once the ILC stopped learning."""
        if self.ilc is not None and self.ilc.status_ == "learning":
            features = check_array("features", features, shape=(3,))
            self.placement.update(features, self.coupled.learned.weights_)
            low, high = self._seen_yaw_changes
            self._seen_yaw_changes = (min(low, features[1]), max(high, features[1]))

    def placement_features(self, grasps: ArrayLike) -> NDArray[np.float64]:
        """A placement's features from the grasp poses (2, 7) it is lifted from: 1, the change
        of the grasp line's yaw (arm 1 to arm 2, about the vertical) from the first episode's,
        rad, wrapped to [-pi, pi), and its square. The first call sets the reference."""
        grasps = check_array("grasps", grasps, shape=(2, 7))
        line = grasps[1, :2] - grasps[0, :2]
        yaw = float(np.arctan2(line[1], line[0]))
        if self._reference_yaw is None:
            self._reference_yaw = yaw
        return _yaw_features((yaw - self._reference_yaw + np.pi) % (2.0 * np.pi) - np.pi)

    def _yielding(self, poses: NDArray[np.float64]
                  ) -> Callable[[int, Measurement], NDArray[np.float64]]:
        """The settle's command: each tool's commanded position moves along the external force
        on it at ``settle_gain`` (m/s per N), in place in ``poses``, so the pre-load the grasp
        left in the handles goes (the pot rests on the table: no force on a gripper is load).
        Each arm reads only its own sensor, so every learner settles alike."""
        gain = self.parameters.settle_gain * self.dt

        def command(_: int, measurement: Measurement) -> NDArray[np.float64]:
            poses[:, :3] += gain * measurement.force
            return poses
        return command

    def _lift(self, sequencer: PhaseSequencer, m: Measurement, frame: ObjectFrame,
              grasps: NDArray[np.float64]) -> Measurement:
        lift = np.array([0.0, 0.0, self.parameters.lift_m])
        for dmp, grasp in zip(self.coupled.dmps, grasps, strict=True):
            dmp.start_y = grasp
            dmp.start_yd = np.zeros(6)
            dmp.goal_y = np.concatenate([grasp[:3] + lift, grasp[3:]])
        return run_coupled_epoch(sequencer, "lift", self.coupled, self.ilc,
                                 lambda measurement: frame.measurement_in(
                                     pose_measurement(measurement)),
                                 frame.poses_out, m)


class PlacementFit:
    """Weights (of a learned term) as a linear function of a placement's features, fitted by
    recursive least squares over the episodes.

    ``W(phi) = sum_k phi_k W_k``. Each :meth:`update` with an episode's features ``phi`` and the
    weights learned in it moves the fit towards them, older episodes weighted down by
    ``forgetting`` per episode; the prior covariance (``P_0 = diag(1e3, prior, ..., prior)``)
    lets the constant feature take the first episodes' weights nearly in full and the others
    only as placements differ.

    Parameters
    ----------
    shape : tuple of int
        Shape of the weights.
    n_features : int
        Features per placement (the first the constant 1).
    forgetting : float
        In (0, 1].
    prior : float
        Prior variance of the non-constant features' coefficients (the constant's is 1e3).
    """

    def __init__(self, shape: tuple[int, ...], n_features: int, forgetting: float,
                 prior: float = 10.0) -> None:
        n_features = check_int("n_features", n_features, minimum=1)
        shape = tuple(check_int("shape", size, minimum=1) for size in shape)
        self.forgetting = float(check_number("forgetting", forgetting, minimum=0.0,
                                             maximum=1.0, exclusive_minimum=True))
        prior = check_number("prior", prior, minimum=0.0, exclusive_minimum=True)
        self.coefficients = np.zeros((n_features, *shape))
        self.covariance = np.diag([1e3] + [float(prior)] * (n_features - 1))

    def predict(self, features: ArrayLike) -> NDArray[np.float64]:
        """The weights the fit gives a placement's features (n_features,)."""
        features = check_array("features", features, shape=(len(self.coefficients),))
        return np.tensordot(features, self.coefficients, axes=1)

    def update(self, features: ArrayLike, weights: ArrayLike) -> None:
        """Fit the weights learned at a placement with these features (one RLS step);
        everything is checked before the fit changes."""
        features = check_array("features", features, shape=(len(self.coefficients),))
        weights = check_array("weights", weights, shape=self.coefficients.shape[1:])
        spread = self.covariance @ features
        gain = spread / (self.forgetting + features @ spread)
        residual = weights - self.predict(features)
        self.coefficients += np.multiply.outer(gain, residual)
        self.covariance = (self.covariance - np.outer(gain, spread)) / self.forgetting


def lift_skill(config: Any) -> LiftSkill:
    """The TwoArmLift skill of a :class:`SkillConfig` (control period 0.05 s, robosuite's
    20 Hz)."""
    return LiftSkill(config.learner, 0.05)


def _demo_lift(p: LiftParameters, dt: float) -> NDArray[np.float64]:
    """The demonstration of the lift: up by ``lift_m`` (minimum jerk), then held."""
    n_lift, n_hold = steps_in(p.lift_s, dt), steps_in(p.hold_s, dt)
    poses = np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], (n_lift + n_hold + 1, 1))
    poses[:n_lift + 1, 2] = p.lift_m * minimum_jerk(n_lift + 1)
    poses[n_lift + 1:, 2] = p.lift_m
    return poses


def _grasp_poses(plant: Any, start: NDArray[np.float64]) -> NDArray[np.float64]:
    """Each arm's grasp pose on its handle (arm i takes handle i), from its gripper's pads
    measured in the live model: the first part of the handle the gripper can hold (the bar,
    else the U's two side bars from outside), the tool pointing down, the pads closing across
    that part with their midpoint on its centre, the fingers the way round nearer the arm's
    start orientation. A gripper that can hold no part raises :class:`GraspGeometryError`."""
    down = np.array([0.0, 0.0, -1.0])
    return np.stack([choose_grasp(measure_gripper(plant, arm), pot_handle_parts(plant, arm),
                                  down, start[arm, 3:]).pose for arm in range(2)])


def _yaw_features(change: float) -> NDArray[np.float64]:
    """A placement's features from its grasp line's yaw change, rad: 1, the change, its
    square."""
    return np.array([1.0, change, change ** 2])


def _approach(plant: Any, start: NDArray[np.float64], grasps: NDArray[np.float64],
              approach_m: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Each arm's pose after the rise and its pre-grasp pose, (2, 7) each. The pre-grasp is
    straight above the grasp, at least ``approach_m`` higher and as high as the arm's open
    gripper (measured) must be to pass 1 cm over the pot on the way from the start
    (:func:`clearance_height`), at most the workspace's top. An arm starting lower than that
    rises straight up to the pre-grasp's height first (else its rise pose is its start), so
    the reach across and the descent keep the open fingers off the handle."""
    boxes = object_boxes(plant, plant.env.pot)
    top = plant.workspace[1][:, 2]
    rise, above = start.copy(), grasps.copy()
    for arm in range(2):
        clear = clearance_height(measure_gripper(plant, arm), start[arm, :3], grasps[arm, :3],
                                 boxes)
        above[arm, 2] = min(max(clear, grasps[arm, 2] + approach_m), top[arm])
        if start[arm, 2] < clear:
            rise[arm, 2] = above[arm, 2]
    return rise, above
