"""The environment the recorded quick values depend on: library versions and the processor."""

from __future__ import annotations

from comotion import versions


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
