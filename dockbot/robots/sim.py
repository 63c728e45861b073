"""``deploy.py robot=sim``: a trained rl checkpoint drives simulated robots from seeded or given starts."""

from __future__ import annotations

import contextlib
import csv
import json
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import torch

from dockbot.data.photos import DataConfig, PhotoSplit, load_photo_sets
from dockbot.errors import DockbotError
from dockbot.evaluation import EPISODE_OUTCOMES, Episodes, EpisodeTally, run_episodes
from dockbot.figures import save_top_view
from dockbot.movies import FrameRecorder, episode_frames, write_movie
from dockbot.outputs import published_text, write_json
from dockbot.perception import PerceptEncoder
from dockbot.robots.common import load_matching_eye, load_motor_units
from dockbot.robots.options import DeployOptions
from dockbot.runtime.calibration import CALIBRATION_FILE, ReadoutCalibration, dock_margin_setting, fit_calibration
from dockbot.runtime.eye import Eye
from dockbot.runtime.pilot import ChainedNetwork, Perception, oracle_perception
from dockbot.runtime.policy import RLModel, greedy_policy, sampled_policy
from dockbot.runtime.tracking import TargetTracker
from dockbot.signals import Interrupt
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.docking import WorldConfig, check_dock_margin, stream_starts
from dockbot.world.starts import read_starts

EPISODE_COLUMNS = ["episode", "x", "y", "phi", "outcome", "steps", "final_x", "final_y", "final_phi"]
PATH_COLUMNS = ["episode", "step", "x", "y", "phi"]


class EpisodeWriter:
    """``episodes.csv`` (one row an episode) and, with ``paths``, ``paths.csv`` (one row a pose), batch by batch.

    Each batch's rows are written when it ends, so no more than one batch is ever held. Use it as a
    context manager: the files appear under their names when it ends cleanly, both with the same
    episodes, and on an error neither is left torn (:mod:`dockbot.outputs`).
    """

    def __init__(self, run_dir: Path, paths: bool) -> None:
        names = [run_dir / "episodes.csv", *([run_dir / "paths.csv"] if paths else [])]
        self._files = contextlib.ExitStack()
        handles = [self._files.enter_context(published_text(name, newline="")) for name in names]
        self._writers = [csv.writer(handle) for handle in handles]
        for out, header in zip(self._writers, (EPISODE_COLUMNS, PATH_COLUMNS), strict=False):
            out.writerow(header)
        self.written = 0  # episodes so far: the first episode number of the next batch

    def __enter__(self) -> EpisodeWriter:
        return self

    def __exit__(self, *exc: Any) -> None:
        self._files.__exit__(*exc)

    def write(self, episodes: Episodes) -> None:
        """The rows of the next batch of episodes (its ``path`` is needed with ``paths``)."""
        episodes_out = self._writers[0]
        for i in range(episodes.outcome.numel()):
            episodes_out.writerow([self.written + i, *_round(episodes.start[i]),
                                   EPISODE_OUTCOMES[int(episodes.outcome[i]) - 1], int(episodes.steps[i]),
                                   *_round(episodes.final[i])])  # fmt: skip
        if len(self._writers) > 1:
            if episodes.path is None:
                raise ValueError("paths.csv needs the episodes' paths (run_episodes(record_path=True))")
            paths_out = self._writers[1]
            for i in range(episodes.outcome.numel()):
                for step in range(int(episodes.steps[i]) + 1):
                    paths_out.writerow([self.written + i, step, *_round(episodes.path[step, i])])
        self.written += episodes.outcome.numel()


class StartQueue:
    """Start poses handed out ``n`` at a time from blocks of any size (a seeded stream, or a file's rows)."""

    def __init__(self, blocks: Iterator[torch.Tensor]) -> None:
        self._blocks, self._held = blocks, torch.empty(0, 3)

    def take(self, count: int) -> torch.Tensor:
        """The next ``count`` starts ``(count, 3)`` (fewer only when the blocks run out)."""
        if self._held.shape[0] >= count:  # most batches: a slice of the block held, no copy
            taken, self._held = self._held[:count], self._held[count:]
            return taken
        parts, have = [self._held], self._held.shape[0]
        while have < count:
            block = next(self._blocks, None)
            if block is None:
                break
            parts.append(block)
            have += block.shape[0]
        held = torch.cat(parts)
        self._held = held[count:]
        return held[:count]


