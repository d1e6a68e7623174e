"""Signed skill files: under the robot's key, an edited skill (even with its checksum recomputed),
an unsigned one, one signed with another key and a signature moved to another file are refused;
``comotion skill sign`` signs in place and ``skill run --key-file`` runs only signed skills."""

from __future__ import annotations

import base64
import hashlib
import hmac
import json
import os
import secrets
import stat
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from comotion import FileFormatError, InvalidInputError
from comotion.cli import main
from comotion.dmp import DMP
from comotion.io import key_id, load_metadata, load_skill, save_skill, sign_skill
from comotion.robot import read_key

GOAL = [0.2, 0.4, 0.2]
FAR_GOAL = [3.0, 3.2, 3.0]


def _key_file(folder: Path, name: str = "robot.key") -> tuple[Path, bytes]:
    path = folder / name
    path.write_bytes(secrets.token_hex(32).encode("ascii") + b"\n")
    path.chmod(0o600)
    return path, read_key(path)


def _reach(goal=GOAL) -> DMP:
    T = np.linspace(0.0, 1.0, 201)
    Y = np.linspace([0.0, 0.1, 0.0], goal, 201)
    return DMP(3, execution_time=1.0, dt=0.005, n_weights_per_dim=10).imitate(T, Y)


def _sha256_of_content(document: dict) -> str:
    """What an editor computes to make an edited file pass the checksum."""
    canonical = {k: document[k] for k in ("version", "metadata", "content")}
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _rewrite(path: Path, document: dict) -> Path:
    document["checksum"] = _sha256_of_content(document)
    path.write_text(json.dumps(document, indent=1), encoding="utf-8")
    return path


def _move_goal(path: Path, goal) -> Path:
    document = json.loads(path.read_text(encoding="utf-8"))
    entry = document["content"]["state"]["__dict__"]["goal_y"]
    entry["__ndarray__"] = base64.b64encode(np.asarray(goal, float).tobytes()).decode("ascii")
    return _rewrite(path, document)


def _mismatch(path: Path, signed_by: bytes, loaded_with: bytes) -> str:
    return (f"skill file {path}: the signature does not match (edited, or signed with another"
            f" key: key id {key_id(signed_by)}, this key's id {key_id(loaded_with)})")


def test_a_moved_goal_with_a_recomputed_checksum_is_refused_under_the_key(tmp_path):
    _, key = _key_file(tmp_path)
    path = _move_goal(save_skill(tmp_path / "reach.json", _reach(), key=key), FAR_GOAL)
    # the checksum alone lets the edit through: the arm would reach 3 m away
    np.testing.assert_array_equal(load_skill(path).goal_y, FAR_GOAL)
    with pytest.raises(FileFormatError) as error:
        load_skill(path, key=key)
    assert str(error.value) == _mismatch(path, key, key)
    with pytest.raises(FileFormatError, match="the signature does not match"):
        load_metadata(path, key=key)


def test_signed_round_trip_and_what_the_signature_covers(tmp_path):
    _, key = _key_file(tmp_path)
    dmp = _reach()
    path = save_skill(tmp_path / "reach.json", dmp, metadata={"operator": "ana"}, key=key)
    loaded = load_skill(path, key=key)
    np.testing.assert_array_equal(loaded.open_loop()[1], dmp.open_loop()[1])
    assert load_metadata(path, key=key) == {"operator": "ana"}
    document = json.loads(path.read_text(encoding="utf-8"))
    signature = document["signature"]
    assert signature["alg"] == "HMAC-SHA256"
    assert signature["key_id"] == hashlib.sha256(key).hexdigest()[:8] == key_id(key)
    # the documented input: a context line, then the bytes the checksum is the SHA-256 of
    canonical = json.dumps({k: document[k] for k in ("version", "metadata", "content")},
                           sort_keys=True, separators=(",", ":")).encode("utf-8")
    assert hashlib.sha256(canonical).hexdigest() == document["checksum"]
    expected = hmac.new(key, b"comotion-skill signature\n" + canonical, hashlib.sha256)
    assert signature["mac"] == expected.hexdigest()
    # without a key a signed file loads as before
    np.testing.assert_array_equal(load_skill(path).goal_y, GOAL)


