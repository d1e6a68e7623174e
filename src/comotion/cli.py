"""The ``comotion`` command: parses, calls the library, prints. Errors exit 2 with one line."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from ._cli import robosuite, sim, skill, spatial, stability, task
from ._cli._common import new_group, print_json
from ._errors import ComotionError

app = new_group("comotion: tightly coupled two-agent tasks (reproductions, analyses, robot loop).")


def _print_version(asked: bool) -> None:
    if asked:
        from . import versions_line

        typer.echo(versions_line())
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[bool, typer.Option(
        "--version", is_eager=True, callback=_print_version,
        help="Print the versions of comotion, Python, MuJoCo, NumPy, Numba and SciPy, and exit.",
    )] = False,
) -> None:
    """comotion: tightly coupled two-agent tasks (reproductions, analyses, robot loop)."""


app.add_typer(stability.app, name="stability")
app.add_typer(sim.app, name="sim")
app.add_typer(spatial.app, name="spatial")
app.add_typer(skill.app, name="skill")
app.add_typer(task.app, name="task")
app.add_typer(robosuite.app, name="robosuite")


@app.command()
def reproduce(
    ids: Annotated[list[str] | None, typer.Argument(help="Experiment ids (all when none).")] = None,
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("comotion-report"),
    quick: Annotated[bool, typer.Option("--quick", help="Smaller, faster variants.")] = False,
    list_only: Annotated[
        bool, typer.Option("--list", help="List experiment ids and exit.")
    ] = False,
    assignments: Annotated[
        list[str] | None, typer.Option("--set", help="Override a param: NAME=VALUE (repeatable).")
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="Dask scheduler address for sweeps.")
    ] = None,
    no_network: Annotated[
        bool, typer.Option("--no-network", help="Run robot-loop experiments in-process.")
    ] = False,
    strict: Annotated[
        bool, typer.Option("--strict", help="Exit 1 when any experiment does not reproduce.")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Run experiments, write DIR/<id>/metrics.json, figures and DIR/report.html."""
    from .experiments import (
        Progress,
        get_experiment,
        list_experiments,
        params_as_dict,
        parse_overrides,
        run_experiments,
    )
    from .report import read_metrics, write_report

    if list_only:
        experiments = [get_experiment(i) for i in ids] if ids else list_experiments()
        if as_json:
            print_json({"experiments": [{"id": e.id, "title": e.title, "source": e.source,
                                         "params": params_as_dict(e.params)} for e in experiments]})
        else:
            for e in experiments:
                typer.echo(f"{e.id:<22} {e.title}")
        return
    overrides = parse_overrides(assignments or [])
    progress = Progress()
    records = run_experiments(
        ids or None,
        overrides=overrides,
        quick=quick,
        out_dir=out,
        scheduler=scheduler,
        network=not no_network,
        progress=progress,
    )
    for line in read_metrics(out).malformed:
        progress.message(f"comotion: warning: report skips {line}")
    report = write_report(out, current=[r.metrics["id"] for r in records], skip_malformed=True)
    progress.message(f"report: {report}")
    if as_json:
        print_json({
            "report": str(report),
            "experiments": {r.metrics["id"]: {"holds": r.holds, "verdict": r.verdict,
                                              "error": r.metrics.get("error")}
                            for r in records},
        })
    if any(r.failed for r in records):
        raise SystemExit(1)
    if strict and not all(r.holds for r in records):
        raise SystemExit(1)


def _exception_types() -> tuple[tuple[type[BaseException], ...], ...]:
    """Exit/abort/usage exception types of typer's click (vendored in new typer) and of click."""
    exits: list[type[BaseException]] = [typer.Exit]
    aborts: list[type[BaseException]] = [typer.Abort]
    usage: list[type[BaseException]] = []
    for module_name in ("typer._click.exceptions", "click.exceptions"):
        try:
            module = __import__(module_name, fromlist=["Exit"])
        except ImportError:
            continue
        exits += [getattr(module, "Exit", typer.Exit)]
        aborts += [getattr(module, "Abort", typer.Abort)]
        usage += [module.ClickException]
    return tuple(exits), tuple(aborts), tuple(usage)


_EXIT, _ABORT, _USAGE = _exception_types()


def _error_line(message: str) -> None:
    first = " ".join(str(message).split())
    sys.stderr.write(f"comotion: error: {first}\n")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``comotion`` program; returns the exit status."""
    try:
        app(args=argv, prog_name="comotion", standalone_mode=False)
    except _EXIT as done:
        return int(getattr(done, "exit_code", 0) or 0)
    except _ABORT:
        _error_line("aborted")
        return 130
    except _USAGE as error:
        if type(error).__name__ == "NoArgsIsHelpError":  # bare group: show its help
            sys.stdout.write(error.format_message() + "\n")
            return 0
        _error_line(error.format_message())
        return 2
    except ComotionError as error:
        _error_line(str(error))
        return 2
    except SystemExit as done:
        return int(done.code or 0) if not isinstance(done.code, str) else 1
    except OSError as error:
        where = f": {error.filename}" if error.filename else ""
        _error_line(f"{error.strerror or error}{where}")
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
