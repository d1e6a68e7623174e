"""K-dmp: the time-based DMP of K1 (moving linear goal, sigmoidal canonical system).

The K paper gives alpha = 0.75, beta = alpha / 4, alpha_xi = 1 and a 200 Hz sampling rate; these
gains only make sense per sample (an integration step of one sample, time in samples: a 5 s
trial is T = 1000). Read as per-second gains, the DMP would lag its moving goal by seconds and
not reach its goal within the trial; this experiment measures both readings. Weights are set by
hand, as in the paper ("generated manually"); the values here are chosen.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..dmp import TimeDMP, sigmoid_phase
from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._plotting import new_figure

# "Reaches the goal": within 1 mm, fixed, so that no start or goal makes the check vacuous (a
# tolerance of 1 % of |g - s| grew with the input: 1e306 cm for a start of 1e308 cm).
_GOAL_TOLERANCE_CM = 0.1


@dataclass(frozen=True)
class KDmpParams:
    """Parameters of K-dmp; their meaning and source are in the module docstring."""

    duration_samples: int = param(1000, ge=10, le=1000000, unit="samples")
    sampling_hz: float = param(200.0, gt=0.0, le=10000.0, unit="Hz")
    alpha: float = param(0.75, gt=0.0, le=10.0, unit="1/sample")
    alpha_xi: float = param(1.0, gt=0.0, le=100.0, unit="1")
    alpha_w: float = param(1.0, gt=0.0, le=100.0, unit="1")
    start_cm: float = param(-5.0, ge=-1000.0, le=1000.0, unit="cm")
    goal_cm: float = param(5.0, ge=-1000.0, le=1000.0, unit="cm")
    weights: list[float] = param(
        [0.0, 0.1, 0.25, 0.35, 0.25, 0.1, -0.1, -0.2, -0.1, 0.0], ge=-1000.0, le=1000.0, unit="1")
    settle_samples: int = param(200, ge=1, le=1000000, unit="samples")


def _rollout(params: KDmpParams, dt: float, duration: float, weights: list[float]
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, TimeDMP]:
    dmp = TimeDMP(1, execution_time=duration, dt=dt, n_weights_per_dim=len(weights),
                  alpha=params.alpha, alpha_xi=params.alpha_xi, alpha_w=params.alpha_w)
    dmp.weights = np.asarray(weights, dtype=float)[None, :]
    dmp.configure(start_y=[params.start_cm], goal_y=[params.goal_cm])
    dmp.reset()
    run = duration + params.settle_samples * dt
    T, Y, _, R = dmp.rollout(run)
    return T, Y[:, 0], R[:, 0], dmp


@register(
    "K-dmp",
    title="Time-based DMP with moving goal and sigmoidal phase (K1)",
    source="K1 (eqs 1-6)",
    params=KDmpParams(),
    reported={"alpha": 0.75, "beta": "alpha/4", "alpha_xi": 1.0, "sampling_hz": 200,
              "initial_state": "y = r = s, dy = dz = 0"},
)
def run(params: KDmpParams, ctx: RunContext) -> ExperimentResult:
    n = int(params.duration_samples)
    weights = list(params.weights)
    zero = [0.0] * len(weights)
    span = abs(params.goal_cm - params.start_cm)
    # Reading 1: gains per sample (dt = 1 sample).
    T, Y, R, dmp = _rollout(params, 1.0, float(n), weights)
    _, Y0, R0, _ = _rollout(params, 1.0, float(n), zero)
    # Reading 2: the same numbers as gains per second at the paper's sampling rate.
    dt_s = 1.0 / params.sampling_hz
    T_s, Y_s, R_s, _ = _rollout(params, dt_s, n * dt_s, zero)
    at_end = int(np.searchsorted(T, n))
    xi = sigmoid_phase(T, float(n), params.alpha_xi)
    lag_per_sample = float(np.max(np.abs(Y0[: at_end + 1] - R0[: at_end + 1])))
    lag_per_second = float(np.max(np.abs(Y_s - R_s)))
    final_error = float(abs(Y[-1] - params.goal_cm))
    final_error_s = float(abs(Y_s[-1] - params.goal_cm))
    ctx.progress(1, 1)
    checks = [
        Check.at_most("distance to g after T + settle (cm), gains per sample", final_error,
                      _GOAL_TOLERANCE_CM, reported="reaches the goal"),
        Check.at_most("max |y - r| with zero weights / |g - s|, gains per sample",
                      lag_per_sample / span, 0.05, reported="follows the moving goal"),
        Check.at_least("xi(0)", float(xi[0]), 1.0 - 1e-12, reported=1.0),
        Check.at_most("xi(T + 10 samples): forcing switched off after T", float(xi[at_end + 10]),
                      1e-3, reported="sigmoid centred at T"),
    ]
    measured = {
        "final_error_cm_per_sample_gains": final_error,
        "final_error_cm_per_second_gains": final_error_s,
        "max_lag_cm_per_sample_gains": lag_per_sample,
        "max_lag_cm_per_second_gains": lag_per_second,
        "max_shape_deviation_cm": float(np.max(np.abs(Y - Y0))),
        "xi_at_T": float(xi[at_end]),
    }
    notes = (
        "Gains read per sample. Read per second at 200 Hz the same DMP lags its moving goal by "
        f"{lag_per_second:.2f} cm and ends {final_error_s:.2f} cm short of the goal, so the "
        "per-sample reading is the one consistent with the paper's figures."
    )
    return ExperimentResult(measured, checks, _figures(T, Y, Y0, R, xi, n, T_s, Y_s, R_s),
                            notes=notes)


def _figures(T, Y, Y0, R, xi, n, T_s, Y_s, R_s) -> dict[str, Any]:
    fig, axes = new_figure(2, 1)
    ax = axes[0, 0]
    ax.plot(T, R, ":", color="0.4", label="moving goal r")
    ax.plot(T, Y0, label="y, zero weights")
    ax.plot(T, Y, label="y, hand-set weights")
    ax.axvline(n, color="0.7", lw=0.8)
    ax.set_ylabel("position (cm)")
    ax.set_title("Time-based DMP, gains per sample")
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    ax.plot(T, xi, label="xi (sigmoidal phase)")
    ax.plot(T_s / T_s[-1] * T[-1], (Y_s - Y_s[0]) / (R_s[-1] - R_s[0]), "--",
            label="y, gains per second (normalised)")
    ax.set_xlabel("t (samples)")
    ax.legend(fontsize=8)
    return {"time_dmp": fig}
