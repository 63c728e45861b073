"""``deploy.py robot=sim``: a trained rl checkpoint drives simulated robots from seeded or given starts."""

from __future__ import annotations

import csv
import json
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig

from dockbot.config import flag, positive_number, whole_number
from dockbot.data.photos import DataConfig, PhotoSplit, load_photo_sets
from dockbot.errors import DockbotError
from dockbot.evaluation import EPISODE_OUTCOMES, Episodes, run_episodes
from dockbot.figures import save_top_view
from dockbot.movies import FrameRecorder, episode_frames, write_movie
from dockbot.robots.common import load_matching_eye, load_motor_units
from dockbot.runtime.calibration import ReadoutCalibration, fit_calibration
from dockbot.runtime.eye import Eye
from dockbot.runtime.pilot import ChainedNetwork, Perception, oracle_perception
from dockbot.runtime.policy import RLModel, greedy_policy, sampled_policy
from dockbot.runtime.tracking import TargetTracker
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.docking import WorldConfig
from dockbot.world.starts import fixed_starts, read_starts


def write_episodes(run_dir: Path, episodes: Episodes) -> None:
    """``episodes.csv`` (one row an episode) and ``paths/episode_NNNN.csv`` (one row a pose)."""
    with (run_dir / "episodes.csv").open("w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(["episode", "x", "y", "phi", "outcome", "steps", "final_x", "final_y", "final_phi"])
        for i in range(episodes.outcome.numel()):
            out.writerow([i, *_round(episodes.start[i]), EPISODE_OUTCOMES[int(episodes.outcome[i]) - 1],
                          int(episodes.steps[i]), *_round(episodes.final[i])])  # fmt: skip
    paths = run_dir / "paths"
    paths.mkdir(exist_ok=True)
    for i in range(episodes.outcome.numel()):
        with (paths / f"episode_{i:04d}.csv").open("w", newline="") as handle:
            out = csv.writer(handle)
            out.writerow(["step", "x", "y", "phi"])
            for step in range(int(episodes.steps[i]) + 1):
                out.writerow([step, *_round(episodes.path[step, i])])


def _round(pose: torch.Tensor) -> list[float]:
    return [round(float(v), 6) for v in pose]


def deploy_sim(cfg: DictConfig, run_dir: Path) -> dict[str, Any]:
    """Load the checkpoint, run the episodes, write CSVs and top views; print the summary JSON last."""
    model, path = load_motor_units(cfg)
    seed, top_views = whole_number(cfg, "seed", 0), whole_number(cfg, "top_views", 0)
    if cfg.starts:
        starts = read_starts(cfg.starts, model.world)
    else:
        starts = fixed_starts(model.world, whole_number(cfg, "episodes", 1), seed)
    policy = greedy_policy(model.network) if flag(cfg, "greedy") else sampled_policy(model.network)
    generator = torch.Generator().manual_seed(seed)
    recorder = _recorder(cfg, starts.shape[0])
    fps = positive_number(cfg, "video_fps", 4.0) if recorder is not None else None  # checked before any episode
    sensing = _perception(cfg, model, recorder, starts.shape[0])
    perceive, tracker = sensing.perceive, sensing.tracker
    began = time.perf_counter()
    episodes = run_episodes(model.world, model.encoder, policy, starts, generator, True, perceive,
                            sensing.keep_blind_steps, tracker.moved if tracker else None)  # fmt: skip
    seconds = time.perf_counter() - began
    write_episodes(run_dir, episodes)
    for i in range(min(top_views, starts.shape[0])):
        save_top_view(run_dir / f"top_view_{i}.png", model.world, episodes.path[: episodes.steps[i] + 1, i].numpy())
    if recorder is not None:
        write_movies(run_dir / "movies", model.world, episodes, sensing.final_frames, recorder, fps, seed)
    summary = {**episodes.summary(), "perception": cfg.get("perception", "oracle")}
    if tracker is not None:
        summary["tracked_steps"] = tracker.tracked_steps
    record = {**summary, "checkpoint": str(path), "episodes_seconds": round(seconds, 2), **sensing.record}
    (run_dir / "summary.json").write_text(json.dumps(record, indent=2) + "\n")
    print(f"checkpoint: {path}")
    print(json.dumps(summary))
    return summary


def _recorder(cfg: DictConfig, episodes: int) -> FrameRecorder | None:
    """With ``video=true``: a recorder of the first ``video_episodes`` episodes (null: all of them)."""
    if not flag(cfg, "video"):
        return None
    count = episodes if cfg.get("video_episodes") is None else whole_number(cfg, "video_episodes", 1)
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
class SimPerception:
    """How the simulated robots perceive: the perception (None: the shortcut), its blind-step handling, a record."""

    perceive: Perception | None
    keep_blind_steps: int = 0
    record: dict = field(default_factory=lambda: {"eye": None})
    tracker: TargetTracker | None = None
    untracked: Perception | None = None  # the same without the tracker, for a movie's last frames

    @property
    def final_frames(self) -> Perception | None:
        """The perception for the movies' final frames (of a few robots: no tracker state)."""
        return self.untracked or self.perceive


def _perception(cfg: DictConfig, model: RLModel, recorder: FrameRecorder | None, robots: int) -> SimPerception:
    """``perception=oracle``: None (f from the pose; rendered for a recorder); ``vision``: camera and chain.

    With ``vision`` and ``track_steps > 0`` a tracker of the ``robots`` keeps a lost orange for that many
    decisions (:mod:`dockbot.runtime.tracking`); ``keep_blind_steps`` then repeats the last action after that.
    """
    mode = cfg.get("perception", "oracle")
    if mode == "oracle":
        if recorder is None:
            return SimPerception(None)
        camera = Camera(CameraConfig.from_mapping(cfg.camera), model.world)
        return SimPerception(oracle_perception(model.encoder, camera, recorder))
    if mode != "vision":
        raise DockbotError(f"perception must be oracle or vision, got {mode!r}")
    eye, where, eye_path = load_matching_eye(cfg, model)
    config = CameraConfig.from_mapping(cfg.camera)
    split = _eye_photos(eye)
    if split is not None:
        _warn_seen_scene(config, split)
    camera = Camera(config, model.world)
    calibration, report = _calibration(cfg, eye, _calibration_camera(cfg, config, split, camera), where)
    network = ChainedNetwork(eye, model.encoder, model.network, where, calibration)
    keep, track = whole_number(cfg, "keep_blind_steps", 0), whole_number(cfg, "track_steps", 0)
    if track and where != "decoded":
        raise DockbotError("track_steps > 0 needs where_code=decoded (a position to move with the robot); "
                           "set track_steps=0 for where_code=relaxed")  # fmt: skip
    tracker = TargetTracker(model.world, robots, track) if track else None
    scene = {"table_photo": config.table_photo, "floor_photo": config.floor_photo,
             "texture_contrast": config.texture_contrast}  # fmt: skip
    record = {"eye": str(eye_path), "calibration": report, "scene": scene, "track_steps": track}
    untracked = network.perception(camera, recorder) if tracker else None
    return SimPerception(network.perception(camera, recorder, tracker), keep, record, tracker, untracked)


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


def _calibration_camera(cfg: DictConfig, config: CameraConfig, split: PhotoSplit | None, camera: Camera) -> Camera:
    """The camera the read-out is calibrated with (``calibration_scene``).

    ``validation`` textures it with the eye's validation photo, so nothing is fitted in the test scene;
    ``camera`` (or no readable photos) is the deployed camera itself.
    """
    scene = cfg.get("calibration_scene", "validation")
    if scene not in ("validation", "camera"):
        raise DockbotError(f"calibration_scene must be validation or camera, got {scene!r}")
    if scene == "camera" or split is None:
        return camera
    photo = str(split.paths[split.validation.names[0]])
    return Camera(replace(config, table_photo=photo, floor_photo=photo), camera.world)


def _calibration(
    cfg: DictConfig, eye: Eye, camera: Camera, where: str
) -> tuple[ReadoutCalibration | None, dict | None]:
    """``calibration_frames > 0`` (decoded code): fit the eye's read-out on that many frames of this camera."""
    frames = whole_number(cfg, "calibration_frames", 0)
    if frames == 0:
        return None, None
    if where != "decoded":  # the relaxed code hands over the activity itself: there is no reading to map
        return None, {"skipped": "where_code=relaxed hands the motor units the eye's activity, not a position"}
    generator = torch.Generator().manual_seed(whole_number(cfg, "calibration_seed", 0))
    try:
        degree = whole_number(cfg, "calibration_degree", 0)
        calibration, report = fit_calibration(eye, camera, frames, degree, generator)
    except DockbotError as error:  # an eye too poor to calibrate still runs, and the summary says why it is raw
        print(f"warning: no calibration, the ideal camera is assumed: {error}", file=sys.stderr)
        return None, {"skipped": str(error)}
    print(f"calibration: {json.dumps(report)}")
    return calibration, report
