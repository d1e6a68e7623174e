"""The declared table from plan actions to skills and the grounding of their parameters."""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

from .._errors import InvalidInputError, UnknownNameError
from ._outcomes import SkillCall, StepOutcome

__all__ = ["GROUNDED_BINDINGS", "ActionSpec", "ActionTable", "Skill"]

GROUNDED_BINDINGS = ("item", "location")
"""The binding kinds the executive grounds in the world: an ``item`` by its last sighting
(position), a ``location`` by its grounded cluster (a target position drawn from it). Every
other kind (the kitchen's ``hand`` and ``person``) is bound by name to a constant the task
declares (``Executive(..., constants={"hand": ("arms",)})``)."""

Skill = Callable[[SkillCall], StepOutcome]
_PDDL_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


def _kind_name(kind: object) -> str:
    if not isinstance(kind, str) or not _PDDL_NAME.match(kind):
        raise InvalidInputError(
            f"parameters entries must be binding kinds (PDDL type names), got {kind!r}")
    return kind


def _action_name(name: object) -> str:
    if not isinstance(name, str) or not name.strip():
        raise InvalidInputError(f"action name must be a non-empty string, got {name!r}")
    return name.strip().lower()


@dataclass(frozen=True)
class ActionSpec:
    """A skill and the binding kind of each of its PDDL parameters, in order.

    Parameters
    ----------
    skill : callable
        ``skill(call: SkillCall) -> StepOutcome``.
    parameters : tuple of str
        The binding kind (a PDDL type name: :data:`GROUNDED_BINDINGS` or a declared kind of
        named constants) of each parameter of the PDDL action.
    """

    skill: Skill
    parameters: tuple[str, ...]

    def __post_init__(self) -> None:
        if not callable(self.skill):
            raise InvalidInputError(f"skill must be callable, got {type(self.skill).__name__}")
        if isinstance(self.parameters, str) or not isinstance(self.parameters, Sequence):
            raise InvalidInputError(
                f"parameters must be a sequence of binding kinds, got {self.parameters!r}")
        kinds = tuple(_kind_name(kind) for kind in self.parameters)
        object.__setattr__(self, "parameters", kinds)


@dataclass(frozen=True)
class ActionTable:
    """Plan action name -> :class:`ActionSpec`; extend it with :meth:`with_action`.

    Parameters
    ----------
    entries : mapping of str to ActionSpec
    """

    entries: Mapping[str, ActionSpec]

    def __post_init__(self) -> None:
        if not isinstance(self.entries, Mapping):
            raise InvalidInputError(f"entries must be a mapping, got {type(self.entries).__name__}")
        clean = {}
        for name, spec in self.entries.items():
            if not isinstance(spec, ActionSpec):
                raise InvalidInputError(
                    f"entries[{name!r}] must be an ActionSpec, got {type(spec).__name__}")
            clean[_action_name(name)] = spec
        object.__setattr__(self, "entries", MappingProxyType(clean))

    def with_action(self, name: str, skill: Skill, parameters: Sequence[str]) -> ActionTable:
        """A new table that also maps ``name`` to ``skill`` (replacing an entry of that name)."""
        spec = ActionSpec(skill, tuple(parameters))
        return ActionTable({**self.entries, _action_name(name): spec})

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(sorted(self.entries))

    def spec(self, name: str) -> ActionSpec:
        """The entry of action ``name``."""
        key = _action_name(name)
        if key not in self.entries:
            raise UnknownNameError(
                f"action {name!r} has no skill in the table; known: {list(self.names)}")
        return self.entries[key]
