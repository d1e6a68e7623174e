"""The executive on fake skills with the real planner: success, re-planning, refusals, no plan."""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from task_fakes import AWAY, COUNTER, COV, FRIDGE, TABLE, FakeKitchen, explored_memory, inside

from comotion.spatial import CommonSense, ObjectLocationMemory
from comotion.task import (
    DEFAULT_MAX_REPLANS,
    Sighting,
    StepOutcome,
)
from comotion.tasks.kitchen import kitchen_action_table, kitchen_executive, kitchen_task_domain


def rng():
    return np.random.default_rng(7)


def described(result):
    return [" ".join((s.action, *s.parameters)) for s in result.plan]


@pytest.mark.parametrize("goal", ["(at milk fridge)", "put the milk in the refrigerator"])
def test_puts_the_milk_in_the_fridge_with_grounded_parameters(executive, kitchen, goal):
    result = executive.run(goal, kitchen.seen(), rng())
    assert result.goal == (("at", "milk", "fridge"),)
    assert result.status == "success"
    assert result.replans == 0
    assert [s.action for s in result.plan] == ["pickup", "putdown"]
    assert result.plan[0].parameters[:2] == ("milk", "table")
    assert result.plan[1].parameters[:2] == ("milk", "fridge")
    grasp, place = kitchen.calls
    assert np.array_equal(grasp.parameter("item").position, TABLE + [0.1, 0.1, 0.0])
    grounding = executive.grounding()
    assert place.parameter("location").cluster == grounding.cluster_of("fridge")
    assert inside(kitchen.world["milk"], FRIDGE)  # really put on a fridge shelf
    assert result.log[-1] == "goal reached"


def test_replans_when_the_object_moved_and_remembers_where_it_was_seen(
        executive, kitchen, memory):
    seen = kitchen.seen()
    moved = TABLE + [-0.15, 0.15, 0.0]
    kitchen.world["milk"] = moved  # the person moved the milk after the robot looked
    pickups_before = memory.mixture("milk", "pickup").n_components
    result = executive.run("(at milk fridge)", seen, rng())
    assert result.status == "success"
    assert result.replans == 1
    first, second, third = (record.outcome for record in result.steps)
    assert first.failure == "object_not_found" and second.success and third.success
    assert np.array_equal(result.steps[1].call.parameter("item").position, moved)
    pickups = memory.mixture("milk", "pickup")  # the grasp where it really was joined them
    assert pickups.n_components == pickups_before + 1
    assert np.min(np.linalg.norm(pickups.means - moved, axis=1)) < 1e-12
    (milk,) = (s for s in result.seen if s.label == "milk")  # the working memory
    assert np.array_equal(milk.mean, kitchen.world["milk"])
    putdowns = memory.mixture("milk", "putdown")
    assert np.min(np.linalg.norm(putdowns.means - kitchen.world["milk"], axis=1)) < 1e-12
    assert "re-plan 1" in result.log


def test_an_object_already_put_away_by_the_person_needs_no_more_steps(executive, kitchen):
    seen = kitchen.seen()
    kitchen.world["milk"] = FRIDGE + [0.0, -0.1, 0.0]
    result = executive.run("(at milk fridge)", seen, rng())
    assert result.status == "success"
    assert result.replans == 1
    assert result.plan == ()
    assert len(kitchen.calls) == 1


def test_after_a_force_limit_trip_the_new_plan_starts_from_the_held_object(executive, kitchen):
    kitchen.force_trips = 1
    result = executive.run("(at milk fridge)", kitchen.seen(), rng())
    assert result.status == "success"
    assert result.replans == 1
    assert [r.outcome.failure for r in result.steps] == [None, "force_limit", None]
    assert [s.action for s in result.plan] == ["putdown"]  # still in the hand: no new grasp
    assert inside(kitchen.world["milk"], FRIDGE)


@pytest.mark.parametrize("max_replans", [0, 2])
def test_gives_up_after_the_replan_budget(memory, kitchen, max_replans):
    kitchen.grasp_misses = 100
    executive = kitchen_executive(kitchen.table(), memory, CommonSense.table_i(),
                                  max_replans=max_replans)
    result = executive.run("(at milk fridge)", kitchen.seen(), rng())
    assert result.status == "gave_up"
    assert result.replans == max_replans
    assert [r.outcome.failure for r in result.steps] == ["grasp_missed"] * (max_replans + 1)
    assert result.log[-1] == f"gave up after {max_replans} re-plan(s)"


