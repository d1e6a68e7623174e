"""The bar task in MuJoCo: the bar ends in the socket, the ILC lowers the internal force,
force guidance and jams, refusals, the CLI."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from comotion import InvalidInputError, UnknownNameError
from comotion.cli import main
from comotion.render import gl_available
from comotion.sim.mujoco import MujocoPlant
from comotion.task import STANDARD_FAILURES, available_tasks, load_task
from comotion.tasks.bar import (
    FAILURES,
    TASK,
    BarConfig,
    BarEpisodes,
    InsertionGains,
    internal_force,
    run_episodes,
)

PLAN = ["pickup-bar bar stands pair", "carry-bar bar stands fixture pair",
        "insert-bar bar fixture pair", "release-bar bar fixture pair"]


@pytest.fixture(scope="module")
def plant():
    """One plant of the bar scene for every series of this module (each places its world)."""
    return MujocoPlant("bar")


@pytest.fixture(scope="module")
def learned(plant):
    """Three episodes with the ILC learning, and the runner (its plant) after them."""
    runner = BarEpisodes(BarConfig(), np.random.default_rng(0), plant=plant)
    return [runner.run_episode() for _ in range(3)], runner


def _first(episode, action):
    """The record of the episode's first ``action`` step."""
    return next(r for r in episode.result.steps if r.call.step.action == action)


def _bar_end(plant: MujocoPlant) -> tuple[float, float]:
    """Depth of the bar's end past the socket's mouth and its distance from the axis, m."""
    tip = plant.data.site_xpos[plant.model.site("bar_tip").id]
    mouth = plant.data.site_xpos[plant.model.site("fixture_mouth").id]
    return float(mouth[1] - tip[1]), float(np.linalg.norm((tip - mouth)[[0, 2]]))


@pytest.mark.slow
def test_the_bar_ends_in_the_socket_released_and_at_rest(learned):
    episodes, runner = learned
    for episode in episodes:
        assert episode.success and episode.result.status == "success"
        assert [" ".join((s.action, *s.parameters)) for s in episode.result.plan] == PLAN
        assert episode.depth >= 0.03 and episode.lateral_error <= 0.0045
        assert not episode.collided
    plant = runner.plant
    depth, lateral = _bar_end(plant)  # the last episode's bar, read from the physics itself
    assert depth == pytest.approx(episodes[-1].depth) and 0.03 <= depth <= 0.09
    assert lateral <= 0.0045  # inside the 35 mm hole: the 30 mm bar within its clearance
    measurement = plant.measure()
    assert measurement.extra["grasps_closed"] == ()
    bar = plant.model.body("bar").id
    speed = np.linalg.norm(plant.data.cvel[bar][3:])
    assert speed < 1e-3  # resting in the socket and on the cradle after the release
    assert np.all(np.abs(measurement.force[:, 2]) < 0.5)  # the arms carry none of its weight


@pytest.mark.slow
def test_the_ilc_lowers_the_internal_force_and_without_it_the_force_stays(learned, plant):
    episodes, _ = learned
    rms = [e.internal_rms for e in episodes]
    assert rms[1] < 0.3 * rms[0] and rms[2] < 0.15 * rms[0]
    fixed = run_episodes(BarConfig(learn_coupling=False), 3, 0, plant=plant)
    assert fixed[0].internal_rms == pytest.approx(rms[0], rel=0.02)
    assert min(e.internal_rms for e in fixed) > 0.8 * fixed[0].internal_rms
    assert all(e.success for e in fixed)


def test_internal_force_is_the_bar_s_tension():
    # the bar pulls the left tool towards -y and the right one towards +y: tension
    force = np.array([[[0.0, -3.0, -5.0], [0.0, 3.0, -5.0]]])
    assert internal_force(force).tolist() == [3.0]
    assert internal_force(-force).tolist() == [-3.0]


@pytest.mark.slow
def test_force_guidance_inserts_with_a_fraction_of_the_force_of_position_control(plant):
    # the fixture 10 mm off after the look: beyond the 2.5 mm clearance, within the chamfer
    shifted = dict(fixture_shift=(0.010, 0.0, 0.0), max_replans=0)
    guided = run_episodes(BarConfig(**shifted), 1, 3, plant=plant)[0]
    assert guided.success and guided.insertion_peak < 10.5  # the approach's push stops at 10 N
    assert 0.005 < guided.correction[0] <= 0.0125  # the admittance moved the bar's end +x
    stiff = run_episodes(BarConfig(guided=False, **shifted), 1, 3, plant=plant)[0]
    assert stiff.success and stiff.correction == (0.0, 0.0)
    assert stiff.insertion_peak > 2.5 * guided.insertion_peak


def test_beyond_the_chamfer_both_approaches_jam_each_by_its_own_limit(plant):
    shifted = dict(fixture_shift=(0.015, 0.0, 0.0), max_replans=0)
    guided = run_episodes(BarConfig(**shifted), 1, 3, plant=plant)[0]
    assert guided.failure == "jammed" and guided.insertion_peak < 10.5
    assert re.fullmatch(r"no progress for 1 s at axial force \d+\.\d N, \d+\.\d mm short;"
                        r" peak axial force \d+\.\d N",
                        _first(guided, "insert-bar").outcome.message)
    stiff = run_episodes(BarConfig(guided=False, **shifted), 1, 3, plant=plant)[0]
    assert stiff.failure == "jammed" and stiff.insertion_peak > 20.0
    assert re.fullmatch(r"axial force \d+\.\d N exceeded the jam limit 20 N; peak axial force"
                        r" \d+\.\d N", _first(stiff, "insert-bar").outcome.message)


