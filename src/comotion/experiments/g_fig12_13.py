"""G-fig12-13: a drifting leader, a follower that learns to keep 0.4 m by ILC (G6, Sec. VI-D).

The leader (l_f = 0) follows ``y_L(t) = 0.4 + 0.2 sin(t pi/2)`` but drifts in epochs i = 1..5
by ``(i - 1) (0.005 t + 0.002 sin(t pi/2))`` (a systematic error of the plant: it drifts, then
stays where the drift left it); the follower (l_f = 1) starts from a straight vertical line
0.4 m away. Positions are measured with uniform noise. The comparison runs the same epochs
with feedback only (F_c kept at 0). Chosen (not given): the duration 4 s, vertical motion
z = 0.7 + 0.12 t for both, noise amplitude 0.01 m, 10 epochs, c2 = 30 s, 40 RBFs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..coupling import CouplingILC, EpochRecord, LearnedCouplingTerm, VirtualSpring
from ..sim.ideal import IdealPlant, LeaderDrift
from . import Check, ExperimentResult, RunContext, register
from ._g_common import cooperative_learner, distance_errors, imitated_dmp, rms, sample_times
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class GFig1213Params:
    """Parameters of G-fig12-13; their meaning and source are in the module docstring."""

    epochs: int = param(10, ge=1, le=1000, unit="epochs")
    drift_epochs: int = param(5, ge=0, le=1000, unit="epochs")
    drift_rate: float = param(0.005, ge=-1.0, le=1.0, unit="m/s")
    drift_amplitude: float = param(0.002, ge=0.0, le=1.0, unit="m")
    k: float = param(20.0, gt=0.0, le=100000.0, unit="N/m")
    c: float = param(0.5, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(30.0, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    noise: float = param(0.01, ge=0.0, le=0.1, unit="m")
    duration: float = param(4.0, gt=0.0, le=600.0, unit="s")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    distance: float = param(0.4, gt=0.0, le=10.0, unit="m")
    amplitude: float = param(0.2, ge=0.0, le=2.0, unit="m")
    omega: float = param(float(np.pi / 2), gt=0.0, le=100.0, unit="rad/s")
    z_rate: float = param(0.12, ge=-1.0, le=1.0, unit="m/s")
    n_basis: int = param(40, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")


def _learner(params: GFig1213Params) -> CouplingILC:
    T = sample_times(params.duration, params.dt)
    z = 0.7 + params.z_rate * T
    leader = np.c_[np.full_like(T, 0.75),
                   params.distance + params.amplitude * np.sin(params.omega * T), z]
    follower = np.c_[np.full_like(T, 0.75), np.zeros_like(T), z]
    dmps = [imitated_dmp(T, Y, params.n_weights) for Y in (leader, follower)]
    return cooperative_learner(
        dmps, VirtualSpring(params.k, [0.0, params.distance, 0.0]), params,
        learned=LearnedCouplingTerm(3, params.n_basis, params.duration, dmps[0].alpha_x),
        leader_follower=(0.0, 1.0))


def _plant(params: GFig1213Params, rng: np.random.Generator) -> IdealPlant:
    drift = LeaderDrift(2, 3, agent=0, axis=1, rate=params.drift_rate,
                        amplitude=params.drift_amplitude, omega=params.omega,
                        last_epoch=params.drift_epochs)
    return IdealPlant(2, 3, params.dt, noise=params.noise, offset=drift, rng=rng)


@register(
    "G-fig12-13",
    title="Follower learns to keep its distance from a drifting leader",
    source="G6, Figs. 12-13 (Sec. VI-D)",
    params=GFig1213Params(),
    reported={"ilc_rms": "falls despite the drift", "feedback_only_rms": "far bigger"},
)
def run(params: GFig1213Params, ctx: RunContext) -> ExperimentResult:
    desired = [0.0, params.distance, 0.0]
    learner = _learner(params)
    ilc = learner.learn(_plant(params, ctx.rng), params.epochs)
    ctx.progress(1, 2)
    feedback_learner = _learner(params)
    feedback_plant = _plant(params, ctx.rng)
    feedback = [feedback_learner.execute(feedback_plant) for _ in range(params.epochs)]
    ctx.progress(2, 2)
    ilc_rms = [rms(distance_errors(r, desired)) for r in ilc]
    fb_rms = [rms(distance_errors(r, desired)) for r in feedback]
    after = slice(params.drift_epochs, None)
    ilc_after = float(np.mean(ilc_rms[after])) if ilc_rms[after] else float("nan")
    fb_after = float(np.mean(fb_rms[after])) if fb_rms[after] else float("nan")
    during = slice(1, params.drift_epochs)
    ratio_during = float(np.mean(np.divide(fb_rms[during], ilc_rms[during]))) if (
        fb_rms[during]) else float("nan")
    measured = {
        "rms_distance_error_ilc_m": ilc_rms,
        "rms_distance_error_feedback_only_m": fb_rms,
        "rms_after_drift_ilc_m": ilc_after,
        "rms_after_drift_feedback_only_m": fb_after,
        "feedback_over_ilc_after_drift": fb_after / ilc_after,
        "feedback_over_ilc_during_drift": ratio_during,
        "leader_max_deviation_from_original_m": float(np.abs(
            ilc[-1].command[:, 0] - ilc[0].command[:, 0]).max()),
    }
    checks = [
        Check.at_least("feedback-only RMS over ILC RMS after the drift stops",
                       fb_after / ilc_after, 5.0, reported="ILC RMS far below feedback-only"),
        Check.at_least("feedback-only RMS over ILC RMS while drifting (epochs 2-5)",
                       ratio_during, 2.0, reported="ILC better despite the drift"),
        Check.at_most("ILC RMS of the last epoch relative to the first", ilc_rms[-1] /
                      ilc_rms[0], 0.2, reported="RMS clearly reduced"),
    ]
    figures = {"trajectories": _trajectory_figure(ilc),
               "rms": _rms_figure(ilc_rms, fb_rms, params.drift_epochs)}
    return ExperimentResult(measured, checks, figures, notes=(
        "Duration, vertical motion, noise amplitude (0.01 m), c2 and the F_c basis are chosen;"
        " the drift law, d_d = 0.4 m and the leader/follower roles are the paper's. 'Drift"
        " stops' is read as: from epoch 6 on the leader keeps the epoch-5 drift. The leader's"
        " commanded path does not change (measured, not checked: with l_f = 0 it holds by"
        " construction; tests/coupling covers the leader/follower roles)."))


def _trajectory_figure(records: list[EpochRecord]) -> Any:
    fig, axes = new_figure(1, 1, height_per_row=3.6)
    ax = axes[0, 0]
    first, last = records[0], records[-1]
    for r in records:
        ax.plot(r.true_position[:, 0, 1], r.true_position[:, 0, 2], color="0.6", lw=0.5)
        ax.plot(r.true_position[:, 1, 1], r.true_position[:, 1, 2], color="tab:blue", lw=0.5)
    ax.plot(first.command[:, 1, 1], first.command[:, 1, 2], "g--", label="follower, epoch 1")
    ax.plot(last.true_position[:, 1, 1], last.true_position[:, 1, 2], "r--",
            label=f"follower, epoch {last.epoch}")
    ax.plot(last.true_position[:, 0, 1], last.true_position[:, 0, 2], "k-.",
            label="leader, final (drifted)")
    ax.set(xlabel="y [m]", ylabel="z [m]", title="Leader (grey) and follower (blue), all epochs")
    ax.legend(fontsize=7)
    return fig


def _rms_figure(ilc_rms: list[float], fb_rms: list[float], drift_epochs: int) -> Any:
    fig, axes = new_figure(1, 1, height_per_row=3.0)
    ax = axes[0, 0]
    epochs = np.arange(1, len(ilc_rms) + 1)
    ax.semilogy(epochs, ilc_rms, "o-", label="ILC")
    ax.semilogy(epochs, fb_rms, "s--", label="feedback only")
    ax.axvline(drift_epochs + 0.5, color="0.5", ls=":", label="drift stops")
    ax.set(xlabel="epoch", ylabel="RMS distance error [m]")
    ax.legend(fontsize=7)
    return fig
