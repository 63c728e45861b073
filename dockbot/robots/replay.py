"""``deploy.py robot=video robot.source=<run.mcap>``: a ROS 2 driver's recorded run, decided again frame for frame.

A bag the driver wrote (``robot.record=true``) holds every camera message it received, and for each of its
decisions the index of the frame it decided on and the heading φ it used (:mod:`dockbot.robots.ros2`). A
replay feeds exactly those frames and headings, in order, through a controller built as the driver's
was: the recorded tracking, search, crop, speeds, read-out calibration, docking margin and where code, and the
recorded checkpoints unless ``checkpoint=`` / ``eye=`` name others (to see what another network would
have decided). Each decision is compared with the recorded one: the same unit, action, sighting and
verdict, and every number within :data:`TOLERANCE`. ``decisions.csv`` has a row per decision (``same``:
whether it matched), ``summary.json`` the count and the first difference.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from dockbot.data.bags import bag_topics, frame_of, is_bag, read_messages, recorded_run
from dockbot.errors import DockbotError
from dockbot.robots.common import load_controller
from dockbot.robots.controller import DriveConfig
from dockbot.robots.messages import FrameCrop
from dockbot.robots.options import DeployOptions, VideoRobot
from dockbot.robots.ros2_debug import decision_message
from dockbot.robots.video import decision_outputs, deploy_video, end_run

TOLERANCE = 1e-5  # numbers of a replayed decision may differ this much (another CPU may round differently)
EXACT = ("found", "fresh", "unit", "action", "docked")  # what must be equal
KEPT_FRAMES = 64  # frames held back for the decisions still to come (a decision's frame is its newest)
COLUMNS = ("frame", "time_s", "phi", "action", "recorded_action", "probability", "recorded_probability", "docked",
           "same")  # fmt: skip


def deploy_footage(options: DeployOptions, run_dir: Path) -> dict[str, Any]:
    """``deploy.py robot=video``: a ROS 2 driver's recorded run replayed (:func:`deploy_replay`), other footage played.

    Returns the summary: a replay's counts of identical decisions, or the footage's (:func:`deploy_video`).
    """
    source = getattr(options.robot, "source", None)
    run = recorded_run(source) if source is not None and is_bag(source) else None
    if run is None:
        return deploy_video(options, run_dir)
    print(f"{source} is a recorded run of the ROS 2 driver: replaying its decisions with its settings",
          file=sys.stderr)  # fmt: skip
    return deploy_replay(options, run_dir, run)


def replay_options(options: DeployOptions, run: dict[str, Any]) -> DeployOptions:
    """``options`` with the recorded driver's controller settings, and its checkpoints where none are named."""
    robot, recorded = options.robot, run["robot"]
    if not isinstance(robot, VideoRobot):
        raise DockbotError(f"a replay needs robot=video, got robot={robot.name}")
    robot = dataclasses.replace(robot, track_steps=recorded["track_steps"], search_steps=recorded["search_steps"],
                                calibration=recorded["calibration"], dock_margin=run["dock_margin"],
                                crop=FrameCrop(**recorded["crop"]), drive=DriveConfig(**recorded["drive"]))  # fmt: skip
    return dataclasses.replace(options, robot=robot, checkpoint=options.checkpoint or run["checkpoint"],
                               eye=options.eye or run["eye"], where_code=run["where_code"])  # fmt: skip


def recorded_decisions(source: Any, run: dict[str, Any]) -> Iterator[tuple[float, np.ndarray, dict[str, Any]]]:
    """``(seconds since the first frame, the frame decided on, the recorded decision)`` of each decision, in order."""
    topics = bag_topics(Path(str(source)))
    camera, decisions = run["camera_topic"], run["decision_topic"]
    for topic in (camera, decisions):
        if topic not in topics:
            raise DockbotError(f"the bag {source} has no topic {topic} of its recorded run; its topics: {topics}")
    frames: dict[int, tuple[float, np.ndarray]] = {}
    count, first = 0, None
    for topic, log_time, decoded in read_messages(source, [camera, decisions]):
        if topic == camera:
            first = log_time if first is None else first
            frames[count] = ((log_time - first) * 1e-9, frame_of(topics[camera], decoded))
            frames.pop(count - KEPT_FRAMES, None)
            count += 1
            continue
        recorded = json.loads(decoded.data)
        if recorded.get("frame") not in frames:
            raise DockbotError(f"the bag {source} has a decision on camera frame {recorded.get('frame')}, which it "
                               f"does not hold (it holds {count} frames)")  # fmt: skip
        time_s, rgb = frames[recorded["frame"]]
        yield time_s, rgb, recorded


def differences(recorded: dict[str, Any], again: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
    """The fields in which two decision messages differ: :data:`EXACT` ones at all, numbers by > :data:`TOLERANCE`."""

    def numbers_differ(a: Any, b: Any) -> bool:
        if isinstance(a, list) and isinstance(b, list):
            return len(a) != len(b) or any(numbers_differ(x, y) for x, y in zip(a, b, strict=True))
        if a is None or b is None:
            return a is not b
        return not math.isclose(a, b, rel_tol=0.0, abs_tol=TOLERANCE)

    differ = {key: (recorded.get(key), again.get(key)) for key in EXACT if recorded.get(key) != again.get(key)}
    for key in ("col", "row", "fwd", "lat", "probability", "probabilities", "linear", "angular"):
        if numbers_differ(recorded.get(key), again.get(key)):
            differ[key] = (recorded.get(key), again.get(key))
    return differ


def deploy_replay(options: DeployOptions, run_dir: Path, run: dict[str, Any]) -> dict[str, Any]:
    """Decide again on each recorded decision's frame and φ; decisions.csv, annotated.mp4, summary.json."""
    options = replay_options(options, run)
    robot = options.robot
    controller, rl_path, eye_path = load_controller(options)
    decisions, same, first_difference = 0, 0, None
    recorded_run = recorded_decisions(robot.source, run)
    with decision_outputs(run_dir, COLUMNS, robot.video, recorded_run) as (interrupt, source, writer, movie):
        for time_s, rgb, recorded in source:
            decision = controller.decide(rgb, recorded["phi"])
            again = decision_message(decision, recorded["frame"], recorded["phi"])
            differ = differences(recorded, again)
            if differ and first_difference is None:
                first_difference = {"decision": decisions, "frame": recorded["frame"],
                                    "fields": {key: list(pair) for key, pair in differ.items()}}  # fmt: skip
            writer.writerow({"frame": recorded["frame"], "time_s": round(time_s, 4), "phi": round(recorded["phi"], 5),
                             "action": decision.action, "recorded_action": recorded["action"],
                             "probability": round(decision.probability, 5),
                             "recorded_probability": round(recorded["probability"], 5), "docked": decision.docked,
                             "same": not differ})  # fmt: skip
            movie.add(time_s, rgb, decision)
            decisions, same = decisions + 1, same + (not differ)
            if interrupt.requested or (robot.max_frames is not None and decisions >= robot.max_frames):
                break
        if not decisions:
            raise DockbotError(f"the bag {robot.source} holds a driver's run without a decision")
    summary = {"decisions": decisions, "identical": same, "identical_share": round(same / decisions, 4),
               "first_difference": first_difference}  # fmt: skip
    record = {**summary, "checkpoint": str(rl_path), "eye": str(eye_path), "source": str(robot.source),
              "recorded_checkpoint": run["checkpoint"], "recorded_eye": run["eye"]}  # fmt: skip
    return end_run(run_dir, summary, record, interrupt, decisions, "decisions")
