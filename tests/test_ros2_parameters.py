"""The ROS 2 driver's options as ROS parameters: names, values given to ROS winning, and bad ones refused."""

import pytest
from conftest import compose_deploy, run_entry

from dockbot.errors import DockbotError
from dockbot.robots.options import DebugTopics
from dockbot.robots.ros2_parameters import robot_parameters, split_ros_arguments, with_parameters


@pytest.fixture(scope="module")
def robot():
    return compose_deploy("robot=ros2", "robot.rate_hz=10").robot


def test_ros_arguments_are_cut_off_the_command_line_up_to_a_double_dash():
    argv = ["robot=ros2", "--ros-args", "-p", "rate_hz:=5", "--params-file", "a.yaml", "--", "seed=1",
            "--ros-args", "-r", "__node:=front"]  # fmt: skip
    own, ros = split_ros_arguments(argv)
    assert own == ["robot=ros2", "seed=1"]
    assert ros == ["--ros-args", "-p", "rate_hz:=5", "--params-file", "a.yaml", "--", "--ros-args", "-r",
                   "__node:=front"]  # fmt: skip
    assert split_ros_arguments(["robot=ros2"]) == (["robot=ros2"], [])


def test_every_option_but_the_kind_and_the_node_name_is_a_parameter_named_with_dots(robot):
    parameters = robot_parameters(robot)
    assert {"rate_hz", "drive.linear_speed", "crop.top", "debug.where_topic", "record"} <= set(parameters)
    assert "name" not in parameters and "node_name" not in parameters
    assert parameters["calibration"] == ""  # null is the empty string: a ROS parameter has no null
    assert parameters["rate_hz"] == 10.0


def test_a_value_given_to_ros_wins_over_the_hydra_config(robot):
    given = with_parameters(robot, {"rate_hz": 5, "drive.linear_speed": 0.03, "debug.where_topic": "",
                                    "gripper_topic": "", "record": True})  # fmt: skip
    assert given.rate_hz == 5 and given.drive.linear_speed == 0.03 and given.record is True
    assert given.debug.where_topic is None and given.gripper_topic is None  # "" is null where null is allowed
    assert given.debug.percept_topic == robot.debug.percept_topic and given.camera_topic == robot.camera_topic
    assert with_parameters(robot, {}) is robot


@pytest.mark.parametrize(
    ("given", "said"),
    [
        ({"rate_hzz": 5}, r"unknown ROS parameter\(s\) \['rate_hzz'\].*rate_hz"),
        ({"rate_hz": "fast"}, r"the ROS parameters \{'rate_hz': 'fast'\}: robot.rate_hz must be of type float"),
        ({"rate_hz": -1.0}, "robot.rate_hz must be a finite number above 0"),
        ({"drive.max_linear": 0.0}, "robot.drive: speeds, limits and move settings must be positive"),
        ({"debug.percept_topic": "two words"}, "robot.debug.percept_topic must be a ROS 2 topic name"),
    ],
)
def test_a_bad_ros_parameter_is_one_error_naming_it(robot, given, said):
    with pytest.raises(DockbotError, match=said):
        with_parameters(robot, given)


@pytest.mark.parametrize("name", ["//dockbot", "~where", "a b", "/1st", "/a/"])
def test_a_debug_topic_must_be_a_ros_topic_name(name):
    with pytest.raises(DockbotError, match="must be a ROS 2 topic name"):
        DebugTopics.from_mapping({"eye_input_topic": name, "where_topic": None, "percept_topic": None,
                                  "decision_topic": None, "diagnostics_topic": None})  # fmt: skip


@pytest.mark.slow
def test_ros_arguments_without_robot_ros2_are_refused(tmp_path):
    result = run_entry("deploy.py", "robot=sim", "--ros-args", "-p", "rate_hz:=5", f"hydra.run.dir={tmp_path}")
    assert result.returncode == 2 and "--ros-args configures the ROS 2 driver" in result.stderr
    assert "Traceback" not in result.stderr
