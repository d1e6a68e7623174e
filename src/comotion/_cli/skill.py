"""``comotion skill``: imitate a demonstration file, couple two skills, show a skill, roll it
out to CSV or MCAP, sign it with the robot's key, run it in a MuJoCo scene through the robot
loop."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from .._errors import FileFormatError, InvalidInputError
from ..validation import check_positive
from ._common import new_group, print_json

app = new_group("Skills from demonstrations: imitate (CSV, NPZ, ROS bags), couple, show, roll out,"
                " sign, run in a scene.")

_SCALING = typer.Option(
    "--scaling", help="How --start/--goal move the skill: shape (the forcing term scaled per DOF,"
    " Ijspeert et al. 2013: the movement keeps its shape) or none (as learned, G1's form).")
_FRAME = typer.Option(
    "--frame", help="x,y,z,qw,qx,qy,qz: where the demonstration's frame lies (the whole skill"
    " is rotated and moved there, before --start/--goal).")


def _floats(name: str, text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise InvalidInputError(
            f"{name} must be a comma-separated list of numbers, got {text!r}") from None


def _optional_floats(name: str, text: str | None) -> list[float] | None:
    return None if text is None else _floats(name, text)


def _load_dmp(path: Path) -> tuple[Any, dict[str, Any]]:
    from ..dmp import DMP, CartesianDMP
    from ..io import load_metadata, load_skill

    skill = load_skill(path)
    if not isinstance(skill, (DMP, CartesianDMP)):
        raise FileFormatError(f"skill file {path} holds a {type(skill).__name__}, not a DMP or"
                              " CartesianDMP")
    return skill, load_metadata(path)


def _moved(dmp: Any, start: str | None, goal: str | None, frame: str | None,
           scaling: str) -> Any:
    from ..robot import moved_skill

    return moved_skill(dmp, start=_optional_floats("--start", start),
                       goal=_optional_floats("--goal", goal),
                       frame=_optional_floats("--frame", frame), scaling=scaling)


@app.command()
def imitate(
    source: Annotated[Path, typer.Argument(help="CSV, NPZ, .bag, .db3, .mcap or bag folder.")],
    out: Annotated[Path, typer.Option("--out", help="Skill file to write (JSON).")],
    topic: Annotated[
        list[str] | None,
        typer.Option("--topic", help="Bag topic, or TOPIC:PARENT->CHILD for tf (repeatable)."),
    ] = None,
    columns: Annotated[
        str | None, typer.Option("--columns", help="Comma-separated columns to imitate.")
    ] = None,
    weights: Annotated[int, typer.Option("--weights", help="RBF weights per DOF.")] = 30,
    dt: Annotated[
        float | None, typer.Option("--dt", help="Resampling period, s (default: median).")
    ] = None,
    smooth: Annotated[
        str, typer.Option("--smooth", help="savgol, butterworth or none.")
    ] = "savgol",
    trim: Annotated[bool, typer.Option(
        "--trim/--no-trim", help="Cut rest at both ends (how much is printed and saved).")] = True,
    pose: Annotated[bool | None, typer.Option(
        "--pose/--no-pose", help="Imitate as a pose (CartesianDMP; columns x,y,z,qw,qx,qy,qz)"
        " or every column as a DOF (DMP); default: a pose when the columns are one.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Load a demonstration, resample, smooth, trim, imitate (a DMP, or a CartesianDMP for a
    pose) and save the skill."""
    from ..data import imitate_with_report, load_demonstration
    from ..io import save_skill

    selected = [c.strip() for c in columns.split(",")] if columns else None
    demo = load_demonstration(source, topics=topic, columns=selected, dt=dt)
    result = imitate_with_report(demo, n_weights_per_dim=weights, dt=dt, smoothing=smooth,
                                 trim_rest=trim, pose=pose)
    dmp = result.skill
    metadata = {"source": demo.source, "columns": list(demo.columns), "units": list(demo.units),
                "smoothing": smooth, "trimmed": trim, "trimmed_start_s": result.trimmed_start_s,
                "trimmed_end_s": result.trimmed_end_s}
    save_skill(out, dmp, metadata=metadata)
    summary = {"out": str(out), "kind": type(dmp).__name__, "n_dims": dmp.n_dims,
               "execution_time": dmp.execution_time_, "dt": dmp.dt_,
               "n_weights_per_dim": dmp.n_weights_per_dim,
               "trimmed_start_s": result.trimmed_start_s,
               "trimmed_end_s": result.trimmed_end_s}
    if as_json:
        print_json(summary)
        return
    typer.echo(f"wrote {out}: {type(dmp).__name__}, {dmp.n_dims} DOFs,"
               f" {dmp.execution_time_:.6g} s, {dmp.n_weights_per_dim} weights per DOF")
    typer.echo(result.message())


