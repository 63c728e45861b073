"""Perception codes shared by training, evaluation and deployment (Eq. 2).

- the where code p: a Gaussian on the 24x16 where area at the perceived target, in image layout
  (row 0 is the far edge of the visual field, the last row the gripper tips; pixel centres at +0.5);
- the heading code Phi: a population of Gaussian tuning curves over the robot's heading phi;
- the perceptual state f = p (x) Phi, flattened heading-major: ``f[k * H * W + row * W + col]``;
- the read-out of a where code: the sub-pixel position and strength of its peak.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from numba import njit

from dockbot.config import build_section
from dockbot.errors import DockbotError
from dockbot.networks.windowed import ROBOT_LOOP, WindowShape
from dockbot.world.docking import WorldConfig, target_in_view


@dataclass(frozen=True)
class PerceptConfig:
    """Widths and layout of the codes; defaults are the paper's seven heading cells over +-45 deg."""

    where_sigma: float = 1.0
    heading_cells: int = 7
    heading_min_deg: float = -45.0
    heading_max_deg: float = 45.0
    heading_sigma_deg: float = 15.0

    @classmethod
    def from_mapping(cls, values: Any) -> PerceptConfig:
        """Build from a dict or OmegaConf node; an unknown key or a wrong type is a :class:`DockbotError`."""
        config = build_section(cls, values, "rl.percept")
        if config.heading_cells < 1 or config.where_sigma <= 0 or config.heading_sigma_deg <= 0:
            raise DockbotError("percept: heading_cells must be >= 1 and both sigmas > 0")
        return config

    def heading_centres(self) -> torch.Tensor:
        """The preferred headings of the heading cells, in radians."""
        if self.heading_cells == 1:
            return torch.tensor([math.radians((self.heading_min_deg + self.heading_max_deg) / 2)])
        degrees = torch.linspace(self.heading_min_deg, self.heading_max_deg, self.heading_cells, dtype=torch.float64)
        return torch.deg2rad(degrees).float()


# Tuning-curve values below this are set to zero. Far Gaussian tails (and their products) would
# otherwise be subnormal floats, which x86 CPUs handle tens of times slower in every product with f;
# the value is 7.4 sigma out, far below anything that could change a decision.
TAIL_CUTOFF = 1e-12
_TAIL_EXPONENT = math.log(TAIL_CUTOFF) - 1.0
# The windowed percept's Gaussians by recurrence where every window cell is within this many sigma of the
# peak: each exponent above -72, so no subnormal (slow on x86) and no overflow of the ratios.
_RECURRENCE_REACH = 12.0


def gaussian(distance: torch.Tensor, sigma: float) -> torch.Tensor:
    """A unit-peak Gaussian tuning curve, exp(-d^2 / (2 sigma^2)), with tails below TAIL_CUTOFF zeroed."""
    return _standard_gaussian_(distance / sigma)


def _standard_gaussian_(z: torch.Tensor) -> torch.Tensor:
    """exp(-z^2 / 2) in place of ``z`` (distances in units of sigma), tails below TAIL_CUTOFF zeroed.

    The exponent is clamped just below ln(TAIL_CUTOFF) first: the far tail is zeroed all the same, and
    exp never returns a subnormal, which costs x86 CPUs many times a normal result.
    """
    exponent = z.square_().mul_(-0.5).clamp_min_(_TAIL_EXPONENT)
    return torch.nn.functional.threshold_(exponent.exp_(), TAIL_CUTOFF, 0.0)


def gaussian_at(col: torch.Tensor, row: torch.Tensor, width: int, height: int, sigma: float) -> torch.Tensor:
    """A unit-peak Gaussian on the ``height x width`` where area centred at image position (col, row).

    Positions are in pixels from the top-left corner (a pixel's centre is at +0.5). Returns ``(B, height, width)``.
    """
    cols = torch.arange(width, dtype=col.dtype, device=col.device) + 0.5
    rows = torch.arange(height, dtype=row.dtype, device=row.device) + 0.5
    col_profile = gaussian(cols - col[:, None], sigma)
    row_profile = gaussian(rows - row[:, None], sigma)
    return row_profile[:, :, None] * col_profile[:, None, :]


