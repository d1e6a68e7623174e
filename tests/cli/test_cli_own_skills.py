"""A user's own skills end to end: pose demonstrations imitated as CartesianDMPs and run over
protocol version 2, cooperative skills built with ``skill couple`` and shown, skills moved to
another workspace (start, goal, frame) with a warning when the arm does not follow, and the trim
reported."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pytransform3d import rotations as pr

from comotion.cli import main
from comotion.dmp import DMP, CartesianDMP
from comotion.io import load_metadata, load_skill, save_skill

HOME = np.array([0.6, 0.0, 1.0])  # the table-contact arm's home, m
TOOL_DOWN = np.array([0.0, 1.0, 0.0, 0.0])  # its tool orientation (tool z along world -z)


def run_cli(capsys, *args):
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _blend(t, rest=0.3, duration=1.4):
    s = np.clip((t - rest) / duration, 0.0, 1.0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def write_pose_csv(path, turn=0.3, flip_every=7):
    """A 2 s pose demonstration at 200 Hz in mm, 0.3 s of rest at each end: the tool moves by
    (0.1, 0.1, -0.1) m and turns by ``turn`` rad about world z; every ``flip_every``-th
    quaternion has the other sign (the same orientation, as recorders write them)."""
    t = np.arange(401) * 0.005
    b = _blend(t)
    p = HOME + np.outer(b, [0.1, 0.1, -0.1])
    Q = np.array([pr.concatenate_quaternions(
        pr.quaternion_from_compact_axis_angle([0.0, 0.0, turn * v]), TOOL_DOWN) for v in b])
    Q[::flip_every] *= -1.0
    np.savetxt(path, np.column_stack([t, 1000 * p, Q]), delimiter=",",
               header="t [s],x [mm],y [mm],z [mm],qw,qx,qy,qz", comments="")
    return path


def write_reach_csv(path):
    t = np.arange(401) * 0.005
    xyz = 1000 * np.outer(_blend(t), [0.2, 0.4, 0.2])
    np.savetxt(path, np.column_stack([t, xyz]), delimiter=",",
               header="t [s],x [mm],y [mm],z [mm]", comments="")
    return path


@pytest.mark.slow
def test_a_pose_csv_is_imitated_as_a_cartesian_dmp(capsys, tmp_path):
    source = write_pose_csv(tmp_path / "pose.csv")
    skill = tmp_path / "pose.json"
    status, out, err = run_cli(capsys, "skill", "imitate", source, "--out", skill)
    assert status == 0, err
    assert out.splitlines()[0].startswith(f"wrote {skill}: CartesianDMP, 7 DOFs, ")
    dmp = load_skill(skill)
    assert isinstance(dmp, CartesianDMP)
    _, P = dmp.open_loop()
    np.testing.assert_allclose(np.linalg.norm(P[:, 3:], axis=1), 1.0, atol=1e-9)
    assert np.all(np.sum(P[1:, 3:] * P[:-1, 3:], axis=1) > 0.99)  # one hemisphere
    goal = pr.concatenate_quaternions(pr.quaternion_from_compact_axis_angle([0, 0, 0.3]),
                                      TOOL_DOWN)
    assert pr.quaternion_dist(P[-1, 3:], goal) < 2e-3  # rad
    np.testing.assert_allclose(P[-1, :3], HOME + [0.1, 0.1, -0.1], atol=1e-4)
    # an explicit choice either way
    status, _, _ = run_cli(capsys, "skill", "imitate", source, "--no-pose", "--out",
                           tmp_path / "flat.json")
    flat = load_skill(tmp_path / "flat.json")
    assert status == 0 and isinstance(flat, DMP) and flat.n_dims == 7
    status, _, err = run_cli(capsys, "skill", "imitate", write_reach_csv(tmp_path / "r.csv"),
                             "--pose", "--out", tmp_path / "bad.json")
    assert status == 2
    assert err == ("comotion: error: pose demonstrations need the columns x, y, z, qw, qx, qy,"
                   " qz (one prefix) in that order, got x, y, z\n")


def test_imitate_and_show_report_the_trim(capsys, tmp_path):
    source = write_reach_csv(tmp_path / "reach.csv")
    skill = tmp_path / "reach.json"
    status, out, _ = run_cli(capsys, "skill", "imitate", source, "--out", skill)
    assert status == 0
    trim_line = out.splitlines()[1]
    assert trim_line.startswith("trim: cut 0.")
    assert "the skill's t = 0 is t = " in trim_line
    metadata = load_metadata(skill)
    # the motion starts after 0.3 s of rest; the trim keeps the slow start of the reach
    assert 0.1 < metadata["trimmed_start_s"] <= 0.3
    status, out, _ = run_cli(capsys, "skill", "show", skill)
    (shown,) = [line for line in out.splitlines() if line.startswith("trim")]
    assert shown == (f"trim               cut {metadata['trimmed_start_s']:.3f} s before,"
                     f" {metadata['trimmed_end_s']:.3f} s after the motion: t = 0 is t ="
                     f" {metadata['trimmed_start_s']:.3f} s of the demonstration")
    status, out, _ = run_cli(capsys, "skill", "imitate", source, "--no-trim", "--out", skill)
    assert out.splitlines()[1] == ("trim: nothing cut, the skill's t = 0 is the"
                                   " demonstration's first sample")
    # compared on the demonstration's own clock, the rollout follows it (no 40 ms offset)
    dmp = load_skill(skill)
    T, Y = dmp.open_loop()
    truth = np.outer(_blend(T), [0.2, 0.4, 0.2])
    assert np.sqrt(np.mean(np.sum((Y - truth) ** 2, axis=1))) < 1e-3


def _pose_pair(tmp_path):
    T = np.arange(0.0, 2.0 + 1e-9, 0.005)
    b = 10 * (T / 2) ** 3 - 15 * (T / 2) ** 4 + 6 * (T / 2) ** 5
    q = np.array([np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0])
    paths = []
    for name, y in (("left", 0.4), ("right", -0.4)):
        Y = np.c_[np.outer(b, [0.0, 0.0, 0.1]) + [0.75, y, 0.7], np.tile(q, (len(T), 1))]
        dmp = CartesianDMP(2.0, 0.005, 20).imitate(T, Y, end_at_goal=True)
        paths.append(save_skill(tmp_path / f"{name}.json", dmp))
    return paths


def test_couple_builds_a_cooperative_skill_and_show_describes_it(capsys, tmp_path):
    import imageio.v3 as iio

    from comotion.coupling import (
        CooperativeDMP,
        CooperativePoseDMP,
        CouplingILC,
        MeasuredForce,
        PoseSpring,
        VirtualSpring,
        couple,
    )

    left, right = _pose_pair(tmp_path)
    coop = tmp_path / "coop.json"
    status, out, err = run_cli(capsys, "skill", "couple", left, right, "--coupling",
                               "measured-force", "--c", 0.002, "--leader-follower", "0,1",
                               "--out", coop)
    assert status == 0, err
    assert out == (f"wrote {coop}: CouplingILC of a CooperativePoseDMP, MeasuredForce"
                   " coupling\n")
    learner = load_skill(coop)
    assert isinstance(learner, CouplingILC) and isinstance(learner.coupled, CooperativePoseDMP)
    assert isinstance(learner.coupled.source, MeasuredForce)
    assert learner.coupled.leader_follower == (0.0, 1.0)
    status, out, err = run_cli(capsys, "skill", "show", coop, "--plot", tmp_path / "coop.png")
    assert status == 0, err
    lines = out.splitlines()
    assert lines[0] == "kind               CouplingILC of a CooperativePoseDMP"
    assert lines[1] == "ilc                Q 0.99, L 1, 0 epochs learned"
    assert lines[2] == "coupling           MeasuredForce n_agents 2, n_dims 6"
    assert "agent 1" in lines and "agent 2" in lines and len(lines) <= 30
    assert lines[-1] == f"wrote {tmp_path / 'coop.png'}"
    picture = iio.imread(tmp_path / "coop.png")
    assert picture.ndim == 3 and picture.shape[0] > 400  # two agents and the learned term
    status, out, _ = run_cli(capsys, "skill", "show", coop, "--json")
    assert json.loads(out)["coupled"]["agents"][1]["start"][:3] == [0.75, -0.4, 0.7]

    # the Python equivalent, for position skills and springs
    dmps = [DMP(3, 1.0, 0.01).imitate(np.linspace(0, 1, 101),
                                      np.c_[np.linspace(0, 1, 101), np.full(101, y),
                                            np.zeros(101)]) for y in (0.4, -0.4)]
    spring = couple(*dmps, coupling="spring", stiffness=100.0)
    assert isinstance(spring.coupled, CooperativeDMP)
    assert isinstance(spring.coupled.source, VirtualSpring)
    np.testing.assert_allclose(spring.coupled.source.desired_distance, [0.0, 0.8, 0.0])
    pose_spring = couple(load_skill(left), load_skill(right), coupling="spring",
                         stiffness=200.0)
    assert isinstance(pose_spring.coupled.source, PoseSpring)
    status, _, err = run_cli(capsys, "skill", "couple", left, right, "--coupling", "spring",
                             "--out", tmp_path / "x.json")
    assert status == 2 and err == ("comotion: error: stiffness must be given for a spring"
                                   " coupling, N/m\n")
    status, _, err = run_cli(capsys, "skill", "couple", left, right, "--coupling", "glue",
                             "--out", tmp_path / "x.json")
    assert status == 2 and err.startswith("comotion: error: coupling must be one of ")


def test_show_describes_a_dmp_and_refuses_nothing(capsys, tmp_path):
    dmp = DMP(2, 1.0, 0.01).imitate(np.linspace(0, 1, 101),
                                    np.c_[np.linspace(0, 1, 101), np.zeros(101)])
    skill = save_skill(tmp_path / "plain.json", dmp)
    status, out, _ = run_cli(capsys, "skill", "show", skill)
    assert status == 0 and out.splitlines()[0] == "kind               DMP"
    status, out, _ = run_cli(capsys, "skill", "show", save_skill(tmp_path / "b.json",
                                                                  {"a": dmp, "b": dmp}))
    assert status == 0 and out == "bundle of 2: a (DMP), b (DMP)\n"
    from comotion.coupling import LearnedCouplingTerm
    from comotion.dmp import TimeDMP

    timed = save_skill(tmp_path / "time.json", TimeDMP(1, 1.0, 0.01))
    status, out, _ = run_cli(capsys, "skill", "show", timed, "--plot", tmp_path / "t.png")
    assert status == 0 and out.splitlines()[0] == "kind               TimeDMP"
    assert (tmp_path / "t.png").stat().st_size > 0
    term = save_skill(tmp_path / "term.json", LearnedCouplingTerm(2))
    status, out, _ = run_cli(capsys, "skill", "show", term)
    assert status == 0 and out.splitlines()[0] == "kind               LearnedCouplingTerm"
    status, _, err = run_cli(capsys, "skill", "show", term, "--plot", tmp_path / "x.png")
    assert status == 2 and err == ("comotion: error: skill must hold a DMP, CartesianDMP,"
                                   " TimeDMP or cooperative skill to plot, got"
                                   " LearnedCouplingTerm\n")


@pytest.mark.network
def test_skill_run_moves_a_skill_and_warns_when_the_arm_does_not_follow(capsys, tmp_path):
    source = write_reach_csv(tmp_path / "reach.csv")
    skill = tmp_path / "reach.json"
    assert run_cli(capsys, "skill", "imitate", source, "--out", skill)[0] == 0
    # the reach of 0.2, 0.4, 0.2 m from the origin, moved into the table's workspace
    moved = ["--start", "0.5,0.25,0.9", "--goal", "0.7,0.05,1.0"]
    status, out, err = run_cli(capsys, "skill", "run", skill, "--scene", "table-contact",
                               *moved, "--out", tmp_path / "shape")
    assert status == 0 and err == ""
    tracking_mm = float(out.split("tracking error ")[1].split(" mm")[0])
    assert 0.0 < tracking_mm < 5.0
    status, out, err = run_cli(capsys, "skill", "run", skill, "--scene", "table-contact",
                               *moved, "--max-tracking-error", tracking_mm / 2000,
                               "--out", tmp_path / "tight")
    assert status == 0
    assert err == (f"comotion: warning: epoch 1: tracking error {tracking_mm:.1f} mm RMS"
                   f" exceeds the bound of {tracking_mm / 2:.3g} mm: the arm did not follow the"
                   " skill (clamped by the safety limits or the workspace, or out of reach);"
                   " move the skill into the workspace (start, goal, frame)\n")
    # as learned (G1's form), the moved reach first goes 0.4 m the wrong way in y: out of the
    # workspace, which the server refuses
    status, out, err = run_cli(capsys, "skill", "run", skill, "--scene", "table-contact",
                               *moved, "--scaling", "none", "--out", tmp_path / "none")
    assert status == 2
    assert "outside the table-contact workspace" in err


@pytest.mark.network
def test_skill_run_runs_a_pose_skill_over_protocol_version_2(tmp_path):
    from comotion.data import imitate_demonstration, load_demonstration
    from comotion.robot import run_skill

    dmp = imitate_demonstration(load_demonstration(write_pose_csv(tmp_path / "pose.csv")))
    frame = np.r_[0.02, -0.05, 0.0, pr.quaternion_from_compact_axis_angle([0.0, 0.0, 0.2])]
    result = run_skill(dmp, "table-contact", frame=frame)
    (summary,) = result.epochs
    assert summary.tracking_error_m < 0.005 and not summary.tracking_exceeded
    T, poses, kind = result.loop["robot/pose/agent1"]
    assert kind == "pose" and poses.shape[1] == 7
    # the tool ends at the goal pose, moved into the frame: turned 0.3 + 0.2 rad about z
    goal = pr.concatenate_quaternions(pr.quaternion_from_compact_axis_angle([0, 0, 0.5]),
                                      TOOL_DOWN)
    assert pr.quaternion_dist(poses[-1, 3:], goal) < 0.05
    R = pr.matrix_from_compact_axis_angle([0.0, 0.0, 0.2])
    np.testing.assert_allclose(poses[-1, :3], R @ (HOME + [0.1, 0.1, -0.1]) + frame[:3],
                               atol=5e-3)


@pytest.mark.network
def test_skill_run_runs_a_coupled_pose_skill(capsys, tmp_path):
    left, right = _pose_pair(tmp_path)
    coop = tmp_path / "coop.json"
    assert run_cli(capsys, "skill", "couple", left, right, "--c", 0.002, "--out", coop)[0] == 0
    status, out, err = run_cli(capsys, "skill", "run", coop, "--scene", "stick", "--out",
                               tmp_path / "run")
    assert status == 0, err
    tracking_mm = float(out.split("tracking error ")[1].split(" mm")[0])
    assert tracking_mm < 5.0
    status, _, err = run_cli(capsys, "skill", "run", coop, "--scene", "stick", "--goal",
                             "1,2,3", "--out", tmp_path / "run")
    assert status == 2
    assert err == ("comotion: error: start, goal and frame move a DMP or CartesianDMP skill;"
                   " move the agents' skills of a CouplingILC before coupling them (comotion"
                   " skill couple)\n")
