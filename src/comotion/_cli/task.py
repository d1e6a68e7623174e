"""``comotion task``: list the installed tasks and run one end to end."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from .._errors import InvalidInputError
from .._fileio import atomic_write_bytes, atomic_write_text
from ..jsonable import to_jsonable
from ..task import Task, TaskEpisode, available_tasks, load_task
from ..validation import check_int
from ._common import new_group, print_json

app = new_group("The central executive's tasks, each an installed package.")


@app.command("list")
def list_tasks(
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Show the installed tasks (entry points of the group comotion.tasks), one line each."""
    rows = []
    for name in available_tasks():
        try:
            rows.append({"name": name, "description": load_task(name).description})
        except InvalidInputError as error:  # a broken package is listed, not fatal
            rows.append({"name": name, "description": f"(cannot be used: {error})"})
    if as_json:
        print_json({"tasks": rows})
        return
    width = max((len(r["name"]) for r in rows), default=0)
    for row in rows:
        typer.echo(f"{row['name']:<{width}}  {row['description']}")


@app.command("run")
def run_task(
    task: Annotated[str, typer.Argument(help="Task to run (comotion task list).")],
    goal: Annotated[str | None, typer.Option(
        "--goal", help="PDDL atoms or a phrase ('put the milk in the fridge'); default: the"
                       " task's goal.")] = None,
    episodes: Annotated[int, typer.Option("--episodes", help="Episodes to run (>= 1).")] = 3,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the episodes.")] = 0,
    assignments: Annotated[list[str] | None, typer.Option(
        "--set", help="A task option: NAME=VALUE (repeatable; the kitchen's carry_learner=ilc"
                      " or hebbian, carry_s, move_probability).")] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", help="Folder for episodes.json and the first and last episode's media.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Run seeded episodes; print one line per episode, write episodes.json and media with --out."""
    chosen = load_task(task)
    n = check_int("--episodes", episodes, minimum=1)
    check_int("--seed", seed, minimum=0)
    options = chosen.configure(_options(assignments or []))
    chosen.parse_goal(goal)  # refused here, before any episode runs
    done: list[TaskEpisode] = []
    for index, episode in enumerate(chosen.episodes(n, seed, goal=goal, options=options), 1):
        done.append(episode)
        if not as_json:
            typer.echo(_line(index, episode))
    payload = _payload(chosen, goal, seed, options, done)
    files = _write(chosen, out, payload, done, seed, options) if out is not None else []
    if as_json:
        print_json({**payload, "files": files})
        return
    typer.echo(f"success rate {payload['success_rate']:.0%} over {len(done)} episode(s)")
    for path in files:
        typer.echo(f"wrote {path}")


def _options(assignments: list[str]) -> dict[str, str]:
    options = {}
    for text in assignments:
        name, sep, value = text.partition("=")
        if not sep or not name.strip():
            raise InvalidInputError(f"--set must be NAME=VALUE, got {text!r}")
        options[name.strip()] = value
    return options


def _line(index: int, episode: TaskEpisode) -> str:
    result = episode.result
    verdict = "success" if episode.success else f"FAILED: {episode.failure}"
    return (f"episode {index}: {verdict} ({result.status}), re-plans {result.replans}"
            + (f", {episode.summary}" if episode.summary else ""))


def _payload(task: Task, goal: str | None, seed: int, options: dict[str, Any],
             episodes: list[TaskEpisode]) -> dict[str, Any]:
    rows = [{
        "episode": index,
        "success": e.success,
        "failure": e.failure,
        "status": e.result.status,
        "goal": [" ".join(f) for f in e.result.goal],
        "plan": [" ".join((s.action, *s.parameters)) for s in e.result.plan],
        "replans": e.result.replans,
        **e.values,
        "log": list(e.result.log),
    } for index, e in enumerate(episodes, 1)]
    failures = {kind: sum(e.failure == kind for e in episodes)
                for kind in task.failure_kinds if any(e.failure == kind for e in episodes)}
    return {"task": task.name, "goal": goal if goal is not None else task.default_goal,
            "seed": seed, "options": options,
            "success_rate": sum(e.success for e in episodes) / len(episodes),
            "failures": failures, "episodes": rows}


def _write(task: Task, out: Path, payload: dict[str, Any], episodes: list[TaskEpisode],
           seed: int, options: dict[str, Any]) -> list[str]:
    """episodes.json, then the task's media of the episodes (when it makes any)."""
    media = task.media(episodes, seed, options=options)
    paths = [atomic_write_text(Path(out) / "episodes.json",
                               json.dumps(to_jsonable(payload), indent=1))]
    paths += [atomic_write_bytes(Path(out) / name, data) for name, data in sorted(media.items())]
    return [str(p) for p in paths]
