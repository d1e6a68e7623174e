"""The executive knows no domain: what a task declares (constants, initial facts, failure
kinds, the placement predicate) is all it uses, and every refusal says why."""

from __future__ import annotations

import numpy as np
import pytest
from task_fakes import COV, FRIDGE, TABLE, explored_memory

from comotion import InvalidInputError, UnknownNameError
from comotion.spatial import CommonSense, ObjectLocationMemory, Ontology
from comotion.task import ActionSpec, ActionTable, Executive, Sighting, StepOutcome

# one gripper, no hands or persons, no (free ?h): a nullary fact the task declares instead
SHELVES = """
(define (domain shelves)
  (:requirements :strips :typing)
  (:types item location)
  (:predicates (at ?x - item ?y - location) (gripper-empty))
  (:action transfer
    :parameters (?x - item ?from - location ?to - location)
    :precondition (and (at ?x ?from) (gripper-empty))
    :effect (and (not (at ?x ?from)) (at ?x ?to))))
"""
# nothing is anywhere: switches turned on, no location in the domain
SWITCHES = """
(define (domain switches)
  (:requirements :strips :typing)
  (:types item)
  (:predicates (on ?x - item))
  (:action toggle :parameters (?x - item) :precondition (and) :effect (on ?x)))
"""


def transfer(world):
    def skill(call):
        item, target = call.parameter("item"), call.parameter("location", 1)
        world[item.name] = target.position
        return StepOutcome(sightings=(Sighting(item.name, target.position, COV),))
    return skill


def shelves_executive(skill, **options):
    table = ActionTable({"transfer": ActionSpec(skill, ("item", "location", "location"))})
    defaults = {"domain": SHELVES, "initial_facts": [("gripper-empty",)], "failures": ("jammed",)}
    return Executive(table, explored_memory(), CommonSense.table_i(), ("fridge", "table"),
                     **{**defaults, **options})


def test_a_domain_without_hands_or_free_runs_with_the_facts_it_declares():
    world = {"milk": TABLE.copy(), "cup": TABLE + [0.1, 0.0, 0.0]}
    executive = shelves_executive(transfer(world))
    assert executive.hands == () and executive.initial_facts == (("gripper-empty",),)
    seen = [Sighting(label, p, COV) for label, p in world.items()]
    result = executive.run("put the milk in the fridge", seen, np.random.default_rng(0))
    assert result.status == "success"
    assert [" ".join((s.action, *s.parameters)) for s in result.plan] == [
        "transfer milk table fridge"]
    assert np.linalg.norm(world["milk"] - FRIDGE) < 0.5


def test_without_the_declared_fact_there_is_no_plan_and_no_key_error():
    executive = shelves_executive(transfer({}), initial_facts=())
    seen = [Sighting("milk", TABLE, COV)]
    result = executive.run("(at milk fridge)", seen, np.random.default_rng(0))
    assert result.status == "no_plan" and result.steps == ()


def test_a_domain_without_locations_places_nothing():
    toggled = []

    def toggle(call):
        toggled.append(call.parameter("item").name)
        return StepOutcome()

    table = ActionTable({"toggle": ActionSpec(toggle, ("item",))})
    with pytest.raises(InvalidInputError) as error:
        Executive(table, explored_memory(), CommonSense.table_i(), ("table",), domain=SWITCHES)
    assert str(error.value) == (
        "domain 'switches' must declare (at ?x - item ?y - location), the placement predicate"
        " sightings ground, or the executive be given placement=None")
    executive = Executive(table, explored_memory(), CommonSense.table_i(), ("table",),
                          domain=SWITCHES, placement=None)
    result = executive.run("(on cup)", [Sighting("cup", TABLE, COV)], np.random.default_rng(0))
    assert result.status == "success" and toggled == ["cup"]


def test_a_failure_the_task_did_not_declare_is_refused_by_name():
    def jams(call):
        return StepOutcome("dropped")

    executive = shelves_executive(jams)
    with pytest.raises(InvalidInputError) as error:
        executive.run("(at milk fridge)", [Sighting("milk", TABLE, COV)],
                      np.random.default_rng(0))
    assert str(error.value) == ("the skill of 'transfer' reported failure 'dropped', which the"
                                " task does not declare; declared: skill_failed, jammed")


