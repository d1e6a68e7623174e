"""``comotion sim inspect`` checks what would break a run before it runs, by arm name."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

from comotion.cli import main

BAR_WEIGHT_N = 0.3 * 9.81


def _inspect(capsys: pytest.CaptureFixture[str], scene: Path) -> tuple[int, dict, str]:
    code = main(["sim", "inspect", str(scene), "--json"])
    captured = capsys.readouterr()
    return code, json.loads(captured.out), captured.err


def test_a_scene_that_runs_passes_with_its_loads(
        capsys: pytest.CaptureFixture[str], third_party_scene: Callable[..., Path]) -> None:
    code, info, err = _inspect(capsys, third_party_scene("ur5e"))
    assert code == 0 and err == ""
    checks = info["checks"]
    assert [a["name"] for a in checks["arms"]] == ["left", "right"]
    for arm in checks["arms"]:
        assert arm["home_inside_workspace"] and arm["home_reachable"]
        assert arm["home_pose_error"] < 1e-5
        assert arm["workspace_corners_reachable"] == 0.875  # a far corner is out of reach
        assert 0.1 < arm["joint_limit_margin"] < 6.3
        assert arm["carried_weight"] == pytest.approx(BAR_WEIGHT_N / 2, abs=1e-3)
        assert arm["wrist_force"][2] == pytest.approx(-BAR_WEIGHT_N / 2, rel=0.05)
    assert checks["errors"] == []
    assert checks["warnings"] == [
        f"arm '{side}': the tool reaches 7 of the workspace's 8 corners at its orientation "
        "(commands beyond are refused)" for side in ("left", "right")]
    assert checks["contacts"] == []  # no hidden force: the bar never touches its holders


@pytest.mark.parametrize("arm", ["iiwa", "ur3e"])
def test_adjacent_links_of_an_arm_never_grind(
        capsys: pytest.CaptureFixture[str], third_party_scene: Callable[..., Path],
        arm: str) -> None:
    # a base link welded to the world and the first link it carries overlap at their joint
    _, info, _ = _inspect(capsys, third_party_scene(arm, bar=False))
    assert info["checks"]["contacts"] == []


def test_an_unreachable_home_fails_by_arm_name(
        capsys: pytest.CaptureFixture[str], third_party_scene: Callable[..., Path]) -> None:
    path = third_party_scene("ur5e", bar=False)
    text = path.read_text().replace("high = [0.550, 0.3, 0.550]", "high = [0.550, 0.3, 1.3]")
    path.write_text(text.replace("home = [0.45, -0.2, 0.4]", "home = [0.45, -0.2, 1.2]"))
    code, info, err = _inspect(capsys, path)
    assert code == 2
    right = info["checks"]["arms"][1]
    assert right["name"] == "right" and right["home_inside_workspace"]
    assert not right["home_reachable"] and info["checks"]["arms"][0]["home_reachable"]
    assert err.startswith(
        f"comotion: error: scene '{path.stem}' will not run: arm 'right': home [0.45, -0.2, "
        "1.2] m is out of reach within the joint limits (pose error ")
    assert err.count("\n") == 1


def test_a_home_outside_the_workspace_fails_by_arm_name(
        capsys: pytest.CaptureFixture[str], third_party_scene: Callable[..., Path]) -> None:
    path = third_party_scene("iiwa", bar=False)
    path.write_text(path.read_text().replace("home = [0.45, 0.2, 0.4]",
                                             "home = [0.45, 0.2, 0.2]"))
    code, _, err = _inspect(capsys, path)
    assert code == 2
    assert err == (f"comotion: error: scene '{path.stem}' will not run: arm 'left': home "
                   "[0.45, 0.2, 0.2] m is outside the workspace [[0.35, -0.3, 0.3], "
                   "[0.55, 0.3, 0.55]] m\n")


def test_a_hidden_force_at_home_is_reported(
        capsys: pytest.CaptureFixture[str], third_party_scene: Callable[..., Path]) -> None:
    # a table whose top is 5 mm above the bar's underside: the held bar rests in it at home
    path = third_party_scene("ur5e")
    path.write_text(path.read_text()
                    + "[table]\nposition = [0.45, 0.0, 0.1975]\nsize = [0.1, 0.1, 0.1975]\n")
    code, info, err = _inspect(capsys, path)
    assert code == 0 and err == ""
    checks = info["checks"]
    table = [c for c in checks["contacts"] if sorted(c["bodies"]) == ["bar", "table"]]
    assert table and table[0]["normal_force"] > 5.0
    loads = [w for w in checks["warnings"] if "on the wrist" in w]
    assert [w.split(":")[0] for w in loads] == ["arm 'left'", "arm 'right'"]
    assert all(w.endswith(f"N on the wrist at home, but it carries {BAR_WEIGHT_N / 2:.3g} N: "
                          "a contact or a constraint pushes on it") for w in loads)
    main(["sim", "inspect", str(path)])
    text = capsys.readouterr().out
    assert "  contact at home: bar - table, " in text
    assert "  warning: arm 'left': " in text


def test_serve_and_render_warn_about_a_hidden_force(
        capsys: pytest.CaptureFixture[str], third_party_scene: Callable[..., Path],
        tmp_path: Path) -> None:
    path = third_party_scene("ur5e")
    path.write_text(path.read_text()
                    + "[table]\nposition = [0.45, 0.0, 0.1975]\nsize = [0.1, 0.1, 0.1975]\n")
    warning = "comotion: warning: arm 'left': "
    main(["sim", "serve", "--scene", str(path), "--port", "0", "--duration", "0.1"])
    assert warning in capsys.readouterr().err
    main(["sim", "render", str(path), "--out", str(tmp_path / "f.png"), "--duration", "0.05",
          "--width", "32", "--height", "24"])  # warns before it renders (if GL is here)
    err = capsys.readouterr().err
    assert err.startswith(warning) and " N on the wrist at home, but it carries " in err
