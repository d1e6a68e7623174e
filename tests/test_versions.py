"""comotion's version line and the library versions every run records."""

import json
import platform
from importlib import metadata

import pytest

from comotion import RESULT_DEPENDENCIES, __version__, versions, versions_line
from comotion.cli import main


def test_versions_name_comotion_python_and_every_result_dependency():
    found = versions()
    assert list(found) == ["comotion", "python", *RESULT_DEPENDENCIES]
    assert found["comotion"] == __version__
    assert found["python"] == platform.python_version()
    for name in RESULT_DEPENDENCIES:
        assert found[name] == metadata.version(name)


def test_a_missing_distribution_is_said_not_installed(monkeypatch):
    real = metadata.version

    def version(name):
        if name == "numba":
            raise metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(metadata, "version", version)
    assert versions()["numba"] == "not installed"


def test_versions_line_lists_every_version_once():
    line = versions_line({"comotion": "1.2", "python": "3.11.7", "mujoco": "3.3.7"})
    assert line == "comotion 1.2 (python 3.11.7, mujoco 3.3.7)"


def test_cli_version_prints_the_line_and_exits_0(capsys):
    assert main(["--version"]) == 0
    out = capsys.readouterr().out
    assert out == versions_line() + "\n"
    for name, version in versions().items():
        assert f"{name} {version}" in out


@pytest.mark.slow
def test_every_metrics_file_and_the_report_header_carry_the_versions(tmp_path, capsys):
    assert main(["reproduce", "K-dmp", "--quick", "--out", str(tmp_path)]) == 0
    metrics = json.loads((tmp_path / "K-dmp" / "metrics.json").read_text())
    assert metrics["run"]["versions"] == versions()
    page = (tmp_path / "report.html").read_text()
    expected = ", ".join(f"{n} {v}" for n, v in versions().items() if n != "comotion")
    assert f'<p class="muted" id="versions">made with {expected}</p>' in page
