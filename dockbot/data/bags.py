"""Recorded drives as ROS users keep them: rosbag2 MCAP files, read and written without a ROS install.

A bag (an ``.mcap`` file, or a rosbag2 folder with one in it) holds camera messages (``sensor_msgs/msg/Image``
or ``CompressedImage``) and usually odometry (``nav_msgs/msg/Odometry``). :func:`read_bag` yields every
camera frame as RGB with its time and the heading φ of the newest odometry before it (the yaw turned since
the first odometry message, unwrapped), through the same converters as the ROS 2 driver
(:mod:`dockbot.robots.messages`). :class:`BagRecorder` records frames and odometry as they come (the
fake base's ``--record``), :func:`write_bag` a list of them (the tests). The ``mcap`` and
``mcap-ros2-support`` packages do the work (extra ``[bags]``).
"""

from __future__ import annotations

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

_RULE = "=" * 80
_TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
_HEADER = f"MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n{_RULE}\n{_TIME}"
_VECTOR = "float64 x\nfloat64 y\nfloat64 z\n"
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
    make_reader, decoders = _mcap()
    heading, phi, first, count = HeadingTracker(), None, None, 0
    wanted = [camera] if odometry is None else [camera, odometry]
    with path.open("rb") as handle:
        messages = make_reader(handle, decoder_factories=[decoders()]).iter_decoded_messages(wanted)
        try:
            for _, channel, message, decoded in messages:
                if channel.topic == odometry:
                    q = decoded.pose.pose.orientation
                    phi = heading.update(yaw_from_quaternion(q.x, q.y, q.z, q.w))
                    continue
                first = message.log_time if first is None else first
                if topics[camera].endswith("CompressedImage"):
                    rgb = compressed_to_rgb(decoded.data)
                else:
                    rgb = image_to_rgb(decoded.data, decoded.width, decoded.height, decoded.encoding, decoded.step)
                count += 1
                yield BagFrame((message.log_time - first) * 1e-9, rgb, phi)
        except DockbotError:
            raise
        except Exception as error:  # a damaged chunk or a message its schema does not describe
            raise DockbotError(f"the bag {path} cannot be read after {count} frames "
                               f"({type(error).__name__}: {error})") from None  # fmt: skip
    if count == 0:
        raise DockbotError(f"the bag {path} has no messages on its camera topic {camera}")


class BagRecorder:
    """Writes camera frames (rgb8 ``Image``, or PNG ``CompressedImage``) and odometry to an MCAP bag as they come.

    Use it as a context manager: the bag is finished (and readable) on every exit path.
    """

    def __init__(self, path: str | Path, image_topic: str = "/camera/image_raw", odom_topic: str = "/odom",
                 compressed: bool = False) -> None:  # fmt: skip
        _mcap()
        from mcap_ros2.writer import Writer

        self.path, self.image_topic, self.odom_topic, self.compressed = Path(path), image_topic, odom_topic, compressed
        self._handle = self.path.open("wb")
        self._writer = Writer(self._handle)
        image_type = IMAGE_TYPES[1] if compressed else IMAGE_TYPES[0]
        self._image = self._writer.register_msgdef(image_type, DEFINITIONS[image_type])
        self._odometry = self._writer.register_msgdef(ODOMETRY_TYPE, DEFINITIONS[ODOMETRY_TYPE])

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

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
        self._writer.write_message(self.image_topic, self._image, message, log_time=time_ns)

    def odometry(self, time_ns: int, yaw: float) -> None:
        """One odometry reading (a heading ``yaw``, radians), stamped and logged at ``time_ns``."""
        message = _odometry_message(_header(time_ns, "odom"), yaw)
        self._writer.write_message(self.odom_topic, self._odometry, message, log_time=time_ns)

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
