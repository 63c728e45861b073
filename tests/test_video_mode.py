"""``deploy.py robot=video``: decisions and an annotated movie from a video file; bad sources are clear errors."""

import csv
import json
import re

import cv2
import numpy as np
import pytest
import torch
from conftest import run_entry
from test_movies import compose_deploy, read_movie
from test_pilot import PLAIN, WORLD

from dockbot.errors import DockbotError
from dockbot.robots.video import deploy_video
from dockbot.world.camera import Camera, CameraConfig


def write_video(path, frames=12, size=(240, 160)):
    """A short drive toward the orange, rendered by the plain simulated camera and upscaled."""
    x, y = torch.linspace(10, 3, frames), torch.full((frames,), 1.0)
    images = Camera(CameraConfig.from_mapping(PLAIN), WORLD).render(x, y, torch.zeros(frames))
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 5, size)
    for image in images:
        bgr = (255 * image.permute(1, 2, 0).numpy()[:, :, ::-1]).round().astype(np.uint8)
        writer.write(cv2.resize(bgr, size, interpolation=cv2.INTER_NEAREST))
    writer.release()
    return path


def video_config(tiny_run, where_run, *overrides):
    return compose_deploy("robot=video", f"checkpoint={tiny_run}", f"eye={where_run}", *overrides)


def test_video_mode_writes_a_decision_per_frame_and_a_movie(tiny_run, where_run, tmp_path):
    source = write_video(tmp_path / "drive.mp4")
    log = tmp_path / "odometry.csv"
    log.write_text("time,phi\n0,0\n1,0.2\n10,0.2\n")
    out = tmp_path / "run"
    out.mkdir()
    summary = deploy_video(video_config(tiny_run, where_run, f"robot.source={source}", f"robot.angle_log={log}"), out)
    rows = list(csv.DictReader((out / "decisions.csv").open()))
    assert summary["frames"] == 12 and len(rows) == 12 and summary["seen"] > 0.9
    assert float(rows[0]["phi"]) == 0.0 and float(rows[1]["phi"]) == pytest.approx(0.04)  # 0.2 s at 5 fps
    assert float(rows[-1]["phi"]) == pytest.approx(0.2)
    seen = [r for r in rows if r["found"] == "True"]
    assert all(r["action"] in ("forward", "backward", "left", "right", "stop") for r in rows)
    assert all(0 < float(r["probability"]) <= 1 for r in seen)
    # The eye reads the rendered orange on the right side of the robot's view (lat = y = 1 px to its left).
    assert np.median([float(r["lat"]) for r in seen]) == pytest.approx(1.0, abs=0.6)
    movie = read_movie(out / "annotated.mp4")
    assert len(movie) == 12 and movie[0].shape == (160, 240 + 240, 3)
    assert json.loads((out / "summary.json").read_text())["source"] == str(source)


def test_a_calibration_file_maps_the_eye_reading(tiny_run, where_run, tmp_path):
    """robot.calibration: the read-out a robot=sim run fitted (here the ideal camera moved 2 px to the left)."""
    from dockbot.runtime.calibration import ReadoutCalibration

    source = write_video(tmp_path / "drive.mp4")
    shifted = tmp_path / "calibration.json"
    # degree 1, features (1, r, c) of the scaled image position: fwd = 16 - row, lat = 12 - col + 2
    ReadoutCalibration(1, torch.tensor([[8.0, 2.0], [-8.0, 0.0], [0.0, -12.0]]), 24, 16, 0.25).save(shifted)
    lats, margins = [], []
    for name, extra in (("ideal", []), ("shifted", [f"robot.calibration={shifted}"])):
        out = tmp_path / name
        out.mkdir()
        deploy_video(video_config(tiny_run, where_run, f"robot.source={source}", *extra), out)
        rows = [r for r in csv.DictReader((out / "decisions.csv").open()) if r["found"] == "True"]
        lats.append(np.array([float(r["lat"]) for r in rows]))
        margins.append(json.loads((out / "summary.json").read_text())["dock_margin"])
    assert lats[0].size > 5 and np.allclose(lats[1], lats[0] + 2.0, atol=1e-3)
    assert margins == [0.0, 0.25]  # robot.dock_margin=auto: the calibration's margin, 0 without one
    with pytest.raises(DockbotError, match="does not exist"):
        deploy_video(video_config(tiny_run, where_run, f"robot.source={source}",
                                  f"robot.calibration={tmp_path / 'none.json'}"), tmp_path)  # fmt: skip


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["robot.source=null"], "robot.source must be given"),
        (["robot.source=/no/such/video.mp4"], "is not a camera index, an existing file or a stream URL"),
        (["robot.source=97"], "video source 97 does not open"),
    ],
)
def test_a_source_that_does_not_open_is_a_clear_error(tiny_run, where_run, tmp_path, overrides, message):
    with pytest.raises(DockbotError, match=message):
        deploy_video(video_config(tiny_run, where_run, *overrides), tmp_path)