def test_a_signed_file_without_a_key_still_has_its_checksum_checked(tmp_path):
    _, key = _key_file(tmp_path)
    path = save_skill(tmp_path / "reach.json", _reach(), key=key)
    document = json.loads(path.read_text(encoding="utf-8"))
    document["content"]["state"]["__dict__"]["n_weights_per_dim"] = 11
    path.write_text(json.dumps(document, indent=1), encoding="utf-8")
    with pytest.raises(FileFormatError) as error:
        load_skill(path)
    assert str(error.value) == f"skill file {path} is corrupt (checksum mismatch)"


def test_another_key_is_refused_naming_both_key_ids(tmp_path):
    _, key = _key_file(tmp_path)
    _, other = _key_file(tmp_path, "other.key")
    path = save_skill(tmp_path / "reach.json", _reach(), key=key)
    with pytest.raises(FileFormatError) as error:
        load_skill(path, key=other)
    assert str(error.value) == _mismatch(path, key, other)
    assert key_id(key) != key_id(other) and key_id(other) in str(error.value)


def test_an_unsigned_file_is_refused_under_a_key(tmp_path):
    _, key = _key_file(tmp_path)
    path = save_skill(tmp_path / "reach.json", _reach())
    with pytest.raises(FileFormatError) as error:
        load_skill(path, key=key)
    assert str(error.value) == (f"skill file {path} is not signed; sign it with"
                                " `comotion skill sign`")
    sign_skill(path, key)
    np.testing.assert_array_equal(load_skill(path, key=key).goal_y, GOAL)


def test_a_signature_moved_to_another_file_is_refused(tmp_path):
    _, key = _key_file(tmp_path)
    near = save_skill(tmp_path / "near.json", _reach(), key=key)
    far = save_skill(tmp_path / "far.json", _reach(FAR_GOAL), key=key)
    document = json.loads(far.read_text(encoding="utf-8"))
    document["signature"] = json.loads(near.read_text(encoding="utf-8"))["signature"]
    _rewrite(far, document)
    with pytest.raises(FileFormatError) as error:
        load_skill(far, key=key)
    assert str(error.value) == _mismatch(far, key, key)


def test_the_class_path_and_the_version_are_signed(tmp_path):
    _, key = _key_file(tmp_path)
    path = save_skill(tmp_path / "reach.json", _reach(), key=key)
    document = json.loads(path.read_text(encoding="utf-8"))
    document["content"]["__object__"] = "comotion.dmp:TimeDMP"
    _rewrite(path, document)
    with pytest.raises(FileFormatError) as error:
        load_skill(path, key=key)
    assert str(error.value) == _mismatch(path, key, key)

    document = json.loads(save_skill(path, _reach(), key=key).read_text(encoding="utf-8"))
    document["version"], document["skill"] = 1, document.pop("content")
    document["checksum"] = hashlib.sha256(json.dumps(
        {k: document[k] for k in ("metadata", "skill")}, sort_keys=True,
        separators=(",", ":")).encode("utf-8")).hexdigest()
    path.write_text(json.dumps(document), encoding="utf-8")
    with pytest.raises(FileFormatError) as error:
        load_skill(path)
    assert str(error.value) == (f"skill file {path} is corrupt (signature: a version-1 file"
                                " cannot be signed)")


@pytest.mark.parametrize(
    ("edit", "problem"),
    [
        (lambda s: s.update(alg="HMAC-MD5"), "algorithm 'HMAC-MD5', expected 'HMAC-SHA256'"),
        (lambda s: s.update(mac=s["mac"][:-1]), "mac {mac:.60}... is not 64 lower-case hex"
                                                " digits"),
        (lambda s: s.update(key_id="AB12CD34"), "key_id 'AB12CD34' is not 8 lower-case hex"
                                                " digits"),
        (lambda s: s.update(key_id=7), "key_id 7 is not 8 lower-case hex digits"),
        (lambda s: s.pop("mac"), "['alg', 'key_id'], expected keys ['alg', 'key_id', 'mac']"),
    ],
)
def test_a_malformed_signature_is_one_line_with_or_without_a_key(tmp_path, edit, problem):
    _, key = _key_file(tmp_path)
    path = save_skill(tmp_path / "reach.json", _reach(), key=key)
    document = json.loads(path.read_text(encoding="utf-8"))
    edit(document["signature"])
    path.write_text(json.dumps(document), encoding="utf-8")
    problem = problem.format(mac=repr(document["signature"].get("mac")))
    for loaded_with in (None, key):
        with pytest.raises(FileFormatError) as error:
            load_skill(path, key=loaded_with)
        assert str(error.value) == f"skill file {path} is corrupt (signature: {problem})"


