"""Runs out of real learning: ILC epochs of a CouplingILC run, a K trial, the robot loop's log."""

from __future__ import annotations

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from comotion import InvalidInputError
from comotion.coupling import CooperativeDMP, CouplingILC, LearnedCouplingTerm, VirtualSpring
from comotion.data import epochs_run, load_csv, loop_run, trial_run, write_run_csv, write_run_mcap
from comotion.dmp import DMP, TimeDMP
from comotion.interaction import CoupledAgents, InteractiveAgent, Spring
from comotion.sim.ideal import IdealPlant

DT = 0.01


def _wave(start, amplitude):
    T = np.arange(101) * DT
    Y = np.tile(np.asarray(start, dtype=float), (len(T), 1))
    Y[:, 1] += amplitude * np.sin(np.pi * T)
    return DMP(3, 1.0, DT, 10).imitate(T, Y, allow_final_velocity=True)


def _messages(path, topic):
    with AnyReader([path]) as bag:
        return [(t, list(bag.deserialize(raw, c.msgtype).data))
                for c, t, raw in bag.messages() if c.topic == topic]


def test_epochs_of_a_real_ilc_run_export_in_order_and_read_back(tmp_path):
    left, right = _wave([0.75, 0.4, 0.7], 0.1), _wave([0.75, -0.4, 0.7], 0.0)
    coupled = CooperativeDMP((left, right), VirtualSpring(20.0, [0.0, 0.8, 0.0]), c=0.5,
                             learned=LearnedCouplingTerm(3, 10, 1.0, left.alpha_x))
    records = CouplingILC(coupled).learn(IdealPlant(2, 3, DT), epochs=3)
    assert records[-1].rms_error < records[0].rms_error  # it learned: the export is of that
    run = epochs_run(records)
    n = len(records[0].t)
    T, learned, _ = run["ilc/learned"]
    assert len(T) == 3 * n and np.all(np.diff(T) > 0)
    np.testing.assert_allclose(np.diff(T), DT, rtol=1e-9)  # one clock, no gap between epochs
    np.testing.assert_array_equal(learned, np.concatenate([r.learned for r in records]))
    path = write_run_mcap(tmp_path / "ilc.mcap", run)
    errors = _messages(path, "/ilc/error")
    np.testing.assert_array_equal([v for _, v in sorted(errors)],
                                  np.concatenate([r.error for r in records]))
    epochs = [v[0] for _, v in sorted(_messages(path, "/ilc/epoch"))]
    assert epochs == [1.0] * n + [2.0] * n + [3.0] * n
    table = load_csv(write_run_csv(tmp_path / "ilc.csv", run))
    np.testing.assert_array_equal(table.select(["ilc/position/agent2.x"]).Y[:, 0],
                                  np.concatenate([r.position[:, 1, 0] for r in records]))


def _agent(y):
    dmp = TimeDMP(2, execution_time=100.0, dt=1.0, n_weights_per_dim=10)
    dmp.configure(start_y=[0.0, y], goal_y=[50.0, y])
    return InteractiveAgent(dmp)


def test_a_k_trial_exports_every_signal_per_agent(tmp_path):
    trial = CoupledAgents([_agent(20.0), _agent(-20.0)], Spring()).run_trial()
    run = trial_run(trial, seconds_per_unit=0.005)
    T, actual, kind = run["k/actual/agent2"]
    np.testing.assert_allclose(T, (trial.t - trial.t[0]) * 0.005)
    np.testing.assert_array_equal(actual, trial.actual[1])
    np.testing.assert_array_equal(run["k/eta"][1], trial.eta.T)
    assert kind == "array" and len(run) == 8 * 2 + 3  # no obstacle: no distance channel
    assert "k/distance" not in run
    path = write_run_mcap(tmp_path / "k.mcap", run)
    forces = [v for _, v in sorted(_messages(path, "/k/spring_force/agent1"))]
    np.testing.assert_array_equal(forces, trial.spring_force[0])
    np.testing.assert_allclose(forces, -trial.spring_force[1], atol=1e-12)  # action, reaction
    table = load_csv(write_run_csv(tmp_path / "k.csv", run))
    np.testing.assert_array_equal(table.select(["k/weights/agent1.v1"]).Y[:, 0],
                                  trial.weights[0, :, 1])


