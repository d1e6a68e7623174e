"""Bad input to the executive, table, goals and outcomes: one clear line each, no state change."""

import numpy as np
import pytest
from task_fakes import COV, TABLE

from comotion import InvalidInputError, SafetyError, UnknownNameError
from comotion.spatial import CommonSense
from comotion.task import (
    ActionSpec,
    ActionTable,
    Sighting,
    StepOutcome,
    TaskDomain,
)
from comotion.tasks.kitchen import kitchen_executive, kitchen_task_domain


def one_line(error_info):
    text = str(error_info.value)
    assert "\n" not in text and text
    return text


def test_an_unknown_action_in_the_table_is_refused(memory, kitchen):
    table = kitchen.table().with_action("fly", kitchen.pickup, ("item",))
    with pytest.raises(UnknownNameError) as error:
        kitchen_executive(table, memory, CommonSense.table_i())
    assert one_line(error) == ("action 'fly' in the table is not in domain 'kitchen-task';"
                               " its actions: ['handover', 'pickup', 'putdown']")


def test_a_domain_action_without_a_skill_is_refused(memory, kitchen):
    table = ActionTable({"pickup": ActionSpec(kitchen.pickup, ("item", "location", "hand")),
                         "putdown": ActionSpec(kitchen.putdown, ("item", "location", "hand"))})
    with pytest.raises(UnknownNameError) as error:
        kitchen_executive(table, memory, CommonSense.table_i())
    assert one_line(error) == ("domain action 'handover' has no skill in the table;"
                               " table: ['pickup', 'putdown']")


def test_a_table_binding_that_does_not_match_the_domain_is_refused(memory, kitchen):
    table = kitchen.table().with_action("pickup", kitchen.pickup, ("item", "hand"))
    with pytest.raises(InvalidInputError) as error:
        kitchen_executive(table, memory, CommonSense.table_i())
    assert one_line(error) == ("action 'pickup' in the table binds ('item', 'hand') but the"
                               " domain's parameters are ('item', 'location', 'hand')")


@pytest.mark.parametrize(("goal", "kind", "message"), [
    ("(at unicorn fridge)", UnknownNameError,
     "goal names unknown object 'unicorn'; known: ['beer', 'bread', 'coffee', 'cup', 'dough',"
     " 'juice', 'knife', 'milk', 'pot']"),
    ("put the unicorn in the fridge", UnknownNameError,
     "goal names unknown object 'unicorn': neither seen nor a label of the ontology; seen"
     " objects: ['beer', 'bread', 'cup', 'juice', 'milk']"),
    ("put the meat in the fridge", UnknownNameError,  # an ontology instance never observed
     "goal names unknown object 'meat'; known: ['beer', 'bread', 'coffee', 'cup', 'dough',"
     " 'juice', 'knife', 'milk', 'pot']"),
    ("(at milk garage)", UnknownNameError,
     "goal names unknown location 'garage'; known: ['fridge', 'table']"),
    ("(on milk fridge)", UnknownNameError,
     "goal predicate 'on' is not in domain 'kitchen-task'; its predicates:"
     " ['at', 'free', 'has', 'holding']"),
    ("(at milk)", InvalidInputError,
     "goal atom (at milk) must have 2 argument(s) ('item', 'location')"),
    ("(has robot milk)", UnknownNameError,
     "goal names unknown person 'robot'; known: ['partner']"),
    ("(not (at milk fridge))", InvalidInputError,
     "goal '(not (at milk fridge))' must be positive atoms like (at milk fridge),"
     " optionally in (and ...)"),
    ("make me a sandwich", InvalidInputError,
     "goal phrase 'make me a sandwich' must read 'put the <object or class> in the <location>'"
     " or 'give the <object or class> to the <person>'"),
    ([], InvalidInputError, "goal must be PDDL atoms, a phrase or a list of atoms, got []"),
    ([("at", "milk fridge")], InvalidInputError,
     "goal atom entries must be a PDDL name (letters, digits, -, _), got 'milk fridge'"),
])
def test_a_bad_goal_is_refused_before_anything_changes(executive, kitchen, memory, goal, kind,
                                                       message):
    keys = memory.keys
    with pytest.raises(kind) as error:
        executive.run(goal, kitchen.seen(), np.random.default_rng(0))
    assert one_line(error) == message
    assert memory.keys == keys and kitchen.calls == []


def test_a_class_with_nothing_of_it_in_view_is_refused(executive, kitchen):
    seen = [s for s in kitchen.seen() if s.label != "cup"]
    with pytest.raises(UnknownNameError) as error:
        executive.run("put the kitchenware on the table", seen, np.random.default_rng(0))
    assert one_line(error) == ("goal names 'kitchenware' but no seen object is one;"
                               " seen: ['beer', 'bread', 'juice', 'milk']")


def test_bad_run_arguments(executive, kitchen):
    with pytest.raises(InvalidInputError, match="rng must be a numpy.random.Generator"):
        executive.run("(at milk fridge)", kitchen.seen(), 7)
    with pytest.raises(InvalidInputError, match="seen must be a sequence of Sighting objects"):
        executive.run("(at milk fridge)", [("milk", TABLE)], np.random.default_rng(0))
    with pytest.raises(InvalidInputError) as error:
        executive.run("(at milk fridge)", [Sighting("left", TABLE, COV)], np.random.default_rng(0))
    assert one_line(error) == "seen label 'left' is also a hand constant"
    with pytest.raises(InvalidInputError, match="seen labels must be a PDDL name"):
        executive.run("(at milk fridge)", [Sighting("milk carton", TABLE, COV)],
                      np.random.default_rng(0))


