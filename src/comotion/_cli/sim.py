"""``comotion sim``: serve a MuJoCo scene to robot clients over UDP."""

from __future__ import annotations

import logging
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Annotated

import typer

from ._common import new_group, print_json

app = new_group("Physics scenes and the robot server (MuJoCo arms driven over UDP).")

_PACKAGE_PATH = typer.Option(
    "--package-path", help="Folder that package:// URIs are resolved against (repeatable).")


@app.command()
def serve(
    scene: Annotated[str, typer.Option(
        "--scene", help="Built-in scene name (see `comotion sim scenes`) or a scene .toml file.")],
    port: Annotated[int, typer.Option("--port", help="UDP port (0 picks a free one).")] = 5005,
    host: Annotated[str, typer.Option(
        "--host", help="Address to bind; anything but loopback needs --key-file.")] = "127.0.0.1",
    axes: Annotated[str, typer.Option("--axes", help="Commanded axes, e.g. xyz or z.")] = "xyz",
    mode: Annotated[str, typer.Option(
        "--mode", help="realtime (wall-clock periods, watchdog) or lockstep (one period per "
        "command); clients must use the same.")] = "realtime",
    key_file: Annotated[str | None, typer.Option(
        "--key-file", help="File holding the shared key (a regular file, chmod 600, at least "
        "16 bytes): each session opens with a nonce handshake and every datagram is "
        "HMAC-SHA256 authenticated under its session's key.")] = None,
    duration: Annotated[
        float, typer.Option("--duration", help="Stop after this many seconds (0: run until ^C).")
    ] = 0.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print the final stats as JSON.")] = False,
    package_path: Annotated[list[Path] | None, _PACKAGE_PATH] = None,
    record: Annotated[Path | None, typer.Option(
        "--record", help="Record every control period to this .mcap file (streamed while "
        "serving: a crash loses at most the last second).")
    ] = None,
) -> None:
    """Start the robot server for a scene on a UDP port; SIGTERM stops it like Ctrl-C."""
    from .._errors import InvalidInputError
    from ..robot import RobotServer, check_mode, read_key
    from ..sim.mujoco import MujocoPlant
    from ..validation import check_number

    duration = check_number("--duration", duration, minimum=0.0)
    if record is not None and record.suffix.lower() != ".mcap":
        raise InvalidInputError(f"--record must be a file ending in .mcap, got {str(record)!r}")
    mode = check_mode(mode, "--mode")
    key = None if key_file is None else read_key(key_file)
    plant = MujocoPlant(scene, axes=axes, package_paths=tuple(package_path or ()))
    _warn_before_running(plant.scene)
    server = RobotServer(plant, host=host, port=port, mode=mode, key=key, record=record)
    logging.basicConfig(stream=sys.stderr, level=logging.INFO, format="comotion: %(message)s")
    terminated = threading.Event()
    in_main = threading.current_thread() is threading.main_thread()  # signals need it
    previous = signal.signal(signal.SIGTERM, lambda *_: terminated.set()) if in_main else None
    bound_host, bound_port = server.address
    sys.stderr.write(f"comotion: serving scene {scene} ({plant.n_agents} arm(s), axes {axes}, "
                     f"{mode} mode) on udp://{bound_host}:{bound_port}\n")
    sys.stderr.flush()
    server.start()
    try:
        started = time.monotonic()
        while (server.running and not terminated.is_set()
               and (duration == 0.0 or time.monotonic() - started < duration)):
            time.sleep(0.05)
        if terminated.is_set():
            sys.stderr.write("comotion: terminated, stopping the server\n")
    except KeyboardInterrupt:
        sys.stderr.write("comotion: interrupted, stopping the server\n")
    finally:
        server.stop()
        if in_main:
            signal.signal(signal.SIGTERM, previous)
    stats = dict(server.stats)
    if record is not None and server.recorder is not None:
        written = server.recorder.n_periods
        sys.stderr.write(f"comotion: recorded {written} period(s) to {record}\n" if written
                         else "comotion: no period to record, no file written\n")
    if as_json:
        print_json({"scene": scene, "port": bound_port, "mode": mode, "stats": stats})
    else:
        typer.echo(" ".join(f"{k}={v}" for k, v in sorted(stats.items())) or "no packets")


def _warn_before_running(scene: object) -> None:
    """Print the scene's checks at home (hidden forces, thin margins) as warnings on stderr."""
    from ..sim.mujoco import check_scene

    checks = check_scene(scene, corners=False)  # type: ignore[arg-type]
    for line in checks["errors"] + checks["warnings"]:
        sys.stderr.write(f"comotion: warning: {line}\n")