def _round(pose: torch.Tensor) -> list[float]:
    return [round(float(v), 6) for v in pose]


def batch_bounds(count: int, batch: int, first: int = 0) -> Iterator[tuple[int, int]]:
    """``(begin, end)`` of each batch of ``count`` episodes: ``batch`` at a time, the first at least ``first``."""
    begin = 0
    while begin < count:
        end = min(count, begin + (max(batch, first) if begin == 0 else batch))
        yield begin, end
        begin = end


def deploy_sim(options: DeployOptions, run_dir: Path) -> dict[str, Any]:
    """Load the checkpoint, run the episodes, write CSVs and top views; print the summary JSON last.

    The episodes run ``batch_episodes`` at a time (the movies' robots all in the first batch), and each
    batch's rows are written as it ends, so memory stays flat in the number of starts.
    """
    model, path = load_motor_units(options)
    seed, top_views, paths = options.seed, options.top_views, options.paths
    if options.starts:
        given = read_starts(options.starts, model.world)
        count, starts = given.shape[0], StartQueue(iter([given]))
    else:
        count = options.episodes
        starts = StartQueue(stream_starts(model.world, count, seed))  # drawn a batch at a time: flat memory
    policy = greedy_policy(model.network) if options.greedy else sampled_policy(model.network)
    generator = torch.Generator().manual_seed(seed)
    recorder = _recorder(options, count)
    sensing = _sensing(options, model, recorder is not None)
    if sensing.network is not None and sensing.network.calibration is not None:  # for a robot's robot.calibration
        sensing.network.calibration.save(run_dir / CALIBRATION_FILE)
    tally = EpisodeTally()
    tracked_steps, seconds = 0, 0.0
    # Ctrl-C or SIGTERM: the batch running ends, and every file holds the episodes done so far.
    with Interrupt() as interrupt, EpisodeWriter(run_dir, paths) as writer:
        for begin, end in batch_bounds(count, options.batch_episodes, recorder.count if recorder else 0):
            if interrupt.requested:
                break
            batch_recorder = recorder if begin == 0 else None
            perception = sensing.batch(end - begin, batch_recorder)
            began = time.perf_counter()
            episodes = run_episodes(model.world, model.encoder, policy, starts.take(end - begin), generator,
                                    paths or begin < top_views or batch_recorder is not None, perception.perceive,
                                    sensing.keep_blind_steps,
                                    perception.tracker.moved if perception.tracker else None,
                                    sensing.search_steps, sensing.dock_margin)  # fmt: skip
            seconds += time.perf_counter() - began
            writer.write(episodes)
            for i in range(begin, min(top_views, end)):
                poses = episodes.path[: episodes.steps[i - begin] + 1, i - begin].numpy()
                save_top_view(run_dir / f"top_view_{i}.png", model.world, poses)
            if batch_recorder is not None:
                write_movies(run_dir / "movies", model.world, episodes, perception.final_frames, recorder,
                             options.video_fps, seed)  # fmt: skip
            tracked_steps += perception.tracker.tracked_steps if perception.tracker else 0
            tally.add(episodes)
    summary = {**tally.summary(), "perception": options.perception}
    if sensing.track_steps:
        summary["tracked_steps"] = tracked_steps
    if interrupt.requested:
        summary["interrupted"] = {"signal": interrupt.signal.name, "episodes": tally.episodes, "of": count}
    record = {**summary, "checkpoint": str(path), "episodes_seconds": round(seconds, 2), **sensing.record}
    write_json(run_dir / "summary.json", record)
    print(f"checkpoint: {path}")
    print(json.dumps(summary))
    if interrupt.requested:
        interrupt.end(f"{interrupt.describe()} after {tally.episodes} of {count} episodes; the files in {run_dir} "
                      "hold them")  # fmt: skip
    return summary


