"""The kitchen episode end to end (MuJoCo carry, stereo head, gaze, grounding) and its CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion import InvalidInputError
from comotion.cli import main
from comotion.render import gl_available
from comotion.spatial import CommonSense, GaussianMixture, LabelledMixture, ground
from comotion.task import available_tasks
from comotion.tasks.kitchen import (
    KITCHEN_REGIONS,
    SUPPORT_SURFACES,
    KitchenConfig,
    KitchenEpisodes,
    uniform_common_sense,
)

QUICK = KitchenConfig(carry_s=2.0, move_probability=0.0)
DATA = Path(__file__).parent / "data"


@pytest.fixture
def episodes() -> KitchenEpisodes:
    """A fresh kitchen per test: episodes change the memory and draw from the generator, so a
    shared one would make each test's outcome depend on which tests ran before it."""
    return KitchenEpisodes(QUICK, np.random.default_rng(3))


@pytest.fixture(scope="module")
def localiser() -> KitchenEpisodes:
    """One kitchen for the property test of the stereo localiser (any state of it will do)."""
    return KitchenEpisodes(QUICK, np.random.default_rng(5))


def test_exploration_grounds_fridge_and_table_from_noisy_sightings(episodes):
    grounding = episodes.executive.grounding()
    assert set(grounding.constants) == {"fridge", "table"}
    fridge = grounding.clusters.means[grounding.cluster_of("fridge")]
    table = grounding.clusters.means[grounding.cluster_of("table")]
    assert KITCHEN_REGIONS["fridge"].contains(fridge, tolerance=0.4)
    assert KITCHEN_REGIONS["table"].contains(table, tolerance=0.1)
    # the memory holds stereo estimates, not true poses: no two observations coincide exactly
    means = episodes.memory.query("object").mixture.means
    assert len(np.unique(means.round(9), axis=0)) == len(means)
    # the tray (no row in Table I) was explored at its place: it is in the table cluster
    members = set(grounding.clusters.members[grounding.cluster_of("table")])
    trays = {m for m, label in enumerate(grounding.labels) if label == "tray"}
    assert trays and trays <= members  # (the memory merges sightings that nearly coincide)
    assert grounding.locate(*episodes.localise(episodes.world["tray"])) == "table"


def test_the_default_exploration_grounds_a_table_that_covers_its_corners():
    """Six exploration moves per object: the grounded table covers nearly every table placement,
    corners included (with three, a table cluster of about a dozen members missed them)."""
    located = {"table": 0, "other": 0}
    for seed in range(5):
        runner = KitchenEpisodes(KitchenConfig(), np.random.default_rng(100 + seed),
                                 plant=object(), person=object())
        grounding = runner.executive.grounding()
        for _ in range(40):
            seen = runner.localise(KITCHEN_REGIONS["table"].sample(runner.rng))
            located["table" if grounding.locate(*seen) == "table" else "other"] += 1
    assert located["table"] >= 0.97 * sum(located.values()), located


@settings(max_examples=20, deadline=None)
@given(place=st.sampled_from(sorted(KITCHEN_REGIONS)), seed=st.integers(0, 2**16))
def test_sightings_are_fused_stereo_estimates_near_the_truth(localiser, place, seed):
    truth = KITCHEN_REGIONS[place].sample(np.random.default_rng(seed))
    mean, cov = localiser.localise(truth)
    eigen = np.linalg.eigvalsh(cov)
    assert np.allclose(cov, cov.T) and eigen[0] > 0.0
    assert np.sqrt(eigen[-1]) <= QUICK.sighting_sigma * 1.5 or place == "fridge"
    # within 5 standard deviations of the truth, in the estimate's own metric
    error = mean - truth
    assert float(error @ np.linalg.solve(cov, error)) < 25.0


def test_uniform_common_sense_keeps_objects_and_locations():
    table = CommonSense.table_i()
    uniform = uniform_common_sense(table)
    assert uniform.objects == table.objects and uniform.locations == table.locations
    np.testing.assert_allclose(uniform.p_l.sum(axis=1), 1.0)
    assert np.ptp(uniform.p_l) == 0.0


