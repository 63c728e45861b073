"""What every robot of ``deploy.py`` loads the same way: the rl checkpoint and the eye that goes with it."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import TYPE_CHECKING

from omegaconf import DictConfig

from dockbot.checkpoint import newest_checkpoint
from dockbot.config import whole_number
from dockbot.errors import DockbotError
from dockbot.eye import Eye, load_eye
from dockbot.phases.rl import RLModel, load_rl_model
from dockbot.pilot import WHERE_CODES, ChainedNetwork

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


def read_number_table(path: str | Path, columns: tuple[str, ...], what: str) -> list[list[float]]:
    """The ``columns`` of a CSV file as rows of finite numbers (extra columns ignored).

    A missing file or column, a value that is not a finite number and a file with no rows are each one
    clear error naming ``what`` the file is, the file and the line.
    """
    path = Path(path)
    if not path.is_file():
        raise DockbotError(f"{what} not found (or not a file): {path}")
    names = ",".join(columns)
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise DockbotError(f"{what} {path} lacks column(s) {missing}; it needs {names}")
        rows = []
        for line, row in enumerate(reader, start=2):
            try:
                rows.append([float(row[c]) for c in columns])
            except (TypeError, ValueError):
                raise DockbotError(f"{what} {path}, line {line}: {names} must be numbers, got {row}") from None
            if not all(math.isfinite(v) for v in rows[-1]):
                raise DockbotError(f"{what} {path}, line {line}: {names} must be finite")
    if not rows:
        raise DockbotError(f"{what} {path} has no rows")
    return rows


def load_controller(cfg: DictConfig) -> tuple[DockingController, Path, Path]:
    """The driver of a real robot (or of footage): motor units, eye, ``robot.drive`` and ``robot.crop``.

    Returns the controller and the paths of the rl and where checkpoints it was built from.
    """
    from dockbot.robots.controller import DockingController, DriveConfig
    from dockbot.robots.messages import FrameCrop

    model, rl_path = load_motor_units(cfg)
    eye, where, eye_path = load_matching_eye(cfg, model)
    network = ChainedNetwork(eye, model.encoder, model.network, where)
    drive = DriveConfig.from_mapping(cfg.robot.drive)
    crop = FrameCrop.from_mapping(cfg.robot.crop, "robot.crop")
    track = whole_number(cfg.robot, "track_steps", 0) if "track_steps" in cfg.robot else 0
    if track and where != "decoded":
        raise DockbotError("robot.track_steps > 0 needs where_code=decoded; set robot.track_steps=0")
    return DockingController(network, drive, crop, track), rl_path, eye_path
