"""X-kitchen: the cooperative kitchen task end to end (the deliverable's Fig. 2.1).

The central executive grounds ``fridge`` and ``table`` in what the stereo head saw during
exploration, plans ``(at milk fridge) (has partner tray)``, and runs its steps as the skills of
the kitchen task, :mod:`comotion.tasks.kitchen` (this module only measures it): the milk
grasped at its stereo estimate and put down at a target drawn from the grounded cluster by the
right arm in MuJoCo (the grasp refused beyond its tolerance of the TRUE milk, the milk resting
where physics leaves it), and the tray carried with the simulated person in MuJoCo by
cooperative DMPs whose coupling term G's ILC learns across episodes. The person leaves the
milk on the table before every episode and, in the second episode and at random in others,
moves it again after the robot's first glance; the executive notices at the pickup and
re-plans.

Ablations in the same run, each with its own seeded episodes from the same seed: gaze by plain
entropy (no task acuity), no coupling learning (F_c stays zero), no common sense (uniform P_L:
every cluster gives fridge and table the same probability, the grounding reports both as
ambiguous and the executive refuses the goal with status ``ambiguous``). When an ablation does not
hurt, the note gives the measured reason: for gaze, how often the task acuity silenced the hands
and handles during the tray approaches (the only moments at which it rates gazes differently from
plain entropy) and the handle grasp errors against the grasp tolerance.

Beside them, the series ``hebbian_carry`` (same seed, in-process): the same episodes with K's
Hebbian interaction learning as the carry's learner (:class:`comotion.tasks.kitchen.HebbianCarry`),
its learning curve on the figure and its comparison with the ILC in the notes.

Targets (chosen for this task, not by a paper): success rate >= 90 % over the episodes (20 in
the full run), RMS interaction force of the last three episodes at most 1/5 of the first episode's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..sim.mujoco import MujocoPlant
from ..tasks.kitchen import (
    SCENE,
    KitchenConfig,
    KitchenEpisode,
    KitchenEpisodes,
    episodes_of,
    kitchen_media,
)
from . import Check, ExperimentResult, RunContext, register
from ._common_physics import open_plant
from ._params import param
from ._plotting import new_figure

__all__ = ["XKitchenParams", "run"]

SUCCESS_TARGET = 0.9
FORCE_RATIO_TARGET = 0.2


@dataclass(frozen=True)
class XKitchenParams:
    """Parameters of X-kitchen (the episodes' own parameters are :class:`KitchenConfig`'s)."""

    episodes: int = param(20, ge=3, le=10000, unit="episodes")
    ablation_episodes: int = param(10, ge=2, le=10000, unit="episodes")
    hebbian_episodes: int = param(20, ge=2, le=10000, unit="episodes")
    acuity: float = param(0.005, gt=0.0, le=1.0, unit="m")
    move_probability: float = param(0.25, ge=0.0, le=1.0, unit="1")
    carry_s: float = param(3.0, gt=0.0, le=600.0, unit="s")
    video: bool = True


def _series(config: KitchenConfig, n: int, seed: int, ctx: RunContext | None
            ) -> tuple[list[KitchenEpisode], dict[str, Any]]:
    rng = np.random.default_rng(seed)
    person = KitchenEpisodes.make_person(config, rng)
    plant = MujocoPlant(SCENE, person=person)
    if ctx is None:
        runner = KitchenEpisodes(config, rng, plant=plant, person=person)
        return list(episodes_of(runner, n)), runner.grounding_report()
    with open_plant(plant, ctx) as (driven, _):
        runner = KitchenEpisodes(config, rng, plant=driven, person=person)
        episodes = []
        for i, episode in enumerate(episodes_of(runner, n)):
            episodes.append(episode)
            ctx.progress(i + 1, n)
        return episodes, runner.grounding_report()


def _summary(series: tuple[list[KitchenEpisode], dict[str, Any]]) -> dict[str, Any]:
    episodes, grounding = series
    rms = [e.wrench_rms for e in episodes]
    last = _nanmean(rms[-3:])  # nan when no carry ran (every episode refused)
    return {
        "success": [e.success for e in episodes],
        "success_rate": float(np.mean([e.success for e in episodes])),
        "status": [e.result.status for e in episodes],
        "plan": [[" ".join((s.action, *s.parameters)) for s in e.result.plan]
                 for e in episodes],
        "replans": [e.result.replans for e in episodes],
        "person_moved": [e.person_moved for e in episodes],
        "head_movements": [e.head_movements for e in episodes],
        "mean_head_movements": float(np.mean([e.head_movements for e in episodes])),
        "grasp_errors_mm": [np.round(1e3 * np.array(e.grasp_errors), 2).tolist()
                            for e in episodes],
        "wrench_rms_N": rms,
        "wrench_peak_N": [e.wrench_peak for e in episodes],
        "tray_error_m": [e.tray_error for e in episodes],
        "force_ratio_last3_over_first": last / rms[0],
        "grounding_ambiguous": grounding["ambiguous"],
        "grounding_correct": grounding["correct"],
        "failures": [_failure(i + 1, e) for i, e in enumerate(episodes) if not e.success],
        "handle_errors_mm": [np.round(1e3 * np.array(e.handle_errors), 2).tolist()
                             for e in episodes],
        "handle_errors_within_tolerance": _fraction_within(episodes, grounding),
        "tray_approach_success": _approach_success(episodes, grounding),
        "acuity_silenced_hands": _nanmean([e.acuity_silenced[0] for e in episodes]),
        "acuity_silenced_handles": _nanmean([e.acuity_silenced[1] for e in episodes]),
        "grasp_tolerance_mm": 1e3 * grounding["grasp_tolerance"],
        "acuity_mm": 1e3 * grounding["acuity"],
    }


def _failure(number: int, episode: KitchenEpisode) -> str:
    """Why an episode failed: the executive's status and last log line; for a refused goal
    object, the sightings no grounded location covered; for a goal the executive believed
    reached, where the milk truly is and the log's putdown lines."""
    log = episode.result.log
    text = f"episode {number}: {episode.result.status}: {log[-1]}"
    if episode.result.status == "ungrounded":
        unplaced = [line for line in log if line.endswith("no grounded location")]
        return text + (f" ({'; '.join(unplaced)})" if unplaced else "")
    if episode.result.status == "success":
        putdowns = [line for line in log if line.startswith("putdown of milk")]
        return (text + f", but the milk truly rests at"
                f" {np.round(episode.milk_position, 3).tolist()} m, not in the fridge region"
                + (f" ({'; '.join(putdowns)})" if putdowns else ""))
    return text


