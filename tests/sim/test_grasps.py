"""Held objects: they keep their scene pose, and never collide with the arm holding them."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from comotion.sim.mujoco import MujocoPlant

PANDA_SEED = ('end_effector = "panda_grasptarget"\n'
              "ik_seed = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]")
GRAVITY = 9.81
FORCE_TOLERANCE = 0.1  # relative: each wrist carries its half of the bar


def _panda_scene(path: Path, text: str) -> Path:
    """The two-Panda bar scene, seeded as a user would do by hand (IK is not what is tested)."""
    path.write_text(text.replace('end_effector = "panda_grasptarget"', PANDA_SEED),
                    encoding="utf-8")
    return path


def _hold(plant: MujocoPlant, periods: int = 100) -> np.ndarray:
    home = np.array(plant.scene.home)
    plant.reset(home)
    for _ in range(periods):
        measurement = plant.step(home)
    return measurement.force


def _contacts(plant: MujocoPlant, body: str) -> set[str]:
    """Bodies touching ``body`` now."""
    model, data = plant.model, plant.data
    obj = model.body(body).id
    touching = set()
    for contact in data.contact[:data.ncon]:
        pair = (int(model.geom_bodyid[contact.geom1]), int(model.geom_bodyid[contact.geom2]))
        if obj in pair:
            touching.add(model.body(pair[0] if pair[1] == obj else pair[1]).name)
    return touching


def test_a_held_object_keeps_its_orientation(
        third_party_scene: Callable[..., Path], tmp_path: Path) -> None:
    # the documented pattern: a capsule turned by its quaternion, grasp sites along its z
    scene = _panda_scene(tmp_path / "bar.toml", third_party_scene("panda").read_text())
    plant = MujocoPlant(scene)
    forces = _hold(plant)
    quat = plant.data.xquat[plant.model.body("bar").id]
    np.testing.assert_allclose(np.abs(quat), [0.7071068, 0.7071068, 0.0, 0.0], atol=2e-3)
    axis = plant.data.xmat[plant.model.body("bar").id].reshape(3, 3)[:, 2]
    np.testing.assert_allclose(np.abs(axis), [0.0, 1.0, 0.0], atol=2e-3)  # lying along y
    np.testing.assert_allclose(forces[:, 2], -0.3 * GRAVITY / 2, rtol=FORCE_TOLERANCE)


@pytest.fixture
def box_bar(third_party_scene: Callable[..., Path], tmp_path: Path) -> Path:
    """A colliding box bar along y at the scene's orientation, held between the fingers, over
    a table whose top (0.35 m) is 3 cm below the bar's underside at home."""
    text = third_party_scene("panda").read_text()
    text = text.replace('shape = "capsule"\nsize = [0.015, 0.220]', 'shape = "box"\n'
                        'size = [0.02, 0.24, 0.02]')
    text = text.replace("quaternion = [0.7071068, 0.7071068, 0.0, 0.0]\n", "")
    text = text.replace("bar_left = [0.0, 0.0, -0.2], bar_right = [0.0, 0.0, 0.2]",
                        "bar_left = [0.0, 0.2, 0.0], bar_right = [0.0, -0.2, 0.0]")
    text += "[table]\nposition = [0.45, 0.0, 0.175]\nsize = [0.1, 0.15, 0.175]\n"
    assert 'shape = "box"' in text and "bar_left = [0.0, 0.2, 0.0]" in text
    return _panda_scene(tmp_path / "box_bar.toml", text)


def test_a_held_object_never_collides_with_its_arm(box_bar: Path) -> None:
    plant = MujocoPlant(box_bar)
    forces = _hold(plant)
    # the tool tip is inside the bar, between the fingers: no contact force hides in the grasp
    np.testing.assert_allclose(forces[:, 2], -0.3 * GRAVITY / 2, rtol=FORCE_TOLERANCE)
    assert np.max(np.abs(forces[:, :2])) < 0.5
    assert _contacts(plant, "bar") == set()
    geom = plant.model.geom("bar_geom")
    assert geom.contype[0] == 1 and geom.conaffinity[0] == 1  # it still collides


def test_a_held_object_still_touches_the_world(box_bar: Path) -> None:
    plant = MujocoPlant(box_bar)
    home = np.array(plant.scene.home)
    plant.reset(home)
    low = home - [0.0, 0.0, 0.04]  # the bar's underside 1 cm into the table top
    for k in range(200):
        measurement = plant.step(home + (low - home) * min(1.0, (k + 1) / 100))
    assert _contacts(plant, "bar") == {"table"}
    # the table carries the bar and pushes the tools up against their stiffness
    assert np.all(measurement.force[:, 2] > 3.0)
    model = plant.model
    wrists = {model.body(b).name for b in range(model.nbody)
              if model.body(b).name.startswith(("left/panda_link7", "left/panda_hand"))}
    excluded = {frozenset(model.body(int(s)).name for s in divmod(int(signature), 1 << 16))
                for signature in model.exclude_signature}
    assert wrists and all(frozenset(("bar", w)) in excluded for w in wrists)
