"""What a task is (:class:`Task`) and where tasks come from (the ``comotion.tasks`` entry points).

A task is a package: its world, domain, ontology, skills and episodes. It registers one
:class:`Task` object under the entry-point group :data:`ENTRY_POINT_GROUP` of its distribution,

    [project.entry-points."comotion.tasks"]
    kitchen = "comotion.tasks.kitchen:TASK"

and ``comotion task list`` / ``comotion task run NAME`` find it once it is installed, whichever
package it comes from. Nothing here imports a task: :func:`load_task` loads the entry point.
"""

from __future__ import annotations

import math
import re
from abc import ABC, abstractmethod
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from types import MappingProxyType
from typing import Any

from .._errors import ComotionError, InvalidInputError, UnknownNameError
from ..spatial import Ontology
from ._domain import Fact, TaskDomain
from ._executive import EpisodeResult
from ._goals import parse_goal
from ._outcomes import STANDARD_FAILURES, check_kind

__all__ = ["ENTRY_POINT_GROUP", "Task", "TaskEpisode", "available_tasks", "episode_failure",
           "load_task"]

ENTRY_POINT_GROUP = "comotion.tasks"
"""The entry-point group under which installed packages register their tasks."""

_TRUE = {"true", "1", "yes", "on"}
_FALSE = {"false", "0", "no", "off"}
_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


@dataclass(frozen=True, eq=False)
class TaskEpisode:
    """What one episode of a task measured, in the terms every task shares.

    Attributes
    ----------
    result : EpisodeResult
        The executive's account (status, plan, re-plans, steps, log).
    success : bool
        The task's verdict on the true world (not only the executive's belief).
    failure : str or None
        None on success, else the failure kind: one of :data:`STANDARD_FAILURES` or a kind
        the task declares in :attr:`Task.failures`.
    summary : str
        One line on what the episode measured (printed by ``comotion task run``).
    values : mapping
        The task's own measured values (JSON types or numpy arrays), written per episode.
    record : object
        The task's own account of the episode (not written), for :meth:`Task.media`.
    """

    result: EpisodeResult
    success: bool
    failure: str | None
    summary: str = ""
    values: Mapping[str, Any] = field(default_factory=dict)
    record: Any = None


class Task(ABC):
    """A task the executive runs: what it must provide to be listed and run.

    Subclasses set the class attributes and implement :meth:`domain`, :meth:`ontology` and
    :meth:`episodes`; :meth:`check` validates them (``comotion task`` calls it on load).

    Attributes
    ----------
    name : str
        The task's name (lower case, a PDDL-like name), the key of its entry point.
    description : str
        One line for ``comotion task list``.
    objects, locations : tuple of str
        The task's object labels and location symbols.
    failures : tuple of str
        Failure kinds its skills and episodes report besides :data:`STANDARD_FAILURES`.
    default_goal : str
        The goal of :meth:`episodes` when none is given.
    options : mapping
        Option name -> default value (str, int, float or bool) of the task's own settings
        (``comotion task run --set NAME=VALUE``).
    """

    name: str = ""
    description: str = ""
    objects: tuple[str, ...] = ()
    locations: tuple[str, ...] = ()
    failures: tuple[str, ...] = ()
    default_goal: str = ""
    options: Mapping[str, Any] = MappingProxyType({})

    @abstractmethod
    def domain(self) -> TaskDomain:
        """The task's planning domain."""

    @abstractmethod
    def ontology(self) -> Ontology:
        """The ontology the task's labels and goal phrases are looked up in."""

    def initial_facts(self) -> tuple[Fact, ...]:
        """Atoms true when every episode starts (the executive is given them)."""
        return ()

    def parse_goal(self, goal: str | None) -> tuple[Fact, ...]:
        """The goal atoms of ``goal`` (None: :attr:`default_goal`) over the task's objects,
        each predicate one of the domain's."""
        text = self.default_goal if goal is None else goal
        facts = parse_goal(text, ontology=self.ontology(), objects=self.objects)
        predicates = self.domain().predicates
        for fact in facts:
            if fact[0] not in predicates:
                raise UnknownNameError(
                    f"goal predicate {fact[0]!r} is not in task {self.name!r}'s domain;"
                    f" its predicates: {sorted(predicates)}")
        return facts

    def configure(self, options: Mapping[str, str]) -> dict[str, Any]:
        """The task's options with ``options`` (name -> text) parsed by their defaults' types."""
        values = dict(self.options)
        for key, text in options.items():
            if key not in values:
                known = ", ".join(sorted(values)) or "none"
                raise UnknownNameError(
                    f"task {self.name!r} has no option {key!r}; its options: {known}")
            values[key] = _parse_option(key, text, values[key])
        return values

    @abstractmethod
    def episodes(self, n: int, seed: int, *, goal: str | None = None,
                 options: Mapping[str, Any] | None = None) -> Iterator[TaskEpisode]:
        """``n`` seeded episodes towards ``goal`` (None: the default goal), one at a time."""

    def media(self, episodes: Sequence[TaskEpisode], seed: int, *,
              options: Mapping[str, Any] | None = None) -> dict[str, bytes]:
        """Key frames and videos of the first and last of ``episodes`` (run with ``seed`` and
        ``options``): file name -> bytes (PNG, WebM ...); none by default."""
        return {}

    def check(self) -> Task:
        """``self`` if its declarations are well formed, else raise naming the first fault."""
        if not isinstance(self.name, str) or not _NAME.match(self.name):
            raise InvalidInputError(f"task name must be a lower-case name, got {self.name!r}")
        if (not isinstance(self.description, str) or not self.description.strip()
                or "\n" in self.description.strip()):
            raise InvalidInputError(
                f"task {self.name!r} must have a one-line description, got {self.description!r}")
        for kind in self.failures:
            check_kind(f"task {self.name!r} failures entries", kind)
        if not isinstance(self.default_goal, str) or not self.default_goal.strip():
            raise InvalidInputError(f"task {self.name!r} must have a default goal")
        if not isinstance(self.domain(), TaskDomain):
            raise InvalidInputError(f"task {self.name!r}: domain() must return a TaskDomain")
        if not isinstance(self.ontology(), Ontology):
            raise InvalidInputError(f"task {self.name!r}: ontology() must return an Ontology")
        return self

    @property
    def failure_kinds(self) -> tuple[str, ...]:
        """Every failure kind an episode of the task may end with."""
        return tuple(dict.fromkeys((*STANDARD_FAILURES, *self.failures)))