@app.command()
def couple(
    left: Annotated[Path, typer.Argument(help="Agent 1's skill (a DMP or CartesianDMP file).")],
    right: Annotated[Path, typer.Argument(help="Agent 2's skill, of the same kind and timing.")],
    out: Annotated[Path, typer.Option("--out", help="Cooperative skill file to write (JSON).")],
    coupling: Annotated[str, typer.Option(
        "--coupling", help="measured-force (wrist sensors: arms holding a real object) or"
        " spring (a virtual spring between the tools).")] = "measured-force",
    stiffness: Annotated[float | None, typer.Option(
        "--stiffness", help="Spring stiffness, N/m (needed for spring); for measured-force"
        " the held object's, if known.")] = None,
    rotational_stiffness: Annotated[float | None, typer.Option(
        "--rotational-stiffness", help="Pose spring's, N m/rad (default: --stiffness).")] = None,
    c: Annotated[float, typer.Option("--c", help="Coupling gain c, m/N.")] = 0.5,
    c2: Annotated[float, typer.Option("--c2", help="Gain of dC/dt, s.")] = 0.0,
    c_rotation: Annotated[float, typer.Option(
        "--c-rotation", help="Rotational gain of pose skills, rad/(N m).")] = 0.5,
    leader_follower: Annotated[str, typer.Option(
        "--leader-follower", help="l_f1,l_f2 in [0, 1]; 0,1: agent 2 follows agent 1.")] = "1,1",
    q: Annotated[float, typer.Option("--q", help="ILC filter Q in (0, 1].")] = 0.99,
    l: Annotated[float, typer.Option("--l", help="ILC learning gain L >= 0.")] = 1.0,
    n_basis: Annotated[int, typer.Option(
        "--n-basis", help="RBFs of the learned coupling term.")] = 30,
) -> None:
    """Couple two agents' skills into a cooperative skill that learns its coupling term (ILC)."""
    from ..coupling import couple as couple_skills
    from ..io import save_skill

    first, _ = _load_dmp(left)
    second, _ = _load_dmp(right)
    learner = couple_skills(first, second, coupling=coupling, stiffness=stiffness,
                            rotational_stiffness=rotational_stiffness, c=c, c2=c2,
                            c_rotation=c_rotation,
                            leader_follower=_floats("--leader-follower", leader_follower),
                            q=q, l=l, n_basis=n_basis)
    save_skill(out, learner, metadata={"left": str(left), "right": str(right),
                                       "coupling": coupling})
    typer.echo(f"wrote {out}: CouplingILC of a {type(learner.coupled).__name__},"
               f" {type(learner.coupled.source).__name__} coupling")


def _numbers(values: Any) -> str:
    return " ".join(format(v, ".6g") for v in values)


def _movement_lines(summary: dict[str, Any], indent: str = "") -> list[str]:
    lines = [f"{indent}{'kind':<18} {summary['kind']}"]
    for name in ("n_dims", "execution_time", "dt", "n_weights_per_dim"):
        lines.append(f"{indent}{name:<18} {summary[name]:.6g}")
    if summary.get("columns"):
        lines.append(f"{indent}{'columns':<18} {', '.join(summary['columns'])}")
    lines.append(f"{indent}{'start':<18} {_numbers(summary['start'])}")
    lines.append(f"{indent}{'goal':<18} {_numbers(summary['goal'])}")
    lines.append(f"{indent}{'weights':<18} {len(summary['weight_norms'])} x "
                 f"{summary['n_weights_per_dim']}, norm per DOF "
                 f"{' '.join(format(v, '.4g') for v in summary['weight_norms'])}")
    if "trimmed_start_s" in summary:
        lines.append(f"{indent}{'trim':<18} cut {summary['trimmed_start_s']:.3f} s before,"
                     f" {summary['trimmed_end_s']:.3f} s after the motion: t = 0 is t ="
                     f" {summary['trimmed_start_s']:.3f} s of the demonstration")
    elif summary.get("trimmed") is False:
        lines.append(f"{indent}{'trim':<18} none")
    return lines


