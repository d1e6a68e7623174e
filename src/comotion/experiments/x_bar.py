"""X-bar: two arms carry a 1 m bar over a post and insert its end into a fixture, end to end.

The central executive grounds ``stands`` and ``fixture`` in the robot's past pickups and
putdowns, plans ``(at bar fixture)`` (pickup-bar, carry-bar, insert-bar, release-bar), and runs
its steps as the skills of the bar task, :mod:`comotion.tasks.bar` (this module only measures
it): run-time grasps of the bar on its stands, a carry whose lift over the post is a via-point
DMP and whose coupling along the bar G's ILC learns across episodes, a compliant insertion
whose wrist forces correct the bar's lateral error, and a release after which the bar rests in
the socket by physics. Every episode places the bar on the stands and the fixture anew.

Beside the main series, each with its own seeded episodes from the same seed: no ILC learning
(F_c stays zero; the coupling c F still acts), no coupling at all (c = 0, the arms follow their
taught paths stiffly), no force guidance in the insertion (a position-controlled approach, the
arms' impedance its only compliance) beside the force-guided one, both with the fixture pushed
9 mm sideways right after the robot's close look (beyond the 2.5 mm clearance, within the
10 mm chamfer; no re-plan, so the first insertion counts: in the main series the look's 2 mm
error seldom leaves the clearance, and there the two approaches rarely differ), and the bumped
fixture: pushed 30 mm sideways after the look, beyond what the chamfer can correct.

Targets, chosen for this task (not by a paper) and stated before the full run: success >= 90 %
over the episodes (30 in the full run); the RMS internal force through the bar of the last
three episodes at most 0.3 of the first episode's; a mean true insertion depth >= 35 mm over
the successful episodes (the insertion pushes 40 mm as the arms' kinematics measure it); no
collision with the post or the fixture in the main series; without ILC learning the internal
force stays (last three / first >= 0.8); with the fixture 9 mm off, the force-guided insertion
succeeds in every episode at its first attempt with at most half the mean peak axial force of
the position-controlled approach; every episode with a bumped fixture reports ``jammed`` and
then succeeds after a re-plan (a new look at the fixture).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..sim.mujoco import MujocoPlant
from ..tasks.bar import SCENE, BarConfig, BarEpisode, bar_media, run_episodes
from . import Check, ExperimentResult, RunContext, register
from ._params import param
from ._plotting import new_figure

__all__ = ["XBarParams", "run"]

SUCCESS_TARGET = 0.9
INTERNAL_RATIO_TARGET = 0.3
DEPTH_TARGET = 0.035
NO_LEARNING_RATIO = 0.8
GUIDANCE_RATIO_TARGET = 0.5
BUMP = (0.03, 0.0, 0.0)
MISALIGNED = (0.009, 0.0, 0.0)


@dataclass(frozen=True)
class XBarParams:
    """Parameters of X-bar (the episodes' own parameters are :class:`BarConfig`'s)."""

    episodes: int = param(30, ge=4, le=10000, unit="episodes")
    ablation_episodes: int = param(10, ge=2, le=10000, unit="episodes")
    misaligned_episodes: int = param(5, ge=1, le=10000, unit="episodes")
    bumped_episodes: int = param(3, ge=1, le=10000, unit="episodes")
    carry_s: float = param(3.0, gt=0.0, le=600.0, unit="s")
    sighting_sigma: float = param(0.004, gt=0.0, le=0.05, unit="m")
    video: bool = True


def _summary(episodes: list[BarEpisode]) -> dict[str, Any]:
    internal = [e.internal_rms for e in episodes]
    carried = [v for v in internal if np.isfinite(v)]
    depths = [e.depth for e in episodes if e.success]
    failures: dict[str, int] = {}
    for e in episodes:
        if not e.success:
            kind = e.failure
            failures[kind] = failures.get(kind, 0) + 1
    return {
        "success": [e.success for e in episodes],
        "success_rate": float(np.mean([e.success for e in episodes])),
        "status": [e.result.status for e in episodes],
        "replans": [e.result.replans for e in episodes],
        "plan": [[" ".join((s.action, *s.parameters)) for s in e.result.plan]
                 for e in episodes],
        "failures_by_kind": failures,
        "failures": [f"episode {i + 1}: {e.failure}: {e.result.log[-1]}"
                     for i, e in enumerate(episodes) if not e.success],
        "first_insertion_failure": [_first_failure(e, "insert-bar") for e in episodes],
        "depth_mm": [1e3 * e.depth for e in episodes],
        "mean_depth_mm": 1e3 * float(np.mean(depths)) if depths else float("nan"),
        "lateral_error_mm": [1e3 * e.lateral_error for e in episodes],
        "internal_rms_N": internal,
        "internal_peak_N": [e.internal_peak for e in episodes],
        "internal_ratio_last3_over_first": (float(np.mean(carried[-3:])) / carried[0]
                                            if carried else float("nan")),
        "insertion_peak_N": [e.insertion_peak for e in episodes],
        "mean_insertion_peak_N": _nanmean([e.insertion_peak for e in episodes]),
        "fixture_error_mm": [1e3 * e.fixture_error for e in episodes],
        "correction_mm": [[1e3 * v for v in e.correction] for e in episodes],
        "collisions": int(sum(e.collided for e in episodes)),
    }


def _first_failure(episode: BarEpisode, action: str) -> str | None:
    """The failure kind of the episode's first ``action`` step (None: it succeeded or none
    ran)."""
    for record in episode.result.steps:
        if record.call.step.action == action:
            return record.outcome.failure
    return None


def _nanmean(values: list[float]) -> float:
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


@register(
    "X-bar",
    title="Two arms carry a bar over a post and insert it into a fixture: ILC coupling,"
          " compliant insertion",
    source="the bar insertion task; G coupling ILC, S grounding",
    params=XBarParams(),
    quick=replace(XBarParams(), episodes=6, ablation_episodes=3, misaligned_episodes=2,
                  bumped_episodes=1, video=False),
    reported={"success_rate": f">= {SUCCESS_TARGET:.0%} (the task's target)",
              "internal_ratio": f"<= {INTERNAL_RATIO_TARGET} (the task's target)"},
)
def run(params: XBarParams, ctx: RunContext) -> ExperimentResult:
    config = BarConfig(carry_s=params.carry_s, sighting_sigma=params.sighting_sigma)
    seed = int(ctx.rng.integers(2**31))
    plant = MujocoPlant(SCENE)
    episodes = run_episodes(config, params.episodes, seed, plant=plant, progress=ctx.progress)
    main = _summary(episodes)
    media = bar_media(episodes, video_formats=("webm",)) if params.video else {}  # browsers

    def series(n: int, **changes: Any) -> dict[str, Any]:
        return _summary(run_episodes(replace(config, **changes), n, seed, plant=plant))

    n, m = params.ablation_episodes, params.misaligned_episodes
    ablations = {
        "no_ilc_learning": series(n, learn_coupling=False),
        "no_coupling": series(n, couple=False),
        "misaligned_guided": series(m, fixture_shift=MISALIGNED, max_replans=0),
        "misaligned_no_force_guidance": series(m, fixture_shift=MISALIGNED, max_replans=0,
                                               guided=False),
        "bumped_fixture": series(params.bumped_episodes, fixture_shift=BUMP),
    }
    bumped = ablations["bumped_fixture"]
    recovered = all(first == "jammed" and ok and replans >= 1 for first, ok, replans in zip(
        bumped["first_insertion_failure"], bumped["success"], bumped["replans"], strict=True))
    guided, unguided = (ablations["misaligned_guided"],
                        ablations["misaligned_no_force_guidance"])
    guidance_ratio = guided["mean_insertion_peak_N"] / unguided["mean_insertion_peak_N"]
    measured = {**main, "guidance_peak_ratio": guidance_ratio, "ablations": ablations}
    checks = [
        Check.at_least("success rate", main["success_rate"], SUCCESS_TARGET,
                       reported=f">= {SUCCESS_TARGET:.0%}"),
        Check.at_most("RMS internal force through the bar, last 3 episodes / first",
                      main["internal_ratio_last3_over_first"], INTERNAL_RATIO_TARGET,
                      reported=f"<= {INTERNAL_RATIO_TARGET}"),
        Check.at_least("mean true insertion depth of the successful episodes, mm",
                       main["mean_depth_mm"], 1e3 * DEPTH_TARGET,
                       reported=f">= {1e3 * DEPTH_TARGET:.0f} mm"),
        Check.true("no collision with the post or the fixture", main["collisions"] == 0,
                   reported="none"),
        Check.at_least("without ILC learning: internal force, last 3 episodes / first",
                       ablations["no_ilc_learning"]["internal_ratio_last3_over_first"],
                       NO_LEARNING_RATIO, reported=f">= {NO_LEARNING_RATIO}"),
        Check.true("fixture 9 mm off: every force-guided insertion succeeded at once",
                   guided["success_rate"] == 1.0, reported="all"),
        Check.at_most("fixture 9 mm off: mean peak insertion force, force-guided /"
                      " position-controlled", guidance_ratio, GUIDANCE_RATIO_TARGET,
                      reported=f"<= {GUIDANCE_RATIO_TARGET}"),
        Check.true("every bumped fixture jammed the first insertion and succeeded after a"
                   " re-plan", recovered, reported="notices and recovers"),
    ]
    notes = _notes(main, ablations)
    if not media:
        notes += (" No video: GL is not available here." if params.video
                  else " No video (video = false).")
    return ExperimentResult(measured, checks, {"learning": _figure(main, ablations)},
                            notes=notes, media=media)


def _notes(main: dict[str, Any], ablations: dict[str, Any]) -> str:
    notes = ["In-process MuJoCo (the run-time grasps and the contacts the collision check"
             " reads are the plant's own); ablations in-process, same seed."]
    if main["failures"]:
        notes.append(f"Failures by kind {main['failures_by_kind']}: "
                     + "; ".join(main["failures"]) + ".")
    first = [v for v in main["internal_rms_N"] if np.isfinite(v)]
    if first:
        notes.append(f"Internal force RMS {first[0]:.2f} N in the first carry,"
                     f" {first[-1]:.2f} N in the last (ILC); without ILC learning"
                     f" {_last(ablations['no_ilc_learning']):.2f} N, without coupling"
                     f" {_last(ablations['no_coupling']):.2f} N.")
    guided = ablations["misaligned_guided"]
    unguided = ablations["misaligned_no_force_guidance"]
    notes.append(f"Fixture {1e3 * MISALIGNED[0]:.0f} mm off after the look: peak insertion"
                 f" force {guided['mean_insertion_peak_N']:.1f} N force-guided vs"
                 f" {unguided['mean_insertion_peak_N']:.1f} N position-controlled (mean),"
                 f" success {guided['success_rate']:.0%} vs {unguided['success_rate']:.0%}"
                 f" ({unguided['failures_by_kind'] or 'no failure'} without guidance); in the"
                 f" main series the mean peak was {main['mean_insertion_peak_N']:.1f} N.")
    bumped = ablations["bumped_fixture"]
    notes.append(f"Bumped fixture ({1e3 * BUMP[0]:.0f} mm sideways after the look): first"
                 f" insertions {bumped['first_insertion_failure']}, success"
                 f" {bumped['success_rate']:.0%} after re-plans {bumped['replans']}.")
    return " ".join(notes)


def _last(summary: dict[str, Any]) -> float:
    values = [v for v in summary["internal_rms_N"] if np.isfinite(v)]
    return values[-1] if values else float("nan")


def _figure(main: dict[str, Any], ablations: dict[str, Any]) -> Any:
    fig, axes = new_figure(1, 2)
    ax = axes[0, 0]
    for summary, style, label in ((main, "b-o", "ILC learns F_c"),
                                  (ablations["no_ilc_learning"], "r--s", "no ILC learning"),
                                  (ablations["no_coupling"], "k:^", "no coupling")):
        values = summary["internal_rms_N"]
        ax.plot(np.arange(1, len(values) + 1), values, style, label=label)
    ax.set(xlabel="episode", ylabel="RMS internal force [N]", yscale="log",
           title="Internal force through the bar while carrying")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    for summary, style, label in ((ablations["misaligned_guided"], "b-o", "force-guided"),
                                  (ablations["misaligned_no_force_guidance"], "r--s",
                                   "position-controlled")):
        values = summary["insertion_peak_N"]
        ax.plot(np.arange(1, len(values) + 1), values, style, label=label)
    ax.set(xlabel="episode", ylabel="peak axial force [N]",
           title="Insertion force, fixture 9 mm off")
    ax.legend(fontsize=7)
    return fig