def test_a_declared_failure_is_a_failed_step_and_a_re_plan():
    calls = []

    def jams_once(call):
        calls.append(call)
        if len(calls) == 1:
            return StepOutcome("jammed", message="gripper jammed")
        return transfer({})(call)

    executive = shelves_executive(jams_once)
    result = executive.run("(at milk fridge)", [Sighting("milk", TABLE, COV)],
                           np.random.default_rng(0))
    assert result.status == "success" and result.replans == 1
    assert [r.outcome.failure for r in result.steps] == ["jammed", None]


@pytest.mark.parametrize(("options", "kind", "message"), [
    ({"failures": ("ungrounded",)}, InvalidInputError,
     "failures entries must not be ungrounded, ambiguous, no_plan: the executive reports those"
     " itself, got 'ungrounded'"),
    ({"failures": ("Jammed!",)}, InvalidInputError,
     "failures entries must be a name of lower case letters, digits and _, got 'Jammed!'"),
    ({"initial_facts": [("free", "arm")]}, UnknownNameError,
     "initial fact (free arm) names predicate 'free', which domain 'shelves' does not declare;"
     " its predicates: ['at', 'gripper-empty']"),
    ({"initial_facts": [("at", "milk")]}, InvalidInputError,
     "initial fact (at milk) must have 2 argument(s) ('item', 'location')"),
    ({"initial_facts": [("at", "milk", "garage")]}, UnknownNameError,
     "initial fact (at milk garage) names unknown location 'garage'; known: ['fridge', 'table']"),
    ({"constants": {"location": ("shelf",)}}, InvalidInputError,
     "constants must not declare 'location': the executive grounds item and location in the"
     " world"),
])
def test_bad_declarations_are_refused_in_one_line(options, kind, message):
    with pytest.raises(kind) as error:
        shelves_executive(transfer({}), **options)
    assert str(error.value) == message


def test_a_binding_kind_without_constants_is_refused():
    domain = SHELVES.replace("(:types item location)", "(:types item location tool)")
    with pytest.raises(InvalidInputError) as error:
        shelves_executive(transfer({}), domain=domain)
    assert str(error.value) == (
        "domain 'shelves' has binding kind 'tool' but no constants of it: declare them"
        " (constants={'tool': (...)}) or derive the type from item or location")
    assert shelves_executive(transfer({}), domain=domain, constants={"tool": ("wrench",)})


def test_labels_outside_the_ontology_say_why_nothing_is_grounded():
    workshop = Ontology({"object": ["fastener"], "fastener": ["bolt"]}, "workshop")
    memory = ObjectLocationMemory(ontology=workshop)
    for x in (0.0, 0.1, 0.2):
        memory.observe("widget", "putdown", TABLE + [x, 0.0, 0.0], COV)  # not in the ontology
    table = ActionTable({"transfer": ActionSpec(transfer({}), ("item", "location", "location"))})
    executive = Executive(table, memory, CommonSense.table_i(), ("fridge", "table"),
                          domain=SHELVES, initial_facts=[("gripper-empty",)])
    result = executive.run("(at widget fridge)", [Sighting("widget", TABLE, COV)],
                           np.random.default_rng(0))
    assert result.status == "ungrounded"
    assert result.log[:2] == ("grounded locations: []", "no location grounded: none of the"
                              " memory's labels ['widget'] is 'object' or below it in ontology"
                              " 'workshop'")
    with pytest.raises(UnknownNameError) as error:
        executive.run("put the widget in the fridge", [], np.random.default_rng(0))
    assert str(error.value) == ("goal names unknown object 'widget': neither seen nor a label of"
                                " ontology 'workshop'; seen objects: []")


def test_labels_common_sense_does_not_know_say_why_nothing_is_grounded():
    workshop = Ontology({"object": ["bolt", "nut"]}, "workshop")
    memory = ObjectLocationMemory(ontology=workshop)
    for label, home in (("bolt", TABLE), ("nut", FRIDGE)):
        for x in (0.0, 0.1):
            memory.observe(label, "putdown", home + [x, 0.0, 0.0], COV)
    table = ActionTable({"transfer": ActionSpec(transfer({}), ("item", "location", "location"))})
    executive = Executive(table, memory, CommonSense.table_i(), ("fridge", "table"),
                          domain=SHELVES, initial_facts=[("gripper-empty",)])
    result = executive.run("(at bolt fridge)", [Sighting("bolt", TABLE, COV)],
                           np.random.default_rng(0))
    assert result.status == "ungrounded"
    assert result.log[1].startswith(
        "not grounded: ['fridge', 'table']: Welke et al. 2013, Table I knows none of the"
        " explored labels ['bolt', 'nut']; it knows ['")
