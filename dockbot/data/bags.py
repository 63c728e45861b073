"""Recorded drives as ROS users keep them: rosbag2 MCAP files, read and written without a ROS install.

A bag (an ``.mcap`` file, or a rosbag2 folder with one in it) holds camera messages (``sensor_msgs/msg/Image``
or ``CompressedImage``) and usually odometry (``nav_msgs/msg/Odometry``). :func:`read_bag` yields every
camera frame as RGB with its time and the heading φ of the newest odometry before it (the yaw turned since
the first odometry message, unwrapped), through the same converters as the ROS 2 driver
(:mod:`dockbot.robots.messages`). :class:`BagRecorder` records messages as they come (the fake base's
``--record``, the ROS 2 driver's ``robot.record``), :func:`write_bag` a list of frames (the tests);
:func:`read_messages` reads any topic back, :func:`recorded_run` what a driver's bag says of its run. The
``mcap`` and ``mcap-ros2-support`` packages do the work (extra ``[bags]``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from dockbot.errors import DockbotError
from dockbot.robots.messages import HeadingTracker, compressed_to_rgb, image_to_rgb, yaw_from_quaternion

IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
ODOMETRY_TYPE = "nav_msgs/msg/Odometry"
DECISION_TYPE = "std_msgs/msg/String"  # a driver's decisions: one JSON object each
RUN_METADATA = "dockbot.run"  # the metadata record of a driver's bag: its settings and topics (recorded_run)

_RULE = "=" * 80
_TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
_HEADER = f"MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n{_RULE}\n{_TIME}"
_VECTOR = "float64 x\nfloat64 y\nfloat64 z\n"
_TWIST = "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"
# ROS 2 message definitions as rosbag2 stores them (each type, then the types it uses).
DEFINITIONS: dict[str, str] = {
    "sensor_msgs/msg/CompressedImage": f"std_msgs/Header header\nstring format\nuint8[] data\n{_RULE}\n{_HEADER}",
    "sensor_msgs/msg/Image": "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
    f"uint8 is_bigendian\nuint32 step\nuint8[] data\n{_RULE}\n{_HEADER}",
    ODOMETRY_TYPE: "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
    f"geometry_msgs/TwistWithCovariance twist\n{_RULE}\n{_HEADER}\n{_RULE}\n"
    f"MSG: geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\nfloat64[36] covariance\n{_RULE}\n"
    f"MSG: geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n{_RULE}\n"
    f"MSG: geometry_msgs/Point\n{_VECTOR}{_RULE}\n"
    f"MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n{_RULE}\n"
    f"MSG: geometry_msgs/TwistWithCovariance\ngeometry_msgs/Twist twist\nfloat64[36] covariance\n{_RULE}\n"
    f"MSG: geometry_msgs/Twist\ngeometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n{_RULE}\n"
    f"MSG: geometry_msgs/Vector3\n{_VECTOR}",
    "geometry_msgs/msg/Twist": f"{_TWIST}{_RULE}\nMSG: geometry_msgs/Vector3\n{_VECTOR}",
    "geometry_msgs/msg/TwistStamped": f"std_msgs/Header header\ngeometry_msgs/Twist twist\n{_RULE}\n{_HEADER}\n"
    f"{_RULE}\nMSG: geometry_msgs/Twist\n{_TWIST}{_RULE}\nMSG: geometry_msgs/Vector3\n{_VECTOR}",
    "std_msgs/msg/Bool": "bool data\n",
    DECISION_TYPE: "string data\n",
}


@dataclass(frozen=True)
class BagFrame:
    """One camera frame of a bag: seconds since the first frame, RGB uint8 ``(H, W, 3)``, φ (None: no odometry)."""

    time_s: float
    rgb: np.ndarray
    phi: float | None


def is_bag(source: Any) -> bool:
    """Whether ``source`` names a bag: an ``.mcap`` file, or a rosbag2 folder (``metadata.yaml``) with one."""
    path = Path(str(source)).expanduser()
    if path.is_file():
        return path.suffix.lower() == ".mcap"
    return path.is_dir() and (path / "metadata.yaml").is_file() and any(path.glob("*.mcap"))


def bag_file(source: Any) -> Path:
    """The MCAP file of a bag (a rosbag2 folder must hold exactly one)."""
    path = Path(str(source)).expanduser()
    if path.is_file():
        return path
    files = sorted(path.glob("*.mcap"))
    if len(files) != 1:
        raise DockbotError(f"the rosbag2 folder {path} holds {len(files)} .mcap files; name the one to read")
    return files[0]


def _mcap() -> tuple[Any, Any]:
    """``mcap.reader.make_reader`` and the ROS 2 decoder factory, or one clear error saying how to install them."""
    try:
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory
    except ImportError as error:
        raise DockbotError(f"reading rosbag2 files needs mcap: pip install -e '.[bags]' ({error})") from None
    return make_reader, DecoderFactory


def bag_topics(path: Path) -> dict[str, str]:
    """``{topic: message type}`` of a bag's channels."""
    make_reader, _ = _mcap()
    try:
        with path.open("rb") as handle:
            summary = make_reader(handle).get_summary()
    except OSError as error:
        raise DockbotError(f"cannot read the bag {path}: {error.strerror or error}") from None
    except Exception as error:  # the mcap library raises its own errors (and struct/value errors) on bad data
        raise DockbotError(f"{path} is not a readable MCAP bag ({type(error).__name__}: {error})") from None
    if summary is None:
        raise DockbotError(f"{path} is not a finished MCAP bag (no summary: was the recording cut off?)")
    return {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values() if c.schema_id in
            summary.schemas}  # fmt: skip


