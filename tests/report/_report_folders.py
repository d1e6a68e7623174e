"""Report folders for the tests: metrics.json files (and media) as the runner writes them."""

import datetime
import json
from pathlib import Path

NOW = datetime.datetime(2026, 12, 15, 3, 30, 0, tzinfo=datetime.UTC)


def iso(moment):
    return moment.isoformat(timespec="seconds")


def write_metrics(out_dir, experiment_id, *, started=None, elapsed_s=1.0, holds=True,
                  checks=None, media=(), files=None, seed=7, quick=True, legacy=False,
                  versions=None):
    """Write ``<out_dir>/<id>/metrics.json`` (and ``files``: name -> bytes) like the runner.

    ``legacy`` leaves out ``run`` and ``media``, as files written before they existed.
    """
    folder = Path(out_dir) / experiment_id
    folder.mkdir(parents=True, exist_ok=True)
    checks = checks if checks is not None else [
        {"name": "error small", "reported": 0.003, "measured": 0.001, "holds": holds,
         "criterion": "measured <= 0.003"}]
    metrics = {
        "id": experiment_id, "title": f"title of {experiment_id}", "source": "G6, Fig. 7",
        "params": {"epochs": 3}, "reported": {}, "quick": quick, "seed": seed,
        "comotion_version": "0.1.0", "measured": {"error": 0.001}, "checks": checks,
        "holds": all(c["holds"] for c in checks), "notes": "", "elapsed_s": elapsed_s,
        "figures": [],
    }
    if not legacy:
        metrics["run"] = {"started": iso(started or NOW), "version": "0.1.0", "seed": seed,
                          "quick": quick}
        if versions is not None:
            metrics["run"]["versions"] = versions
        metrics["media"] = [{"name": Path(f).stem, "file": f,
                             "kind": "video" if f.endswith((".webm", ".mp4")) else "image"}
                            for f in media]
    for name, content in (files or {}).items():
        (folder / name).write_bytes(content)
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=2), encoding="utf-8")
    return metrics
