"""The actor-critic's products on the active window of f alone: read, next value and learning (numba).

f = Phi (x) p, and p = rows (x) cols, so f is the product of three unit-peak Gaussian profiles: over the
heading cells, the where area's rows and its columns. Along each axis only the cells within a half width
of the profile's peak carry anything; outside that window every profile value is below ``tolerance``, so
every entry of f left out is below ``tolerance`` of f's unit peak. With sigma one cell, a tolerance of
0.01 keeps 7 cells an axis: 343 of the default preset's 8064 entries of f, about 4%.

The weights are kept cell-major, ``(N, 8)``: the five units' weights of one entry of f side by side (three
zero pads), so the read or the change of one entry is one 8-wide vector operation. The kernels run one
robot after another on one thread (numba, compiled on first use and cached on disk); the sums are the
same as the dense products', over the window, in another order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from numba import njit

LANES = 8  # units padded to one AVX register of float32


def half_width(sigma_cells: float, tolerance: float) -> int:
    """Cells kept on each side of the peak's cell so that every cell left out is below ``tolerance``.

    The peak lies within half a cell of its cell's centre, so a cell h + 1 cells away is at least h + 0.5
    sigma-scaled cells from it: exp(-(h + 0.5)^2 / (2 sigma^2)) <= tolerance.
    """
    return max(0, math.ceil(sigma_cells * math.sqrt(2.0 * math.log(1.0 / tolerance)) - 0.5))


@dataclass(frozen=True)
class WindowShape:
    """Where each axis's profile lies in the percept's profiles ``(B, H + W + K)`` and its window width."""

    rows: int
    cols: int
    cells: int
    row_window: int
    col_window: int
    cell_window: int

    @classmethod
    def of(cls, rows: int, cols: int, cells: int, sigmas: tuple[float, float, float], tolerance: float) -> WindowShape:
        """The windows for ``tolerance`` with each axis's sigma in cells ``(rows, cols, heading cells)``."""
        widths = [min(2 * half_width(s, tolerance) + 1, n) for s, n in zip(sigmas, (rows, cols, cells), strict=True)]
        return cls(rows, cols, cells, *widths)

    @property
    def size(self) -> int:
        """Entries of f inside a window."""
        return self.row_window * self.col_window * self.cell_window


