"""What a skill is commanded with and what it reports back: grounded parameters and outcomes."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..spatial import PlanStep
from ..validation import check_array

__all__ = ["STANDARD_FAILURES", "GroundedConstant", "Sighting", "SkillCall", "StepOutcome",
           "check_kind"]

STANDARD_FAILURES = ("ungrounded", "ambiguous", "no_plan", "skill_failed")
"""Failure kinds every task has: a goal or step constant without grounding, a goal location
common sense cannot tell from another, no plan exists, a skill failed (for no more specific
reason). A task declares its own further kinds (``grasp_missed``, ``force_limit`` ...) and the
:class:`~comotion.task.Executive` accepts from a skill only ``skill_failed`` and those."""

_KIND = re.compile(r"^[a-z][a-z0-9_]*$")


def check_kind(what: str, kind: object) -> str:
    """``kind`` if it is a kind name (lower case letters, digits and ``_``), else raise."""
    if not isinstance(kind, str) or not _KIND.match(kind):
        raise InvalidInputError(
            f"{what} must be a name of lower case letters, digits and _, got {kind!r}")
    return kind


def _label(value: object, what: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise InvalidInputError(f"{what} must be a non-empty string, got {value!r}")
    return value.strip().lower()


@dataclass(frozen=True, eq=False)
class Sighting:
    """An object seen resting at a position.

    Parameters
    ----------
    label : str
        Object label (lower case), e.g. ``"milk"``.
    mean : array-like, shape (3,)
        Observed position, m (world frame).
    covariance : array-like, shape (3, 3)
        Localisation covariance, m^2 (symmetric positive definite).
    """

    label: str
    mean: NDArray[np.float64]
    covariance: NDArray[np.float64]

    def __init__(self, label: str, mean: ArrayLike, covariance: ArrayLike) -> None:
        name = _label(label, "label")
        mu = check_array("mean", mean, shape=(3,))
        cov = check_array("covariance", covariance, shape=(3, 3))
        if not np.allclose(cov, cov.T) or np.any(np.linalg.eigvalsh(cov) <= 0.0):
            raise InvalidInputError("covariance must be symmetric positive definite (m^2)")
        for array in (mu, cov):
            array.setflags(write=False)
        object.__setattr__(self, "label", name)
        object.__setattr__(self, "mean", mu)
        object.__setattr__(self, "covariance", cov)


@dataclass(frozen=True, eq=False)
class StepOutcome:
    """What a skill reports after executing one plan step.

    Parameters
    ----------
    failure : str or None
        ``None`` on success, else a failure kind: ``"skill_failed"`` or one the task declared
        (:data:`STANDARD_FAILURES`; the executive checks it).
    sightings : tuple of Sighting
        Objects seen during the step; the executive updates its memories from them.
    message : str
        Free text for the episode log.
    """

    failure: str | None = None
    sightings: tuple[Sighting, ...] = field(default=())
    message: str = ""

    def __post_init__(self) -> None:
        if self.failure is not None:
            check_kind("failure", self.failure)
        sightings = tuple(self.sightings)
        for sighting in sightings:
            if not isinstance(sighting, Sighting):
                raise InvalidInputError(
                    f"sightings must hold Sighting objects, got {type(sighting).__name__}")
        object.__setattr__(self, "sightings", sightings)
        if not isinstance(self.message, str):
            raise InvalidInputError(f"message must be a string, got {self.message!r}")

    @property
    def success(self) -> bool:
        return self.failure is None


@dataclass(frozen=True, eq=False)
class GroundedConstant:
    """A planning constant with what grounds it in the world.

    Attributes
    ----------
    name : str
        The PDDL constant, e.g. ``"fridge"``.
    kind : str
        Its binding kind: ``"item"``, ``"location"`` or a kind of named constants the task
        declared (the kitchen's ``"hand"`` and ``"person"``).
    position : ndarray of shape (3,) or None
        m: the last sighting of an item, or a target drawn from a location's grounded cluster.
    cluster : int or None
        Index of the grounded cluster of a location.
    """

    name: str
    kind: str
    position: NDArray[np.float64] | None = None
    cluster: int | None = None


@dataclass(frozen=True, eq=False)
class SkillCall:
    """One plan step with every parameter grounded, as handed to a skill."""

    step: PlanStep
    parameters: tuple[GroundedConstant, ...]

    def parameter(self, kind: str, index: int = 0) -> GroundedConstant:
        """The ``index``-th parameter of binding kind ``kind`` (e.g. the location)."""
        matching = [p for p in self.parameters if p.kind == kind]
        if not 0 <= index < len(matching):
            raise InvalidInputError(
                f"step {self.step.action!r} has {len(matching)} {kind!r} parameter(s),"
                f" asked for number {index}")
        return matching[index]
