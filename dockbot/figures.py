"""Pictures a person looks at: receptive fields (Figs. 4a-c), relaxation (Fig. 5), weights (Fig. 6), paths (Fig. 7).

Images are numpy arrays (float grey in [0, 1] for weights, uint8 RGB for receptive fields, uint8 BGR for
top views) so the same picture goes to TensorBoard and to a PNG.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import torch

from dockbot.errors import DockbotError
from dockbot.outputs import write_bytes
from dockbot.world.docking import WorldConfig

UNIT_NAMES: tuple[str, ...] = ("critic", "forward", "backward", "left", "right")


def weight_figure(weight: torch.Tensor, shape: tuple[int, int, int], gap: int = 1) -> np.ndarray:
    """Fig. 6: one column per unit (critic, then motors), one 24x16 field per heading cell down it.

    Each unit is scaled to its own largest |weight|: zero is mid grey, positive bright, negative dark.
    """
    cells, rows, cols = shape
    units = weight.detach().cpu().double().reshape(weight.shape[0], cells, rows, cols).numpy()
    canvas = np.ones((cells * (rows + gap) + gap, units.shape[0] * (cols + gap) + gap))
    for u, unit in enumerate(units):
        scale = np.abs(unit).max() or 1.0
        for k in range(cells):
            top, left = gap + k * (rows + gap), gap + u * (cols + gap)
            canvas[top : top + rows, left : left + cols] = 0.5 + 0.5 * unit[k] / scale
    return canvas


def receptive_field_figure(fields: torch.Tensor, sheet: tuple[int, int], gap: int = 1) -> np.ndarray:
    """Fig. 4a for every unit, laid out on the sheet: its RGB field, then its red, green, blue sub-layers.

    ``fields`` is ``(units, 3, rows, cols)``, units in sheet order (row-major). Each unit is scaled to its own
    largest |weight|: zero is mid grey, positive bright, negative dark. Returns uint8 RGB ``(H, W, 3)``.
    """
    units, _, rows, cols = fields.shape
    if units != sheet[0] * sheet[1]:
        raise ValueError(f"{units} fields do not fill a {sheet[0]}x{sheet[1]} sheet")
    scaled = fields.detach().cpu().double().numpy()
    scaled = 0.5 + 0.5 * scaled / np.maximum(np.abs(scaled).reshape(units, -1).max(1), 1e-300)[:, None, None, None]
    tile_w = 4 * cols + 3 * gap  # RGB | R | G | B with a thin gap between them
    canvas = np.full((sheet[0] * (rows + 2 * gap) + 2 * gap, sheet[1] * (tile_w + 2 * gap) + 2 * gap, 3), 0.15)
    for unit in range(units):
        top = 2 * gap + (unit // sheet[1]) * (rows + 2 * gap)
        left = 2 * gap + (unit % sheet[1]) * (tile_w + 2 * gap)
        canvas[top : top + rows, left : left + tile_w] = 1.0  # the gaps inside a tile are white
        panels = [scaled[unit].transpose(1, 2, 0)] + [np.repeat(scaled[unit][c][:, :, None], 3, 2) for c in range(3)]
        for p, panel in enumerate(panels):
            x = left + p * (cols + gap)
            canvas[top : top + rows, x : x + cols] = panel
    return (255 * np.clip(canvas, 0.0, 1.0)).round().astype(np.uint8)


def relaxation_figure(images: torch.Tensor, what: torch.Tensor, sheet: tuple[int, int], first: torch.Tensor,
                      last: torch.Tensor, height: int = 64, gap: int = 4) -> np.ndarray:  # fmt: skip
    """Fig. 5: one row per image: the camera image, u on the what sheet, p after the first and the last step.

    ``images`` ``(N, 3, rows, cols)`` in [0, 1], ``what`` ``(N, units)``, ``first``/``last`` ``(N, rows, cols)``.
    u is scaled to each row's largest activity; p is shown on an absolute scale (black 0, white >= 1), so a
    weak where activity looks dark. Returns uint8 RGB.
    """
    rows = []
    for n in range(len(images)):
        code = what[n].reshape(sheet).double()
        panels = [images[n].permute(1, 2, 0).double(), code / code.max().clamp_min(1e-12), first[n].double(),
                  last[n].double()]  # fmt: skip
        row = []
        for panel in panels:
            panel = panel.clamp(0, 1).numpy()
            panel = np.repeat(panel[:, :, None], 3, 2) if panel.ndim == 2 else panel
            width = max(round(panel.shape[1] * height / panel.shape[0]), 1)
            row += [cv2.resize(panel, (width, height), interpolation=cv2.INTER_NEAREST), np.full((height, gap, 3), 0.6)]
        rows += [np.concatenate(row[:-1], 1), np.full((gap, sum(p.shape[1] for p in row[:-1]), 3), 0.6)]
    return (255 * np.concatenate(rows[:-1], 0)).round().astype(np.uint8)


def lateral_field_figure(
    what_to_where: torch.Tensor,
    where_to_where: torch.Tensor,
    sheet: tuple[int, int],
    where_shape: tuple[int, int],
    grid: tuple[int, int] = (3, 4),
    gap: int = 2,
) -> np.ndarray:
    """Figs. 4b/c: receptive fields of a grid of where units spread over the where area.

    Left block (b): each unit's weights from the what sheet; right block (c): its weights from the where
    area (self-connection zero). Each field is scaled to its own largest |weight|: zero mid grey, positive
    bright, negative dark. The blocks are ``(where units, what units)`` and ``(where units, where units)``.
    Returns uint8 RGB.
    """
    rows, cols = where_shape
    picks = [(round((i + 0.5) * rows / grid[0] - 0.5), round((j + 0.5) * cols / grid[1] - 0.5))
             for i in range(grid[0]) for j in range(grid[1])]  # fmt: skip

    def block(weights: torch.Tensor, shape: tuple[int, int]) -> np.ndarray:
        canvas = np.ones((grid[0] * (shape[0] + gap) + gap, grid[1] * (shape[1] + gap) + gap))
        for k, (r, c) in enumerate(picks):
            field = weights[r * cols + c].detach().double().reshape(shape).numpy()
            top, left = gap + (k // grid[1]) * (shape[0] + gap), gap + (k % grid[1]) * (shape[1] + gap)
            canvas[top : top + shape[0], left : left + shape[1]] = 0.5 + 0.5 * field / (np.abs(field).max() or 1.0)
        return canvas

    b, c = block(what_to_where, sheet), block(where_to_where, where_shape)
    height = max(b.shape[0], c.shape[0])
    b, c = (np.pad(x, ((0, height - x.shape[0]), (0, 0)), constant_values=1.0) for x in (b, c))
    grey = np.concatenate([b, np.full((height, 3 * gap), 0.25), c], 1)
    return (255 * np.repeat(grey[:, :, None], 3, 2)).round().astype(np.uint8)


def save_rgb_png(path: str | Path, image: np.ndarray, zoom: int = 3) -> Path:
    """Save a uint8 RGB image as an upscaled PNG (nearest neighbour, so pixels stay visible)."""
    big = np.repeat(np.repeat(image, zoom, axis=0), zoom, axis=1)
    return _write_png(path, np.ascontiguousarray(big[:, :, ::-1]))


def save_grey_png(path: str | Path, image: np.ndarray, zoom: int = 4) -> Path:
    """Save a grey [0, 1] image as an upscaled PNG (nearest neighbour, so pixels stay visible)."""
    big = np.kron(np.clip(image, 0.0, 1.0), np.ones((zoom, zoom)))
    return _write_png(path, (255 * big).round().astype(np.uint8))


def _write_png(path: str | Path, image: np.ndarray) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    encoded, data = cv2.imencode(path.suffix or ".png", image)
    if not encoded:
        raise DockbotError(f"could not encode image {path}")
    write_bytes(path, data.tobytes())
    return path


def top_view(
    cfg: WorldConfig, path: np.ndarray, scale: int = 16, every: int = 2, until: int | None = None
) -> np.ndarray:
    """Fig. 7: table, orange and the robot's outline along ``path`` (``(T, 3)`` poses x, y, phi).

    The table is at the top; the image's right is +y, so a left turn (phi growing) looks like one.
    Earlier outlines are lighter; the start pose also shows its visual field (dotted in the paper).
    ``until`` draws the episode up to that step only, on the whole path's canvas (a movie's frames
    then all have one size).
    """
    path = np.asarray(path, dtype=np.float64)
    wh, depth = cfg.shoulder_half_width, 2 * cfg.shoulder_half_width
    reach = np.abs(path[:, 1]).max() + wh + depth
    x_min = min(-3.0, path[0, 0] - cfg.field_height - 1)  # room for the start's visual field
    x_max = max(path[:, 0].max() + depth + 2, cfg.field_height + 2)
    y_half = max(reach, cfg.half_width + 2)
    height, width = int((x_max - x_min) * scale), int(2 * y_half * scale)

    def pixel(points: np.ndarray) -> np.ndarray:
        return np.stack([(points[:, 1] + y_half) * scale, (points[:, 0] - x_min) * scale], 1).round().astype(np.int32)

    image = np.full((height, width, 3), 255, np.uint8)
    cv2.rectangle(image, (0, 0), (width, int(-x_min * scale)), (120, 160, 200), -1)
    cv2.circle(image, tuple(pixel(np.zeros((1, 2)))[0]), int(0.8 * scale), (0, 140, 255), -1)
    last = len(path) - 1 if until is None else min(until, len(path) - 1)
    shown = list(range(0, last, every)) + [last]
    for rank, t in enumerate(shown):
        x, y, phi = path[t]
        heading, left = np.array([-np.cos(phi), -np.sin(phi)]), np.array([np.sin(phi), -np.cos(phi)])
        front = np.array([x, y])
        body = np.stack([front + wh * left, front - wh * left, front - wh * left - depth * heading,
                         front + wh * left - depth * heading])  # fmt: skip
        shade = int(210 - 170 * (rank + 1) / len(shown))
        cv2.polylines(image, [pixel(body)], True, (shade, shade, shade), 1, cv2.LINE_AA)
        if t == shown[-1] or t == 0:
            tip = pixel(np.stack([front - 0.5 * depth * heading, front + 0.3 * depth * heading]))
            cv2.arrowedLine(image, tuple(tip[0]), tuple(tip[1]), (40, 40, 40), 2, cv2.LINE_AA, tipLength=0.3)
        if t == 0:
            corners = ((0, cfg.half_width), (0, -cfg.half_width), (cfg.field_height, -cfg.half_width),
                       (cfg.field_height, cfg.half_width))  # fmt: skip
            field = pixel(np.stack([front + lat * left + fwd * heading for fwd, lat in corners]))
            for a, b in zip(field, np.roll(field, -1, axis=0), strict=True):
                _dotted_line(image, a, b, (200, 120, 60))
    cv2.polylines(image, [pixel(path[: last + 1, :2])], False, (60, 60, 220), 1, cv2.LINE_AA)
    return image


def _dotted_line(image: np.ndarray, a: np.ndarray, b: np.ndarray, colour: tuple[int, int, int]) -> None:
    count = max(int(np.hypot(*(b - a)) / 6), 1)
    for s in np.linspace(0, 1, count, endpoint=False):
        p = (a + s * (b - a)).round().astype(int)
        cv2.circle(image, (int(p[0]), int(p[1])), 1, colour, -1)


def save_top_view(path: str | Path, cfg: WorldConfig, poses: np.ndarray) -> Path:
    """Draw :func:`top_view` of one episode's poses and save it as a PNG."""
    return _write_png(path, top_view(cfg, poses))
