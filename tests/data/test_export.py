"""Runs out: MCAP read back with the mcap package (its own ROS 2 decoder) and with rosbags,
message for message; CSV read back with load_csv."""

from __future__ import annotations

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from comotion import InvalidInputError
from comotion.coupling import EpochRecord
from comotion.data import epochs_run, load_csv, rollout_run, write_run_csv, write_run_mcap
from comotion.dmp import DMP

START_NS = 1_700_000_000_123_000_000


def sample_run():
    T = np.linspace(0.0, 1.0, 21)
    pose = np.column_stack([T, 2 * T, 3 * T, np.cos(T / 2), np.sin(T / 2), 0 * T, 0 * T])
    pose[:, 3:] *= 1.5  # not unit: the export renormalises
    wrench = np.column_stack([T + k for k in range(6)])
    return {
        "arm/pose": (T, pose, "pose"),
        "arm/wrench": (T, wrench, "wrench"),
        "arm/joints": (T, np.column_stack([T, -T]), "joints"),
        "dmp/state": (T, np.column_stack([T, T**2, T**3, T**4]), "array"),
    }


def _values(kind, message):
    if kind == "pose":
        p, q = message.pose.position, message.pose.orientation
        return [p.x, p.y, p.z, q.w, q.x, q.y, q.z]
    if kind == "wrench":
        f, t = message.wrench.force, message.wrench.torque
        return [f.x, f.y, f.z, t.x, t.y, t.z]
    if kind == "joints":
        return list(message.position)
    return list(message.data)


def expected_rows(run):
    rows = []
    for name, (T, values, kind) in run.items():
        values = np.array(values, dtype=float)
        if kind == "pose":
            values[:, 3:] /= np.linalg.norm(values[:, 3:], axis=1, keepdims=True)
        for t, row in zip(T, values, strict=True):
            rows.append((START_NS + round(t * 1e9), f"/{name}", kind, list(row)))
    return sorted(rows, key=lambda r: (r[0], r[1]))


def test_mcap_reads_back_with_mcap_and_rosbags_message_for_message(tmp_path):
    run = sample_run()
    path = write_run_mcap(tmp_path / "run.mcap", run, start_ns=START_NS)
    kinds = {f"/{n}": k for n, (_, _, k) in run.items()}
    expected = expected_rows(run)

    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        assert {t: s.name for t, s in schemas.items()} == {
            "/arm/pose": "geometry_msgs/msg/PoseStamped",
            "/arm/wrench": "geometry_msgs/msg/WrenchStamped",
            "/arm/joints": "sensor_msgs/msg/JointState",
            "/dmp/state": "std_msgs/msg/Float64MultiArray",
        }
        assert {s.encoding for s in schemas.values()} == {"ros2msg"}
        got = []
        for _, channel, message, decoded in reader.iter_decoded_messages():
            assert channel.message_encoding == "cdr"
            kind = kinds[channel.topic]
            if kind != "array":
                stamp = decoded.header.stamp
                assert stamp.sec * 10**9 + stamp.nanosec == message.log_time
                assert decoded.header.frame_id == "world"
            got.append((message.log_time, channel.topic, kind, _values(kind, decoded)))
    got.sort(key=lambda r: (r[0], r[1]))
    assert [g[:3] for g in got] == [e[:3] for e in expected]
    for g, e in zip(got, expected, strict=True):
        np.testing.assert_allclose(g[3], e[3], rtol=0, atol=1e-15)

    with AnyReader([path]) as bag:
        back = [(t, c.topic, kinds[c.topic],
                 _values(kinds[c.topic], bag.deserialize(raw, c.msgtype)))
                for c, t, raw in bag.messages()]
    back.sort(key=lambda r: (r[0], r[1]))
    assert [b[:3] for b in back] == [e[:3] for e in expected]
    for b, e in zip(back, expected, strict=True):
        np.testing.assert_allclose(b[3], e[3], rtol=0, atol=1e-15)


def test_mcap_replaces_the_file_atomically(tmp_path):
    path = tmp_path / "run.mcap"
    path.write_bytes(b"old")
    write_run_mcap(path, sample_run())
    assert path.read_bytes()[:8] == b"\x89MCAP0\r\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]


