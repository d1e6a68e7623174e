"""comotion — tightly coupled tasks for two agents.

Subpackages: :mod:`comotion.dmp` (movement primitives), :mod:`comotion.coupling`,
:mod:`comotion.interaction`, :mod:`comotion.analysis`, :mod:`comotion.spatial`,
:mod:`comotion.gaze`, :mod:`comotion.sim`, :mod:`comotion.robot`, :mod:`comotion.experiments`.
"""

from ._errors import (
    ComotionError,
    ConvergenceError,
    FileFormatError,
    InvalidInputError,
    SafetyError,
    UnknownNameError,
    UnstableConfigurationWarning,
)

__version__ = "0.1.0"

from ._versions import RESULT_DEPENDENCIES, versions, versions_line

__all__ = [
    "RESULT_DEPENDENCIES",
    "ComotionError",
    "ConvergenceError",
    "FileFormatError",
    "InvalidInputError",
    "SafetyError",
    "UnknownNameError",
    "UnstableConfigurationWarning",
    "__version__",
    "versions",
    "versions_line",
]
