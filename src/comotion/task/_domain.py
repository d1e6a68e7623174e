"""The task domain: its PDDL signature (read with unified-planning), problems and effects.

Every type's root is a binding kind (``item`` and ``location`` are grounded in the world, any
other root names constants the task declares, see :data:`GROUNDED_BINDINGS`; the executive
checks that each root is one it can bind); effects and preconditions must be plain STRIPS
(atoms, negated atoms), so the executive can follow the state of the world through the executed
steps and check each step before commanding it.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from .._errors import InvalidInputError
from ..spatial import PlanStep, solve

__all__ = ["DomainAction", "Fact", "TaskDomain", "check_pddl_name"]

Fact = tuple[str, ...]
"""A ground atom, predicate first: ``("at", "milk", "fridge")``."""

_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


def check_pddl_name(what: str, name: Any) -> str:
    """``name`` in lower case if it is a PDDL name (letters, digits, -, _), else raise."""
    if not isinstance(name, str) or not _NAME.match(name.strip().lower()):
        raise InvalidInputError(f"{what} must be a PDDL name (letters, digits, -, _), got {name!r}")
    return name.strip().lower()


@dataclass(frozen=True)
class DomainAction:
    """A STRIPS action: parameters (name, binding kind), preconditions, add and delete effects.

    Atom arguments are parameter names (``"?x"``) or domain constants; ``requires`` must hold
    and ``forbids`` must not hold before the action.
    """

    name: str
    parameters: tuple[tuple[str, str], ...]
    requires: tuple[Fact, ...]
    forbids: tuple[Fact, ...]
    add: tuple[Fact, ...]
    delete: tuple[Fact, ...]

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(kind for _, kind in self.parameters)


@dataclass(frozen=True, eq=False)
class TaskDomain:
    """A parsed planning domain.

    Attributes
    ----------
    pddl : str
        The domain text, as given to the planner.
    name : str
        The domain name.
    predicates : mapping
        Predicate -> binding kind (root type) of each argument.
    kinds : tuple of str
        The binding kinds (root types) of the domain, sorted.
    actions : mapping
        Action name -> :class:`DomainAction`.
    constants : mapping
        Domain constant -> binding kind.
    model : unified_planning.model.Problem
        The domain as read by unified-planning (no objects, facts or goals); problems are
        built from copies of it, so the PDDL text is parsed once.
    """

    pddl: str
    name: str
    predicates: Mapping[str, tuple[str, ...]]
    actions: Mapping[str, DomainAction]
    constants: Mapping[str, str]
    model: Any

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(sorted({_kind(t) for t in self.model.user_types}))

    @classmethod
    def parse(cls, pddl: str) -> TaskDomain:
        """Read ``pddl`` with unified-planning and check that the executive can follow it."""
        if not isinstance(pddl, str) or not pddl.strip():
            raise InvalidInputError(f"domain must be PDDL text, got {pddl!r}")
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import get_environment

        get_environment().credits_stream = None
        try:
            problem = PDDLReader().parse_problem_string(pddl)
        except Exception as error:  # the reader raises several unrelated types
            raise InvalidInputError(
                f"domain is not valid PDDL: {' '.join(str(error).split())}") from None
        predicates = {f.name: tuple(_kind(p.type) for p in f.signature) for f in problem.fluents}
        actions = {a.name: _action(a) for a in problem.actions}
        constants = {o.name: _kind(o.type) for o in problem.all_objects}
        return cls(pddl, problem.name, MappingProxyType(predicates), MappingProxyType(actions),
                   MappingProxyType(constants), problem)

    def problem(self, objects: Mapping[str, Iterable[str]], init: Iterable[Fact],
                goal: Iterable[Fact]) -> str:
        """PDDL problem text: ``objects`` (binding kind -> names) besides the domain constants."""
        fresh = {kind: sorted(set(names) - set(self.constants)) for kind, names in objects.items()}
        declared = " ".join(f"{' '.join(names)} - {kind}"
                            for kind, names in sorted(fresh.items()) if names)
        return (
            f"(define (problem episode) (:domain {self.name})\n"
            f"  (:objects {declared})\n"
            f"  (:init {' '.join(_atom(f) for f in sorted(init))})\n"
            f"  (:goal (and {' '.join(_atom(f) for f in goal)})))\n")

    def solve(self, objects: Mapping[str, Iterable[str]], init: Iterable[Fact],
              goal: Iterable[Fact]) -> list[PlanStep]:
        """Plan for the problem :meth:`problem` writes, built in code (no PDDL parsing).

        Raises ``ConvergenceError`` when the planner finds no plan.
        """
        from unified_planning.model import Object

        problem = self.model.clone()
        problem.name = "episode"
        types = {t.name: t for t in problem.user_types}
        for kind, names in sorted(objects.items()):
            for name in sorted(set(names) - set(self.constants)):
                problem.add_object(Object(name, types[kind]))
        fluents = {f.name: f for f in problem.fluents}

        def atom(fact: Fact) -> Any:
            return fluents[fact[0]](*(problem.object(arg) for arg in fact[1:]))

        for fact in sorted(init):
            problem.set_initial_value(atom(fact), True)
        for fact in goal:
            problem.add_goal(atom(fact))
        return solve(problem)

    def applicable(self, step: PlanStep, facts: frozenset[Fact]) -> bool:
        """True when the preconditions of ``step`` hold in ``facts``."""
        ground = self._grounder(step)
        action = self.actions[step.action]
        return (all(ground(f) in facts for f in action.requires)
                and not any(ground(f) in facts for f in action.forbids))

    def apply(self, step: PlanStep, facts: frozenset[Fact]) -> frozenset[Fact]:
        """The facts after the effects of ``step`` (deletes first, then adds)."""
        ground = self._grounder(step)
        action = self.actions[step.action]
        kept = facts - {ground(f) for f in action.delete}
        return kept | {ground(f) for f in action.add}

    def _grounder(self, step: PlanStep) -> Callable[[Fact], Fact]:
        action = self.actions[step.action]
        binding = {name: value for (name, _), value in
                   zip(action.parameters, step.parameters, strict=True)}
        return lambda fact: (fact[0], *(binding.get(arg, arg) for arg in fact[1:]))


def _atom(fact: Fact) -> str:
    return f"({' '.join(fact)})"


def _kind(user_type: Any) -> str:
    """The binding kind of ``user_type``: the root of its type hierarchy."""
    root = user_type
    while root.father is not None:
        root = root.father
    return str(root.name)


def _atom_of(fluent: Any) -> Fact:
    args = tuple(f"?{a.parameter().name}" if a.is_parameter_exp() else a.object().name
                 for a in fluent.args)
    return (fluent.fluent().name, *args)


def _literals(action: Any) -> tuple[list[Fact], list[Fact]]:
    requires, forbids = [], []
    stack = list(action.preconditions)
    while stack:
        node = stack.pop()
        if node.is_and():
            stack.extend(node.args)
        elif node.is_fluent_exp():
            requires.append(_atom_of(node))
        elif node.is_not() and node.arg(0).is_fluent_exp():
            forbids.append(_atom_of(node.arg(0)))
        else:
            raise InvalidInputError(
                f"domain action {action.name!r} has a non-STRIPS precondition {node};"
                " the executive monitors conjunctions of atoms and negated atoms only")
    return requires, forbids


def _action(action: Any) -> DomainAction:
    parameters = tuple((f"?{p.name}", _kind(p.type)) for p in action.parameters)
    add, delete = [], []
    for effect in action.effects:
        if effect.is_conditional() or effect.is_forall() or not effect.value.is_bool_constant():
            raise InvalidInputError(
                f"domain action {action.name!r} has a non-STRIPS effect {effect};"
                " the executive follows plain add/delete effects only")
        (add if effect.value.is_true() else delete).append(_atom_of(effect.fluent))
    requires, forbids = _literals(action)
    return DomainAction(action.name, parameters, tuple(requires), tuple(forbids), tuple(add),
                        tuple(delete))