def _summary_lines(summary: dict[str, Any]) -> list[str]:
    kind = summary["kind"]
    if kind == "bundle":
        return [f"bundle of {len(summary['entries'])}: " + ", ".join(
            f"{name} ({entry['kind']})" for name, entry in summary["entries"].items())]
    if kind == "CouplingILC":
        coupled = summary["coupled"]
        lines = [f"{'kind':<18} CouplingILC of a {coupled['kind']}",
                 f"{'ilc':<18} Q {summary['q']:g}, L {summary['l']:g}, "
                 f"{summary['epochs_learned']} epochs learned"]
        return lines + _cooperative_lines(coupled)
    if "agents" in summary:
        return [f"{'kind':<18} {kind}", *_cooperative_lines(summary)]
    if "start" in summary:
        return _movement_lines(summary)
    return [f"{'kind':<18} {kind}", f"{'fields':<18} {', '.join(summary['fields'])}"]


def _cooperative_lines(coupled: dict[str, Any]) -> list[str]:
    source = {k: v for k, v in coupled["coupling"].items() if k != "kind" and v is not None}
    gains = f"c {coupled['c']:g} m/N, c2 {coupled['c2']:g} s"
    if "c_rotation" in coupled:
        gains += f", c_rotation {coupled['c_rotation']:g} rad/(N m)"
    lines = [f"{'coupling':<18} {coupled['coupling']['kind']} "
             + ", ".join(f"{k} {_numbers(v) if isinstance(v, list) else v}"
                         for k, v in source.items()),
             f"{'gains':<18} {gains}, leader_follower "
             f"{_numbers(coupled['leader_follower'])}",
             f"{'learned':<18} {coupled['learned']['n_dims']} dims x "
             f"{coupled['learned']['n_basis']} RBFs over {coupled['epoch_time']:.6g} s, weight"
             f" norm {coupled['learned']['weight_norm']:.4g}"]
    for i, agent in enumerate(coupled["agents"]):
        lines.append(f"agent {i + 1}")
        lines += _movement_lines(agent, "  ")
    return lines


