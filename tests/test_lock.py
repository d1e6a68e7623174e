"""The project's .venv holds exactly the versions of its lock, and the locks are well formed."""

import json
import re
import sys
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import Marker
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCKS = ROOT / "locks"
PIN = re.compile(r"^([A-Za-z0-9._-]+)(\[[^\]]*\])?==([^ ;\\]+)\s*(?:;\s*([^\\]+?))?\s*\\?$")


def pins(lock: Path) -> dict[str, str]:
    """The lock's ``name -> version`` for this interpreter (markers evaluated)."""
    found = {}
    for line in lock.read_text(encoding="utf-8").splitlines():
        match = PIN.match(line)
        if match is None:
            continue
        name, _, version, marker = match.groups()
        if marker is None or Marker(marker).evaluate():
            found[canonicalize_name(name)] = version
    return found


@pytest.mark.parametrize("lock", ["test.txt", "dev.txt", "uv.txt", "robosuite.txt"])
def test_every_pin_is_exact_and_hashed(lock):
    text = (LOCKS / lock).read_text(encoding="utf-8")
    entries = re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 2)[2].strip())
    assert entries
    for entry in entries:
        assert "==" in entry.splitlines()[0], entry.splitlines()[0]
        assert "--hash=sha256:" in entry, f"{entry.splitlines()[0]} has no hash"


def test_the_dev_lock_pins_everything_the_test_lock_pins_alike():
    test, dev = pins(LOCKS / "test.txt"), pins(LOCKS / "dev.txt")
    assert {name: dev.get(name) for name in test} == test


def test_the_robosuite_lock_pins_robosuite_on_a_mujoco_it_runs_on():
    robosuite = pins(LOCKS / "robosuite.txt")
    assert robosuite["robosuite"] == "1.5.2"
    major, minor = (int(part) for part in robosuite["mujoco"].split(".")[:2])
    assert (3, 3) <= (major, minor) < (3, 10)  # robosuite 1.5.2 fails from MuJoCo 3.10 on
    assert int(robosuite["numpy"].split(".")[0]) == 1  # mink 0.0.5, robosuite's pin, needs < 2


def test_the_robosuite_lock_holds_the_test_tools():
    robosuite = pins(LOCKS / "robosuite.txt")
    assert {"pytest", "pytest-xdist", "hypothesis", "pytest-timeout"} <= set(robosuite)


def _from_this_checkout(distribution: metadata.Distribution) -> bool:
    """Installed editable from this checkout: comotion itself, or an example package the
    tests install."""
    if Path(str(distribution.locate_file(""))).resolve().is_relative_to(ROOT / "src"):
        return True  # the source tree's own egg-info, found through the editable path
    url = json.loads(distribution.read_text("direct_url.json") or "{}").get("url", "")
    return (url.startswith("file://")
            and Path(url.removeprefix("file://")).resolve().is_relative_to(ROOT))


def _venv_lock() -> str | None:
    """The lock this interpreter's venv was synced from: .venv's or .venv-robosuite's."""
    prefix = Path(sys.prefix).resolve()
    if prefix == (ROOT / ".venv").resolve():
        return "dev.txt" if (ROOT / ".venv" / ".installed-dev").exists() else "test.txt"
    if prefix == (ROOT / ".venv-robosuite").resolve():
        return "robosuite.txt"
    return None


@pytest.mark.skipif(_venv_lock() is None,
                    reason="not the project's .venv (make test-latest / test-lowest)")
def test_the_venv_holds_the_locked_versions():
    installed = {canonicalize_name(d.metadata["Name"]): d.version
                 for d in metadata.distributions() if not _from_this_checkout(d)}
    stamp = _venv_lock()
    locked = pins(LOCKS / stamp)
    assert {name: installed.get(name) for name in locked} == locked
    extra = set(installed) - set(locked)
    assert not extra, f"installed but not in locks/{stamp}: {sorted(extra)}"
