"""Tasks as packages: the entry-point registry, the example package installed with pip -e and
run through the CLI, and the Task protocol's checks."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from comotion import InvalidInputError, UnknownNameError
from comotion.task import ENTRY_POINT_GROUP, STANDARD_FAILURES, available_tasks, load_task
from comotion.tasks.kitchen import TASK as KITCHEN

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "examples" / "task_package"


def _installer() -> list[str] | None:
    """uv (the project's own, else one on PATH) or the venv's pip, for the running python."""
    for uv in (ROOT / ".uv" / "bin" / "uv", shutil.which("uv")):
        if uv and Path(uv).exists():
            return [str(uv), "pip", "install", "--python", sys.executable]
    probe = subprocess.run([sys.executable, "-m", "pip", "--version"], capture_output=True)
    return [sys.executable, "-m", "pip", "install"] if probe.returncode == 0 else None


@pytest.fixture(scope="session")
def sorting_installed() -> None:
    """The example task package installed editable into the running venv (once a session)."""
    installer = _installer()
    if installer is None:
        pytest.skip("neither uv nor pip is available to install examples/task_package")
    done = subprocess.run([*installer, "-e", str(PACKAGE)], capture_output=True, text=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        pytest.skip(f"examples/task_package could not be installed (offline?): {last}")


def comotion(*args: str) -> subprocess.CompletedProcess[str]:
    """The ``comotion`` program in a fresh interpreter (it sees newly installed packages)."""
    code = "import sys; from comotion.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          timeout=300)


def test_the_kitchen_is_registered_under_the_entry_point_group():
    assert ENTRY_POINT_GROUP == "comotion.tasks"
    assert available_tasks()["kitchen"].value == "comotion.tasks.kitchen:TASK"
    assert load_task("  Kitchen ") is KITCHEN
    assert set(STANDARD_FAILURES) <= set(KITCHEN.failure_kinds)
    assert {"learner_diverged", "command_refused"} <= set(KITCHEN.failure_kinds)


def test_an_unknown_task_names_the_installed_ones():
    with pytest.raises(UnknownNameError) as error:
        load_task("workshop")
    assert str(error.value) == (
        f"task must be one of {', '.join(available_tasks())}, got 'workshop'")


def comotion_each(*argvs: list[str]) -> list[tuple[int, str, str]]:
    """Each of ``argvs`` through ``comotion``'s ``main`` in one fresh interpreter (it sees
    newly installed packages; one start-up for all): its exit status, stdout and stderr (an
    exception out of ``main`` fails the interpreter, and so the test)."""
    code = ("import contextlib, io, json, sys\n"
            "from comotion.cli import main\n"
            "done = []\n"
            "for argv in json.loads(sys.argv[1]):\n"
            "    out, err = io.StringIO(), io.StringIO()\n"
            "    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):\n"
            "        status = main(argv)\n"
            "    done.append([status, out.getvalue(), err.getvalue()])\n"
            "print(json.dumps(done))\n")
    run = subprocess.run([sys.executable, "-c", code, json.dumps(argvs)], capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    return [tuple(result) for result in json.loads(run.stdout)]


def test_list_shows_the_example_package_beside_the_kitchen(sorting_installed):
    (status, printed, err), (json_status, json_printed, _) = comotion_each(
        ["task", "list"], ["task", "list", "--json"])
    assert status == 0 and json_status == 0, err
    lines = printed.splitlines()
    assert [line.split()[0] for line in lines[:2]] == ["bar", "kitchen"]
    sorting = [line for line in lines if line.split()[0] == "sorting"]
    assert sorting == ["sorting  fasteners sorted from a bench into a bin by one gripper whose"
                       " grasps slip"]
    listed = json.loads(json_printed)
    assert {"kitchen", "sorting"} <= {row["name"] for row in listed["tasks"]}


@pytest.mark.slow
def test_the_example_package_runs_through_the_cli_with_its_media(sorting_installed, tmp_path):
    done = comotion("task", "run", "sorting", "--episodes", "3", "--seed", "1", "--out",
                    str(tmp_path), "--json")
    assert done.returncode == 0, done.stderr
    printed = json.loads(done.stdout)
    assert printed["task"] == "sorting" and printed["goal"] == "put the fasteners in the bin"
    assert len(printed["episodes"]) == 3
    first = printed["episodes"][0]
    assert first["goal"] == ["at bolt bin", "at nut bin", "at screw bin"]  # the ontology's class
    assert all(step.startswith("transfer ") for step in first["plan"])
    assert printed["success_rate"] == sum(e["success"] for e in printed["episodes"]) / 3
    # a slip is the package's own failure kind: the executive re-planned after each
    for episode in printed["episodes"]:
        slipped = [line for line in episode["log"] if "failed: slipped" in line]
        assert len(slipped) == episode["slips"] and episode["replans"] >= len(slipped)
    assert sum(e["slips"] for e in printed["episodes"]) >= 1  # seed 1 slips (p = 0.2)
    names = sorted(Path(f).name for f in printed["files"])
    assert names == ["episode_1.png", "episode_3.png", "episodes.json"]
    assert (tmp_path / "episode_1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((tmp_path / "episodes.json").read_text())["episodes"] == printed["episodes"]


@pytest.mark.slow
def test_the_example_package_takes_a_goal_and_its_options(sorting_installed):
    done, bad, unknown = comotion_each(
        ["task", "run", "sorting", "--goal", "(at wrench bin)", "--episodes", "1", "--set",
         "slip_probability=0.0"],
        ["task", "run", "sorting", "--set", "slip_probability=often"],
        ["task", "run", "workshop"])
    assert done[0] == 0, done[2]
    assert done[1].splitlines()[0] == "episode 1: success (success), re-plans 0, 0 slip(s)"
    assert bad[0] == 2
    assert bad[2].strip() == (
        "comotion: error: option slip_probability must be a float, got 'often'")
    assert unknown[0] == 2 and "Traceback" not in unknown[2]
    assert unknown[2].strip() == (
        f"comotion: error: task must be one of {', '.join(available_tasks())}, got 'workshop'")
    assert "sorting" in unknown[2]


def test_a_task_that_declares_badly_is_refused():
    class Nameless(type(KITCHEN)):
        name = "Kitchen Two"

    with pytest.raises(InvalidInputError) as error:
        Nameless().check()
    assert str(error.value) == "task name must be a lower-case name, got 'Kitchen Two'"

    class Wordy(type(KITCHEN)):
        description = "two\nlines"

    with pytest.raises(InvalidInputError) as error:
        Wordy().check()
    assert str(error.value) == ("task 'kitchen' must have a one-line description,"
                                " got 'two\\nlines'")
    with pytest.raises(UnknownNameError) as error:
        KITCHEN.parse_goal("(on milk fridge)")
    assert str(error.value) == (
        "goal predicate 'on' is not in task 'kitchen''s domain; its predicates: ['at', 'free',"
        " 'has', 'holding']")


def _fake_entry_points(monkeypatch, *points):
    """Entry points of the group as if these packages were installed besides the kitchen."""
    from importlib import metadata

    kitchen = available_tasks()["kitchen"]
    fakes = [metadata.EntryPoint(name, value, ENTRY_POINT_GROUP) for name, value in points]
    monkeypatch.setattr(metadata, "entry_points", lambda group=None: [kitchen, *fakes])


def test_a_broken_package_is_listed_with_its_reason_and_refused_by_run(monkeypatch, capsys):
    from comotion.cli import main

    _fake_entry_points(monkeypatch, ("broken", "no_such_module:TASK"),
                       ("renamed", "comotion.tasks.kitchen:TASK"), ("notatask", "math:pi"))
    assert main(["task", "list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == ("broken    (cannot be used: task 'broken' (no_such_module:TASK) cannot be"
                        " loaded: ModuleNotFoundError: No module named 'no_such_module')")
    assert lines[1].startswith("kitchen   milk into the fridge")
    assert lines[2] == ("notatask  (cannot be used: task 'notatask' (math:pi) must be a"
                        " comotion.task.Task, got float)")
    assert lines[3] == ("renamed   (cannot be used: task 'renamed' (comotion.tasks.kitchen:TASK)"
                        " calls itself 'kitchen'; the entry point's name and the task's must be"
                        " the same)")
    assert main(["task", "run", "broken"]) == 2
    assert capsys.readouterr().err.strip() == (
        "comotion: error: task 'broken' (no_such_module:TASK) cannot be loaded:"
        " ModuleNotFoundError: No module named 'no_such_module'")


def test_a_name_registered_twice_is_refused_naming_both(monkeypatch):
    _fake_entry_points(monkeypatch, ("kitchen", "elsewhere.kitchen:TASK"))
    with pytest.raises(InvalidInputError) as error:
        load_task("kitchen")
    assert str(error.value) == (
        "task 'kitchen' is registered by several packages (comotion.tasks.kitchen:TASK, "
        "elsewhere.kitchen:TASK); uninstall all but one")


def test_a_task_whose_declarations_fail_is_one_error(monkeypatch):
    from comotion.tasks.kitchen import TASK

    def broken():
        raise KeyError("domain")

    monkeypatch.setattr(type(TASK), "domain", lambda self: broken())
    with pytest.raises(InvalidInputError, match=r"^task 'kitchen' \(comotion\.tasks\.kitchen:"
                                                r"TASK\) is malformed: KeyError: 'domain'$"):
        load_task("kitchen")