def where_code(fwd: torch.Tensor, lat: torch.Tensor, width: int, height: int, sigma: float) -> torch.Tensor:
    """A unit-peak Gaussian on the ``height x width`` where area at column ``lat + width/2``, ``fwd`` rows up.

    Returns shape ``(B, height, width)``.
    """
    return gaussian_at(lat + width / 2, height - fwd, width, height, sigma)


def camera_where_to_world(where: torch.Tensor) -> torch.Tensor:
    """A where code in camera-image layout ``(B, H, W)`` in the world's layout (columns mirrored).

    A camera image has the robot's left on its left; the world's where code has column lat + W/2 with
    lat > 0 on the robot's left, so it is the image mirrored left to right.
    """
    return torch.flip(where, dims=(-1,))


def decode_where(where: torch.Tensor, window: int = 2) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Sub-pixel peak of where codes ``(B, H, W)``: ``(col, row, strength)``, each ``(B,)``.

    Around the strongest unit, the logarithm of the activity is fitted (least squares, weighted by the
    activity) by an isotropic paraboloid, which is exact for a Gaussian bump (of width sigma >= 1 px; a
    narrower one in a corner can leave too few units above 5% for the fit) and needs no neighbour on the
    far side, so a bump cut off by the border is still placed right. Units below 5% of
    the peak are left out. Where the fit is not a peak (too few units, no curvature), the read-out falls
    back to the activity-weighted centroid of the window. ``strength`` is the peak activity.
    """
    batch, height, width = where.shape
    flat = where.reshape(batch, -1)
    strength, index = flat.max(1)
    peak_row, peak_col = index // width, index % width
    offsets = torch.arange(-window, window + 1)
    rows = (peak_row[:, None] + offsets).clamp(0, height - 1)  # a clamped index repeats: weight it out below
    cols = (peak_col[:, None] + offsets).clamp(0, width - 1)
    inside = ((peak_row[:, None] + offsets) == rows)[:, :, None] & ((peak_col[:, None] + offsets) == cols)[:, None, :]
    patch = where[torch.arange(batch)[:, None, None], rows[:, :, None], cols[:, None, :]].double()
    y = (rows.double() + 0.5)[:, :, None].expand_as(patch)
    x = (cols.double() + 0.5)[:, None, :].expand_as(patch)
    weight = torch.where(inside & (patch > 0.05 * strength.double()[:, None, None].clamp_min(1e-12)), patch, 0.0)
    # ln p = c + bx*x + by*y + a*(x^2 + y^2); a peak has a < 0 and its centre is at (-bx, -by) / (2a).
    design = torch.stack([torch.ones_like(x), x, y, x**2 + y**2], -1).reshape(batch, -1, 4)
    target = torch.log(patch.clamp_min(1e-12)).reshape(batch, -1)
    w = weight.reshape(batch, -1)
    normal = design.transpose(1, 2) @ (w[:, :, None] * design) + 1e-9 * torch.eye(4, dtype=torch.float64)
    coef = torch.linalg.solve(normal, (design.transpose(1, 2) @ (w * target)[:, :, None]))[:, :, 0]
    curvature = coef[:, 3]
    fitted_col, fitted_row = -coef[:, 1] / (2 * curvature), -coef[:, 2] / (2 * curvature)
    total = w.sum(1).clamp_min(1e-12)
    centroid_col, centroid_row = (w * x.reshape(batch, -1)).sum(1) / total, (w * y.reshape(batch, -1)).sum(1) / total
    usable = ((w > 0).sum(1) >= 4) & (curvature < -1e-6)
    near = ((fitted_col - centroid_col).abs() <= window) & ((fitted_row - centroid_row).abs() <= window)
    use_fit = usable & near
    col = torch.where(use_fit, fitted_col, centroid_col).clamp(0, width)
    row = torch.where(use_fit, fitted_row, centroid_row).clamp(0, height)
    return col.to(where.dtype), row.to(where.dtype), strength


def heading_code(phi: torch.Tensor, centres: torch.Tensor, sigma_deg: float) -> torch.Tensor:
    """Heading cells' activities ``(B, K)``: unit-peak Gaussians of phi around their centres."""
    return gaussian(phi[:, None] - centres.to(phi.device), math.radians(sigma_deg))


