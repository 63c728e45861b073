"""What the ROS 2 driver shows while it drives: the eye's input, the where activity, the percept, the decision.

Each is a topic of a standard type that rviz2 and Foxglove show without plugins (``robot.debug``, each
one off with null): the eye's input and the where activity as ``sensor_msgs/Image`` (24×16, rgb8 and
mono8), the percept as ``std_msgs/Float32MultiArray`` (fwd, lat, seen, fresh, φ, its layout naming
them), the decision as ``std_msgs/String`` holding one JSON object (the unit, the four probabilities,
the command, or why the robot stands), and the driver's health as ``diagnostic_msgs/DiagnosticArray``
once a second (sensor ages, the command rate, the state). The driver publishes them after each command,
so they never delay one.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from dockbot.robots.controller import Decision
from dockbot.robots.options import DebugTopics

PERCEPT_FIELDS = ("fwd", "lat", "seen", "fresh", "phi")
DIAGNOSTICS_PERIOD_S = 1.0
STATUS_NAME = "dockbot: driver"


def decision_message(decision: Decision | None, frame: int | None, phi: float, stopped_because: str = "") -> dict:
    """The decision topic's (and the bag's) JSON object: the decision's fields exact, NaN as null.

    ``frame`` is the index of the camera message it was taken on (None: no decision, the robot stands
    ``stopped_because``).
    """
    fields = decision.record(digits=None) if decision is not None else {"action": "stop", "unit": -1}
    fields = {key: None if isinstance(value, float) and math.isnan(value) else value for key, value in fields.items()}
    return {"frame": frame, "phi": phi, **fields, "stopped_because": stopped_because}


def image_message(kind: type, pixels: np.ndarray, stamp: Any, frame_id: str) -> Any:
    """A ``sensor_msgs/Image`` of ``pixels`` (uint8 ``(H, W, 3)`` as rgb8, ``(H, W)`` as mono8)."""
    message = kind()
    message.header.stamp, message.header.frame_id = stamp, frame_id
    message.height, message.width = pixels.shape[:2]
    message.encoding = "rgb8" if pixels.ndim == 3 else "mono8"
    message.step = pixels.shape[1] * (3 if pixels.ndim == 3 else 1)
    message.data = np.ascontiguousarray(pixels).tobytes()
    return message


def as_bytes(values: np.ndarray) -> np.ndarray:
    """Values in [0, 1] as uint8 0-255 (clipped)."""
    return np.round(np.clip(values, 0.0, 1.0) * 255).astype(np.uint8)


class DriverView:
    """The debug publishers of one driver node (those of ``topics`` that are not null)."""

    def __init__(self, node: Any, topics: DebugTopics, message_type: Any) -> None:
        """Create the publishers on ``node``; ``message_type`` turns a type name into its class."""
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.RELIABLE)
        kinds = {"eye_input_topic": "sensor_msgs/msg/Image", "where_topic": "sensor_msgs/msg/Image",
                 "percept_topic": "std_msgs/msg/Float32MultiArray", "decision_topic": "std_msgs/msg/String",
                 "diagnostics_topic": "diagnostic_msgs/msg/DiagnosticArray"}  # fmt: skip
        self.node, self.types = node, {key: message_type(kind) for key, kind in kinds.items()}
        self.publishers = {key: node.create_publisher(self.types[key], name, qos)
                           for key, name in vars(topics).items() if name is not None}  # fmt: skip
        self.node_name = node.get_fully_qualified_name()
        self.last_diagnostics = -math.inf
        if "percept_topic" in self.publishers:
            from std_msgs.msg import MultiArrayDimension

            self.dimension = MultiArrayDimension(label=",".join(PERCEPT_FIELDS), size=5, stride=5)

    def decided(self, decision: Decision, message: dict, frame_stamp: Any) -> None:
        """Publish a decision's pictures, percept and JSON (``message``: :func:`decision_message`)."""
        publish = self.publishers
        for key, picture in (("eye_input_topic", decision.eye_input), ("where_topic", decision.activity)):
            if key in publish and picture is not None:
                publish[key].publish(image_message(self.types[key], as_bytes(picture), frame_stamp, "dockbot_eye"))
        if "percept_topic" in publish:
            percept = self.types["percept_topic"]()
            percept.layout.dim = [self.dimension]
            seen = math.isfinite(decision.col)
            percept.data = [float(decision.fwd), float(decision.lat), float(seen), float(decision.fresh),
                            float(message["phi"])]  # fmt: skip
            publish["percept_topic"].publish(percept)
        self.said(message)

    def said(self, message: dict) -> None:
        """Publish one decision JSON (a decision, or why the robot stands)."""
        if "decision_topic" in self.publishers:
            self.publishers["decision_topic"].publish(self.types["decision_topic"](data=json.dumps(message)))

    def diagnose(self, now: float, state: str, level: int, values: dict[str, Any]) -> None:
        """Once every :data:`DIAGNOSTICS_PERIOD_S` (``now``: monotonic seconds): the driver's status.

        ``level``: 0 OK, 1 WARN (standing for a reason), 2 ERROR.
        """
        if "diagnostics_topic" not in self.publishers or now - self.last_diagnostics < DIAGNOSTICS_PERIOD_S:
            return
        self.last_diagnostics = now
        from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

        array = self.types["diagnostics_topic"]()
        array.header.stamp = self.node.get_clock().now().to_msg()
        status = DiagnosticStatus(level=bytes([level]), name=STATUS_NAME, message=state,
                                  hardware_id=self.node_name)  # fmt: skip
        status.values = [KeyValue(key=key, value=str(value)) for key, value in values.items()]
        array.status = [status]
        self.publishers["diagnostics_topic"].publish(array)