def test_an_odometry_log_with_no_rows_is_a_clear_error(tiny_run, where_run, tmp_path):
    source = write_video(tmp_path / "drive.mp4", frames=2)
    log = tmp_path / "odometry.csv"
    log.write_text("time,phi\n")
    with pytest.raises(DockbotError, match="has no rows"):
        deploy_video(video_config(tiny_run, where_run, f"robot.source={source}", f"robot.angle_log={log}"), tmp_path)


def test_a_file_with_no_frames_is_a_clear_error(tiny_run, where_run, tmp_path):
    empty = tmp_path / "empty.mp4"
    empty.write_bytes(b"")
    with pytest.raises(DockbotError, match="does not open|no camera frames"):
        deploy_video(video_config(tiny_run, where_run, f"robot.source={empty}"), tmp_path)


@pytest.mark.slow
def test_deploy_py_robot_video(tiny_run, where_run, tmp_path):
    source = write_video(tmp_path / "drive.mp4", frames=4)
    result = run_entry("deploy.py", "robot=video", f"robot.source={source}", f"checkpoint={tiny_run}",
                       f"eye={where_run}", f"hydra.run.dir={tmp_path / 'run'}")  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.strip().splitlines()[-1])["frames"] == 4
    bad = run_entry("deploy.py", "robot=video", "robot.source=97", f"checkpoint={tiny_run}", f"eye={where_run}",
                    f"hydra.run.dir={tmp_path / 'bad'}")  # fmt: skip
    assert bad.returncode == 2 and "does not open" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.slow
def test_robot_ros2_without_rclpy_is_a_clear_error(tiny_run, where_run, tmp_path):
    # The suite's own environment has no ROS 2 (it lives in .venv-ros).
    try:
        import rclpy  # noqa: F401

        pytest.skip("rclpy is installed here")
    except ImportError:
        pass
    result = run_entry("deploy.py", "robot=ros2", f"checkpoint={tiny_run}", f"eye={where_run}",
                       f"hydra.run.dir={tmp_path / 'run'}")  # fmt: skip
    assert result.returncode == 2 and "needs ROS 2's rclpy" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize(("sig", "status"), [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_stop_signal_ends_the_frame_and_the_files_hold_every_frame_up_to_it(
    tiny_run, where_run, tmp_path, monkeypatch, capsys, sig, status
):
    """As on a live camera, whose only end is Ctrl-C: the decisions, the movie and the summary are written."""
    import signal

    from dockbot.robots.controller import DockingController

    source = write_video(tmp_path / "drive.mp4", frames=40)
    decide, calls = DockingController.decide, []

    def deciding(self, *args):
        calls.append(1)
        if len(calls) == 33:  # past the frames that set the movie's rate
            signal.raise_signal(getattr(signal, sig))
        return decide(self, *args)

    monkeypatch.setattr(DockingController, "decide", deciding)
    out = tmp_path / "run"
    out.mkdir()
    with pytest.raises(SystemExit) as stopped:
        deploy_video(video_config(tiny_run, where_run, f"robot.source={source}"), out)
    assert stopped.value.code == status and "after 33 frames" in capsys.readouterr().err
    assert len(list(csv.DictReader((out / "decisions.csv").open()))) == 33
    assert len(read_movie(out / "annotated.mp4")) == 33
    summary = json.loads((out / "summary.json").read_text())
    assert summary["frames"] == 33 and summary["interrupted"] == {"signal": sig, "frames": 33}
    assert not list(out.glob(".*partial*"))


def test_frames_are_written_as_they_come_not_held(tiny_run, where_run, tmp_path, monkeypatch):
    """Memory flat in the frames: no more than the first frames (for the movie's rate) are ever held."""
    from dockbot.robots import video

    held = []
    add = video.AnnotatedMovie.add
    monkeypatch.setattr(video.AnnotatedMovie, "add",
                        lambda self, *args: add(self, *args) or held.append(len(self._held)))  # fmt: skip
    out = tmp_path / "run"
    out.mkdir()
    deploy_video(video_config(tiny_run, where_run, f"robot.source={write_video(tmp_path / 'd.mp4', frames=45)}"), out)
    assert max(held) < video.RATE_FRAMES and len(read_movie(out / "annotated.mp4")) == 45


@pytest.mark.parametrize(
    ("override", "said"),
    [
        ("robot.fps=abc", "robot.fps must be of type float or null, got 'abc'"),
        ("robot.fps=-5", "robot.fps must be a finite number above 0, got -5"),
        ("robot.angle=left", "robot.angle must be of type float, got 'left'"),
        ("robot.max_frames=many", "robot.max_frames must be of type int or null, got 'many'"),
    ],
)
def test_bad_video_options_are_one_clear_error(tiny_run, where_run, tmp_path, override, said):
    source = write_video(tmp_path / "drive.mp4", frames=3)
    with pytest.raises(DockbotError, match=re.escape(said)):
        deploy_video(video_config(tiny_run, where_run, f"robot.source={source}", override), tmp_path)
