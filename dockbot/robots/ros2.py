"""``deploy.py robot=ros2``: the trained network drives a real robot through ROS 2 (rclpy).

The node subscribes to the camera (``sensor_msgs/Image`` or ``CompressedImage``) and the odometry
(``nav_msgs/Odometry``: φ is the yaw turned since the first message, unwrapped), and publishes a
``geometry_msgs/Twist`` (or ``TwistStamped``) on the command topic at a fixed rate. Each decision of the
network (:class:`~dockbot.robots.controller.DockingController`) is carried out as one closed-loop move on
the odometry, then the robot stands and the next decision is taken on a frame of the settled pose
(:class:`~dockbot.robots.moves.MoveCycle`). When the robot is docked by its own perception (on a settled
pose) it sends a zero command and the gripper command, and ends.

Safety: a zero command on docking, on every error, on Ctrl-C and SIGTERM, while the camera or the
odometry is silent for longer than ``sensor_timeout_s`` (and before both have spoken), and when
``max_run_s`` is over; speeds are limited in one place (:func:`~dockbot.robots.controller.limit_speeds`).
Every decision goes to ``decisions.csv`` and TensorBoard, every stop and start to ``events.log``. The
exit status says how the run ended (:data:`EXIT_STATUS`).

While it drives, the node shows what the eye sees and what it decides on debug topics
(:mod:`dockbot.robots.ros2_debug`); its ``robot.*`` options are ROS parameters of the node
(:mod:`dockbot.robots.ros2_parameters`); with ``robot.record`` the run is a bag, ``run.mcap``: the
camera and odometry messages received, each decision (with the index of its frame and its φ) and
each command sent, which ``deploy.py robot=video robot.source=run.mcap`` replays
(:mod:`dockbot.robots.replay`). rclpy is imported only here, so the core install needs no ROS (extra
``[ros2]``).
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import faulthandler
import importlib
import json
import math
import signal
import statistics
import sys
import time
from collections import deque
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from torch.utils.tensorboard import SummaryWriter

from dockbot.data.bags import DEFINITIONS as BAG_TYPES
from dockbot.errors import DockbotError
from dockbot.robots.common import load_controller
from dockbot.robots.controller import Decision, DockingController, Watchdog
from dockbot.robots.messages import (
    HeadingTracker,
    compressed_to_rgb,
    image_to_rgb,
    message_to_dict,
    yaw_from_quaternion,
)
from dockbot.robots.moves import MoveCycle, Odometry
from dockbot.robots.options import DeployOptions, Ros2Robot
from dockbot.robots.ros2_debug import DriverView, decision_message
from dockbot.robots.ros2_parameters import declare_robot_parameters, split_ros_arguments

COLUMNS = ("time_s", "phi", "found", "col", "row", "fwd", "lat", "action", "probability", "docked", "linear",
           "angular", "stopped_because")  # fmt: skip
ZERO_REPEATS = 3  # a stop is sent a few times: one lost message must not leave the robot moving
# deploy.py robot=ros2's exit status for each outcome, so a supervising script knows whether the robot docked
# (a bad input or option is 2, as everywhere in dockbot; any other failure 1).
EXIT_STATUS: dict[str, int] = {"docked": 0, "timeout": 3, "SIGINT": 130, "SIGTERM": 143}
TEARDOWN_SECONDS = 10.0  # the ROS node's destruction and shutdown, at most (see bounded)
BAG_NAME = "run.mcap"  # robot.record's bag in the run folder


def import_rclpy() -> Any:
    """rclpy, or one clear error saying how to install it."""
    try:
        return importlib.import_module("rclpy")
    except ImportError as error:
        raise DockbotError(f"robot=ros2 needs ROS 2's rclpy: pip install -e '.[ros2]' ({error})") from None


def message_type(name: str) -> type:
    """A ROS message class from its name, ``package/msg/Type`` (e.g. ``geometry_msgs/msg/Twist``)."""
    parts = name.split("/")
    if len(parts) != 3 or parts[1] != "msg":
        raise DockbotError(f"message type {name!r} is not of the form package/msg/Type")
    try:
        return getattr(importlib.import_module(f"{parts[0]}.msg"), parts[2])
    except (ImportError, AttributeError):
        package = "ros-" + parts[0].replace("_", "-")
        raise DockbotError(f"message type {name} is not available; install its package ({package})") from None


class RosDriver:
    """The node's logic: sensor callbacks, one decision per command period, the stop on every path."""

    def __init__(self, node: Any, robot: Ros2Robot, controller: DockingController, run_dir: Path,
                 run: dict[str, Any] | None = None, view: DriverView | None = None) -> None:  # fmt: skip
        """Create the subscriptions and publishers on ``node`` as ``robot`` configures them.

        ``run``: what the bag's metadata says of the run (with ``robot.record``): checkpoints and settings.
        ``view``: the debug publishers, if made already (None: made here).
        """
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        self.node, self.robot, self.controller = node, robot, controller
        self.period = 1.0 / robot.rate_hz
        sensor_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        command_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.camera_type = message_type(robot.camera_type)
        self.command_type = message_type(robot.command_type)
        self.stamped = robot.command_type.endswith("TwistStamped")
        odometry = message_type("nav_msgs/msg/Odometry")
        node.create_subscription(self.camera_type, robot.camera_topic, self._on_camera, sensor_qos)
        node.create_subscription(odometry, robot.odom_topic, self._on_odometry, sensor_qos)
        self.commands = node.create_publisher(self.command_type, robot.command_topic, command_qos)
        self.gripper_type = message_type(robot.gripper_type) if robot.gripper_topic else None
        self.gripper = (node.create_publisher(self.gripper_type, robot.gripper_topic, command_qos)
                        if self.gripper_type else None)  # fmt: skip
        self.start = time.monotonic()
        self.watchdog = Watchdog(("camera", "odometry"), robot.sensor_timeout_s, robot.max_run_s, self.start)
        self.heading = HeadingTracker()
        self.cycle = MoveCycle(controller, self.period)
        self.use_stamps = robot.use_stamps
        self.frame: np.ndarray | None = None
        self.frame_time = -math.inf  # when the newest frame was taken (ROS clock)
        self.frame_stamp: Any = None  # its header stamp, for the debug pictures
        self.frames = 0  # camera messages received: the newest frame's index is frames - 1
        self.odometry = Odometry()
        self.next_tick = self.start
        self.outcome: str | None = None
        self.stopped_because: str | None = None
        self.counts = {"decisions": 0, "commands": 0, "zero_commands": 0}
        self.latencies: list[float] = []  # seconds from a decision's frame stamp to its command
        self.compute_seconds: list[float] = []  # seconds from a deciding tick's start to its command
        self.view_seconds: list[float] = []  # seconds each decision's debug view took to publish
        self.sent_at: deque[float] = deque()  # monotonic times of the last second's commands (diagnostics)
        self.view = view or DriverView(node, robot.debug, message_type)
        self.decision_topic = f"{node.get_fully_qualified_name()}/decision"
        self.recorder = self._open_bag(run_dir, run) if robot.record else None
        self.log = (run_dir / "decisions.csv").open("w", newline="")
        self.rows = csv.DictWriter(self.log, fieldnames=COLUMNS, extrasaction="ignore")
        self.rows.writeheader()
        self.events = (run_dir / "events.log").open("w")
        self.writer = SummaryWriter(str(run_dir / "tensorboard"))
        topics = {"camera_topic": robot.camera_topic, "odom_topic": robot.odom_topic,
                  "command_topic": robot.command_topic}  # fmt: skip
        self.event("started", topics=topics)

    def clock(self) -> float:
        """Now on the ROS clock (seconds): the clock of message stamps, and of the move cycle."""
        return self.node.get_clock().now().nanoseconds * 1e-9

    def taken_at(self, message: Any) -> float:
        """When a message was measured: its header stamp (with ``robot.use_stamps``, where set), else now."""
        stamp = message.header.stamp
        seconds = stamp.sec + stamp.nanosec * 1e-9
        return seconds if self.use_stamps and seconds > 0 else self.clock()

    def _open_bag(self, run_dir: Path, run: dict[str, Any] | None) -> Any:
        from dockbot.data.bags import RUN_METADATA, BagRecorder

        recorder = BagRecorder(run_dir / BAG_NAME)
        topics = {"camera_topic": self.robot.camera_topic, "camera_type": self.robot.camera_type,
                  "odom_topic": self.robot.odom_topic, "decision_topic": self.decision_topic}  # fmt: skip
        recorder.metadata(RUN_METADATA, {"run": json.dumps({**(run or {}), **topics})})
        return recorder

    def _record(self, topic: str, kind: str, message: Any) -> None:
        """One message (or a dict of its fields) into the bag (with ``robot.record``), logged at now (ROS clock)."""
        if self.recorder is not None:
            fields = message if isinstance(message, dict) else message_to_dict(message)
            self.recorder.write(topic, kind, self.node.get_clock().now().nanoseconds, fields)

    def _on_camera(self, message: Any) -> None:
        self._record(self.robot.camera_topic, self.robot.camera_type, message)
        if hasattr(message, "encoding"):
            self.frame = image_to_rgb(message.data, message.width, message.height, message.encoding, message.step)
        else:
            self.frame = compressed_to_rgb(message.data)
        self.frame_time, self.frame_stamp = self.taken_at(message), message.header.stamp
        self.frames += 1
        self.watchdog.heard("camera", time.monotonic())

    def _on_odometry(self, message: Any) -> None:
        self._record(self.robot.odom_topic, "nav_msgs/msg/Odometry", message)
        q, p = message.pose.pose.orientation, message.pose.pose.position
        yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
        self.odometry = Odometry(self.taken_at(message), self.heading.update(yaw), float(p.x), float(p.y), yaw)
        self.watchdog.heard("odometry", time.monotonic())

    def event(self, what: str, **details: Any) -> None:
        """A line of ``events.log``: seconds since the start, what happened, details as JSON."""
        self.events.write(f"{time.monotonic() - self.start:.3f} {what} {json.dumps(details)}\n")
        self.events.flush()

    def tick(self, now: float) -> None:
        """If a command period has passed: decide (or stop) and publish one command, then the debug view."""
        if now < self.next_tick:
            return
        started = time.perf_counter()
        self.next_tick = max(self.next_tick + self.period, now)
        reason = self.watchdog.reason_to_stop(now)
        if reason is not None:
            kind = reason.split(" for ")[0]  # "camera silent for 0.52 s": log once, not every period
            if self.stopped_because is None or kind != self.stopped_because.split(" for ")[0]:
                self.event("stop", reason=reason)
                self.view.said(decision_message(None, None, self.odometry.phi, reason))
            self.stopped_because = reason
            self.send(0.0, 0.0)
            if reason.startswith("maximum run time"):
                self.outcome = "timeout"
            self.diagnose(now)
            return
        if self.stopped_because is not None:
            self.event("drive", after=self.stopped_because)
            self.stopped_because = None
        frame, phi = self.frames - 1, self.odometry.phi
        step = self.cycle.tick(self.clock(), self.frame, self.frame_time, self.odometry)
        if step.event is not None:
            self.event(step.event, phi=self.odometry.phi, x=self.odometry.x, y=self.odometry.y)
        self.send(step.linear, step.angular)
        decision = step.decision
        if decision is not None:
            self.compute_seconds.append(time.perf_counter() - started)
            self.latencies.append(self.clock() - self.frame_time)
            said = decision_message(decision, frame, phi, "docked" if decision.docked else "")
            self._record(self.decision_topic, "std_msgs/msg/String", {"data": json.dumps(said)})
            self.record(now, decision)
            shown = time.perf_counter()
            self.view.decided(decision, said, self.frame_stamp)
            self.view_seconds.append(time.perf_counter() - shown)
        if decision is not None and decision.docked:
            self.event("docked", fwd=decision.fwd, lat=decision.lat, phi=self.odometry.phi)
            self.halt()
            if self.gripper is not None:
                gripper = self._gripper_message()
                self.gripper.publish(gripper)
                if self.robot.gripper_type in BAG_TYPES:
                    self._record(self.robot.gripper_topic, self.robot.gripper_type, gripper)
                self.event("gripper", topic=self.robot.gripper_topic)
            self.outcome = "docked"
        self.diagnose(now)

    def diagnose(self, now: float) -> None:
        """The diagnostics topic, once a second: sensor ages, the command rate, the state."""
        while self.sent_at and self.sent_at[0] < now - 1.0:
            self.sent_at.popleft()
        ages = {f"{sensor}_age_s": "never" if last is None else round(now - last, 3)
                for sensor, last in self.watchdog.last.items()}  # fmt: skip
        state = self.outcome or (f"standing: {self.stopped_because}" if self.stopped_because else "driving")
        level = 1 if self.stopped_because else 0
        self.view.diagnose(now, state, level, {**ages, "command_rate_hz": len(self.sent_at), **self.counts,
                                               "phi": round(self.odometry.phi, 4)})  # fmt: skip

    def record(self, now: float, decision: Decision) -> None:
        """One decision to ``decisions.csv`` and TensorBoard."""
        step = self.counts["decisions"]
        self.counts["decisions"] += 1
        self.rows.writerow({"time_s": round(now - self.start, 4), "phi": round(self.odometry.phi, 5),
                            **decision.record(), "stopped_because": ""})  # fmt: skip
        self.log.flush()
        self.writer.add_scalar("ros2/found", float(decision.found), step)
        self.writer.add_scalar("ros2/unit", decision.unit, step)
        self.writer.add_scalar("ros2/probability", decision.probability, step)
        self.writer.add_scalar("ros2/linear", decision.linear, step)
        self.writer.add_scalar("ros2/angular", decision.angular, step)
        self.writer.add_scalar("ros2/phi", self.odometry.phi, step)

    def send(self, linear: float, angular: float) -> None:
        """Publish one command (speeds already limited by the controller; zero is always allowed)."""
        message = self.command_type()
        twist = message.twist if self.stamped else message
        if self.stamped:
            message.header.stamp = self.node.get_clock().now().to_msg()
        twist.linear.x, twist.angular.z = float(linear), float(angular)
        self.commands.publish(message)
        self._record(self.robot.command_topic, self.robot.command_type, message)
        self.sent_at.append(time.monotonic())
        self.counts["commands"] += 1
        self.counts["zero_commands"] += int(linear == 0.0 and angular == 0.0)

    def halt(self) -> None:
        """A zero command, sent a few times."""
        for _ in range(ZERO_REPEATS):
            self.send(0.0, 0.0)

    def wait_until_delivered(self, seconds: float = 1.0) -> None:
        """Block until the subscribers have the commands sent so far (the last stop), at most ``seconds``."""
        from rclpy.duration import Duration

        for publisher in (self.commands, self.gripper):
            if publisher is not None:
                publisher.wait_for_all_acked(Duration(nanoseconds=int(seconds * 1e9)))

    def _gripper_message(self) -> Any:
        message = self.gripper_type()
        if hasattr(message, "data"):
            message.data = type(message.data)(self.robot.gripper_value)
        return message

    def timings_ms(self) -> dict[str, dict[str, float | None]]:
        """Median and largest times (ms): frame stamp to command, the tick's start to command, the debug view.

        The latency is the frame's age when the tick starts (0 to a camera period, by how the camera's
        frames fall between the ticks) plus the decision's compute; the compute alone shows what the
        driver's own work (such as the debug view) adds.
        """

        def spread(seconds: list[float]) -> dict[str, float | None]:
            if not seconds:
                return {"median": None, "max": None}
            return {"median": round(1e3 * statistics.median(seconds), 2), "max": round(1e3 * max(seconds), 2)}

        return {"decision_latency_ms": spread(self.latencies), "decision_compute_ms": spread(self.compute_seconds),
                "debug_view_ms": spread(self.view_seconds)}  # fmt: skip

    def close(self) -> None:
        """Close the logs and finish the bag."""
        self.writer.close()
        self.log.close()
        self.events.close()
        if self.recorder is not None:
            self.recorder.close()


