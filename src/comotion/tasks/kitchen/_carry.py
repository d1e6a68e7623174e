"""The kitchen's cooperative carry: the robot's coupling to the person, learned across episodes.

Both arms carry the tray with the person along a demonstrated path (:class:`CarryPath`: the
tools' positions, z lifted open loop); in x and y the arms' motion is coupled to the measured
wrist forces, and what couples it is learned from episode to episode by one of two learners
behind one interface (:class:`CarryLearner`), driven through a plant by :func:`run_carry`:

- :class:`ILCCarry` (G): per arm a cooperative DMP on the x-y wrist force whose coupling term
  F_c is learned by :class:`comotion.coupling.CouplingILC`, one ILC epoch per episode.
- :class:`HebbianCarry` (K): the robot is one :class:`comotion.interaction.InteractiveAgent`
  (K2-K4) at the tray whose force input F^S is the net x-y wrist force, learning its
  interaction weights rho by ``d rho / dt = mu D F`` during every carry and keeping them for
  the next.

Why the robot is one K agent, not one per arm: in the K paper's human-robot tray carrying
the robot and the person are the two agents; here both arms hold one rigid tray, so the robot
is one agent at the tray (both arms commanded by its displacement) fed with the net force the
tray exerts on it (the sum of the wrist forces). One agent per arm, each on its own wrist
force, couples the two admittances through the rigid tray: measured, with m = 10 that pair
oscillated to over 100 N wrist forces within 5 samples of the first carry.

Units at the edge of the Hebbian carry: the agent runs the K paper's per-sample gains (alpha =
0.75, beta = alpha / 4, filter a = 0.98, Theta_D = 1 cm) with time in samples of the control
period (200 Hz, the paper's sampling) and lengths in cm from the tools' start; forces in N.

Chosen, not given (the paper gives neither the force scale nor the robot's gains; K-robot's
mu = 0.001 is for its own units): m = 30 and mu = 1e-5 (``KitchenConfig.hebbian_mass``,
``hebbian_rate``). m sets the passive yield F^S / m and with it where learning stops: D is
non-zero only beyond Theta_D, i.e. while the net force exceeds m alpha beta Theta_D (4.2 N at
m = 30), so a lighter agent learns down to a lower force, but it is less stable with the
tray's inertia on the wrists: measured on the kitchen carry (same person seed, 2 s carries),
m = 10 oscillates with the tray in the first carry even without learning (RMS wrist force
56 N, peak 93 N, above the kitchen's 60 N force limit; m = 15: RMS 36 N), m = 20
with mu = 1e-5 starts oscillating once rho reaches about 0.2 (episode 5: peak 10 N after
4.9 N), m = 30 with mu = 1e-5 stayed stable over 20 full-length carries (3 s; rho reached
(0.34, 0.16)), and mu = 3e-5 at m = 40 learns faster but no lower. mu sets how fast rho grows
during a carry: D ~ 2 cm and F ~ 15 N give rho ~ 0.1 per 500-sample carry at mu = 1e-5
(measured: 0.09 in x after the first 2 s carry).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..._errors import ComotionError, ConvergenceError, InvalidInputError
from ...coupling import CooperativeDMP, CouplingILC, LearnedCouplingTerm, MeasuredForce
from ...dmp import DMP, TimeDMP
from ...interaction import InteractiveAgent
from ...sim import Measurement
from ...validation import check_array, check_int, check_number

__all__ = ["CarryGains", "CarryLearner", "CarryPath", "HebbianCarry", "ILCCarry", "arm_view",
           "run_carry"]

class CarryGains(Protocol):
    """The G-paper gains of the ILC carry (:class:`~comotion.tasks.kitchen.KitchenConfig`)."""

    c: float  # velocity-level coupling gain
    c2: float  # acceleration-level coupling gain, s
    q: float  # ILC forgetting factor Q
    l: float  # ILC learning gain L


CM = 100.0  # cm per m: the K agents' length unit


@dataclass(frozen=True, eq=False)
class CarryPath:
    """The demonstrated carry of both tools.

    Attributes
    ----------
    T : ndarray, shape (n,)
        Sample times 0, dt, ..., s.
    positions : ndarray, shape (n, 2, 3)
        Each tool's demonstrated position at each sample, m (world frame).
    """

    T: NDArray[np.float64]
    positions: NDArray[np.float64]

    def __post_init__(self) -> None:
        T = check_array("T", self.T, ndim=1, min_length=3)
        check_array("positions", self.positions, shape=(len(T), 2, 3))
        if np.any(np.diff(T) <= 0.0):
            raise InvalidInputError("T must be strictly increasing")

    @property
    def dt(self) -> float:
        """Control period, s."""
        return float(self.T[1] - self.T[0])


class CarryLearner(Protocol):
    """What :func:`run_carry` drives: one carry per episode, learning across episodes.

    ``start`` begins an episode and returns the tools' start commands (2, 3), m;
    ``step(measurement)`` takes the measurement of sample j and returns the commands of sample
    j + 1 until ``done``; ``finish(measurement)`` takes the last measurement and learns from the
    episode when ``learning`` (the ablation without coupling learning sets it False);
    ``abort()`` is called instead when the carry stopped early (the plant refused a command)
    and forgets whatever that carry learned.
    """

    learning: bool

    def start(self) -> NDArray[np.float64]: ...

    @property
    def done(self) -> bool: ...

    def step(self, measurement: Measurement) -> NDArray[np.float64]: ...

    def finish(self, measurement: Measurement) -> None: ...

    def abort(self) -> None: ...


def run_carry(learner: CarryLearner, plant: Any) -> dict[str, NDArray[np.float64]]:
    """One carry through ``plant``: per sample the wrist forces (n, 2, 3), N, the tray position
    ``tray`` (n, 3), m, and the commands ``command`` (n, 2, 3), m (row 0: the start).

    A carry stopped by an error of the plant or the learner is not learned from
    (``learner.abort()``) and the error propagates.
    """
    start = learner.start()
    log: dict[str, list[Any]] = {"force": [], "tray": [], "command": [start]}
    try:
        measurement = plant.reset(start)
        while True:
            log["force"].append(measurement.force.copy())
            log["tray"].append(np.array(measurement.extra["object_position"]))
            if learner.done:
                break
            command = learner.step(measurement)
            log["command"].append(command)
            measurement = plant.step(command)
    except ComotionError:
        learner.abort()
        raise
    learner.finish(measurement)
    return {name: np.array(values) for name, values in log.items()}


class ILCCarry:
    """G's carry: per arm a cooperative DMP on its x-y wrist force, F_c learned by ILC.

    Parameters
    ----------
    path : CarryPath
        The x-y of each tool is imitated by a DMP (``n_weights`` weights per dimension); z is
        commanded from the path.
    params : CarryGains
        The coupling gains ``c``, ``c2`` (s) and the ILC's ``q`` and ``l``.
    n_weights, n_basis : int
        Weights of each imitated DMP per dimension and RBFs of each learned F_c.
    learning : bool, default=True
        Whether :meth:`finish` runs the ILC update (False: F_c stays zero).
    """

    def __init__(self, path: CarryPath, params: CarryGains, *, n_weights: int,
                 n_basis: int, learning: bool = True) -> None:
        self.path, self.learning = path, bool(learning)
        T = path.T
        self.learners: list[CouplingILC] = []
        for arm in range(2):
            xy = np.ascontiguousarray(path.positions[:, arm, :2])
            dmp = DMP(2, float(T[-1] - T[0]), float(T[1] - T[0]), n_weights).imitate(
                T, xy, allow_final_velocity=True)  # the carry ends in motion only if imitated so
            learned = LearnedCouplingTerm(2, n_basis, float(T[-1]), dmp.alpha_x,
                                          multiply_by_phase=False)
            coupled = CooperativeDMP(dmp, MeasuredForce(1, 2), c=params.c, c2=params.c2,
                                     learned=learned)
            self.learners.append(CouplingILC(coupled, q=params.q, l=params.l))
        self._j = 0

    def start(self) -> NDArray[np.float64]:
        """Begin one ILC epoch per arm; the tools' start commands (2, 3), m."""
        starts = [learner.begin_epoch() for learner in self.learners]
        self._j = 0
        return np.array([np.r_[s[0], self.path.positions[0, a, 2]]
                         for a, s in enumerate(starts)])

    @property
    def done(self) -> bool:
        return self.learners[0].epoch_done

    def step(self, measurement: Measurement) -> NDArray[np.float64]:
        """Each arm's learner on its own tool position and wrist force; commands (2, 3), m."""
        self._j += 1
        xy = [learner.step(arm_view(measurement, a)) for a, learner in enumerate(self.learners)]
        z = self.path.positions[self._j, :, 2]
        return np.array([np.r_[xy[a][0], z[a]] for a in range(2)])

    def finish(self, measurement: Measurement) -> None:
        """One ILC update of each arm's F_c from the epoch (only when ``learning``)."""
        if self.learning:
            for a, learner in enumerate(self.learners):
                learner.finish_epoch(arm_view(measurement, a))

    def abort(self) -> None:
        """Nothing to forget: the ILC learns only in :meth:`finish` (a refused epoch is not
        learned from)."""


