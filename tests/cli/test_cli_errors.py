"""One-line errors for overflow, the memory bound, PDDL errors and malformed metrics."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from comotion import FileFormatError, InvalidInputError
from comotion.analysis import (
    MAX_LIFTED_SAMPLES,
    DiscreteSystem,
    coupled_stability,
    ilc_stable_l_range,
    markov_parameters,
    spring_mode_stiffness,
    spring_stability,
)
from comotion.cli import main
from comotion.report import read_metrics, write_report
from comotion.spatial import plan

SPRING = ["stability", "spring", "--beta", "0.25", "--m", "1", "--k", "1", "--d", "1",
          "--a", "1", "--json"]


def _error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    return err.strip()


def test_spring_alpha_1e308_is_finite(capsys: pytest.CaptureFixture[str]) -> None:
    """Crashed with OverflowError (alpha**4); the rearranged formulas stay in range."""
    assert main([*SPRING, "--alpha", "1e308"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["beta_c_R"] == 2.5e307
    assert payload["beta_c_y"] == pytest.approx(2.5e307)
    assert payload["beta_c_xz"] == pytest.approx(2.5e307)  # -> alpha / 4 as alpha grows
    assert payload["alpha_min"] == pytest.approx(math.sqrt(8.0))


def test_spring_overflow_names_the_input(capsys: pytest.CaptureFixture[str]) -> None:
    """This input printed "beta_c_xz": "inf" (and fp1_ry "inf") with exit 0."""
    argv = ["stability", "spring", "--alpha", "26.6", "--beta", "59.1", "--m", "2.2e-121",
            "--k", "8.2e87", "--d", "2.6e233", "--a", "96.9", "--json"]
    assert _error(capsys, argv) == \
        "comotion: error: 2 * d * k overflows: d=2.6e+233 is too large"


def test_spring_tiny_alpha_is_refused_not_divided_by_zero() -> None:
    with pytest.raises(InvalidInputError,
                       match=r"^alpha / 4 - 2 k / \(m alpha\) overflows: alpha=1e-200 is too "
                             r"small$"):
        spring_stability(1e-200, 1.0, 1.0, 1e200, 1.0, 1.0)


def test_spring_rearranged_formulas_match_the_printed_ones() -> None:
    alpha, beta, m, k, d, a = 0.9, 0.3, 1.5, 0.2, 30.0, 40.0
    result = spring_stability(alpha, beta, m, k, d, a)
    radicand = (a * m**2 * alpha**4 - 16 * a * k * m * alpha**2 + 32 * d * k * m * alpha**2
                + 64 * a * k**2) / (a * m**2 * alpha**2)
    assert result.beta_c_xz == pytest.approx(0.5 * result.beta_c_y + 0.125 * math.sqrt(radicand))
    pull = a * m * alpha * beta
    assert result.fp1_ry == pytest.approx((pull + 2 * d * k) / (2 * m * alpha * beta + 4 * k))
    modes = spring_mode_stiffness(alpha, beta, m, k, d, a)
    ab = alpha * beta
    assert modes["r_xz"] == pytest.approx(a * ab * (m * ab + 2 * k) / (a * m * ab + 2 * d * k))


def test_spring_mode_stiffness_overflow() -> None:
    with pytest.raises(InvalidInputError, match=r"^alpha \* beta overflows: alpha=1e\+300"):
        spring_mode_stiffness(1e300, 1e300, 1.0, 1.0, 1.0, 1.0)


@pytest.mark.parametrize(("option", "value", "message"), [
    ("--tau", "1e-300", "alpha_z / tau**2 overflows: tau=1e-300 is too small"),
    ("--c", "1e300", "c * k overflows: c=1e+300 is too large"),
])
def test_coupled_overflow_names_the_input(capsys: pytest.CaptureFixture[str], option: str,
                                          value: str, message: str) -> None:
    args = {"--alpha-z": "25", "--beta-z": "6.25", "--tau": "1", "--c": "1", "--k": "1e300",
            "--c2": "1"}
    args[option] = value
    argv = ["stability", "coupled", *[t for pair in args.items() for t in pair], "--json"]
    assert _error(capsys, argv) == f"comotion: error: {message}"


def test_coupled_largest_stiffness_overflows_a() -> None:
    """Raised LinAlgError ("Array must not contain infs or NaNs") from the eigenvalues."""
    with pytest.raises(InvalidInputError,
                       match=r"^the system matrix A of \(32\) overflows: k=1\.79.*e\+308 is too "
                             r"large$"):
        coupled_stability(25.0, 6.25, 1.0, 1.0, 1.7976931348623157e308, 1.0,
                          level="acceleration")


def test_ilc_samples_beyond_the_memory_bound_are_refused(
        capsys: pytest.CaptureFixture[str]) -> None:
    """--samples 20000 exhausted memory: (T+1)^2 matrices of 3.2 GB each."""
    argv = ["stability", "ilc", "--alpha-z", "25", "--beta-z", "6.25", "--tau", "1", "--c",
            "0.001", "--k", "100", "--c2", "0.05", "--samples", "20000"]
    assert _error(capsys, argv) == (
        f"comotion: error: samples must be an integer <= {MAX_LIFTED_SAMPLES}, got 20000: its "
        "lifted (T+1)x(T+1) matrices would need about 29.8 GiB, more than the bound of 4096 MiB")
    assert 4000 < MAX_LIFTED_SAMPLES < 8000


def test_ilc_zero_order_hold_overflow(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["stability", "ilc", "--alpha-z", "25", "--beta-z", "6.25", "--tau", "1", "--c",
            "0.001", "--k", "100", "--c2", "0.05", "--dt", "1e200"]
    assert _error(capsys, argv).startswith(
        "comotion: error: the zero-order hold expm([[A, B], [0, 0]] dt) overflows: dt=1e+200 "
        "is too large")


def test_stable_l_range_overflow_is_not_inf() -> None:
    """Returned (0, inf) for a tiny but non-zero cb1; inf is kept for cb1 == 0 only."""
    with pytest.raises(InvalidInputError,
                       match=r"^the stable range of L, \(1 \+- 1/q\) / cb1, overflows: "
                             r"cb1=5e-222 is too small$"):
        ilc_stable_l_range(6.8e-88, 5e-222)
    assert ilc_stable_l_range(0.5, 0.0) == (0.0, math.inf)


def test_markov_parameters_of_a_growing_system_overflow() -> None:
    system = DiscreteSystem(np.array([[1e10]]), np.array([[1.0, 0.0, 0.0]]),
                            np.array([[1.0, 0.0]])[:, :1], 1.0)
    assert markov_parameters(system, 30)[-1] == pytest.approx(1e300)
    with pytest.raises(InvalidInputError,
                       match=r"^the Markov parameter C Ad\^m B1 overflows at sample 31: "):
        markov_parameters(system, 40)


@pytest.mark.parametrize(("problem", "domain", "message"), [
    ("(define (problem x", None,
     "problem PDDL does not parse at line 1, column 19: Expected ')', found end of text"),
    ("(define (problem x)\n (:domain other))", None,
     "problem PDDL does not parse at line 2, column 17: Expected '(', found ')'"),
    ("(define (problem p) (:domain kitchen) (:objects cup - thing) (:init) (:goal (and)))",
     None, "problem PDDL uses the undeclared name 'thing'"),
    ("(define (problem p) (:domain k) (:objects a) (:init) (:goal (p a)))", "(define (domain",
     "domain PDDL does not parse at line 1, column 16: Expected W:(A-Za-z, -0-9A-Z_a-z), found "
     "end of text"),
])
def test_plan_parse_errors_are_one_line(problem: str, domain: str | None, message: str) -> None:
    with pytest.raises(InvalidInputError) as raised:
        plan(problem, domain)
    assert str(raised.value) == message


def test_plan_rejects_non_text() -> None:
    with pytest.raises(InvalidInputError, match=r"^problem_pddl must be PDDL text \(str\), got "
                                                r"bytes$"):
        plan(b"(define)")  # type: ignore[arg-type]


def test_malformed_metrics_are_skipped_and_flagged(tmp_path) -> None:
    (tmp_path / "list").mkdir()
    (tmp_path / "list" / "metrics.json").write_text("[1, 2]")
    (tmp_path / "checks").mkdir()
    (tmp_path / "checks" / "metrics.json").write_text('{"id": "K-dmp", "checks": 5}')
    folder = read_metrics(tmp_path)
    assert folder.records == ()
    assert folder.malformed == (
        f"metrics file {tmp_path / 'checks' / 'metrics.json'}: 'checks' must be a JSON list, "
        "got int",
        f"metrics file {tmp_path / 'list' / 'metrics.json'} must hold an object with a string "
        "'id'")
    with pytest.raises(FileFormatError, match="'checks' must be a JSON list, got int$"):
        write_report(tmp_path)
    page = write_report(tmp_path, skip_malformed=True).read_text()
    assert page.count('class="stale malformed">skipped: metrics file ') == 2


def test_reproduce_warns_once_per_malformed_metrics_file(capsys, tmp_path) -> None:
    """A non-object metrics.json in the folder failed reproduce after the run."""
    (tmp_path / "stale").mkdir()
    (tmp_path / "stale" / "metrics.json").write_text('"just a string"')
    assert main(["reproduce", "K-dmp", "--quick", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if line.startswith("comotion: warning:")]
    assert warnings == [f"comotion: warning: report skips metrics file "
                        f"{tmp_path / 'stale' / 'metrics.json'} must hold an object with a "
                        f"string 'id'"]
    assert "Traceback" not in err
    assert (tmp_path / "report.html").is_file()
    assert [m["id"] for m in read_metrics(tmp_path).records] == ["K-dmp"]