def _approach_success(episodes: list[KitchenEpisode], report: dict[str, Any]) -> float:
    """Fraction of tray approaches whose two TRUE handle errors were within the tolerance."""
    pairs = np.array([x for e in episodes for x in e.handle_errors]).reshape(-1, 2)
    if not pairs.size:
        return float("nan")
    return float(np.mean(np.all(pairs <= report["grasp_tolerance"], axis=1)))


def _fraction_within(episodes: list[KitchenEpisode], report: dict[str, Any]) -> float:
    errors = np.array([x for e in episodes for x in e.handle_errors])
    return float(np.mean(errors <= report["grasp_tolerance"])) if errors.size else float("nan")


def _nanmean(values: list[float]) -> float:
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


@register(
    "X-kitchen",
    title="The cooperative kitchen task end to end: executive, gaze, grounding, carry with ILC",
    source="deliverable Fig. 2.1; S grounding, V gaze, G coupling ILC",
    params=XKitchenParams(),
    quick=replace(XKitchenParams(), episodes=4, ablation_episodes=2, hebbian_episodes=2,
                  carry_s=2.0, video=False),
    reported={"success_rate": f">= {SUCCESS_TARGET:.0%} (the task's target)",
              "force_ratio": f"<= {FORCE_RATIO_TARGET} (the task's target)"},
)
def run(params: XKitchenParams, ctx: RunContext) -> ExperimentResult:
    config = KitchenConfig(acuity=params.acuity, move_probability=params.move_probability,
                           carry_s=params.carry_s)
    seed = int(ctx.rng.integers(2**31))
    series = _series(config, params.episodes, seed, ctx)
    main = _summary(series)
    media = (kitchen_media(series[0], config, seed, video_formats=("webm", "mp4"))
             if params.video else {})
    n = params.ablation_episodes
    ablations = {
        "gaze_entropy": _summary(_series(replace(config, gaze_strategy="entropy"), n, seed,
                                         None)),
        "no_coupling_learning": _summary(_series(replace(config, learn_coupling=False), n,
                                                 seed, None)),
        "uniform_common_sense": _summary(_series(replace(config, uniform_common_sense=True), n,
                                                 seed, None)),
    }
    hebbian = _hebbian_series(replace(config, carry_learner="hebbian"),
                              params.hebbian_episodes, seed)
    moved = [i for i, m in enumerate(main["person_moved"]) if m]
    recovered = all(main["success"][i] and main["replans"][i] >= 1 for i in moved)
    measured = {**main, "ablations": ablations, "hebbian_carry": hebbian}
    checks = [
        Check.at_least("success rate", main["success_rate"], SUCCESS_TARGET,
                       reported=f">= {SUCCESS_TARGET:.0%}"),
        Check.at_most("RMS interaction force, last 3 episodes / first",
                      main["force_ratio_last3_over_first"], FORCE_RATIO_TARGET,
                      reported=f"<= {FORCE_RATIO_TARGET}"),
        Check.true("every episode whose milk the person moved succeeded after a re-plan",
                   bool(moved) and recovered, reported="notices and recovers"),
        Check.true("K's Hebbian carry learned without its weights diverging",
                   hebbian["learning_status"] == "learning", reported="(no paper value)"),
    ]
    notes = _notes(params, main, ablations, ctx) + " " + _hebbian_note(main, hebbian)
    if not media:
        notes += (" No video: GL is not available here." if params.video
                  else " No video (video = false).")
    return ExperimentResult(measured, checks, {"learning": _figure(measured, ablations)},
                            notes=notes, media=media)


