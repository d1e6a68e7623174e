"""Recordings that survive a crash, bounded memory, no leftovers, and write errors that name
the file: the session recording is streamed to MCAP while the session runs."""

from __future__ import annotations

import io
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import NonSeekingReader, make_reader

from comotion.data import rollout_run, write_run_mcap
from comotion.robot import SessionRecorder, UdpPlant
from comotion.sim import Measurement

ROOT = Path(__file__).resolve().parents[2]


def _measurement(k: int) -> Measurement:
    position = np.array([[0.9 - 1e-5 * k]])
    return Measurement(t=k * 0.005, position=position, force=np.array([[0.1 * k]]),
                       extra={"position_3d": np.array([[0.4, 0.0, position[0, 0]]]),
                              "orientation": np.array([[1.0, 0.0, 0.0, 0.0]]),
                              "force_3d": np.zeros((1, 3)), "torque_3d": np.zeros((1, 3))})


def _scan(path: Path) -> dict[str, list[int]]:
    """Log times per topic of whatever complete chunks the file holds (read up to its end)."""
    times: dict[str, list[int]] = {}
    with path.open("rb") as handle:
        reader = NonSeekingReader(handle, validate_crcs=True)
        try:
            for _, channel, message in reader.iter_messages(log_time_order=False):
                times.setdefault(channel.topic, []).append(message.log_time)
        except Exception as error:  # the end of an unfinished file
            if type(error).__name__ not in ("EndOfFile", "error"):
                raise
    return times


def _free_port() -> int:
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    return port


@pytest.mark.slow
@pytest.mark.network
def test_a_recording_survives_kill_9_of_the_server_ten_seconds_into_a_session(tmp_path):
    path = tmp_path / "session.mcap"
    port = _free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "comotion.cli", "sim", "serve", "--scene", "table-contact",
         "--axes", "z", "--port", str(port), "--mode", "realtime", "--record", str(path)],
        stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    try:
        assert "serving scene" in server.stderr.readline()
        client = UdpPlant(port, n_agents=1, n_dims=1, dt=0.005, mode="realtime",
                          reset_timeout_s=5.0, state_timeout_s=5.0)
        acked: list[float] = []  # wall time of each answered command
        try:
            client.reset([[0.9]])
            started = time.monotonic()
            while time.monotonic() - started < 10.0:  # the server paces the session at 200 Hz
                elapsed = time.monotonic() - started
                client.step([[0.9 - 0.05 * min(1.0, elapsed / 5.0)]])
                acked.append(time.monotonic())
            killed_at = time.monotonic()
            server.send_signal(signal.SIGKILL)
            server.wait(10)
        finally:
            client.close()
    finally:
        if server.poll() is None:
            server.kill()
        server.stderr.close()
    times = _scan(path)
    command = times["/robot/command/agent1"]
    recorded_s = (max(command) - min(command)) / 1e9 + 0.005
    answered_a_second_before = sum(1 for t in acked if t <= killed_at - 1.0)
    # a session of seconds was recorded (a loaded machine serves fewer than the 2000 periods
    # of the 10 s, so the periods are counted, not timed)
    assert answered_a_second_before >= 1000
    assert len(command) >= answered_a_second_before  # at most the last second is lost
    assert recorded_s >= answered_a_second_before * 0.005 - 1e-9
    np.testing.assert_array_equal(np.diff(command), 5_000_000)  # no period missing inside
    assert set(times) >= {"/robot/position/agent1", "/robot/wrench/agent1", "/robot/flags"}


def test_the_file_holds_the_flushed_periods_while_the_session_still_runs(tmp_path):
    path = tmp_path / "live.mcap"
    recorder = SessionRecorder(path, dt=0.005, flush_s=0.05)
    recorder.reset()
    for k in range(50):
        recorder.period(np.array([[0.9]]), np.array([[0.9]]), _measurement(k), 0)
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and len(_scan(path).get("/robot/force/agent1", [])) < 50:
        time.sleep(0.05)
    assert len(_scan(path)["/robot/force/agent1"]) == 50  # before write(): as after a crash
    assert recorder.write() == path
    with path.open("rb") as handle:
        summary = make_reader(handle, validate_crcs=True).get_summary()
    assert summary is not None and summary.statistics.message_count == 50 * 8


