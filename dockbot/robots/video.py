"""``deploy.py robot=video``: the trained network on real footage, to check the eye before the robot moves.

Frames come from OpenCV's ``VideoCapture`` (a camera index, a video file or a stream URL) or from a
rosbag2 bag (:mod:`dockbot.data.bags`); the heading φ from an odometry log (a CSV with columns time, phi:
seconds from the first frame, radians), else from the bag's odometry, else a fixed value. For every
frame the run folder gets a row of ``decisions.csv`` (what the eye saw, the chosen motor unit and its
probability, the command it would send) and, by default, a frame of ``annotated.mp4`` (the frame, the
where activity, an arrow for the action). Nothing moves. ``deploy.py`` replays a bag the ROS 2 driver
recorded (``robot.record``) instead: its decisions taken again, on their frames, and compared
(:func:`dockbot.robots.replay.deploy_footage`).
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from dockbot.data.bags import is_bag, read_bag
from dockbot.data.tables import read_number_table
from dockbot.errors import DockbotError
from dockbot.movies import PANEL_ZOOM, MovieWriter, where_panel
from dockbot.outputs import published_text, write_json
from dockbot.robots.common import load_controller
from dockbot.robots.controller import Decision
from dockbot.robots.options import DeployOptions, VideoRobot
from dockbot.signals import Interrupt

COLUMNS = ("frame", "time_s", "phi", "found", "col", "row", "fwd", "lat", "action", "probability", "docked",
           "linear", "angular")  # fmt: skip
RATE_FRAMES = 30  # the first frames, whose times set the annotated movie's frame rate
ARROWS = {"forward": (0, -1), "backward": (0, 1), "left": (-1, 0), "right": (1, 0)}  # as seen in the image


def open_source(source: Any) -> cv2.VideoCapture:
    """A ``VideoCapture`` of a camera index (a whole number), a video file or a stream URL; one clear error if not."""
    if source is None or (isinstance(source, str) and not source.strip()):
        raise DockbotError("robot=video needs robot.source: a camera index, a video file or a stream URL")
    is_index = isinstance(source, int) or (isinstance(source, str) and source.strip().isdigit())
    if not is_index and "://" not in str(source) and not Path(str(source)).is_file():
        raise DockbotError(f"video source {source} is not a camera index, an existing file or a stream URL")
    capture = cv2.VideoCapture(int(source) if is_index else str(source))
    if not capture.isOpened():
        capture.release()
        raise DockbotError(f"video source {source} does not open")
    return capture


def read_angle_log(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and headings φ (rad) of an odometry log CSV with columns time, phi, sorted by time."""
    rows = read_number_table(path, ("time", "phi"), "odometry log")
    log = np.array(sorted(rows))
    return log[:, 0], log[:, 1]