@pytest.mark.parametrize(
    ("key", "message"),
    [
        ("secret-secret-secret", "key must be bytes (see comotion.robot.read_key), got str"),
        (b"short", "key holds 5 bytes, a signing key needs at least 16"),
    ],
)
def test_a_bad_key_is_refused_before_anything_is_written(tmp_path, key, message):
    path = tmp_path / "reach.json"
    for call in (lambda: save_skill(path, _reach(), key=key), lambda: load_skill(path, key=key),
                 lambda: sign_skill(path, key)):
        with pytest.raises(InvalidInputError) as error:
            call()
        assert str(error.value) == message
    assert not path.exists()


def test_sign_refuses_a_version_1_file(tmp_path):
    _, key = _key_file(tmp_path)
    document = {"format": "comotion-skill", "version": 1, "metadata": {"__dict__": {}},
                "skill": {"__skill__": "comotion.dmp:DMP", "params": {"__dict__": {}}}}
    document["checksum"] = hashlib.sha256(json.dumps(
        {k: document[k] for k in ("metadata", "skill")}, sort_keys=True,
        separators=(",", ":")).encode("utf-8")).hexdigest()
    path = tmp_path / "old.json"
    path.write_text(json.dumps(document), encoding="utf-8")
    with pytest.raises(FileFormatError) as error:
        sign_skill(path, key)
    assert str(error.value) == (f"skill file {path} has format version 1; only version 2 files"
                                " can be signed (load it and save it again)")


@pytest.fixture(scope="module")
def signed_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("signed")
    _, key = _key_file(folder)
    path = save_skill(folder / "reach.json", _reach(), metadata={"operator": "ana"}, key=key)
    return path.read_bytes(), key


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_single_byte_change_of_the_payload_is_refused(tmp_path, signed_file, data):
    raw, key = signed_file
    original = json.loads(raw)
    begin = raw.index(b'"metadata": ') + len(b'"metadata": ')
    end = raw.index(b',\n "checksum"')
    offset = data.draw(st.integers(begin, end - 1), label="offset")
    byte = data.draw(st.integers(0, 255).filter(lambda b: b != raw[offset]), label="byte")
    edited = raw[:offset] + bytes([byte]) + raw[offset + 1:]
    path = tmp_path / "edited.json"
    try:
        document = json.loads(edited)
    except ValueError:  # not JSON, or not UTF-8: refused as corrupt
        document = None
    if document is not None:
        assume(document != original)  # whitespace for whitespace: the same skill
    if isinstance(document, dict) and {"version", "metadata", "content"} <= set(document):
        _rewrite(path, document)  # the editor also recomputes the checksum
        with pytest.raises(FileFormatError) as error:
            load_skill(path, key=key)
        assert str(error.value) == _mismatch(path, key, key)
    else:
        path.write_bytes(edited)
        with pytest.raises(FileFormatError):
            load_skill(path, key=key)


# -- the CLI: comotion skill sign, comotion skill run --key-file ------------------------------

def run_cli(capsys, *args):
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _descent_skill(path: Path) -> Path:
    T = np.arange(101) * 0.005
    s = T / 0.5
    Y = (1.0 - 0.1 * (10 * s**3 - 15 * s**4 + 6 * s**5))[:, np.newaxis]
    return save_skill(path, DMP(1, execution_time=0.5, dt=0.005,
                                n_weights_per_dim=10).imitate(T, Y))


