"""Scene files that cannot come out silently wrong: ranges, files, package paths, divergence.

A physics step of 10 s ran and measured forces of hundreds of kN after MuJoCo's own divergence
reset, without an error; 1e-9 s hung; a FIFO mesh hung; ``package://`` URIs reached outside
their package; and malformed entries ended in raw tracebacks. Each is now one error line.
"""

from __future__ import annotations

import contextlib
import os
import struct
import threading
from pathlib import Path

import pytest

from _scene_helpers import TINY_URDF
from comotion import ConvergenceError, FileFormatError, InvalidInputError
from comotion.sim.mujoco import SCENES, MujocoPlant, load_scene

LWR = SCENES.parent / "assets" / "lwr4.xml"
# a binary STL tetrahedron, 1 cm: 80-byte header, count, then normal, 3 vertices, attribute
STL = b"\0" * 80 + struct.pack("<I", 4) + b"".join(
    struct.pack("<12fH", 0, 0, 0, *a, *b, *c, 0) for a, b, c in (
        ((0, 0, 0), (0.01, 0, 0), (0, 0.01, 0)), ((0, 0, 0), (0, 0, 0.01), (0.01, 0, 0)),
        ((0, 0, 0), (0, 0.01, 0), (0, 0, 0.01)), ((0.01, 0, 0), (0, 0, 0.01), (0, 0.01, 0))))


def _scene(folder: Path, extra: str = "", arm: str = "", model: Path | str = LWR,
           end_effector: str = "ee") -> Path:
    path = folder / "scene.toml"
    path.write_text(f"""{extra}
[workspace]
low = [0.0, -1.0, 0.0]
high = [1.0, 1.0, 2.0]
[[arms]]
name = "left"
model = "{model}"
end_effector = "{end_effector}"
home = [0.5, 0.0, 1.0]
{arm}""", encoding="utf-8")
    return path


def _message(error: type[Exception], scene: Path, package_paths: tuple = ()) -> str:
    with pytest.raises(error) as info:
        load_scene(scene, package_paths)
    message = str(info.value)
    assert "\n" not in message
    return message


# -- ranges ------------------------------------------------------------------------------------
@pytest.mark.parametrize("timestep", ["10.0", "1e-9", "0.0", "-0.001", "inf"])
def test_a_physics_step_outside_its_range_is_refused(tmp_path: Path, timestep: str) -> None:
    scene = _scene(tmp_path, f"timestep = {timestep}")
    shown = repr(float(timestep))
    assert _message(InvalidInputError, scene) == (
        f"scene file '{scene}': timestep must be a number in [1e-05, 0.05] s, got {shown}")


@pytest.mark.parametrize(("entry", "expected"), [
    ("position = [0.0, 0.0, 1e9]",
     "arm 'left' position[2] must be a number in [-100, 100] m, got 1000000000.0"),
    ("ik_seed = [0, 0, 0, 1e6, 0, 0, 0]",
     "arm 'left' ik_seed[3] must be a number in [-6.28319, 6.28319] rad, got 1000000.0"),
    ("gains = { damping = 1e12 }",
     "arm 'left' gains.damping must be a number in (0, 10000] N s/m, got 1000000000000.0"),
    ('gains = { stiffness = "abc" }',
     "arm 'left' gains.stiffness must be a number in (0, 100000] N/m, got 'abc'"),
    ("home = [0.5, true, 1.0]", "arm 'left' home[1] must be a number in [-100, 100] m, got True"),
])
def test_every_arm_number_is_range_checked(tmp_path: Path, entry: str, expected: str) -> None:
    scene = _scene(tmp_path, arm=entry)
    if entry.startswith("home"):
        scene.write_text(scene.read_text().replace("home = [0.5, 0.0, 1.0]\n", ""))
    assert _message(InvalidInputError, scene) == f"scene file '{scene}': {expected}"