def test_loop_log_channels_and_kinds():
    n = 4
    T = np.arange(n) * 0.005
    arms = np.zeros((n, 2, 3))
    pose = np.concatenate([arms, np.tile([1.0, 0.0, 0.0, 0.0], (n, 2, 1))], axis=2)
    run = loop_run(T, command=arms, applied=arms, position=arms, force=arms, pose=pose,
                   wrench=np.zeros((n, 2, 6)), flags=np.zeros(n), session=np.ones(n))
    kinds = {name: kind for name, (_, _, kind) in run.items()}
    assert kinds["robot/command/agent1"] == "pose" and kinds["robot/force/agent2"] == "force"
    assert kinds["robot/pose/agent1"] == "pose" and kinds["robot/wrench/agent2"] == "wrench"
    assert len(run) == 4 * 2 + 2 * 2 + 2


def test_loop_run_csv_names_force_columns_by_axis_in_newtons(tmp_path):
    n = 3
    T = np.arange(n) * 0.005
    z = np.full((n, 1, 1), 0.9)
    force = np.arange(n, dtype=np.float64).reshape(n, 1, 1)
    run = loop_run(T, command=z, applied=z, position=z, force=force, axes="z")
    path = write_run_csv(tmp_path / "loop.csv", run)
    header = path.read_text().splitlines()[0].split(",")
    assert "robot/force/agent1.z [N]" in header
    table = load_csv(path)
    np.testing.assert_array_equal(table.select(["robot/force/agent1.z"]).Y[:, 0], [0, 1, 2])
    xyz = np.zeros((n, 1, 3))
    header = write_run_csv(tmp_path / "xyz.csv", loop_run(
        T, command=xyz, applied=xyz, position=xyz, force=xyz)).read_text().splitlines()[0]
    assert "robot/force/agent1.x [N],robot/force/agent1.y [N],robot/force/agent1.z [N]" in header
    with pytest.raises(InvalidInputError,
                       match=r"^axes must name the 1 commanded axes \(letters of 'xyz'\), got"
                             r" 'xy'$"):
        loop_run(T, command=z, applied=z, position=z, force=force, axes="xy")


def test_old_run_csv_files_are_still_read(tmp_path):
    old = tmp_path / "old.csv"
    old.write_text("t [s],robot/force/agent1.v0 [1]\n0.0,1.5\n0.005,2.5\n")
    table = load_csv(old)
    np.testing.assert_array_equal(table.select(["robot/force/agent1.v0"]).Y[:, 0], [1.5, 2.5])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"force": np.zeros((3, 2, 3))}, "force must have one row per sample (4), got 3"),
        ({"applied": np.zeros((4, 1, 3))},
         "applied must have shape (n, 2, 3) like command, got (4, 1, 3)"),
        ({"wrench": np.zeros((4, 2, 3))}, "wrench must have shape (n, 2, 6), got (4, 2, 3)"),
    ],
)
def test_bad_loop_logs(kwargs, message):
    arms = np.zeros((4, 2, 3))
    arguments = {"command": arms, "applied": arms, "position": arms, "force": arms, **kwargs}
    with pytest.raises(InvalidInputError) as error:
        loop_run(np.arange(4) * 0.005, **arguments)
    assert str(error.value) == message


def test_trial_run_refuses_what_is_not_a_trial():
    with pytest.raises(InvalidInputError,
                       match="^trial must be a comotion.interaction.Trial, got dict$"):
        trial_run({"t": [0.0]})
