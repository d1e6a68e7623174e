"""G-fig7: two simulated arms coupled by a virtual spring, the coupling learned by ILC (G6).

Trajectories of the paper (world frame; the paper's right arm is in a mirrored base frame, so
its y = 0.4 m is y = -0.4 m here and the arms are d_d = 0.8 m apart along y)::

    left:  x = 0.75,  y =  0.4 + A sin(t pi/2),  z = 0.7 + 0.12 t
    right: x = 0.75,  y = -0.4,                  z = 0.7 + 0.14 t

k = 20 N/m, Q = 0.99, L = 1, c = 0.5, 10 epochs, both arms adapt (l_f1 = l_f2 = 1), and again
with uniform position noise of amplitude 0.01 m on the measured positions. Chosen (not given):
the duration 4 s (one full sine period, as in G-fig8-9 where sin(t pi/5) spans 10 s),
c2 = 30 s (the paper's value for Fig. 2), 40 RBFs for F_c on the DMP phase, 30 weights per DOF.
The distance error is |(p_1 - p_2) - d_d| of the true (noise-free) positions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..coupling import CouplingILC, EpochRecord, LearnedCouplingTerm, VirtualSpring
from ..sim.ideal import IdealPlant
from . import Check, ExperimentResult, RunContext, register
from ._g_common import cooperative_learner, distance_errors, imitated_dmp, rms, sample_times
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class GFig7Params:
    """Parameters of G-fig7; their meaning and source are in the module docstring."""

    epochs: int = param(10, ge=1, le=1000, unit="epochs")
    k: float = param(20.0, gt=0.0, le=100000.0, unit="N/m")
    c: float = param(0.5, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(30.0, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    noise: float = param(0.01, ge=0.0, le=0.1, unit="m")
    duration: float = param(4.0, gt=0.0, le=600.0, unit="s")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    amplitude: float = param(0.2, ge=0.0, le=2.0, unit="m")
    omega: float = param(float(np.pi / 2), gt=0.0, le=100.0, unit="rad/s")
    z_rate_left: float = param(0.12, ge=-1.0, le=1.0, unit="m/s")
    z_rate_right: float = param(0.14, ge=-1.0, le=1.0, unit="m/s")
    distance: float = param(0.8, gt=0.0, le=10.0, unit="m")
    n_basis: int = param(40, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")


def trajectories(params: GFig7Params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sample times and the left and right arms' original trajectories (n, 3), m."""
    T = sample_times(params.duration, params.dt)
    half = params.distance / 2.0
    left = np.c_[np.full_like(T, 0.75), half + params.amplitude * np.sin(params.omega * T),
                 0.7 + params.z_rate_left * T]
    right = np.c_[np.full_like(T, 0.75), np.full_like(T, -half),
                  0.7 + params.z_rate_right * T]
    return T, left, right


def learn(params: GFig7Params, noise: float, rng: np.random.Generator
          ) -> tuple[list[EpochRecord], CouplingILC]:
    """Run the ILC epochs with the given noise amplitude (m)."""
    T, left, right = trajectories(params)
    dmps = [imitated_dmp(T, Y, params.n_weights) for Y in (left, right)]
    spring = VirtualSpring(params.k, [0.0, params.distance, 0.0])
    learner = cooperative_learner(
        dmps, spring, params,
        learned=LearnedCouplingTerm(3, params.n_basis, params.duration, dmps[0].alpha_x))
    plant = IdealPlant(2, 3, params.dt, noise=noise, rng=rng)
    return learner.learn(plant, params.epochs), learner


FINAL_ERROR_M = 0.003  # the paper's final max distance error bound (m)


