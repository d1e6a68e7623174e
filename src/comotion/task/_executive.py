"""The central executive: ground, plan, run each step as a skill, monitor, update, re-plan.

Bottom-up it turns what is known into a PDDL world state: location symbols are grounded in the
support locations of the object-location memory with common sense (S4), and every seen object
is placed (the task's placement predicate, by default ``at``) at the grounded location its last
sighting falls in; the task's declared initial facts hold besides. Top-down it turns each plan step
into a :class:`SkillCall` whose parameters are grounded (an item by its last sighting, a
location by its cluster and a target drawn from it) and commands the skill of the
:class:`ActionTable`. A step is never commanded with an ungrounded constant: the episode ends
with status ``"ungrounded"`` instead, or ``"ambiguous"`` when a goal location is one whose cluster
common sense cannot tell from another's (a tie of the grounding's assignment). A sighting is
placed at a grounded location with its localisation covariance (see
:meth:`comotion.spatial.Grounding.locate`). Each outcome is monitored; sightings update the working
memory (the last sighting of each object) and the world state, and a failed step, a step whose
preconditions no longer hold in what was seen, or a goal not reached makes it re-plan, at most
``max_replans`` times.

The grounding is computed once per episode. The object-location memory (long-term) receives
the sightings of the objects of successful ``pickup``/``putdown`` steps, as observations of
those support actions, and so shapes the grounding of later episodes; other sightings are not
support experience and update the working memory only.

Nothing of a domain is built in: the task declares its domain, the constants of its binding
kinds other than ``item`` and ``location`` (the kitchen's hands and person), the facts true when
an episode starts, and the failure kinds its skills report besides ``skill_failed``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .._errors import ComotionError, ConvergenceError, InvalidInputError, UnknownNameError
from ..spatial import (
    METHODS,
    SUPPORT_ACTIONS,
    CommonSense,
    Grounding,
    ObjectLocationMemory,
    PlanStep,
    SupportSurfaces,
    ground,
)
from ..validation import check_choice, check_int, check_number
from ._actions import GROUNDED_BINDINGS, ActionTable
from ._domain import Fact, TaskDomain, check_pddl_name
from ._goals import parse_goal
from ._outcomes import (
    STANDARD_FAILURES,
    GroundedConstant,
    Sighting,
    SkillCall,
    StepOutcome,
    check_kind,
)

__all__ = ["DEFAULT_MAX_REPLANS", "STATUSES", "EpisodeResult", "Executive", "StepRecord"]

DEFAULT_MAX_REPLANS = 3
"""Re-plans after the first plan before an episode gives up."""

STATUSES = ("success", "no_plan", "gave_up", "ungrounded", "ambiguous")
"""How an episode ends: goal reached; the planner proved no plan exists; the re-plan budget
ran out; a goal or step constant has no grounding (nothing was commanded with it); a goal
location's cluster is not determined by common sense (a tie; nothing was commanded)."""


@dataclass(frozen=True, eq=False)
class StepRecord:
    """One commanded step and what its skill reported."""

    call: SkillCall
    outcome: StepOutcome


@dataclass(frozen=True, eq=False)
class EpisodeResult:
    """How an episode ended.

    Attributes
    ----------
    status : str
        One of :data:`STATUSES`.
    goal : tuple of Fact
        The goal atoms.
    plan : tuple of PlanStep
        The last plan (empty when none was found).
    replans : int
        Plans made after the first one.
    steps : tuple of StepRecord
        Every commanded step in order.
    seen : tuple of Sighting
        The working memory at the end: the last sighting of every object (sorted by label),
        to start the next episode from.
    log : tuple of str
        What happened, one line per event; the last line says why the episode ended.
    """

    status: str
    goal: tuple[Fact, ...]
    plan: tuple[PlanStep, ...]
    replans: int
    steps: tuple[StepRecord, ...]
    seen: tuple[Sighting, ...]
    log: tuple[str, ...]


class _RefusalError(Exception):
    """A constant without grounding: end the episode with status ``ungrounded``."""


def _describe(step: PlanStep) -> str:
    return " ".join((step.action, *step.parameters))