def choose_topic(topics: dict[str, str], types: tuple[str, ...], named: str | None, what: str,
                 path: Path) -> str | None:  # fmt: skip
    """The topic of ``types`` to read: ``named`` (which must be one), else the only one (None: there is none)."""
    candidates = sorted(topic for topic, kind in topics.items() if kind in types)
    if named:
        if named not in candidates:
            raise DockbotError(f"the bag {path} has no {what} topic {named!r}; its {what} topics: {candidates} "
                               f"(all topics: {topics})")  # fmt: skip
        return named
    if len(candidates) > 1:
        raise DockbotError(f"the bag {path} has several {what} topics {candidates}; choose one")
    return candidates[0] if candidates else None


def read_messages(source: Any, topics: list[str]) -> Iterator[tuple[str, int, Any]]:
    """``(topic, log time ns, decoded message)`` of ``topics`` in the bag ``source``, in recording order.

    A damaged chunk or a message its schema does not describe is one clear error, naming how far it got.
    """
    path = bag_file(source)
    make_reader, decoders = _mcap()
    count = 0
    with path.open("rb") as handle:
        messages = make_reader(handle, decoder_factories=[decoders()]).iter_decoded_messages(topics)
        try:
            for _, channel, message, decoded in messages:
                count += 1
                yield channel.topic, message.log_time, decoded
        except DockbotError:
            raise
        except Exception as error:  # the mcap library raises its own errors (and struct/value errors) on bad data
            raise DockbotError(f"the bag {path} cannot be read after {count} messages "
                               f"({type(error).__name__}: {error})") from None  # fmt: skip


def frame_of(kind: str, decoded: Any) -> np.ndarray:
    """The RGB ``uint8`` frame of a decoded camera message of type ``kind`` (:data:`IMAGE_TYPES`)."""
    if kind.endswith("CompressedImage"):
        return compressed_to_rgb(decoded.data)
    return image_to_rgb(decoded.data, decoded.width, decoded.height, decoded.encoding, decoded.step)


def read_bag(source: Any, image_topic: str | None = None, odom_topic: str | None = None) -> Iterator[BagFrame]:
    """Every camera frame of the bag ``source``, in recording order, with its heading (module docstring).

    ``image_topic`` / ``odom_topic``: which topics to read; None: the bag's only one of each kind (a bag
    without odometry gives φ None).
    """
    path = bag_file(source)
    topics = bag_topics(path)
    camera = choose_topic(topics, IMAGE_TYPES, image_topic, "camera", path)
    if camera is None:
        raise DockbotError(f"the bag {path} has no camera topic ({' or '.join(IMAGE_TYPES)}); its topics: {topics}")
    odometry = choose_topic(topics, (ODOMETRY_TYPE,), odom_topic, "odometry", path)
    heading, phi, first, count = HeadingTracker(), None, None, 0
    for topic, log_time, decoded in read_messages(path, [camera] if odometry is None else [camera, odometry]):
        if topic == odometry:
            q = decoded.pose.pose.orientation
            phi = heading.update(yaw_from_quaternion(q.x, q.y, q.z, q.w))
            continue
        first = log_time if first is None else first
        count += 1
        yield BagFrame((log_time - first) * 1e-9, frame_of(topics[camera], decoded), phi)
    if count == 0:
        raise DockbotError(f"the bag {path} has no messages on its camera topic {camera}")


def recorded_run(source: Any) -> dict | None:
    """What a driver's bag (``robot.record``) says of its run: settings, checkpoints, topics; None: another bag."""
    path = bag_file(source)
    bag_topics(path)  # a bag that cannot be read is one clear error here
    make_reader, _ = _mcap()
    with path.open("rb") as handle:
        for record in make_reader(handle).iter_metadata():
            if record.name == RUN_METADATA:
                try:
                    return json.loads(record.metadata["run"])
                except (KeyError, ValueError):
                    raise DockbotError(f"the bag {path} has a damaged {RUN_METADATA} record") from None
    return None


