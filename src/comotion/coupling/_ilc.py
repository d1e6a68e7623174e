"""Current-iteration iterative learning control of the coupling term (G4, eqs 23-29).

Epoch ``i`` runs with ``C_i = c e_i + F_c,i`` (23); afterwards the learned term is updated
sample by sample, ``F_c,i+1(j) = Q (F_c,i(j) + L c e_i(j + 1))`` (24, with the error derivative
as the one-sample shift of (37)), and encoded on RBFs along a phase by least squares (26-29).
One learner serves environment contact (one DMP) and two-agent coupling (two DMPs, +C on
agent 1 and -C on agent 2).
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError, UnstableConfigurationWarning
from ..analysis import (
    NormBounds,
    check_l,
    check_q,
    coupled_state_space,
    discretize_zoh,
    ilc_norm_bounds,
    ilc_stable_l_range,
    markov_parameters,
)
from ..validation import check_array, check_int, check_number, check_state
from . import kernels as K
from ._cooperative import CooperativeDMP
from ._encoding import LearnedCouplingTerm
from ._records import EpochRecord

__all__ = ["CouplingILC", "ILCStability"]


@dataclass(frozen=True)
class ILCStability:
    """Prediction of the lifted-system criterion (42) for a configuration.

    The lifted plant matrix is lower triangular with the first Markov parameter CB1 on its
    diagonal, so the eigenvalues of ``Q (I - L c P)`` are all ``Q (1 - L c CB1)``.

    Attributes
    ----------
    markov_parameter : float
        CB1: change of the coupling force F one sample after a unit step of F_c, N/m.
    rho : float
        Spectral radius ``|Q (1 - L c CB1)|``.
    l_range : (float, float)
        Learning gains L for which rho < 1 (open interval; lower end clipped at 0).
    stable : bool
        rho < 1: the epochs converge eventually.
    norm_bound : float or None
        An upper bound of ``||Q (I - L c P)||_2``, the lifted epoch-to-epoch map over one
        epoch, on G5's model of two spring-coupled DMPs (the first agent's gains, the spring's
        stiffness, the control period; :func:`comotion.analysis.ilc_norm_bounds`): the
        frequency-domain bound ``max_w |Q (1 - L c P(e^jw))|`` of the map's Markov parameters
        (:func:`comotion.analysis.ilc_symbol_bound`) when it is below 1 or the norm is shown
        to be >= 1, else the exact 2-norm (``norm_lower == norm_bound``). None when that model
        does not apply (one agent, or no spring stiffness).
    monotone : bool or None
        ``norm_bound < 1``: the error shrinks every epoch (proven). ``stable`` and not
        ``monotone`` means the epochs can grow by orders of magnitude before they converge.
    norm_lower : float or None
        A lower bound of the same norm (equal to ``norm_bound`` when that is exact).
    """

    markov_parameter: float
    rho: float
    l_range: tuple[float, float]
    stable: bool
    norm_bound: float | None = None
    monotone: bool | None = None
    norm_lower: float | None = None


@functools.lru_cache(maxsize=256)
def _lifted_norm_bounds(alpha_z: float, beta_z: float, tau: float, c: float, stiffness: float,
                        c2: float, dt: float, n_steps: int, q: float, l: float) -> NormBounds:
    """:func:`comotion.analysis.ilc_norm_bounds` of G5's model, once per configuration."""
    model = coupled_state_space(alpha_z, beta_z, tau, c, stiffness, c2)
    markov = markov_parameters(discretize_zoh(model, dt), n_steps)
    return ilc_norm_bounds(markov, q, l)


def _norm_text(prediction: ILCStability) -> str:
    """What the lifted 2-norm is known to be, for a configuration not shown monotone."""
    upper, lower = prediction.norm_bound, prediction.norm_lower
    if lower is not None and lower >= upper:
        return f"ILC epochs can grow before they converge: ||Q (I - L P)||_2 = {upper:.4g} >= 1"
    if lower is not None and lower >= 1.0:
        return (f"ILC epochs can grow before they converge: ||Q (I - L P)||_2 is between"
                f" {lower:.4g} and {upper:.4g}, >= 1")
    return (f"ILC epochs are not shown to shrink every epoch: ||Q (I - L P)||_2 <="
            f" {upper:.4g}, not below 1")


