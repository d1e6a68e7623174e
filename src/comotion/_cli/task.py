"""``comotion task``: run the central executive's tasks end to end."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from .._errors import UnknownNameError
from .._fileio import atomic_write_text
from ..jsonable import to_jsonable
from ..validation import check_choice, check_int
from ._common import new_group, print_json

app = new_group("The central executive's tasks end to end (the kitchen: goal, grounding,"
                " plan, skills).")

TASKS = ("kitchen",)


@app.command("run")
def run_task(
    task: Annotated[str, typer.Argument(help="Task to run: kitchen.")],
    episodes: Annotated[int, typer.Option("--episodes", help="Episodes to run (>= 1).")] = 3,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the episodes.")] = 0,
    carry_learner: Annotated[str, typer.Option(
        "--carry-learner", help="Who learns the carry's coupling: ilc (G) or hebbian (K).")
    ] = "ilc",
    out: Annotated[Path | None, typer.Option("--out", help="Folder for episodes.json.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Run seeded episodes; print one line per episode and write episodes.json with --out."""
    if task.strip().lower() not in TASKS:
        raise UnknownNameError(f"task must be one of {', '.join(TASKS)}, got {task!r}")
    n = check_int("--episodes", episodes, minimum=1)
    check_int("--seed", seed, minimum=0)
    from ..experiments.x_kitchen import CARRY_LEARNERS, KitchenConfig, run_episodes

    learner = check_choice("--carry-learner", carry_learner.strip().lower(), CARRY_LEARNERS)
    config = KitchenConfig(carry_learner=learner)
    rows = []
    for index, episode in enumerate(run_episodes(config, n, seed), start=1):
        row = {
            "episode": index,
            "success": episode.success,
            "status": episode.result.status,
            "plan": [" ".join((s.action, *s.parameters)) for s in episode.result.plan],
            "replans": episode.result.replans,
            "person_moved": episode.person_moved,
            "head_movements": episode.head_movements,
            "grasp_errors_m": list(episode.grasp_errors),
            "wrench_rms_N": episode.wrench_rms,
            "wrench_peak_N": episode.wrench_peak,
            "milk_position_m": episode.milk_position,
            "log": list(episode.result.log),
        }
        rows.append(row)
        if as_json:
            continue
        typer.echo(f"episode {index}: {'success' if episode.success else 'FAILED'}"
                   f" ({episode.result.status}), re-plans {episode.result.replans},"
                   f" head movements {episode.head_movements},"
                   f" RMS force {episode.wrench_rms:.2f} N, peak {episode.wrench_peak:.2f} N"
                   + (", the person moved the milk" if episode.person_moved else ""))
    rate = sum(r["success"] for r in rows) / len(rows)
    payload = {"task": "kitchen", "seed": seed, "carry_learner": config.carry_learner,
               "success_rate": rate, "episodes": rows}
    path = None
    if out is not None:
        path = atomic_write_text(Path(out) / "episodes.json",
                                 json.dumps(to_jsonable(payload), indent=1))
    if as_json:
        print_json({**payload, "file": None if path is None else str(path)})
        return
    typer.echo(f"success rate {rate:.0%} over {len(rows)} episode(s)")
    if path is not None:
        typer.echo(f"wrote {path}")