def test_the_default_replan_budget_is_stated(memory, kitchen):
    assert kitchen_executive(kitchen.table(), memory, CommonSense.table_i()).max_replans \
        == DEFAULT_MAX_REPLANS == 3


def test_no_plan_when_the_goal_cannot_be_reached(executive, kitchen):
    # nothing takes an object back from the person, so it cannot also be in the fridge
    result = executive.run("(and (has partner milk) (at milk fridge))", kitchen.seen(), rng())
    assert result.status == "no_plan"
    assert result.plan == () and result.steps == () and kitchen.calls == []
    assert result.log[-1].startswith("no plan: the planner found no plan")


def test_no_plan_without_hands(memory, kitchen):
    executive = kitchen_executive(kitchen.table(), memory, CommonSense.table_i(), hands=())
    result = executive.run("(at milk fridge)", kitchen.seen(), rng())
    assert result.status == "no_plan"
    assert kitchen.calls == []


def test_hands_an_object_to_the_person(executive, kitchen):
    result = executive.run("give the milk to the partner", kitchen.seen(), rng())
    assert result.status == "success"
    assert [s.action for s in result.plan] == ["pickup", "handover"]
    assert kitchen.given == {"partner": ["milk"]}


def test_a_phrase_puts_every_seen_food_in_the_fridge(executive, kitchen):
    result = executive.run("put the food in the fridge", kitchen.seen(), rng())
    assert result.status == "success"
    assert set(result.goal) == {("at", o, "fridge") for o in ("beer", "bread", "juice", "milk")}
    moved = {r.call.parameter("item").name for r in result.steps}
    assert moved == {"bread", "milk"}  # beer and juice were already in the fridge
    for label in ("beer", "bread", "juice", "milk"):
        assert inside(kitchen.world[label], FRIDGE)
    assert inside(kitchen.world["cup"], TABLE)  # kitchenware stays


# ---------------------------------------------------------------------------- ungrounded constants
def test_refuses_a_goal_object_seen_where_no_symbol_is_grounded(executive, kitchen):
    kitchen.world["milk"] = AWAY + [0.05, 0.0, 0.0]  # no explored place near
    assert executive.grounding().locate(kitchen.world["milk"]) is None
    result = executive.run("(at milk fridge)", kitchen.seen(), rng())
    assert result.status == "ungrounded"
    assert kitchen.calls == []
    assert "object 'milk' (not seen at a grounded location)" in result.log[-1]


def test_an_object_seen_moved_to_an_ungrounded_place_mid_episode_is_refused(executive, kitchen):
    seen = kitchen.seen()
    kitchen.world["milk"] = AWAY.copy()  # moved where no symbol is grounded
    result = executive.run("(at milk fridge)", seen, rng())
    assert result.status == "ungrounded"
    assert result.replans == 1
    assert [r.outcome.failure for r in result.steps] == ["object_not_found"]
    assert "object 'milk' (not seen at a grounded location)" in result.log[-1]
    assert any("saw milk at" in line and "no grounded location" in line for line in result.log)


def test_a_place_the_assignment_left_over_is_grounded_in_its_most_probable_symbol(
        executive, kitchen):
    grounding = executive.grounding()  # three clusters for two symbols
    assert grounding.clusters.n_components == 3
    counter = int(np.argmin(np.linalg.norm(grounding.clusters.means - COUNTER, axis=1)))
    # only knives were explored there, and Table I's knife is most probably on a table
    assert grounding.probability("table", counter) > grounding.probability("fridge", counter)
    assert grounding.clusters_of("table") == (grounding.cluster_of("table"), counter)
    assert grounding.symbol_of(counter) == "table"
    kitchen.world["milk"] = COUNTER + [0.05, 0.0, 0.0]
    result = executive.run("(at milk fridge)", kitchen.seen(), rng())
    assert result.status == "success"
    assert result.log[1] == ("locations grounded in several clusters:"
                             f" {{'table': {grounding.clusters_of('table')}}}")
    assert any(line.startswith("saw milk at") and line.endswith(": table") for line in result.log)
    assert result.plan[0].parameters[:2] == ("milk", "table")
    assert inside(kitchen.world["milk"], FRIDGE)