class CouplingILC:
    """Learns the coupling term F_c of a :class:`CooperativeDMP` epoch by epoch.

    Parameters
    ----------
    coupled : CooperativeDMP
        The coupled DMPs; its ``learned`` term is what this learner updates.
    q : float, default=0.99
        Filter Q in (0, 1].
    l : float, default=1.0
        Learning gain L >= 0, dimensionless: the update adds L c e, and c (m/N) already turns
        the force error e (N) into metres of coupling input. L = 0 learns nothing.
    divergence_factor : float, default=100.0
        Learning stops (``status_ == "diverged"``) at the first epoch whose RMS error exceeds
        this factor times the first epoch's, or is not finite; that epoch is not learned from
        and the learned term goes back to the one of the last epoch within the bound.

    Attributes
    ----------
    history_ : list of EpochRecord
        Records of the epochs learned from, in order.
    n_epochs_ : int
        Epochs learned from.
    status_ : {"learning", "diverged"}
        ``"diverged"`` once an epoch's error grew beyond ``divergence_factor``; then
        :meth:`learn` and :meth:`finish_epoch` learn nothing more until :meth:`reset`.
    diverged_epoch_ : int or None
        The epoch that diverged.

    Examples
    --------
    Let the learner run the epochs::

        records = CouplingILC(coupled).learn(plant, epochs=10)

    or feed each epoch's measurements from your own loop (a real robot)::

        m = robot.reset(ilc.begin_epoch())
        while not ilc.epoch_done:
            m = robot.step(ilc.step(m))
        record = ilc.finish_epoch(m)
    """

    def __init__(self, coupled: CooperativeDMP, *, q: float = 0.99, l: float = 1.0,
                 divergence_factor: float = 100.0) -> None:
        if not isinstance(coupled, CooperativeDMP):
            raise InvalidInputError(
                f"coupled must be a CooperativeDMP, got {type(coupled).__name__}")
        self.coupled = coupled
        self.q = check_q(q)
        self.l = check_l(l)
        self.divergence_factor = check_number("divergence_factor", divergence_factor,
                                              minimum=1.0, exclusive_minimum=True)
        self.history_: list[EpochRecord] = []
        self.n_epochs_ = 0
        self.status_ = "learning"
        self.diverged_epoch_: int | None = None
        self._first_rms: float | None = None
        self._last_good = self._snapshot()
        self._in_epoch = False
        self._warned = False

    @property
    def learned_(self) -> LearnedCouplingTerm:
        """The learned coupling term F_c."""
        return self.coupled.learned

    # -- stability -----------------------------------------------------------------------
    def markov_parameter(self, stiffness: float | None = None) -> float | None:
        """First Markov parameter CB1 (N/m) of this configuration, or None if unknown.

        The one-step response of each agent's position to a unit C (with its c2 dC/dt),
        weighted by l_f and the coupling stiffness (the spring's, or ``stiffness`` / the
        source's for measured forces: dF/dy of the contact, N/m).
        """
        coupled = self.coupled
        if stiffness is None:
            stiffness = getattr(coupled.source, "stiffness", None)
        if stiffness is None:
            return None
        stiffness = check_number("stiffness", stiffness, minimum=0.0, exclusive_minimum=True)
        gain = 0.0
        for a, dmp in enumerate(coupled.dmps):
            gain += coupled.leader_follower[a] * _one_step_gain(
                dmp, coupled.effective_c2, coupled.dt_)
        return stiffness * gain

    def stability(self, stiffness: float | None = None) -> ILCStability | None:
        """The criterion rho = |Q (1 - L c CB1)| < 1 for this configuration, with the 2-norm
        bound of monotone convergence beside it (None if CB1 is unknown, e.g. measured forces of
        unknown stiffness).

        ``rho`` comes from this DMP's own one-step response; ``norm_bound`` (an upper bound of
        the 2-norm, see :class:`ILCStability`; computed once per configuration) from G5's lifted
        zero-order-hold model of the two spring-coupled DMPs (first agent's alpha_z, beta_z,
        execution time; c, c2, the stiffness, dt_ and n_steps), a prediction that does not
        see the RBF encoding of F_c. The divergence stop of :meth:`learn` watches the real
        epochs whatever the prediction.
        """
        cb1 = self.markov_parameter(stiffness)
        if cb1 is None or cb1 <= 0.0 or self.coupled.c <= 0.0:
            return None
        effective = self.coupled.c * cb1
        rho = abs(self.q * (1.0 - self.l * effective))
        bounds = self._norm_bounds(stiffness)
        if bounds is None:
            return ILCStability(cb1, rho, ilc_stable_l_range(self.q, effective), rho < 1.0)
        return ILCStability(cb1, rho, ilc_stable_l_range(self.q, effective), rho < 1.0,
                            bounds.upper, bounds.monotone, bounds.lower)

    def _norm_bounds(self, stiffness: float | None) -> NormBounds | None:
        """Bounds of ||Q (I - L P)||_2 on G5's lifted model of two spring-coupled DMPs."""
        coupled = self.coupled
        if stiffness is None:
            stiffness = getattr(coupled.source, "stiffness", None)
        if stiffness is None or len(coupled.dmps) != 2:
            return None
        dmp = coupled.dmps[0]
        return _lifted_norm_bounds(float(dmp.alpha_z), float(dmp.beta_z),
                                   float(dmp.execution_time_), float(coupled.c),
                                   float(stiffness), float(coupled.effective_c2),
                                   float(coupled.dt_), int(coupled.n_steps), self.q, self.l)

    def _warn_if_unstable(self, stiffness: float | None = None) -> None:
        if self._warned:
            return
        self._warned = True
        prediction = self.stability(stiffness)
        if prediction is None:
            return
        if prediction.stable and prediction.monotone is False:
            warnings.warn(
                f"{_norm_text(prediction)} although rho = {prediction.rho:.4g} < 1"
                f" (L = {self.l:g}, Q = {self.q:g}, c = {self.coupled.c:g}); learning stops if"
                f" an epoch's error exceeds {self.divergence_factor:g} x the first's",
                UnstableConfigurationWarning,
                stacklevel=3,
            )
            return
        if prediction.stable:
            return
        low, high = prediction.l_range
        warnings.warn(
            f"unstable ILC configuration: rho = |Q (1 - L c CB1)| = {prediction.rho:.4g} >= 1"
            f" with L = {self.l:g} (Q = {self.q:g}, c = {self.coupled.c:g},"
            f" CB1 = {prediction.markov_parameter:.4g} N/m); stable for L in"
            f" ({low:.4g}, {high:.4g})",
            UnstableConfigurationWarning,
            stacklevel=3,
        )

    # -- epochs run for you --------------------------------------------------------------
    def learn(self, plant: Any, epochs: int = 10, *,
              progress: Callable[[int, int], None] | None = None) -> list[EpochRecord]:
        """Run ``epochs`` epochs against ``plant`` (a :class:`comotion.sim.Plant`), learning
        after each; returns their records (also appended to :attr:`history_`)."""
        epochs = check_int("epochs", epochs, minimum=1)
        self.coupled.check_plant(plant)
        self._warn_if_unstable(getattr(plant, "stiffness", None))
        records: list[EpochRecord] = []
        for i in range(epochs):
            if self.status_ == "diverged":
                break
            try:
                record = self.coupled.run(plant, epoch=self.n_epochs_ + 1)
            except InvalidInputError as error:
                raise self._rejected(error) from None
            if self._diverged(record):
                break
            self._learn_from(record)
            records.append(record)
            if progress is not None:
                progress(i + 1, epochs)
        return records

    def execute(self, plant: Any) -> EpochRecord:
        """Run one epoch with the current F_c without learning from it."""
        return self.coupled.run(plant, epoch=self.n_epochs_ + 1)

    # -- epochs fed by your own loop -----------------------------------------------------
    def begin_epoch(self) -> NDArray[np.float64]:
        """Start an epoch; returns the start positions (n_agents, n_dims), m, to reset to."""
        self._warn_if_unstable()
        self._in_epoch = True
        return self.coupled.reset()

    @property
    def epoch_done(self) -> bool:
        """Whether the current epoch has had all its steps (then call :meth:`finish_epoch`)."""
        return self.coupled.done

    def step(self, measurement: Any) -> NDArray[np.float64]:
        """Measurement of sample j in, command (n_agents, n_dims) for sample j + 1 out."""
        if not self._in_epoch:
            raise InvalidInputError("call begin_epoch before step")
        try:
            return self.coupled.step(measurement)
        except InvalidInputError as error:
            self._in_epoch = False
            raise self._rejected(error) from None

    def _rejected(self, error: InvalidInputError) -> InvalidInputError:
        return InvalidInputError(
            f"epoch {self.n_epochs_ + 1} rejected: {error}; the learned coupling term is"
            " unchanged")

    def finish_epoch(self, measurement: Any) -> EpochRecord:
        """Final measurement in; learns from the epoch and returns its record.

        An epoch whose measurements were not finite never gets here (``step`` rejects them)
        and the learned term stays as it was.
        """
        if not self._in_epoch:
            raise InvalidInputError("call begin_epoch before finish_epoch")
        try:
            record = self.coupled.finish(measurement, epoch=self.n_epochs_ + 1)
        except InvalidInputError as error:
            raise self._rejected(error) from None
        finally:
            self._in_epoch = False
        if not self._diverged(record):
            self._learn_from(record)
        return record

    def _snapshot(self) -> tuple[NDArray[np.float64], int]:
        return self.learned_.weights_.copy(), self.learned_.n_fits_

    def _diverged(self, record: EpochRecord) -> bool:
        """Whether ``record`` ends the learning (after a diverged epoch, every one does).

        On the first diverged epoch the learned term goes back to the one that ran the last
        epoch within the bound, and an UnstableConfigurationWarning says so.
        """
        if self.status_ == "diverged":
            return True
        rms = record.rms_error
        if self._first_rms is None and math.isfinite(rms):
            self._first_rms = rms
        limit = self.divergence_factor * (self._first_rms or 0.0)
        if math.isfinite(rms) and (rms <= limit or self._first_rms == 0.0):
            self._last_good = self._snapshot()
            return False
        self.status_ = "diverged"
        self.diverged_epoch_ = record.epoch
        self.learned_.weights_, self.learned_.n_fits_ = self._last_good
        warnings.warn(
            f"ILC diverged at epoch {record.epoch}: RMS error {rms:.4g} exceeds"
            f" divergence_factor {self.divergence_factor:g} x the first epoch's"
            f" {self._first_rms or float('nan'):.4g}; learning stopped, the learned term is the"
            " one of the last epoch within the bound",
            UnstableConfigurationWarning,
            stacklevel=3,
        )
        return True

    def update(self, error: ArrayLike, learned: ArrayLike | None = None) -> CouplingILC:
        """Learn from an epoch's errors logged elsewhere.

        Parameters
        ----------
        error : array-like, shape (n_steps + 1, n_dims)
            e(j) = F(j) - F_d at each control sample j of the epoch, N.
        learned : array-like, shape (n_steps + 1, n_dims), optional
            F_c(j) applied in that epoch, m; default: the current term at those samples.

        Returns
        -------
        self : CouplingILC
            The epoch is rejected (InvalidInputError, F_c unchanged) if anything is not finite.
        """
        shape = (self.coupled.n_steps + 1, self.coupled.n_dims)
        error = check_array("error", error, shape=shape)
        learned = self._applied(shape) if learned is None else check_array(
            "learned", learned, shape=shape)
        self._fit(error, learned)
        self.n_epochs_ += 1
        return self

    # -- learning ------------------------------------------------------------------------
    def _applied(self, shape: tuple[int, int]) -> NDArray[np.float64]:
        return self.learned_.value(self._phases(shape[0]))

    def _phases(self, n: int) -> NDArray[np.float64]:
        coupled = self.coupled
        decay = coupled.learned.phase_decay(coupled.dt_, coupled.time_scale)
        return decay ** np.arange(n)

    def _learn_from(self, record: EpochRecord) -> None:
        if not (np.all(np.isfinite(record.error)) and np.all(np.isfinite(record.learned))):
            raise InvalidInputError(
                f"epoch {record.epoch} rejected: its errors contain NaN or inf; the learned"
                " coupling term is unchanged")
        self._fit(record.error, record.learned)
        self.history_.append(record)
        self.n_epochs_ += 1

    def _fit(self, error: NDArray[np.float64], learned: NDArray[np.float64]) -> None:
        shifted = np.vstack([error[1:], error[-1:]])
        target = self.q * (learned + self.l * self.coupled.c * shifted)
        self.learned_.fit(self._phases(len(error)), target)

    def reset(self) -> None:
        """Forget F_c and the history."""
        self.learned_.reset()
        self.history_ = []
        self.n_epochs_ = 0
        self.status_ = "learning"
        self.diverged_epoch_ = None
        self._first_rms = None
        self._last_good = self._snapshot()
        self._in_epoch = False

    # -- persistence ---------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The coupled skill with its learned term, Q, L and the epoch count (no history)."""
        return {"coupled": self.coupled, "q": self.q, "l": self.l,
                "n_epochs": self.n_epochs_}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> CouplingILC:
        """Rebuild from :meth:`to_dict` output (without the history), validating it."""
        state = check_state("CouplingILC", data, ("coupled", "q", "l", "n_epochs"))
        learner = cls(state["coupled"], q=state["q"], l=state["l"])
        learner.n_epochs_ = check_int("n_epochs", state["n_epochs"], minimum=0)
        return learner


def _one_step_gain(dmp: Any, c2: float, dt: float) -> float:
    """Change of y after one control step per unit velocity-level input C held over it, with
    the acceleration-level c2 dC/dt = c2 / dt of a unit step (on a copy of the DMP's state)."""
    n = dmp.n_dims
    y = np.array(dmp.start_y, dtype=np.float64)
    yd = np.array(dmp.start_yd, dtype=np.float64)
    results = []
    for unit in (0.0, 1.0):
        coupling = np.zeros((2, n))
        coupling[0, 0] = unit
        coupling[1, 0] = unit * c2 / dt
        y_out, yd_out = y.copy(), yd.copy()
        status = K.agent_step(dmp.kernel_buffer.copy(), y_out, yd_out, coupling, n,
                              dmp.n_weights_per_dim)
        if status != K.Status.OK:
            raise InvalidInputError("the DMP's start state must be finite")
        results.append(y_out[0])
    return float(results[1] - results[0])