def test_skill_sign_in_place_keeps_the_mode_and_out_leaves_the_source(capsys, tmp_path):
    key_path, key = _key_file(tmp_path)
    path = save_skill(tmp_path / "reach.json", _reach())
    path.chmod(0o640)
    status, out, err = run_cli(capsys, "skill", "sign", path, "--key-file", key_path)
    assert (status, err) == (0, "")
    assert out == f"signed {path} with key id {key_id(key)}\n"
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o640
    np.testing.assert_array_equal(load_skill(path, key=key).goal_y, GOAL)
    assert not list(tmp_path.glob(".*comotion-tmp"))

    source = save_skill(tmp_path / "source.json", _reach())
    before = source.read_bytes()
    copy = tmp_path / "signed" / "copy.json"
    status, out, _ = run_cli(capsys, "skill", "sign", source, "--key-file", key_path,
                             "--out", copy)
    assert status == 0 and out == f"signed {copy} with key id {key_id(key)}\n"
    assert source.read_bytes() == before
    load_skill(copy, key=key)


def test_skill_sign_of_a_damaged_file_is_one_line(capsys, tmp_path):
    key_path, _ = _key_file(tmp_path)
    path = save_skill(tmp_path / "reach.json", _reach())
    path.write_text(path.read_text(encoding="utf-8").replace('"n_dims": 3', '"n_dims": 4'))
    before = path.read_bytes()
    status, out, err = run_cli(capsys, "skill", "sign", path, "--key-file", key_path)
    assert (status, out) == (2, "")
    assert err == f"comotion: error: skill file {path} is corrupt (checksum mismatch)\n"
    assert path.read_bytes() == before


@pytest.mark.parametrize("case", ["unsigned", "tampered", "other key"])
def test_skill_run_with_a_key_refuses_what_is_not_signed_with_it(capsys, tmp_path, case):
    key_path, key = _key_file(tmp_path)
    _, other = _key_file(tmp_path, "other.key")
    path = _descent_skill(tmp_path / "down.json")
    if case != "unsigned":
        sign_skill(path, other if case == "other key" else key)
    if case == "tampered":
        document = json.loads(path.read_text(encoding="utf-8"))
        entry = document["content"]["state"]["__dict__"]["goal_y"]
        entry["__ndarray__"] = base64.b64encode(np.array([0.2]).tobytes()).decode("ascii")
        _rewrite(path, document)
    status, out, err = run_cli(capsys, "skill", "run", path, "--scene", "table-contact",
                               "--key-file", key_path, "--out", tmp_path / "run")
    assert (status, out) == (2, "")
    expected = (f"skill file {path} is not signed; sign it with `comotion skill sign`"
                if case == "unsigned" else _mismatch(path, other if case == "other key"
                                                     else key, key))
    assert err == f"comotion: error: {expected}\n"
    assert not (tmp_path / "run").exists()


@pytest.mark.network
def test_skill_run_with_a_key_runs_a_signed_skill_over_a_keyed_loop(capsys, tmp_path):
    key_path, _ = _key_file(tmp_path)
    path = _descent_skill(tmp_path / "down.json")
    assert run_cli(capsys, "skill", "sign", path, "--key-file", key_path)[0] == 0
    status, out, err = run_cli(capsys, "skill", "run", path, "--scene", "table-contact",
                               "--key-file", key_path, "--out", tmp_path / "run")
    assert status == 0, err
    assert out.splitlines()[0].startswith("epoch 1/1: tracking error ")
    assert (tmp_path / "run" / "run.csv").exists()


@pytest.mark.network
def test_run_skill_with_a_key_authenticates_its_loop(tmp_path, monkeypatch):
    import socket

    import comotion.robot._skill_run as skill_run
    from comotion.robot import PacketType, encode, run_skill

    servers = []

    class Watched(skill_run.RobotServer):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            servers.append(self)

    monkeypatch.setattr(skill_run, "RobotServer", Watched)
    _, key = _key_file(tmp_path)
    dmp = load_skill(sign_skill(_descent_skill(tmp_path / "down.json"), key), key=key)

    def inject(summary):  # another process's unkeyed RESET, between the epochs
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as peer:
            peer.sendto(encode(PacketType.RESET, 1, 0.0, 1, 1, np.array([0.9])),
                        servers[-1].address)

    keyed = run_skill(dmp, "table-contact", epochs=2, key=key, on_epoch=inject)
    assert keyed.server_stats.get("bad_tag", 0) >= 1 and keyed.server_stats["resets"] == 2
    plain = run_skill(dmp, "table-contact", epochs=2)
    assert plain.server_stats.get("bad_tag", 0) == 0
    assert [e.tracking_error_m for e in keyed.epochs] == [e.tracking_error_m
                                                          for e in plain.epochs]
