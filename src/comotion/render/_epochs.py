"""Pictures of what the arms did: replays of commanded trajectories, key frames and videos.

A physics experiment drives its plant through the UDP robot loop, where the plant lives in the
server; these helpers re-run the logged commands on a fresh plant in this process and draw it.
MuJoCo is deterministic, so the replay of a deterministic scene is the run itself (a scene with
a randomised person, like the lid scene, replays with a new draw of the person).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from .._fileio import atomic_write_bytes
from ..sim.mujoco import MujocoPlant
from ..validation import check_array, check_choice, check_int, check_number, check_positive
from ._media import VIDEO_FORMATS, encode_png, encode_video, grid
from ._renderer import Camera, Renderer, default_camera

__all__ = ["render_epochs", "render_scene", "replay", "skill_commands"]


def replay(plant: MujocoPlant, commands: ArrayLike, renderer: Renderer, *,
           samples: Sequence[int], label: str = "",
           progress: Callable[[int, int], None] | None = None) -> list[NDArray[np.uint8]]:
    """Reset ``plant`` at ``commands[0]``, step it through ``commands[1:]``, draw chosen samples.

    Parameters
    ----------
    plant : MujocoPlant
    commands : array-like, shape (n_samples, n_agents, n_dims)
        Commanded positions, m; row 0 is the start (as in :class:`comotion.coupling.EpochRecord`).
    renderer : Renderer
        Made for ``plant.model``.
    samples : sequence of int
        Sample indices (0 .. n_samples - 1) to draw, in any order.
    label : str
        Text drawn before the time on each frame.
    progress : callable, optional
        Called as ``progress(done, total)`` after each control period stepped.

    Returns
    -------
    list of ndarray
        One RGB frame per entry of ``samples``, in the order given.
    """
    commands = _commands(plant, "commands", commands)
    wanted = [check_int("samples[i]", s, minimum=0, maximum=len(commands) - 1) for s in samples]
    if renderer.model is not plant.model:
        raise InvalidInputError("renderer must be a Renderer made for plant.model")
    drawn: dict[int, NDArray[np.uint8]] = {}
    pending = set(wanted)
    last = max(wanted, default=-1)
    plant.reset(commands[0])
    for index in range(last + 1):
        if index > 0:
            plant.step(commands[index])
            if progress is not None:
                progress(index, last)
        if index in pending:
            pending.discard(index)
            text = f"{label}  t = {plant.time:.2f} s" if label else f"t = {plant.time:.2f} s"
            drawn[index] = renderer.render(plant.data, label=text)
    return [drawn[index] for index in wanted]


def render_epochs(
    plant_factory: Callable[[], MujocoPlant],
    commands: Sequence[ArrayLike],
    *,
    labels: Sequence[str] | None = None,
    keyframes: int = 4,
    fps: float = 25.0,
    width: int = 320,
    height: int = 240,
    camera: Camera | str | None = None,
    video_format: str = "webm",
    shadows: bool = False,
) -> dict[str, bytes]:
    """Key frames of epochs and a video of the last one, as media files for a report.

    Parameters
    ----------
    plant_factory : callable
        Returns a new :class:`MujocoPlant` of the experiment's scene, axes and gains.
    commands : sequence of array-like, each (n_samples, n_agents, n_dims)
        The commanded positions of each epoch to show, m (``EpochRecord.command``).
    labels : sequence of str, optional
        One label per epoch (default ``"epoch 1"``, ``"epoch 2"``, ...).
    keyframes : int
        Key frames per epoch, evenly spaced in time from the start to the end.
    fps : float
        Video frame rate, frames per second of simulated time (rounded to a whole number of
        control periods per frame, so the video plays in real time).
    width, height : int
        Size of each frame, pixels (even; at most the scene's 640 x 480 offscreen buffer).
    camera : Camera or str, optional
        Default: :func:`default_camera` of the plant's scene.
    video_format : {"webm", "mp4"}
        VP9 WebM (plays in every Chromium build) or H.264 MP4.
    shadows : bool
        Draw shadows; off by default because software GL (no GPU, as in CI) draws a frame
        several times slower with them.

    Returns
    -------
    dict
        ``{"keyframes.png": PNG, "last_epoch.<video_format>": video}``: one row of key frames
        per epoch, and the last epoch in real time.

    Notes
    -----
    The commands are replayed on the bare plant: where a safety filter clamped a command in
    the run, the replay tracks the unclamped one (the run's ``safety_counts`` say whether any
    was clamped). In a physics experiment, with ``logs`` its list of ``EpochLog``::

        from comotion.render import gl_available, render_epochs
        media = render_epochs(lambda: MujocoPlant("stick", axes="z"),
                              [logs[0].record.command, logs[-1].record.command],
                              labels=["epoch 1", f"epoch {len(logs)}"]) if gl_available() else {}
        return ExperimentResult(..., media=media)
    """
    if not callable(plant_factory):
        raise InvalidInputError("plant_factory must be a callable returning a MujocoPlant")
    if isinstance(commands, np.ndarray) or not isinstance(commands, Sequence) or not commands:
        raise InvalidInputError("commands must be a non-empty sequence of (n_samples, n_agents,"
                                " n_dims) arrays, one per epoch")
    labels = [f"epoch {i + 1}" for i in range(len(commands))] if labels is None else list(labels)
    if len(labels) != len(commands) or not all(isinstance(x, str) for x in labels):
        raise InvalidInputError(f"labels must be {len(commands)} strings, one per epoch, got "
                                f"{labels!r}")
    keyframes = check_int("keyframes", keyframes, minimum=1, maximum=12)
    fps = check_positive("fps", fps)
    video_format = check_choice("video_format", video_format, tuple(VIDEO_FORMATS))
    plant = plant_factory()
    if not isinstance(plant, MujocoPlant):
        raise InvalidInputError(
            f"plant_factory must return a MujocoPlant, got {type(plant).__name__}")
    epochs = [_commands(plant, f"commands[{i}]", c) for i, c in enumerate(commands)]
    every = max(1, int(round(1.0 / (fps * plant.dt))))
    with Renderer(plant.model, width=width, height=height, shadows=shadows,
                  camera=camera if camera is not None else default_camera(plant.scene)) as renderer:
        rows = [replay(plant, epoch, renderer, samples=_evenly(len(epoch), keyframes),
                       label=label) for epoch, label in zip(epochs, labels, strict=True)]
        video = replay(plant, epochs[-1], renderer, samples=range(0, len(epochs[-1]), every),
                       label=labels[-1])
    return {"keyframes.png": encode_png(grid(rows)),
            f"last_epoch.{video_format}": encode_video(video, fps=1.0 / (every * plant.dt),
                                                       video_format=video_format)}


def skill_commands(plant: MujocoPlant, skill: Any, duration: float) -> NDArray[np.float64]:
    """Commands (n_samples, n_agents, n_dims) for ``duration`` s: the first arm follows the skill.

    The skill is a DMP (anything with ``open_loop()`` and ``n_dims`` equal to the plant's) whose
    rollout is resampled at the control period and held at its end; the other arms hold their
    home positions. ``skill=None`` holds every arm at home.
    """
    duration = check_number("duration", duration, minimum=0.0, exclusive_minimum=True,
                            maximum=600.0)
    n_samples = int(round(duration / plant.dt)) + 1
    home = plant.scene.home
    columns = ["xyz".index(axis) for axis in plant.axes]
    commands = np.repeat(np.array(home, dtype=np.float64)[None][:, :, columns], n_samples, axis=0)
    if skill is None:
        return commands
    if not callable(getattr(skill, "open_loop", None)) or getattr(skill, "n_dims", None) != \
            plant.n_dims:
        raise InvalidInputError(f"skill must be a DMP with {plant.n_dims} dimensions (axes "
                                f"{plant.axes!r}) and open_loop(), got {type(skill).__name__}")
    T, Y = skill.open_loop()
    t = np.arange(n_samples) * plant.dt
    commands[:, 0] = np.column_stack([np.interp(t, T, Y[:, d]) for d in range(plant.n_dims)])
    return commands


def render_scene(scene: str, out: str | os.PathLike[str], *, skill: Any = None,
                 duration: float = 2.0, width: int = 640, height: int = 480, fps: float = 25.0,
                 camera: Camera | str | None = None, shadows: bool = True,
                 package_paths: Sequence[str | os.PathLike[str]] = (),
                 progress: Callable[[int, int], None] | None = None) -> Path:
    """Render a scene run to ``out``: a video (.webm, .mp4) or the last frame (.png).

    The arms start at their home positions (the first arm at the skill's start) and the first
    arm follows ``skill`` (see :func:`skill_commands`) for ``duration`` s. ``camera`` is a free
    :class:`Camera` or a model camera's name (default: :func:`default_camera`);
    ``package_paths`` resolve the scene's ``package://`` URIs; ``progress(done, total)`` is
    called after each control period simulated.
    """
    suffix = Path(out).suffix.lower().lstrip(".")
    if suffix not in ("png", *VIDEO_FORMATS):
        raise InvalidInputError(f"out must end in .png, .webm or .mp4, got {str(out)!r}")
    plant = MujocoPlant(scene, package_paths=tuple(package_paths))
    commands = skill_commands(plant, skill, duration)
    fps = check_positive("fps", fps)
    every = max(1, int(round(1.0 / (fps * plant.dt))))
    samples = [len(commands) - 1] if suffix == "png" else range(0, len(commands), every)
    with Renderer(plant.model, width=width, height=height, shadows=shadows,
                  camera=camera if camera is not None else default_camera(plant.scene)) as renderer:
        frames = replay(plant, commands, renderer, samples=samples, label=plant.scene.name,
                        progress=progress)
    data = (encode_png(frames[0]) if suffix == "png"
            else encode_video(frames, fps=1.0 / (every * plant.dt), video_format=suffix))
    return atomic_write_bytes(out, data)


def _evenly(n_samples: int, count: int) -> list[int]:
    return sorted({int(i) for i in np.round(np.linspace(0, n_samples - 1, count))})


def _commands(plant: MujocoPlant, name: str, value: ArrayLike) -> NDArray[np.float64]:
    array = check_array(name, value, ndim=3)
    if array.shape[1:] != (plant.n_agents, plant.n_dims) or len(array) < 2:
        raise InvalidInputError(
            f"{name} must have shape (n_samples >= 2, {plant.n_agents}, {plant.n_dims}), got "
            f"{array.shape}")
    return array
