"""Movies of simulated episodes, like the paper's Figs. 7 and 8 as they happen.

Each frame shows, side by side, the camera image the robot saw, the where activity it acted on (in the
camera's layout, so it lines up with the image) and the top view of the episode so far. Frames are
recorded while the episodes run (:class:`FrameRecorder`), composed by :func:`movie_frame` and written by
:func:`write_movie`, which checks every frame's shape first: OpenCV silently drops a frame of another size.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np
import torch

from dockbot.errors import DockbotError
from dockbot.figures import top_view
from dockbot.outputs import partial_path
from dockbot.world.docking import WorldConfig

PANEL_ZOOM = 10  # a 24x16 camera or where picture becomes 240x160 on screen
FOURCC = "mp4v"


class FrameRecorder:
    """Keeps what the first ``count`` robots saw at every perception step: images, where activity, seen."""

    def __init__(self, count: int) -> None:
        """Record robots ``0 .. count - 1`` of every batch handed to :meth:`__call__`."""
        self.count = count
        self.images: list[torch.Tensor] = []
        self.where: list[torch.Tensor] = []
        self.seen: list[torch.Tensor] = []

    def __call__(self, images: torch.Tensor, where: torch.Tensor, seen: torch.Tensor | None) -> None:
        """Record one step: images ``(B, 3, H, W)``, where activity in camera layout ``(B, H, W)``, seen ``(B,)``."""
        n = self.count
        self.images.append(images[:n].detach().clone())
        self.where.append(where[:n].detach().clone())
        self.seen.append(torch.ones(min(n, images.shape[0]), dtype=torch.bool) if seen is None else seen[:n].clone())

    def episode(self, index: int, steps: int) -> list[tuple[np.ndarray, np.ndarray, bool]]:
        """Robot ``index``'s frames of an episode of ``steps`` moves: one per decision, then the final pose.

        The final pose is the last recorded step (record it after the episodes end, see ``deploy_sim``).
        """
        if len(self.images) < steps + 1:
            raise ValueError(f"{len(self.images)} recorded steps cannot hold an episode of {steps} moves and its end")
        chosen = [*range(steps), len(self.images) - 1]
        return [(self.images[t][index].numpy(), self.where[t][index].numpy(), bool(self.seen[t][index]))
                for t in chosen]  # fmt: skip


def camera_panel(image: np.ndarray, zoom: int = PANEL_ZOOM) -> np.ndarray:
    """An RGB image ``(3, H, W)`` in [0, 1] as an upscaled BGR uint8 picture (nearest, so pixels stay visible)."""
    bgr = (255 * np.clip(image, 0.0, 1.0)).round().astype(np.uint8).transpose(1, 2, 0)[:, :, ::-1]
    return np.ascontiguousarray(np.repeat(np.repeat(bgr, zoom, 0), zoom, 1))


def where_panel(where: np.ndarray, seen: bool, zoom: int = PANEL_ZOOM) -> np.ndarray:
    """A where activity ``(H, W)`` scaled to its own peak, as an upscaled colour-mapped BGR uint8 picture."""
    peak = float(np.abs(where).max())
    grey = (255 * np.clip(where / peak if peak > 0 else where, 0.0, 1.0)).round().astype(np.uint8)
    panel = cv2.applyColorMap(np.repeat(np.repeat(grey, zoom, 0), zoom, 1), cv2.COLORMAP_INFERNO)
    if not seen:
        cv2.putText(panel, "no orange", (8, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 1, cv2.LINE_AA)
    return panel


def movie_frame(image: np.ndarray, where: np.ndarray, seen: bool, top: np.ndarray) -> np.ndarray:
    """One frame: camera image over where activity on the left, the top view (scaled to their height) right.

    Width and height are even (some codecs need it). Returns BGR uint8 ``(H, W, 3)``.
    """
    left = np.concatenate([camera_panel(image), where_panel(where, seen)], axis=0)
    height = left.shape[0]
    width = max(1, round(top.shape[1] * height / top.shape[0]))
    right = cv2.resize(top, (width, height), interpolation=cv2.INTER_AREA)
    frame = np.concatenate([left, right], axis=1)
    pad_rows, pad_cols = frame.shape[0] % 2, frame.shape[1] % 2
    return np.pad(frame, ((0, pad_rows), (0, pad_cols), (0, 0)), constant_values=255)


def episode_frames(world: WorldConfig, path: np.ndarray, seen_frames: Sequence[tuple[np.ndarray, np.ndarray, bool]]
                   ) -> list[np.ndarray]:  # fmt: skip
    """The frames of one episode: poses ``path`` ``(T, 3)`` and what was seen at each of them (T entries)."""
    if len(seen_frames) != len(path):
        raise ValueError(f"{len(seen_frames)} recorded frames for a path of {len(path)} poses")
    return [movie_frame(image, where, seen, top_view(world, path, until=t))
            for t, (image, where, seen) in enumerate(seen_frames)]  # fmt: skip


def write_movie(path: str | Path, frames: Sequence[np.ndarray], fps: float) -> Path:
    """Write ``frames`` (BGR uint8, all of one shape) as an MP4 (mp4v); atomic: a partial file never stays."""
    if not len(frames):
        raise DockbotError(f"movie {path}: no frames to write")
    with MovieWriter(path, fps) as movie:
        for frame in frames:
            movie.add(frame)
    return movie.path


class MovieWriter:
    """An MP4 (mp4v) written a frame at a time, so a long movie is never held in memory.

    Use it as a context manager: the movie appears under its name when the block ends cleanly, once
    OpenCV's file is read back with every frame (OpenCV reports no write error, so a full disk would
    otherwise leave an unplayable movie); on an error, or when nothing was added, no file is left.
    """

    def __init__(self, path: str | Path, fps: float) -> None:
        self.path, self.fps, self.frames = Path(path), float(fps), 0
        self._partial = partial_path(self.path)
        self._writer: cv2.VideoWriter | None = None
        self._shape: tuple[int, ...] | None = None

    def __enter__(self) -> MovieWriter:
        return self

    def __exit__(self, kind: type[BaseException] | None, *rest: object) -> None:
        if kind is None and self.frames:
            self.close()
        else:
            self.discard()

    def add(self, frame: np.ndarray) -> None:
        """Append one BGR uint8 frame ``(H, W, 3)`` of the first frame's shape (OpenCV drops any other silently)."""
        if self._writer is None:
            self._open(frame.shape)
        if frame.shape != self._shape or frame.dtype != np.uint8:
            raise DockbotError(f"movie {self.path}: frame {self.frames} is {frame.dtype} {frame.shape}, the first is "
                               f"uint8 {self._shape}")  # fmt: skip
        self._writer.write(np.ascontiguousarray(frame))
        self.frames += 1

    def close(self) -> Path:
        """Finish the movie, check that it reads back whole, and publish it under its name."""
        if self._writer is None:
            raise DockbotError(f"movie {self.path}: no frames to write")
        self._writer.release()
        self._writer = None
        readable = _frame_count(self._partial)
        if readable != self.frames:
            self._partial.unlink(missing_ok=True)
            raise DockbotError(f"movie {self.path}: OpenCV's file holds {readable} of its {self.frames} frames (is "
                               "the disk full?); nothing was written under that name")  # fmt: skip
        os.replace(self._partial, self.path)
        return self.path

    def discard(self) -> None:
        """Leave no file: an unfinished movie is removed."""
        if self._writer is not None:
            self._writer.release()
            self._writer = None
        self._partial.unlink(missing_ok=True)

    def _open(self, shape: tuple[int, ...]) -> None:
        if len(shape) != 3 or shape[2] != 3:
            raise DockbotError(f"movie {self.path}: frames must be BGR images (H, W, 3), got shape {shape}")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._shape = shape
        self._writer = cv2.VideoWriter(str(self._partial), cv2.VideoWriter_fourcc(*FOURCC), self.fps,
                                       (shape[1], shape[0]))  # fmt: skip
        if not self._writer.isOpened():
            self._writer = None
            raise DockbotError(f"movie {self.path}: OpenCV cannot write {FOURCC} MP4 files here")


def _frame_count(path: Path) -> int:
    """The frames an MP4 says it holds (0 where OpenCV cannot open it)."""
    if not path.is_file() or path.stat().st_size == 0:
        return 0
    capture = cv2.VideoCapture(str(path))
    try:
        return int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) if capture.isOpened() else 0
    finally:
        capture.release()
