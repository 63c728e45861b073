"""What every robot of ``deploy.py`` loads the same way: the rl checkpoint and the eye that goes with it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from omegaconf import DictConfig

from dockbot.checkpoint import newest_checkpoint
from dockbot.config import whole_number
from dockbot.errors import DockbotError
from dockbot.runtime.calibration import ReadoutCalibration, dock_margin_setting
from dockbot.runtime.eye import Eye, load_eye
from dockbot.runtime.pilot import WHERE_CODES, ChainedNetwork
from dockbot.runtime.policy import RLModel, load_rl_model

if TYPE_CHECKING:
    from dockbot.robots.controller import DockingController


def load_motor_units(cfg: DictConfig) -> tuple[RLModel, Path]:
    """The rl model of ``checkpoint`` (or the newest rl run under ``runs_root``) and its path."""
    path = Path(cfg.checkpoint or newest_checkpoint(cfg.get("runs_root", "outputs"), "rl"))
    return load_rl_model(path), path


def load_matching_eye(cfg: DictConfig, model: RLModel) -> tuple[Eye, str, Path]:
    """The eye of ``eye`` (or the newest where run), the ``where_code`` to use, and the eye's path.

    The eye must take images of the motor units' visual field; anything else is one clear error.
    """
    where = cfg.get("where_code", "decoded")
    if where not in WHERE_CODES:
        raise DockbotError(f"where_code must be one of {list(WHERE_CODES)}, got {where!r}")
    path = Path(cfg.get("eye") or newest_checkpoint(cfg.get("runs_root", "outputs"), "where"))
    eye = load_eye(path)
    world = model.world
    if tuple(eye.input_shape[1:]) != (world.field_height, world.field_width):
        raise DockbotError(f"the eye {path} takes {eye.input_shape[2]}x{eye.input_shape[1]} images, but the "
                           f"world's visual field is {world.field_width}x{world.field_height}")  # fmt: skip
    return eye, where, path


def load_controller(cfg: DictConfig) -> tuple[DockingController, Path, Path]:
    """The driver of a real robot (or of footage): motor units, eye, ``robot.drive`` and ``robot.crop``.

    Returns the controller and the paths of the rl and where checkpoints it was built from.
    """
    from dockbot.robots.controller import DockingController, DriveConfig
    from dockbot.robots.messages import FrameCrop

    model, rl_path = load_motor_units(cfg)
    eye, where, eye_path = load_matching_eye(cfg, model)
    calibration = None
    if cfg.robot.get("calibration"):
        if where != "decoded":
            raise DockbotError("robot.calibration maps a decoded position; it needs where_code=decoded")
        calibration = ReadoutCalibration.load(cfg.robot.calibration, model.world.field_width,
                                              model.world.field_height)  # fmt: skip
    network = ChainedNetwork(eye, model.encoder, model.network, where, calibration)
    drive = DriveConfig.from_mapping(cfg.robot.drive)
    crop = FrameCrop.from_mapping(cfg.robot.crop, "robot.crop")
    track = whole_number(cfg.robot, "track_steps", 0) if "track_steps" in cfg.robot else 0
    if track and where != "decoded":
        raise DockbotError("robot.track_steps > 0 needs where_code=decoded; set robot.track_steps=0")
    search = whole_number(cfg.robot, "search_steps", 0) if "search_steps" in cfg.robot else 0
    margin = dock_margin_setting(cfg.robot.get("dock_margin", 0.0), calibration, model.world, "robot.dock_margin")
    return DockingController(network, drive, crop, track, search, margin), rl_path, eye_path
