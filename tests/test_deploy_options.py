"""deploy.py's options, typed once at the door: every bad value one error naming its key, the YAML the defaults."""

import re

import pytest
from conftest import compose_deploy

from dockbot.errors import DockbotError
from dockbot.robots.options import DeployOptions, Ros2Robot, SimRobot, VideoRobot, deploy_defaults


@pytest.mark.parametrize("robot", ["sim", "ros2"])
def test_the_defaults_without_hydra_are_what_deploy_py_composes(robot):
    """The main job's closed loop deploys from deploy_defaults(): it must type as deploy.py's own config does."""
    assert DeployOptions.from_config(deploy_defaults(robot)) == compose_deploy(f"robot={robot}")


def test_each_robot_gets_its_own_typed_options(tmp_path):
    assert isinstance(compose_deploy().robot, SimRobot)
    video = compose_deploy("robot=video", "robot.source=0", "robot.fps=30", "robot.crop.top=0.25")
    assert isinstance(video, DeployOptions) and isinstance(video.robot, VideoRobot)
    assert video.robot.source == 0 and video.robot.fps == 30 and video.robot.crop.top == 0.25
    ros2 = compose_deploy("robot=ros2", "robot.rate_hz=5")
    assert isinstance(ros2.robot, Ros2Robot) and ros2.robot.rate_hz == 5 and ros2.robot.drive.field_width_m == 0.24


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["episodes=0"], "episodes must be a whole number of at least 1, got 0"),
        (["episodes=many"], "episodes must be of type int, got 'many'"),
        (["batch_episodes=0"], "batch_episodes must be a whole number of at least 1, got 0"),
        (["top_views=-1"], "top_views must be a whole number of at least 0, got -1"),
        (["video_episodes=0"], "video_episodes must be a whole number of at least 1, got 0"),
        (["greedy=maybe"], "greedy must be of type bool, got 'maybe'"),
        (["perception=telepathy"], "perception must be one of ['oracle', 'vision'], got 'telepathy'"),
        (["where_code=exact"], "where_code must be one of"),
        (["calibration_scene=test"], "calibration_scene must be one of ['validation', 'camera'], got 'test'"),
        (["dock_margin=-1"], "dock_margin must be auto or a number of px >= 0, got -1"),
        (["video_fps=inf"], "video_fps must be finite, got inf"),
        (["camera.perspective=2"], "camera.perspective"),
        (["robot=video"], "robot.source must be given"),
        (["robot=video", "robot.source=0", "robot.fps=-5"], "robot.fps must be a finite number above 0, got -5"),
        (["robot=video", "robot.source=0", "robot.max_frames=0"], "robot.max_frames must be a whole number"),
        (["robot=video", "robot.source=0", "robot.track_steps=-1"], "robot.track_steps must be a whole number"),
        (["robot=ros2", "robot.rate_hz=0"], "robot.rate_hz must be a finite number above 0, got 0"),
        (["robot=ros2", "robot.max_run_s=-1"], "robot.max_run_s must be a finite number above 0, got -1"),
        (["robot=ros2", "robot.dock_margin=wide"], "robot.dock_margin must be auto or a number of px >= 0"),
        (["robot=ros2", "robot.drive.max_linear=0"], "robot.drive: speeds, limits and move settings must be positive"),
        (["robot=ros2", "robot.node_name=null"], "robot.node_name must be of type str, got None"),
    ],
)
def test_a_bad_value_is_one_error_naming_its_key(overrides, message):
    with pytest.raises(DockbotError, match=re.escape(message)):
        compose_deploy(*overrides)


def test_a_config_that_lacks_a_key_or_names_no_robot_is_one_error():
    values = deploy_defaults()
    values.pop("episodes")
    with pytest.raises(DockbotError, match=re.escape("the config lacks the key(s) ['episodes']")):
        DeployOptions.from_config(values)
    with pytest.raises(DockbotError, match="robot 'boat' is not available"):
        DeployOptions.from_config({**deploy_defaults(), "robot": {"name": "boat"}})
    with pytest.raises(DockbotError, match=re.escape("unknown top-level key(s) ['epsiodes']")):
        DeployOptions.from_config({**deploy_defaults(), "epsiodes": 5})