def test_with_an_empty_memory_nothing_is_grounded_and_nothing_commanded(kitchen):
    executive = kitchen_executive(kitchen.table(), ObjectLocationMemory(), CommonSense.table_i())
    assert executive.grounding() is None
    result = executive.run("(at milk fridge)", kitchen.seen(), rng())
    assert result.status == "ungrounded"
    assert result.log[:2] == ("grounded locations: []", "no location grounded: the memory holds"
                              " no pickup or putdown observation")
    assert kitchen.calls == []


def test_refuses_a_goal_object_that_was_not_seen(executive, kitchen):
    result = executive.run("(at pot fridge)", kitchen.seen(), rng())  # in memory, not in view
    assert result.status == "ungrounded"
    assert kitchen.calls == []


def test_refuses_a_goal_location_without_a_grounded_cluster(memory, kitchen):
    symbols = ("fridge", "table", "counter", "oven")  # four symbols, three clusters
    executive = kitchen_executive(kitchen.table(), memory, CommonSense.table_i(), symbols)
    assert "oven" not in executive.grounding().constants
    result = executive.run("(at milk oven)", kitchen.seen(), rng())
    assert result.status == "ungrounded"
    assert result.log[-1] == "refused: the goal names ungrounded [\"location 'oven' (no grounded" \
        " cluster)\"]"
    assert kitchen.calls == []


def test_refuses_a_step_whose_location_is_an_ungrounded_domain_constant(memory, kitchen):
    domain = kitchen_task_domain()
    domain = domain.replace("(:types item location hand person)",
                            "(:types item location hand person - object basin - location)"
                            " (:constants sink - basin)")
    domain = domain.replace("(has ?p - person ?x - item))",
                            "(has ?p - person ?x - item) (clean ?x - item))")
    domain = domain.rstrip()[:-1] + (
        " (:action rinse :parameters (?x - item ?l - basin ?z - hand)"
        " :precondition (free ?z) :effect (clean ?x)))")
    rinsed = []
    table = kitchen.table().with_action(
        "rinse", lambda call: rinsed.append(call) or StepOutcome(), ("item", "location", "hand"))
    executive = kitchen_executive(table, memory, CommonSense.table_i(), domain=domain)
    result = executive.run("(clean milk)", kitchen.seen(), rng())
    assert [s.action for s in result.plan] == ["rinse"]
    assert result.plan[0].parameters[1] == "sink"
    assert result.status == "ungrounded"
    assert rinsed == [] and kitchen.calls == []
    assert "location 'sink' has no grounded cluster" in result.log[-1]


def test_a_sighting_above_the_table_is_placed_there_by_its_own_uncertainty(executive, kitchen):
    kitchen.world["milk"] = TABLE + [0.05, 0.05, 0.06]  # standing higher than anything explored
    grounding = executive.grounding()
    assert grounding.locate(kitchen.world["milk"]) is None  # the cluster alone is too tight
    depth = np.diag([1e-4, 1e-4, 9e-4])  # the head's sighting: 3 cm uncertain in z
    seen = [s for s in kitchen.seen() if s.label != "milk"]
    seen.append(Sighting("milk", kitchen.world["milk"], depth))
    result = executive.run("(at milk fridge)", seen, rng())
    assert result.status == "success"
    assert result.plan[0].parameters[:2] == ("milk", "table")
    assert any(line.startswith("saw milk at") and line.endswith(": table") for line in result.log)


def test_refuses_when_common_sense_cannot_tell_the_fridge_from_the_table(memory, kitchen):
    table_i = CommonSense.table_i()
    n = len(table_i.locations)
    uniform = replace(table_i, p_l=np.full((len(table_i.objects), n), 1.0 / n))
    executive = kitchen_executive(kitchen.table(), memory, uniform, ("fridge", "table"))
    assert executive.grounding().ambiguous == ("fridge", "table")
    result = executive.run("(at milk fridge)", kitchen.seen(), rng())
    assert result.status == "ambiguous"
    assert kitchen.calls == [] and result.steps == () and result.plan == ()
    assert result.log[:2] == ("grounded locations: []", "ambiguous locations: ['fridge', 'table']")
    assert result.log[-1] == ("refused: common sense cannot tell the goal's ['fridge'] from"
                              " another location: P(symbol | cluster) ties, so which cluster is"
                              " which is not known")


