"""Sensor messages into network inputs: yaw from quaternions, image encodings, JPEG frames, crops."""

import math

import cv2
import numpy as np
import pytest

from dockbot.errors import DockbotError
from dockbot.robots.controller import DriveConfig, Watchdog, limit_speeds
from dockbot.robots.messages import FrameCrop, HeadingTracker, compressed_to_rgb, image_to_rgb, yaw_from_quaternion


@pytest.mark.parametrize("yaw", [0.0, 0.3, -1.2, math.pi / 2, 3.0, -3.0])
def test_yaw_from_a_quaternion_about_the_vertical(yaw):
    assert yaw_from_quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)) == pytest.approx(yaw, abs=1e-9)
    # an unnormalised quaternion is the same rotation
    assert yaw_from_quaternion(0.0, 0.0, 3 * math.sin(yaw / 2), 3 * math.cos(yaw / 2)) == pytest.approx(yaw, abs=1e-9)


def test_a_zero_quaternion_is_a_clear_error():
    with pytest.raises(DockbotError, match="not a rotation"):
        yaw_from_quaternion(0.0, 0.0, 0.0, 0.0)


def test_heading_is_the_yaw_turned_since_the_start_unwrapped():
    tracker = HeadingTracker()
    assert tracker.update(3.0) == 0.0
    assert tracker.update(3.1) == pytest.approx(0.1)
    assert tracker.update(-3.1) == pytest.approx(2 * math.pi - 6.1 + 0.0, abs=1e-9)  # across +pi: keeps growing
    assert tracker.update(3.0) == pytest.approx(0.0, abs=1e-9)  # and back


def test_image_encodings_give_rgb():
    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    assert np.array_equal(image_to_rgb(rgb.tobytes(), 3, 2, "rgb8"), rgb)
    assert np.array_equal(image_to_rgb(rgb[:, :, ::-1].tobytes(), 3, 2, "bgr8"), rgb)
    rgba = np.concatenate([rgb, np.full((2, 3, 1), 255, np.uint8)], axis=2)
    assert np.array_equal(image_to_rgb(rgba.tobytes(), 3, 2, "rgba8"), rgb)
    mono = np.array([[0, 10, 20], [30, 40, 50]], np.uint8)
    assert np.array_equal(image_to_rgb(mono.tobytes(), 3, 2, "mono8"), np.repeat(mono[:, :, None], 3, axis=2))
    padded = np.zeros((2, 12), np.uint8)  # rows padded to 12 bytes (step) beyond the 9 of three rgb8 pixels
    padded[:, :9] = rgb.reshape(2, 9)
    assert np.array_equal(image_to_rgb(padded.tobytes(), 3, 2, "rgb8", step=12), rgb)


@pytest.mark.parametrize(
    ("data", "encoding", "message"),
    [
        (b"\0" * 18, "yuv422", "not supported"),
        (b"\0" * 10, "rgb8", "has 10 bytes, a 3x2 rgb8 frame with 9 bytes a row has 18"),
        (b"\0" * 24, "rgb8", "has 24 bytes, a 3x2 rgb8 frame with 9 bytes a row has 18"),  # more than described
    ],
)
def test_bad_frames_are_clear_errors(data, encoding, message):
    with pytest.raises(DockbotError, match=message):
        image_to_rgb(data, 3, 2, encoding)


def test_jpeg_frames_decode_to_rgb():
    rgb = np.zeros((16, 24, 3), np.uint8)
    rgb[:, :, 0] = 200  # red
    ok, jpeg = cv2.imencode(".jpg", rgb[:, :, ::-1])
    decoded = compressed_to_rgb(jpeg.tobytes())
    assert decoded.shape == (16, 24, 3) and abs(int(decoded[8, 12, 0]) - 200) < 6 and decoded[8, 12, 2] < 6
    with pytest.raises(DockbotError, match="not a JPEG or PNG"):
        compressed_to_rgb(b"not an image")


def test_crop_cuts_shares_of_the_frame():
    frame = np.zeros((100, 200, 3), np.uint8)
    assert FrameCrop.from_mapping({"top": 0.25, "left": 0.1, "right": 0.1}).apply(frame).shape == (75, 160, 3)
    with pytest.raises(DockbotError, match="leave part of the frame"):
        FrameCrop.from_mapping({"top": 0.6, "bottom": 0.5})


def test_speeds_are_limited_in_one_place():
    drive = DriveConfig(linear_speed=0.3, angular_speed=0.2, max_linear=0.1, max_angular=0.5)
    assert drive.speeds(0) == (0.1, 0.0) and drive.speeds(1) == (-0.1, 0.0)
    assert drive.speeds(2) == (0.0, 0.2) and drive.speeds(3) == (0.0, -0.2)
    assert limit_speeds(float("nan"), 0.1, drive) == (0.0, 0.0)
    with pytest.raises(DockbotError, match="positive"):
        DriveConfig.from_mapping({"max_linear": -1})


def test_watchdog_stops_on_silence_and_at_the_run_limit():
    dog = Watchdog(("camera", "odometry"), timeout_s=0.5, max_run_s=10, start=0.0)
    assert "no camera message yet" in dog.reason_to_stop(0.1)
    dog.heard("camera", 0.1)
    dog.heard("odometry", 0.2)
    assert dog.reason_to_stop(0.5) is None
    assert "camera silent for 0.60 s" in dog.reason_to_stop(0.7)
    dog.heard("camera", 10.2)
    dog.heard("odometry", 10.2)
    assert "maximum run time" in dog.reason_to_stop(10.3)


@pytest.mark.parametrize(
    ("name", "message"),
    [("geometry_msgs/Twist", "not of the form package/msg/Type"), ("nosuch_msgs/msg/Thing", "install its package")],
)
def test_a_missing_topic_type_is_a_clear_error(name, message):
    from dockbot.robots.ros2 import message_type

    with pytest.raises(DockbotError, match=message):
        message_type(name)


def test_a_crop_that_leaves_nothing_of_a_small_frame_is_one_clear_error():
    crop = FrameCrop.from_mapping({"top": 0.4, "bottom": 0.4})
    assert crop.apply(np.zeros((10, 10, 3), np.uint8)).shape == (2, 10, 3)
    with pytest.raises(DockbotError, match="leaves nothing of a 2x2 frame"):
        crop.apply(np.zeros((2, 2, 3), np.uint8))
