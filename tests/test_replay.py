"""A ROS 2 driver's recorded run (``robot.record``) replayed by ``robot=video``: the same decisions, frame for frame.

The bags here are written as the driver writes them (its metadata record, every camera frame, a decision
message on some frames), without ROS; tests/test_ros2_peer.py records one through ROS 2.
"""

import csv
import dataclasses
import json

import numpy as np
import pytest
import torch
from conftest import compose_deploy, require_extra
from test_pilot import PLAIN, WORLD

from dockbot.data.bags import RUN_METADATA, BagRecorder, write_bag
from dockbot.errors import DockbotError
from dockbot.robots.common import load_controller
from dockbot.robots.replay import deploy_footage
from dockbot.robots.ros2_debug import decision_message
from dockbot.world.camera import Camera, CameraConfig

SECOND = 10**9
DECISIONS = "/dockbot/decision"


@pytest.fixture(autouse=True)
def _bags():
    require_extra("mcap_ros2", "bags")


def drive_frames(count=14):
    """A drive toward the orange and past it to the side (so the eye loses it: tracking and stops matter)."""
    x, y = torch.linspace(9, 2, count), torch.linspace(0.5, 3.5, count)
    images = Camera(CameraConfig.from_mapping(PLAIN), WORLD).render(x, y, torch.zeros(count))
    return [(255 * image.permute(1, 2, 0).numpy()).round().astype(np.uint8) for image in images]


def record_run(path, tiny_run, where_run, frames, tamper=None):
    """A bag as the driver records one: a decision on every second frame, with tracking and search on."""
    (path.parent / "r").mkdir()  # the replay's run folder
    options = compose_deploy("robot=ros2", f"checkpoint={tiny_run}", f"eye={where_run}")
    controller, rl_path, eye_path = load_controller(options)
    run = {"checkpoint": str(rl_path), "eye": str(eye_path), "where_code": options.where_code,
           "dock_margin": controller.dock_margin, "robot": dataclasses.asdict(options.robot),
           "camera_topic": "/camera/image_raw", "camera_type": "sensor_msgs/msg/Image", "odom_topic": "/odom",
           "decision_topic": DECISIONS}  # fmt: skip
    said = []
    with BagRecorder(path) as bag:
        bag.metadata(RUN_METADATA, {"run": json.dumps(run)})
        for index, rgb in enumerate(frames):
            bag.image(SECOND + index * SECOND // 10, rgb)
            if index % 2:
                phi = 0.01 * index
                message = decision_message(controller.decide(rgb, phi), index, phi)
                if tamper is not None and len(said) == tamper:
                    message["action"] = "backward" if message["action"] != "backward" else "forward"
                bag.write(
                    DECISIONS, "std_msgs/msg/String", SECOND + index * SECOND // 10 + 1, {"data": json.dumps(message)}
                )
                said.append(message)
    return said


def test_a_recorded_run_replays_to_the_same_decisions(tiny_run, where_run, tmp_path):
    bag = tmp_path / "run.mcap"
    said = record_run(bag, tiny_run, where_run, drive_frames())
    assert len({m["action"] for m in said}) >= 2  # not one answer for every frame
    summary = deploy_footage(compose_deploy("robot=video", f"robot.source={bag}", "robot.video=false"), tmp_path / "r")
    assert summary == {"decisions": len(said), "identical": len(said), "identical_share": 1.0,
                       "first_difference": None}  # fmt: skip
    with (tmp_path / "r" / "decisions.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [int(r["frame"]) for r in rows] == [m["frame"] for m in said] == list(range(1, 14, 2))
    assert all(r["same"] == "True" and r["action"] == r["recorded_action"] for r in rows)
    record = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert record["recorded_checkpoint"] == record["checkpoint"] == str(tiny_run)


def test_a_decision_that_differs_is_counted_and_the_first_one_named(tiny_run, where_run, tmp_path):
    bag = tmp_path / "run.mcap"
    said = record_run(bag, tiny_run, where_run, drive_frames(), tamper=2)
    summary = deploy_footage(compose_deploy("robot=video", f"robot.source={bag}", "robot.video=false"), tmp_path / "r")
    assert summary["identical"] == len(said) - 1
    assert summary["first_difference"]["decision"] == 2 and "action" in summary["first_difference"]["fields"]


def test_a_decision_on_a_frame_the_bag_lacks_is_a_clear_error(tiny_run, where_run, tmp_path):
    bag = tmp_path / "run.mcap"
    record_run(bag, tiny_run, where_run, drive_frames(2))
    broken = tmp_path / "broken.mcap"
    (tmp_path / "b").mkdir()
    with BagRecorder(broken) as writer:  # the same run, its frames left out
        from dockbot.data.bags import read_messages, recorded_run

        writer.metadata(RUN_METADATA, {"run": json.dumps(recorded_run(bag))})
        writer.image(SECOND, drive_frames(1)[0])
        for _, time_ns, decoded in read_messages(bag, [DECISIONS]):
            writer.write(DECISIONS, "std_msgs/msg/String", time_ns, {"data": decoded.data})
    with pytest.raises(DockbotError, match="a decision on camera frame 1, which it does not hold"):
        deploy_footage(compose_deploy("robot=video", f"robot.source={broken}", "robot.video=false"), tmp_path / "b")


def test_a_decision_message_holds_every_number_exactly_and_nan_as_null(tiny_run, where_run):
    options = compose_deploy("robot=ros2", f"checkpoint={tiny_run}", f"eye={where_run}")
    controller, _, _ = load_controller(options)
    frames = drive_frames(14)
    decision = controller.decide(frames[0], 0.125)
    message = decision_message(decision, 0, 0.125)
    assert json.loads(json.dumps(message)) == message  # JSON carries each float exactly
    assert message["probabilities"] is not None and sum(message["probabilities"]) == pytest.approx(1.0)
    plain, _, _ = load_controller(compose_deploy("robot=ros2", f"checkpoint={tiny_run}", f"eye={where_run}",
                                                 "robot.track_steps=0", "robot.search_steps=0"))  # fmt: skip
    blind = decision_message(plain.decide(np.zeros_like(frames[0]), 0.0), 1, 0.0)
    assert blind["col"] is None and blind["fwd"] is None and blind["probabilities"] is None
    stood = decision_message(None, None, 0.0, "camera silent for 0.6 s")
    assert stood["action"] == "stop" and stood["stopped_because"] == "camera silent for 0.6 s"


def test_a_bag_that_is_no_driver_run_plays_as_footage(tiny_run, where_run, tmp_path):
    bag = write_bag(tmp_path / "drive.mcap", [(SECOND + i * SECOND // 10, f) for i, f in enumerate(drive_frames(3))])
    options = compose_deploy("robot=video", f"robot.source={bag}", f"checkpoint={tiny_run}", f"eye={where_run}",
                             "robot.video=false")  # fmt: skip
    assert deploy_footage(options, tmp_path)["frames"] == 3  # a decision a frame, not a replay