class Executive:
    """Runs goals with the skills of an action table, grounded in an object-location memory.

    Parameters
    ----------
    actions : ActionTable
        A skill for every action of the domain.
    memory : ObjectLocationMemory
        Long-term memory; its ``pickup``/``putdown`` observations ground the location symbols.
        The executive adds the sightings of its successful pickups and putdowns to it.
    common_sense : CommonSense
        P_L(location | object) for the grounding.
    symbols : sequence of str
        Location symbols to ground, e.g. ``("fridge", "table")``.
    domain : str or TaskDomain
        The task's PDDL domain (text or parsed).
    constants : mapping of str to sequence of str
        Binding kind -> the constants of that kind in every problem, for each kind of the
        domain other than ``item`` and ``location`` (``{"hand": ("arms",), "person":
        ("partner",)}``); bound by name.
    initial_facts : sequence of sequence of str
        Atoms true when every episode starts (``[("free", "arms")]``), checked against the
        domain's predicates.
    failures : sequence of str
        Failure kinds the task's skills report besides ``"skill_failed"``
        (:data:`STANDARD_FAILURES`); a skill reporting another kind raises.
    placement : str or None
        Predicate ``(placement ?x - item ?y - location)`` that says where a seen object is
        (default ``"at"``); None: sightings place nothing in the world state.
    max_replans : int
        Re-plans allowed per episode (>= 0), default :data:`DEFAULT_MAX_REPLANS`.
    method : str
        Mixture reduction of the grounding (see :func:`comotion.spatial.reduce`).
    max_deviation : float
        Cluster deviation of the grounding, m (> 0).
    explored : str
        Ontology class (or label) whose pickup/putdown observations ground the symbols.
    surfaces : SupportSurfaces or None
        Which observations may share a support surface in the grounding's reduction (see
        :func:`comotion.spatial.reduce`); None: any may.
    """

    def __init__(
        self,
        actions: ActionTable,
        memory: ObjectLocationMemory,
        common_sense: CommonSense,
        symbols: Sequence[str],
        *,
        domain: str | TaskDomain,
        constants: Mapping[str, Sequence[str]] | None = None,
        initial_facts: Sequence[Sequence[str]] = (),
        failures: Sequence[str] = (),
        placement: str | None = "at",
        max_replans: int = DEFAULT_MAX_REPLANS,
        method: str = "runnalls",
        max_deviation: float = 0.4,
        explored: str = "object",
        surfaces: SupportSurfaces | None = None,
    ) -> None:
        for name, value, kind in (("actions", actions, ActionTable),
                                  ("memory", memory, ObjectLocationMemory),
                                  ("common_sense", common_sense, CommonSense)):
            if not isinstance(value, kind):
                raise InvalidInputError(
                    f"{name} must be a {kind.__name__}, got {type(value).__name__}")
        self.domain = domain if isinstance(domain, TaskDomain) else TaskDomain.parse(domain)
        if isinstance(symbols, str):
            raise InvalidInputError(f"symbols must be a sequence of names, got {symbols!r}")
        self.symbols = tuple(common_sense.location_name(check_pddl_name("symbols entries", s))
                             for s in symbols)
        if not self.symbols:
            raise InvalidInputError("symbols must name at least one location")
        self.constants = _constants(constants)
        self.failures = _failures(failures)
        self.placement = None if placement is None else check_pddl_name("placement", placement)
        self.max_replans = check_int("max_replans", max_replans, minimum=0)
        self.max_deviation = check_number("max_deviation", max_deviation, minimum=0.0,
                                          exclusive_minimum=True)
        self.method = check_choice("method", method, METHODS)
        if surfaces is not None and not isinstance(surfaces, SupportSurfaces):
            raise InvalidInputError(
                f"surfaces must be a SupportSurfaces, got {type(surfaces).__name__}")
        self.surfaces = surfaces
        try:
            self.explored = memory.ontology.check_known(explored)
        except ComotionError:
            raise UnknownNameError(f"explored must be a class or label of the memory's ontology,"
                                   f" got {explored!r}") from None
        self.actions = actions
        self.memory = memory
        self.common_sense = common_sense
        self._check_domain()
        self.initial_facts = tuple(self._initial_fact(f) for f in initial_facts)
        self._check_table()

    @property
    def hands(self) -> tuple[str, ...]:
        """The declared constants of kind ``hand`` (none when the task has no hands)."""
        return self.constants.get("hand", ())

    @property
    def persons(self) -> tuple[str, ...]:
        """The declared constants of kind ``person``."""
        return self.constants.get("person", ())

    def _check_domain(self) -> None:
        domain = self.domain
        bound = {*GROUNDED_BINDINGS, *self.constants, *domain.constants.values()}
        for kind in domain.kinds:
            if kind not in bound:
                raise InvalidInputError(
                    f"domain {domain.name!r} has binding kind {kind!r} but no constants of it:"
                    f" declare them (constants={{{kind!r}: (...)}}) or derive the type from"
                    f" item or location")
        if self.placement is not None and domain.predicates.get(self.placement) != (
                "item", "location"):
            raise InvalidInputError(
                f"domain {domain.name!r} must declare ({self.placement} ?x - item"
                " ?y - location), the placement predicate sightings ground, or the executive"
                " be given placement=None")

    def _initial_fact(self, fact: Sequence[str]) -> Fact:
        if isinstance(fact, str) or not isinstance(fact, Sequence) or not fact:
            raise InvalidInputError(
                f"initial_facts entries must be (predicate, argument, ...), got {fact!r}")
        atom = tuple(check_pddl_name("initial_facts entries", word) for word in fact)
        kinds = self.domain.predicates.get(atom[0])
        if kinds is None:
            raise UnknownNameError(
                f"initial fact ({' '.join(atom)}) names predicate {atom[0]!r}, which domain"
                f" {self.domain.name!r} does not declare; its predicates:"
                f" {sorted(self.domain.predicates)}")
        if len(kinds) != len(atom) - 1:
            raise InvalidInputError(
                f"initial fact ({' '.join(atom)}) must have {len(kinds)} argument(s) {kinds}")
        for kind, arg in zip(kinds, atom[1:], strict=True):
            known = self.known(kind)
            if kind != "item" and arg not in known:
                raise UnknownNameError(
                    f"initial fact ({' '.join(atom)}) names unknown {kind} {arg!r};"
                    f" known: {sorted(known)}")
        return atom

    def known(self, kind: str) -> set[str]:
        """The constants of binding kind ``kind``: declared, domain constants, location symbols."""
        names = set(self.symbols) if kind == "location" else set(self.constants.get(kind, ()))
        return names | {c for c, k in self.domain.constants.items() if k == kind}

    def _check_table(self) -> None:
        domain = self.domain
        for name in self.actions.names:
            if name not in domain.actions:
                raise UnknownNameError(
                    f"action {name!r} in the table is not in domain {domain.name!r};"
                    f" its actions: {sorted(domain.actions)}")
            declared, expected = self.actions.spec(name).parameters, domain.actions[name].kinds
            if declared != expected:
                raise InvalidInputError(
                    f"action {name!r} in the table binds {declared} but the domain's"
                    f" parameters are {expected}")
        for name in domain.actions:
            if name not in self.actions.names:
                raise UnknownNameError(
                    f"domain action {name!r} has no skill in the table;"
                    f" table: {list(self.actions.names)}")

    # ------------------------------------------------------------------------ episode
    def run(self, goal: str | Sequence[str | Sequence[str]], seen: Sequence[Sighting],
            rng: np.random.Generator) -> EpisodeResult:
        """Reach ``goal`` from the scene as ``seen`` now.

        Parameters
        ----------
        goal : str or sequence
            PDDL atoms or a phrase (see :func:`parse_goal`).
        seen : sequence of Sighting
            The objects in view when the episode starts.
        rng : numpy.random.Generator
            Draws the target positions of locations from their clusters.

        Returns
        -------
        EpisodeResult
            A failed step is not an error but a re-plan; bad input raises before anything
            changes, and an exception raised by a skill propagates unchanged.
        """
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(f"rng must be a numpy.random.Generator, got {type(rng)}")
        if isinstance(seen, Sighting) or not all(isinstance(s, Sighting) for s in seen):
            raise InvalidInputError("seen must be a sequence of Sighting objects")
        labels = {check_pddl_name("seen labels", s.label) for s in seen}
        named = {name: kind for kind, names in self.constants.items() for name in names}
        for label in sorted(labels):
            if label in self.symbols or label in named:
                kind = "location" if label in self.symbols else named[label]
                raise InvalidInputError(f"seen label {label!r} is also a {kind} constant")
        facts = parse_goal(goal, ontology=self.memory.ontology, objects=labels)
        facts = tuple(dict.fromkeys(self._canonical(fact) for fact in facts))
        self._check_goal(facts, labels)
        return _Episode(self, facts, rng).run(seen)

    def _canonical(self, fact: Fact) -> Fact:
        """``fact`` with location synonyms (``refrigerator``) replaced by their symbol."""
        kinds = self.domain.predicates.get(fact[0], ())
        if len(kinds) != len(fact) - 1:
            return fact
        return (fact[0], *(self.common_sense.synonyms.get(arg, arg) if kind == "location"
                           else arg for kind, arg in zip(kinds, fact[1:], strict=True)))

    def _check_goal(self, goal: tuple[Fact, ...], seen: set[str]) -> None:
        known = {kind: self.known(kind) for kind in self.domain.kinds}
        known.setdefault("item", set()).update(seen | set(self.memory.labels))
        for fact in goal:
            predicate, args = fact[0], fact[1:]
            kinds = self.domain.predicates.get(predicate)
            if kinds is None:
                raise UnknownNameError(
                    f"goal predicate {predicate!r} is not in domain {self.domain.name!r};"
                    f" its predicates: {sorted(self.domain.predicates)}")
            if len(kinds) != len(args):
                raise InvalidInputError(
                    f"goal atom ({' '.join(fact)}) must have {len(kinds)} argument(s) {kinds}")
            for kind, arg in zip(kinds, args, strict=True):
                if arg not in known[kind]:
                    what = "object" if kind == "item" else kind
                    raise UnknownNameError(
                        f"goal names unknown {what} {arg!r}; known: {sorted(known[kind])}")

    def not_grounded(self, grounding: Grounding | None) -> list[str]:
        """Why requested symbols are not grounded (one line each reason; none when all are)."""
        memory, ontology = self.memory, self.memory.ontology
        explored = [label for label in memory.labels if ontology.matches(self.explored, label)]
        if grounding is None:
            if not memory.labels:
                return ["no location grounded: the memory holds no pickup or putdown observation"]
            return [f"no location grounded: none of the memory's labels {list(memory.labels)} is"
                    f" {self.explored!r} or below it in {ontology.title}"]
        missing = [s for s in self.symbols
                   if s not in grounding.constants and s not in grounding.ambiguous]
        if not missing:
            return []
        known = [label for label in explored if label in self.common_sense.objects]
        source = self.common_sense.source or "common sense"
        if not known:
            return [f"not grounded: {missing}: {source} knows none of the explored labels"
                    f" {explored}; it knows {list(self.common_sense.objects)}"]
        return [f"not grounded: {missing}: no cluster of the explored observations (labels"
                f" {known} known to {source}) is most probably one of them"]

    def grounding(self) -> Grounding | None:
        """The symbols grounded in the support observations of every ``explored`` object.

        None when the memory holds no such observation.
        """
        try:
            explored = self.memory.query(self.explored)
        except UnknownNameError:
            return None
        return ground(explored, self.common_sense, self.symbols, method=self.method,
                      max_deviation=self.max_deviation, surfaces=self.surfaces)


