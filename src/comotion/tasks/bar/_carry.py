"""The bar's cooperative carry over the post: one via-point DMP for the lift, G's coupled DMPs
along the bar.

The bar spans both arms, so it cannot go around the post between the stands and the fixture:
it is lifted over it. The lift and the forward motion (x, z, shared by both tools, which hold
the bar level) are one DMP imitated once from a demonstrated carry through a via-point above
the post, ``via_height`` over the straight line between start and goal in the middle of the
carry; each episode configures it to the sighted bar and fixture (``configure`` keeps the
forcing term as learned, G1's form, so the lift over the post stays whatever the start and the
goal) and runs it open loop.

Along the bar (y) each arm has its own DMP, and the two are coupled through the bar (G3, eq
14): F = F_left - F_right of the measured y wrist forces, C = c F + F_c on the left arm and -C
on the right (leader/follower 1, 1), F_c learned by G's ILC (:class:`~comotion.coupling.
CouplingILC`) once per episode. What the coupling has to undo: the arms' paths were taught one
arm at a time (as G's were), and the left arm's taught path spreads the grasps by up to
``spread`` in the middle of the carry (a half sine of the phase), which the rigid bar turns into
an internal force. Because F_c is a function of the DMP phase, what it learned in one episode
applies in the next although the start and goal move with the bar and the fixture.
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from ...coupling import CooperativeDMP, CouplingILC, LearnedCouplingTerm, MeasuredForce
from ...dmp import DMP, minimum_jerk, sample_times
from ...sim import Measurement
from ...validation import check_array, check_int, check_number

__all__ = ["BarCarry", "internal_force"]

AXIS = 1  # the bar's axis (world y): the coupled axis


def internal_force(force: NDArray[np.float64]) -> NDArray[np.float64]:
    """The internal (axial) force through the bar from the wrist forces (..., 2, 3), N:
    (F_left,y - F_right,y) / 2, positive when the arms pull the bar apart (each tool is pulled
    inwards), negative when they squeeze it."""
    force = np.asarray(force, dtype=np.float64)
    return -0.5 * (force[..., 0, AXIS] - force[..., 1, AXIS])


class BarCarry:
    """The carry's learner: persistent across episodes, one ILC epoch per carry.

    Parameters
    ----------
    grasps : ndarray, shape (2, 3)
        The grasp points in the bar's frame (left, right), m.
    start, goal : ndarray, shape (3,)
        The bar centre's demonstrated start and end, m (each episode moves them).
    duration : float
        The carry's duration, s.
    dt : float
        Control period, s.
    via_height : float
        Height of the demonstrated via-point above the straight line start-goal, m.
    spread : float
        Largest spread of the grasps in the left arm's taught path, m.
    c, c2 : float
        Coupling gains, m/N and s.
    q, l : float
        The ILC's filter Q and learning gain L.
    n_weights, n_basis : int
        DMP weights per dimension; RBFs of F_c.
    learning : bool
        Whether F_c is learned (False: it stays zero).
    """

    def __init__(self, grasps: NDArray[np.float64], start: NDArray[np.float64],
                 goal: NDArray[np.float64], *, duration: float, dt: float, via_height: float,
                 spread: float, c: float, c2: float, q: float, l: float, n_weights: int,
                 n_basis: int, learning: bool = True) -> None:
        self.grasps = check_array("grasps", grasps, shape=(2, 3))
        start = check_array("start", start, shape=(3,))
        goal = check_array("goal", goal, shape=(3,))
        self.duration = check_number("duration", duration, minimum=0.0, exclusive_minimum=True)
        check_number("via_height", via_height, minimum=0.0)
        check_int("n_weights", n_weights, minimum=1)
        self.learning = bool(learning)
        T = sample_times(duration, dt)
        s = T / duration
        line = np.stack([minimum_jerk(T, a, b, duration) for a, b in zip(start, goal,
                                                                         strict=True)], axis=1)
        xz = line[:, [0, 2]] + np.outer(via_height * np.sin(np.pi * s) ** 2, [0.0, 1.0])
        self.lift = DMP(2, duration, dt, n_weights).imitate(T, xz)
        taught = line[:, AXIS] + self.grasps[:, AXIS, None]  # (2, n)
        taught[0] += spread * np.sin(np.pi * s)
        self.along = [DMP(1, duration, dt, n_weights).imitate(T, y[:, None]) for y in taught]
        learned = LearnedCouplingTerm(1, check_int("n_basis", n_basis, minimum=1), duration,
                                      self.along[0].alpha_x)
        coupled = CooperativeDMP(self.along, MeasuredForce(2, 1), c=c, c2=c2, learned=learned)
        self.ilc = CouplingILC(coupled, q=q, l=l)
        self._path: NDArray[np.float64] = np.empty((0, 2))
        self._j = 0

    @property
    def learned(self) -> NDArray[np.float64]:
        """F_c's weights now (1, n_basis), m."""
        return self.ilc.learned_.weights_.copy()

    def start(self, start: NDArray[np.float64], goal: NDArray[np.float64]
              ) -> NDArray[np.float64]:
        """Begin a carry of the bar centre from ``start`` to ``goal`` (m); the tools' first
        commands (2, 3), m."""
        start = check_array("start", start, shape=(3,))
        goal = check_array("goal", goal, shape=(3,))
        self.lift.configure(start_y=start[[0, 2]], goal_y=goal[[0, 2]])
        self.lift.reset()
        _, self._path = self.lift.open_loop()
        for dmp, grasp in zip(self.along, self.grasps, strict=True):
            dmp.configure(start_y=[start[AXIS] + grasp[AXIS]], goal_y=[goal[AXIS] + grasp[AXIS]])
        along = self.ilc.begin_epoch()
        self._j = 0
        return self._commands(along)

    @property
    def done(self) -> bool:
        return self.ilc.epoch_done

    def step(self, measurement: Measurement) -> NDArray[np.float64]:
        """The tools' commands (2, 3) of the next sample, m, from this sample's measurement."""
        along = self.ilc.step(_along(measurement))
        self._j += 1
        return self._commands(along)

    def finish(self, measurement: Measurement) -> None:
        """Learn F_c from the carry (when ``learning``)."""
        if self.learning:
            self.ilc.finish_epoch(_along(measurement))
        else:
            self.ilc.coupled.finish(_along(measurement))

    def _commands(self, along: NDArray[np.float64]) -> NDArray[np.float64]:
        x, z = self._path[min(self._j, len(self._path) - 1)]
        return np.array([[x, along[a, 0], z] for a in range(2)])


def _along(measurement: Measurement) -> Measurement:
    """What the coupled DMPs see: the tools' positions and wrist forces along the bar."""
    return Measurement(measurement.t, measurement.position[:, AXIS:AXIS + 1],
                       measurement.force[:, AXIS:AXIS + 1], MappingProxyType({}))
