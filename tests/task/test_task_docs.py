"""The code of docs/task.md runs as written: the executive example and "write your own task"."""

from __future__ import annotations

from pathlib import Path

TASK_MD = Path(__file__).resolve().parents[2] / "docs" / "task.md"


def block_after(anchor: str) -> str:
    """The first python block after ``anchor`` in docs/task.md."""
    section = TASK_MD.read_text(encoding="utf-8").split(anchor, 1)[1]
    return section.split("```python", 1)[1].split("```", 1)[0]


def test_the_executive_example_re_plans_and_reaches_its_goal(capsys):
    exec(compile(block_after("## Example"), str(TASK_MD), "exec"), {})
    lines = capsys.readouterr().out.splitlines()
    status, replans = lines[0].split()[:2]
    assert (status, replans) == ("success", "1")
    assert any("failed: object_not_found" in line for line in lines)
    assert lines[-1] == "goal reached"


def test_a_task_written_outside_comotion_runs_its_own_goal(capsys):
    exec(compile(block_after('<a id="write-your-own-task"></a>'), str(TASK_MD), "exec"), {})
    lines = capsys.readouterr().out.splitlines()
    both = "['carry apple basket crate', 'carry pear basket crate']"
    pear = "['carry pear basket crate']"  # re-planned after the apple landed bruised
    assert lines == [f"True 1 {pear}", f"True 1 {pear}", f"True 0 {both}"]
