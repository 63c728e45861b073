"""Images and video frames from the user's files: a folder, a glob pattern, one image, a video or a rosbag2 bag.

Every frame comes out as RGB uint8 ``(H, W, 3)`` with a name (the file name, or for a video or a bag the
frame index counted from 0). A source that yields nothing or cannot be read is one :class:`DockbotError`.
"""

from __future__ import annotations

import glob
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np

from dockbot.data.bags import is_bag, read_bag
from dockbot.data.photos import IMAGE_SUFFIXES
from dockbot.errors import DockbotError

IMAGE_FILE_SUFFIXES = (*IMAGE_SUFFIXES, ".bmp", ".tif", ".tiff", ".webp")


def read_image(path: str | Path) -> np.ndarray:
    """One image file as RGB uint8 ``(H, W, 3)``; an unreadable file is a DockbotError naming it."""
    data = np.fromfile(path, dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if image is None:
        raise DockbotError(f"cannot read {path} as an image (not an image, or a truncated or corrupt file)")
    return np.ascontiguousarray(image[:, :, ::-1])


def image_paths(source: str) -> list[Path] | None:
    """The image files ``source`` names (a folder, a glob pattern or one image), or None for a video.

    A folder or a pattern yields its files with an image suffix (any case), sorted; a pattern itself is
    matched as the shell would (case-sensitive on Linux).
    """
    path = Path(source).expanduser()
    if path.is_dir():
        paths = sorted(p for p in path.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_FILE_SUFFIXES)
        if not paths:
            raise DockbotError(f"no images ({', '.join(IMAGE_FILE_SUFFIXES)}) in the folder {path}")
        return paths
    if path.is_file():
        return [path] if path.suffix.lower() in IMAGE_FILE_SUFFIXES else None
    if any(char in source for char in "*?["):
        matches = [Path(p) for p in glob.glob(str(path), recursive=True) if Path(p).is_file()]
        paths = sorted(p for p in matches if p.suffix.lower() in IMAGE_FILE_SUFFIXES)  # as for a folder
        if not paths:
            raise DockbotError(f"no image files match the pattern {source}")
        return paths
    raise DockbotError(f"source not found: {source} (give a folder, a glob pattern, an image or a video file)")


def frames(source: str, image_topic: str | None = None) -> Iterator[tuple[str, np.ndarray]]:
    """``(name, RGB uint8 image)`` for every image, video frame or bag frame of ``source``, in order.

    ``image_topic``: a bag's camera topic (None: its only one).
    """
    if is_bag(source):
        for index, frame in enumerate(read_bag(source, image_topic)):
            yield str(index), frame.rgb
        return
    paths = image_paths(source)
    if paths is not None:
        for path in paths:
            yield path.name, read_image(path)
        return
    capture = cv2.VideoCapture(str(Path(source).expanduser()))
    try:
        if not capture.isOpened():
            raise DockbotError(f"cannot open {source} as a video (and it is not an image file)")
        index = 0
        while True:
            ok, frame = capture.read()
            if not ok:
                break
            yield str(index), np.ascontiguousarray(frame[:, :, ::-1])
            index += 1
        if index == 0:
            raise DockbotError(f"the video {source} has no frames that can be read")
    finally:
        capture.release()
