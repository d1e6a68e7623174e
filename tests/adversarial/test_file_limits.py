"""Skill and demonstration files that cannot hang or flood the tool, and damage that is seen:
step counts bounded before allocating, fake archives, bit-flipped MCAP bags, oversized CSV."""

from __future__ import annotations

import numpy as np
import pytest

from comotion import FileFormatError, InvalidInputError
from comotion.cli import main
from comotion.data import load_bag, load_csv, load_npz, write_run_mcap
from comotion.dmp import DMP, TimeDMP
from comotion.io import save_skill


def _reach(tmp_path):
    T = np.arange(201) * 0.005
    dmp = DMP(3, dt=0.005, n_weights_per_dim=10).imitate(T, np.column_stack([T, T, T]))
    path = tmp_path / "reach.json"
    save_skill(path, dmp)
    return path, dmp




def test_a_skill_with_a_nanosecond_period_is_refused_when_it_loads(tmp_path):
    dmp = DMP(3, dt=0.005, n_weights_per_dim=10)
    state = dmp.to_dict()
    state["dt"] = 1e-9
    with pytest.raises(InvalidInputError, match=r"^execution_time / dt must be at most 1000000 "
                       r"control periods, got execution_time=1 s at dt=1e-09 s "
                       r"\(1e\+09 periods\)$"):
        DMP.from_dict(state)


@pytest.mark.parametrize("make", [lambda: DMP(2, dt=0.005), lambda: TimeDMP(2, dt=0.005)])
def test_execution_time_beyond_the_step_limit_is_refused_before_allocating(make):
    dmp = make()
    before = dmp.execution_time_
    with pytest.raises(InvalidInputError, match=r"^execution_time / dt must be at most 1000000 "
                                                r"control periods, got execution_time=1e\+09 s"):
        dmp.configure(execution_time=1e9)
    assert dmp.execution_time_ == before
    with pytest.raises(InvalidInputError, match=r"^run_t / dt must be at most 1000000"):
        dmp.open_loop(run_t=1e6)
    with pytest.raises(InvalidInputError, match=r"^execution_time / dt must be at most"):
        DMP(2, execution_time=1e4, dt=0.005)


def test_integration_sub_steps_are_bounded_too():
    with pytest.raises(InvalidInputError, match=r"^execution_time / dt times the sub-steps per "
                       r"period must be at most 100000000 integration steps, got 200 periods of "
                       r"1000000 sub-steps"):
        DMP(2, execution_time=1.0, dt=0.005, int_dt=5e-9)


@pytest.mark.parametrize("argument", ["1e6", "1e9"])
def test_skill_rollout_with_a_huge_execution_time_is_one_error_line(tmp_path, capsys, argument):
    path, _ = _reach(tmp_path)
    code = main(["skill", "rollout", str(path), "--out", str(tmp_path / "r.csv"),
                 "--execution-time", argument])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("comotion: error: execution_time / dt must be at most 1000000 control "
                          f"periods, got execution_time={float(argument):g} s at dt=0.005 s")
    assert err.count("\n") == 1


def test_a_fake_npz_is_a_file_format_error_naming_the_file(tmp_path):
    fake = tmp_path / "demo.npz"
    fake.write_bytes(b"PK\x03\x04" + b"\x00" * 60)
    with pytest.raises(FileFormatError, match=rf"^cannot read NPZ file {fake}: BadZipFile: "):
        load_npz(fake)
    single = tmp_path / "single.npz"
    with single.open("wb") as handle:
        np.save(handle, np.zeros(3))
    with pytest.raises(FileFormatError, match=rf"^NPZ file {single} is a single array, not an "
                                              r"NPZ archive$"):
        load_npz(single)


def test_an_npz_that_unpacks_beyond_the_limit_is_refused(tmp_path, monkeypatch):
    import comotion.data._tables as tables

    monkeypatch.setattr(tables, "MAX_DEMONSTRATION_BYTES", 10_000)
    path = tmp_path / "big.npz"
    np.savez_compressed(path, T=np.arange(2000) * 0.005, Y=np.zeros((2000, 3)))
    with pytest.raises(FileFormatError, match=rf"^NPZ file {path} holds \d+ bytes, more than the "
                                              r"10000 a demonstration may have"):
        load_npz(path)


def test_a_csv_beyond_the_row_limit_is_refused_without_reading_it_all(tmp_path, monkeypatch):
    import comotion.data._tables as tables

    monkeypatch.setattr(tables, "MAX_DEMONSTRATION_ROWS", 100)
    path = tmp_path / "long.csv"
    rows = "\n".join(f"{0.005 * k},{k}" for k in range(5000))
    path.write_text("t [s],x [m]\n" + rows + "\n")
    with pytest.raises(FileFormatError, match=rf"^CSV file {path} has more than 100 rows of data,"
                                              r" the most a demonstration may have"):
        load_csv(path)
    path.write_text("t [s],x [m]\n" + "\n".join(rows.split("\n")[:100]) + "\n")
    assert load_csv(path).n_steps == 100
    monkeypatch.setattr(tables, "MAX_DEMONSTRATION_BYTES", 500)
    with pytest.raises(FileFormatError, match=rf"^CSV file {path} holds \d+ bytes, more than the "
                                              r"500 a demonstration may have"):
        load_csv(path)


def test_bit_flipped_mcap_bags_are_refused_or_read_unchanged(tmp_path):
    T = np.arange(40) * 0.005
    rng = np.random.default_rng(5)
    Y = np.column_stack([0.3 + 0.01 * np.sin(T * 9), 0.1 * T, np.full_like(T, 0.5)])
    q = rng.normal(size=(40, 4))
    pose = np.hstack([Y, q / np.linalg.norm(q, axis=1)[:, None]])
    clean = tmp_path / "clean.mcap"
    write_run_mcap(clean, {"arm/pose": (T, pose, "pose"), "arm/wrench": (T, rng.normal(
        size=(40, 6)), "wrench")})
    reference = load_bag(clean, ["/arm/pose", "/arm/wrench"])
    data = clean.read_bytes()
    silent = []
    for k, offset in enumerate(np.linspace(0, len(data) - 1, 65).astype(int)):
        damaged = bytearray(data)
        damaged[offset] ^= 1 << (k % 8)
        path = tmp_path / f"flip{k}.mcap"
        path.write_bytes(bytes(damaged))
        try:
            demo = load_bag(path, ["/arm/pose", "/arm/wrench"])
        except FileFormatError:
            continue
        except Exception as error:  # anything but a clear refusal is a failure
            silent.append((int(offset), f"{type(error).__name__}: {error}"))
            continue
        if not (np.array_equal(demo.T, reference.T) and np.array_equal(demo.Y, reference.Y)):
            silent.append((int(offset), "other values"))
    assert silent == []
