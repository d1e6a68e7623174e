"""``comotion robosuite``: cooperative skills on robosuite's two-arm tasks."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .._errors import InvalidInputError
from ..validation import check_int
from ._common import new_group, print_json

app = new_group("Cooperative skills on robosuite's two-arm tasks (in .venv-robosuite).")


@app.command("run")
def run(
    task: Annotated[str, typer.Argument(
        help="TwoArmLift, TwoArmPegInHole or TwoArmHandover (the tasks with a skill).")],
    robots: Annotated[tuple[str, str], typer.Option(
        "--robots", help="The two arms: Panda, Sawyer, IIWA, UR5e, Kinova3 or Jaco.")
    ] = ("Panda", "Panda"),
    grippers: Annotated[tuple[str, str] | None, typer.Option(
        "--grippers", help="The two arms' grippers, robosuite's gripper classes (e.g. "
                           "Robotiq140Gripper) or default (the arm's own); default: both "
                           "the arms' own.")] = None,
    configuration: Annotated[str, typer.Option(
        "--configuration", help="parallel (side by side) or opposed (facing).")] = "parallel",
    episodes: Annotated[int, typer.Option("--episodes", help="Episodes to run (>= 1).")] = 10,
    seed: Annotated[int, typer.Option("--seed", help="Seed of robosuite's placements.")] = 0,
    learner: Annotated[str, typer.Option(
        "--learner", help="none (uncoupled), coupled (measured wrenches) or ilc (coupled, the"
                          " coupling term learned across episodes).")] = "ilc",
    out: Annotated[Path | None, typer.Option(
        "--out", help="Folder for episodes.json, summary.json and the first and last "
                      "episode's key frames and video.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Run seeded episodes of the task's skill; one line per episode, then the summary."""
    from ..tasks.robosuite import EpisodeFilm, run_episodes, write_run

    n = check_int("--episodes", episodes, minimum=1)
    if out is not None and out.exists() and not out.is_dir():  # before hours of episodes
        raise InvalidInputError(f"--out must be a folder, got the file {str(out)!r}")
    film = EpisodeFilm({0, n - 1}) if out is not None else None

    def line(episode: int, score) -> None:
        if not as_json:
            verdict = ("success" if score.success
                       else f"failure (stopped in {score.last_phase!r})")
            typer.echo(f"episode {episode + 1}: {verdict}, "
                       f"internal force RMS {score.internal_force_rms_N:.2f} N (peak "
                       f"{score.internal_force_peak_N:.2f} N), tilt {score.tilt_deg_max:.1f} "
                       f"deg, reward {score.reward:.1f}")

    try:
        result = run_episodes(task, robots, episodes=n, seed=seed, configuration=configuration,
                              learner=learner, on_step=film, on_episode=line,
                              grippers=grippers)
        files = [] if out is None else [str(p) for p in write_run(result, out, film)]
    finally:
        if film is not None:
            film.close()
    summary = result.summary()
    if as_json:
        print_json({**summary, "rows": result.rows(), "files": files})
        return
    rms = summary["internal_force_rms_N"]
    typer.echo(f"success rate {summary['success_rate']:.0%} over {n} episode(s); internal force"
               f" RMS {rms['first']:.2f} N (first {rms['window']}) -> {rms['last']:.2f} N (last "
               f"{rms['window']}); largest tilt {summary['tilt_deg_max']:.1f} deg")
    for path in files:
        typer.echo(f"wrote {path}")
