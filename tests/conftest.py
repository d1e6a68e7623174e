"""Test configuration: non-interactive plots, single-threaded BLAS, a numba cache in the repo."""

import os
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads; see the Makefile
os.environ.setdefault("OMP_NUM_THREADS", "1")


def _kernel_digest(root: Path) -> str:
    """The digest naming the numba cache folder (as the Makefile's KERNEL_DIGEST): numba does
    not notice a layout constant changed in another module than the cached kernel's."""
    import hashlib
    import re

    pattern = re.compile(rb"^(import|from) numba", re.M)
    files = sorted(str(p.relative_to(root)) for p in (root / "src" / "comotion").rglob("*.py")
                   if pattern.search(p.read_bytes()))
    return hashlib.sha256(b"".join((root / f).read_bytes() for f in files)).hexdigest()[:16]


def _cache_folder() -> str:
    """``.numba-cache``, or ``.numba-cache-robosuite`` in a venv with robosuite (its numpy 1
    must not load kernels compiled against the main venv's numpy 2), as the Makefile names it."""
    import importlib.util

    return ".numba-cache-robosuite" if importlib.util.find_spec("robosuite") else ".numba-cache"


_ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("NUMBA_CACHE_DIR", str(_ROOT / _cache_folder() / _kernel_digest(_ROOT)))


def pytest_terminal_summary(terminalreporter) -> None:
    """Say how the recorded quick values were compared: exactly, or within tolerances."""
    import json
    import sys

    here = Path(__file__).resolve().parent / "experiments"
    sys.path.insert(0, str(here))
    from measured_environment import data_file, environment_differences

    recorded = json.loads(data_file().read_text())["environment"]
    changed = environment_differences(recorded)
    terminalreporter.write_line(
        "recorded quick values: " + ("compared to rounding, rel 1e-9 (the environment they "
                                     "were recorded in)"
                                     if not changed else
                                     f"compared within tolerances, the environment differs: "
                                     f"{changed}"))


def pytest_collection_modifyitems(items) -> None:
    """The test modules that hold tests marked ``slow`` first (each module whole and in its
    order, so its module fixtures are made once), the rest after: the two xdist workers of
    ``make test`` then start the long ones together and finish on short ones, instead of one
    worker running a long test alone at the end. Not those of a real-time loop over UDP (marked
    ``network``): they keep their place, after the numba kernels their loops run have been
    compiled (and cached) by the tests before them."""
    def slow(item) -> bool:
        return (item.get_closest_marker("slow") is not None
                and item.get_closest_marker("network") is None)

    first = {item.module.__name__ for item in items if slow(item) and item.module is not None}
    items.sort(key=lambda item: item.module is None or item.module.__name__ not in first)