@pytest.mark.parametrize(("entry", "expected"), [
    ('[[objects]]\nname = "b"\nshape = "box"\nsize = [0.1, 0.1, 1e5]\nposition = [0, 0, 1]',
     "objects[0] size[2] must be a number in (0, 10] m, got 100000.0"),
    ('[[objects]]\nname = "b"\nshape = "box"\nsize = [0.1, 0.1, 0.1]\nposition = [0, 0, 1]\n'
     "mass = 1e9", "objects[0] mass must be a number in (0, 1000] kg, got 1000000000.0"),
    ('[person]\nsite = "s"\ntimes = "abc"\npath = [[0, 0, 1], [0, 0, 1]]',
     "person.times must be an array of numbers, got 'abc'"),
    ('[person]\nsite = "s"\ntimes = [0.0, 1.0]\npath = [[0, 0, 1], [0, 0, 1]]\nstiffness = -5',
     "person.stiffness must be a number in (0, 10000] N/m, got -5"),
])
def test_body_and_person_numbers_are_range_checked(tmp_path: Path, entry: str,
                                                   expected: str) -> None:
    scene = _scene(tmp_path)
    scene.write_text(scene.read_text() + "\n" + entry + "\n")
    assert _message(InvalidInputError, scene) == f"scene file '{scene}': {expected}"


# -- divergence --------------------------------------------------------------------------------
def test_a_diverging_physics_step_raises_instead_of_measuring_a_reset_state() -> None:
    plant = MujocoPlant("table-contact", axes="z")
    plant.reset([[0.9]])
    plant.model.opt.timestep = 10.0  # past what the scene schema accepts: MuJoCo diverges
    with pytest.raises(ConvergenceError) as info:
        plant.step([[0.9]])
    assert str(info.value) == (
        "scene 'table-contact' diverged at t = 0.005 s: MuJoCo found a non-finite or huge "
        "acceleration and reset the physics (physics step 10 s); reset the plant")
    with pytest.raises(InvalidInputError, match=r"^reset\(position\) must be called"):
        plant.step([[0.9]])  # no measurement from the state MuJoCo reset to
    plant.model.opt.timestep = 0.0005
    assert abs(plant.reset([[0.9]]).position[0, 0] - 0.9) < 0.01  # a reset recovers


# -- files -------------------------------------------------------------------------------------
def _mjcf_with_mesh(folder: Path, mesh: Path) -> Path:
    model = folder / "arm.xml"
    model.write_text(LWR.read_text().replace(
        "<worldbody>", f'<asset><mesh name="m" file="{mesh}"/></asset><worldbody>', 1))
    return model


def _write_ignoring_a_closed_reader(fifo: Path) -> None:
    with contextlib.suppress(BrokenPipeError):  # the test's own reader closes at once
        fifo.write_bytes(b"junk")


def test_a_fifo_mesh_is_refused_without_being_opened(tmp_path: Path) -> None:
    fifo = tmp_path / "mesh.stl"
    os.mkfifo(fifo)
    # a writer, so that a reader that does open the FIFO gets junk instead of hanging
    writer = threading.Thread(target=_write_ignoring_a_closed_reader, args=(fifo,),
                              daemon=True)
    writer.start()
    try:
        model = _mjcf_with_mesh(tmp_path, fifo)
        assert _message(FileFormatError, _scene(tmp_path, model=model)) == (
            f"arm 'left' model: asset '{fifo}' is not a regular file")
    finally:  # let the writer finish
        os.close(os.open(fifo, os.O_RDONLY | os.O_NONBLOCK))
        writer.join(timeout=5)


