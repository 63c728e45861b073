"""What a real robot's driver decides, without any robot middleware: frame + heading -> motor unit -> speeds.

:class:`DockingController` runs the whole trained network on one camera frame and the odometry heading
and says which motor unit wins, with what probability, where the eye saw the orange, and whether the
robot is docked by its own perception (the world's docking condition on the perceived target). Speeds
come from :class:`DriveConfig`, and :func:`limit_speeds` is the one place speed limits are enforced.
:class:`Watchdog` says when the robot must stop: sensors silent for too long, or the run too long.
``robots/ros2.py`` and ``robots/video.py`` are thin layers on these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from dockbot.config import build_section
from dockbot.errors import DockbotError
from dockbot.robots.messages import FrameCrop
from dockbot.runtime.pilot import ChainedNetwork
from dockbot.runtime.tracking import TargetTracker
from dockbot.world.docking import ACTION_NAMES

STOP = "stop"


@dataclass(frozen=True)
class DriveConfig:
    """Speeds of the four motor units and the limits no command may pass."""

    linear_speed: float = 0.05  # m/s of 'forward' (and of 'backward', reversed)
    angular_speed: float = 0.25  # rad/s of 'left' (counter-clockwise; 'right' reversed)
    max_linear: float = 0.1  # m/s: no command is faster, whatever the config above says
    max_angular: float = 0.5  # rad/s

    @classmethod
    def from_mapping(cls, values: Any, section: str = "robot.drive") -> DriveConfig:
        """Build from a config node; every speed must be a positive finite number."""
        config = build_section(cls, values, section)
        speeds = (config.linear_speed, config.angular_speed, config.max_linear, config.max_angular)
        if not all(math.isfinite(s) and s > 0 for s in speeds):
            raise DockbotError(f"{section}: speeds and limits must be positive numbers, got {speeds}")
        return config

    def speeds(self, unit: int) -> tuple[float, float]:
        """The (linear m/s, angular rad/s) command of motor unit ``unit`` (0 forward ... 3 right), limited."""
        linear = {0: self.linear_speed, 1: -self.linear_speed}.get(unit, 0.0)
        angular = {2: self.angular_speed, 3: -self.angular_speed}.get(unit, 0.0)
        return limit_speeds(linear, angular, self)


def limit_speeds(linear: float, angular: float, config: DriveConfig) -> tuple[float, float]:
    """The one place where speed limits are enforced: clamp to ±max, and a non-number becomes a stop."""
    if not (math.isfinite(linear) and math.isfinite(angular)):
        return 0.0, 0.0
    return (max(-config.max_linear, min(config.max_linear, linear)),
            max(-config.max_angular, min(config.max_angular, angular)))  # fmt: skip


@dataclass
class Decision:
    """One decision: what the eye saw, the chosen unit (or stop) and the command."""

    found: bool  # the eye saw the orange, or the tracker still knows where it is
    col: float  # the eye's reading in network input px (NaN where no orange was seen)
    row: float
    fwd: float  # the perceived (or tracked) target in the visual field (NaN where none is known)
    lat: float
    unit: int  # -1: stop
    action: str
    probability: float
    docked: bool
    linear: float
    angular: float
    activity: np.ndarray | None = None  # the eye's relaxed where activity, camera layout (for pictures)

    def record(self) -> dict[str, Any]:
        """A flat dict for a CSV row or a log line (without the activity)."""
        return {key: (round(value, 5) if isinstance(value, float) else value)
                for key, value in vars(self).items() if key != "activity"}  # fmt: skip


class DockingController:
    """The trained network as a driver: one camera frame and heading in, one decision out."""

    def __init__(self, network: ChainedNetwork, drive: DriveConfig, crop: FrameCrop | None = None,
                 track_steps: int = 0) -> None:  # fmt: skip
        """Drive with ``network``'s eye and motor units at ``drive``'s speeds; ``crop`` cuts each frame first.

        ``track_steps > 0``: a frame without a sighting is decided on where the robot's own commanded moves
        put the last sighting, for up to that many decisions in a row (:mod:`dockbot.runtime.tracking`).
        """
        self.network, self.drive, self.crop = network, drive, crop or FrameCrop()
        self.tracker = TargetTracker(network.encoder.world, 1, track_steps) if track_steps else None

    @torch.no_grad()
    def decide(self, rgb: np.ndarray, phi: float) -> Decision:
        """Decide on an RGB frame ``(H, W, 3)`` of any size and the heading φ (radians since the start).

        No orange seen (nor tracked): stop. Docked by perception (the world's condition on a target seen in
        this frame, never a tracked one, and φ): stop, with ``docked`` set. Otherwise the greedy motor unit
        and its command.
        """
        if not math.isfinite(phi):
            raise DockbotError(f"heading {phi} is not a number")
        image = self.network.eye.resize(self.crop.apply(rgb))[None]
        heading = torch.tensor([phi], dtype=torch.float32)
        where, sighting, relaxed = self.network.look(image)
        activity = relaxed[0].numpy()
        found = bool(sighting.found[0])
        col, row = float(sighting.col[0]), float(sighting.row[0])
        if self.tracker is not None:
            where, known = self.network.tracked_where(sighting, self.tracker)
            fwd, lat, known = float(self.tracker.fwd[0]), float(self.tracker.lat[0]), bool(known[0])
        else:
            fwd, lat = (float(v[0]) for v in self.network.floor_position(sighting))
            known = found
        nan = math.nan
        if not known:
            return Decision(False, nan, nan, nan, nan, -1, STOP, 1.0, False, 0.0, 0.0, activity)
        if not found:
            col = row = nan
        world = self.network.encoder.world
        docked = found and (abs(phi) < math.radians(world.dock_max_abs_phi_deg) and 0 <= fwd < world.dock_max_fwd
                            and abs(lat) < world.dock_max_abs_lat)  # fmt: skip
        if docked:
            return Decision(True, col, row, fwd, lat, -1, STOP, 1.0, True, 0.0, 0.0, activity)
        f = self.network.encoder.from_where(where, heading)
        action, probabilities, _ = self.network.motor.act(f, greedy=True)
        unit = int(action[0])
        if self.tracker is not None:
            self.tracker.moved(action)
        linear, angular = self.drive.speeds(unit)
        return Decision(True, col, row, fwd, lat, unit, ACTION_NAMES[unit], float(probabilities[0, unit]), False,
                        linear, angular, activity)  # fmt: skip


class Watchdog:
    """When a robot must stop: a sensor silent for longer than its timeout, or the run over its time."""

    def __init__(self, sensors: tuple[str, ...], timeout_s: float, max_run_s: float, start: float) -> None:
        """Watch ``sensors`` (names) from time ``start`` (seconds, any monotonic clock)."""
        if not (timeout_s > 0 and max_run_s > 0):
            raise DockbotError(f"sensor timeout and maximum run time must be positive, got {timeout_s}, {max_run_s}")
        self.timeout_s, self.max_run_s, self.start = timeout_s, max_run_s, start
        self.last: dict[str, float | None] = dict.fromkeys(sensors)

    def heard(self, sensor: str, now: float) -> None:
        """A message from ``sensor`` arrived at ``now``."""
        self.last[sensor] = now

    def reason_to_stop(self, now: float) -> str | None:
        """Why the robot must stand still at ``now`` (None: it may drive)."""
        if now - self.start > self.max_run_s:
            return f"maximum run time {self.max_run_s} s reached"
        for sensor, last in self.last.items():
            if last is None:
                return f"no {sensor} message yet"
            if now - last > self.timeout_s:
                return f"{sensor} silent for {now - last:.2f} s (timeout {self.timeout_s} s)"
        return None
