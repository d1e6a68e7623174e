"""The environment the recorded quick values depend on: library versions and the processor."""

from __future__ import annotations

from pathlib import Path

from comotion import versions
from comotion.sim.robosuite import robosuite_available

DATA = Path(__file__).parent / "data"


def recorded_here(experiment_id: str) -> bool:
    """Whether this environment records ``experiment_id``'s quick values: robosuite's
    experiments (``RS-``) are recorded where robosuite is installed (``.venv-robosuite``, its
    own lock, ``make test`` runs the comparison there too), every other one where it is not."""
    return experiment_id.startswith("RS-") == robosuite_available()


def data_file() -> Path:
    """The file of this environment's recorded quick values (see :func:`recorded_here`)."""
    name = "measured_quick_robosuite.json" if robosuite_available() else "measured_quick.json"
    return DATA / name


def processor() -> str:
    """The processor Numba compiles for (LLVM's host CPU name, e.g. ``znver3``)."""
    import llvmlite.binding

    return str(llvmlite.binding.get_host_cpu_name())


def environment() -> dict[str, str]:
    """Python's version, those of :data:`comotion.RESULT_DEPENDENCIES` and the processor."""
    found = {name: value for name, value in versions().items() if name != "comotion"}
    found["processor"] = processor()
    return found


def environment_differences(recorded: dict[str, str]) -> str:
    """How this environment differs from ``recorded`` ("" where it does not), e.g.
    ``mujoco 3.3.7 (recorded 4.2.0)``."""
    here = environment()
    return ", ".join(f"{name} {here.get(name, 'unknown')} (recorded {value})"
                     for name, value in sorted(recorded.items()) if here.get(name) != value)
