"""Series of robosuite episodes for the RS-* experiments, in-process where robosuite is
importable, else through ``comotion robosuite run ... --json`` of ``.venv-robosuite``."""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from .._errors import ComotionError
from . import Check, ExperimentResult, RunContext

__all__ = ["VARIANTS", "learning_figure", "not_run", "reason_not_runnable", "run_variants",
           "series", "series_values"]

VARIANTS = ("none", "coupled", "ilc")
LABELS = {"none": "uncoupled", "coupled": "coupled, no learning", "ilc": "coupled + ILC"}
_SERIES_TIMEOUT_S = 4 * 3600.0
# What the force scores read without any contact (0.02-0.03 N RMS): the ILC's mean internal
# force may exceed the uncoupled one's by this much and still count as no higher.
FORCE_FLOOR_N = 0.05


def _robosuite_here() -> bool:
    from ..sim.robosuite import robosuite_available

    return robosuite_available()


def _venv_program() -> Path | None:
    """``comotion`` of ``.venv-robosuite`` in the working folder or the source checkout."""
    here = Path(__file__).resolve().parents[3]
    for root in (Path.cwd(), here):
        program = root / ".venv-robosuite" / "bin" / "comotion"
        if program.exists():
            return program
    return None


def reason_not_runnable() -> str | None:
    """Why no series can run here, or None when they can."""
    if _robosuite_here() or _venv_program() is not None:
        return None
    return ("robosuite is not installed here and there is no .venv-robosuite "
            "(make .venv-robosuite)")


def not_run(reason: str) -> ExperimentResult:
    """The result of an experiment that could not run, saying why."""
    return ExperimentResult(
        {"not_run": reason},
        [Check.true("ran in robosuite's environment", False, reported="runs",
                    criterion=f"not run: {reason}")],
        {}, notes=f"Not run: {reason}.")


def _run_jobs(jobs: list[tuple[Any, ...]], workers: int, ctx: RunContext
              ) -> list[tuple[dict[str, Any], dict[str, bytes]]]:
    """:func:`series` of each job, in ``workers`` processes (each series has its own plant,
    seeded alike, so the values do not depend on how many)."""
    if workers <= 1:
        results = []
        for i, job in enumerate(jobs):
            results.append(series(*job))
            ctx.progress(i + 1, len(jobs))
        return results
    with ProcessPoolExecutor(max_workers=min(workers, len(jobs)),
                             mp_context=get_context("spawn")) as pool:
        futures = [pool.submit(series, *job) for job in jobs]
        for i, _ in enumerate(as_completed(futures)):
            ctx.progress(i + 1, len(jobs))
        return [f.result() for f in futures]


def _robosuite_environment() -> dict[str, str]:
    """This process's environment for a run in .venv-robosuite, with a numba cache of its own
    beside this one's (kernels compiled against numpy 2 must not load under numpy 1)."""
    env = dict(os.environ)
    cache = env.get("NUMBA_CACHE_DIR")
    if cache:
        path = Path(cache)
        parts = [".numba-cache-robosuite" if part == ".numba-cache" else part
                 for part in path.parts]
        env["NUMBA_CACHE_DIR"] = (str(Path(*parts)) if parts != list(path.parts)
                                  else str(path.parent / f"{path.name}-robosuite"))
    return env


def series(task: str, robots: tuple[str, str], learner: str, n: int, seed: int,
           configuration: str, film: bool) -> tuple[dict[str, Any], dict[str, bytes]]:
    """One series' summary with its rows (:meth:`RunResult.summary`, ``rows``), and its media
    (key frames and video of the first and last episode when ``film``)."""
    if _robosuite_here():
        from ..tasks.robosuite import EpisodeFilm, run_episodes

        recorder = EpisodeFilm({0, n - 1}) if film else None
        try:
            result = run_episodes(task, robots, episodes=n, seed=seed,
                                  configuration=configuration, learner=learner,
                                  on_step=recorder)
            media = {}
            if recorder is not None:
                with tempfile.TemporaryDirectory() as folder:
                    media = {p.name: p.read_bytes() for p in recorder.write(Path(folder))}
        finally:
            if recorder is not None:
                recorder.close()
        return {**result.summary(), "rows": result.rows()}, media
    program = _venv_program()
    if program is None:
        raise ComotionError(reason_not_runnable() or "no robosuite")
    with tempfile.TemporaryDirectory() as folder:
        command = [str(program), "robosuite", "run", task, "--robots", *robots,
                   "--configuration", configuration, "--episodes", str(n), "--seed",
                   str(seed), "--learner", learner, "--json"]
        if film:
            command += ["--out", folder]
        what = f"{' '.join(command[1:4])} in .venv-robosuite"
        try:
            done = subprocess.run(command, capture_output=True, text=True, check=False,
                                  timeout=_SERIES_TIMEOUT_S, env=_robosuite_environment())
        except subprocess.TimeoutExpired as error:
            raise ComotionError(f"{what} did not finish within {_SERIES_TIMEOUT_S:g} s"
                                ) from error
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
            raise ComotionError(f"{what} failed: {last}")
        try:
            summary = json.loads(done.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError) as error:
            raise ComotionError(f"{what} printed no JSON summary") from error
        media = {p.name: p.read_bytes() for p in Path(folder).iterdir()
                 if p.suffix in (".png", ".mp4", ".webm")}
    return summary, media