def perceptual_state(where: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:
    """Eq. 2, f_ijk = p_ij * Phi_k, flattened to ``(B, K * H * W)``."""
    return (heading[:, :, None, None] * where[:, None, :, :]).flatten(1)


class PerceptEncoder:
    """Turns poses (the simulator's shortcut) or where codes (the eye) into the perceptual state f."""

    def __init__(self, world: WorldConfig, percept: PerceptConfig) -> None:
        """Keep the field size from ``world`` and the code widths from ``percept``."""
        self.world, self.percept = world, percept
        self.centres = percept.heading_centres()
        self.view_to_distances = _view_to_distances(world, percept, self.centres)  # (source, scale, shift)

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(heading cells, rows, columns)`` of f before flattening."""
        return self.percept.heading_cells, self.world.field_height, self.world.field_width

    @property
    def size(self) -> int:
        """Length of the flattened f."""
        cells, rows, cols = self.shape
        return cells * rows * cols

    def where_from_pose(
        self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor, offset: torch.Tensor | None = None
    ) -> torch.Tensor:
        """The where code p a perfect eye would report at these poses, ``(B, H, W)``.

        ``offset`` ``(B, 2)`` moves each robot's Gaussian by (fwd, lat) px: an eye with a systematic error.
        """
        return self.codes_from_view(*target_in_view(x, y, phi), phi, offset)[0]

    def codes_from_view(
        self,
        fwd: torch.Tensor,
        lat: torch.Tensor,
        phi: torch.Tensor,
        offset: torch.Tensor | None = None,
        where_dtype: torch.dtype | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The where code p ``(B, H, W)`` of a target seen at (fwd, lat) and the heading code Phi ``(B, K)``.

        The Gaussians of :func:`where_code` and :func:`heading_code`, computed together: one scaled
        gather maps each robot's (fwd, lat, phi) to its distances from every row, column and heading
        centre in units of sigma, and one exponential gives all three profiles. A handful of tensor operations
        instead of some thirty is what makes perception cheap for many robots at once on a CPU.
        ``offset`` ``(B, 2)`` moves each Gaussian by (fwd, lat) px. Phi is a view into a larger tensor.
        ``where_dtype`` (e.g. ``torch.bfloat16``) rounds p to it once, for products that would round it anyway.
        """
        profiles = self.profiles_from_view(fwd, lat, phi, offset)
        rows, cols = self.world.field_height, self.world.field_width
        where = profiles[:, :rows, None] * profiles[:, None, rows : rows + cols]
        if where_dtype is not None:
            where = where.to(where_dtype)
        return where, profiles[:, rows + cols :]

    def profiles_from_view(
        self, fwd: torch.Tensor, lat: torch.Tensor, phi: torch.Tensor, offset: torch.Tensor | None = None
    ) -> torch.Tensor:
        """The three Gaussian profiles whose product is f, side by side: ``(B, H + W + K)``.

        Over the where area's rows, its columns and the heading cells; p = rows (x) cols and f = Phi (x) p.
        ``offset`` ``(B, 2)`` moves the target by (fwd, lat) px.
        """
        view = torch.stack([fwd, lat, phi], 1)
        if offset is not None:
            view[:, :2] += offset
        source, scale, shift = (t.to(view.device) for t in self.view_to_distances)
        # Elementwise, not a matrix product: one this small costs 6x more through oneDNN (matmul_precision=bf16).
        distances = torch.addcmul(shift.to(view.dtype), view.index_select(1, source), scale.to(view.dtype))
        return _standard_gaussian_(distances)

    def heading(self, phi: torch.Tensor) -> torch.Tensor:
        """The heading code Phi of these headings, ``(B, K)``."""
        return heading_code(phi, self.centres, self.percept.heading_sigma_deg)

    def from_where(self, where: torch.Tensor, phi: torch.Tensor) -> torch.Tensor:
        """f from a where code (e.g. the eye's) and the odometry heading."""
        return perceptual_state(where, self.heading(phi))

    def from_pose(self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor) -> torch.Tensor:
        """f at these poses with the paper's shortcut (a Gaussian placed directly on the where area)."""
        return perceptual_state(*self.codes_from_view(*target_in_view(x, y, phi), phi))


def _view_to_distances(
    world: WorldConfig, percept: PerceptConfig, centres: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """The map ``(source, scale, shift)``, each ``(H + W + K,)``, from views to distances in units of sigma.

    view[:, source] * scale + shift, with view = (fwd, lat, phi), is the distance of each row, column and
    heading centre from the perceived target and heading. As in :func:`where_code`: the target's row is
    H - fwd, its column lat + W / 2, pixel centres at +0.5.
    """
    rows, cols, sigma = world.field_height, world.field_width, percept.where_sigma
    heading_sigma = math.radians(percept.heading_sigma_deg)
    cells = centres.numel()
    source = torch.tensor([0] * rows + [1] * cols + [2] * cells)
    scale = torch.tensor([1 / sigma] * rows + [-1 / sigma] * cols + [1 / heading_sigma] * cells)
    shift = torch.cat([(torch.arange(rows) + 0.5 - rows) / sigma, (torch.arange(cols) + 0.5 - cols / 2) / sigma,
                       -centres / heading_sigma])  # fmt: skip
    return source, scale, shift


@njit(cache=True, nogil=True, boundscheck=False, inline="always")
def percept_one(x: float, y: float, c: float, s: float, phi: float, offset: np.ndarray, distances: tuple,
                lengths: np.ndarray, windows: np.ndarray, profile: np.ndarray, anchor: np.ndarray) -> None:  # fmt: skip
    """One robot's view and its profiles on its windows, each window placed by its profile's peak.

    As :meth:`dockbot.perception.PerceptEncoder.profiles_from_view` at the pose (``target_in_view`` from
    the heading's cosine ``c`` and sine ``s``, with the trial's ``offset``), but distances and exp only on
    each axis's window of ``w`` cells, whose first cell goes into ``anchor``; ``profile`` must be zero
    outside the windows. ``distances`` is :attr:`dockbot.perception.PerceptEncoder.view_to_distances` as
    numpy arrays, with evenly spaced centres along each axis (:class:`WindowedPercept` checks it), then each
    axis's spacing of the centres (in sigma) and exp(-spacing^2): the peak lies at the fractional cell
    mu = -d_0 / spacing, and the window starts at ceil(mu - w / 2), so
    that every cell left out is at least w / 2 cells from the peak (see
    :func:`dockbot.networks.windowed.window_width`).
    """
    source, scale, shift, spacing, decay = distances
    half, tail_exponent, tail_cutoff = np.float32(-0.5), np.float32(_TAIL_EXPONENT), np.float32(TAIL_CUTOFF)
    view = (x * c + y * s + offset[0], y * c - x * s + offset[1], phi)
    start = 0
    for axis in range(3):
        length, window, step = lengths[axis], windows[axis], spacing[axis]
        v = view[source[start]]
        first = 0
        if length > window:
            peak = -(shift[start] + v * scale[start]) / step
            first = min(max(int(math.ceil(peak - np.float32(0.5) * window)), 0), length - window)
        anchor[axis] = first
        d = shift[start + first] + v * scale[start + first]
        if abs(d) + window * abs(step) < _RECURRENCE_REACH:
            # exp(-(d + step)^2 / 2) = exp(-d^2 / 2) * ratio, ratio = exp(-d step - step^2 / 2), and the next
            # ratio is this one times exp(-step^2): two exps an axis, not one a cell (the percept's largest cost)
            value, ratio = math.exp(d * d * half), math.exp(step * (step * half - d))
            for i in range(start + first, start + first + window):
                profile[i] = value if value > tail_cutoff else np.float32(0.0)
                value, ratio = value * ratio, ratio * decay[axis]
        else:  # far from the peak (a target well outside the field): one exp a cell, its exponent bounded
            for i in range(start + first, start + first + window):
                d = shift[i] + v * scale[i]
                value = math.exp(max(d * d * half, tail_exponent))
                profile[i] = value if value > tail_cutoff else np.float32(0.0)
        start += length


@njit(**ROBOT_LOOP)
def _window_percept(x: np.ndarray, y: np.ndarray, phi: np.ndarray, offset: np.ndarray, distances: tuple,
                    lengths: np.ndarray, windows: np.ndarray, profiles: np.ndarray,
                    anchors: np.ndarray) -> None:  # fmt: skip
    """:func:`percept_one` for every robot, with numba's float32 cosine and sine (as the fused step's)."""
    for b in range(x.shape[0]):
        c, s = np.float32(math.cos(phi[b])), np.float32(math.sin(phi[b]))
        percept_one(x[b], y[b], c, s, phi[b], offset[b], distances, lengths, windows, profiles[b], anchors[b])


def _even_spacing(source: np.ndarray, scale: np.ndarray, shift: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Each axis's spacing of its centres (in sigma), checked to be even.

    ValueError unless each axis reads one view component, at one scale, from evenly spaced centres. An
    axis of one cell has spacing 1 (a window of it needs none).
    """
    spacing = np.ones(len(lengths), dtype=shift.dtype)
    for axis, (start, length) in enumerate(zip(np.cumsum(lengths) - lengths, lengths, strict=True)):
        cells = slice(start, start + length)
        steps = np.diff(shift[cells])
        if len(set(source[cells])) != 1 or np.ptp(scale[cells]) != 0 or not np.allclose(steps, steps[:1], rtol=1e-5):
            raise ValueError(f"windowed percept: axis {axis}'s centres are not evenly spaced at one scale")
        spacing[axis] = steps[0] if length > 1 else 1.0
    return spacing


class WindowedPercept:
    """The robots' percept for windowed weights, straight from their poses: ``(profiles, anchors)``.

    ``profiles`` ``(B, H + W + K)`` holds the three Gaussian profiles of
    :meth:`dockbot.perception.PerceptEncoder.profiles_from_view` on each robot's windows (zero elsewhere:
    nothing reads them), ``anchors`` ``(B, 3)`` each window's first row, column and heading cell.
    """

    def __init__(self, encoder: PerceptEncoder, shape: WindowShape) -> None:
        """For ``encoder``'s codes and windows of ``shape``."""
        # numpy arrays once, not a conversion a call: with one robot, such overheads are most of a step
        source, scale, shift = (t.numpy() for t in encoder.view_to_distances)
        self.lengths = np.array([shape.rows, shape.cols, shape.cells])
        spacing = _even_spacing(source, scale, shift, self.lengths)
        self.distances = (source, scale, shift, spacing, np.exp(-np.square(spacing)))
        self.windows = np.array([shape.row_window, shape.col_window, shape.cell_window])

    def __call__(self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor,
                 offset: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
        """The percept at poses ``(B,)`` with the trials' offsets ``(B, 2)`` of the perceived target (px)."""
        count = x.shape[0]
        profiles, anchors = torch.zeros(count, int(self.lengths.sum())), torch.empty(count, 3, dtype=torch.int64)
        _window_percept(x.numpy(), y.numpy(), phi.numpy(), offset.numpy(), self.distances, self.lengths, self.windows,
                        profiles.numpy(), anchors.numpy())  # fmt: skip
        return profiles, anchors
