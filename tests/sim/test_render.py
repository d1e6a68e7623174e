"""Offscreen rendering of the MuJoCo scenes, composition and encoding of frames."""

import os
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import mujoco
import numpy as np
import pybullet_data
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from comotion import InvalidInputError, UnknownNameError
from comotion.cli import main
from comotion.dmp import DMP
from comotion.io import save_skill
from comotion.render import (
    NO_GL_MESSAGE,
    Camera,
    FrameRecorder,
    NoGLBackendError,
    Renderer,
    _gl,
    default_camera,
    encode_png,
    encode_video,
    gl_available,
    gl_backend,
    grid,
    render_epochs,
    replay,
    side_by_side,
    skill_commands,
    write_video,
)
from comotion.sim.mujoco import MujocoPlant

PANDA = Path(pybullet_data.getDataPath()) / "franka_panda"
needs_gl = pytest.mark.skipif(not gl_available(), reason=NO_GL_MESSAGE)


def _red_pixels(frame):
    """Pixels of the stick's red (0.75, 0.1, 0.1), lit or shaded."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return int(np.sum((r > 60) & (r > 2.5 * g) & (r > 2.5 * b)))


@pytest.fixture(scope="module")
def stick():
    plant = MujocoPlant("stick")
    plant.reset(plant.scene.home)
    return plant


@pytest.fixture(scope="module")
def renderer(stick):
    with Renderer(stick.model, width=320, height=240,
                  camera=default_camera(stick.scene)) as made:
        yield made


# -- composition and encoding (no GL needed) --------------------------------------------------
def test_side_by_side_places_frames_left_to_right_with_gaps():
    a = np.full((4, 6, 3), 10, np.uint8)
    b = np.full((2, 3, 3), 200, np.uint8)
    out = side_by_side([a, b], gap=2, background=255)
    assert out.shape == (4, 6 + 2 + 3, 3)
    assert np.all(out[:, :6] == 10) and np.all(out[:, 6:8] == 255)
    assert np.all(out[:2, 8:] == 200) and np.all(out[2:, 8:] == 255)


def test_grid_stacks_rows():
    frame = np.zeros((4, 4, 3), np.uint8)
    out = grid([[frame, frame, frame], [frame]], gap=1)
    assert out.shape == (4 + 1 + 4, 3 * 4 + 2, 3)
    assert np.all(out[5:, 5:] == 255)  # the short second row is padded


def test_side_by_side_rejects_non_images_naming_the_frame():
    with pytest.raises(InvalidInputError, match=r"^frames\[1\] must be an RGB image, a uint8 "
                                                r"array of shape \(height, width, 3\), got "
                                                r"float64 array of shape \(4, 4\)$"):
        side_by_side([np.zeros((4, 4, 3), np.uint8), np.zeros((4, 4))])
    with pytest.raises(InvalidInputError, match="^frames must be a non-empty sequence"):
        side_by_side([])


@settings(max_examples=15, deadline=None)
@given(arrays(np.uint8, st.tuples(st.integers(1, 24), st.integers(1, 24), st.just(3))))
def test_png_round_trip_is_lossless(image):
    assert np.array_equal(iio.imread(encode_png(image), extension=".png"), image)


@pytest.mark.parametrize("video_format", ["webm", "mp4"])
def test_video_round_trip_keeps_frame_count_size_and_content(video_format):
    ramp = np.linspace(0, 255, 64, dtype=np.uint8)
    frames = [np.dstack([np.roll(ramp, 4 * i)[None, :].repeat(48, 0)] * 3) for i in range(10)]
    data = encode_video(frames, fps=10.0, video_format=video_format)
    decoded = _decode(data, video_format)
    assert len(decoded) == 10
    assert decoded[0].shape == (48, 64, 3)
    error = np.mean([np.abs(d.astype(int) - f.astype(int)).mean()
                     for d, f in zip(decoded, frames, strict=True)])
    assert error < 12.0  # lossy, but the picture survives


def _decode(data, video_format):
    import tempfile
    from pathlib import Path

    import imageio.v2 as imageio

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"v.{video_format}"
        path.write_bytes(data)
        reader = imageio.get_reader(path, format="FFMPEG")
        try:
            return [frame for frame in reader]
        finally:
            reader.close()


def test_video_rejects_mixed_sizes_and_odd_sizes():
    with pytest.raises(InvalidInputError, match=r"^frames\[1\] must have the size of frames\[0\]"
                                                r" \(4x4\), got 2x4$"):
        encode_video([np.zeros((4, 4, 3), np.uint8), np.zeros((2, 4, 3), np.uint8)])
    with pytest.raises(InvalidInputError, match="^frames must have an even width and height, "
                                                "got 3x4$"):
        encode_video([np.zeros((3, 4, 3), np.uint8)])
    with pytest.raises(InvalidInputError, match="^video_format must be one of 'webm', 'mp4', "
                                                "got 'avi'$"):
        encode_video([np.zeros((4, 4, 3), np.uint8)], video_format="avi")


def test_write_video_takes_the_format_from_the_suffix(tmp_path):
    frames = [np.full((16, 16, 3), 40 * i, np.uint8) for i in range(4)]
    path = write_video(tmp_path / "clip.mp4", frames, fps=4.0)
    assert len(_decode(path.read_bytes(), "mp4")) == 4
    with pytest.raises(InvalidInputError, match=r"^path must end in \.webm or \.mp4, got "):
        write_video(tmp_path / "clip.avi", frames)
    assert not (tmp_path / "clip.avi").exists()


def test_no_backend_is_one_line_naming_the_packages(monkeypatch):
    monkeypatch.setattr(_gl, "_probe", lambda backend: False)
    _gl._working_backend.cache_clear()
    try:
        assert not gl_available()
        with pytest.raises(NoGLBackendError) as caught:
            _gl.gl_backend()
        assert str(caught.value) == NO_GL_MESSAGE
        assert "\n" not in str(caught.value)
        assert NO_GL_MESSAGE == ("no GL backend: install libegl1 libgl1-mesa-dri (EGL) or "
                                 "libosmesa6 (OSMesa)")
    finally:
        _gl._working_backend.cache_clear()


def test_camera_validates():
    with pytest.raises(InvalidInputError, match=r"^distance must be a number > 0, got -1.0$"):
        Camera((0, 0, 0), -1.0, 0.0, 0.0)
    with pytest.raises(InvalidInputError, match=r"^elevation must be a number >= -90 and <= 90"):
        Camera((0, 0, 0), 1.0, 0.0, 120.0)


# -- rendering ----------------------------------------------------------------------------------
@needs_gl
def test_render_shows_the_red_stick_and_is_deterministic(stick, renderer):
    first = renderer.render(stick.data)
    second = renderer.render(stick.data)
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    assert np.array_equal(first, second)
    assert _red_pixels(first) > 200  # the 0.8 m stick between the tools is in view
    assert first.std() > 20  # a scene, not a blank frame


@needs_gl
def test_moving_the_arms_moves_the_stick_in_the_picture():
    plant = MujocoPlant("stick", axes="z")
    with Renderer(plant.model, width=320, height=240,
                  camera=default_camera(plant.scene)) as renderer:
        plant.reset([[0.7], [0.7]])
        low = renderer.render(plant.data)
        plant.reset([[1.0], [1.0]])
        high = renderer.render(plant.data)
    rows_low = np.nonzero(_red_pixels_mask(low))[0]
    rows_high = np.nonzero(_red_pixels_mask(high))[0]
    assert rows_high.mean() < rows_low.mean() - 20  # higher in the world: higher in the image


def _red_pixels_mask(frame):
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return (r > 60) & (r > 2.5 * g) & (r > 2.5 * b)


@needs_gl
def test_shadows_can_be_switched_off(stick, renderer):
    with Renderer(stick.model, width=320, height=240, camera=default_camera(stick.scene),
                  shadows=False) as flat:
        plain = flat.render(stick.data)
    shaded = renderer.render(stick.data)
    floor = (slice(180, 240), slice(0, 320))  # the lower band: floor, where shadows fall
    assert plain[floor].mean() > shaded[floor].mean() + 2  # shadows darken the floor
    assert _red_pixels(plain) > 200


@needs_gl
def test_renderer_validates_size_camera_and_use_after_close(stick):
    with pytest.raises(InvalidInputError, match="^width must be an integer >= 16 and <= 640, "
                                                "got 1280$"):
        Renderer(stick.model, width=1280, height=480)
    with pytest.raises(UnknownNameError, match="^camera 'top' is not a camera of the model$"):
        Renderer(stick.model, camera="top")
    made = Renderer(stick.model, width=32, height=32)
    made.close()
    with pytest.raises(InvalidInputError, match=r"^render\(\) called after close\(\)$"):
        made.render(stick.data)


@needs_gl
def test_frame_recorder_captures_every_kth_period(stick, renderer):
    stick.reset(stick.scene.home)
    recorder = FrameRecorder(stick, renderer, every=4, label="test")
    for _ in range(10):
        stick.step(stick.target)
        recorder.step()
    assert len(recorder.frames) == 2
    assert recorder.times == pytest.approx([4 * stick.dt, 8 * stick.dt])
    with pytest.raises(InvalidInputError, match="^every must be an integer >= 1, got 0$"):
        FrameRecorder(stick, renderer, every=0)


@needs_gl
def test_replay_reproduces_the_run_it_replays(stick, renderer):
    """The replay's physics is the run's: MuJoCo is deterministic, so the same commands give
    the same arm positions, which is what lets render_epochs draw runs made over UDP."""
    t = np.arange(60) * stick.dt
    home = np.array(stick.scene.home)
    commands = np.repeat(home[None], len(t), axis=0)
    commands[:, :, 2] += 0.05 * np.sin(2 * np.pi * t)[:, None]
    stick.reset(commands[0])
    for command in commands[1:]:
        measured = stick.step(command)
    run_end = measured.position.copy()
    frames = replay(stick, commands, renderer, samples=[59, 0])
    assert np.array_equal(stick.measure().position, run_end)
    assert len(frames) == 2 and not np.array_equal(frames[0], frames[1])


@needs_gl
def test_render_epochs_returns_a_keyframe_grid_and_a_real_time_video():
    def factory():
        return MujocoPlant("stick", axes="z")

    plant = factory()
    n = 41
    lift = np.linspace(0.7, 0.8, n)[:, None, None] * np.ones((1, 2, 1))
    media = render_epochs(factory, [lift, lift[::-1]], labels=["up", "down"], keyframes=3,
                          fps=25.0, width=160, height=120)
    assert set(media) == {"keyframes.png", "last_epoch.webm"}
    sheet = iio.imread(media["keyframes.png"], extension=".png")
    assert sheet.shape == (2 * 120 + 4, 3 * 160 + 2 * 4, 3)
    frames = _decode(media["last_epoch.webm"], "webm")
    every = round(1 / (25.0 * plant.dt))
    assert len(frames) == len(range(0, n, every))
    with pytest.raises(InvalidInputError, match=r"^commands\[0\] must have shape "
                                                r"\(n_samples >= 2, 2, 1\), got \(5, 2, 3\)$"):
        render_epochs(factory, [np.zeros((5, 2, 3))])


def test_skill_commands_drive_the_first_arm_only():
    plant = MujocoPlant("stick")
    home = np.array(plant.scene.home)
    dmp = DMP(3, execution_time=0.5, dt=0.005, n_weights_per_dim=6)
    T = np.linspace(0, 0.5, 101)
    Y = home[0] + np.outer(T / 0.5, [0.0, 0.0, 0.1])
    dmp.imitate(T, Y)
    commands = skill_commands(plant, dmp, 1.0)
    assert commands.shape == (int(round(1.0 / plant.dt)) + 1, 2, 3)
    assert np.allclose(commands[:, 1], home[1])
    assert np.allclose(commands[-1, 0], Y[-1], atol=5e-3)  # held at the skill's end
    with pytest.raises(InvalidInputError, match="^skill must be a DMP with 3 dimensions"):
        skill_commands(plant, DMP(1), 1.0)


@needs_gl
def test_cli_render_writes_a_png_and_a_video(tmp_path, capsys):
    dmp = DMP(3, execution_time=0.2, dt=0.005, n_weights_per_dim=6)
    home = np.array(MujocoPlant("stick").scene.home[0])
    T = np.linspace(0, 0.2, 41)
    dmp.imitate(T, home + np.outer(T, [0.0, 0.0, 0.3]))
    skill = save_skill(tmp_path / "skill.json", dmp)
    png = tmp_path / "frame.png"
    assert main(["sim", "render", "stick", "--skill", str(skill), "--duration", "0.2",
                 "--out", str(png), "--width", "160", "--height", "120"]) == 0
    assert iio.imread(png).shape == (120, 160, 3)
    video = tmp_path / "run.webm"
    assert main(["sim", "render", "stick", "--duration", "0.2", "--out", str(video),
                 "--width", "160", "--height", "120"]) == 0
    assert len(_decode(video.read_bytes(), "webm")) == len(range(0, 41, 8))
    capsys.readouterr()
    assert main(["sim", "render", "stick", "--out", str(tmp_path / "run.gif")]) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [
        f"comotion: error: out must end in .png, .webm or .mp4, got '{tmp_path / 'run.gif'}'"]


# -- render options, progress, package paths, notebook display --------------------------------
def _panda_scene(tmp_path):
    text = f"""