class BagRecorder:
    """Writes messages to an MCAP bag as they come: any type of :data:`DEFINITIONS`, as dicts of their fields.

    :meth:`image` and :meth:`odometry` write a camera frame (rgb8 ``Image``, or PNG ``CompressedImage``)
    and a heading on the recorder's topics. Use it as a context manager: the bag is finished (and
    readable) on every exit path.
    """

    def __init__(self, path: str | Path, image_topic: str = "/camera/image_raw", odom_topic: str = "/odom",
                 compressed: bool = False) -> None:  # fmt: skip
        _mcap()
        from mcap_ros2.writer import Writer

        self.path, self.image_topic, self.odom_topic, self.compressed = Path(path), image_topic, odom_topic, compressed
        self._handle = self.path.open("wb")
        self._writer = Writer(self._handle)
        self._schemas: dict[str, Any] = {}

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def write(self, topic: str, kind: str, time_ns: int, message: dict) -> None:
        """One message of type ``kind`` (e.g. ``sensor_msgs/msg/Image``) on ``topic``, logged at ``time_ns``."""
        if kind not in self._schemas:
            if kind not in DEFINITIONS:
                raise DockbotError(f"a bag cannot record {kind} messages; it records {sorted(DEFINITIONS)}")
            self._schemas[kind] = self._writer.register_msgdef(kind, DEFINITIONS[kind])
        self._writer.write_message(topic, self._schemas[kind], message, log_time=time_ns, publish_time=time_ns)

    def metadata(self, name: str, data: dict[str, str]) -> None:
        """A metadata record ``name`` of string keys and values (as :func:`recorded_run` reads)."""
        self._writer.add_metadata(name, data)

    def image(self, time_ns: int, rgb: np.ndarray) -> None:
        """One camera frame (RGB uint8 ``(H, W, 3)``), stamped and logged at ``time_ns``."""
        rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
        header = _header(time_ns, "camera")
        if self.compressed:
            ok, png = cv2.imencode(".png", rgb[:, :, ::-1])
            message = {"header": header, "format": "png", "data": png.tobytes()}
        else:
            message = {"header": header, "height": rgb.shape[0], "width": rgb.shape[1], "encoding": "rgb8",
                       "is_bigendian": 0, "step": 3 * rgb.shape[1], "data": rgb.tobytes()}  # fmt: skip
        self.write(self.image_topic, IMAGE_TYPES[int(self.compressed)], time_ns, message)

    def odometry(self, time_ns: int, yaw: float) -> None:
        """One odometry reading (a heading ``yaw``, radians), stamped and logged at ``time_ns``."""
        self.write(self.odom_topic, ODOMETRY_TYPE, time_ns, _odometry_message(_header(time_ns, "odom"), yaw))

    def close(self) -> None:
        """Finish the bag and close the file (again: nothing)."""
        if not self._handle.closed:
            self._writer.finish()
            self._handle.close()


def write_bag(path: str | Path, images: Iterable[tuple[int, np.ndarray]], odometry: Iterable[tuple[int, float]] = (),
              compressed: bool = False) -> Path:  # fmt: skip
    """Record ``(time ns, RGB frame)`` and ``(time ns, yaw)`` to an MCAP bag, in time order (:class:`BagRecorder`)."""
    records = [(t, 0, rgb) for t, rgb in images] + [(t, 1, yaw) for t, yaw in odometry]
    with BagRecorder(path, compressed=compressed) as recorder:
        for time_ns, kind, value in sorted(records, key=lambda record: (record[0], record[1])):
            if kind == 0:
                recorder.image(time_ns, value)
            else:
                recorder.odometry(time_ns, value)
    return Path(path)


def _header(time_ns: int, frame_id: str) -> dict:
    if time_ns < 0:
        raise ValueError(f"a bag's times are nanoseconds since 1970, at least 0; got {time_ns}")
    return {"stamp": {"sec": time_ns // 10**9, "nanosec": time_ns % 10**9}, "frame_id": frame_id}


def _odometry_message(header: dict, yaw: float) -> dict:
    """An ``Odometry`` message (as a dict) at the origin, turned by ``yaw`` about the vertical."""
    zero = {"x": 0.0, "y": 0.0, "z": 0.0}
    orientation = {**zero, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}
    return {"header": header, "child_frame_id": "base_link",
            "pose": {"pose": {"position": zero, "orientation": orientation}, "covariance": [0.0] * 36},
            "twist": {"twist": {"linear": zero, "angular": zero}, "covariance": [0.0] * 36}}  # fmt: skip
