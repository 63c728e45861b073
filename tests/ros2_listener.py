"""A ROS 2 peer for tests/test_ros2_peer.py: listens to the driver's debug topics, writes what it heard on a signal.

    python tests/ros2_listener.py --out heard.json [--node /dockbot] [--set rate_hz=3.0]

It says ``listener: ready`` on stderr once subscribed and ``listener: matched`` once each subscription is
matched to a publisher (from then on it hears every message of the driver's); on SIGINT or SIGTERM it
writes, per topic, the number of messages and a summary of the last one (an image's size and encoding,
the percept's layout, the decision's keys, the diagnostics' status and keys) to ``--out`` and ends with
status 0. ``--set``: once the node's parameter service is up, it asks to set that parameter (a float) and
keeps the answer.
"""

import argparse
import json
import signal
import sys

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import Image
from std_msgs.msg import Float32MultiArray, String


def summary(message) -> dict:
    """What the test checks of one message."""
    if isinstance(message, Image):
        return {
            "height": message.height,
            "width": message.width,
            "encoding": message.encoding,
            "bytes": len(message.data),
            "stamp": message.header.stamp.sec + message.header.stamp.nanosec * 1e-9,
        }
    if isinstance(message, Float32MultiArray):
        return {"label": message.layout.dim[0].label, "values": list(message.data)}
    if isinstance(message, String):
        return json.loads(message.data)
    status = message.status[0]
    return {
        "name": status.name,
        "level": status.level[0],
        "message": status.message,
        "keys": [value.key for value in status.values],
    }


def main() -> None:
    """Subscribe, spin until a stop signal, write --out."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", required=True)
    parser.add_argument("--node", default="/dockbot")
    parser.add_argument("--set", help="NAME=FLOAT: a parameter of the node to try to set while it runs")
    args = parser.parse_args()
    stop: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda number, _frame: stop.append(number))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("dockbot_test_listener")
    topics = {
        f"{args.node}/eye_input": Image,
        f"{args.node}/where": Image,
        f"{args.node}/percept": Float32MultiArray,
        f"{args.node}/decision": String,
        "/diagnostics": DiagnosticArray,
    }
    heard: dict[str, dict] = {topic: {"count": 0, "last": None, "all": []} for topic in topics}

    def listener(topic):
        def hear(message):
            heard[topic]["count"] += 1
            heard[topic]["last"] = summary(message)
            if topic.endswith("/decision"):
                heard[topic]["all"].append(heard[topic]["last"])

        return hear

    subscriptions = [node.create_subscription(kind, topic, listener(topic), 50) for topic, kind in topics.items()]
    answer = None
    if args.set:
        from rclpy.parameter import Parameter
        from rclpy.parameter_client import AsyncParameterClient

        client = AsyncParameterClient(node, args.node)
        name, value = args.set.split("=")
    print("listener: ready", file=sys.stderr, flush=True)
    matched = False
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
        if not matched and all(subscription.get_publisher_count() for subscription in subscriptions):
            matched = True
            print("listener: matched", file=sys.stderr, flush=True)
        if args.set and answer is None and client.services_are_ready():
            answer = client.set_parameters([Parameter(name, value=float(value))])
    if answer is not None and answer.done():
        result = answer.result().results[0]
        heard["set"] = {"successful": result.successful, "reason": result.reason}
    with open(args.out, "w") as handle:
        json.dump(heard, handle)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
