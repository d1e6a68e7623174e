"""``comotion skill``: imitate from real files, show, roll out to CSV and MCAP; one-line errors."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from comotion.cli import main
from comotion.data import load_csv

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "data"))
from recordings import demo_clock, noisy_pose, pose_topic, true_pose, write_bag


def run_cli(capsys, *args):
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.fixture
def pose_bag(tmp_path):
    T = demo_clock()
    noisy = noisy_pose(true_pose(T), np.random.default_rng(7))
    return write_bag(tmp_path / "demo", "mcap", {"/arm/pose": pose_topic(T, noisy)})


def test_imitate_show_rollout_from_a_bag(capsys, tmp_path, pose_bag):
    skill = tmp_path / "reach.json"
    status, out, err = run_cli(capsys, "skill", "imitate", pose_bag, "--topic", "/arm/pose",
                               "--weights", 25, "--out", skill, "--json")
    assert status == 0, err
    summary = json.loads(out)
    assert summary["n_dims"] == 7 and summary["n_weights_per_dim"] == 25
    assert 1.9 < summary["execution_time"] < 2.1  # the 2 s reach without the rest around it

    status, out, _ = run_cli(capsys, "skill", "show", skill, "--json")
    shown = json.loads(out)
    # a pose topic is a pose demonstration: imitated as a CartesianDMP
    assert shown["kind"] == "CartesianDMP" and shown["columns"][0] == "arm/pose.x"
    truth = true_pose(np.array([0.0, 10.0]))
    np.testing.assert_allclose(shown["start"][:3], truth[0, :3], atol=3e-3)
    np.testing.assert_allclose(shown["goal"][:3], truth[1, :3], atol=3e-3)
    assert np.array(shown["weights"]).shape == (6, 25)
    status, out, _ = run_cli(capsys, "skill", "show", skill)
    assert status == 0 and out.splitlines()[0] == "kind               CartesianDMP"

    goal = "0.7,0.1,0.4," + ",".join(str(v) for v in shown["goal"][3:])
    mcap = tmp_path / "rollout.mcap"
    status, out, _ = run_cli(capsys, "skill", "rollout", skill, "--goal", goal,
                             "--execution-time", 4, "--out", mcap)
    assert status == 0 and out.startswith(f"wrote {mcap}: ")
    with AnyReader([mcap]) as bag:
        (connection,) = bag.connections
        assert connection.topic == "/rollout"
        assert connection.msgtype == "geometry_msgs/msg/PoseStamped"
        poses = [bag.deserialize(raw, connection.msgtype).pose for _, _, raw in bag.messages()]
    end = poses[-1]
    np.testing.assert_allclose([end.position.x, end.position.y, end.position.z],
                               [0.7, 0.1, 0.4], atol=2e-3)
    assert len(poses) == round(4 / shown["dt"]) + 1
    # the exported run is itself a demonstration comotion can imitate
    again = tmp_path / "again.json"
    assert run_cli(capsys, "skill", "imitate", mcap, "--topic", "/rollout", "--no-trim",
                   "--out", again)[0] == 0
    shown_again = json.loads(run_cli(capsys, "skill", "show", again, "--json")[1])
    np.testing.assert_allclose(shown_again["goal"][:3], [0.7, 0.1, 0.4], atol=2e-3)
    assert shown_again["execution_time"] == pytest.approx(4.0)

    csv = tmp_path / "rollout.csv"
    assert run_cli(capsys, "skill", "rollout", skill, "--out", csv)[0] == 0
    rolled = load_csv(csv)
    assert rolled.columns[0] == "rollout.x" and rolled.quaternion_blocks == (3,)
    np.testing.assert_allclose(rolled.Y[-1, :3], shown["goal"][:3], atol=2e-3)


def test_imitate_a_csv_with_units(capsys, tmp_path):
    T = demo_clock()
    Y = true_pose(T)[:, :3] * 1000.0
    path = tmp_path / "demo.csv"
    lines = ["t [s],x [mm],y [mm],z [mm]"] + [f"{t},{a},{b},{c}" for t, (a, b, c) in
                                                zip(T, Y, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    skill = tmp_path / "s.json"
    status, _, err = run_cli(capsys, "skill", "imitate", path, "--columns", "x,z",
                             "--smooth", "butterworth", "--no-trim", "--out", skill)
    assert status == 0, err
    shown = json.loads(run_cli(capsys, "skill", "show", skill, "--json")[1])
    assert shown["columns"] == ["x", "z"] and shown["units"] == ["m", "m"]
    np.testing.assert_allclose(shown["goal"], [0.6, 0.5], atol=1e-6)


def _bad_csv(tmp_path):
    path = tmp_path / "dup.csv"
    path.write_text("t [s],x [m]\n0,1\n0.1,2\n0.1,3\n")
    return path


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (lambda tmp, bag: ("skill", "imitate", bag, "--topic", "/hand", "--out", tmp / "s.json"),
         lambda tmp, bag: f"comotion: error: bag {bag} has no topic '/hand'; it has: /arm/pose"
                          " (geometry_msgs/msg/PoseStamped)"),
        (lambda tmp, bag: ("skill", "imitate", bag, "--out", tmp / "s.json"),
         lambda tmp, bag: f"comotion: error: topics must name at least one topic of the bag {bag}"),
        (lambda tmp, bag: ("skill", "imitate", _bad_csv(tmp), "--out", tmp / "s.json"),
         lambda tmp, bag: f"comotion: error: CSV file {tmp / 'dup.csv'} line 4: time stamp 0.1 s"
                          " repeats 0.1 s; time must be strictly increasing"),
        (lambda tmp, bag: ("skill", "imitate", bag, "--topic", "/arm/pose", "--smooth", "median",
                           "--out", tmp / "s.json"),
         lambda tmp, bag: "comotion: error: method must be one of 'savgol', 'butterworth',"
                          " 'none', got 'median'"),
        (lambda tmp, bag: ("skill", "show", tmp / "none.json"),
         lambda tmp, bag: f"comotion: error: skill file {tmp / 'none.json'} does not exist"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, pose_bag, args, expected):
    status, _, err = run_cli(capsys, *args(tmp_path, pose_bag))
    assert status == 2
    assert err == expected(tmp_path, pose_bag) + "\n"
    assert not (tmp_path / "s.json").exists()


def test_bad_rollout_arguments(capsys, tmp_path, pose_bag):
    skill = tmp_path / "s.json"
    assert run_cli(capsys, "skill", "imitate", pose_bag, "--topic", "/arm/pose", "--out",
                   skill)[0] == 0
    cases = [
        (("--out", tmp_path / "r.txt"), "--out must end in .csv or .mcap, got 'r.txt'"),
        (("--goal", "1,2", "--out", tmp_path / "r.csv"),
         "goal_y must have shape (7,), got (2,)"),
        (("--goal", "1,a", "--out", tmp_path / "r.csv"),
         "--goal must be a comma-separated list of numbers, got '1,a'"),
        (("--execution-time", "-1", "--out", tmp_path / "r.csv"),
         "--execution-time must be a number > 0, got -1.0"),
    ]
    for extra, message in cases:
        status, _, err = run_cli(capsys, "skill", "rollout", skill, *extra)
        assert (status, err) == (2, f"comotion: error: {message}\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo", "s.json"]


# -- skill run: a saved skill in a MuJoCo scene through the robot loop -----------------------

def _descent(start, end, duration, dt=0.005):
    T = np.arange(int(round(duration / dt)) + 1) * dt
    s = T / duration
    return T, (start + (end - start) * (10 * s**3 - 15 * s**4 + 6 * s**5))[:, np.newaxis]


def _dmp_skill(path, duration=0.5):
    from comotion.dmp import DMP
    from comotion.io import save_skill

    T, Y = _descent(1.0, 0.9, duration)
    dmp = DMP(1, execution_time=duration, dt=0.005, n_weights_per_dim=10).imitate(T, Y)
    return save_skill(path, dmp)


def _ilc_skill(path):
    """A short table-contact skill: down onto the table (top at 0.665 m), press with 10 N.

    G-fig5-physics in 1 s instead of 5 s: c is scaled down with tau (it acts on dy/dt = (z +
    C) / tau), c2 likewise."""
    from comotion.coupling import CooperativeDMP, CouplingILC, LearnedCouplingTerm, MeasuredForce
    from comotion.dmp import DMP
    from comotion.io import save_skill

    T, Y = _descent(0.75, 0.62, 1.0)
    dmp = DMP(1, execution_time=1.0, dt=0.005, n_weights_per_dim=15).imitate(T, Y)
    learned = LearnedCouplingTerm(1, 15, 1.5, dmp.alpha_x, multiply_by_phase=False)
    coupled = CooperativeDMP(dmp, MeasuredForce(1, 1), c=0.01, c2=0.06, learned=learned,
                             desired_force=[10.0], contact_threshold=3.0, epoch_time=1.5)
    return save_skill(path, CouplingILC(coupled, q=0.99, l=1.0))


@pytest.mark.network
def test_skill_run_of_a_dmp_writes_run_and_media(capsys, tmp_path):
    import imageio.v3 as iio
    from rosbags.highlevel import AnyReader

    from comotion.render import gl_available

    skill = _dmp_skill(tmp_path / "down.json")
    out = tmp_path / "run"
    status, text, err = run_cli(capsys, "skill", "run", skill, "--scene", "table-contact",
                                "--epochs", 2, "--out", out)
    assert status == 0, err
    lines = text.splitlines()
    assert [line.split(":")[0] for line in lines[:2]] == ["epoch 1/2", "epoch 2/2"]
    assert all(" mm RMS, force " in line and line.endswith(" N RMS") for line in lines[:2])
    assert lines[0].split(":")[1] == lines[1].split(":")[1]  # a DMP alone repeats exactly
    periods = 2 * 100  # 0.5 s at 5 ms per epoch, after each reset
    with AnyReader([out / "run.mcap"]) as bag:
        counts = {c.topic: c.msgcount for c in bag.connections}
    assert counts["/robot/command/agent1"] == counts["/robot/wrench/agent1"] == periods
    table = load_csv(out / "run.csv")
    assert len(table.T) == periods
    np.testing.assert_allclose(table.select(["robot/command/agent1.v0"]).Y[-1], [0.9], atol=1e-3)
    if not gl_available():
        assert lines[2].startswith("no pictures or video: no GL backend: install ")
        return
    keyframes = iio.imread(out / "keyframes.png")
    assert keyframes.shape == (2 * 240 + 4, 4 * 320 + 3 * 4, 3)  # 2 epochs x 4 frames
    video = iio.imread(out / "last_epoch.webm", index=None)
    every = round(1 / (25.0 * 0.005))  # control periods per video frame
    assert video.shape == (len(range(0, 101, every)), 240, 320, 3)


@pytest.mark.network
def test_skill_run_of_an_ilc_learns_the_coupling(capsys, tmp_path):
    from rosbags.highlevel import AnyReader

    from comotion.io import load_skill

    skill = _ilc_skill(tmp_path / "press.json")
    out = tmp_path / "press"
    status, text, err = run_cli(capsys, "skill", "run", skill, "--scene", "table-contact",
                                "--epochs", 2, "--out", out)
    assert status == 0, err
    lines = text.splitlines()
    assert [line.split(":")[0] for line in lines[:2]] == ["epoch 1/2", "epoch 2/2"]
    samples = int(round(1.5 / 0.005)) + 1
    with AnyReader([out / "run.mcap"]) as bag:
        counts = {c.topic: c.msgcount for c in bag.connections}
        series = {topic: [] for topic in ("/ilc/learned", "/robot/force/agent1")}
        for c, t, raw in bag.messages():
            if c.topic in series:
                series[c.topic].append((t, bag.deserialize(raw, c.msgtype).data[0]))
    assert counts["/robot/command/agent1"] == 2 * (samples - 1)
    assert counts["/ilc/learned"] == counts["/ilc/epoch"] == 2 * samples
    learned = np.array([v for _, v in sorted(series["/ilc/learned"])])
    assert np.all(learned[:samples] == 0.0) and np.any(learned[samples:] != 0.0)
    # the last 0.25 s of each epoch: ILC brings the pressing force closer to the 10 N wanted
    force = np.array([v for _, v in sorted(series["/robot/force/agent1"])])
    end = [force[:samples - 1][-50:].mean(), force[samples - 1:][-50:].mean()]
    assert end[0] > 3.0  # in contact
    assert abs(end[1] - 10.0) < abs(end[0] - 10.0)
    assert load_skill(skill).n_epochs_ == 0  # the skill file is not changed


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scene", "garage"], "unknown scene 'garage'; known scenes: bar, kitchen,"
                                " kitchen-hand, lid, obstacles, stick, table-contact"),
        (["--scene", "table-contact", "--epochs", "0"], "epochs must be"),
        (["--scene", "stick"], "skill must be a DMP with 3 dimensions"),
    ],
)
def test_skill_run_bad_input_is_one_line(capsys, tmp_path, args, message):
    skill = _dmp_skill(tmp_path / "down.json")
    if args[1] == "stick":
        args = [*args, "--axes", "xyz"]
    status, _, err = run_cli(capsys, "skill", "run", skill, *args, "--out", tmp_path / "o")
    assert status == 2
    assert err.startswith(f"comotion: error: {message}") and err.count("\n") == 1


def test_skill_run_refuses_a_skill_that_cannot_run(capsys, tmp_path):
    from comotion.coupling import LearnedCouplingTerm
    from comotion.io import save_skill

    skill = save_skill(tmp_path / "term.json", LearnedCouplingTerm(1))
    status, _, err = run_cli(capsys, "skill", "run", skill, "--scene", "table-contact")
    assert status == 2
    assert err == ("comotion: error: skill must be a DMP, a CartesianDMP or a CouplingILC (or a"
                   " bundle holding"
                   " one), got LearnedCouplingTerm\n")
