"""The TwoArmPegInHole skill's search for the hole: a perceived hole further off than the
clearance puts the peg's tip on the plate, the search finds the hole and inserts it to depth;
a hole out of the search's reach makes it give up after its bound, the phase named; the
search's pattern and the contact's line of action on their own."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import InvalidInputError
from comotion.tasks.robosuite import (
    HoleSearch,
    PegInHoleParameters,
    PegInHoleSkill,
    line_of_action,
    spiral_offsets,
)

robosuite = pytest.mark.robosuite

# robosuite's success: the peg's axis within 6 cm of the hole's centre, the centre within
# -0.12..0.14 m along the axis from the peg's centre, the axes within 18 degrees
T_LIMITS = (-0.12, 0.14)


def _episode(bias, search=None, learner="coupled", seed=2):
    from comotion.sim.robosuite import RobosuitePlant

    plant = RobosuitePlant("TwoArmPegInHole", ("Panda", "Panda"), configuration="opposed",
                           seed=seed)
    skill = PegInHoleSkill(learner, plant.dt, seed=0, parameters=PegInHoleParameters(
        hole_noise_m=0.0, hole_tilt_rad=0.0, hole_bias_m=bias, search=search or HoleSearch()))
    try:
        trace = skill.run_episode(plant)
    finally:
        plant.close()
    return skill, trace


@robosuite
def test_a_hole_perceived_further_off_than_the_clearance_is_found_by_the_search():
    """6 cm off across the plate, more than the clearance (the hole's half width, 5 cm, less
    the peg's radius of at least 1.5 cm): the coupled insertion stops on the hole's edge (a
    failure without the search: robosuite's d 6.1 cm, t 0.134 m), the search finds the hole and
    the peg goes in deep enough by robosuite's own check."""
    skill, trace = _episode((0.0, 0.06, 0.0))
    outcome, tries = skill.searches_[-1]
    assert outcome == "found"
    assert 1 <= tries <= HoleSearch().tries
    assert trace.last_phase == f"search {tries} of {HoleSearch().tries}: insert"
    assert trace.success
    t = trace.task_measures["t"]
    assert T_LIMITS[0] <= t <= 0.08  # the depth goal, with the margin to robosuite's 0.14
    assert trace.task_measures["cos"] > 0.98
    pressed = np.linalg.norm(trace.wrenches[:, 0, :3], axis=1)
    assert pressed.max() > 10.0  # the tip did land on the plate
    assert pressed[-1] < 1.0  # and is free in the hole at the end


@robosuite
def test_a_hole_out_of_the_searchs_reach_gives_up_after_its_bound_naming_the_phase():
    """12 cm off, on the plate's solid face, with two tries of a clearance's step: the search
    gives up, the tip drawn back off the plate."""
    skill, trace = _episode((0.0, 0.12, 0.0), search=HoleSearch(tries=2))
    assert skill.searches_[-1] == ("gave up", 2)
    assert trace.last_phase == "search gave up after 2 tries"
    assert [p for p in skill.phase_names_[-1] if p.startswith("search")] == [
        "search 1 of 2: back off", "search 1 of 2: across", "search 1 of 2: insert",
        "search 2 of 2: back off", "search 2 of 2: across", "search 2 of 2: insert",
        "search gave up after 2 tries"]
    assert not trace.success
    assert trace.task_measures["t"] > T_LIMITS[1]  # drawn back before the plate
    assert np.linalg.norm(trace.wrenches[-1, 0, :3]) < 1.0


def test_the_spiral_goes_ring_by_ring_starting_towards_the_given_direction():
    offsets = spiral_offsets(0.02, 24, first=np.array([0.0, -1.0]))
    np.testing.assert_allclose(offsets[0], [0.0, -0.02])
    rings = np.max(np.abs(offsets), axis=1) / 0.02
    np.testing.assert_allclose(rings, [1] * 8 + [2] * 16)
    assert len({tuple(np.round(o, 6)) for o in offsets}) == 24  # each offset once
    # the ring's points in order of their angle from the first direction
    angles = np.abs(np.angle((offsets[:8, 0] + 1j * offsets[:8, 1]) / -1j))
    assert np.all(np.diff(angles) >= -1e-12)
    assert spiral_offsets(0.02, 0).shape == (0, 2)


@given(point=st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3),
       force=st.lists(st.floats(-50.0, 50.0), min_size=3, max_size=3),
       reference=st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3))
@settings(max_examples=50, deadline=None)
def test_the_line_of_action_of_one_contact_force_runs_through_its_point(point, force,
                                                                        reference):
    force, point, reference = np.array(force), np.array(point), np.array(reference)
    if np.linalg.norm(force) < 0.1:
        assert line_of_action(np.concatenate([force, np.zeros(3)]), reference,
                              min_force=0.1) is None
        return
    wrench = np.concatenate([force, np.cross(point - reference, force)])
    nearest, direction = line_of_action(wrench, reference)
    np.testing.assert_allclose(direction, force / np.linalg.norm(force), atol=1e-12)
    np.testing.assert_allclose(np.cross(point - nearest, direction), 0.0, atol=1e-9)
    assert abs((nearest - reference) @ direction) < 1e-9  # the line's point nearest


@pytest.mark.parametrize(("make", "message"), [
    (lambda: HoleSearch(tries=-1), "tries must be an integer >= 0 and <= 1000, got -1"),
    (lambda: HoleSearch(push_n=0.0), "push_n must be a number > 0, got 0.0"),
    (lambda: HoleSearch(min_cos=1.5), "min_cos must be a number >= 0 and <= 1, got 1.5"),
    (lambda: PegInHoleParameters(search=3), "search must be a HoleSearch, got int"),
])
def test_bad_search_parameters_are_refused_in_one_line(make, message):
    with pytest.raises(InvalidInputError) as error:
        make()
    assert str(error.value) == message


class _Line:
    """A stand-in plant whose tools go where commanded, one period after another."""

    def __init__(self):
        self.steps = 0

    def step(self, position, orientations=None):
        self.steps += 1
        return _measured(self.steps * 0.05, position, orientations)


def _measured(t, position, orientations):
    from types import MappingProxyType

    from comotion.plant import Measurement

    extra = {"orientation": np.asarray(orientations), "torque_3d": np.zeros((2, 3)),
             "object_position": np.zeros(3), "object_orientation": np.array([1.0, 0, 0, 0]),
             "reward": 0.0}
    return Measurement(t, np.asarray(position), np.zeros((2, 3)), MappingProxyType(extra))


def test_a_phase_ends_early_once_its_condition_holds_and_says_so_as_the_last_phase():
    from comotion.tasks.robosuite import Phase, PhaseSequencer

    plant = _Line()
    sequencer = PhaseSequencer(plant)
    poses = np.tile([0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0], (2, 1))
    m = sequencer.start(_measured(0.0, poses[:, :3], poses[:, 3:]))

    def advance(k, _):
        out = poses.copy()
        out[:, 0] = 0.01 * (k + 1)
        return out

    m = sequencer.run(Phase("advance", 100, advance,
                            until=lambda k, now: now.position[0, 0] >= 0.05), m)
    assert plant.steps == 5  # stopped after the step that reached 5 cm, not after 100
    assert m.position[0, 0] == pytest.approx(0.05)
    m = sequencer.run(Phase("hold", 3, lambda k, _: poses), m)
    assert plant.steps == 8  # without a condition a phase runs its n_steps
    assert sequencer.last_phase == "hold"
    assert list(sequencer.phase_starts) == ["advance", "hold"]
