"""Key frames and videos of chosen episodes, and a run's files (rows, summary, media)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._fileio import atomic_write_text
from ...jsonable import to_jsonable
from ...plant import Measurement
from ...validation import check_int
from ._run import RunResult

__all__ = ["EpisodeFilm", "write_run"]

_KEY_FRAMES = 5


class EpisodeFilm:
    """Frames of the chosen episodes from one of robosuite's cameras, every ``every``-th
    control period (a :data:`StepHook` for :func:`run_episodes`).

    Parameters
    ----------
    episodes : set of int
        Episode indices (from 0) to film.
    every : int
        Control periods between frames (2 at 20 Hz: a 10 fps video).
    camera : str
        A camera of robosuite's scene (``frontview``, ``birdview``, ``agentview``, ...).
    width, height : int
        Frame size, pixels.
    """

    def __init__(self, episodes: set[int], *, every: int = 2, camera: str = "frontview",
                 width: int = 320, height: int = 240) -> None:
        self.episodes = {check_int("episode", e, minimum=0) for e in episodes}
        self.every = check_int("every", every, minimum=1)
        self.camera = camera
        self.size = (check_int("width", width, minimum=1), check_int("height", height, minimum=1))
        self.frames: dict[int, list[NDArray[np.uint8]]] = {}
        self._renderer: Any = None
        self._model: Any = None
        self._count = 0

    def __call__(self, episode: int, plant: Any, measurement: Measurement) -> None:
        if episode not in self.episodes:
            return
        frames = self.frames.setdefault(episode, [])
        if not frames:
            self._count = 0
        self._count += 1
        if (self._count - 1) % self.every:
            return
        frames.append(self._render(plant))

    def _render(self, plant: Any) -> NDArray[np.uint8]:
        from ...render import Renderer  # GL is set up only when something is filmed

        if self._renderer is None or self._model is not plant.model:
            self.close()
            self._renderer = Renderer(plant.model, width=self.size[0], height=self.size[1],
                                      camera=self.camera, shadows=False)
            self._model = plant.model
        return self._renderer.render(plant.data)

    def close(self) -> None:
        """Free the GL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def write(self, out: Path, fps: float = 10.0) -> list[Path]:
        """Each filmed episode's video (episode<N>.mp4) and key frames (episode<N>.png, five
        frames evenly over the episode, side by side)."""
        from ...render import side_by_side, write_png, write_video

        paths = []
        for episode, frames in sorted(self.frames.items()):
            picks = np.linspace(0, len(frames) - 1, min(_KEY_FRAMES, len(frames))).round()
            paths.append(write_png(out / f"episode{episode + 1}.png",
                                   side_by_side([frames[int(i)] for i in picks])))
            paths.append(write_video(out / f"episode{episode + 1}.mp4", frames, fps=fps))
        return paths


def write_run(result: RunResult, out: Path, film: EpisodeFilm | None = None) -> list[Path]:
    """``episodes.json`` (one row per episode), ``summary.json`` and the film's media in
    ``out`` (created); returns the paths written."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [atomic_write_text(out / "episodes.json",
                               json.dumps(to_jsonable({"episodes": result.rows()}), indent=1)),
             atomic_write_text(out / "summary.json",
                               json.dumps(to_jsonable(result.summary()), indent=1))]
    if film is not None:
        paths += film.write(out)
    return [Path(p) for p in paths]
