"""What every robot of ``deploy.py`` loads the same way: the rl checkpoint and the eye that goes with it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from dockbot.checkpoint import newest_checkpoint
from dockbot.errors import DockbotError
from dockbot.robots.options import DeployOptions, DriverRobot
from dockbot.runtime.calibration import ReadoutCalibration, dock_margin_setting
from dockbot.runtime.eye import Eye, load_eye
from dockbot.runtime.pilot import ChainedNetwork
from dockbot.runtime.policy import RLModel, load_rl_model

if TYPE_CHECKING:
    from dockbot.robots.controller import DockingController


def load_motor_units(options: DeployOptions) -> tuple[RLModel, Path]:
    """The rl model of ``checkpoint`` (or the newest rl run under ``runs_root``) and its path."""
    path = Path(options.checkpoint or newest_checkpoint(options.runs_root, "rl"))
    return load_rl_model(path), path


def load_matching_eye(options: DeployOptions, model: RLModel) -> tuple[Eye, Path]:
    """The eye of ``eye`` (or the newest where run) and its path.

    The eye must take images of the motor units' visual field; anything else is one clear error.
    """
    path = Path(options.eye or newest_checkpoint(options.runs_root, "where"))
    eye = load_eye(path)
    world = model.world
    if tuple(eye.input_shape[1:]) != (world.field_height, world.field_width):
        raise DockbotError(f"the eye {path} takes {eye.input_shape[2]}x{eye.input_shape[1]} images, but the "
                           f"world's visual field is {world.field_width}x{world.field_height}")  # fmt: skip
    return eye, path


def load_controller(options: DeployOptions) -> tuple[DockingController, Path, Path]:
    """The driver of a real robot (or of footage): motor units, eye, ``robot.drive`` and ``robot.crop``.

    Returns the controller and the paths of the rl and where checkpoints it was built from.
    """
    from dockbot.robots.controller import DockingController

    robot, where = options.robot, options.where_code
    if not isinstance(robot, DriverRobot):
        raise DockbotError(f"robot={robot.name} drives no camera frames: it has no controller")
    model, rl_path = load_motor_units(options)
    eye, eye_path = load_matching_eye(options, model)
    calibration = None
    if robot.calibration:
        if where != "decoded":
            raise DockbotError("robot.calibration maps a decoded position; it needs where_code=decoded")
        calibration = ReadoutCalibration.load(robot.calibration, model.world.field_width, model.world.field_height)
    network = ChainedNetwork(eye, model.encoder, model.network, where, calibration)
    if robot.track_steps and where != "decoded":
        raise DockbotError("robot.track_steps > 0 needs where_code=decoded; set robot.track_steps=0")
    margin = dock_margin_setting(robot.dock_margin, calibration, model.world, "robot.dock_margin")
    controller = DockingController(network, robot.drive, robot.crop, robot.track_steps, robot.search_steps, margin)
    return controller, rl_path, eye_path
