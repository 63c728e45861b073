"""The actor-critic's products on the active window of f alone: read, next value and learning (numba).

f = Phi (x) p, and p = rows (x) cols, so f is the product of three unit-peak Gaussian profiles: over the
heading cells, the where area's rows and its columns. Along each axis only the cells near the profile's
peak carry anything; outside a window of :func:`window_width` cells placed by the peak, every profile
value is below ``tolerance``, so every entry of f left out is below ``tolerance`` of f's unit peak. With
sigma one cell, the default preset's tolerance of 0.01 keeps 7 cells an axis (343 of its 8064 entries of
f, about 4%); 0.012 would keep 6 (216).

The weights are kept cell-major, ``(N, 8)``: the five units' weights of one entry of f side by side (three
zero pads), so the read or the change of one entry is one 8-wide vector operation. The kernels run one
robot after another on one thread (numba, compiled on first use and cached on disk); the sums are the
same as the dense products', over the window, in another order.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import torch
from numba import njit
from numba.core.dispatcher import Dispatcher

LANES = 8  # units padded to one AVX register of float32


def window_width(sigma_cells: float, tolerance: float) -> int:
    """The fewest cells a window needs so that every cell left out is below ``tolerance`` of the peak.

    A window of w cells placed by the peak's position (first cell ceil(mu - w / 2), mu the peak in cells)
    leaves out only cells at least w / 2 cells from it, and for some peak position one at just that, so
    w must satisfy exp(-(w / 2)^2 / (2 sigma^2)) <= tolerance: an even width where that is the least.
    """
    return max(1, math.ceil(2.0 * sigma_cells * math.sqrt(2.0 * math.log(1.0 / tolerance))))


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
        widths = [min(window_width(s, tolerance), n) for s, n in zip(sigmas, (rows, cols, cells), strict=True)]
        return cls(rows, cols, cells, *widths)

    @property
    def size(self) -> int:
        """Entries of f inside a window."""
        return self.row_window * self.col_window * self.cell_window


# The flags of every kernel that loops over robots. The per-robot helpers are inlined into it
# (inline="always"), so these flags are theirs too (an inlined function's own flags do not apply):
# ``contract`` lets LLVM fuse a product and a sum into one FMA (the learning ~20% faster, each result
# rounded once); ``_nrt=False`` drops numba's reference counting, which otherwise costs two atomic calls
# for each array view a loop takes, a robot after another (~10% of a fused step): none of these kernels
# allocates an array. Caller-provided scratch arrays stand in for allocations.
ROBOT_LOOP: dict[str, Any] = {
    "cache": True, "nogil": True, "boundscheck": False, "fastmath": {"contract"}, "_nrt": False
}  # fmt: skip

READ, LEARN = 0, 1  # what walk_one does on a robot's window
FIXED_WINDOWS = (7, 7, 7)  # the default preset's windows (sigma one cell, tolerance 0.01)


@njit(cache=True, nogil=True, boundscheck=False, inline="always")
def _row_sums(w: np.ndarray, columns: np.ndarray, width: int) -> tuple:
    """The eight lanes' sums of ``columns[j] * w[8 j + u]`` over one window row of ``width`` cells.

    Eight scalar accumulators, so that LLVM's SLP vectoriser keeps them in one AVX register (see
    :func:`vectorised`); with ``width`` a constant the loop unrolls.
    """
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = np.float32(0.0)
    for dj in range(width):
        x, at = columns[dj], dj * LANES
        s0, s1, s2, s3 = s0 + x * w[at], s1 + x * w[at + 1], s2 + x * w[at + 2], s3 + x * w[at + 3]
        s4, s5, s6, s7 = s4 + x * w[at + 4], s5 + x * w[at + 5], s6 + x * w[at + 6], s7 + x * w[at + 7]
    return s0, s1, s2, s3, s4, s5, s6, s7


@njit(cache=True, nogil=True, boundscheck=False, inline="always")
def _walk_window(weights: np.ndarray, p: np.ndarray, anchor: np.ndarray, g: np.ndarray, rows: int, cols: int,
                 row_window: int, col_window: int, cell_window: int, mode: int, out: np.ndarray) -> None:  # fmt: skip
    """:func:`walk_one` on windows of the given widths.

    READ sums each window row's cells, then adds the row scaled by its heading and row profile values.
    """
    heading0 = rows + cols
    r0, c0, k0 = anchor[0], anchor[1], anchor[2]
    g0, g1, g2, g3, g4, g5, g6, g7 = g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7]
    columns = p[rows + c0 : rows + c0 + col_window]  # slices, so that the inner loops index from 0 up
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = np.float32(0.0)
    for dk in range(cell_window):
        heading = p[heading0 + k0 + dk]
        if heading == 0.0:  # a heading cell beyond the tail cut-off: its entries of f are exact zeros
            continue
        for di in range(row_window):
            scale = heading * p[r0 + di]
            base = ((k0 + dk) * rows + r0 + di) * cols + c0
            w = weights[base * LANES : (base + col_window) * LANES]  # flat: a cell's lanes 8 apart, known
            if mode == LEARN:  # a cell's eight lanes side by side: one AVX operation
                for dj in range(col_window):
                    x, at = scale * columns[dj], dj * LANES
                    w[at] += x * g0
                    w[at + 1] += x * g1
                    w[at + 2] += x * g2
                    w[at + 3] += x * g3
                    w[at + 4] += x * g4
                    w[at + 5] += x * g5
                    w[at + 6] += x * g6
                    w[at + 7] += x * g7
            else:
                s0, s1, s2, s3, s4, s5, s6, s7 = _row_sums(w, columns, col_window)
                a0, a1, a2, a3 = a0 + scale * s0, a1 + scale * s1, a2 + scale * s2, a3 + scale * s3
                a4, a5, a6, a7 = a4 + scale * s4, a5 + scale * s5, a6 + scale * s6, a7 + scale * s7
    if mode != LEARN:
        out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7] = a0, a1, a2, a3, a4, a5, a6, a7


@njit(cache=True, nogil=True, boundscheck=False, inline="always")
def walk_one(weights: np.ndarray, p: np.ndarray, anchor: np.ndarray, g: np.ndarray, shape: tuple, mode: int,
             out: np.ndarray) -> None:  # fmt: skip
    """Walk one robot's window of f: its eight lanes' weighted sums into ``out`` (READ) or their changes (LEARN).

    ``p`` is the robot's profiles, ``anchor`` its window's corner, ``shape`` ``(rows, cols, row_window,
    col_window, cell_window)``; LEARN adds g_u * f to lane u's weights. Windows of :data:`FIXED_WINDOWS`
    run a copy of :func:`_walk_window` compiled with those widths as constants (its loops unrolled, about
    1.5x as fast); the sums are the same, in the same order, either way. Inlined where it is called, so
    that a call with a constant ``mode`` compiles that mode's loop alone.
    """
    rows, cols, row_window, col_window, cell_window = shape
    if (row_window, col_window, cell_window) == FIXED_WINDOWS:
        _walk_window(weights, p, anchor, g, rows, cols, FIXED_WINDOWS[0], FIXED_WINDOWS[1], FIXED_WINDOWS[2], mode,
                     out)  # fmt: skip
    else:
        _walk_window(weights, p, anchor, g, rows, cols, row_window, col_window, cell_window, mode, out)


@njit(**ROBOT_LOOP)
def _walk(weights: np.ndarray, profiles: np.ndarray, anchors: np.ndarray, gates: np.ndarray, shape: tuple,
          mode: int, out: np.ndarray) -> None:  # fmt: skip
    """:func:`walk_one` for every robot: READ into ``out`` ``(B, 8)``, LEARN with ``gates`` ``(B, 8)``."""
    if mode == LEARN:  # each loop with its mode a constant (see walk_one)
        for b in range(profiles.shape[0]):
            walk_one(weights, profiles[b], anchors[b], gates[b], shape, LEARN, out[0])
    else:
        for b in range(profiles.shape[0]):
            walk_one(weights, profiles[b], anchors[b], gates[0], shape, READ, out[b])


@njit(cache=True, nogil=True, boundscheck=False, inline="always")
def choose_one(drive: np.ndarray, beta: float, uniform: float, probabilities: np.ndarray) -> int:
    """Eq. 3: the softmax of beta * a over a robot's four drives, and the unit its uniform number picks.

    Unit i fires where P(m_0) + ... + P(m_(i-1)) <= u < P(m_0) + ... + P(m_i), as
    :meth:`dockbot.networks.actor_critic.ActorCritic.choose` draws it.
    """
    beta = np.float32(beta)
    top = max(drive[0], drive[1], drive[2], drive[3])
    total = np.float32(0.0)
    for i in range(4):
        probabilities[i] = math.exp(beta * (drive[i] - top))
        total += probabilities[i]
    chosen, boundary = 0, np.float32(0.0)
    for i in range(4):
        probabilities[i] /= total
        if i < 3:
            boundary += probabilities[i]
            chosen += boundary <= uniform
    return chosen


@njit(**ROBOT_LOOP)
def _choose(drive: np.ndarray, beta: float, uniform: np.ndarray, probabilities: np.ndarray, action: np.ndarray) -> None:
    """:func:`choose_one` for every robot."""
    for b in range(drive.shape[0]):
        action[b] = choose_one(drive[b], beta, uniform[b], probabilities[b])


@njit(cache=True, nogil=True, boundscheck=False, inline="always")
def gates_one(value: float, reward: float, next_value: float, terminal: bool, action: int, probabilities: np.ndarray,
              rule: tuple, gates: np.ndarray) -> float:  # fmt: skip
    """Steps 8-10's factors: delta = R + gamma * c' - c (c' = 0 after a terminal move), and each lane's gate.

    ``rule`` is ``(gamma, critic_rate, motor_rate, advantage)``. The gate of lane 0 is critic_rate * delta,
    of motor lane 1 + i motor_rate * delta * m_i, less P(m_i) under the advantage rule
    (:func:`dockbot.networks.actor_critic.postsynaptic_factors`); pads stay 0. Returns delta.
    """
    gamma, critic_rate, motor_rate, advantage = rule
    gamma, critic_rate, motor_rate = np.float32(gamma), np.float32(critic_rate), np.float32(motor_rate)
    d = reward + (np.float32(0.0) if terminal else gamma * next_value) - value
    gates[0] = d * critic_rate
    for i in range(4):
        factor = np.float32(1.0) if action == i else np.float32(0.0)
        if advantage:
            factor -= probabilities[i]
        gates[1 + i] = d * factor * motor_rate
    return d


@njit(**ROBOT_LOOP)
def _gates(value: np.ndarray, reward: np.ndarray, next_value: np.ndarray, terminal: np.ndarray, action: np.ndarray,
           probabilities: np.ndarray, rule: tuple, delta: np.ndarray, gates: np.ndarray) -> None:  # fmt: skip
    """:func:`gates_one` for every robot."""
    for b in range(value.shape[0]):
        delta[b] = gates_one(value[b], reward[b], next_value[b], terminal[b], action[b], probabilities[b], rule,
                             gates[b])  # fmt: skip


def vectorised(kernel: Dispatcher) -> Callable[..., Any]:
    """``kernel`` compiled at its first call, for that call's types, with LLVM's SLP vectoriser on.

    numba leaves the SLP vectoriser off by default; it is what turns a cell's eight lanes into one AVX
    operation. It is switched on while this kernel compiles (or loads from numba's disk cache) alone, and
    the kernel's types are then fixed: a call with another layout or type is a TypeError, never a slow
    second compile.
    """
    ready = False  # a flag, not ``kernel.signatures``: that hashes every nested type, ~70 us a call

    def call(*args: Any) -> Any:
        nonlocal ready
        if not ready:
            if not kernel.signatures:
                previous = numba.config.SLP_VECTORIZE, numba.config.LOOP_VECTORIZE
                numba.config.SLP_VECTORIZE, numba.config.LOOP_VECTORIZE = True, False
                try:
                    kernel.compile(tuple(numba.typeof(arg) for arg in args))
                finally:
                    numba.config.SLP_VECTORIZE, numba.config.LOOP_VECTORIZE = previous
                kernel.disable_compile()
            ready = True
        return kernel(*args)

    return call


_walk_vectorised = vectorised(_walk)
_NO_GATES = torch.zeros(1, LANES)  # what a read passes for the gates it does not use


class WindowedWeights:
    """A cell-major copy ``(N, 8)`` of an actor-critic's weights ``(5, N)``, read and changed on windows.

    The percept it reads is :class:`dockbot.perception.WindowedPercept`'s ``(profiles, anchors)``. f is heading-major,
    ``f[k * H * W + row * W + col]``, as everywhere.
    """

    def __init__(self, weight: torch.Tensor, shape: WindowShape) -> None:
        """A copy of ``weight`` ``(5, N)`` for windows of ``shape``."""
        units, size = weight.shape
        if units != 5 or size != shape.rows * shape.cols * shape.cells:
            raise ValueError(f"windowed weights need 5 units over {shape.rows * shape.cols * shape.cells} entries "
                             f"of f, got {tuple(weight.shape)}")  # fmt: skip
        self.shape = shape
        self.walk_shape = (shape.rows, shape.cols, shape.row_window, shape.col_window, shape.cell_window)
        self.cells = torch.zeros(size, LANES)
        self.flat = self.cells.view(-1).numpy()  # the kernels' view of the same memory
        self.load(weight)

    def load(self, weight: torch.Tensor) -> None:
        """Take the values of ``weight`` ``(5, N)``."""
        self.cells[:, :5] = weight.T

    def store(self, weight: torch.Tensor) -> torch.Tensor:
        """Write the current values into ``weight`` ``(5, N)`` and return it."""
        weight.copy_(self.cells[:, :5].T)
        return weight

    def choose(self, drive: torch.Tensor, inverse_temperature: float,
               generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
        """Step 3: ``(action, probabilities)`` drawn from Eq. 3.

        The same uniform numbers as :meth:`dockbot.networks.actor_critic.ActorCritic.choose` draws, in one
        kernel instead of a dozen tensor operations.
        """
        uniform = torch.rand(drive.shape[0], 1, generator=generator)
        probabilities, action = torch.empty(drive.shape[0], 4), torch.empty(drive.shape[0], dtype=torch.int64)
        _choose(drive.numpy(), inverse_temperature, uniform[:, 0].numpy(), probabilities.numpy(), action.numpy())
        return action, probabilities

    @torch.no_grad()
    def learn_td(self, percept: tuple[torch.Tensor, torch.Tensor], value: torch.Tensor, reward: torch.Tensor,
                 next_value: torch.Tensor, terminal: torch.Tensor, action: torch.Tensor, probabilities: torch.Tensor,
                 gamma: float, rates: tuple[float, float], actor_rule: str) -> torch.Tensor:  # fmt: skip
        """Steps 8-10 on each robot's window of ``percept``: the TD error, the gates and the learning; the TD error."""
        delta, gates = torch.empty_like(value), torch.zeros(value.shape[0], LANES)
        rule = (gamma, *rates, actor_rule == "advantage")
        _gates(value.numpy(), reward.numpy(), next_value.numpy(), terminal.numpy(), action.numpy(),
               probabilities.numpy(), rule, delta.numpy(), gates.numpy())  # fmt: skip
        self._walk(*percept, gates, LEARN, _NO_GATES)
        return delta

    def read(self, profiles: torch.Tensor, anchors: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The critic value ``(B,)`` and the motor drives ``(B, 4)`` on each robot's window."""
        out = self._read(profiles, anchors)
        return out[:, 0], out[:, 1:5]

    def value(self, profiles: torch.Tensor, anchors: torch.Tensor) -> torch.Tensor:
        """The critic value alone ``(B,)`` (one AVX operation a cell reads all lanes: no cheaper than :meth:`read`)."""
        return self._read(profiles, anchors)[:, 0]

    def _read(self, profiles: torch.Tensor, anchors: torch.Tensor) -> torch.Tensor:
        out = torch.empty(profiles.shape[0], LANES)
        self._walk(profiles, anchors, _NO_GATES, READ, out)
        return out

    def _walk(self, profiles: torch.Tensor, anchors: torch.Tensor, gates: torch.Tensor, mode: int,
              out: torch.Tensor) -> None:  # fmt: skip
        _walk_vectorised(self.flat, profiles.numpy(), anchors.numpy(), gates.numpy(), self.walk_shape, mode,
                         out.numpy())  # fmt: skip

    @torch.no_grad()
    def learn(self, profiles: torch.Tensor, anchors: torch.Tensor, gates: torch.Tensor) -> None:
        """Add gate_bu * f_b over each robot's window to unit u's weights (``gates`` ``(B, 5)``, rates in them)."""
        lanes = torch.zeros(gates.shape[0], LANES)  # the pads' gates are 0: their weights stay 0
        lanes[:, :5] = gates
        self._walk(profiles, anchors, lanes, LEARN, _NO_GATES)