@njit(cache=True, nogil=True, boundscheck=False)
def _anchor(profile: np.ndarray, start: int, length: int, window: int) -> int:
    """The first cell of a ``window``-cell window centred on the peak of ``profile[start:start+length]``."""
    best, value = 0, profile[start]
    for i in range(1, length):
        if profile[start + i] > value:
            best, value = i, profile[start + i]
    return min(max(best - window // 2, 0), length - window)


@njit(cache=True, nogil=True, boundscheck=False)
def _anchors(profiles: np.ndarray, rows: int, cols: int, cells: int, row_window: int, col_window: int,
             cell_window: int, out: np.ndarray) -> None:  # fmt: skip
    for b in range(profiles.shape[0]):
        out[b, 0] = _anchor(profiles[b], 0, rows, row_window)
        out[b, 1] = _anchor(profiles[b], rows, cols, col_window)
        out[b, 2] = _anchor(profiles[b], rows + cols, cells, cell_window)


VALUE, READ, LEARN = 0, 1, 2  # what _walk does on each robot's window


@njit(cache=True, nogil=True, boundscheck=False, fastmath=True)
def _walk(weights: np.ndarray, profiles: np.ndarray, anchors: np.ndarray, gates: np.ndarray, rows: int, cols: int,
          row_window: int, col_window: int, cell_window: int, mode: int, out: np.ndarray) -> None:  # fmt: skip
    """Walk each robot's window of f: its weighted sums into ``out`` (VALUE, READ) or its changes (LEARN).

    VALUE sums the critic's weights, READ all five units', LEARN adds gate_bu * f_b to unit u's weights.
    One loop nest for all three: the compiler takes the mode's branch out of the inner loop, and the
    window is never stored.
    """
    heading0 = rows + cols
    for b in range(profiles.shape[0]):
        p = profiles[b]
        r0, c0, k0 = anchors[b, 0], anchors[b, 1], anchors[b, 2]
        g0 = g1 = g2 = g3 = g4 = np.float32(0.0)
        if mode == LEARN:
            g0, g1, g2, g3, g4 = gates[b, 0], gates[b, 1], gates[b, 2], gates[b, 3], gates[b, 4]
        a0 = a1 = a2 = a3 = a4 = np.float32(0.0)
        for dk in range(cell_window):
            heading = p[heading0 + k0 + dk]
            if heading == 0.0:  # a heading cell beyond the tail cut-off: its entries of f are exact zeros
                continue
            for di in range(row_window):
                scale = heading * p[r0 + di]
                base = ((k0 + dk) * rows + r0 + di) * cols + c0
                for dj in range(col_window):
                    x, cell = scale * p[rows + c0 + dj], base + dj
                    if mode == LEARN:
                        weights[cell, 0] += x * g0
                        weights[cell, 1] += x * g1
                        weights[cell, 2] += x * g2
                        weights[cell, 3] += x * g3
                        weights[cell, 4] += x * g4
                    elif mode == READ:
                        a0 += x * weights[cell, 0]
                        a1 += x * weights[cell, 1]
                        a2 += x * weights[cell, 2]
                        a3 += x * weights[cell, 3]
                        a4 += x * weights[cell, 4]
                    else:
                        a0 += x * weights[cell, 0]
        if mode != LEARN:
            out[b, 0], out[b, 1], out[b, 2], out[b, 3], out[b, 4] = a0, a1, a2, a3, a4


_NO_GATES = torch.zeros(1, 5)  # what a read passes for the gates it does not use


class WindowedWeights:
    """A cell-major copy ``(N, 8)`` of an actor-critic's weights ``(5, N)``, read and changed on windows.

    The percept it reads is ``(profiles (B, H + W + K), anchors (B, 3))``: the three Gaussian profiles of
    :meth:`dockbot.perception.PerceptEncoder.profiles_from_view` and each robot's window corners
    (:meth:`anchors`). f is heading-major, ``f[k * H * W + row * W + col]``, as everywhere.
    """

    def __init__(self, weight: torch.Tensor, shape: WindowShape) -> None:
        """A copy of ``weight`` ``(5, N)`` for windows of ``shape``."""
        units, size = weight.shape
        if units != 5 or size != shape.rows * shape.cols * shape.cells:
            raise ValueError(f"windowed weights need 5 units over {shape.rows * shape.cols * shape.cells} entries "
                             f"of f, got {tuple(weight.shape)}")  # fmt: skip
        self.shape = shape
        self.cells = torch.zeros(size, LANES)
        self.load(weight)

    def load(self, weight: torch.Tensor) -> None:
        """Take the values of ``weight`` ``(5, N)``."""
        self.cells[:, :5] = weight.T

    def store(self, weight: torch.Tensor) -> torch.Tensor:
        """Write the current values into ``weight`` ``(5, N)`` and return it."""
        weight.copy_(self.cells[:, :5].T)
        return weight

    def anchors(self, profiles: torch.Tensor) -> torch.Tensor:
        """Each robot's window corner ``(B, 3)``: its first row, column and heading cell."""
        s = self.shape
        out = torch.empty(profiles.shape[0], 3, dtype=torch.int64)
        _anchors(profiles.numpy(), s.rows, s.cols, s.cells, s.row_window, s.col_window, s.cell_window, out.numpy())
        return out

    def read(self, profiles: torch.Tensor, anchors: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The critic value ``(B,)`` and the motor drives ``(B, 4)`` on each robot's window."""
        out = self._read(profiles, anchors, 5)
        return out[:, 0], out[:, 1:]

    def value(self, profiles: torch.Tensor, anchors: torch.Tensor) -> torch.Tensor:
        """The critic value alone ``(B,)``: a fifth of :meth:`read`'s sums."""
        return self._read(profiles, anchors, 1)[:, 0]

    def _read(self, profiles: torch.Tensor, anchors: torch.Tensor, units: int) -> torch.Tensor:
        out = torch.empty(profiles.shape[0], 5)
        self._walk(profiles, anchors, _NO_GATES, READ if units == 5 else VALUE, out)
        return out

    def _walk(self, profiles: torch.Tensor, anchors: torch.Tensor, gates: torch.Tensor, mode: int,
              out: torch.Tensor) -> None:  # fmt: skip
        s = self.shape
        _walk(self.cells.numpy(), profiles.numpy(), anchors.numpy(), gates.numpy(), s.rows, s.cols, s.row_window,
              s.col_window, s.cell_window, mode, out.numpy())  # fmt: skip

    @torch.no_grad()
    def learn(self, profiles: torch.Tensor, anchors: torch.Tensor, gates: torch.Tensor) -> None:
        """Add gate_bu * f_b over each robot's window to unit u's weights (``gates`` ``(B, 5)``, rates in them)."""
        self._walk(profiles, anchors, gates.contiguous(), LEARN, torch.empty(1, 5))
