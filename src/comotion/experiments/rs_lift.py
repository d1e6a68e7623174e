"""RS-two-arm-lift: two arms lift robosuite's pot together, the squeeze through it learned away.

The TwoArmLift skill of :mod:`comotion.tasks.robosuite` (DMPs demonstrated once and generalised
to each episode's handle poses; the lift-and-hold a wrench-coupled pose DMP in the pot's frame)
runs for seeded episodes of robosuite's placement randomisation, three variants side by side on
the same seeds (the ablations' episodes are the first of the ILC's): uncoupled (``none``),
coupled through the measured wrist wrenches without learning (``coupled``), and coupled with the
coupling term learned by G's ILC (``ilc``; the learned term kept as a function of the
placement's yaw, see :class:`comotion.tasks.robosuite.PlacementFit`). A fourth series runs the
ILC variant with a second kind of arm beside a Panda.

Targets (chosen for this task): with ILC, success (robosuite's own check, the pot 10 cm above
the table) with the pot tilted less than 30 degrees in >= 95 % of the episodes, and the
internal-force RMS of the last 5 episodes at most 1/5 of the first 5's.

robosuite lives in ``.venv-robosuite`` (docs/robosuite.md): where robosuite is importable the
series run in-process; elsewhere, when ``.venv-robosuite`` exists, each series runs as
``comotion robosuite run ... --json`` in it; otherwise the experiment reports that it did not
run and why.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._plotting import new_figure
from ._rs_series import not_run, reason_not_runnable
from ._rs_series import series as run_series

__all__ = ["RSLiftParams", "run"]

SUCCESS_TARGET = 0.95
TILT_LIMIT_DEG = 30.0
FORCE_RATIO_TARGET = 0.2
VARIANTS = ("none", "coupled", "ilc")


@dataclass(frozen=True)
class RSLiftParams:
    """Parameters of RS-two-arm-lift."""

    episodes: int = param(50, ge=10, le=10000, unit="episodes")
    ablation_episodes: int = param(50, ge=1, le=10000, unit="episodes")
    other_arm_episodes: int = param(20, ge=1, le=10000, unit="episodes")
    robot: str = "Panda"
    other_robot: str = "IIWA"
    configuration: str = "parallel"
    video: bool = True


def _ok(row: dict[str, Any]) -> bool:
    return bool(row["success"]) and row["tilt_deg_max"] < TILT_LIMIT_DEG


def _measure(summary: dict[str, Any]) -> dict[str, Any]:
    rows = summary["rows"]
    rms = summary["internal_force_rms_N"]
    # a series shorter than two windows compares overlapping episodes: no ratio
    return {
        "robots": summary["robots"],
        "success_rate": summary["success_rate"],
        "success_with_tilt_below_30_deg": float(np.mean([_ok(r) for r in rows])),
        "internal_force_rms_N": [r["internal_force_rms_N"] for r in rows],
        "internal_force_peak_N": [r["internal_force_peak_N"] for r in rows],
        "tilt_deg_max": [r["tilt_deg_max"] for r in rows],
        "relative_position_error_m": [r["relative_position_error_m"] for r in rows],
        "reward": [r["reward"] for r in rows],
        "rms_first_N": rms["first"],
        "rms_last_N": rms["last"],
        "force_ratio_last_over_first": rms["last"] / rms["first"]
        if rms["first"] > 0 and len(rows) >= 2 * rms["window"] else float("nan"),
        "failed_episodes": [r["episode"] for r in rows if not _ok(r)],
    }


@register(
    "RS-two-arm-lift",
    title="robosuite TwoArmLift: DMPs generalised to the handles, wrench coupling learned by ILC",
    source="robosuite TwoArmLift; G coupling ILC",
    params=RSLiftParams(),
    quick=replace(RSLiftParams(), episodes=20, ablation_episodes=3, other_arm_episodes=2,
                  video=False),
    reported={"success_rate": f">= {SUCCESS_TARGET:.0%} with tilt < {TILT_LIMIT_DEG:g} deg",
              "force_ratio": f"<= {FORCE_RATIO_TARGET} (last 5 / first 5 episodes, ILC)"},
)
def run(params: RSLiftParams, ctx: RunContext) -> ExperimentResult:
    reason = reason_not_runnable()
    if reason is not None:
        return not_run(reason)
    seed = int(ctx.rng.integers(2**31))
    robots = (params.robot, params.robot)
    series, media = {}, {}
    for i, learner in enumerate(VARIANTS):
        film = params.video and learner == "ilc"
        n = params.episodes if learner == "ilc" else params.ablation_episodes
        summary, films = run_series("TwoArmLift", robots, learner, n, seed,
                                    params.configuration, film)
        series[learner] = _measure(summary)
        media.update({f"ilc_{name}": data for name, data in films.items()})
        ctx.progress(i + 1, len(VARIANTS) + 1)
    other = (params.robot, params.other_robot)
    other_summary, _ = run_series("TwoArmLift", other, "ilc", params.other_arm_episodes,
                                  seed, params.configuration, False)
    ctx.progress(len(VARIANTS) + 1, len(VARIANTS) + 1)
    ilc = series["ilc"]
    measured = {"seed": seed, "episodes": params.episodes,
                "ablation_episodes": params.ablation_episodes, "variants": series,
                "other_arm": _measure(other_summary)}
    checks = [
        Check.at_least(f"ILC: success with tilt < {TILT_LIMIT_DEG:g} deg ({robots[0]} and "
                       f"{robots[1]})", ilc["success_with_tilt_below_30_deg"], SUCCESS_TARGET,
                       reported=f">= {SUCCESS_TARGET:.0%}"),
        Check.at_most("ILC: internal-force RMS, last 5 episodes / first 5",
                      ilc["force_ratio_last_over_first"], FORCE_RATIO_TARGET,
                      reported=f"<= {FORCE_RATIO_TARGET}"),
    ]
    return ExperimentResult(measured, checks, {"learning": _figure(series)},
                            notes=_notes(params, series, measured["other_arm"]), media=media)


def _notes(params: RSLiftParams, series: dict[str, Any], other: dict[str, Any]) -> str:
    parts = []
    for name in VARIANTS:
        s = series[name]
        parts.append(f"{name}: success {s['success_with_tilt_below_30_deg']:.0%}, internal "
                     f"force RMS {s['rms_first_N']:.2f} N (first 5) -> {s['rms_last_N']:.2f} N "
                     f"(last 5), largest tilt {max(s['tilt_deg_max']):.1f} deg")
    text = ("Same seeds for every variant (" + params.configuration + " arms). "
            + "; ".join(parts) + ".")
    text += (f" {other['robots'][0]} with {other['robots'][1]} (ILC): success "
             f"{other['success_with_tilt_below_30_deg']:.0%} over {len(other['reward'])} "
             f"episodes, internal force RMS {other['rms_first_N']:.2f} -> "
             f"{other['rms_last_N']:.2f} N")
    if other["failed_episodes"]:
        text += f", failed episodes {other['failed_episodes']}"
    return text + "."


def _figure(series: dict[str, Any]) -> Any:
    fig, axes = new_figure(1, 1)
    ax = axes[0, 0]
    styles = {"none": "r--s", "coupled": "g-^", "ilc": "b-o"}
    labels = {"none": "uncoupled", "coupled": "coupled, no learning", "ilc": "coupled + ILC"}
    for name, s in series.items():
        rms = s["internal_force_rms_N"]
        ax.plot(np.arange(1, len(rms) + 1), rms, styles[name], label=labels[name], ms=3)
    ax.set(xlabel="episode", ylabel="internal force RMS [N]",
           title="Squeeze through the pot while lifting and holding it")
    ax.legend(fontsize=7)
    return fig