def series_values(summary: dict[str, Any]) -> dict[str, Any]:
    """A series' per-episode scores and its success rate, failures (episode, the phase it
    stopped in and the task's own measures at its end) and force ratio."""
    rows = summary["rows"]
    rms = summary["internal_force_rms_N"]
    return {
        "robots": summary["robots"],
        "episodes": len(rows),
        "success_rate": summary["success_rate"],
        "reward": [r["reward"] for r in rows],
        "reward_mean": float(np.mean([r["reward"] for r in rows])),
        "internal_force_rms_N": [r["internal_force_rms_N"] for r in rows],
        "internal_force_peak_N": [r["internal_force_peak_N"] for r in rows],
        "mean_internal_force_rms_N": float(np.mean([r["internal_force_rms_N"] for r in rows])),
        "max_internal_force_peak_N": float(np.max([r["internal_force_peak_N"] for r in rows])),
        "tilt_deg_max": [r["tilt_deg_max"] for r in rows],
        "relative_position_error_m": [r["relative_position_error_m"] for r in rows],
        "relative_angle_error_deg": [r["relative_angle_error_deg"] for r in rows],
        "rms_first_N": rms["first"],
        "rms_last_N": rms["last"],
        "force_ratio_last_over_first": rms["last"] / rms["first"] if rms["first"] > 0
        else float("nan"),
        "failed_episodes": [r["episode"] for r in rows if not r["success"]],
        "failed_in_phase": [r["last_phase"] for r in rows if not r["success"]],
        "failed_task_measures": [r.get("task_measures", {}) for r in rows if not r["success"]],
    }


def learning_figure(series_by_variant: dict[str, dict[str, Any]], title: str) -> Any:
    """Internal-force RMS per episode of each variant."""
    from ._plotting import new_figure

    fig, axes = new_figure(1, 1)
    ax = axes[0, 0]
    styles = {"none": "r--s", "coupled": "g-^", "ilc": "b-o"}
    for name, s in series_by_variant.items():
        rms = s["internal_force_rms_N"]
        ax.plot(np.arange(1, len(rms) + 1), rms, styles[name], label=LABELS[name], ms=3)
    ax.set(xlabel="episode", ylabel="internal force RMS [N]", title=title)
    ax.legend(fontsize=7)
    return fig


def run_variants(params: Any, ctx: RunContext, task: str, success_target: float,
                 title: str) -> ExperimentResult:
    """The variants on the same seeds with ``params.robot`` twice, the ILC with
    ``params.other_robot`` beside it, and the checks: ILC success >= ``success_target`` with
    both pairs, its mean internal-force RMS at most the uncoupled one's (to
    :data:`FORCE_FLOOR_N`)."""
    seed = int(ctx.rng.integers(2**31))
    robots, other = (params.robot, params.robot), (params.robot, params.other_robot)
    jobs = [(task, robots, learner, params.episodes, seed, params.configuration,
             params.video and learner == "ilc") for learner in VARIANTS]
    jobs.append((task, other, "ilc", params.other_arm_episodes, seed, params.configuration,
                 False))
    results = _run_jobs(jobs, params.workers, ctx)
    by_variant, media = {}, {}
    for learner, (summary, films) in zip(VARIANTS, results, strict=False):
        by_variant[learner] = series_values(summary)
        media.update({f"ilc_{name}": data for name, data in films.items()})
    other_values = series_values(results[-1][0])
    ilc, none = by_variant["ilc"], by_variant["none"]
    measured = {"seed": seed, "episodes": params.episodes, "variants": by_variant,
                "other_arm": other_values}
    checks = [
        Check.at_least(f"ILC: success ({robots[0]} and {robots[1]})", ilc["success_rate"],
                       success_target, reported=f">= {success_target:.0%}"),
        Check.at_least(f"ILC: success ({other[0]} and {other[1]})",
                       other_values["success_rate"], success_target,
                       reported=f">= {success_target:.0%}"),
        Check.at_most("ILC: mean internal-force RMS less the uncoupled one's [N]",
                      ilc["mean_internal_force_rms_N"] - none["mean_internal_force_rms_N"],
                      FORCE_FLOOR_N, reported=f"<= {FORCE_FLOOR_N} N"),
    ]
    return ExperimentResult(measured, checks, {"learning": learning_figure(by_variant, title)},
                            notes=notes(params, by_variant, other_values), media=media)


def notes(params: Any, by_variant: dict[str, dict[str, Any]], other: dict[str, Any]) -> str:
    """Each variant's success, forces and failures, and the other arm's, in words."""
    parts = []
    for name in VARIANTS:
        s = by_variant[name]
        parts.append(f"{LABELS[name]}: success {s['success_rate']:.0%}, mean reward "
                     f"{s['reward_mean']:.1f}, internal force RMS (mean) "
                     f"{s['mean_internal_force_rms_N']:.2f} N, peak "
                     f"{s['max_internal_force_peak_N']:.1f} N"
                     + (f", failed episodes {s['failed_episodes']}"
                        if s["failed_episodes"] else ""))
    text = (f"Same seeds for every variant ({params.configuration} arms, {params.episodes} "
            "episodes). " + "; ".join(parts) + ".")
    text += (f" {other['robots'][0]} with {other['robots'][1]} (ILC): success "
             f"{other['success_rate']:.0%} over {other['episodes']} episodes, internal force "
             f"RMS (mean) {other['mean_internal_force_rms_N']:.2f} N")
    if other["failed_episodes"]:
        text += f", failed episodes {other['failed_episodes']}"
    return text + "."