tool_rotation = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
[workspace]
low = [0.3, -0.3, 0.2]
high = [0.7, 0.3, 0.8]
[[arms]]
name = "arm"
model = "{PANDA / 'panda.urdf'}"
end_effector = "panda_grasptarget"
home = [0.5, 0.0, 0.45]
"""
    path = tmp_path / "panda.toml"
    path.write_text(text)
    return path


def test_cli_render_refuses_camera_options_for_a_model_camera(tmp_path, capsys):
    assert main(["sim", "render", "stick", "--camera", "top", "--azimuth", "10", "--out",
                 str(tmp_path / "x.png")]) == 2
    assert capsys.readouterr().err == (
        "comotion: error: --camera 'top' is a model camera: it takes no --azimuth\n")
    scene = _panda_scene(tmp_path)
    assert main(["sim", "render", str(scene), "--out", str(tmp_path / "x.png")]) == 2
    assert capsys.readouterr().err.startswith(
        "comotion: error: arm 'arm': cannot resolve 'package://meshes/collision/link0.obj'")


@needs_gl
def test_cli_render_takes_package_paths_a_free_camera_and_reports_progress(tmp_path, capsys):
    scene = _panda_scene(tmp_path)
    frames = {}
    for name, view in (("near", ["--distance", "1.0"]), ("far", ["--distance", "3.0"])):
        out = tmp_path / f"{name}.png"
        assert main(["sim", "render", str(scene), "--package-path", str(PANDA), "--out",
                     str(out), "--duration", "0.1", "--width", "160", "--height", "120",
                     "--lookat", "0.3", "0.0", "0.4", *view]) == 0
        captured = capsys.readouterr()
        assert captured.out == f"wrote {out}\n"
        assert captured.err.splitlines()[-1] == "  render [" + 20 * "#" + "] 100.0%"
        frames[name] = iio.imread(out)
    # closer, the arm fills more of the frame: fewer pixels of the plain background
    background = [int(np.sum(np.all(f == f[0, 0], axis=-1))) for f in frames.values()]
    assert frames["near"].shape == (120, 160, 3) and background[0] < background[1]


def test_a_plant_describes_itself(tmp_path):
    plant = MujocoPlant("stick")
    assert repr(plant) == ("<MujocoPlant scene 'stick': arms left (7 joints), right (7 joints); "
                           "axes 'xyz'; 2000 Hz physics; not reset>")
    plant.reset(plant.scene.home)
    assert repr(plant).endswith("; t = 0.000 s>")


_NOTEBOOK = """
import sys
from comotion.sim.mujoco import MujocoPlant
plant = MujocoPlant("stick")
plant.reset(plant.scene.home)
png = plant._repr_png_()
sys.stdout.buffer.write(b"none" if png is None else png)
"""


@needs_gl
def test_a_plant_shows_a_frame_in_a_notebook():
    # a notebook kernel started with MUJOCO_GL naming the machine's offscreen backend
    env = dict(os.environ, MUJOCO_GL=gl_backend(), PYOPENGL_PLATFORM=gl_backend())
    done = subprocess.run([sys.executable, "-c", _NOTEBOOK], env=env, capture_output=True,
                          timeout=300, check=True)
    png = done.stdout
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    frame = iio.imread(png)
    assert frame.shape == (360, 480, 3)
    assert _red_pixels(frame) > 200 and frame.std() > 20  # the held stick is in view


def test_a_plant_without_gl_shows_its_text(monkeypatch):
    def no_context(*args, **kwargs):
        raise RuntimeError("no GL")

    monkeypatch.setattr(mujoco, "Renderer", no_context)
    assert MujocoPlant("stick")._repr_png_() is None