def annotated_frame(rgb: np.ndarray, decision: Decision) -> np.ndarray:
    """The frame (scaled to the movie panels' height), the where activity, the action as an arrow; BGR uint8."""
    height = 16 * PANEL_ZOOM
    width = max(2, round(rgb.shape[1] * height / rgb.shape[0]) // 2 * 2)
    frame = cv2.resize(np.ascontiguousarray(rgb[:, :, ::-1]), (width, height), interpolation=cv2.INTER_AREA)
    centre = (width // 2, height // 2)
    if decision.action in ARROWS:
        dx, dy = ARROWS[decision.action]
        tip = (centre[0] + dx * height // 3, centre[1] + dy * height // 3)
        cv2.arrowedLine(frame, centre, tip, (0, 255, 255), 3, cv2.LINE_AA, tipLength=0.3)
    label = "docked" if decision.docked else f"{decision.action} {decision.probability:.2f}"
    cv2.putText(frame, label, (6, height - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    activity = decision.activity if decision.activity is not None else np.zeros((16, 24))
    return np.concatenate([frame, where_panel(activity, decision.found)], axis=1)


def video_frames(robot: VideoRobot) -> Iterator[tuple[float, np.ndarray, float]]:
    """``(time s, RGB frame, φ)`` of every frame of ``robot.source``: a bag, or what OpenCV opens (module docstring)."""
    times, angles = read_angle_log(robot.angle_log) if robot.angle_log else (None, None)
    angle, fps = robot.angle, robot.fps

    def heading(time_s: float, recorded: float | None) -> float:
        if times is not None:
            return float(np.interp(time_s, times, angles))
        return angle if recorded is None else recorded

    if is_bag(robot.source):
        for frame in read_bag(robot.source, robot.image_topic, robot.odom_topic):
            yield frame.time_s, frame.rgb, heading(frame.time_s, frame.phi)
        return
    capture = open_source(robot.source)
    try:
        fps = fps or float(capture.get(cv2.CAP_PROP_FPS) or 0)
        if times is not None and not fps > 0:
            raise DockbotError(f"video source {robot.source} does not say its frame rate; set robot.fps for the "
                               "angle log")  # fmt: skip
        index = 0
        while True:
            ok, bgr = capture.read()
            if not ok:
                return
            time_s = index / fps if fps > 0 else math.nan
            yield time_s, np.ascontiguousarray(bgr[:, :, ::-1]), heading(time_s, None)
            index += 1
    finally:
        capture.release()


def deploy_video(options: DeployOptions, run_dir: Path) -> dict[str, Any]:
    """Run the chained network on every frame of ``robot.source``; write decisions.csv, annotated.mp4, summary.

    Both files are written as the frames come (the movie's frame rate from the first frames' times), so
    memory stays flat in the number of frames, and a live camera can run until Ctrl-C or SIGTERM: the
    frame being seen is finished, and the files and the summary hold every frame up to it.
    """
    robot = options.robot
    if not isinstance(robot, VideoRobot):
        raise DockbotError(f"deploy_video needs robot=video, got robot={robot.name}")
    controller, rl_path, eye_path = load_controller(options)
    limit = robot.max_frames
    frames, found, docked, actions = 0, 0, 0, Counter()
    with decision_outputs(run_dir, COLUMNS, robot.video, video_frames(robot)) as (interrupt, source, writer, movie):
        for time_s, rgb, phi in source:
            decision = controller.decide(rgb, phi)
            writer.writerow({"frame": frames, "time_s": round(time_s, 4), "phi": round(phi, 5), **decision.record()})
            movie.add(time_s, rgb, decision)
            frames, found, docked = frames + 1, found + decision.found, docked + decision.docked
            actions[decision.action] += 1
            if interrupt.requested or (limit is not None and frames >= limit):
                break
        if not frames:
            raise DockbotError(f"no camera frames from video source {robot.source}")
    summary = {"frames": frames, "seen": round(found / frames, 4), "docked_frames": docked,
               "actions": dict(sorted(actions.items()))}  # fmt: skip
    record = {**summary, "checkpoint": str(rl_path), "eye": str(eye_path), "source": str(robot.source),
              "dock_margin": controller.dock_margin}  # fmt: skip
    return end_run(run_dir, summary, record, interrupt, frames, "frames")


@contextlib.contextmanager
def decision_outputs(
    run_dir: Path, columns: tuple[str, ...], movie: bool, source: Iterator
) -> Iterator[tuple[Interrupt, Iterator, csv.DictWriter, AnnotatedMovie]]:
    """A run over frames: Ctrl-C and SIGTERM caught, ``source`` closed, decisions.csv and annotated.mp4 as they come."""
    with (
        Interrupt() as interrupt,
        contextlib.closing(source),
        published_text(run_dir / "decisions.csv", newline="") as handle,
        AnnotatedMovie(run_dir / "annotated.mp4", enabled=movie) as annotated,
    ):
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        yield interrupt, source, writer, annotated


def end_run(run_dir: Path, summary: dict[str, Any], record: dict[str, Any], interrupt: Interrupt, count: int,
            what: str) -> dict[str, Any]:  # fmt: skip
    """Write ``record`` to summary.json, print ``summary``; after a stop signal, say so and end (``count`` ``what``)."""
    if interrupt.requested:
        record["interrupted"] = {"signal": interrupt.signal.name, what: count}
    write_json(run_dir / "summary.json", record)
    print(json.dumps(summary))
    if interrupt.requested:
        interrupt.end(f"{interrupt.describe()} after {count} {what}; the files in {run_dir} hold them")
    return summary


class AnnotatedMovie:
    """``annotated.mp4`` written as the frames come; its frame rate from the first :data:`RATE_FRAMES` frames' times."""

    def __init__(self, path: Path, enabled: bool) -> None:
        self.path, self.enabled = path, enabled
        self._held: list[tuple[float, np.ndarray]] = []  # the first frames, until the frame rate is known
        self._movie: MovieWriter | None = None

    def __enter__(self) -> AnnotatedMovie:
        return self

    def __exit__(self, kind: type[BaseException] | None, *rest: object) -> None:
        if kind is None and self._held:
            self._start()
        if self._movie is not None:
            self._movie.__exit__(kind, *rest)

    def add(self, time_s: float, rgb: np.ndarray, decision: Decision) -> None:
        """The annotated frame of this decision."""
        if not self.enabled:
            return
        frame = annotated_frame(rgb, decision)
        if self._movie is not None:
            self._movie.add(frame)
            return
        self._held.append((time_s, frame))
        if len(self._held) == RATE_FRAMES:
            self._start()

    def _start(self) -> None:
        self._movie = MovieWriter(self.path, _frame_rate([time_s for time_s, _ in self._held]))
        for _, frame in self._held:
            self._movie.add(frame)
        self._held = []


def _frame_rate(times: list[float]) -> float:
    """The movie's frame rate from the frames' times (their median gap); 10 where the times say nothing."""
    gaps = np.diff(np.asarray(times, dtype=float))
    gaps = gaps[np.isfinite(gaps) & (gaps > 0)]
    return float(1 / np.median(gaps)) if gaps.size else 10.0