def test_a_skill_that_returns_no_outcome_is_reported(memory, kitchen):
    table = kitchen.table().with_action("pickup", lambda call: None, ("item", "location", "hand"))
    executive = kitchen_executive(table, memory, CommonSense.table_i())
    with pytest.raises(InvalidInputError) as error:
        executive.run("(at milk fridge)", kitchen.seen(), np.random.default_rng(0))
    assert one_line(error) == "the skill of 'pickup' must return a StepOutcome, got NoneType"


def test_an_exception_raised_by_a_skill_propagates_unchanged(memory, kitchen):
    def tripped(call):
        raise SafetyError("joint 3 torque above its limit")

    table = kitchen.table().with_action("pickup", tripped, ("item", "location", "hand"))
    executive = kitchen_executive(table, memory, CommonSense.table_i())
    with pytest.raises(SafetyError, match="joint 3 torque above its limit"):
        executive.run("(at milk fridge)", kitchen.seen(), np.random.default_rng(0))


def test_bad_executive_arguments(memory, kitchen):
    table, common = kitchen.table(), CommonSense.table_i()
    cases = [
        (lambda: kitchen_executive({}, memory, common), "actions must be a ActionTable, got dict"),
        (lambda: kitchen_executive(table, {}, common),
         "memory must be a ObjectLocationMemory, got dict"),
        (lambda: kitchen_executive(table, memory, common, max_replans=-1),
         "max_replans must be an integer >= 0, got -1"),
        (lambda: kitchen_executive(table, memory, common, symbols=()),
         "symbols must name at least one location"),
        (lambda: kitchen_executive(table, memory, common, hands=("left hand",)),
         "constants['hand'] entries must be a PDDL name (letters, digits, -, _),"
         " got 'left hand'"),
        (lambda: kitchen_executive(table, memory, common, max_deviation=0.0),
         "max_deviation must be a number > 0, got 0.0"),
        (lambda: kitchen_executive(table, memory, common, method="kmeans"),
         "method must be one of 'west', 'runnalls', 'williams', got 'kmeans'"),
        (lambda: kitchen_executive(table, memory, common, surfaces=0.4),
         "surfaces must be a SupportSurfaces, got float"),
        (lambda: kitchen_executive(table, memory, common, domain=kitchen_task_domain().replace(
            "(at ?x - item ?y - location)", "(on ?x - item ?y - location)").replace(
            "(at ?x ?y)", "(on ?x ?y)")),
         "domain 'kitchen-task' must declare (at ?x - item ?y - location), the placement"
         " predicate sightings ground, or the executive be given placement=None"),
    ]
    for build, message in cases:
        with pytest.raises(InvalidInputError) as error:
            build()
        assert one_line(error) == message
    with pytest.raises(UnknownNameError) as error:
        kitchen_executive(table, memory, common, explored="furniture")
    assert one_line(error) == ("explored must be a class or label of the memory's ontology,"
                               " got 'furniture'")
    with pytest.raises(UnknownNameError, match="unknown location 'garage'"):
        kitchen_executive(table, memory, common, symbols=("fridge", "garage"))


def test_bad_outcomes_sightings_and_specs():
    with pytest.raises(InvalidInputError) as error:
        StepOutcome("Dropped it")
    assert one_line(error) == ("failure must be a name of lower case letters, digits and _,"
                               " got 'Dropped it'")
    with pytest.raises(InvalidInputError, match="sightings must hold Sighting objects"):
        StepOutcome(sightings=(TABLE,))
    with pytest.raises(InvalidInputError, match=r"mean must have shape \(3,\)"):
        Sighting("milk", [0.0, 0.0], COV)
    with pytest.raises(InvalidInputError, match="covariance must be symmetric positive definite"):
        Sighting("milk", TABLE, -COV)
    with pytest.raises(InvalidInputError, match="mean must contain only finite values"):
        Sighting("milk", [np.nan, 0.0, 0.0], COV)
    with pytest.raises(InvalidInputError, match="skill must be callable"):
        ActionSpec("pickup", ("item",))
    with pytest.raises(InvalidInputError) as error:
        ActionSpec(print, ("item", "a place"))
    assert one_line(error) == ("parameters entries must be binding kinds (PDDL type names),"
                               " got 'a place'")
    with pytest.raises(UnknownNameError) as error:
        ActionTable({}).spec("pickup")
    assert one_line(error) == "action 'pickup' has no skill in the table; known: []"


def test_domains_the_executive_cannot_follow_are_refused():
    with pytest.raises(InvalidInputError, match="domain is not valid PDDL: "):
        TaskDomain.parse("(define (domain broken)")
    tool = kitchen_task_domain().replace("(:types item location hand person)",
                                         "(:types item location hand person tool)")
    assert TaskDomain.parse(tool).kinds == ("hand", "item", "location", "person", "tool")
    disjunctive = kitchen_task_domain().replace(
        ":precondition (and (at ?x ?y) (free ?z))", ":precondition (or (at ?x ?y) (free ?z))")
    with pytest.raises(InvalidInputError, match="domain action 'pickup' has a non-STRIPS"
                                                " precondition"):
        TaskDomain.parse(disjunctive)
    conditional = kitchen_task_domain().replace(
        ":effect (and (has ?p ?x) (free ?z) (not (holding ?z ?x)))",
        ":effect (and (when (free ?z) (has ?p ?x)) (not (holding ?z ?x)))")
    with pytest.raises(InvalidInputError, match="domain action 'handover' has a non-STRIPS effect"):
        TaskDomain.parse(conditional)
