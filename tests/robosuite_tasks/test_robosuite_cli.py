"""``comotion robosuite run``: one quick TwoArmLift episode end to end, and its refusals."""

import json

import pytest

from comotion.cli import main
from comotion.render import gl_available
from comotion.sim.robosuite import UNAVAILABLE_MESSAGE
from comotion.tasks.robosuite import SKILLS


@pytest.mark.slow
@pytest.mark.robosuite
def test_one_lift_episode_writes_rows_summary_key_frames_and_video(tmp_path, capsys):
    out = tmp_path / "run"
    status = main(["robosuite", "run", "TwoArmLift", "--robots", "Panda", "Panda",
                   "--episodes", "1", "--seed", "2", "--learner", "ilc", "--out", str(out),
                   "--json"])
    assert status == 0
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["task"] == "TwoArmLift"
    assert summary["robots"] == ["Panda", "Panda"]
    assert summary["episodes"] == 1
    assert summary["success_rate"] == 1.0  # robosuite's own check: the pot 10 cm up
    assert summary["tilt_deg_max"] < 30.0
    assert summary["grippers"] is None  # each arm's own gripper
    assert list(summary)[:4] == ["task", "robots", "episodes", "configuration"]
    assert set(summary["internal_force_rms_N"]) == {"first", "last", "window"}
    rows = json.loads((out / "episodes.json").read_text())["episodes"]
    assert [r["episode"] for r in rows] == [1]
    assert rows[0]["held_s"] == pytest.approx(3.5, abs=0.06)  # the lift and hold
    assert printed["rows"] == rows
    if gl_available():
        assert (out / "episode1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (out / "episode1.mp4").stat().st_size > 1000


@pytest.mark.robosuite
@pytest.mark.parametrize(("argv", "message"), [
    (["TwoArmTransport"], "no skill for task 'TwoArmTransport'; tasks with a skill: "
                          + ", ".join(SKILLS)),
    (["TwoArmLift", "--learner", "hebbian"], "unknown learner 'hebbian'; valid learners: none, "
                                             "coupled, ilc"),
    (["TwoArmLift", "--episodes", "0"], "--episodes must be an integer >= 1, got 0"),
    (["TwoArmLift", "--grippers", "Robotiq140Gripper", "Hand"], "unknown gripper 'Hand'; valid "
     "grippers: default, BDGripper, FourierLeftHand, FourierRightHand, InspireLeftHand, "
     "InspireRightHand, JacoThreeFingerDexterousGripper, JacoThreeFingerGripper, PandaGripper, "
     "RethinkGripper, Robotiq140Gripper, Robotiq85Gripper, RobotiqThreeFingerDexterousGripper, "
     "RobotiqThreeFingerGripper, WipingGripper, XArm7Gripper"),
])
def test_bad_arguments_exit_2_with_one_line(argv, message, capsys):
    assert main(["robosuite", "run", *argv]) == 2
    captured = capsys.readouterr()
    assert captured.err.strip().splitlines() == [f"comotion: error: {message}"]


@pytest.mark.no_robosuite
def test_without_robosuite_the_command_says_how_to_get_it(capsys):
    assert main(["robosuite", "run", "TwoArmLift", "--episodes", "1"]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        f"comotion: error: {UNAVAILABLE_MESSAGE}"]