def test_one_episode_puts_the_milk_at_the_grounded_fridge_and_carries_the_tray(episodes):
    before = episodes.memory.mixture("milk", "putdown").n_components
    weight_before = episodes.memory.mixture("milk", "putdown").weights.sum()
    episode = episodes.run_episode(move_milk=False)
    result = episode.result
    assert result.status == "success" and episode.success
    actions = [" ".join((s.call.step.action, *s.call.step.parameters)) for s in result.steps
               if s.outcome.success]
    # the planner may order the two goals either way (pyperplan breaks ties by set order)
    assert "putdown milk fridge arms" in actions and "handover tray arms partner" in actions
    assert actions.index("pickup tray table arms") < actions.index("handover tray arms partner")
    assert KITCHEN_REGIONS["fridge"].contains(episode.milk_position)
    assert episodes.executive.grounding().locate(episode.milk_position) == "fridge"
    # the long-term memory got the putdown sighting (a new or merged component)
    after = episodes.memory.mixture("milk", "putdown")
    assert after.n_components > before or after.weights.sum() != weight_before
    assert after.weights.sum() == pytest.approx(weight_before + 1.0)  # the robot's putdown
    seen = {s.label: s for s in result.seen}
    assert np.linalg.norm(seen["milk"].mean - episode.milk_position) < 0.1
    # the milk's grasp and both tray handles succeeded at some attempt (in the plan's order)
    assert sum(e <= QUICK.grasp_tolerance for e in episode.grasp_errors) >= 3
    assert np.isfinite(episode.wrench_rms) and 0.0 < episode.wrench_rms <= episode.wrench_peak
    # the tray approach: two handle errors per attempt, among the grasp errors
    assert len(episode.handle_errors) >= 2 and len(episode.handle_errors) % 2 == 0
    assert set(episode.handle_errors) <= set(episode.grasp_errors)
    assert all(0.0 <= f <= 1.0 for f in episode.acuity_silenced)


def test_recovery_after_the_person_moved_the_milk(episodes):
    episode = episodes.run_episode(move_milk=True)
    result = episode.result
    assert episode.person_moved and episode.success and result.replans >= 1
    failed = [s for s in result.steps if s.outcome.failure == "object_not_found"]
    assert failed and failed[0].call.step.action == "pickup"
    grasped = next(s for s in result.steps if s.call.step.action == "pickup"
                   and s.outcome.success and s.call.parameters[0].name == "milk")
    first = failed[0].call.parameters[0].position
    last = grasped.call.parameters[0].position
    assert np.linalg.norm(first - last) > QUICK.reach  # re-planned from the new sighting
    assert any("re-plan" in line for line in result.log)


@pytest.mark.slow
def test_coupling_learning_lowers_the_interaction_force():
    runner = KitchenEpisodes(QUICK, np.random.default_rng(5))
    rms = [runner.run_episode(move_milk=False).wrench_rms for _ in range(3)]
    assert rms[-1] < 0.8 * rms[0]


def test_config_and_runner_validate_their_inputs():
    with pytest.raises(InvalidInputError, match="gaze_strategy must be one of"):
        KitchenConfig(gaze_strategy="random")
    with pytest.raises(InvalidInputError, match="rng must be a numpy.random.Generator"):
        KitchenEpisodes(QUICK, 0)
    with pytest.raises(InvalidInputError, match="plant and person must be given together"):
        KitchenEpisodes(QUICK, np.random.default_rng(0), plant=object())