@register(
    "G-fig7",
    title="Bimanual coupling by a virtual spring, learned by ILC",
    source="G6, Fig. 7 (G3, G4)",
    params=GFig7Params(),
    reported={"final_max_distance_error_m":
              f"< {FINAL_ERROR_M:g} (at the very start of the motion)",
              "error_reduction": "considerable after very few epochs",
              "noise": "approach hardly affected by position noise of 0.01 m"},
)
def run(params: GFig7Params, ctx: RunContext) -> ExperimentResult:
    desired = [0.0, params.distance, 0.0]
    clean, _ = learn(params, 0.0, ctx.rng)
    ctx.progress(1, 2)
    noisy, _ = learn(params, params.noise, ctx.rng)
    ctx.progress(2, 2)
    clean_errors = [distance_errors(r, desired) for r in clean]
    noisy_errors = [distance_errors(r, desired) for r in noisy]
    clean_rms = [rms(e) for e in clean_errors]
    noisy_rms = [rms(e) for e in noisy_errors]
    final = clean_errors[-1]
    duration = clean[-1].t[-1]
    at = float(clean[-1].t[int(np.argmax(final))])
    early = min(3, len(clean_rms)) - 1
    measured = {
        "rms_distance_error_m": clean_rms,
        "rms_distance_error_noisy_m": noisy_rms,
        "final_max_distance_error_m": float(final.max()),
        "final_max_distance_error_time_s": at,
        "rms_reduction_factor": clean_rms[0] / clean_rms[-1],
        "final_rms_true_distance_error_noisy_m": noisy_rms[-1],
        "uncoupled_max_distance_error_m": float(_uncoupled_error(params).max()),
    }
    checks = [
        Check.at_most("final max distance error (no noise), m", final.max(), FINAL_ERROR_M,
                      reported=f"< {FINAL_ERROR_M:g}"),
        Check.at_least("RMS error reduction from epoch 1 to the last", clean_rms[0] /
                       clean_rms[-1], 10.0, reported="error falls considerably"),
        Check.at_most(f"RMS after epoch {early + 1} relative to epoch 1",
                      clean_rms[early] / clean_rms[0], 1.0 / 3.0,
                      reported="considerably reduced after very few epochs"),
        Check.true("final max error occurs at the start (first 10% of the motion)",
                   at <= 0.1 * duration, reported="at the very start"),
        Check.at_most("final RMS true distance error with 0.01 m noise, m", noisy_rms[-1],
                      0.01, reported="hardly affected by noise"),
    ]
    figures = {"distance": _figure(params, clean, clean_rms, noisy_rms)}
    return ExperimentResult(measured, checks, figures, notes=(
        "Duration 4 s, c2 = 30 s, 40 RBFs for F_c and 30 DMP weights per DOF are chosen; the"
        " paper gives k, Q, L, c, the trajectories, d_d and the noise amplitude."))


def _uncoupled_error(params: GFig7Params) -> np.ndarray:
    _, left, right = trajectories(params)
    return np.linalg.norm(left - right - [0.0, params.distance, 0.0], axis=1)


def _figure(params: GFig7Params, records: list[EpochRecord], clean_rms: list[float],
            noisy_rms: list[float]) -> Any:
    fig, axes = new_figure(2, 1, height_per_row=3.0)
    top, bottom = axes[:, 0]
    T, left, right = trajectories(params)
    top.plot(T, np.linalg.norm(left - right, axis=1), "g--", label="uncoupled")
    for r in records:
        d = np.linalg.norm(r.true_position[:, 0] - r.true_position[:, 1], axis=1)
        last = r is records[-1]
        top.plot(r.t, d, "r-." if last else "b-", lw=1.6 if last else 0.6,
                 label=f"epoch {r.epoch}" if last or r.epoch <= 2 else None)
    top.set(xlabel="t [s]", ylabel="distance [m]", title="Distance between the arms")
    top.legend(fontsize=7)
    epochs = np.arange(1, len(clean_rms) + 1)
    bottom.semilogy(epochs, clean_rms, "o-", label="no noise")
    bottom.semilogy(epochs, noisy_rms, "s--", label=f"noise {params.noise:g} m")
    bottom.set(xlabel="epoch", ylabel="RMS distance error [m]")
    bottom.legend(fontsize=7)
    return fig
