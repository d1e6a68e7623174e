"""Test configuration: non-interactive plots, single-threaded BLAS, a numba cache in the repo."""

import os
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads; see the Makefile
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[1] / ".numba-cache"))


def pytest_terminal_summary(terminalreporter) -> None:
    """Say how the recorded quick values were compared: exactly, or within tolerances."""
    import json
    import sys

    here = Path(__file__).resolve().parent / "experiments"
    sys.path.insert(0, str(here))
    from measured_environment import environment_differences

    recorded = json.loads((here / "data" / "measured_quick.json").read_text())["environment"]
    changed = environment_differences(recorded)
    terminalreporter.write_line(
        "recorded quick values: " + ("compared exactly (the environment they were recorded in)"
                                     if not changed else
                                     f"compared within tolerances, the environment differs: "
                                     f"{changed}"))