def _hebbian_series(config: KitchenConfig, n: int, seed: int) -> dict[str, Any]:
    """The episodes of ``config`` (K's Hebbian carry) in-process, with what K's learner did."""
    rng = np.random.default_rng(seed)
    person = KitchenEpisodes.make_person(config, rng)
    runner = KitchenEpisodes(config, rng, plant=MujocoPlant(SCENE, person=person),
                             person=person)
    episodes = list(episodes_of(runner, n))
    carry = runner.carry
    dmp, sensors = carry.agent.dmp, carry.agent.sensors
    return {**_summary((episodes, runner.grounding_report())),
            "learning_stops_below_net_force_N": carry.agent.mass * dmp.alpha * dmp.beta
            * sensors.displacement_threshold,
            "weights_per_episode": [w.tolist() for w in carry.weights_],
            "displaced_per_episode": list(carry.displaced_),
            "learning_status": carry.status_, "diverged_message": carry.diverged_message_}


def _carried(series: dict[str, Any]) -> list[tuple[int, float]]:
    """(episode from 1, RMS force) of the episodes whose carry ran (the others are nan)."""
    return [(i + 1, r) for i, r in enumerate(series["wrench_rms_N"]) if np.isfinite(r)]


def _hebbian_note(main: dict[str, Any], hebbian: dict[str, Any]) -> str:
    """ILC and K's Hebbian carry side by side: RMS force of the first and last carries."""
    ilc, k = _carried(main), _carried(hebbian)

    def first_last(carried: list[tuple[int, float]]) -> str:
        if not carried:
            return "no carry ran"
        (i, first), (j, last) = carried[0], carried[-1]
        return (f"{first:.2f} N in episode {i}, {last:.2f} N in episode {j}"
                f" (ratio {last / first:.2f})")

    note = (f"Carry learners, RMS x-y wrist force of the first and last carry: G's ILC"
            f" {first_last(ilc)}; K's Hebbian interaction learning (same seed)"
            f" {first_last(k)}.")
    if hebbian["learning_status"] != "learning":
        return note + f" K's weights diverged and were restored: {hebbian['diverged_message']}."
    if len(k) < 2 or not ilc:
        return note
    if not k[-1][1] < k[0][1]:
        note += " K's learning did not reduce the force here."
    quiet = [i + 1 for i, d in enumerate(hebbian["displaced_per_episode"]) if not d]
    mechanism = (
        " it learns during every carry (d rho/dt = mu D F), so episode 1 already has part of"
        " its benefit, and its learned u^I = filter(rho F) only makes the robot yield more to"
        " the same force; it learns only while the displacement from its plan exceeds"
        " Theta_D = 1 cm, i.e. while the net x-y force exceeds m alpha beta Theta_D ="
        f" {hebbian['learning_stops_below_net_force_N']:.1f} N, and nothing drives the force"
        " below that, whereas G's ILC learns from the force error itself. A lighter agent (a"
        " lower threshold) rings with the tray's inertia, which the chosen m avoids (module"
        " docs)")
    learning = (f"; D stayed quiet in carries {quiet}." if quiet
                else "; D was triggered in every carry (learning had not stopped).")
    episode, last = k[-1]
    same = dict(ilc).get(episode)  # the ILC after as many episodes, when it carried then
    reference = (f"the ILC's {same:.2f} N in episode {episode}" if same is not None
                 else f"the ILC's last {ilc[-1][1]:.2f} N")
    higher = last > (ilc[-1][1] if same is None else same)
    return (note + (f" K ends above {reference}. Why:" if higher
                    else f" K ends at or below {reference};") + mechanism + learning)


