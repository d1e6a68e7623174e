"""Running experiments: seeded contexts, progress on stderr, metrics.json and figures on disk."""

from __future__ import annotations

import datetime
import json
import os
import sys
import time
import traceback
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from .. import __version__, versions
from .._fileio import atomic_write_bytes, atomic_write_text
from ..jsonable import to_jsonable
from ._params import params_as_dict
from ._registry import Experiment, get_experiment, list_experiments
from ._result import MEDIA_KINDS, ExperimentResult, verdict

__all__ = ["Progress", "RunContext", "RunRecord", "run_experiment", "run_experiments"]

SCHEDULER_VARIABLE = "COMOTION_DASK_SCHEDULER"


class Progress:
    """Progress of long work, written to a stream (stderr by default) at most every few seconds.

    On a terminal the line is redrawn in place; elsewhere (CI logs) one line is printed per
    interval, so logs stay short.
    """

    def __init__(self, stream: TextIO | None = None, *, interval_s: float = 2.0) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.interval_s = interval_s
        self._last = 0.0
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def message(self, text: str) -> None:
        if self._tty:
            self.stream.write("\r\033[K")
        self.stream.write(text + "\n")
        self.stream.flush()

    def update(self, label: str, done: float, total: float, detail: str = "") -> None:
        now = time.monotonic()
        if now - self._last < self.interval_s and done < total:
            return
        self._last = now
        fraction = 0.0 if total <= 0 else min(1.0, done / total)
        bar = "#" * int(round(20 * fraction))
        line = f"  {label} [{bar:<20}] {100 * fraction:5.1f}% {detail}".rstrip()
        if self._tty:
            self.stream.write("\r\033[K" + line)
            if done >= total:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


@dataclass
class RunContext:
    """What an experiment may use besides its params.

    Attributes
    ----------
    experiment_id : str
    quick : bool
        True for the ``--quick`` variant.
    seed : int
        Seed of :attr:`rng`; derived from the id unless the params name a ``seed``.
    rng : numpy.random.Generator
        The experiment's explicit random generator.
    scheduler : str or None
        Dask scheduler address for sweeps (``--scheduler`` or ``COMOTION_DASK_SCHEDULER``).
    network : bool
        False with ``--no-network``: robot-loop experiments run in-process.
    out_dir : pathlib.Path or None
        The experiment's own output folder, for any extra files it writes.
    """

    experiment_id: str
    quick: bool = False
    seed: int = 0
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    scheduler: str | None = None
    network: bool = True
    out_dir: Path | None = None
    progress_sink: Progress | None = None

    def progress(self, done: float, total: float, detail: str = "") -> None:
        """Report progress of the experiment's long loops (epochs, trials, sweep points)."""
        if self.progress_sink is not None:
            self.progress_sink.update(self.experiment_id, done, total, detail)


@dataclass(frozen=True)
class RunRecord:
    """The metrics of one experiment run, as written to ``metrics.json``."""

    metrics: dict[str, Any]
    result: ExperimentResult | None

    @property
    def holds(self) -> bool:
        return bool(self.metrics.get("holds"))

    @property
    def verdict(self) -> str:
        """``"error"``, ``"reproduces"`` or ``"does not reproduce"``."""
        return verdict(self.metrics)

    @property
    def failed(self) -> bool:
        return "error" in self.metrics


def _seed_for(experiment_id: str, params: Any) -> int:
    seed = getattr(params, "seed", None)
    if isinstance(seed, int) and not isinstance(seed, bool):
        return seed
    return zlib.crc32(experiment_id.encode("utf-8"))