def test_pending_periods_are_bounded_while_the_writer_is_slow(tmp_path, monkeypatch):
    from comotion.data import McapRunWriter

    original = McapRunWriter.write
    sizes = []

    def slow(self, run):
        time.sleep(0.01)
        original(self, run)

    monkeypatch.setattr(McapRunWriter, "write", slow)
    recorder = SessionRecorder(tmp_path / "slow.mcap", dt=0.005, flush_s=0.01, max_pending=4)
    for k in range(40):
        recorder.period(np.array([[0.9]]), np.array([[0.9]]), _measurement(k), 0)
        sizes.append(len(recorder._rows))
    recorder.write()
    assert max(sizes) <= 4
    assert recorder.n_periods + recorder.dropped == 40
    assert len(_scan(tmp_path / "slow.mcap")["/robot/command/agent1"]) == recorder.n_periods


def test_a_stalled_writer_drops_and_counts_periods_instead_of_stalling_the_loop(tmp_path,
                                                                                 monkeypatch):
    import threading

    from comotion.data import McapRunWriter

    original, release = McapRunWriter.write, threading.Event()

    def stalled(self, run):
        release.wait(30.0)
        original(self, run)

    monkeypatch.setattr(McapRunWriter, "write", stalled)
    recorder = SessionRecorder(tmp_path / "stalled.mcap", dt=0.005, flush_s=0.01, max_pending=4)
    for k in range(40):  # returns although the writer does not move
        recorder.period(np.array([[0.9]]), np.array([[0.9]]), _measurement(k), 0)
    assert recorder.dropped >= 40 - 2 * 4
    release.set()
    recorder.write()
    assert recorder.n_periods + recorder.dropped == 40


_KILLED_WRITER = """
import os, sys, time
import numpy as np
from comotion.data import rollout_run, write_run_mcap

def hang(*args):
    print("writing", flush=True)
    time.sleep(60)

os.replace = hang  # killed while the finished file waits to be moved into place
T = np.arange(2000) * 0.005
write_run_mcap(sys.argv[1], rollout_run(T, np.column_stack([T, T, T])))
"""


def test_a_write_killed_midway_leaves_nothing_after_the_next_write(tmp_path):
    target = tmp_path / "run.mcap"
    child = subprocess.Popen([sys.executable, "-c", _KILLED_WRITER, str(target)],
                             stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline() == "writing\n"
        child.send_signal(signal.SIGKILL)
        child.wait(10)
    finally:
        if child.poll() is None:
            child.kill()
        child.stdout.close()
    T = np.arange(3) * 0.005
    write_run_mcap(target, rollout_run(T, np.zeros((3, 3))))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]


def _limited(script: str, *args: str, limit: int = 40_000) -> subprocess.CompletedProcess[str]:
    """Run a python script with a file size limit (writes beyond it fail with EFBIG)."""
    import resource

    def limit_size() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return subprocess.run([sys.executable, "-c", script, *args], capture_output=True, text=True,
                          preexec_fn=limit_size, timeout=120, cwd=ROOT)