def test_a_fixture_bumped_beyond_reach_jams_and_a_new_look_recovers(plant):
    episode = run_episodes(BarConfig(fixture_shift=(0.03, 0.0, 0.0)), 1, 4, plant=plant)[0]
    inserts = [r for r in episode.result.steps if r.call.step.action == "insert-bar"]
    assert inserts[0].outcome.failure == "jammed"
    assert re.fullmatch(r"no progress for 1 s at axial force \d+\.\d N, \d+\.\d mm short;"
                        r" peak axial force \d+\.\d N", inserts[0].outcome.message)
    assert episode.result.replans >= 1 and inserts[-1].outcome.success
    assert episode.success and episode.depth >= 0.03


def test_a_carry_without_the_lift_hits_the_post(plant):
    episode = run_episodes(BarConfig(via_height=0.0, max_replans=0), 1, 0, plant=plant)[0]
    carry = _first(episode, "carry-bar")
    assert episode.failure == "collision" and episode.collided
    assert carry.outcome.message.startswith("the bar touched post; internal force RMS")


def test_a_grasp_beyond_the_tolerance_is_refused_by_the_plant(plant):
    episode = run_episodes(BarConfig(sighting_sigma=0.03, max_replans=0), 1, 1, plant=plant)[0]
    pickup = _first(episode, "pickup-bar")
    assert episode.failure == "grasp_missed" and episode.commands is not None
    assert re.fullmatch(r"grasp 'left_grip': the tool tip of arm 'left' is \d+\.\d mm from site"
                        r" 'bar_left' of 'bar', farther than the grasp tolerance 15\.0 mm",
                        pickup.outcome.message)
    assert plant.measure().extra["grasps_closed"] == ()  # nothing stays half grasped


def test_a_bar_released_too_shallow_is_dropped(plant):
    shallow = BarConfig(insertion=InsertionGains(depth=0.01), max_replans=0)
    episode = run_episodes(shallow, 1, 0, plant=plant)[0]
    release = _first(episode, "release-bar")
    assert episode.failure == "dropped" and episode.depth < 0.03
    assert re.fullmatch(r"the bar's end is \d+\.\d mm in the socket, \d+\.\d mm off its axis",
                        release.outcome.message)


def test_the_task_is_registered_with_its_own_failures():
    assert available_tasks()["bar"].value == "comotion.tasks.bar:TASK"
    assert load_task("bar") is TASK
    assert set(TASK.failure_kinds) == {*STANDARD_FAILURES, *FAILURES}
    assert {"collision", "jammed", "dropped"} <= set(FAILURES)
    assert TASK.parse_goal(None) == (("at", "bar", "fixture"),)
    assert TASK.domain().predicates.keys() >= {"at", "holding", "free", "over", "inserted"}


def test_refusals_name_what_was_wrong():
    with pytest.raises(InvalidInputError) as error:
        BarConfig(insertion={"speed": 0.02})
    assert str(error.value) == "insertion must be an InsertionGains, got dict"
    with pytest.raises(InvalidInputError) as error:
        BarConfig(fixture_range=(0.02, 0.01))
    assert str(error.value) == "fixture_range must have 3 entries, got 2"
    with pytest.raises(InvalidInputError, match="^speed must be"):
        InsertionGains(speed=0.0)
    with pytest.raises(InvalidInputError) as error:
        BarEpisodes(BarConfig(), 0)
    assert str(error.value) == "rng must be a numpy.random.Generator, got <class 'int'>"
    with pytest.raises(InvalidInputError) as error:
        BarEpisodes(BarConfig(), np.random.default_rng(0), plant=MujocoPlant("stick"))
    assert str(error.value) == "plant must be a MujocoPlant of scene 'bar'"
    with pytest.raises(UnknownNameError) as error:
        TASK.configure({"gripper": "soft"})
    assert str(error.value) == ("task 'bar' has no option 'gripper'; its options: carry_s,"
                                " couple, guided, learn_coupling, spread")


@pytest.mark.slow
def test_cli_lists_and_runs_the_bar_task(capsys, tmp_path):
    assert main(["task", "list"]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert listed[0].startswith("bar  ") and "insert it into a fixture" in listed[0]
    assert main(["task", "run", "bar", "--episodes", "2", "--seed", "0",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "episode 1: " in out and "episode 2: " in out and "success rate" in out
    data = json.loads((tmp_path / "episodes.json").read_text())
    assert data["task"] == "bar" and data["goal"] == "(at bar fixture)"
    assert [e["plan"] for e in data["episodes"]] == [PLAN, PLAN]
    rows = data["episodes"]
    assert all(row["success"] and row["depth_m"] >= 0.03 for row in rows)
    assert rows[1]["internal_rms_N"] < 0.3 * rows[0]["internal_rms_N"]
    if gl_available():  # key frames of both episodes and a video of the last, drawn from
        # the states they recorded
        import imageio.v2 as imageio

        keys = imageio.imread(tmp_path / "keyframes.png")
        assert keys.shape == (2 * 240 + 4, 4 * 320 + 3 * 4, 3)  # a row of 4 per episode
        assert not np.array_equal(keys[:240], keys[244:])  # the episodes differ
        reader = imageio.get_reader(tmp_path / "last_episode.mp4", format="FFMPEG")
        try:
            frames = [frame for frame in reader]  # list() would ask its length: inf
        finally:
            reader.close()
        assert frames[0].shape == (240, 320, 3) and len(frames) > 60  # > 5 s at 12.5 fps
    assert main(["task", "run", "bar", "--set", "guided=sometimes"]) == 2
    assert capsys.readouterr().err.strip() == (
        "comotion: error: option guided must be a bool, got 'sometimes'")