def run_experiment(
    experiment: Experiment | str,
    *,
    overrides: Mapping[str, Any] | None = None,
    quick: bool = False,
    out_dir: str | os.PathLike[str] | None = None,
    scheduler: str | None = None,
    network: bool = True,
    progress: Progress | None = None,
    catch: bool = False,
) -> RunRecord:
    """Run one experiment and, when ``out_dir`` is given, write its metrics and figures there.

    With ``catch=True`` an exception inside the experiment is recorded in the metrics (as
    ``"error"``, with ``holds`` false) instead of propagating, so a batch run goes on.
    ``metrics["run"]`` says when and how the run was made; ``metrics["media"]`` lists the
    result's media files as ``{"name", "file", "kind"}`` (kind ``"image"`` or ``"video"``).
    """
    if isinstance(experiment, str):
        experiment = get_experiment(experiment)
    params = experiment.resolve_params(overrides, quick=quick)
    seed = _seed_for(experiment.id, params)
    folder = None if out_dir is None else Path(out_dir) / experiment.id
    ctx = RunContext(
        experiment.id,
        quick=quick,
        seed=seed,
        rng=np.random.default_rng(seed),
        scheduler=scheduler or os.environ.get(SCHEDULER_VARIABLE) or None,
        network=network,
        out_dir=folder,
        progress_sink=progress,
    )
    metrics: dict[str, Any] = {
        "id": experiment.id,
        "title": experiment.title,
        "source": experiment.source,
        "params": params_as_dict(params),
        "reported": dict(experiment.reported),
        "quick": quick,
        "seed": seed,
        "comotion_version": __version__,
        "run": {
            "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "version": __version__,
            "versions": versions(),
            "seed": seed,
            "quick": quick,
        },
    }
    started = time.perf_counter()
    result: ExperimentResult | None = None
    try:
        result = experiment.run(params, ctx)
    except Exception as error:
        if not catch:
            raise
        metrics.update(
            measured={},
            checks=[],
            holds=False,
            error=f"{type(error).__name__}: {error}",
            traceback=traceback.format_exc(),
        )
    elapsed = time.perf_counter() - started
    if result is not None:
        metrics.update(
            measured=dict(result.measured),
            checks=[check.to_dict() for check in result.checks],
            holds=result.holds,
            notes=result.notes,
        )
    metrics["elapsed_s"] = round(elapsed, 3)
    metrics["figures"] = []
    metrics["media"] = []
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        if result is not None:
            metrics["figures"] = _save_figures(folder, result.figures)
            metrics["media"] = _save_media(folder, result.media)
        atomic_write_text(folder / "metrics.json", json.dumps(to_jsonable(metrics), indent=2))
    elif result is not None:
        _close_figures(result.figures)
    return RunRecord(to_jsonable(metrics), result)


def _save_figures(folder: Path, figures: Mapping[str, Any]) -> list[str]:
    import io

    import matplotlib.pyplot as plt

    names = []
    for stem, figure in figures.items():
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
        plt.close(figure)
        atomic_write_bytes(folder / f"{stem}.png", buffer.getvalue())
        names.append(f"{stem}.png")
    return names


def _save_media(folder: Path, media: Mapping[str, bytes]) -> list[dict[str, str]]:
    entries = []
    for name, content in media.items():
        atomic_write_bytes(folder / name, content)
        entries.append({"name": Path(name).stem, "file": name,
                        "kind": MEDIA_KINDS[Path(name).suffix]})
    return entries


def _close_figures(figures: Mapping[str, Any]) -> None:
    if figures:
        import matplotlib.pyplot as plt

        for figure in figures.values():
            plt.close(figure)


def run_experiments(
    ids: Sequence[str] | None = None,
    *,
    overrides: Mapping[str, Any] | None = None,
    quick: bool = False,
    out_dir: str | os.PathLike[str] = "comotion-report",
    scheduler: str | None = None,
    network: bool = True,
    progress: Progress | None = None,
    on_record: Callable[[RunRecord], None] | None = None,
) -> list[RunRecord]:
    """Run experiments (all when ``ids`` is empty) and write their outputs to ``out_dir``.

    ``overrides`` must name params of every selected experiment; all ids, names, types and
    bounds are checked before anything runs, so a typo costs nothing. (The report is written
    by :func:`comotion.report.write_report`.)
    """
    experiments = [get_experiment(i) for i in ids] if ids else list_experiments()
    for experiment in experiments:
        experiment.resolve_params(overrides, quick=quick)
    progress = progress or Progress()
    records = []
    for index, experiment in enumerate(experiments, start=1):
        progress.message(f"[{index}/{len(experiments)}] {experiment.id}: {experiment.title}")
        record = run_experiment(
            experiment,
            overrides=overrides,
            quick=quick,
            out_dir=out_dir,
            scheduler=scheduler,
            network=network,
            progress=progress,
            catch=True,
        )
        progress.message(_verdict_line(record))
        records.append(record)
        if on_record is not None:
            on_record(record)
    return records


def _verdict_line(record: RunRecord) -> str:
    metrics = record.metrics
    if record.failed:
        return f"    ERROR after {metrics['elapsed_s']:.1f} s: {metrics['error']}"
    checks = metrics["checks"]
    passed = sum(1 for c in checks if c["holds"])
    return (f"    {verdict(metrics)}: {passed}/{len(checks)} checks hold,"
            f" {metrics['elapsed_s']:.1f} s")
