"""The versions of comotion, Python and the libraries whose releases change its numbers."""

from __future__ import annotations

import platform
from importlib import metadata

__all__ = ["RESULT_DEPENDENCIES", "versions", "versions_line"]

#: The distributions whose releases can move a measured value (physics, linear algebra, JIT).
RESULT_DEPENDENCIES: tuple[str, ...] = ("mujoco", "numpy", "numba", "scipy")


def versions() -> dict[str, str]:
    """comotion's version, Python's and those of :data:`RESULT_DEPENDENCIES`.

    Read from the installed distributions' metadata, so nothing is imported; a distribution
    that is not installed is reported as ``"not installed"``.

    Returns
    -------
    dict of str to str
        ``{"comotion": …, "python": …, "mujoco": …, "numpy": …, "numba": …, "scipy": …}``.
    """
    from . import __version__

    found = {"comotion": __version__, "python": platform.python_version()}
    for name in RESULT_DEPENDENCIES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found


def versions_line(found: dict[str, str] | None = None) -> str:
    """``versions()`` as one line for bug reports: ``comotion 0.1.0 (python 3.11.7, mujoco …)``."""
    found = versions() if found is None else found
    rest = ", ".join(f"{name} {version}" for name, version in found.items() if name != "comotion")
    return f"comotion {found.get('comotion', 'unknown')} ({rest})"
