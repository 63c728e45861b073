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
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from dockbot.config import build_section
from dockbot.errors import DockbotError
from dockbot.robots.messages import FrameCrop
from dockbot.runtime.pilot import ChainedNetwork
from dockbot.runtime.tracking import BACKWARD, TargetTracker
from dockbot.world.docking import ACTION_NAMES, WorldConfig, check_dock_margin, docked_in_view

STOP = "stop"


@dataclass(frozen=True)
class DriveConfig:
    """How a decision becomes motion: cruise speeds, the limits no command may pass, and each move's size.

    A real robot carries each decision out as one closed-loop move on odometry (:mod:`dockbot.robots.moves`):
    its size comes from the world (0.1 rad, or 0.9 px of the 24 px visual field, ``field_width_m`` wide on
    the floor), the speeds only say how fast.
    """

    linear_speed: float = 0.05  # m/s of 'forward' (and of 'backward', reversed), at most
    angular_speed: float = 0.25  # rad/s of 'left' (counter-clockwise; 'right' reversed), at most
    max_linear: float = 0.1  # m/s: no command is faster, whatever the config above says
    max_angular: float = 0.5  # rad/s
    field_width_m: float = 0.24  # the visual field's width on the floor (its 24 px), in metres
    heading_tolerance_deg: float = 0.1  # a turn ends this close to its heading (docking needs |phi| < 0.5 deg)
    distance_tolerance: float = 0.05  # a step ends this close to its length, as a share of it
    settle_s: float = 0.1  # after a move, the robot stands this long; frames from after it are decided on
    move_timeout_s: float = 3.0  # a move not done by then is given up (the base does not follow)

    @classmethod
    def from_mapping(cls, values: Any, section: str = "robot.drive") -> DriveConfig:
        """Build from a config node; every number must be positive and finite; say so when a limit clamps."""
        config = build_section(cls, values, section)
        numbers = {key: getattr(config, key) for key in config.__dataclass_fields__}
        bad = {key: value for key, value in numbers.items() if not (math.isfinite(value) and value > 0)}
        if bad:
            raise DockbotError(f"{section}: speeds, limits and move settings must be positive numbers, got {bad}")
        for speed, limit, unit in (("linear_speed", "max_linear", "m/s"), ("angular_speed", "max_angular", "rad/s")):
            if numbers[speed] > numbers[limit]:
                print(f"warning: {section}.{speed} {numbers[speed]} is above {section}.{limit} {numbers[limit]}: "
                      f"commands are clamped to {numbers[limit]} {unit}", file=sys.stderr)  # fmt: skip
        return config

    def speeds(self, unit: int) -> tuple[float, float]:
        """The (linear m/s, angular rad/s) cruise command of motor unit ``unit`` (0 forward ... 3 right), limited."""
        linear = {0: self.linear_speed, 1: -self.linear_speed}.get(unit, 0.0)
        angular = {2: self.angular_speed, 3: -self.angular_speed}.get(unit, 0.0)
        return self.limit(linear, angular)

    def limit(self, linear: float, angular: float) -> tuple[float, float]:
        """A command within this config's limits (:func:`limit_speeds`)."""
        return limit_speeds(linear, angular, self)

    def step_m(self, world: WorldConfig) -> float:
        """The length of one forward step on the floor, in metres: the world's step over its field's width."""
        return world.speed * world.dt * self.field_width_m / world.field_width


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
    fresh: bool = False  # the target was seen in this frame, or in the one before the last move
    probabilities: tuple[float, ...] | None = None  # the four motor units' P(m_i) (None: the network did not choose)
    activity: np.ndarray | None = None  # the eye's relaxed where activity, camera layout (for pictures)
    eye_input: np.ndarray | None = None  # the 24x16 RGB input as the eye took it, (rows, cols, 3) in [0, 1]

    def record(self, digits: int | None = 5) -> dict[str, Any]:
        """A flat dict for a CSV row or a log line (without the pictures); floats to ``digits`` (None: exact)."""

        def rounded(value: Any) -> Any:
            if isinstance(value, tuple):
                return [rounded(v) for v in value]
            return round(value, digits) if isinstance(value, float) and digits is not None else value

        return {key: rounded(value) for key, value in vars(self).items() if key not in ("activity", "eye_input")}