def _recorder(options: DeployOptions, episodes: int) -> FrameRecorder | None:
    """With ``video=true``: a recorder of the first ``video_episodes`` episodes (null: all of them)."""
    if not options.video:
        return None
    count = episodes if options.video_episodes is None else options.video_episodes
    return FrameRecorder(min(count, episodes))


def write_movies(folder: Path, world: WorldConfig, episodes: Episodes, perceive: Perception, recorder: FrameRecorder,
                 fps: float, seed: int = 0) -> list[Path]:  # fmt: skip
    """``episode_NNNN.mp4`` for every recorded episode: each decision's frame, then the final pose.

    ``perceive`` must be the perception that feeds ``recorder``: it is called once more on the final poses.
    """
    final = episodes.final[: recorder.count]
    perceive(
        final[:, 0],
        final[:, 1],
        final[:, 2],
        torch.Generator().manual_seed(seed),
        torch.ones(len(final), dtype=torch.bool),
    )
    written = []
    for i in range(recorder.count):
        steps = int(episodes.steps[i])
        frames = episode_frames(world, episodes.path[: steps + 1, i].numpy(), recorder.episode(i, steps))
        written.append(write_movie(folder / f"episode_{i:04d}.mp4", frames, fps))
    return written


@dataclass
class BatchPerception:
    """How one batch of simulated robots perceives: the perception (None: the shortcut) and its tracker."""

    perceive: Perception | None
    tracker: TargetTracker | None = None
    untracked: Perception | None = None  # the same without the tracker, for a movie's last frames

    @property
    def final_frames(self) -> Perception | None:
        """The perception for the movies' final frames (of a few robots: no tracker state)."""
        return self.untracked or self.perceive


@dataclass
class SimSensing:
    """What every batch of simulated robots perceives with: the shortcut, or the camera and the chained network.

    Built once (the eye, its calibration); :meth:`batch` makes each batch's perception.
    """

    encoder: PerceptEncoder
    camera: Camera | None = None
    network: ChainedNetwork | None = None  # None: the paper's shortcut
    keep_blind_steps: int = 0
    track_steps: int = 0
    search_steps: int = 0
    dock_margin: float | None = None  # None: the world says when a robot has docked; else its perception does
    record: dict = field(default_factory=lambda: {"eye": None})

    def batch(self, robots: int, recorder: FrameRecorder | None) -> BatchPerception:
        """The perception of a batch of ``robots`` (a fresh tracker for them), recorded by ``recorder``."""
        if self.network is None:
            if recorder is None:
                return BatchPerception(None)
            return BatchPerception(oracle_perception(self.encoder, self.camera, recorder))
        tracker = TargetTracker(self.encoder.world, robots, self.track_steps) if self.track_steps else None
        untracked = self.network.perception(self.camera, recorder) if tracker else None
        return BatchPerception(self.network.perception(self.camera, recorder, tracker), tracker, untracked)


