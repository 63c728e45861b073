"""A fake robot base on ROS 2, for trying ``deploy.py robot=ros2`` without a robot.

    python -m dockbot.robots.fake_base --start 6,1,0 --out result.json [--silent-after 2] [--plain]
    python -m dockbot.robots.fake_base --start 6,1,0 --out result.json --mode hold --latency 0.033 --jitter 0.02

It listens to the command topic and moves a simulated robot by the world's kinematics (Eq. 1).
``--mode step``: each command moves it ``linear * period * px_per_m`` forward and turns it
``angular * period``, where ``period`` is the driver's command period (one world step per command).
``--mode hold``: as a real base, it holds the last command and integrates it over real time (each
command taking effect up to ``--jitter`` seconds late), and its camera shows the pose of ``--latency``
seconds ago. It publishes odometry (position and yaw in its odom frame, from an arbitrary start yaw so
that unwrapping is exercised) and the camera frames of :mod:`dockbot.world.camera`, and stops publishing
``--silent-after`` seconds after the first moving command, to test the driver's timeout. It ends when
the world says hit or lost, when the gripper command comes (``docked`` if the robot stood still on a pose
the world calls docked, else ``false_dock``), after ``--duration`` or on Ctrl-C (SIGINT; exit
status 130), and writes what happened to ``--out``: the outcome, the moves, whether the gripper
command came and on what pose, the command rate, and when the first zero command came after the sensors
went silent.
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import random
import signal
import sys
import time

import numpy as np
import torch

from dockbot.data.bags import BagRecorder
from dockbot.robots.ros2 import import_rclpy, message_type
from dockbot.signals import STOP_SIGNALS, Interrupt
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.docking import OUTCOME_NAMES, Outcome, WorldConfig, classify

PLAIN = {"table_photo": None, "floor_photo": None, "table_colour": [0.5, 0.5, 0.5], "floor_colour": [0.3, 0.3, 0.3]}
START_YAW = 3.0  # the odometry's yaw at the start: near +pi, so a left turn wraps around


def main(argv: list[str] | None = None) -> None:
    """Run the fake base until the episode ends or ``--duration``; write ``--out``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--start", required=True, help="x,y,phi of the start pose (px, px, rad)")
    parser.add_argument("--out", required=True)
    parser.add_argument("--period", type=float, default=0.1, help="the driver's command period (s)")
    parser.add_argument("--px-per-m", type=float, default=100.0)
    parser.add_argument("--sensor-hz", type=float, default=20.0)
    parser.add_argument(
        "--silent-after",
        type=float,
        default=None,
        help="stop publishing sensors this many seconds after the first moving command",
    )
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--grace", type=float, default=1.0, help="seconds it stays on after a hit or a loss")
    parser.add_argument("--zoom", type=int, default=10, help="camera frames are 24x16 times this")
    parser.add_argument("--plain", action="store_true", help="plain table and floor instead of photos")
    parser.add_argument("--camera-topic", default="/camera/image_raw")
    parser.add_argument("--odom-topic", default="/odom")
    parser.add_argument("--command-topic", default="/cmd_vel")
    parser.add_argument("--gripper-topic", default="/gripper/close")
    parser.add_argument(
        "--mode",
        choices=["step", "hold"],
        default="step",
        help="step: one world step per command; hold: a real base's held command over real time",
    )
    parser.add_argument("--latency", type=float, default=0.0, help="hold: the camera shows the pose this long ago (s)")
    parser.add_argument("--jitter", type=float, default=0.0, help="hold: each command takes effect up to this late (s)")
    parser.add_argument(
        "--physics-hz", type=float, default=200.0, help="hold: how often the held command is integrated"
    )
    parser.add_argument("--seed", type=int, default=0, help="hold: seeds the jitter")
    parser.add_argument("--record", default=None, help="record the frames and odometry it publishes to this .mcap bag")
    args = parser.parse_args(argv)
    rclpy = import_rclpy()
    from rclpy.duration import Duration
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.time import Time

    world = WorldConfig()
    camera = Camera(CameraConfig.from_mapping(PLAIN if args.plain else {}), world)
    x, y, phi = (float(v) for v in args.start.split(","))
    from rclpy.signals import SignalHandlerOptions

    # Ctrl-C and SIGTERM are this program's to handle: rclpy's own handlers would shut its context down in
    # the middle of spin_once, and the base would end with a traceback instead of its result.
    interrupt = Interrupt()
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("dockbot_fake_base")
    sensor_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
    command_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
    image_type, odometry_type = message_type("sensor_msgs/msg/Image"), message_type("nav_msgs/msg/Odometry")
    images = node.create_publisher(image_type, args.camera_topic, sensor_qos)
    odometry = node.create_publisher(odometry_type, args.odom_topic, sensor_qos)
    state = {"pose": [x, y, phi], "outcome": Outcome.RUNNING, "moves": 0, "gripper": False, "ended_at": None,
             "command_times": [], "last_command": None, "first_move": None, "zero_after_silence": None,
             "moving_after_silence": 0, "odom": [0.0, 0.0], "held": (0.0, 0.0), "gripper_pose": None,
             "false_dock": False}  # fmt: skip
    start = time.monotonic()
    pending: collections.deque = collections.deque()  # hold: (time it takes effect, linear, angular)
    history: collections.deque = collections.deque()  # hold: (time, pose) for the camera's latency
    jitter = random.Random(args.seed)

    def move(distance_px: float, turn: float, now: float) -> None:
        """Move the robot by Eq. 1 (and its odometry: forward is (cos yaw, sin yaw)); end on hit or lost."""
        px, py, pphi = state["pose"]
        yaw = START_YAW + pphi
        state["odom"][0] += distance_px / args.px_per_m * math.cos(yaw)
        state["odom"][1] += distance_px / args.px_per_m * math.sin(yaw)
        pose = [px - distance_px * math.cos(pphi), py - distance_px * math.sin(pphi), pphi + turn]
        state["pose"] = pose
        outcome = int(classify(world, *(torch.tensor([v]) for v in pose))[0])
        if outcome in (Outcome.HIT, Outcome.LOST):  # docked is the driver's to say (the gripper command)
            state["outcome"], state["ended_at"] = outcome, now

    def silence_start() -> float | None:
        if args.silent_after is None or state["first_move"] is None:
            return None
        return state["first_move"] + args.silent_after

    def silent(now: float) -> bool:
        begins = silence_start()
        return begins is not None and now >= begins

    def on_command(message: object) -> None:
        now = time.monotonic()
        twist = getattr(message, "twist", message)
        linear, angular = float(twist.linear.x), float(twist.angular.z)
        state["command_times"].append(now - start)
        state["last_command"] = [linear, angular]
        moving = linear != 0.0 or angular != 0.0
        if moving and state["first_move"] is None:
            state["first_move"] = now
        if silent(now):
            if not moving and state["zero_after_silence"] is None:
                state["zero_after_silence"] = now - silence_start()
            state["moving_after_silence"] += int(moving and state["zero_after_silence"] is None)
        if state["outcome"] != Outcome.RUNNING:
            return
        if args.mode == "hold":
            pending.append((now + jitter.uniform(0.0, args.jitter), linear, angular))
        elif moving:
            state["moves"] += 1
            move(linear * args.period * args.px_per_m, angular * args.period, now)

    def physics() -> None:
        """Hold mode: take the commands that are due, integrate the held one since the last call."""
        now = time.monotonic()
        elapsed = now - state.setdefault("physics_at", now)
        state["physics_at"] = now
        if state["outcome"] == Outcome.RUNNING and any(state["held"]):
            move(state["held"][0] * elapsed * args.px_per_m, state["held"][1] * elapsed, now)
        while pending and pending[0][0] <= now:
            _, linear, angular = pending.popleft()
            state["moves"] += int(any((linear, angular)) and not any(state["held"]))
            state["held"] = (linear, angular)
        history.append((now, list(state["pose"])))
        while len(history) > 1 and history[1][0] <= now - args.latency:
            history.popleft()

    def on_gripper(message: object) -> None:
        state["gripper"] = True
        pose = state["pose"]
        state["gripper_pose"] = [round(v, 4) for v in pose]
        if state["outcome"] == Outcome.RUNNING:
            standing = not any(state["held"]) and not any(any(command[1:]) for command in pending)
            docked = int(classify(world, *(torch.tensor([v]) for v in pose))[0]) == Outcome.DOCKED
            state["false_dock"] = not (standing and docked)
            state["outcome"], state["ended_at"] = Outcome.DOCKED, time.monotonic()

    node.create_subscription(message_type("geometry_msgs/msg/Twist"), args.command_topic, on_command, command_qos)
    node.create_subscription(message_type("std_msgs/msg/Bool"), args.gripper_topic, on_gripper, command_qos)

    def publish() -> None:
        if silent(time.monotonic()):
            return
        if args.mode == "hold":
            physics()  # the frame and the odometry show the pose of their stamps, however late this call came
        px, py, pphi = history[0][1] if args.mode == "hold" and history else state["pose"]
        frame = camera.render(torch.tensor([px]), torch.tensor([py]), torch.tensor([pphi]))[0]
        rgb = (255 * frame.permute(1, 2, 0).numpy()).round().astype(np.uint8)
        rgb = np.repeat(np.repeat(rgb, args.zoom, 0), args.zoom, 1)
        image = image_type()
        image.height, image.width, image.encoding, image.step = rgb.shape[0], rgb.shape[1], "rgb8", 3 * rgb.shape[1]
        image.data = rgb.tobytes()
        now = node.get_clock().now()
        image.header.stamp = (now - Duration(seconds=args.latency if args.mode == "hold" else 0.0)).to_msg()
        images.publish(image)
        odom = odometry_type()
        odom.header.stamp = now.to_msg()
        odom.pose.pose.position.x, odom.pose.pose.position.y = state["odom"]
        yaw = math.remainder(START_YAW + state["pose"][2], 2 * math.pi)
        if recorder is not None:  # the odometry first: a frame and its odometry can have the same stamp
            recorder.odometry(now.nanoseconds, yaw)
            recorder.image(Time.from_msg(image.header.stamp).nanoseconds, rgb)
        odom.pose.pose.orientation.z, odom.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        odometry.publish(odom)

    recorder = BagRecorder(args.record) if args.record else None
    node.create_timer(1.0 / args.sensor_hz, publish)
    if args.mode == "hold":
        node.create_timer(1.0 / args.physics_hz, physics)
    print("fake base: ready", file=sys.stderr, flush=True)  # from here a signal ends it with its result
    try:
        while time.monotonic() - start < args.duration and not interrupt.requested:
            rclpy.spin_once(node, timeout_sec=0.01)
            ended = state["ended_at"]
            if ended is not None and (state["gripper"] or time.monotonic() - ended > args.grace):
                break
            begins = silence_start()
            if state["zero_after_silence"] is not None and time.monotonic() > begins + 1.0:
                break
    finally:
        for sig in STOP_SIGNALS:  # from here a second signal must not lose the result
            signal.signal(sig, signal.SIG_IGN)
        # The command rate from the gaps between commands; a stop sent several times at once is one command.
        gaps = np.diff(state["command_times"])
        times = gaps[gaps > 0.005] if (gaps > 0.005).sum() >= 2 else np.array([math.nan])
        outcome = "running" if state["outcome"] == Outcome.RUNNING else OUTCOME_NAMES[state["outcome"] - 1]
        result = {"outcome": "false_dock" if state["false_dock"] else outcome, "mode": args.mode,
                  "gripper_pose": state["gripper_pose"],
                  "moves": state["moves"], "final": [round(v, 4) for v in state["pose"]], "gripper": state["gripper"],
                  "commands": len(state["command_times"]), "command_rate_hz": round(float(1 / np.median(times)), 2),
                  "last_command": state["last_command"],
                  "zero_after_silence_s": state["zero_after_silence"],
                  "moving_after_silence": state["moving_after_silence"]}  # fmt: skip
        with open(args.out, "w") as handle:
            json.dump(result, handle, indent=2)
        if recorder is not None:
            recorder.close()
        node.destroy_node()
        rclpy.try_shutdown()
    if interrupt.requested:  # Ctrl-C (or a test's signal) ends the run as --duration would, quietly
        interrupt.end(f"fake base: {interrupt.describe()}; wrote {args.out}")


if __name__ == "__main__":
    main()
