"""V-fig6: saliency of the four entities over one approach-and-grasp trial, a = 5 mm (V4).

One simulated pouring trial (:mod:`comotion.sim.gaze_scene`), saliencies with task acuity
a = 5 mm. Shaded: localisation phases; white: head movements. Reported: about 7 s from the first
localisation to the grasp, the first 4 s spent bringing every uncertainty below d_max; object
saliencies drop to zero after a few localisations and stay there; the hands' saliency rises
while the arms move and the gaze returns to them. Simulation parameters are chosen, not given
(see :class:`comotion.sim.gaze_scene.PouringConfig`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..sim.gaze_scene import ENTITY_LABELS, PouringTrial, run_pouring_trial
from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class VFig6Params:
    """Parameters of V-fig6; their meaning and source are in the module docstring."""

    acuity_mm: float = param(5.0, gt=0.0, le=1000.0, unit="mm")
    seed: int = param(6, ge=0, le=4294967295, unit="1")


TASK_DURATION_S = 7.0  # the paper's pouring trial, s
SERVO_S = 4.0  # the paper's time to bring every entity's uncertainty below d_max, s


@register("V-fig6", title="Saliency of hands, cup and juice over one pouring trial",
          source="V4, Fig. 6", params=VFig6Params(),
          reported={"task_duration_s": f"about {TASK_DURATION_S:g}",
                    "uncertainty_reduction_s": f"about {SERVO_S:g}",
                    "objects": "saliency drops to zero after a few localisations, stays there",
                    "hands": "saliency rises while the arms move; gaze returns to them"})
def run(params: VFig6Params, ctx: RunContext) -> ExperimentResult:
    trial = run_pouring_trial(params.acuity_mm * 1e-3, ctx.rng)
    servo = trial.servo_start
    moving = trial.times >= servo if np.isfinite(servo) else np.zeros_like(trial.times, bool)
    object_relapses = [_relapses(trial.saliency[:, i]) for i in (2, 3)]
    localisations_to_zero = [_localisations_until_zero(trial, i) for i in (2, 3)]
    hand_rises = [_rises(trial.saliency[moving, i]) for i in (0, 1)]
    hand_relocalised = [_relocalised_after_rise(trial, i, moving) for i in (0, 1)]
    measured = {
        "success": trial.success,
        "servo_start_s": servo,
        "task_duration_s": trial.duration,
        "head_movements": trial.head_movements,
        "localisations": trial.localisations,
        "grasp_errors_mm": (1e3 * trial.grasp_errors).tolist(),
        "object_localisations_until_zero": localisations_to_zero,
        "object_saliency_relapses": object_relapses,
        "hand_saliency_rises_during_servo": hand_rises,
        "hand_updates_after_rise": hand_relocalised,
    }
    checks = [
        Check.close("time to bring all entities below d_max [s]", servo, SERVO_S, atol=1.5),
        Check.close("task duration [s]", trial.duration, TASK_DURATION_S,
                    atol=2.0),
        Check.true("object saliencies reach 0 and stay there",
                   all(r == 0 for r in object_relapses)
                   and all(n is not None for n in localisations_to_zero),
                   criterion="zero reached, never positive again"),
        Check.true("hand saliencies rise while the arms move",
                   all(r > 0 for r in hand_rises), criterion="rises after servo start"),
        Check.true("gaze returns to the hands after their saliency rose",
                   all(hand_relocalised), criterion="hand uncertainty drops again later"),
    ]
    notes = ("Durations differ from the paper where the simulation's timing constants "
             "(head speed, localisation time, servo speed) differ from ARMAR-III's; those are "
             "chosen values." if not (checks[0].holds and checks[1].holds) else "")
    return ExperimentResult(measured=measured, checks=checks, notes=notes,
                            figures={"saliency": _figure(trial)})


def _relapses(saliency: np.ndarray) -> int:
    zero = np.flatnonzero(saliency == 0.0)
    if len(zero) == 0:
        return 0
    after = saliency[zero[0]:]
    return int(np.count_nonzero((after[1:] > 0.0) & (after[:-1] == 0.0)))


def _localisations_until_zero(trial: PouringTrial, index: int) -> int | None:
    zero = np.flatnonzero(trial.saliency[:, index] == 0.0)
    if len(zero) == 0:
        return None
    drops = np.count_nonzero(np.diff(trial.radius[: zero[0] + 1, index]) < 0.0)
    return int(drops)


def _rises(saliency: np.ndarray) -> int:
    return int(np.count_nonzero(np.diff(saliency) > 0.0))


def _relocalised_after_rise(trial: PouringTrial, index: int, moving: np.ndarray) -> bool:
    radius = trial.radius[moving, index]
    rising = np.flatnonzero(np.diff(radius) > 0.0)
    return bool(len(rising) and np.any(np.diff(radius[rising[0]:]) < 0.0))


def _figure(trial: PouringTrial) -> Any:
    fig, axes = new_figure(1, 1, height_per_row=3.4)
    ax = axes[0, 0]
    _shade(ax, trial.times, trial.localising)
    for index, label in enumerate(ENTITY_LABELS):
        ax.plot(trial.times, trial.saliency[:, index], label=label.replace("_", " "))
    if np.isfinite(trial.servo_start):
        ax.axvline(trial.servo_start, color="k", lw=0.8, ls="--", label="servoing starts")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("saliency s [nats]")
    ax.legend(fontsize=8)
    return fig


def _shade(ax: Any, times: np.ndarray, mask: np.ndarray) -> None:
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    step = times[1] - times[0] if len(times) > 1 else 0.0
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(times[start], times[stop - 1] + step, color="tab:blue", alpha=0.12, lw=0)