class HebbianCarry:
    """K's carry: the robot is one :class:`~comotion.interaction.InteractiveAgent` (K2-K4).

    The K paper's human-robot tray carrying has two agents, the robot and the person; here
    both arms hold one rigid tray, so the robot is one agent whose position is the tray's (the
    arms' common displacement from their start, x-y) and whose F^S is the net force the tray
    exerts on the robot, the sum of the two x-y wrist forces, N (the squeeze between the arms
    cancels in it). The agent is driven by its time-based DMP (imitating the demonstrated
    displacement), pushed by F^S / m and by its interactive term u^I = filter(rho F); its
    planned path is the same DMP without F^S, and its weights learn ``d rho / dt = mu D F``
    at every sample, so learning runs during each carry and carries over to the next. Both
    arms are commanded along the agent's actual path (metres at the edge); z follows the path.

    Parameters
    ----------
    path : CarryPath
        The demonstrated carry; both tools must move by the same displacement (a rigid tray).
    mass : float
        m > 0 of the agent, N per (cm / sample^2): sets the passive yield F^S / m.
    learning_rate : float
        mu >= 0, per sample and per (cm N).
    n_weights : int
        DMP weights per dimension.
    learning : bool, default=True
        Whether the weights learn (False: rho stays at zero, the robot only yields passively).
    weight_limit : float, default=1e6
        |rho| above this is a diverging run (:class:`~comotion.interaction.CoupledAgents`'
        limit).
    force_limit : float, default=inf
        A carry whose peak x-y wrist force of either arm exceeds this, N, is an unstable
        interaction: it is not learned from and learning stops, as for diverging weights.

    Attributes
    ----------
    agent : InteractiveAgent
        The robot.
    weights_ : list of ndarray (2,)
        rho (x, y) before the first carry and after each finished carry.
    displaced_ : list of bool
        Per finished carry, whether the displacement sensor D was triggered (K's stopping
        rule: learning is done once D stays quiet and the weights stop changing).
    status_ : str
        ``"learning"``, or ``"diverged"`` once the weights exceeded the limit or became
        non-finite, or a carry exceeded ``force_limit``; then the weights are those before the
        carry that diverged and no more learning happens.
    diverged_message_ : str or None
        Why learning diverged.
    """

    def __init__(self, path: CarryPath, *, mass: float, learning_rate: float, n_weights: int,
                 learning: bool = True, weight_limit: float = 1e6,
                 force_limit: float = math.inf) -> None:
        if not isinstance(path, CarryPath):
            raise InvalidInputError(f"path must be a CarryPath, got {type(path).__name__}")
        check_number("mass", mass, minimum=0.0, exclusive_minimum=True)
        self.force_limit = check_number("force_limit", force_limit, minimum=0.0,
                                        exclusive_minimum=True, allow_inf=True)
        check_number("learning_rate", learning_rate, minimum=0.0)
        check_int("n_weights", n_weights, minimum=1)
        self.weight_limit = check_number("weight_limit", weight_limit, minimum=0.0,
                                         exclusive_minimum=True)
        moved = path.positions - path.positions[0]
        if not np.allclose(moved[:, 0], moved[:, 1], rtol=0.0, atol=1e-9):
            raise InvalidInputError("path must move both tools by the same displacement"
                                    " (a rigid tray)")
        self.path, self.learning = path, bool(learning)
        samples = np.arange(len(path.T), dtype=np.float64)  # K's time unit: samples (dt = 1)
        dmp = TimeDMP(2, execution_time=samples[-1], dt=1.0, n_weights_per_dim=n_weights)
        dmp.imitate(samples, CM * moved[:, 0, :2])
        self.agent = InteractiveAgent(dmp, mass=mass, learning_rate=learning_rate)
        self.weights_ = [self.agent.rho_.copy()]
        self.displaced_: list[bool] = []
        self.status_: str = "learning"
        self.diverged_message_: str | None = None
        self._y, self._yd = np.zeros(2), np.zeros(2)
        self._j, self._displaced, self._peak = 0, False, 0.0

    def start(self) -> NDArray[np.float64]:
        """The agent at its start (rho kept); the tools' start commands (2, 3), m."""
        self.agent.reset()
        self._y, self._yd = np.zeros(2), np.zeros(2)
        self._j, self._displaced, self._peak = 0, False, 0.0
        return self.path.positions[0].copy()

    @property
    def done(self) -> bool:
        return self._j == len(self.path.T) - 1

    def step(self, measurement: Measurement) -> NDArray[np.float64]:
        """The agent one sample on the net x-y wrist force; commands (2, 3), m.

        Raises
        ------
        ConvergenceError
            When the weights became non-finite or exceed ``weight_limit``; they go back to
            those before this carry and learning stops (``status_``).
        """
        force = check_array("measurement.force", measurement.force, shape=(2, 3))
        learn = self.learning and self.status_ == "learning"
        try:
            self._y, self._yd = self.agent.step(self._y, self._yd, force[:, :2].sum(axis=0),
                                                learn=learn)
            largest = float(np.max(np.abs(self.agent.rho_)))
            if largest > self.weight_limit:
                raise ConvergenceError(f"learning diverged at sample {self._j + 1}: interaction"
                                       f" weights reached {largest:.3g} > {self.weight_limit:g}")
        except ConvergenceError as error:
            self._diverged(str(error))
            raise
        self._peak = max(self._peak, float(np.max(np.linalg.norm(force[:, :2], axis=1))))
        self._displaced |= bool(np.any(self.agent.signals.displacement != 0.0))
        self._j += 1
        command = self.path.positions[self._j].copy()
        command[:, :2] = self.path.positions[0, :, :2] + self._y / CM
        return command

    def finish(self, measurement: Measurement) -> None:
        """Record the weights learned during the carry (they learn sample by sample).

        When the carry's peak wrist force (its last sample included) exceeded ``force_limit``
        while learning, the weights go back to those before it and learning stops
        (``status_``, ``diverged_message_``); the carry's measurements stand, and the handover
        reports the force limit from them.
        """
        force = check_array("measurement.force", measurement.force, shape=(2, 3))
        self._peak = max(self._peak, float(np.max(np.linalg.norm(force[:, :2], axis=1))))
        if self._peak > self.force_limit and self.learning and self.status_ == "learning":
            self._diverged(f"learning diverged: the carry's peak x-y wrist force"
                           f" {self._peak:.1f} N exceeded {self.force_limit:g} N (an unstable"
                           " interaction)")
            return
        self.weights_.append(self.agent.rho_.copy())
        self.displaced_.append(self._displaced)

    def abort(self) -> None:
        """The carry stopped early: its weights go back to those before it."""
        self.agent.rho_ = self.weights_[-1].copy()

    def _diverged(self, message: str) -> None:
        self.agent.rho_ = self.weights_[-1].copy()
        self.status_, self.diverged_message_ = "diverged", message


def arm_view(measurement: Measurement, arm: int) -> Measurement:
    """What arm ``arm``'s x-y learner sees: its own tool position and wrist force."""
    return Measurement(measurement.t, measurement.position[arm:arm + 1, :2],
                       measurement.force[arm:arm + 1, :2], MappingProxyType({}))
