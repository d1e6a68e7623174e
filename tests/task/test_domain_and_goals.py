"""The kitchen task domain (signature, effects, problems the real planner solves) and goals."""

import os
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import ConvergenceError, InvalidInputError
from comotion.spatial import Ontology, PlanStep, plan, solve
from comotion.task import TaskDomain, parse_goal
from comotion.tasks.kitchen import kitchen_domain

KITCHEN = kitchen_domain()
OBJECTS = {"item": ["milk", "cup"], "location": ["fridge", "table"], "hand": ["left", "right"],
           "person": ["partner"]}


def test_the_kitchen_domain_signature():
    assert KITCHEN.name == "kitchen-task"
    assert dict(KITCHEN.predicates) == {"at": ("item", "location"), "holding": ("hand", "item"),
                                        "free": ("hand",), "has": ("person", "item")}
    assert {n: a.kinds for n, a in KITCHEN.actions.items()} == {
        "pickup": ("item", "location", "hand"), "putdown": ("item", "location", "hand"),
        "handover": ("item", "hand", "person")}
    assert dict(KITCHEN.constants) == {}


def test_effects_and_preconditions_follow_pickup_then_putdown():
    facts = frozenset({("at", "milk", "table"), ("free", "left")})
    grasp = PlanStep("pickup", ("milk", "table", "left"))
    place = PlanStep("putdown", ("milk", "fridge", "left"))
    assert KITCHEN.applicable(grasp, facts) and not KITCHEN.applicable(place, facts)
    holding = KITCHEN.apply(grasp, facts)
    assert holding == {("holding", "left", "milk")}
    assert KITCHEN.applicable(place, holding)
    assert KITCHEN.apply(place, holding) == {("at", "milk", "fridge"), ("free", "left")}


@settings(max_examples=5, deadline=None)
@given(st.permutations(["milk", "cup"]), st.sampled_from(["fridge", "table"]))
def test_a_problem_is_solved_by_the_real_planner_and_its_plan_replays(items, target):
    init = {("at", items[0], "table"), ("at", items[1], "fridge"), ("free", "left")}
    goal = [("at", items[0], target), ("has", "partner", items[1])]
    steps = KITCHEN.solve(OBJECTS, init, goal)
    assert steps == plan(KITCHEN.problem(OBJECTS, init, goal), KITCHEN.pddl)  # same problem
    facts = frozenset(init)
    for step in steps:  # the plan is valid under the executive's own model of the domain
        assert KITCHEN.applicable(step, facts)
        facts = KITCHEN.apply(step, facts)
    assert set(goal) <= facts


_PLAN = """
from comotion.tasks.kitchen import kitchen_domain
objects = {"item": ["milk", "cup", "tray"], "location": ["fridge", "table"],
           "hand": ["left", "right"], "person": ["partner"]}
init = {("free", "left"), ("free", "right"), ("at", "milk", "table"), ("at", "cup", "fridge"),
        ("at", "tray", "table")}
goal = [("at", "milk", "fridge"), ("at", "cup", "table"), ("has", "partner", "tray")]
print(kitchen_domain().solve(objects, init, goal))
"""


@pytest.mark.slow
def test_the_plan_is_the_same_whatever_the_process_string_hashing(capsys):
    exec(_PLAN, {})  # this process's string hashing, and two others' below
    plans = {capsys.readouterr().out}
    ours = os.environ.get("PYTHONHASHSEED")
    for seed in [s for s in ("0", "1", "2") if s != ours][:2]:
        env = {**os.environ, "PYTHONHASHSEED": seed}
        done = subprocess.run([sys.executable, "-c", _PLAN], env=env, timeout=120,
                              capture_output=True, text=True, check=True)
        plans.add(done.stdout)
    assert len(plans) == 1, plans
    assert "PlanStep(action='handover'" in plans.pop()


def test_solve_reports_an_unsolvable_problem():
    init = {("at", "milk", "table"), ("free", "left")}
    with pytest.raises(ConvergenceError, match="the planner found no plan: UNSOLVABLE"):
        KITCHEN.solve(OBJECTS, init, [("at", "milk", "fridge"), ("has", "partner", "milk")])
    with pytest.raises(InvalidInputError, match="problem must be a unified_planning Problem"):
        solve("(define (problem p))")


def test_domain_constants_are_not_declared_again():
    domain = KITCHEN.pddl.replace("(:types item location hand person)",
                                  "(:types item location hand person) (:constants sink - location)")
    parsed = TaskDomain.parse(domain)
    assert dict(parsed.constants) == {"sink": "location"}
    text = parsed.problem({**OBJECTS, "location": ["fridge", "sink"]}, [], [("at", "milk", "sink")])
    assert "fridge - location" in text and "sink - location" not in text


ONTOLOGY = Ontology.kitchen()
SEEN = ["beer", "bread", "cup", "milk"]


@pytest.mark.parametrize(("goal", "facts"), [
    ("(at milk fridge)", (("at", "milk", "fridge"),)),
    ("(AND (at milk fridge)  (at beer fridge))",
     (("at", "milk", "fridge"), ("at", "beer", "fridge"))),
    (["(at milk fridge)", ("has", "partner", "cup")],
     (("at", "milk", "fridge"), ("has", "partner", "cup"))),
    ("put the food in the fridge",
     (("at", "beer", "fridge"), ("at", "bread", "fridge"), ("at", "milk", "fridge"))),
    ("Put all the drink into the fridge", (("at", "beer", "fridge"), ("at", "milk", "fridge"))),
    ("put the kitchenware on the table", (("at", "cup", "table"),)),
    ("put the milk in the fridge", (("at", "milk", "fridge"),)),
    ("put the pot on the table", (("at", "pot", "table"),)),  # an instance not in view
    ("give the milk to the partner", (("has", "partner", "milk"),)),
    (["(at milk fridge)", "(at milk fridge)"], (("at", "milk", "fridge"),)),
    ("(and-then milk)", (("and-then", "milk"),)),  # a predicate that starts with "and"
    ("( and (at milk fridge))", (("at", "milk", "fridge"),)),
])
def test_goals_in_atoms_and_phrases(goal, facts):
    assert parse_goal(goal, ontology=ONTOLOGY, objects=SEEN) == facts


NAMES = st.from_regex(r"[a-z][a-z0-9_-]{0,8}", fullmatch=True)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.lists(NAMES, min_size=1, max_size=4).map(tuple).filter(
    lambda atom: atom[0] != "and"), min_size=1, max_size=5), st.booleans())
def test_atoms_written_as_pddl_text_read_back(atoms, wrapped):
    text = " ".join(f"({' '.join(atom)})" for atom in atoms)
    if wrapped:
        text = f"(and {text})"
    assert parse_goal(text, ontology=ONTOLOGY, objects=SEEN) == tuple(dict.fromkeys(atoms))
