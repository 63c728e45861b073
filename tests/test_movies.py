"""Movies of episodes: frames, the MP4 writer's checks, and ``deploy.py video=true`` end to end."""

import csv

import cv2
import numpy as np
import pytest
import torch
from conftest import compose_deploy
from test_pilot import PLAIN_OVERRIDES

from dockbot.errors import DockbotError
from dockbot.movies import FrameRecorder, movie_frame, write_movie
from dockbot.robots.sim import deploy_sim


def read_movie(path):
    capture = cv2.VideoCapture(str(path))
    frames = []
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        frames.append(frame)
    capture.release()
    return frames


def test_write_movie_round_trip(tmp_path):
    frames = [np.full((64, 96, 3), 40 * i, np.uint8) for i in range(5)]
    path = write_movie(tmp_path / "m.mp4", frames, fps=4)
    back = read_movie(path)
    assert len(back) == 5 and back[0].shape == (64, 96, 3)
    assert abs(float(back[3].mean()) - 120) < 8  # the frames keep their order and content
    assert [p.name for p in tmp_path.iterdir()] == ["m.mp4"]


@pytest.mark.parametrize(
    ("frames", "message"),
    [
        ([], "no frames"),
        ([np.zeros((64, 96), np.uint8)], "must be BGR images"),
        ([np.zeros((64, 96, 3), np.uint8), np.zeros((64, 98, 3), np.uint8)], "frame 1 is uint8 (64, 98, 3)"),
        ([np.zeros((64, 96, 3), np.uint8), np.zeros((64, 96, 3), np.float32)], "frame 1 is float32"),
    ],
)
def test_a_bad_frame_is_a_clear_error_and_leaves_no_file(tmp_path, frames, message):
    with pytest.raises(DockbotError, match=message.replace("(", r"\(").replace(")", r"\)")):
        write_movie(tmp_path / "m.mp4", frames, fps=4)
    assert list(tmp_path.iterdir()) == []


def test_movie_frame_puts_the_panels_side_by_side_at_even_size():
    image = np.zeros((3, 16, 24))
    image[0, 4, 5] = 1.0  # one red pixel
    where = np.zeros((16, 24))
    where[4, 5] = 0.2
    top = np.full((301, 255, 3), 255, np.uint8)
    frame = movie_frame(image, where, True, top)
    assert frame.shape[0] % 2 == 0 and frame.shape[1] % 2 == 0 and frame.shape[0] >= 320
    assert tuple(frame[45, 55]) == (0, 0, 255)  # the camera panel, upscaled 10x (BGR)
    assert frame[160 + 45, 55].sum() > frame[160 + 5, 5].sum()  # the where panel, peak bright


def test_recorder_keeps_the_first_robots_and_knows_an_episode_s_frames():
    recorder = FrameRecorder(2)
    for t in range(4):
        recorder(torch.full((3, 3, 16, 24), float(t)), torch.zeros(3, 16, 24), None)
    frames = recorder.episode(1, 2)  # two moves, then the final look (the last step recorded)
    assert [float(image.mean()) for image, _, _ in frames] == [0.0, 1.0, 3.0]
    assert recorder.images[0].shape[0] == 2
    with pytest.raises(ValueError, match="cannot hold"):
        recorder.episode(0, 4)


@pytest.mark.slow
@pytest.mark.parametrize("perception", ["oracle", "vision"])
def test_deploy_writes_one_movie_per_episode(tiny_run, where_run, tmp_path, perception):
    cfg = compose_deploy(f"checkpoint={tiny_run}", f"eye={where_run}", f"perception={perception}", "episodes=3",
                         "video=true", "video_episodes=2", "calibration_frames=0", "batch_episodes=1",
                         *PLAIN_OVERRIDES)  # fmt: skip
    deploy_sim(cfg, tmp_path)  # in batches of one robot, but the first holds both movies' robots
    movies = sorted((tmp_path / "movies").iterdir())
    assert [m.name for m in movies] == ["episode_0000.mp4", "episode_0001.mp4"]
    rows = list(csv.DictReader((tmp_path / "episodes.csv").open()))
    for movie, row in zip(movies, rows, strict=False):
        frames = read_movie(movie)
        assert len(frames) == int(row["steps"]) + 1  # one frame a decision, then the final pose
        assert frames[0].shape == frames[-1].shape and frames[0].shape[0] == 320


@pytest.mark.parametrize(("fps", "message"), [("abc", "video_fps must be of type float, got 'abc'"),
                                              ("0", "video_fps must be a finite number above 0, got 0")])  # fmt: skip
def test_a_bad_video_fps_is_refused_before_any_episode(tiny_run, tmp_path, fps, message):
    with pytest.raises(DockbotError, match=message):  # when the options are typed, before anything runs
        deploy_sim(compose_deploy(f"checkpoint={tiny_run}", "episodes=3", "video=true", f"video_fps={fps}"), tmp_path)
    assert not (tmp_path / "episodes.csv").exists()
