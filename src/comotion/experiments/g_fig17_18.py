"""G-fig17-18: changing the duration of an environment-coupled DMP (G6, Sec. VII).

A DMP from 1.4 m to 0.7 m with tau = 6 s learns F_c (F_d = 0) to stop at an obstacle at 1.0 m
without pressing on it. Then it runs with tau_new = 2 tau = 12 s: F_c's phase slows with tau,
and c2 dC/dt is scaled by tau_new / tau. The paths and forces should match after the time
scaling t -> t / 2. The same run without the c2 scaling shows why the factor is needed.
Chosen (not given): obstacle stiffness 500 N/m, c2 = 30 s, 10 learning epochs, epochs of
1.5 tau, F_c on its own phase (decay 1 over the epoch, 30 RBFs). Q, L, c are the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..coupling import EpochRecord
from . import Check, ExperimentResult, RunContext, register
from ._g_common import contact_learner
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class GFig1718Params:
    """Parameters of G-fig17-18; their meaning and source are in the module docstring."""

    epochs: int = param(10, ge=1, le=1000, unit="epochs")
    start: float = param(1.4, ge=-10.0, le=10.0, unit="m")
    goal: float = param(0.7, ge=-10.0, le=10.0, unit="m")
    duration: float = param(6.0, gt=0.0, le=600.0, unit="s")
    tau_ratio: int = param(2, ge=1, le=10, unit="1")
    surface: float = param(1.0, ge=-10.0, le=10.0, unit="m")
    stiffness: float = param(500.0, gt=0.0, le=100000.0, unit="N/m")
    c: float = param(0.5, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(30.0, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    epoch_factor: float = param(1.5, ge=1.0, le=10.0, unit="1")
    alpha_fc: float = param(1.0, ge=0.0, le=100.0, unit="1")
    n_basis: int = param(30, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")


def _mismatch(slow: np.ndarray, fast: np.ndarray, ratio: int) -> float:
    return float(np.abs(slow[::ratio][:len(fast)] - fast[:len(slow[::ratio])]).max())


def _scaled_pair(learner: Any, plant: Any, tau: float, ratio: int, *, scale_c2: bool = True
                 ) -> tuple[EpochRecord, EpochRecord]:
    """One epoch at tau and one at ratio * tau (no learning); the learner is left at tau."""
    coupled = learner.coupled
    base = learner.execute(plant)
    coupled.scale_c2_with_tau = scale_c2
    coupled.configure(execution_time=ratio * tau)
    scaled = learner.execute(plant)
    coupled.scale_c2_with_tau = True
    coupled.configure(execution_time=tau)
    return base, scaled


def _relative(base: EpochRecord, scaled: EpochRecord, ratio: int, force_scale: float
              ) -> tuple[float, float]:
    path = base.command[:, 0, 0]
    return (_mismatch(scaled.command[:, 0, 0], path, ratio) / float(np.ptp(path)),
            _mismatch(scaled.force[:, 0, 0], base.force[:, 0, 0], ratio) / force_scale)


@register(
    "G-fig17-18",
    title="Duration modulation of an environment-coupled DMP",
    source="G6, Figs. 17-18 (Sec. VII)",
    params=GFig1718Params(),
    reported={"paths_and_forces": "match after time scaling t -> t/2 when c2 dC/dt is scaled"
              " by tau_new / tau"},
)
def run(params: GFig1718Params, ctx: RunContext) -> ExperimentResult:
    ratio = int(params.tau_ratio)
    tau = params.duration
    feedback, plant = contact_learner(params, desired_force=0.0, contact_threshold=None)
    fb_base, fb_scaled = _scaled_pair(feedback, plant, tau, ratio)
    contact_scale = float(np.ptp(fb_base.force[:, 0, 0]))
    learner, plant = contact_learner(params, desired_force=0.0, contact_threshold=None)
    learner.learn(plant, params.epochs, progress=lambda i, n: ctx.progress(i, n))
    base, scaled = _scaled_pair(learner, plant, tau, ratio)
    _, unscaled = _scaled_pair(learner, plant, tau, ratio, scale_c2=False)
    learned_range = float(np.ptp(base.force[:, 0, 0]))
    fb_path, fb_force = _relative(fb_base, fb_scaled, ratio, contact_scale)
    path, force = _relative(base, scaled, ratio, learned_range)
    no_path, no_force = _relative(base, unscaled, ratio, learned_range)
    measured = {
        "feedback_only_force_range_N": contact_scale,
        "learned_force_range_N": learned_range,
        "feedback_only_path_mismatch_over_range": fb_path,
        "feedback_only_force_mismatch_over_force_range": fb_force,
        "learned_path_mismatch_over_range": path,
        "learned_force_mismatch_over_learned_force_range": force,
        "learned_force_mismatch_over_contact_force_range": force * learned_range /
        contact_scale,
        "learned_path_mismatch_without_c2_scaling_over_range": no_path,
        "learned_force_mismatch_without_c2_scaling_over_learned_force_range": no_force,
    }
    checks = [
        Check.at_most("learned F_c: path mismatch / path range", path, 0.01, reported="match"),
        Check.at_most("learned F_c: force mismatch / learned force range", force, 0.01,
                      reported="match"),
        Check.true("without the c2 scaling the learned forces match worse", no_force > force,
                   reported="c2 dC/dt must be scaled by tau_new / tau"),
    ]
    figures = {"paths": _figure(base, scaled, ratio, "command", "z [m]", params),
               "forces": _figure(base, scaled, ratio, "force", "F [N]", params)}
    notes = ("Mismatch = max |x_2tau(2 t) - x_tau(t)| over the samples, divided by the range of"
             " x_tau(t) of the same (learned) motion; the criterion is 1 % of that range, for the"
             " path and for the force.")
    if not checks[1].holds:
        notes += (
            f" The forces do not match: after learning with F_d = 0 the remaining contact force"
            f" has a range of only {learned_range:.3g} N, and the mismatch is {force:.0%} of it."
            f" Relative to the contact force of the unlearned motion ({contact_scale:.3g} N) it"
            f" would be {measured['learned_force_mismatch_over_contact_force_range']:.2%}, which"
            " is not the criterion. The mismatch is the obstacle stiffness times a"
            " sub-millimetre path difference from sampling C at the control rate over two"
            " different durations.")
    notes += (f" Without learning (F_c = 0, not a claim of the paper) the path matches to"
              f" {fb_path:.2%} and the force to {fb_force:.1%} of its range: the sharp force rise"
              " at impact is sampled differently.")
    return ExperimentResult(measured, checks, figures, notes=notes)


def _figure(base: EpochRecord, scaled: EpochRecord, ratio: int, field: str, label: str,
            params: GFig1718Params) -> Any:
    fig, axes = new_figure(2, 1, height_per_row=2.6)
    a = getattr(base, field)[:, 0, 0]
    b = getattr(scaled, field)[:, 0, 0]
    tau = params.duration
    axes[0, 0].plot(base.t, a, "r-", label=f"tau = {tau:g} s")
    axes[0, 0].plot(scaled.t, b, "b--", label=f"tau = {ratio * tau:g} s")
    axes[1, 0].plot(base.t, a, "r-", label=f"tau = {tau:g} s")
    axes[1, 0].plot(scaled.t / ratio, b, "b--", label=f"tau = {ratio * tau:g} s, t / {ratio}")
    axes[0, 0].set(ylabel=label)
    axes[1, 0].set(xlabel="t [s]", ylabel=label)
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    return fig