def test_an_oversized_mesh_is_refused_before_reading(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("comotion.sim.mujoco._files.MAX_MESH_BYTES", 4096)
    monkeypatch.setattr("comotion.sim.mujoco._compose.MAX_MESH_BYTES", 4096)
    sparse = tmp_path / "big.stl"
    with open(sparse, "wb") as handle:
        handle.truncate(8192)  # sparse: no data blocks
    scene = _scene(tmp_path, model=_mjcf_with_mesh(tmp_path, sparse))
    assert _message(FileFormatError, scene) == (
        f"arm 'left' model: asset '{sparse}' has 8192 bytes, more than the 4096 bytes allowed")


def test_an_oversized_scene_file_is_refused(tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("comotion.sim.mujoco._scene_file.MAX_SCENE_BYTES", 100)
    scene = _scene(tmp_path, "description = '" + "x" * 200 + "'")
    size = scene.stat().st_size
    assert _message(FileFormatError, scene) == (
        f"scene file '{scene}' has {size} bytes, more than the 100 bytes allowed")




@pytest.mark.parametrize("rest", ["/" + "etc/passwd", "../" * 20 + "etc/passwd",
                                  "meshes/../../outside.stl"])
def test_a_package_uri_stays_inside_its_package(tmp_path: Path, rest: str) -> None:
    package = tmp_path / "ws" / "meshes"
    package.mkdir(parents=True)
    (tmp_path / "ws" / "outside.stl").write_bytes(STL)
    urdf = tmp_path / "tiny.urdf"
    uri = f"package://meshes/{rest}"
    urdf.write_text(TINY_URDF.format(mesh=uri))
    scene = _scene(tmp_path, model=urdf, end_effector="l1")
    assert _message(FileFormatError, scene, (tmp_path / "ws",)) == (
        f"arm 'left': {uri!r} leaves its package folder '{package}'")


def test_a_package_uri_inside_its_package_still_resolves(tmp_path: Path) -> None:
    (tmp_path / "ws" / "tiny" / "meshes").mkdir(parents=True)
    (tmp_path / "ws" / "tiny" / "meshes" / "l1.stl").write_bytes(STL)
    urdf = tmp_path / "tiny.urdf"
    urdf.write_text(TINY_URDF.format(mesh="package://tiny/meshes/../meshes/l1.stl"))
    scene = load_scene(_scene(tmp_path, model=urdf, end_effector="l1"), (tmp_path / "ws",))
    assert scene.arms[0].name == "left"


# -- what ended in raw tracebacks --------------------------------------------------------------
def test_deep_nesting_is_one_line(tmp_path: Path) -> None:
    scene = _scene(tmp_path, "x = " + "[" * 3000 + "]" * 3000)
    assert _message(FileFormatError, scene) == f"scene file '{scene}' is nested too deeply"


def test_a_symlink_loop_is_one_line(tmp_path: Path) -> None:
    loop = tmp_path / "loop.xml"
    loop.symlink_to(loop)
    message = _message(FileFormatError, _scene(tmp_path, model=loop))
    assert message.startswith(f"arm 'left' model file '{loop}' cannot be resolved: ")


def test_a_nul_in_a_name_is_one_line(tmp_path: Path) -> None:
    scene = _scene(tmp_path, end_effector="ee\\u0000")
    assert _message(InvalidInputError, scene) == (
        f"scene file '{scene}': arm 'left' end_effector must be a non-empty name of printable "
        "characters without '/', got 'ee\\x00'")


def test_a_scene_file_that_is_not_utf8_is_one_line(tmp_path: Path) -> None:
    scene = _scene(tmp_path)
    scene.write_bytes(b"description = '\xff\xfe'\n" + scene.read_bytes())
    assert _message(FileFormatError, scene) == (
        f"scene file '{scene}' is not UTF-8 text (byte 15)")


def test_a_scene_file_that_is_a_fifo_is_refused(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    assert _message(FileFormatError, fifo) == f"scene file '{fifo}' is not a regular file"


def test_the_built_in_scenes_still_load() -> None:
    for name in ("bar", "kitchen", "kitchen-hand", "lid", "obstacles", "stick", "table-contact"):
        assert load_scene(name).name == name


def _mjcf_with_include(folder: Path, name: str) -> Path:
    model = folder / "arm.xml"
    model.write_text(LWR.read_text().replace(
        "<worldbody>", f'<include file="{name}"/><worldbody>', 1))
    return model


def test_an_included_fifo_is_refused_without_being_opened(tmp_path: Path) -> None:
    fifo = tmp_path / "part.xml"
    os.mkfifo(fifo)
    writer = threading.Thread(target=_write_ignoring_a_closed_reader, args=(fifo,),
                              daemon=True)
    writer.start()
    try:
        model = _mjcf_with_include(tmp_path, "part.xml")
        assert _message(FileFormatError, _scene(tmp_path, model=model)) == (
            f"arm 'left' model '{fifo}' is not a regular file")
    finally:
        os.close(os.open(fifo, os.O_RDONLY | os.O_NONBLOCK))
        writer.join(timeout=5)


def test_includes_in_a_cycle_are_refused(tmp_path: Path) -> None:
    (tmp_path / "loop.xml").write_text('<mujoco><include file="loop.xml"/></mujoco>')
    model = _mjcf_with_include(tmp_path, "loop.xml")
    assert _message(FileFormatError, _scene(tmp_path, model=model)) == (
        f"arm 'left' model '{tmp_path / 'loop.xml'}': <include> nested deeper than 16 files")