class _Episode:
    """The state of one episode: grounding, last sightings, believed facts, log."""

    def __init__(self, executive: Executive, goal: tuple[Fact, ...],
                 rng: np.random.Generator) -> None:
        self.executive = executive
        self.domain = executive.domain
        self.goal = goal
        self.rng = rng
        self.grounding = executive.grounding()
        self.sightings: dict[str, Sighting] = {}
        self.facts: frozenset[Fact] = frozenset(executive.initial_facts)
        self.steps: list[StepRecord] = []
        self.log: list[str] = []
        self.plan: tuple[PlanStep, ...] = ()

    def run(self, seen: Sequence[Sighting]) -> EpisodeResult:
        grounded = [] if self.grounding is None else sorted(self.grounding.constants)
        self.log.append(f"grounded locations: {grounded}")
        self.log.extend(self.executive.not_grounded(self.grounding))
        if self.grounding is not None and self.grounding.further_clusters:
            several = {s: self.grounding.clusters_of(s) for s in self.grounding.further_clusters}
            self.log.append(f"locations grounded in several clusters: {several}")
        if self.grounding is not None and self.grounding.ambiguous:
            self.log.append(f"ambiguous locations: {list(self.grounding.ambiguous)}")
        self.see(seen, None)
        replans = 0
        while True:
            status = self.attempt()
            if status is not None:
                return self.result(status, replans)
            if replans == self.executive.max_replans:
                self.log.append(f"gave up after {replans} re-plan(s)")
                return self.result("gave_up", replans)
            replans += 1
            self.log.append(f"re-plan {replans}")

    def result(self, status: str, replans: int) -> EpisodeResult:
        seen = tuple(self.sightings[label] for label in sorted(self.sightings))
        return EpisodeResult(status, self.goal, self.plan, replans, tuple(self.steps), seen,
                             tuple(self.log))

    def attempt(self) -> str | None:
        """Plan and execute once: a final status, or None to re-plan."""
        tied = self.ambiguous_goal()
        if tied:
            self.log.append(f"refused: common sense cannot tell the goal's {tied} from another"
                            " location: P(symbol | cluster) ties, so which cluster is which is"
                            " not known")
            return "ambiguous"
        missing = self.ungrounded_goal()
        if missing:
            self.log.append(f"refused: the goal names ungrounded {missing}")
            return "ungrounded"
        try:
            self.plan = tuple(self.domain.solve(*self.problem()))
        except ConvergenceError as error:
            self.plan = ()
            self.log.append(f"no plan: {error}")
            return "no_plan"
        self.log.append(f"plan: {[_describe(s) for s in self.plan]}")
        for step in self.plan:
            if not self.domain.applicable(step, self.facts):
                self.log.append(f"{_describe(step)}: its preconditions no longer hold")
                return None
            try:
                call = self.bind(step)
            except _RefusalError as refusal:
                self.log.append(f"refused {_describe(step)!r}: {refusal}")
                return "ungrounded"
            if not self.execute(call):
                return None
        if self.goal_holds():
            self.log.append("goal reached")
            return "success"
        self.log.append("the plan ran but the goal does not hold in what was seen")
        return None

    # ------------------------------------------------------------------------ world state
    def locations(self) -> list[str]:
        return [] if self.grounding is None else list(self.grounding.constants)

    def ambiguous_goal(self) -> list[str]:
        tied = () if self.grounding is None else self.grounding.ambiguous
        return sorted({arg for fact in self.goal for kind, arg in zip(
            self.domain.predicates[fact[0]], fact[1:], strict=True)
            if kind == "location" and arg in tied})

    def ungrounded_goal(self) -> list[str]:
        constants = {arg for fact in self.facts for arg in fact[1:]}
        if self.executive.placement is None:  # nothing is placed: a seen object is known
            constants |= set(self.sightings)
        missing = []
        for fact in self.goal:
            kinds = self.domain.predicates[fact[0]]
            for kind, arg in zip(kinds, fact[1:], strict=True):
                if kind == "item" and arg not in constants:
                    missing.append(f"object {arg!r} (not seen at a grounded location)")
                elif kind == "location" and arg not in self.locations():
                    missing.append(f"location {arg!r} (no grounded cluster)")
        return missing

    def problem(self) -> tuple[dict[str, Sequence[str]], frozenset[Fact], tuple[Fact, ...]]:
        """Objects by binding kind, initial facts and goal of the planning problem now."""
        items = {a for f in self.facts | set(self.goal) for a, kind
                 in zip(f[1:], self.domain.predicates[f[0]], strict=True) if kind == "item"}
        objects = {"item": sorted(items | set(self.sightings)), "location": self.locations(),
                   **self.executive.constants}
        kinds = set(self.domain.kinds)
        return {k: v for k, v in objects.items() if k in kinds}, self.facts, self.goal

    def goal_holds(self) -> bool:
        return set(self.goal) <= self.facts

    def see(self, sightings: Sequence[Sighting], action: str | None, *,
            place_objects: bool = True) -> None:
        """Keep each sighting, as an observation of support ``action`` in the long-term memory
        too, and (by default) put each object where it was seen."""
        for sighting in sightings:
            label = check_pddl_name("sighting labels", sighting.label)
            if action is not None:
                self.executive.memory.observe(label, action, sighting.mean, sighting.covariance)
            self.sightings[label] = sighting
            place = (None if self.grounding is None
                     else self.grounding.locate(sighting.mean, sighting.covariance))
            if not place_objects:
                where = np.round(sighting.mean, 3).tolist()
                self.log.append(f"{action} of {label} at {where} m" if action is not None
                                else f"{label} seen at {where} m after the step")
                continue
            predicate = self.executive.placement
            facts = {f for f in self.facts if not (f[0] == predicate and f[1] == label)}
            if place is not None and predicate is not None:
                facts.add((predicate, label, place))
            self.facts = frozenset(facts)
            self.log.append(f"saw {label} at {np.round(sighting.mean, 3).tolist()} m:"
                            f" {place or 'no grounded location'}")

    # ------------------------------------------------------------------------ steps
    def bind(self, step: PlanStep) -> SkillCall:
        kinds = self.executive.actions.spec(step.action).parameters
        return SkillCall(step, tuple(self.bind_constant(kind, name)
                                     for kind, name in zip(kinds, step.parameters, strict=True)))

    def bind_constant(self, kind: str, name: str) -> GroundedConstant:
        if kind == "item":
            if name not in self.sightings:
                raise _RefusalError(f"object {name!r} has not been seen")
            return GroundedConstant(name, kind, self.sightings[name].mean.copy())
        if kind == "location":
            if name not in self.locations():
                raise _RefusalError(f"location {name!r} has no grounded cluster")
            assert self.grounding is not None
            target = self.grounding.sample_position(name, self.rng)
            return GroundedConstant(name, kind, target, self.grounding.cluster_of(name))
        known = self.executive.constants.get(kind, ())
        if name not in known and name not in self.domain.constants:
            raise _RefusalError(f"{kind} {name!r} is not one of {list(known)}")
        return GroundedConstant(name, kind)

    def execute(self, call: SkillCall) -> bool:
        """Command one step; True when it succeeded."""
        step = call.step
        outcome = self.executive.actions.spec(step.action).skill(call)
        if not isinstance(outcome, StepOutcome):
            raise InvalidInputError(
                f"the skill of {step.action!r} must return a StepOutcome,"
                f" got {type(outcome).__name__}")
        if outcome.failure is not None and outcome.failure not in self.executive.failures:
            raise InvalidInputError(
                f"the skill of {step.action!r} reported failure {outcome.failure!r}, which the"
                f" task does not declare; declared: {', '.join(self.executive.failures)}")
        for sighting in outcome.sightings:  # all checked before any of them changes the state
            check_pddl_name("sighting labels", sighting.label)
        self.steps.append(StepRecord(call, outcome))
        verdict = "done" if outcome.success else f"failed: {outcome.failure}"
        self.log.append(f"{_describe(step)}: {verdict}"
                        + (f" ({outcome.message})" if outcome.message else ""))
        if outcome.success:
            self.facts = self.domain.apply(step, self.facts)
        items = {p.name for p in call.parameters if p.kind == "item"}
        for sighting in outcome.sightings:
            # the effects of a successful step say where its own objects are now
            own = outcome.success and sighting.label in items
            action = step.action if own and step.action in SUPPORT_ACTIONS else None
            self.see([sighting], action, place_objects=not own)
        return outcome.success


