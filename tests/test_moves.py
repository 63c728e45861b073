"""Decisions as exact moves on a base that holds each command over real time (no ROS: a model of such a base)."""

import math
import random
from types import SimpleNamespace

import pytest

from dockbot.robots.controller import DriveConfig
from dockbot.robots.moves import BACKWARD, FORWARD, LEFT, RIGHT, Move, MoveCycle, Odometry
from dockbot.world.docking import WorldConfig

WORLD = WorldConfig()
DRIVE = DriveConfig(linear_speed=0.09, angular_speed=1.0, max_angular=1.0)
TICK = 0.001  # the model base integrates its held command every millisecond


class HoldingBase:
    """A base that holds the last command until the next, each taking effect up to ``jitter`` s late; its
    odometry is published every ``odometry_period`` s (so the driver's reading is up to that old)."""

    def __init__(self, jitter: float, odometry_period: float, seed: int, yaw: float = 3.0) -> None:
        self.jitter, self.odometry_period, self.random = jitter, odometry_period, random.Random(seed)
        self.t, self.x, self.y, self.yaw0, self.phi = 0.0, 0.0, 0.0, yaw, 0.0
        self.held, self.pending, self.published, self.next_odometry = (0.0, 0.0), [], Odometry(yaw=yaw), 0.0

    def command(self, linear: float, angular: float) -> None:
        self.pending.append((self.t + self.random.uniform(0, self.jitter), (linear, angular)))

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds / TICK)):
            for due in [p for p in self.pending if p[0] <= self.t]:
                self.held = due[1]
                self.pending.remove(due)
            yaw = self.yaw0 + self.phi
            self.x += self.held[0] * TICK * math.cos(yaw)
            self.y += self.held[0] * TICK * math.sin(yaw)
            self.phi += self.held[1] * TICK
            self.t += TICK
            if self.t >= self.next_odometry:
                self.published, self.next_odometry = self.odometry(), self.next_odometry + self.odometry_period

    def odometry(self) -> Odometry:
        return Odometry(self.t, self.phi, self.x, self.y, self.yaw0 + self.phi)


def decider(actions):
    """A controller stand-in that decides ``actions`` in turn (then stop) and notes the heading of each decision."""
    seen = []

    def decide(frame, phi):
        seen.append(phi)
        unit = actions[len(seen) - 1] if len(seen) <= len(actions) else -1
        name = {FORWARD: "forward", BACKWARD: "backward", LEFT: "left", RIGHT: "right"}.get(unit, "stop")
        return SimpleNamespace(unit=unit, action=name, docked=False)

    controller = SimpleNamespace(drive=DRIVE, network=SimpleNamespace(encoder=SimpleNamespace(world=WORLD)),
                                 decide=decide)  # fmt: skip
    return controller, seen


def drive_cycle(actions, seconds, period=0.05, jitter=0.02, seed=0):
    """Run a MoveCycle on the holding base, with a fresh camera frame every 1/30 s; the base and the decisions."""
    base = HoldingBase(jitter, odometry_period=1 / 30, seed=seed)
    controller, seen = decider(actions)
    cycle = MoveCycle(controller, period)
    frame_time, next_frame = -math.inf, 0.0
    while base.t < seconds:
        if base.t >= next_frame:
            frame_time, next_frame = base.t, next_frame + 1 / 30
        step = cycle.tick(base.t, "frame", frame_time, base.published)
        base.command(step.linear, step.angular)
        base.run(period)
    return base, seen


@pytest.mark.parametrize("seed", range(5))
def test_turns_land_on_the_heading_grid_despite_late_commands_and_old_odometry(seed):
    base, seen = drive_cycle([LEFT, LEFT, RIGHT, LEFT, LEFT, LEFT], seconds=8.0, seed=seed)
    assert len(seen) > 7  # six turns decided, then stop (decided again on every new frame)
    tolerance = math.radians(DRIVE.heading_tolerance_deg) + 1e-9
    for phi, k in zip(seen, [0, 1, 2, 1, 2, 3, 4], strict=False):  # each decision on a settled heading
        assert abs(phi - 0.1 * k) <= tolerance, (phi, k)
    assert abs(base.phi - 0.4) <= tolerance  # well within docking's 0.5 degree


@pytest.mark.parametrize("seed", range(3))
def test_steps_cover_the_world_step_on_the_floor(seed):
    base, seen = drive_cycle([FORWARD, FORWARD, BACKWARD, FORWARD], seconds=6.0, seed=seed)
    step = DRIVE.step_m(WORLD)
    assert step == pytest.approx(0.9 * 0.24 / 24)
    travelled = base.x * math.cos(base.yaw0) + base.y * math.sin(base.yaw0)
    assert travelled == pytest.approx(2 * step, abs=4 * DRIVE.distance_tolerance * step)
    assert len(seen) > 5 and all(phi == pytest.approx(0.0, abs=1e-3) for phi in seen)


def test_an_overshot_turn_is_turned_back():
    move = Move.begin(LEFT, Odometry(phi=0.0), WORLD, DRIVE, now=0.0)
    linear, angular = move.command(Odometry(phi=0.13), 0.05, DRIVE)
    assert linear == 0.0 and angular < 0  # back toward 0.1
    assert move.command(Odometry(phi=0.1005), 0.05, DRIVE) is None
    assert Move.begin(RIGHT, Odometry(phi=0.1013), WORLD, DRIVE, now=0.0).target_phi == pytest.approx(0.0)


def test_a_move_the_base_does_not_carry_out_is_given_up():
    controller, seen = decider([FORWARD])
    cycle = MoveCycle(controller, 0.05)
    events, t = [], 0.0
    while t < DRIVE.move_timeout_s + 1.0:
        step = cycle.tick(t, "frame", t, Odometry(time=t))  # the odometry never moves
        events += [step.event] if step.event else []
        t += 0.05
    assert events == ["move timed out"] and len(seen) > 1  # then it decides again (stop)


def test_no_decision_without_a_frame_from_after_the_robot_stood_still():
    controller, seen = decider([FORWARD])
    cycle = MoveCycle(controller, 0.05)
    cycle.tick(0.0, "frame", 0.0, Odometry(time=0.0))
    assert len(seen) == 1
    done = Odometry(time=0.05, x=DRIVE.step_m(WORLD))  # the step is done (yaw 0: forward is +x)
    assert cycle.tick(0.05, "frame", 0.0, done).linear == 0.0  # stands
    assert cycle.tick(0.30, "frame", 0.0, done).decision is None  # its odometry is from before the settle time
    later = Odometry(time=0.29, x=DRIVE.step_m(WORLD))
    assert cycle.tick(0.30, "frame", 0.0, later).decision is None  # settled, but the frame is from before
    assert cycle.tick(0.35, "frame", 0.32, later).decision is not None and len(seen) == 2


def test_drive_settings_are_checked_and_a_clamping_limit_is_said(capsys):
    DriveConfig.from_mapping({"angular_speed": 1.0, "max_angular": 0.5})
    assert "robot.drive.angular_speed 1.0 is above robot.drive.max_angular 0.5" in capsys.readouterr().err
    from dockbot.errors import DockbotError

    with pytest.raises(DockbotError, match="settle_s"):
        DriveConfig.from_mapping({"settle_s": 0})