def _sensing(options: DeployOptions, model: RLModel, recorded: bool) -> SimSensing:
    """``perception=oracle``: the shortcut (f from the pose; rendered if ``recorded``); ``vision``: camera and chain.

    With ``vision`` and ``track_steps > 0`` a tracker of each batch's robots keeps a lost orange for that many
    decisions (:mod:`dockbot.runtime.tracking`); ``keep_blind_steps`` then repeats the last action after that.
    ``search_steps``: a robot that has not seen the orange yet first steps backward up to that many times.
    ``docked_by=perception`` (vision only): the robot says when it has docked, as a real robot's driver does,
    with the perceived target ``dock_margin`` px inside the window; ``world``: the world says so.
    """
    docked_by, config, where = options.docked_by, options.camera, options.where_code
    if options.perception == "oracle":
        if docked_by == "perception":
            raise DockbotError("docked_by=perception needs perception=vision (the shortcut perceives no position)")
        return SimSensing(model.encoder, Camera(config, model.world) if recorded else None)
    eye, eye_path = load_matching_eye(options, model)
    split = _eye_photos(eye)
    if split is not None:
        _warn_seen_scene(config, split)
    camera = Camera(config, model.world)
    calibration_camera = _calibration_camera(options.calibration_scene, config, split, camera)
    calibration, report = _calibration(options, eye, calibration_camera)
    network = ChainedNetwork(eye, model.encoder, model.network, where, calibration)
    margin = None
    if docked_by == "perception":
        margin = dock_margin_setting(options.dock_margin, calibration, model.world)
        check_dock_margin(margin, model.world)
    keep, track, search = options.keep_blind_steps, options.track_steps, options.search_steps
    if track and where != "decoded":
        raise DockbotError("track_steps > 0 needs where_code=decoded (a position to move with the robot); "
                           "set track_steps=0 for where_code=relaxed")  # fmt: skip
    scene = {"table_photo": config.table_photo, "floor_photo": config.floor_photo,
             "texture_contrast": config.texture_contrast, "distractors": config.distractors,
             "distractor_seed": config.distractor_seed}  # fmt: skip
    record = {"eye": str(eye_path), "calibration": report, "scene": scene, "track_steps": track,
              "search_steps": search, "docked_by": docked_by, "dock_margin": margin}  # fmt: skip
    return SimSensing(model.encoder, camera, network, keep, track, search, margin, record)


def _eye_photos(eye: Eye) -> PhotoSplit | None:
    """The photos the eye was trained, validated and tested on; None (with a warning) where they cannot be read."""
    try:
        return load_photo_sets(DataConfig.from_mapping(eye.vision.config["vision"]["data"]))
    except DockbotError as error:  # e.g. a checkpoint copied without its photo folder
        print(f"warning: the eye's photos cannot be read ({error}); the scene is not checked against them, and "
              "the read-out is calibrated in this camera's scene", file=sys.stderr)  # fmt: skip
        return None


def _warn_seen_scene(config: CameraConfig, split: PhotoSplit) -> None:
    """Say so when the camera's textures are photos the eye trained or chose its threshold on."""
    seen = set(split.train.names) | set(split.validation.names)
    for key in ("table_photo", "floor_photo"):
        photo = getattr(config, key)
        if photo is not None and Path(photo).name in seen:
            print(f"warning: camera.{key}={photo} is a photo the eye trained or validated on; this is not an "
                  f"unseen scene (its test photos: {split.test.names})", file=sys.stderr)  # fmt: skip


def _calibration_camera(scene: str, config: CameraConfig, split: PhotoSplit | None, camera: Camera) -> Camera:
    """The camera the read-out is calibrated with (``calibration_scene``).

    ``validation`` textures it with the eye's validation photo, so nothing is fitted in the test scene;
    ``camera`` (or no readable photos) is the deployed camera itself.
    """
    if scene == "camera" or split is None:
        return camera
    photo = str(split.paths[split.validation.names[0]])
    return Camera(replace(config, table_photo=photo, floor_photo=photo), camera.world)


def _calibration(options: DeployOptions, eye: Eye, camera: Camera) -> tuple[ReadoutCalibration | None, dict | None]:
    """``calibration_frames > 0`` (decoded code): fit the eye's read-out on that many frames of this camera."""
    frames = options.calibration_frames
    if frames == 0:
        return None, None
    if options.where_code != "decoded":  # the relaxed code hands over the activity itself: there is no reading to map
        return None, {"skipped": "where_code=relaxed hands the motor units the eye's activity, not a position"}
    generator = torch.Generator().manual_seed(options.calibration_seed)
    try:
        calibration, report = fit_calibration(eye, camera, frames, options.calibration_degree, generator)
    except DockbotError as error:  # an eye too poor to calibrate still runs, and the summary says why it is raw
        print(f"warning: no calibration, the ideal camera is assumed: {error}", file=sys.stderr)
        return None, {"skipped": str(error)}
    print(f"calibration: {json.dumps(report)}")
    return calibration, report
