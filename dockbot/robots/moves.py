"""Each decision of a real robot as one exact move of the world, closed on odometry: no robot middleware.

The motor units learnt moves of fixed size (Eq. 1): a turn by ``turn_rate * dt`` (0.1 rad) or a step of
``speed * dt`` (0.9 px). A real base holds each velocity command for real time, so a command sent for one
period moves it by that period times the speed, whatever the period really was; with 0.08-0.12 s between
commands one 'turn' turned 0.08-0.12 rad, and docking, which needs |φ| < 0.5°, failed. Here a decision is
carried out as a :class:`Move` on the odometry: a turn ends on the next heading of the 0.1 rad grid (so
no error accumulates), a step when the base has driven its length; each command asks for the speed that
covers what is left in one command period, at most the cruise speed. Then the robot stands for
``settle_s`` and the next decision is taken on a frame that arrived after that, so every decision (and
"docked") is made on a settled pose. :class:`MoveCycle` is that loop: decide, move, settle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dockbot.robots.controller import STOP, Decision, DockingController, DriveConfig
from dockbot.world.docking import WorldConfig

FORWARD, BACKWARD, LEFT, RIGHT = range(4)
# Each command asks for this share of what is left, over one period plus the odometry's age: a command that
# takes effect late (or is held longer) then still lands short of the target, not beyond it.
GAIN = 0.5


@dataclass(frozen=True)
class Odometry:
    """The newest odometry: φ (the yaw turned since the start, unwrapped) and the position and yaw (odom frame)."""

    time: float = -math.inf  # seconds, the driver's clock: when it was measured (its stamp, or its arrival)
    phi: float = 0.0
    x: float = 0.0  # metres
    y: float = 0.0
    yaw: float = 0.0  # radians: the robot's forward direction is (cos yaw, sin yaw) in the odom frame


@dataclass(frozen=True)
class Move:
    """One motor unit as a move on odometry: a turn to ``target_phi``, or a step of ``length_m`` from ``origin``."""

    unit: int
    started: float  # seconds, the driver's clock
    target_phi: float = math.nan  # turns
    origin: Odometry = Odometry()  # steps: where the step began (its yaw gives the step's direction)
    length_m: float = 0.0

    @classmethod
    def begin(cls, unit: int, odometry: Odometry, world: WorldConfig, drive: DriveConfig, now: float) -> Move:
        """The move of ``unit`` from ``odometry``."""
        if unit in (LEFT, RIGHT):
            turn = world.turn_rate * world.dt
            direction = 1.0 if unit == LEFT else -1.0
            return cls(unit, now, target_phi=round((odometry.phi + direction * turn) / turn) * turn)
        return cls(unit, now, origin=odometry, length_m=drive.step_m(world))

    def remaining(self, odometry: Odometry) -> float:
        """What is left, signed: radians to turn (+: counter-clockwise) or metres to go (+: onward, -: overshot)."""
        if self.unit in (LEFT, RIGHT):
            return self.target_phi - odometry.phi
        ahead = ((odometry.x - self.origin.x) * math.cos(self.origin.yaw)
                 + (odometry.y - self.origin.y) * math.sin(self.origin.yaw))  # fmt: skip
        return self.length_m - (ahead if self.unit == FORWARD else -ahead)

    def command(self, odometry: Odometry, period: float, drive: DriveConfig,
                now: float = -math.inf) -> tuple[float, float] | None:  # fmt: skip
        """The (linear, angular) command toward what is left (an overshoot: back); None: done.

        It asks for :data:`GAIN` of what is left over one ``period`` plus the odometry's age at ``now``:
        the robot has been moving since that reading.
        """
        left = self.remaining(odometry)
        horizon = period + max(0.0, now - odometry.time)
        if self.unit in (LEFT, RIGHT):
            if abs(left) <= math.radians(drive.heading_tolerance_deg):
                return None
            return 0.0, math.copysign(min(drive.angular_speed, GAIN * abs(left) / horizon), left)
        if abs(left) <= drive.distance_tolerance * self.length_m:
            return None
        speed = math.copysign(min(drive.linear_speed, GAIN * abs(left) / horizon), left)
        return (speed if self.unit == FORWARD else -speed), 0.0


@dataclass
class CycleStep:
    """What one tick of a :class:`MoveCycle` asks for: a command, and the decision taken (if one was)."""

    linear: float
    angular: float
    decision: Decision | None = None
    event: str | None = None  # "move timed out": a move the base did not carry out in time


class MoveCycle:
    """Decide on a fresh frame, carry the decision out as a :class:`Move`, stand still for ``settle_s``; again.

    A move is done when odometry measured after the robot has stood for ``settle_s`` says so (if it has
    drifted off its target meanwhile, it is corrected first); the next decision is on a frame taken after
    that. With stamped messages a late frame or odometry reading (a busy camera, a loaded computer) is
    not taken for a new one.
    """

    def __init__(self, controller: DockingController, period: float) -> None:
        """Drive with ``controller`` (its network's world sets the moves), one command every ``period`` s."""
        self.controller, self.period = controller, period
        self.drive: DriveConfig = controller.drive
        self.world: WorldConfig = controller.network.encoder.world
        self.move: Move | None = None
        self.moving = False  # commanding the move (else standing, until settled_at)
        self.settled_at = -math.inf  # frames that arrived after this may be decided on
        self.decided_frame = -math.inf  # the arrival time of the frame of the last decision

    def tick(self, now: float, frame: np.ndarray | None, frame_time: float, odometry: Odometry) -> CycleStep:
        """One command period: go on with the move, or stand, or decide on the newest frame and start a move.

        ``frame_time`` is when the newest ``frame`` was taken (its stamp, or its arrival; the driver's clock).
        """
        if self.move is not None:
            if not self.moving and (now < self.settled_at or odometry.time < self.settled_at):
                return CycleStep(0.0, 0.0)  # standing, until odometry from after the settle time is here
            command = self.move.command(odometry, self.period, self.drive, now)
            if command is not None and now - self.move.started > self.drive.move_timeout_s:
                self.move, self.moving, self.settled_at = None, False, now + self.drive.settle_s
                return CycleStep(0.0, 0.0, event="move timed out")  # the base does not follow: give it up
            if command is not None:
                self.moving = True
                return CycleStep(*self.drive.limit(*command))
            if self.moving:  # there by the odometry: stand, and look again once settled
                self.moving, self.settled_at = False, now + self.drive.settle_s
                return CycleStep(0.0, 0.0)
            self.move = None  # settled on its target: decide
        if frame is None or frame_time < self.settled_at or frame_time <= self.decided_frame:
            return CycleStep(0.0, 0.0)  # standing until a frame of the settled pose is here
        self.decided_frame = frame_time
        decision = self.controller.decide(frame, odometry.phi)
        if decision.unit < 0 or decision.action == STOP:
            return CycleStep(0.0, 0.0, decision)
        self.move = Move.begin(decision.unit, odometry, self.world, self.drive, now)
        self.moving = True
        command = self.move.command(odometry, self.period, self.drive, now)
        return CycleStep(*self.drive.limit(*(command or (0.0, 0.0))), decision)