@app.command()
def show(
    skill: Annotated[Path, typer.Argument(help="Skill file (JSON).")],
    plot: Annotated[Path | None, typer.Option(
        "--plot", help="Also write a PNG of the rollouts (and a learned coupling term).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """What a skill file holds: a DMP, CartesianDMP, cooperative skill or CouplingILC."""
    from ..data import plot_skill, skill_summary
    from ..io import load_metadata, load_skill

    loaded = load_skill(skill)
    summary = skill_summary(loaded, load_metadata(skill))
    if plot is not None:
        plot_skill(loaded, plot)
    if as_json:
        if "start" in summary:
            summary["weights"] = loaded.weights.tolist()
        print_json(summary)
        return
    for line in _summary_lines(summary):
        typer.echo(line)
    if plot is not None:
        typer.echo(f"wrote {plot}")


@app.command()
def rollout(
    skill: Annotated[Path, typer.Argument(help="Skill file (JSON): a DMP or CartesianDMP.")],
    out: Annotated[Path, typer.Option("--out", help="FILE.csv or FILE.mcap.")],
    start: Annotated[str | None, typer.Option(
        "--start", help="Comma-separated new start, one per DOF (a pose for a CartesianDMP).")
    ] = None,
    goal: Annotated[
        str | None, typer.Option("--goal", help="Comma-separated new goal, one per DOF.")
    ] = None,
    frame: Annotated[str | None, _FRAME] = None,
    scaling: Annotated[str, _SCALING] = "shape",
    execution_time: Annotated[
        float | None, typer.Option("--execution-time", help="New execution time, s.")
    ] = None,
) -> None:
    """Roll the skill out (optionally moved, to a new start, goal, frame and execution time)
    and write CSV or MCAP."""
    from ..data import rollout_run, write_run_csv, write_run_mcap

    suffix = out.suffix.lower()
    if suffix not in (".csv", ".mcap"):
        raise InvalidInputError(f"--out must end in .csv or .mcap, got {out.name!r}")
    if execution_time is not None:
        execution_time = check_positive("--execution-time", execution_time)
    dmp, metadata = _load_dmp(skill)
    dmp = _moved(dmp, start, goal, frame, scaling)
    dmp.configure(execution_time=execution_time)
    run = rollout_run(*dmp.open_loop(), units=metadata.get("units"))
    (write_run_csv if suffix == ".csv" else write_run_mcap)(out, run)
    T, _, kind = run["rollout"]
    typer.echo(f"wrote {out}: {len(T)} samples over {T[-1]:.6g} s ({kind})")


@app.command()
def sign(
    skill: Annotated[Path, typer.Argument(help="Skill file (JSON, format 2) to sign.")],
    key_file: Annotated[Path, typer.Option(
        "--key-file", help="File holding the robot's key (a regular file, chmod 600, at least"
        " 16 bytes; the robot loop's --key-file).")],
    out: Annotated[Path | None, typer.Option(
        "--out", help="Write the signed file here (default: sign SKILL in place).")] = None,
) -> None:
    """Sign a skill file with the robot's key (HMAC-SHA256 over its version, metadata and
    content), so that `skill run --key-file` and load_skill(key=) accept it and refuse edits."""
    from ..io import key_id, sign_skill
    from ..robot import read_key

    key = read_key(key_file)
    written = sign_skill(skill, key, out=out)
    typer.echo(f"signed {written} with key id {key_id(key)}")


@app.command("run")
def run_(
    skill: Annotated[Path, typer.Argument(
        help="Skill file (JSON): a DMP, a CartesianDMP or a CouplingILC.")],
    scene: Annotated[str, typer.Option(
        "--scene", help="Built-in scene name (see `comotion sim scenes`) or a scene .toml file.")],
    epochs: Annotated[int, typer.Option("--epochs", help="Epochs to run (ILC: to learn).")] = 1,
    out: Annotated[Path, typer.Option("--out", help="Folder for run.mcap, run.csv, key frames "
                                                    "and video.")] = Path("skill-run"),
    axes: Annotated[str | None, typer.Option(
        "--axes", help="Commanded axes (default z for 1-D skills, xyz for 3-D and poses).")
    ] = None,
    start: Annotated[str | None, typer.Option(
        "--start", help="Comma-separated new start of a DMP or CartesianDMP (a pose for the"
        " latter).")] = None,
    goal: Annotated[str | None, typer.Option(
        "--goal", help="Comma-separated new goal of a DMP or CartesianDMP.")] = None,
    frame: Annotated[str | None, _FRAME] = None,
    scaling: Annotated[str, _SCALING] = "shape",
    max_tracking_error: Annotated[float, typer.Option(
        "--max-tracking-error", help="Bound on an epoch's RMS tracking error, m; above it a"
        " warning says the arm did not follow the skill.")] = 0.01,
    package_path: Annotated[list[Path] | None, typer.Option(
        "--package-path", help="Folder that package:// URIs of a scene file are resolved "
        "against (repeatable).")] = None,
    key_file: Annotated[Path | None, typer.Option(
        "--key-file", help="File holding the robot's key: run the skill only if it is signed"
        " with it (`comotion skill sign`); the loop's datagrams are authenticated with it"
        " too.")] = None,
) -> None:
    """Run a skill in a MuJoCo scene through the UDP robot loop; write the run and its media."""
    from .._fileio import atomic_write_bytes
    from ..data import epochs_run, write_run_csv, write_run_mcap
    from ..io import load_skill
    from ..render import NO_GL_MESSAGE, gl_available, render_epochs
    from ..robot import read_key, run_skill
    from ..sim.mujoco import MujocoPlant

    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out must be a folder, {out} is a file")
    key = None if key_file is None else read_key(key_file)
    loaded = load_skill(skill, key=key)

    def report(summary: Any) -> None:
        typer.echo(f"epoch {summary.epoch}/{epochs}: tracking error "
                   f"{1e3 * summary.tracking_error_m:.3f} mm RMS, force "
                   f"{summary.force_rms_N:.3f} N RMS")
        if summary.tracking_exceeded:
            typer.echo(f"comotion: warning: {summary.warning()}", err=True)

    paths = tuple(package_path or ())
    result = run_skill(loaded, scene, epochs=epochs, axes=axes, package_paths=paths,
                       on_epoch=report, start=_optional_floats("--start", start),
                       goal=_optional_floats("--goal", goal),
                       frame=_optional_floats("--frame", frame), scaling=scaling,
                       max_tracking_error=max_tracking_error, key=key)
    out.mkdir(parents=True, exist_ok=True)
    ilc = epochs_run(result.records) if result.records else {}
    written = [write_run_mcap(out / "run.mcap", {**result.loop, **ilc}),
               write_run_csv(out / "run.csv", result.loop)]
    if gl_available():
        last = len(result.commands)
        media = render_epochs(lambda: MujocoPlant(scene, axes=result.axes, package_paths=paths),
                              [result.commands[0][..., :3], result.commands[-1][..., :3]],
                              labels=["epoch 1", f"epoch {last}"])
        for name, content in media.items():
            written.append(atomic_write_bytes(out / name, content))
    else:
        typer.echo(f"no pictures or video: {NO_GL_MESSAGE}")
    typer.echo(f"wrote {', '.join(str(p) for p in written)}")