@contextlib.contextmanager
def bounded(seconds: float) -> Iterator[None]:
    """End the process (exit status 1) if the block takes over ``seconds``, every thread's stack on stderr.

    For the ROS middleware's teardown (destroying the node, shutting rclpy down), which DDS can hang (a
    driver once did not end after Ctrl-C); it runs once the robot's stop is delivered and the run's files
    and summary are written, so ending the process loses nothing. faulthandler's watchdog is a C thread:
    it fires even while the hang holds the GIL, and its stacks say where it hung.
    """
    faulthandler.dump_traceback_later(seconds, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


def deploy_ros2(options: DeployOptions, run_dir: Path, ros_args: list[str] | None = None) -> dict[str, Any]:
    """Drive the robot until docked, the run time is over, Ctrl-C/SIGTERM or an error; it stops on every path.

    ``ros_args``: the ROS arguments (``--ros-args ...``: parameters, remappings); None: those of this
    process's command line (:data:`sys.orig_argv`).
    """
    rclpy = import_rclpy()
    from rclpy.signals import SignalHandlerOptions

    if not isinstance(options.robot, Ros2Robot):
        raise DockbotError(f"deploy_ros2 needs robot=ros2, got robot={options.robot.name}")
    ros_args = split_ros_arguments(list(sys.orig_argv))[1] if ros_args is None else ros_args
    requested: list[str] = []
    previous = {s: signal.signal(s, lambda n, _f: requested.append(signal.Signals(n).name))
                for s in (signal.SIGINT, signal.SIGTERM)}  # fmt: skip
    rclpy.init(args=["dockbot", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    node = driver = None
    error: str | None = None
    try:
        node = rclpy.create_node(options.robot.node_name, automatically_declare_parameters_from_overrides=True)
        robot = declare_robot_parameters(node, options.robot)
        options = dataclasses.replace(options, robot=robot)
        view = DriverView(node, robot.debug, message_type)  # first: rviz2 finds the topics while the networks load
        controller, rl_path, eye_path = load_controller(options)
        run = {"checkpoint": str(rl_path), "eye": str(eye_path), "where_code": options.where_code,
               "dock_margin": controller.dock_margin, "robot": dataclasses.asdict(robot)}  # fmt: skip
        driver = RosDriver(node, robot, controller, run_dir, run, view)
        while driver.outcome is None and not requested:
            rclpy.spin_once(node, timeout_sec=min(0.02, driver.period / 4))
            driver.tick(time.monotonic())
        if requested:
            driver.outcome = requested[0]
    except Exception as failure:  # every failure stops the robot first, then is reported
        error = f"{type(failure).__name__}: {failure}"
        raise
    finally:
        if driver is not None:
            driver.halt()
            driver.event("end", outcome=driver.outcome, error=error)
            driver.wait_until_delivered()
            driver.close()
            if error is None:  # written before the teardown, which bounded() may cut short
                summary = _write_summary(driver, run, run_dir)
        with bounded(TEARDOWN_SECONDS):
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
        for number, handler in previous.items():
            signal.signal(number, handler)
    print(json.dumps(summary))
    return summary


def _write_summary(driver: RosDriver, run: dict[str, Any], run_dir: Path) -> dict[str, Any]:
    """The run's summary (outcome, counts, seconds, timings), written with its settings to ``summary.json``."""
    summary = {"outcome": driver.outcome, **driver.counts, "seconds": round(time.monotonic() - driver.start, 2),
               **driver.timings_ms()}  # fmt: skip
    record = {**summary, "checkpoint": run["checkpoint"], "eye": run["eye"], "dock_margin": run["dock_margin"],
              "robot": run["robot"]}  # fmt: skip
    if driver.robot.record:
        record["bag"] = str(run_dir / BAG_NAME)
    (run_dir / "summary.json").write_text(json.dumps(record, indent=2) + "\n")
    return summary
