"""Sensor data as robots send it, turned into what the networks take: pure functions, no ROS needed.

Camera frames arrive as raw pixel buffers with an encoding (``sensor_msgs/Image``: rgb8, bgr8, mono8, ...)
or as JPEG/PNG bytes (``sensor_msgs/CompressedImage``); headings arrive as orientation quaternions
(``nav_msgs/Odometry``). These functions turn them into RGB ``uint8`` arrays and the heading φ of the
paper (the yaw turned since the start, unwrapped), and cut a frame to the network's field of view.
:func:`message_to_dict` turns any ROS message into plain fields, as a bag records it.
"""

from __future__ import annotations

import array
import math
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from dockbot.config import build_section
from dockbot.errors import DockbotError

# Encodings of sensor_msgs/Image: channels and the channel order that gives RGB.
ENCODINGS: dict[str, tuple[int, tuple[int, ...]]] = {
    "rgb8": (3, (0, 1, 2)),
    "bgr8": (3, (2, 1, 0)),
    "rgba8": (4, (0, 1, 2)),
    "bgra8": (4, (2, 1, 0)),
    "mono8": (1, (0, 0, 0)),
}


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """The rotation about the vertical axis (radians, counter-clockwise) of an orientation quaternion."""
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(norm) or norm == 0:
        raise DockbotError(f"odometry orientation ({x}, {y}, {z}, {w}) is not a rotation")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


class HeadingTracker:
    """φ of the paper from odometry yaws: the yaw turned since the first one, unwrapped across ±π."""

    def __init__(self) -> None:
        self._start: float | None = None
        self._last = 0.0
        self._turns = 0

    def update(self, yaw: float) -> float:
        """Take the newest yaw (radians) and return φ = unwrapped yaw − the first yaw."""
        if not math.isfinite(yaw):
            raise DockbotError(f"odometry yaw {yaw} is not a number")
        if self._start is None:
            self._start, self._last = yaw, yaw
            return 0.0
        step = yaw - self._last
        if step > math.pi:
            self._turns -= 1
        elif step < -math.pi:
            self._turns += 1
        self._last = yaw
        return yaw + 2 * math.pi * self._turns - self._start


def message_to_dict(message: Any) -> Any:
    """A ROS message (rclpy's generated classes) as a dict of its fields, nested messages as dicts too.

    ``uint8[]`` buffers become ``bytes`` (one copy, no per-byte work), other arrays lists, so that a bag
    records the message field for field (:class:`dockbot.data.bags.BagRecorder`).
    """
    if hasattr(message, "get_fields_and_field_types"):
        return {name: message_to_dict(getattr(message, name)) for name in message.get_fields_and_field_types()}
    if isinstance(message, array.array) and message.typecode == "B":
        return message.tobytes()
    if isinstance(message, np.ndarray):
        return message.tolist()
    if isinstance(message, list | tuple | array.array):
        return [message_to_dict(item) for item in message]
    return message


def image_to_rgb(data: bytes, width: int, height: int, encoding: str, step: int | None = None) -> np.ndarray:
    """A raw ``sensor_msgs/Image`` buffer as RGB ``uint8`` ``(height, width, 3)``; ``step``: bytes a row."""
    if encoding not in ENCODINGS:
        raise DockbotError(f"camera encoding {encoding!r} is not supported; use one of {sorted(ENCODINGS)}")
    channels, order = ENCODINGS[encoding]
    step = width * channels if step is None else step
    if width <= 0 or height <= 0 or step < width * channels:
        raise DockbotError(f"camera frame {width}x{height} with {step} bytes a row does not hold {encoding} pixels")
    buffer = np.frombuffer(bytes(data), dtype=np.uint8)
    if buffer.size != step * height:  # more bytes than the header describes is a frame misread, too
        raise DockbotError(f"camera frame has {buffer.size} bytes, a {width}x{height} {encoding} frame with "
                           f"{step} bytes a row has {step * height}")  # fmt: skip
    rows = buffer.reshape(height, step)[:, : width * channels]
    pixels = rows.reshape(height, width, channels)
    return np.ascontiguousarray(pixels[:, :, list(order)])


def compressed_to_rgb(data: bytes) -> np.ndarray:
    """JPEG or PNG bytes (``sensor_msgs/CompressedImage``) as RGB ``uint8`` ``(height, width, 3)``."""
    decoded = cv2.imdecode(np.frombuffer(bytes(data), dtype=np.uint8), cv2.IMREAD_COLOR)
    if decoded is None:
        raise DockbotError(f"camera sent {len(data)} bytes that are not a JPEG or PNG image")
    return np.ascontiguousarray(decoded[:, :, ::-1])


@dataclass(frozen=True)
class FrameCrop:
    """Which part of a camera frame is the network's field of view, as shares of its height and width."""

    top: float = 0.0
    bottom: float = 0.0
    left: float = 0.0
    right: float = 0.0

    @classmethod
    def from_mapping(cls, values: Any, section: str = "crop") -> FrameCrop:
        """Build from a config node; each share in [0, 1), and something must be left."""
        crop = build_section(cls, values, section)
        shares = (crop.top, crop.bottom, crop.left, crop.right)
        if not all(0 <= s < 1 for s in shares) or crop.top + crop.bottom >= 1 or crop.left + crop.right >= 1:
            raise DockbotError(f"{section}: top, bottom, left, right are shares in [0, 1) that leave part of the "
                               f"frame, got {shares}")  # fmt: skip
        return crop

    def apply(self, rgb: np.ndarray) -> np.ndarray:
        """The cropped frame (a view into ``rgb``)."""
        height, width = rgb.shape[:2]
        top, bottom = round(self.top * height), height - round(self.bottom * height)
        left, right = round(self.left * width), width - round(self.right * width)
        if bottom <= top or right <= left:
            raise DockbotError(f"the crop {self} leaves nothing of a {width}x{height} frame")
        return rgb[top:bottom, left:right]
