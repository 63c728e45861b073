"""The ROS 2 driver's ``robot.*`` options as parameters of its node, so ROS users configure it as any node.

Every option of ``conf/robot/ros2.yaml`` but ``name`` and ``node_name`` is a parameter of the node, its
sections joined by dots (``rate_hz``, ``drive.linear_speed``, ``debug.where_topic``); a null option is the
empty string. ``--ros-args -p name:=value`` and ``--ros-args --params-file file.yaml`` set them:

    python deploy.py robot=ros2 robot.rate_hz=10 --ros-args -p rate_hz:=5 --params-file dockbot.yaml

**One rule decides: a value given to ROS wins** over the Hydra config (its YAML files and its
``key=value`` overrides), as a launch file's parameters set a node's whatever its defaults say. The
values are checked as the Hydra options are; a name that is no option is one error naming the options.
They are read once, at the start: setting one while the driver runs is refused (it would not take
effect). The node's name is set as any node's is, with ``-r __node:=<name>``. :func:`split_ros_arguments`
cuts the ROS arguments off the command line before Hydra reads it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from dockbot.errors import DockbotError
from dockbot.robots.options import Ros2Robot

NOT_PARAMETERS = ("name", "node_name")  # the robot's kind, and the node's own name (-r __node:=<name>)
# Parameters every rclpy node has (the clock, the type description service, QoS overrides): not the driver's.
RCLPY_PARAMETERS = ("use_sim_time", "start_type_description_service")
RCLPY_PREFIXES = ("qos_overrides.",)
ROS_ARGUMENTS = "--ros-args"


def split_ros_arguments(argv: list[str]) -> tuple[list[str], list[str]]:
    """``(the program's arguments, the ROS arguments)`` of a command line.

    ROS arguments run from each ``--ros-args`` to the next ``--`` (or the end), as rclpy reads them.
    """
    own: list[str] = []
    ros: list[str] = []
    inside = False
    for arg in argv:
        if arg == ROS_ARGUMENTS:
            inside = True
            ros.append(arg)
        elif inside and arg == "--":
            inside = False
            ros.append(arg)
        else:
            (ros if inside else own).append(arg)
    return own, ros


def robot_parameters(robot: Ros2Robot) -> dict[str, Any]:
    """``{parameter name: value}`` of the robot's options: sections joined by dots, None as ``""``."""

    def flat(values: Mapping, prefix: str) -> dict[str, Any]:
        items: dict[str, Any] = {}
        for key, value in values.items():
            if isinstance(value, Mapping):
                items.update(flat(value, f"{prefix}{key}."))
            elif f"{prefix}{key}" not in NOT_PARAMETERS:
                items[f"{prefix}{key}"] = "" if value is None else value
        return items

    return flat(dataclasses.asdict(robot), "")


def with_parameters(robot: Ros2Robot, given: Mapping[str, Any]) -> Ros2Robot:
    """``robot`` with the ROS parameters ``given`` (name: value) in place of its options, checked as they are.

    An empty string is null where the option may be null; a name that is no option is one error.
    """
    if not given:
        return robot
    known = robot_parameters(robot)
    unknown = sorted(set(given) - set(known))
    if unknown:
        raise DockbotError(f"unknown ROS parameter(s) {unknown} of the dockbot driver; its parameters: "
                           f"{sorted(known)}")  # fmt: skip
    values = dataclasses.asdict(robot)
    for name, value in given.items():
        *sections, key = name.split(".")
        target = values
        for section in sections:
            target = target[section]
        target[key] = None if value == "" and _may_be_null(robot, name) else value
    try:
        return Ros2Robot.from_mapping(values)
    except DockbotError as error:
        raise DockbotError(f"the ROS parameters {dict(given)}: {error}") from None


def _may_be_null(robot: Ros2Robot, name: str) -> bool:
    """Whether the option of parameter ``name`` accepts null (its type allows None)."""
    owner: Any = robot
    *sections, key = name.split(".")
    for section in sections:
        owner = getattr(owner, section)
    hint = {f.name: f.type for f in dataclasses.fields(owner)}[key]
    return "None" in str(hint)


def declare_robot_parameters(node: Any, robot: Ros2Robot) -> Ros2Robot:
    """Declare the robot's options on ``node`` and return them with the values given to ROS in place.

    ``node`` must be created with ``automatically_declare_parameters_from_overrides``, so that every
    parameter given to it is declared (and a name that is no option can be told). rclpy's own
    (:data:`RCLPY_PARAMETERS`, QoS overrides) are left alone. Changes while the node runs are refused.
    """
    from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult

    given = {name: node.get_parameter(name).value for name in node.list_parameters([], 0).names
             if name not in RCLPY_PARAMETERS and not name.startswith(RCLPY_PREFIXES)}  # fmt: skip
    robot = with_parameters(robot, given)
    for name, value in robot_parameters(robot).items():
        if name not in given:
            node.declare_parameter(name, value, ParameterDescriptor(dynamic_typing=True))
    ours = set(robot_parameters(robot))

    def refuse(parameters: list) -> SetParametersResult:
        changed = sorted(p.name for p in parameters if p.name in ours)
        if changed:
            return SetParametersResult(successful=False, reason=f"the dockbot driver reads {changed} once, at the "
                                       "start; restart it with the new value")  # fmt: skip
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(refuse)
    return robot
