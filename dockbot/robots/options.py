"""``deploy.py``'s options, typed and range-checked once at the door (``conf/deploy.yaml``, ``conf/robot/``).

:meth:`DeployOptions.from_config` turns the composed config into frozen dataclasses: the run's own keys,
the camera (:class:`~dockbot.world.camera.CameraConfig`) and the robot (:class:`SimRobot`,
:class:`VideoRobot` or :class:`Ros2Robot`); every bad value is one error naming its key and what it
accepts. The defaults live in the YAML files only: a program that deploys without Hydra (the main job's
closed loop) starts from :func:`deploy_defaults`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from omegaconf import OmegaConf

from dockbot.conf import CONFIG_DIR
from dockbot.config import build_section
from dockbot.errors import DockbotError
from dockbot.robots.controller import DriveConfig
from dockbot.robots.messages import FrameCrop
from dockbot.runtime.pilot import WHERE_CODES
from dockbot.world.camera import CameraConfig

PERCEPTIONS = ("oracle", "vision")
DOCKED_BY = ("world", "perception")
CALIBRATION_SCENES = ("validation", "camera")
# A ROS 2 topic name: absolute (/a/b), relative (a/b) or private to the node (~/a/b); letters, digits, _.
TOPIC_NAME = re.compile(r"^(~/|/)?[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)*$")


def at_least(options: Any, section: str, **minimums: int) -> None:
    """Each named whole-number field of ``options`` (None allowed: unset) at least its minimum; else one error."""
    for key, minimum in minimums.items():
        value = getattr(options, key)
        if value is not None and value < minimum:
            raise DockbotError(f"{section}{key} must be a whole number of at least {minimum}, got {value!r}")


def one_of(options: Any, section: str, **choices: tuple[str, ...]) -> None:
    """Each named field of ``options`` one of its choices; else one error naming them."""
    for key, allowed in choices.items():
        value = getattr(options, key)
        if value not in allowed:
            raise DockbotError(f"{section}{key} must be one of {list(allowed)}, got {value!r}")


def dock_margin_value(value: float | str, key: str) -> None:
    """A docking margin is ``auto`` or a finite number of px >= 0."""
    if value == "auto" or (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
        return
    raise DockbotError(f"{key} must be auto or a number of px >= 0, got {value!r}")


@dataclass(frozen=True)
class SimRobot:
    """``robot=sim``: the built-in simulator (its options are the run's own)."""

    name: str

    @classmethod
    def from_mapping(cls, values: Any) -> SimRobot:
        """Build from ``robot``."""
        return build_section(cls, values, "robot")


@dataclass(frozen=True)
class DriverRobot:
    """What a driver of camera frames shares, footage or a real robot: the read-out, tracking, crop and moves."""

    name: str
    track_steps: int  # the eye lost the orange: decide on the last sighting moved by the commands this long
    search_steps: int  # until the eye has seen the orange, step backward up to this many times
    calibration: str | None  # a calibration.json; None: the ideal camera
    dock_margin: float | str  # px inside the docking window, or auto (the calibration's measured margin)
    crop: FrameCrop
    drive: DriveConfig

    @classmethod
    def from_mapping(cls, values: Any) -> DriverRobot:
        """Build from ``robot``, checking every value."""
        try:
            data = dict(values)
        except (TypeError, ValueError):
            raise DockbotError(f"robot must be a mapping of keys to values, got {values!r}") from None
        crop = FrameCrop.from_mapping(data.get("crop") or {}, "robot.crop")
        drive = DriveConfig.from_mapping(data.get("drive") or {})
        robot = build_section(cls, data, "robot", crop=crop, drive=drive, **cls.sections(data))
        at_least(robot, "robot.", track_steps=0, search_steps=0)
        dock_margin_value(robot.dock_margin, "robot.dock_margin")
        robot.check()
        return robot

    @classmethod
    def sections(cls, data: dict) -> dict[str, Any]:
        """The robot's own nested sections, built (none here)."""
        return {}

    def check(self) -> None:
        """The robot's own range checks (none here)."""


@dataclass(frozen=True)
class DebugTopics:
    """What the ROS 2 driver shows while it drives (``robot.debug``): each a topic name, None: not published."""

    eye_input_topic: str | None  # sensor_msgs/Image rgb8, 24x16: the cropped frame as the eye takes it
    where_topic: str | None  # sensor_msgs/Image mono8, 24x16: the relaxed where activity
    percept_topic: str | None  # std_msgs/Float32MultiArray: fwd, lat (px), seen, fresh, phi (rad)
    decision_topic: str | None  # std_msgs/String: the decision as JSON (unit, P(m_i), command, why it stopped)
    diagnostics_topic: str | None  # diagnostic_msgs/DiagnosticArray at 1 Hz: sensor ages, command rate, state

    @classmethod
    def from_mapping(cls, values: Any, section: str = "robot.debug") -> DebugTopics:
        """Build from a config node; every name a ROS 2 topic name (or null)."""
        topics = build_section(cls, values, section)
        for key, name in vars(topics).items():
            if name is not None and not TOPIC_NAME.match(name):
                raise DockbotError(f"{section}.{key} must be a ROS 2 topic name (/a/b, a/b or ~/a/b) or null, "
                                   f"got {name!r}")  # fmt: skip
        return topics


@dataclass(frozen=True)
class VideoRobot(DriverRobot):
    """``robot=video``: real footage through the trained network; nothing moves (``conf/robot/video.yaml``)."""

    source: int | str | None  # a camera index, a video file or stream URL, or a rosbag2 bag
    image_topic: str | None
    odom_topic: str | None
    angle: float  # radians, every frame's heading when nothing else says it
    angle_log: str | None
    fps: float | None
    max_frames: int | None
    video: bool

    def check(self) -> None:
        """A source is given; the frame rate is positive; a frame limit at least 1."""
        if self.source is None or self.source == "":
            raise DockbotError("robot.source must be given: add robot.source=... (a camera index, a video file, a "
                               "stream URL or a bag) to the command line")  # fmt: skip
        if self.fps is not None and not self.fps > 0:
            raise DockbotError(f"robot.fps must be a finite number above 0, got {self.fps!r}")
        at_least(self, "robot.", max_frames=1)


@dataclass(frozen=True)
class Ros2Robot(DriverRobot):
    """``robot=ros2``: a real robot through ROS 2 (``conf/robot/ros2.yaml``)."""

    node_name: str
    camera_topic: str
    camera_type: str
    odom_topic: str
    command_topic: str
    command_type: str
    gripper_topic: str | None
    gripper_type: str
    gripper_value: bool
    rate_hz: float
    sensor_timeout_s: float
    use_stamps: bool
    max_run_s: float
    record: bool  # run.mcap in the run folder: what the driver received, decided and sent
    debug: DebugTopics

    @classmethod
    def sections(cls, data: dict) -> dict[str, Any]:
        """``robot.debug``."""
        return {"debug": DebugTopics.from_mapping(data.get("debug") or {})}

    def check(self) -> None:
        """Rates and times are positive."""
        for key in ("rate_hz", "sensor_timeout_s", "max_run_s"):
            if not getattr(self, key) > 0:
                raise DockbotError(f"robot.{key} must be a finite number above 0, got {getattr(self, key)!r}")


ROBOTS: dict[str, type] = {"sim": SimRobot, "video": VideoRobot, "ros2": Ros2Robot}


@dataclass(frozen=True)
class DeployOptions:
    """Everything ``deploy.py`` reads (``conf/deploy.yaml``): the checkpoints, the episodes, the eye, the robot."""

    checkpoint: str | None  # an rl checkpoint or run folder; None: the newest rl run under runs_root
    episodes: int
    seed: int
    starts: str | None  # a CSV of x,y,phi
    greedy: bool
    top_views: int
    batch_episodes: int
    paths: bool
    torch_threads: int | None
    matmul_precision: str
    runs_root: str
    perception: str  # oracle | vision
    eye: str | None  # a where checkpoint or run folder; None: the newest where run
    where_code: str
    track_steps: int
    keep_blind_steps: int
    search_steps: int
    docked_by: str  # world | perception
    dock_margin: float | str
    calibration_frames: int
    calibration_degree: int
    calibration_seed: int
    calibration_scene: str
    video: bool
    video_episodes: int | None
    video_fps: float
    camera: CameraConfig
    robot: SimRobot | VideoRobot | Ros2Robot

    @classmethod
    def from_config(cls, cfg: Any) -> DeployOptions:
        """Build from the composed deploy config (a ``DictConfig`` or a mapping), checking every value."""
        values = OmegaConf.to_container(cfg, resolve=True) if OmegaConf.is_config(cfg) else dict(cfg)
        if not isinstance(values, dict):
            raise DockbotError(f"the deploy config must be a mapping of keys to values, got {values!r}")
        robot = values.get("robot")
        if not isinstance(robot, Mapping) or robot.get("name") not in ROBOTS:
            name = robot.get("name") if isinstance(robot, Mapping) else robot
            raise DockbotError(f"robot {name!r} is not available; choose robot=sim, robot=video or robot=ros2")
        camera = CameraConfig.from_mapping(values.get("camera") or {})
        options = build_section(cls, values, "", camera=camera, robot=ROBOTS[robot["name"]].from_mapping(robot))
        options.check()
        return options

    def check(self) -> None:
        """The range checks of the run's own keys."""
        at_least(self, "", episodes=1, seed=0, top_views=0, batch_episodes=1, torch_threads=1, track_steps=0,
                 keep_blind_steps=0, search_steps=0, calibration_frames=0, calibration_degree=0,
                 calibration_seed=0, video_episodes=1)  # fmt: skip
        one_of(self, "", perception=PERCEPTIONS, docked_by=DOCKED_BY, where_code=tuple(WHERE_CODES),
               calibration_scene=CALIBRATION_SCENES)  # fmt: skip
        dock_margin_value(self.dock_margin, "dock_margin")
        if not self.video_fps > 0:
            raise DockbotError(f"video_fps must be a finite number above 0, got {self.video_fps!r}")


def deploy_defaults(robot: str = "sim") -> dict[str, Any]:
    """``conf/deploy.yaml`` with ``robot`` and the default camera, as ``deploy.py`` composes them without overrides."""
    values = OmegaConf.to_container(OmegaConf.load(CONFIG_DIR / "deploy.yaml"))
    for key in ("defaults", "hydra"):
        values.pop(key, None)
    values["robot"] = OmegaConf.to_container(OmegaConf.load(CONFIG_DIR / "robot" / f"{robot}.yaml"))
    values["camera"] = OmegaConf.to_container(OmegaConf.load(CONFIG_DIR / "camera" / "default.yaml"))
    return values