def _constants(constants: Mapping[str, Sequence[str]] | None) -> Mapping[str, tuple[str, ...]]:
    if constants is None:
        return MappingProxyType({})
    if not isinstance(constants, Mapping):
        raise InvalidInputError(
            f"constants must map binding kinds to names, got {type(constants).__name__}")
    clean: dict[str, tuple[str, ...]] = {}
    for kind, names in constants.items():
        kind = check_pddl_name("constants keys", kind)
        if kind in GROUNDED_BINDINGS:
            raise InvalidInputError(
                f"constants must not declare {kind!r}: the executive grounds"
                f" {' and '.join(GROUNDED_BINDINGS)} in the world")
        if isinstance(names, str) or not isinstance(names, Sequence):
            raise InvalidInputError(f"constants[{kind!r}] must be a sequence of names,"
                                    f" got {names!r}")
        clean[kind] = tuple(check_pddl_name(f"constants[{kind!r}] entries", n) for n in names)
    return MappingProxyType(clean)


def _failures(failures: Sequence[str]) -> tuple[str, ...]:
    if isinstance(failures, str) or not isinstance(failures, Sequence):
        raise InvalidInputError(f"failures must be a sequence of kinds, got {failures!r}")
    own = [kind for kind in STANDARD_FAILURES if kind != "skill_failed"]
    declared = ["skill_failed"]
    for kind in failures:
        check_kind("failures entries", kind)
        if kind in own:
            raise InvalidInputError(
                f"failures entries must not be {', '.join(own)}: the executive reports those"
                f" itself, got {kind!r}")
        if kind not in declared:
            declared.append(kind)
    return tuple(declared)