def episode_failure(result: EpisodeResult) -> str | None:
    """The failure kind of a finished episode: None on ``success``; the status when the
    executive refused or found no plan; for ``gave_up``, the kind of the last failed step."""
    if result.status == "success":
        return None
    if result.status in STANDARD_FAILURES:
        return result.status
    failed = [record.outcome.failure for record in result.steps if not record.outcome.success]
    return failed[-1] if failed else "skill_failed"


def available_tasks() -> dict[str, metadata.EntryPoint]:
    """The installed tasks' entry points by name, sorted (nothing is loaded)."""
    points = metadata.entry_points(group=ENTRY_POINT_GROUP)
    return {point.name: point for point in sorted(points, key=lambda p: p.name)}


def load_task(name: str) -> Task:
    """The installed task ``name``, loaded from its entry point and checked."""
    points = available_tasks()
    key = name.strip().lower() if isinstance(name, str) else name
    if key not in points:
        raise UnknownNameError(f"task must be one of {', '.join(points)}, got {name!r}")
    values = sorted({p.value for p in metadata.entry_points(group=ENTRY_POINT_GROUP)
                     if p.name == key})
    if len(values) > 1:
        raise InvalidInputError(f"task {key!r} is registered by several packages "
                                f"({', '.join(values)}); uninstall all but one")
    point = points[key]
    try:
        loaded = point.load()
        task = loaded() if isinstance(loaded, type) and issubclass(loaded, Task) else loaded
    except Exception as error:  # an installed package's import may fail in any way
        raise InvalidInputError(
            f"task {key!r} ({point.value}) cannot be loaded:"
            f" {type(error).__name__}: {error}") from None
    if not isinstance(task, Task):
        raise InvalidInputError(
            f"task {key!r} ({point.value}) must be a comotion.task.Task,"
            f" got {type(task).__name__}")
    if task.name != key:
        raise InvalidInputError(
            f"task {key!r} ({point.value}) calls itself {task.name!r}; the entry point's"
            " name and the task's must be the same")
    try:
        return task.check()
    except ComotionError:
        raise
    except Exception as error:  # a task package's own declarations may fail in any way
        raise InvalidInputError(f"task {key!r} ({point.value}) is malformed: "
                                f"{type(error).__name__}: {error}") from None


def _parse_option(key: str, text: str, default: Any) -> Any:
    word = str(text).strip()
    try:
        if isinstance(default, bool):
            if word.lower() not in _TRUE | _FALSE:
                raise ValueError
            return word.lower() in _TRUE
        if isinstance(default, int):
            return int(word)
        if isinstance(default, float):
            number = float(word)
            if not math.isfinite(number):
                raise InvalidInputError(f"option {key} must be a finite number, got {text!r}")
            return number
    except ValueError:
        raise InvalidInputError(
            f"option {key} must be a {type(default).__name__}, got {text!r}") from None
    return word