@pytest.mark.slow
def test_cli_runs_episodes_and_writes_them(capsys, tmp_path):
    assert main(["task", "run", "kitchen", "--episodes", "1", "--seed", "2",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "episode 1: " in out and "success rate" in out
    data = json.loads((tmp_path / "episodes.json").read_text())
    assert data["task"] == "kitchen" and len(data["episodes"]) == 1
    assert data["episodes"][0]["plan"]
    assert data["goal"] == "(and (at milk fridge) (has partner tray))"
    assert data["episodes"][0]["failure"] is None or data["failures"]
    if gl_available():  # key frames and the video of the episode (test_kitchen_media.py)
        assert (tmp_path / "episode_1_keyframes.png").read_bytes()[:4] == b"\x89PNG"
        assert (tmp_path / "episode_1.mp4").stat().st_size > 1000
        assert f"wrote {tmp_path / 'episode_1.mp4'}" in out
    assert main(["task", "run", "kitchen", "--episodes", "1", "--seed", "2", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["episodes"][0]["plan"] == data["episodes"][0]["plan"]  # same seed, same run


def test_cli_errors_are_one_line(capsys):
    assert main(["task", "run", "garden"]) == 2
    names = ", ".join(available_tasks())  # the built-in tasks and any other installed task
    assert names.startswith("bar, kitchen")
    assert capsys.readouterr().err.strip() == (
        f"comotion: error: task must be one of {names}, got 'garden'")
    assert main(["task", "run", "kitchen", "--episodes", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("comotion: error: --episodes must be") and "\n" not in err
    assert main(["task", "run", "kitchen", "--set", "carry_learner=spring"]) == 2
    assert capsys.readouterr().err.strip() == (
        "comotion: error: carry_learner must be one of 'ilc', 'hebbian', got 'spring'")
    assert main(["task", "run", "kitchen", "--set", "gripper=soft"]) == 2
    assert capsys.readouterr().err.strip() == (
        "comotion: error: task 'kitchen' has no option 'gripper'; its options: carry_learner,"
        " carry_s, move_probability")
    assert main(["task", "run", "kitchen", "--goal", "put the unicorn in the fridge"]) == 2
    assert capsys.readouterr().err.strip() == (
        "comotion: error: goal names unknown object 'unicorn': neither seen nor a label of"
        " ontology 'kitchen'; seen objects: ['beer', 'bread', 'cup', 'juice', 'milk', 'tray']")


def test_cli_runs_the_carry_with_k_hebbian_learner(capsys):
    assert main(["task", "run", "kitchen", "--episodes", "1", "--seed", "2",
                 "--set", "carry_learner=hebbian", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["options"]["carry_learner"] == "hebbian" and len(printed["episodes"]) == 1


def kitchen_memory_before_episode_15() -> LabelledMixture:
    """The explored support observations of X-kitchen's full-run seed after 14 episodes."""
    data = json.loads((DATA / "kitchen_support.json").read_text())
    mixture = GaussianMixture(data["weights"], data["means"], data["covariances"])
    return LabelledMixture(mixture, tuple(data["labels"]))


def fridge_clusters_table_members(grounding) -> list[int]:
    means = grounding.explored.means
    return [k for c in grounding.clusters_of("fridge") for k in grounding.clusters.members[c]
            if not KITCHEN_REGIONS["fridge"].contains(means[k], 0.05)]


def test_support_surfaces_keep_the_table_corner_out_of_the_grounded_fridge():
    """Without the constraint, the greedy Runnalls merges join a beer-and-milk pair on the
    fridge's bottom shelf with bread and cup sightings on the table 0.6 m away, then that
    cluster with the fridge's: the grounded fridge holds 11 table sightings (a fifth of its
    weight, so a fifth of its putdown targets are on the table), and a milk seen on most of
    them is located in the fridge."""
    explored = kitchen_memory_before_episode_15()
    common = CommonSense.table_i()
    before = ground(explored, common, ("fridge", "table"), max_deviation=0.4)
    after = ground(explored, common, ("fridge", "table"), max_deviation=0.4,
                   surfaces=SUPPORT_SURFACES)
    strays = fridge_clusters_table_members(before)
    assert len(strays) == 11 and fridge_clusters_table_members(after) == []
    in_fridge = [KITCHEN_REGIONS["fridge"].contains(m, 0.05) for m in explored.mixture.means]
    for members in after.clusters.members:  # every cluster is one piece of furniture
        assert len({in_fridge[k] for k in members}) == 1
    assert after.clusters.n_components == 2  # the fridge's three shelves are one cluster
    seen = 1e-4 * np.eye(3)  # a 1 cm sighting on each of those table places
    places = explored.mixture.means[strays]
    assert sum(before.locate(x, seen) == "fridge" for x in places) == 7
    assert all(after.locate(x, seen) == "table" for x in places)


def test_the_kitchen_grounds_with_its_support_surfaces(episodes):
    assert episodes.executive.surfaces == SUPPORT_SURFACES
    explored = episodes.memory.query("object")
    grounded = episodes.executive.grounding().clusters.members
    common = CommonSense.table_i()
    assert grounded == ground(explored, common, ("fridge", "table"), max_deviation=0.4,
                              surfaces=SUPPORT_SURFACES).clusters.members
    apart = KitchenEpisodes(KitchenConfig(surfaces_apart=False), np.random.default_rng(3),
                            plant=object(), person=object())
    assert apart.executive.surfaces is None
