"""The command line: exit codes, one-line errors, JSON output."""

import json
import subprocess
import sys

import pytest

from comotion.cli import main


def run_cli(capsys, *args):
    status = main(list(args))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_list_prints_registered_ids(capsys):
    status, out, _ = run_cli(capsys, "reproduce", "--list")
    assert status == 0
    assert "DMP-imitation" in out and "K-dmp" in out


def test_list_json(capsys):
    status, out, _ = run_cli(capsys, "reproduce", "--list", "--json", "K-dmp")
    assert status == 0
    payload = json.loads(out)
    assert payload["experiments"][0]["id"] == "K-dmp"


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (("reproduce", "G-fig99"), "comotion: error: unknown experiment id 'G-fig99'"),
        (("reproduce", "K-dmp", "--set", "alpha=fast"),
         "comotion: error: parameter alpha of K-dmp must be of type float"),
        (("reproduce", "G-fig7", "--set", "k=inf"),
         "comotion: error: parameter k of G-fig7 must be > 0 and <= 100000 N/m, got inf"),
        (("reproduce", "G-fig7", "--set", "noise=-1"),
         "comotion: error: parameter noise of G-fig7 must be >= 0 and <= 0.1 m, got -1.0"),
        (("reproduce", "K-dmp", "--set", "nope=1"),
         "comotion: error: experiment K-dmp has no parameter 'nope'"),
        (("reproduce", "K-dmp", "--set", "alpha"),
         "comotion: error: --set takes NAME=VALUE, got 'alpha'"),
        (("reproduce", "--bogus"), "comotion: error: No such option: --bogus"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, args, expected, tmp_path):
    status, _, err = run_cli(capsys, *args, "--out", str(tmp_path))
    assert status == 2
    assert err.startswith(expected)
    assert err.count("\n") == 1
    assert "Traceback" not in err
    assert not list(tmp_path.iterdir())


def test_reproduce_writes_report(capsys, tmp_path):
    status, out, err = run_cli(capsys, "reproduce", "K-dmp", "--quick", "--out", str(tmp_path),
                               "--json")
    assert status == 0
    assert json.loads(out)["experiments"]["K-dmp"] == {"holds": True, "verdict": "reproduces",
                                                      "error": None}
    assert (tmp_path / "report.html").exists()
    assert "[1/1] K-dmp" in err


def test_console_script_has_no_traceback_on_error():
    result = subprocess.run([sys.executable, "-m", "comotion.cli", "reproduce", "nope"],
                            capture_output=True, text=True, check=False)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr


def test_top_level_help_shows_whole_command_descriptions(capsys):
    from comotion.cli import main

    assert main(["--help"]) == 0
    commands = capsys.readouterr().out.split("Commands:")[1]
    assert "..." not in commands
    commands = " ".join(commands.split())
    assert "Run experiments, write DIR/<id>/metrics.json, figures and DIR/report.html." in commands
    assert ("Skills from demonstrations: imitate (CSV, NPZ, ROS bags), couple, show, roll out,"
            " sign, run in a scene.") in commands
    assert main(["skill", "--help"]) == 0
    assert "..." not in capsys.readouterr().out.split("Commands:")[1]