def test_csv_round_trip(tmp_path):
    run = sample_run()
    path = write_run_csv(tmp_path / "run.csv", run)
    demo = load_csv(path)
    assert demo.columns[:8] == ("arm/pose.x", "arm/pose.y", "arm/pose.z", "arm/pose.qw",
                                "arm/pose.qx", "arm/pose.qy", "arm/pose.qz", "arm/wrench.fx")
    assert demo.units[:3] == ("m", "m", "m") and demo.units[10] == "Nm"
    assert demo.quaternion_blocks == (3,)
    T = run["arm/pose"][0]
    np.testing.assert_array_equal(demo.T, T)
    expected = np.hstack([v for _, v, _ in run.values()])
    expected[:, 3:7] /= np.linalg.norm(expected[:, 3:7], axis=1, keepdims=True)
    np.testing.assert_array_equal(demo.Y, expected)  # repr() of floats: exact round trip


def test_dmp_rollout_adapter(tmp_path):
    T = np.linspace(0, 1, 101)
    dmp = DMP(3, dt=0.01, n_weights_per_dim=10).imitate(T, np.column_stack([T, T**2, -T]))
    run = rollout_run(*dmp.open_loop())
    assert list(run) == ["rollout"] and run["rollout"][2] == "pose"
    assert rollout_run(T, np.column_stack([T, T]))["rollout"][2] == "array"
    demo = load_csv(write_run_csv(tmp_path / "r.csv", run))
    np.testing.assert_array_equal(demo.Y, run["rollout"][1])


def _record(epoch, n=5):
    t = np.arange(n) * 0.01
    ones = np.ones((n, 2, 3)) * epoch
    return EpochRecord(epoch, t, ones, 2 * ones, 2 * ones, 3 * ones, np.ones((n, 3)),
                       np.full((n, 3), -1.0), np.zeros((n, 3)), np.full((n, 3), 0.5 * epoch),
                       1.0, 1.0)


def test_epochs_adapter_plays_epochs_in_order(tmp_path):
    run = epochs_run([_record(1), _record(2)])
    assert sorted(run) == ["ilc/command/agent1", "ilc/command/agent2", "ilc/coupling_force",
                           "ilc/epoch", "ilc/error", "ilc/learned", "ilc/position/agent1",
                           "ilc/position/agent2"]
    T, values, kind = run["ilc/learned"]
    np.testing.assert_allclose(T, np.arange(10) * 0.01)
    np.testing.assert_array_equal(values[:, 0], [0.5] * 5 + [1.0] * 5)
    assert run["ilc/position/agent1"][2] == "pose" and kind == "array"
    path = write_run_mcap(tmp_path / "ilc.mcap", run)
    with AnyReader([path]) as bag:
        assert bag.message_count == 8 * 10


@pytest.mark.parametrize(
    ("run", "message"),
    [
        ({}, "run must be a non-empty mapping of channel name -> (T, values, kind)"),
        ({"a b": ([0.0], [[1.0]], "array")},
         "channel name must be a ROS name (letters, digits, _ and /), got 'a b'"),
        ({"a": ([0.0], [[1.0]], "image")},
         "kind of channel 'a' must be one of 'pose', 'wrench', 'joints', 'force',"
         " 'array', got 'image'"),
        ({"a": ([0.0, 1.0], [[1.0] * 4] * 2, "pose")},
         "channel 'a' of kind 'pose' needs 3 or 7 values per sample, got 4"),
        ({"a": ([0.0, 1.0], [[0.0] * 7] * 2, "pose")},
         "channel 'a' must hold quaternions of non-zero norm, row 0 has norm 0"),
        ({"a": ([1.0, 0.0], [[1.0], [2.0]], "array")},
         "channel 'a': T must be strictly increasing"),
        ({"a": ([0.0, 1.0], [[1.0], [np.nan]], "array")},
         "channel 'a': Y must contain only finite values, found 1 NaN or inf"),
    ],
)
def test_bad_runs(tmp_path, run, message):
    with pytest.raises(InvalidInputError) as info:
        write_run_mcap(tmp_path / "x.mcap", run)
    assert str(info.value) == message
    assert not list(tmp_path.iterdir())


def test_csv_needs_one_clock(tmp_path):
    run = {"a": ([0.0, 1.0], [[1.0], [2.0]], "array"), "b": ([0.0, 2.0], [[1.0], [2.0]], "array")}
    with pytest.raises(InvalidInputError) as info:
        write_run_csv(tmp_path / "x.csv", run)
    assert str(info.value) == ("write_run_csv needs every channel on one clock; channel 'b' has"
                               " other times than 'a'")