@app.command()
def scenes(
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """List the built-in scenes."""
    from ..sim.mujoco import list_scenes, load_scene

    loaded = [load_scene(name) for name in list_scenes()]
    if as_json:
        print_json({"scenes": [{"name": s.name, "arms": s.n_arms, "description": s.description,
                                "file": s.file} for s in loaded]})
    else:
        for scene in loaded:
            typer.echo(f"{scene.name:<14} {scene.description}")


@app.command()
def inspect(
    scene: Annotated[str, typer.Argument(help="Built-in scene name or a scene .toml file.")],
    package_path: Annotated[list[Path] | None, _PACKAGE_PATH] = None,
    arms: Annotated[int | None, typer.Option(
        "--arms", help="Refuse a scene that does not have this many arms.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Load a scene, print what was loaded and check what would break a run: home inside the
    workspace and reachable, the workspace's corners reachable, joint-limit margins, wrist
    forces and contacts at home. Exits 2 when a check fails."""
    from .._errors import InvalidInputError
    from ..sim.mujoco import check_scene, describe_scene, load_scene

    loaded = load_scene(scene, tuple(package_path or ()), n_arms=arms)
    info = describe_scene(loaded)
    checks = check_scene(loaded)
    info["checks"] = checks
    if as_json:
        print_json(info)
    else:
        _print_inspection(info)
    if checks["errors"]:
        raise InvalidInputError(f"scene {loaded.name!r} will not run: "
                                + "; ".join(checks["errors"]))


def _print_inspection(info: dict) -> None:
    typer.echo(f"scene {info['name']} ({info['file']}), timestep {info['timestep']} s")
    checks = {arm["name"]: arm for arm in info["checks"]["arms"]}
    for arm in info["arms"]:
        check = checks[arm["name"]]
        typer.echo(f"  arm {arm['name']}: {arm['dof']} joints, model {arm['model']}, "
                   f"tool at {arm['ee_position']} m, F/T sensor {arm['ft_sensor']}")
        typer.echo(f"    home {arm['home']} m: inside the workspace "
                   f"{_yes(check['home_inside_workspace'])}, reachable "
                   f"{_yes(check['home_reachable'])}; workspace corners reached "
                   f"{check['workspace_corners_reachable']:.0%}; joint-limit margin "
                   f"{check['joint_limit_margin']:.3f} rad ({check['nearest_limit_joint']})")
        if any(check["added_armature"]):
            typer.echo(f"    rotor inertia added where the model has none: "
                       f"{check['added_armature']} kg m^2")
        if "wrist_force" in check:
            typer.echo(f"    at home: wrist force {check['wrist_force']} N, carried weight "
                       f"{check['carried_weight']} N")
    for body in info["objects"]:
        typer.echo(f"  object {body['name']}: {body['mass']} kg at {body['position']} m")
    for contact in info["checks"]["contacts"]:
        typer.echo(f"  contact at home: {' - '.join(contact['bodies'])}, "
                   f"{contact['normal_force']} N")
    for warning in info["checks"]["warnings"]:
        typer.echo(f"  warning: {warning}")


def _yes(flag: bool) -> str:
    return "yes" if flag else "NO"


@app.command()
def render(
    scene: Annotated[str, typer.Argument(help="Scene name (see `comotion sim scenes`) or a "
                                              "scene .toml file.")],
    out: Annotated[str, typer.Option("--out", help="Output file: .webm or .mp4 (video) or .png "
                                                   "(the last frame).")],
    skill: Annotated[str | None, typer.Option(
        "--skill", help="A saved DMP skill (JSON) the first arm follows.")] = None,
    duration: Annotated[float, typer.Option("--duration", help="Simulated time, s.")] = 2.0,
    width: Annotated[int, typer.Option("--width", help="Frame width, pixels.")] = 640,
    height: Annotated[int, typer.Option("--height", help="Frame height, pixels.")] = 480,
    package_path: Annotated[list[Path] | None, _PACKAGE_PATH] = None,
    camera: Annotated[str | None, typer.Option(
        "--camera", help="A camera of the model, by name (instead of the free camera).")] = None,
    azimuth: Annotated[float | None, typer.Option(
        "--azimuth", help="Free camera azimuth, deg (default 155).")] = None,
    elevation: Annotated[float | None, typer.Option(
        "--elevation", help="Free camera elevation, deg, -90 .. 90 (default -20).")] = None,
    distance: Annotated[float | None, typer.Option(
        "--distance", help="Free camera distance to the point looked at, m (default 2).")] = None,
    lookat: Annotated[tuple[float, float, float] | None, typer.Option(
        "--lookat", help="Point the free camera looks at, X Y Z in m (default: between the "
        "arms' bases and homes).")] = None,
) -> None:
    """Render scene SCENE offscreen (EGL or OSMesa) as a video or a single frame."""
    from ..experiments import Progress
    from ..io import load_skill
    from ..render import render_scene
    from ..sim.mujoco import load_scene

    loaded = load_scene(scene, tuple(package_path or ()))
    _warn_before_running(loaded)
    view = _camera(loaded, camera, azimuth=azimuth, elevation=elevation, distance=distance,
                   lookat=lookat)
    dmp = None if skill is None else load_skill(skill)
    progress = Progress()
    path = render_scene(scene, out, skill=dmp, duration=duration, width=width,
                        height=height, camera=view, package_paths=tuple(package_path or ()),
                        progress=lambda done, total: progress.update("render", done, total))
    typer.echo(f"wrote {path}")


def _camera(scene: object, name: str | None, **free: object) -> object:
    """The named model camera, or the scene's default free camera with the given changes."""
    from dataclasses import replace

    from .._errors import InvalidInputError
    from ..render import default_camera

    changes = {k: v for k, v in free.items() if v is not None}
    if name is not None:
        if changes:
            raise InvalidInputError(f"--camera {name!r} is a model camera: it takes no "
                                    f"{', '.join('--' + k for k in changes)}")
        return name
    return replace(default_camera(scene), **changes)  # type: ignore[arg-type]