def test_a_file_too_large_is_one_error_line_naming_the_file(tmp_path, tmp_path_factory):
    from comotion.dmp import DMP
    from comotion.io import save_skill

    T = np.arange(201) * 0.005
    dmp = DMP(3, dt=0.005, n_weights_per_dim=10).imitate(T, np.column_stack([T, T, T]))
    save_skill(tmp_path / "reach.json", dmp)
    cli = "import sys; from comotion.cli import main; sys.exit(main(sys.argv[1:]))"
    # the same rollout without a limit first: numba's cache, written on a first compile, would
    # also fail beyond the limit (with numba's own error, which names no file)
    warm = tmp_path_factory.mktemp("warm")
    subprocess.run([sys.executable, "-c", cli, "skill", "rollout", str(tmp_path / "reach.json"),
                    "--out", str(warm / "small.mcap"), "--execution-time", "1"],
                   check=True, capture_output=True, timeout=120, cwd=ROOT)
    out = tmp_path / "big.mcap"
    done = _limited(cli, "skill", "rollout", str(tmp_path / "reach.json"), "--out", str(out),
                    "--execution-time", "200")
    assert (done.returncode, done.stderr) == (2, f"comotion: error: File too large: {out}\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["reach.json"]


_LIMITED_RECORDER = """
import sys
import numpy as np
from comotion.robot import SessionRecorder
from comotion.sim import Measurement

recorder = SessionRecorder(sys.argv[1], dt=0.005, flush_s=0.01, max_pending=20_000)
m = Measurement(t=0.0, position=np.ones((2, 3)), force=np.ones((2, 3)))
for k in range(20000):
    recorder.period(m.position, m.position, m, k)  # never waits on a writer that stopped
try:
    recorder.write()
except OSError as error:
    print(f"{error.strerror}: {error.filename}; recorded {recorder.n_periods}")
"""


def test_a_recording_that_hits_the_size_limit_stops_with_the_file_named(tmp_path):
    path = tmp_path / "session.mcap"
    done = _limited(_LIMITED_RECORDER, str(path))
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"File too large: {path}; recorded ")
    assert f"recording stopped: cannot write {path}: File too large" in done.stderr
    assert 0 < os.path.getsize(path) <= 40_000


def test_mcap_stream_encoding_matches_rosbags_serialisation():
    from rosbags.typesys import Stores, get_typestore

    from comotion.data import MESSAGE_OF_KIND, McapRunWriter

    rng = np.random.default_rng(3)
    T = np.sort(rng.uniform(0.0, 5.0, 6))
    q = rng.normal(size=(6, 4))
    run = {"p3": (T, rng.normal(size=(6, 3)), "pose"),
           "p7": (T, np.hstack([rng.normal(size=(6, 3)), q / np.linalg.norm(q, axis=1)[:, None]]),
                  "pose"),
           "w": (T, rng.normal(size=(6, 6)), "wrench"), "a": (T, rng.normal(size=(6, 5)), "array"),
           "j": (T, rng.normal(size=(6, 2)), "joints")}
    buffer = io.BytesIO()
    writer = McapRunWriter(buffer, start_ns=7)
    writer.write(run)
    writer.close()
    store = get_typestore(Stores.ROS2_HUMBLE)
    buffer.seek(0)
    reader = make_reader(buffer, validate_crcs=True)
    got = {}
    for schema, channel, message in reader.iter_messages():
        decoded = store.deserialize_cdr(message.data, schema.name)
        got.setdefault(channel.topic, []).append(decoded)
        assert store.serialize_cdr(decoded, schema.name).tobytes() == message.data
    for name, (_, _, kind) in run.items():
        messages = got[f"/{name}"]
        assert len(messages) == 6 and messages[0].__msgtype__ == MESSAGE_OF_KIND[kind]
    pose = [[m.pose.position.x, m.pose.orientation.w, m.pose.orientation.x] for m in got["/p7"]]
    np.testing.assert_allclose(pose, run["p7"][1][:, [0, 3, 4]], rtol=0, atol=1e-15)
    np.testing.assert_array_equal([m.data for m in got["/a"]], run["a"][1])
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got["/w"]]
    np.testing.assert_array_equal(stamps, 7 + np.round(T * 1e9).astype(np.int64))


def test_recorder_threads_do_not_outlive_write(tmp_path):
    recorder = SessionRecorder(tmp_path / "t.mcap", dt=0.005)
    recorder.period(np.array([[0.9]]), np.array([[0.9]]), _measurement(0), 0)
    recorder.write()
    assert not any(t.name == "comotion-recorder" for t in threading.enumerate())
