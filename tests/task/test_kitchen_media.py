"""Pictures of kitchen episodes: key frames and a video of the first and the last episode."""

from __future__ import annotations

import tempfile
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from comotion.render import NO_GL_MESSAGE, gl_available
from comotion.tasks.kitchen import TASK
from comotion.tasks.kitchen._task import FRAME_SIZE, KEYFRAMES

OPTIONS = {"carry_s": 1.0, "move_probability": 0.0}
EVERY = 8  # control periods per frame (25 frames per second of simulated time)
GAP = 4  # pixels between key frames


def _video(data: bytes) -> np.ndarray:
    import imageio.v2 as imageio

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "episode.mp4"
        path.write_bytes(data)
        reader = imageio.get_reader(path, format="FFMPEG")
        try:
            return np.array([frame for frame in reader])
        finally:
            reader.close()


@pytest.mark.slow
@pytest.mark.skipif(not gl_available(), reason=NO_GL_MESSAGE)
def test_media_of_the_first_and_last_episode_decode_and_differ() -> None:
    episodes = list(TASK.episodes(2, 4, options=OPTIONS))
    media = TASK.media(episodes, 4, options=OPTIONS)
    assert sorted(media) == ["episode_1.mp4", "episode_1_keyframes.png", "episode_2.mp4",
                             "episode_2_keyframes.png"]
    width, height = FRAME_SIZE
    sheets, videos = {}, {}
    for k in (1, 2):
        record = episodes[k - 1].record
        assert record.hand_states is not None and record.carry_commands is not None
        sheet = iio.imread(media[f"episode_{k}_keyframes.png"], extension=".png")
        assert sheet.shape == (height, 2 * KEYFRAMES * (width + GAP) - GAP, 3)  # milk, carry
        video = _video(media[f"episode_{k}.mp4"])
        n_carry = len(range(0, len(record.carry_commands), EVERY))
        assert video.shape == (len(record.hand_states) + n_carry, height, width, 3)
        assert video.std() > 10.0  # a picture, not a blank frame
        sheets[k], videos[k] = sheet, video
    # the episodes differ (the milk stood and went elsewhere): so do their pictures
    assert np.mean(np.abs(sheets[1].astype(float) - sheets[2].astype(float))) > 1.0
    assert not np.array_equal(videos[1][len(videos[1]) // 4], videos[2][len(videos[2]) // 4])