def _notes(params: XKitchenParams, main: dict[str, Any], ablations: dict[str, Any],
           ctx: RunContext) -> str:
    notes = [("Carry through the UDP robot loop (lockstep server)" if ctx.network
              else "Carry in-process (--no-network)") + "; ablations in-process, same seed."]
    if main["success_rate"] < SUCCESS_TARGET:
        failed = [i + 1 for i, s in enumerate(main["success"]) if not s]
        notes.append(f"Success target missed: episodes {failed} failed"
                     f" (status {[main['status'][i - 1] for i in failed]}).")
    if main["failures"]:
        notes.append("Failed: " + "; ".join(main["failures"]) + ".")
    if main["force_ratio_last3_over_first"] > FORCE_RATIO_TARGET:
        notes.append(f"Force target missed: ratio {main['force_ratio_last3_over_first']:.2f}"
                     f" after {params.episodes} episodes.")
    hurts = {
        # what gaze changes: head movements and the tray approaches (not, say, a grounding)
        "gaze_entropy": ablations["gaze_entropy"]["mean_head_movements"]
        > main["mean_head_movements"]
        or ablations["gaze_entropy"]["tray_approach_success"] < main["tray_approach_success"],
        "no_coupling_learning": ablations["no_coupling_learning"]["force_ratio_last3_over_first"]
        > main["force_ratio_last3_over_first"],
        "uniform_common_sense": ablations["uniform_common_sense"]["success_rate"]
        < main["success_rate"],
    }
    for name, hurt in hurts.items():
        if not hurt:
            notes.append(f"Ablation {name} does not hurt here: "
                         + _why_not(name, main, ablations[name]))
        elif name == "gaze_entropy":  # its measured difference, however small, beside it
            notes.append("Ablation gaze_entropy: " + _gaze_comparison(main, ablations[name]))
    uniform = ablations["uniform_common_sense"]
    refused = uniform["status"].count("ambiguous")
    notes.append(f"Without common sense (uniform P_L) the grounding leaves"
                 f" {uniform['grounding_ambiguous']} ambiguous: {refused} of"
                 f" {len(uniform['status'])} episodes refused with status ambiguous, success"
                 f" {uniform['success_rate']:.0%}.")
    return " ".join(notes)