@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**16), goals=st.lists(
    st.tuples(st.sampled_from(["milk", "beer", "bread", "cup"]), st.sampled_from(["fridge",
              "table"])), min_size=1, max_size=3, unique_by=lambda g: g[0]))
def test_every_commanded_constant_is_grounded(seed, goals):
    memory = explored_memory(seed)
    # inside the explored +-0.2 m around each home: at its corner (-0.2, 0.1) the cup lay outside
    # the table's clusters for some memories and was rightly refused as not at a grounded place
    kitchen = FakeKitchen({"milk": TABLE, "beer": FRIDGE, "bread": TABLE + [0.2, 0.0, 0.0],
                           "cup": TABLE + [-0.1, 0.1, 0.0]})
    executive = kitchen_executive(kitchen.table(), memory, CommonSense.table_i())
    grounding = executive.grounding()
    seen = {s.label: s.mean for s in kitchen.seen()}
    result = executive.run([("at", o, loc) for o, loc in goals], kitchen.seen(), rng())
    assert result.status == "success"
    for call in kitchen.calls:
        for parameter in call.parameters:
            if parameter.kind == "location":
                assert parameter.cluster == grounding.cluster_of(parameter.name)
                assert np.all(np.isfinite(parameter.position))
            if parameter.kind == "item":
                assert np.array_equal(parameter.position, seen[parameter.name])
    for label, place in goals:
        assert inside(kitchen.world[label], FRIDGE if place == "fridge" else TABLE)


# ---------------------------------------------------------------------------- extension
def test_a_user_added_action_is_planned_and_run_without_executive_changes(memory, kitchen):
    domain = kitchen_task_domain()
    domain = domain.replace("(has ?p - person ?x - item))",
                            "(has ?p - person ?x - item) (wiped ?y - location))")
    domain = domain.rstrip()[:-1] + (
        " (:action wipe :parameters (?y - location ?z - hand)"
        " :precondition (free ?z) :effect (wiped ?y)))")
    wiped = []

    def wipe(call):
        wiped.append(call)
        return StepOutcome(message="wiped")

    table = kitchen.table().with_action("wipe", wipe, ("location", "hand"))
    executive = kitchen_executive(table, memory, CommonSense.table_i(), domain=domain)
    result = executive.run("(and (wiped table) (at milk fridge))", kitchen.seen(), rng())
    assert result.status == "success"
    assert sorted(s.action for s in result.plan) == ["pickup", "putdown", "wipe"]
    (call,) = wiped
    place = call.parameter("location")
    assert place.name == "table" and place.cluster == executive.grounding().cluster_of("table")
    assert inside(place.position, TABLE, half_width=0.4)
    assert any(line.endswith("(wiped)") for line in result.log)



def test_a_step_whose_preconditions_a_sighting_falsified_is_not_commanded(memory, kitchen):
    kitchen.world["pot"] = TABLE + [0.0, -0.15, 0.0]
    put_away = FRIDGE + [0.1, 0.1, 0.0]
    moved = []

    def pickup_and_see_the_other_put_away(call):
        outcome = kitchen.pickup(call)
        if moved:
            return outcome
        (other,) = {"milk", "pot"} - {call.parameter("item").name}
        kitchen.world[other] = put_away  # meanwhile the person put the other one away
        moved.append(other)
        return StepOutcome(outcome.failure, outcome.sightings + (Sighting(other, put_away, COV),))

    table = kitchen_action_table(pickup_and_see_the_other_put_away, kitchen.putdown,
                                kitchen.handover)
    executive = kitchen_executive(table, memory, CommonSense.table_i(), hands=("right",))
    result = executive.run("(and (at milk fridge) (at pot fridge))", kitchen.seen(), rng())
    (other,) = moved
    assert result.status == "success"
    assert result.replans == 1
    first_plan = next(line for line in result.log if line.startswith("plan:"))
    assert f"pickup {other} table right" in first_plan  # planned before it was seen moved
    assert f"pickup {other} table right: its preconditions no longer hold" in result.log
    assert [r.call.step.action for r in result.steps] == ["pickup", "putdown"]
    assert all(r.call.parameter("item").name != other for r in result.steps)
    assert np.array_equal(kitchen.world[other], put_away)
