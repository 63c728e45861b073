"""rosbag2 MCAP files as input: frames and headings read back as written, into deploy.py robot=video and locate."""

import csv

import numpy as np
import pytest
import torch
from conftest import require_extra
from test_pilot import PLAIN, WORLD
from test_video_mode import video_config

from dockbot.data.bags import BagRecorder, is_bag, read_bag, write_bag
from dockbot.errors import DockbotError
from dockbot.locate import locate_source
from dockbot.runtime.eye import load_eye
from dockbot.world.camera import Camera, CameraConfig


@pytest.fixture(autouse=True)
def _bags_extra():
    require_extra("mcap_ros2", "bags")


SECOND = 10**9


def drive_frames(count=8):
    """RGB uint8 frames of a drive toward the orange, by the plain simulated camera."""
    x = torch.linspace(10, 3, count)
    images = Camera(CameraConfig.from_mapping(PLAIN), WORLD).render(x, torch.full((count,), 1.0), torch.zeros(count))
    return [(255 * image.permute(1, 2, 0).numpy()).round().astype(np.uint8) for image in images]


@pytest.mark.parametrize("compressed", [False, True])
def test_frames_and_headings_read_back_as_written(tmp_path, compressed):
    frames = drive_frames(4)
    # Odometry yaws from 3.0 rad turning left across +pi, each 10 ms before its frame.
    yaws = [float(np.remainder(3.0 + 0.1 * i + np.pi, 2 * np.pi) - np.pi) for i in range(4)]
    images = [(SECOND + i * SECOND // 5, f) for i, f in enumerate(frames)]
    odometry = [(SECOND - 10**7 + i * SECOND // 5, y) for i, y in enumerate(yaws)]
    bag = write_bag(tmp_path / "drive.mcap", images, odometry, compressed=compressed)
    assert is_bag(bag) and not is_bag(tmp_path)
    read = list(read_bag(bag))
    assert [f.time_s for f in read] == pytest.approx([0.0, 0.2, 0.4, 0.6])
    assert [f.phi for f in read] == pytest.approx([0.0, 0.1, 0.2, 0.3])  # unwrapped across +-pi
    assert all(np.array_equal(f.rgb, frame) for f, frame in zip(read, frames, strict=True))  # PNG is lossless


def test_a_rosbag2_folder_and_a_bag_without_odometry(tmp_path):
    folder = tmp_path / "rosbag2_drive"
    folder.mkdir()
    (folder / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    write_bag(folder / "rosbag2_drive_0.mcap", [(SECOND, drive_frames(1)[0])])
    assert is_bag(folder)
    assert [f.phi for f in read_bag(folder)] == [None]


def test_bad_bags_are_clear_errors(tmp_path):
    not_a_bag = tmp_path / "x.mcap"
    not_a_bag.write_bytes(b"not an mcap file at all")
    with pytest.raises(DockbotError, match="not a readable MCAP bag"):
        list(read_bag(not_a_bag))
    frames = drive_frames(2)
    whole = write_bag(tmp_path / "whole.mcap", [(SECOND, frames[0]), (2 * SECOND, frames[1])], [(SECOND, 0.0)])
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole.read_bytes()[: len(whole.read_bytes()) // 2])
    with pytest.raises(DockbotError, match="cut.mcap"):
        list(read_bag(cut))
    with pytest.raises(DockbotError, match="has no camera topic '/front'"):
        list(read_bag(whole, image_topic="/front"))
    with BagRecorder(tmp_path / "odometry_only.mcap") as recorder:
        recorder.odometry(SECOND, 0.0)
    with pytest.raises(DockbotError, match="has no camera topic"):
        list(read_bag(tmp_path / "odometry_only.mcap"))
    two = tmp_path / "two_cameras.mcap"
    with BagRecorder(two) as front, BagRecorder(tmp_path / "unused.mcap") as _:
        front.image(SECOND, frames[0])
        front.image_topic = "/rear"
        front.image(2 * SECOND, frames[1])
    with pytest.raises(DockbotError, match="several camera topics"):
        list(read_bag(two))
    assert len(list(read_bag(two, image_topic="/rear"))) == 1


def test_video_mode_and_locate_read_a_bag(tiny_run, where_run, tmp_path):
    frames = drive_frames(8)
    bag = write_bag(tmp_path / "drive.mcap", [(SECOND + i * SECOND // 5, f) for i, f in enumerate(frames)],
                    [(SECOND - 10**6 + i * SECOND // 5, 0.05 * i) for i in range(8)])  # fmt: skip
    out = tmp_path / "run"
    out.mkdir()
    from dockbot.robots.video import deploy_video

    summary = deploy_video(video_config(tiny_run, where_run, f"robot.source={bag}", "robot.video=false"), out)
    rows = list(csv.DictReader((out / "decisions.csv").open()))
    assert summary["frames"] == 8 and summary["seen"] > 0.9
    assert [float(r["phi"]) for r in rows] == pytest.approx([0.05 * i for i in range(8)], abs=1e-5)  # the bag's
    assert [float(r["time_s"]) for r in rows] == pytest.approx([0.2 * i for i in range(8)])
    counts = locate_source(load_eye(where_run), str(bag), tmp_path / "locations.csv")
    assert counts["images"] == 8 and counts["found"] >= 7
    assert [r["name"] for r in csv.DictReader((tmp_path / "locations.csv").open())] == [str(i) for i in range(8)]
