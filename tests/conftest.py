"""Test configuration: non-interactive plots, single-threaded BLAS, a numba cache in the repo."""

import os
from pathlib import Path

import pytest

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


# The longest units of each suite (xdist groups of tests/experiments/conftest.py, measured CPU
# seconds cold): in .venv-robosuite the quick records of RS-two-arm-handover (98 s) and
# RS-two-arm-lift (78 s), in .venv X-kitchen's with X-bar's (90 s, the first to compile the
# MuJoCo kernels). xdist gives each worker its next unit before the current one ends: the two
# longest started first end up on two workers, not one behind the other.
FIRST_GROUPS = ("quick-RS-two-arm-handover", "quick-RS-two-arm-lift", "quick-X-kitchen")


def _group(item) -> str | None:
    names = sorted(str(mark.args[0]) for mark in item.iter_markers("xdist_group") if mark.args)
    return "_".join(names) or None


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(items) -> None:
    """The order ``make test`` hands tests to its two xdist workers (``--dist loadgroup
    --no-loadscope-reorder`` keeps it): the units of :data:`FIRST_GROUPS` first (in .venv one
    worker compiles the MuJoCo kernels while the other starts on the rest), then the test
    modules that hold tests marked ``slow`` (each module whole and in its order, so its module
    fixtures are made once), the rest after: the workers start the long ones together and
    finish on short ones, instead of one worker running a long test alone at the end. Not
    those of a real-time loop over UDP (marked ``network``): they keep their place, after the
    numba kernels their loops run have been compiled (and cached) by the tests before them.

    The cases of one parametrized slow test go to one worker: they run the same kernels, which
    two workers starting them at once would both compile cold (the Williams reduction's takes
    26 s CPU)."""
    def slow(item) -> bool:
        return (item.get_closest_marker("slow") is not None
                and item.get_closest_marker("network") is None)

    for item in items:
        if slow(item) and getattr(item, "callspec", None) is not None and _group(item) is None:
            item.add_marker(pytest.mark.xdist_group(f"cases-{item.nodeid.split('[')[0]}"))
    first = {item.module.__name__ for item in items if slow(item) and item.module is not None}

    def rank(item) -> int:
        group = _group(item)
        if group in FIRST_GROUPS:
            return FIRST_GROUPS.index(group)
        if item.module is not None and item.module.__name__ in first:
            return len(FIRST_GROUPS)
        return len(FIRST_GROUPS) + 1

    items.sort(key=rank)