class DockingController:
    """The trained network as a driver: one camera frame and heading in, one decision out."""

    def __init__(self, network: ChainedNetwork, drive: DriveConfig, crop: FrameCrop | None = None,
                 track_steps: int = 0, search_steps: int = 0, dock_margin: float = 0.0) -> None:  # fmt: skip
        """Drive with ``network``'s eye and motor units at ``drive``'s speeds; ``crop`` cuts each frame first.

        ``track_steps > 0``: a frame without a sighting is decided on where the robot's own commanded moves
        put the last sighting, for up to that many decisions in a row (:mod:`dockbot.runtime.tracking`).
        ``search_steps > 0``: until the eye has seen the orange once, a frame without it is a step backward,
        up to that many (close to the gripper the orange lies below the camera's view).
        ``dock_margin`` (px): the perceived target must lie this far inside the docking window's forward and
        lateral bounds to count as docked (:func:`~dockbot.world.docking.docked_in_view`).
        """
        if search_steps < 0:
            raise DockbotError(f"search_steps must be >= 0, got {search_steps}")
        check_dock_margin(dock_margin, network.encoder.world)
        self.network, self.drive, self.crop, self.dock_margin = network, drive, crop or FrameCrop(), dock_margin
        self.tracker = TargetTracker(network.encoder.world, 1, track_steps) if track_steps else None
        self.search_steps, self.searched, self.seen_once = search_steps, 0, False

    @torch.no_grad()
    def decide(self, rgb: np.ndarray, phi: float) -> Decision:
        """Decide on an RGB frame ``(H, W, 3)`` of any size and the heading φ (radians since the start).

        No orange seen (nor tracked): stop, or a step backward while searching (``search_steps``). Docked by
        perception (the world's condition on a target seen in this frame or in the one before the last move,
        carried by that move, and φ): stop, with ``docked`` set. Otherwise the greedy motor unit and its
        command.
        """
        if not math.isfinite(phi):
            raise DockbotError(f"heading {phi} is not a number")
        image = self.network.eye.resize(self.crop.apply(rgb))[None]
        pictures = {"activity": None, "eye_input": image[0].permute(1, 2, 0).numpy()}
        heading = torch.tensor([phi], dtype=torch.float32)
        where, sighting, relaxed = self.network.look(image)
        pictures["activity"] = relaxed[0].numpy()
        found = bool(sighting.found[0])
        col, row = float(sighting.col[0]), float(sighting.row[0])
        if self.tracker is not None:
            where, known = self.network.tracked_where(sighting, self.tracker)
            fwd, lat, known = float(self.tracker.fwd[0]), float(self.tracker.lat[0]), bool(known[0])
        else:
            fwd, lat = (float(v[0]) for v in self.network.floor_position(sighting))
            known = found
        nan = math.nan
        self.seen_once |= found
        if not known and not self.seen_once and self.searched < self.search_steps:
            self.searched += 1
            if self.tracker is not None:
                self.tracker.moved(torch.tensor([BACKWARD]))
            linear, angular = self.drive.speeds(BACKWARD)
            return Decision(False, nan, nan, nan, nan, BACKWARD, ACTION_NAMES[BACKWARD], 1.0, False, linear, angular,
                            **pictures)  # fmt: skip
        if not known:
            return Decision(False, nan, nan, nan, nan, -1, STOP, 1.0, False, 0.0, 0.0, **pictures)
        if not found:
            col = row = nan
        world = self.network.encoder.world
        # A target seen in this frame, or in the frame before the last move: close to the gripper the orange
        # leaves the camera's view, and one move of dead reckoning from a sighting is still exact.
        fresh = found or (self.tracker is not None and int(self.tracker.age[0]) <= 1)
        docked = fresh and bool(docked_in_view(world, *torch.tensor([[fwd], [lat], [phi]]), self.dock_margin)[0])
        if docked:
            return Decision(True, col, row, fwd, lat, -1, STOP, 1.0, True, 0.0, 0.0, fresh, **pictures)
        f = self.network.encoder.from_where(where, heading)
        action, probabilities, _ = self.network.motor.act(f, greedy=True)
        unit = int(action[0])
        if self.tracker is not None:
            self.tracker.moved(action)
        linear, angular = self.drive.speeds(unit)
        return Decision(True, col, row, fwd, lat, unit, ACTION_NAMES[unit], float(probabilities[0, unit]), False,
                        linear, angular, fresh, tuple(float(p) for p in probabilities[0]), **pictures)  # fmt: skip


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
