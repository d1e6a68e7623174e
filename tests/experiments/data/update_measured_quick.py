"""Regenerate ``measured_quick.json``: the quick form's measured values of every experiment.

Beside the values it writes each check's verdict and the environment they were measured in
(library versions and processor; see ``measured_environment.py``).

Usage (from the repository root)::

    .venv/bin/python tests/experiments/data/update_measured_quick.py            # run them now
    .venv/bin/python tests/experiments/data/update_measured_quick.py --from DIR  # read a run
    .venv/bin/python tests/experiments/data/update_measured_quick.py --only X-kitchen S-plan

Run with ``.venv-robosuite/bin/python`` it records robosuite's experiments (``RS-``) in
``measured_quick_robosuite.json``. Regenerate only when a change of measured values is
intended, and say so in the commit.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from measured_environment import data_file, environment, recorded_here  # noqa: E402

DATA_FILE = data_file()


def metrics_from_runs(only: list[str] | None = None) -> dict[str, dict[str, Any]]:
    from comotion.experiments import list_experiments, run_experiment

    ids = [e.id for e in list_experiments() if recorded_here(e.id)] if only is None else only
    return {i: run_experiment(i, quick=True).metrics for i in ids}


def metrics_from_folder(folder: Path) -> dict[str, dict[str, Any]]:
    found = {}
    for path in sorted(folder.glob("*/metrics.json")):
        metrics = json.loads(path.read_text(encoding="utf-8"))
        if not metrics.get("quick"):
            raise SystemExit(f"{path} is not from a --quick run")
        run_versions = metrics.get("run", {}).get("versions", {})
        here = {name: value for name, value in environment().items() if name != "processor"}
        if any(run_versions.get(name) != value for name, value in here.items()):
            raise SystemExit(f"{path} was made with {run_versions}, not this environment's "
                             f"{here}")
        found[metrics["id"]] = metrics
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="folder", type=Path, default=None,
                        help="a `comotion reproduce --quick` output folder to read instead")
    parser.add_argument("--only", nargs="+", metavar="ID", default=None,
                        help="run only these experiments and keep the others' recorded values")
    args = parser.parse_args()
    metrics = (metrics_from_runs(args.only) if args.folder is None
               else metrics_from_folder(args.folder))
    data = {"environment": environment(), "experiments": {}, "verdicts": {}}
    if args.only is not None:
        old = json.loads(DATA_FILE.read_text(encoding="utf-8"))
        if old["environment"] != data["environment"]:
            raise SystemExit("--only keeps values recorded in another environment: "
                             f"{old['environment']}; regenerate them all")
        data = old
    for experiment_id, m in metrics.items():
        data["experiments"][experiment_id] = m["measured"]
        data["verdicts"][experiment_id] = [[c["name"], bool(c["holds"])] for c in m["checks"]]
    DATA_FILE.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote {len(data['experiments'])} experiments to {DATA_FILE}")


if __name__ == "__main__":
    main()