def _gaze_comparison(main: dict[str, Any], ablation: dict[str, Any]) -> str:
    """Success, head movements, what the acuity silenced and the handle grasp errors of both."""
    errors = {key: np.array([x for e in summary["handle_errors_mm"] for x in e], dtype=float)
              for key, summary in (("acuity", main), ("entropy", ablation))}
    closed = {k: v[np.isfinite(v)] for k, v in errors.items()}  # nan: the hand never closed
    median = {k: float(np.median(v)) if v.size else float("nan") for k, v in closed.items()}
    largest = {k: float(v.max()) if v.size else float("nan") for k, v in closed.items()}
    unclosed = {k: int(np.sum(~np.isfinite(v))) for k, v in errors.items()}
    return (f"success {ablation['success_rate']:.0%} vs {main['success_rate']:.0%}, tray"
            f" approaches grasped {ablation['tray_approach_success']:.0%} vs"
            f" {main['tray_approach_success']:.0%}, head"
            f" movements {ablation['mean_head_movements']:.1f} vs"
            f" {main['mean_head_movements']:.1f} per episode (entropy vs acuity); with task"
            f" acuity {main['acuity_mm']:.0f} mm the acuity silenced the hands during"
            f" {main['acuity_silenced_hands']:.0%} and the handles during"
            f" {main['acuity_silenced_handles']:.0%} of the tray approaches (uncertainty radius"
            " within the acuity), the only moments at which it rates gazes differently from"
            f" plain entropy; handle grasp errors median {median['entropy']:.1f} vs"
            f" {median['acuity']:.1f} mm, largest {largest['entropy']:.1f} vs"
            f" {largest['acuity']:.1f} mm, {ablation['handle_errors_within_tolerance']:.0%} vs"
            f" {main['handle_errors_within_tolerance']:.0%} within the"
            f" {main['grasp_tolerance_mm']:.0f} mm grasp tolerance, hands that never closed"
            f" {unclosed['entropy']} vs {unclosed['acuity']}.")


def _why_not(name: str, main: dict[str, Any], ablation: dict[str, Any]) -> str:
    if name == "gaze_entropy":
        return _gaze_comparison(main, ablation) + (
            " Measured reason: the hands, whose estimates limit the grasp, were silenced by the"
            f" acuity during only {main['acuity_silenced_hands']:.0%} of the approaches, so"
            " both strategies choose nearly the same gazes.")
    if name == "uniform_common_sense":
        return (f"success {ablation['success_rate']:.0%}, ambiguous symbols"
                f" {ablation['grounding_ambiguous']}, symbols on their true clusters"
                f" {ablation['grounding_correct']}.")
    return (f"force ratio {ablation['force_ratio_last3_over_first']:.2f} vs"
            f" {main['force_ratio_last3_over_first']:.2f} with too few episodes to tell.")


def _figure(main: dict[str, Any], ablations: dict[str, Any]) -> Any:
    fig, axes = new_figure(1, 1)
    ax = axes[0, 0]
    ax.plot(np.arange(1, len(main["wrench_rms_N"]) + 1), main["wrench_rms_N"], "b-o",
            label="coupling learned (ILC)")
    fixed = ablations["no_coupling_learning"]["wrench_rms_N"]
    ax.plot(np.arange(1, len(fixed) + 1), fixed, "r--s", label="no coupling learning")
    hebbian = main["hebbian_carry"]["wrench_rms_N"]
    ax.plot(np.arange(1, len(hebbian) + 1), hebbian, "g-^", label="K's Hebbian learning")
    ax.set(xlabel="episode", ylabel="RMS |F_xy| [N]",
           title="Interaction force while carrying the tray with the person")
    ax.legend(fontsize=7)
    return fig
