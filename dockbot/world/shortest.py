"""The shortest possible docking path from a start pose, by exact search over the world's own dynamics.

The docking world is deterministic, so for every start there is a least number of motor steps that
reaches ``DOCKED`` with every pose on the way ``RUNNING`` (no ``HIT``, no ``LOST``, at most
``max_steps`` steps). Dividing a policy's mean docking path by the mean of these lengths over the same
starts says how far from optimal the policy drives.

Method: a breadth-first search, layer by layer, batched over starts, that steps poses with the
world's own float32 torch :func:`~dockbot.world.docking.move` and judges them with its
:func:`~dockbot.world.docking.classify`, so every pose the search accepts is a pose the world
accepts. Poses are deduplicated by (heading index, position rounded to :data:`POSITION_TOLERANCE`
pixels): headings are exact multiples of the turn rate and positions are sums of moves, so two
paths to "the same" pose differ only by float rounding (about 1e-6 px). A state is pruned when
``depth + lower_bound > bound``; the lower bound is admissible, so the first layer that docks is the
optimum as long as the bound is at least the optimum. The lower bound is a table (:class:`HeuristicTable`,
built once a world config, ~10-20 s) of exact shortest distances in a coarsened world whose states
are (heading index, ``cell`` x ``cell`` px square): a square may step to every square its points can
reach and is barred only if all of its points hit or lose the target, so its distances never exceed
the real ones, yet they see the table and the field of view, which the simple geometric bound
(:func:`lower_bound`, used with ``cell=None``) does not. The bound starts at the
start's lower bound and, IDA*-style, rises to the least pruned ``depth + lower_bound`` until a path
is found, which never overshoots the optimum. Every path found is replayed through
:class:`~dockbot.world.docking.DockingWorld` (float32, exactly as an evaluation steps robots) before
it is returned.

"Not found within limits" (a start needing more than ``max_steps`` steps, a layer of one start over
``max_frontier`` states, or no path at all) is ``None`` / ``-1``, never a guessed number.

Command line: ``python -m dockbot.world.shortest --episodes 1000 --seed 12345`` (the seeded set of
:func:`dockbot.world.starts.fixed_starts`) or ``--starts starts.csv`` (columns x, y, phi).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import torch

from dockbot.errors import DockbotError
from dockbot.world.docking import DockingWorld, Outcome, WorldConfig, classify, move
from dockbot.world.starts import fixed_starts, read_starts

# The search does many small tensor ops; with intra-op threads on a busy 2-core machine each op waited
# for a core and the search ran ~25x slower than on one thread. Callers (entry points) set it.
SEARCH_THREADS = 1

# Two poses with the same heading index whose x and y round to the same multiple of this many pixels
# are one search state. Float32 paths to the same lattice point differ by ~1e-6 px, far below it, and
# 1e-4 px is far below anything the world resolves (its thresholds are whole or half pixels), so a
# merge can only change a verdict for a pose within 1e-4 px of a threshold.
POSITION_TOLERANCE = 1e-4

# Slack, in pixels and radians, that keeps the lower bound admissible against float32 rounding: the
# heading of index k drifts by at most ~2e-5 rad over 300 float32 turns, a position by ~1e-4 px.
_BOUND_SLACK_PX = 1e-2
_BOUND_SLACK_RAD = 1e-4

DEFAULT_MAX_FRONTIER = 1_000_000
DEFAULT_CHUNK = 1000
# 0.05 px squares: a coarser table (0.1) builds 4x faster but is looser (a square may gain up to one
# square a move), which costs more in the search than it saves on 1000 starts.
DEFAULT_CELL = 0.05
_NO_BOUND = torch.iinfo(torch.int64).max


@dataclass
class SearchStats:
    """What a batched search did: passes (bound raises) and the largest layer seen, for tuning."""

    passes: int = 0
    expanded: int = 0
    largest_layer: int = 0
    overflowed: int = 0
    replay_failures: int = 0
    table_s: float = 0.0


def _dock_heading_index(cfg: WorldConfig) -> int:
    """The largest heading index |k| whose heading can pass the docking test |phi| < dock_max_abs_phi."""
    step = cfg.turn_rate * cfg.dt
    limit = math.radians(cfg.dock_max_abs_phi_deg) + _BOUND_SLACK_RAD
    if step <= 0:
        raise DockbotError(f"world.turn_rate * world.dt must be positive for the shortest-path search, got {step}")
    return max(0, math.ceil(limit / step) - 1)


def lower_bound(cfg: WorldConfig, x: torch.Tensor, y: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
    """An admissible lower bound on the steps from poses ``(x, y, heading index k)`` to ``DOCKED`` (int64).

    Turns: the heading must come back to a docking heading. Moves: each moves the robot ``speed * dt``
    px, so at least the distance to the docking box over that; and a robot whose headings stay within
    ``|k'| <= M`` gains at most ``speed * dt * sin(M * turn_rate * dt)`` px sideways a move, while
    reaching ``M`` from ``k`` and coming back costs ``(M - |k|) + M`` turns. The bound is the least
    ``turns + moves`` over every ``M >= |k|``. It ignores the table and the field of view, so it never
    exceeds the true count; it is at least 1 (a running pose is not docked).
    """
    step_len = abs(cfg.speed * cfg.dt)
    dphi = cfg.turn_rate * cfg.dt
    k0 = _dock_heading_index(cfg)
    xd, yd, ak = x.double(), y.double(), k.abs()
    if k0 == 0:
        # Docking headings are within float rounding of 0, so fwd ~ x and lat ~ y: the box is
        # x < dock_max_fwd, |y| < dock_max_abs_lat.
        dx = (xd - cfg.dock_max_fwd - _BOUND_SLACK_PX).clamp(min=0)
        dy = (yd.abs() - cfg.dock_max_abs_lat - _BOUND_SLACK_PX).clamp(min=0)
    else:
        # A wider docking heading range: only the (rotated) box's reach in x is used.
        phi_max = k0 * dphi
        if phi_max >= math.pi / 2:
            dx = torch.zeros_like(xd)
        else:
            dx = (xd - abs(cfg.dock_max_fwd) - cfg.dock_max_abs_lat - _BOUND_SLACK_PX).clamp(min=0)
        dy = torch.zeros_like(yd)
    n_dist = torch.ceil(torch.hypot(dx, dy) / step_len - 1e-9)
    # Candidate largest headings M = |k| .. M_cap, where sin(M * dphi) stops growing.
    m_cap = max(int(math.ceil((math.pi / 2) / dphi)), int(ak.max()) if ak.numel() else 0)
    m = torch.arange(m_cap + 1, dtype=torch.float64)
    lateral = step_len * torch.sin(torch.clamp(m * dphi + _BOUND_SLACK_RAD, max=math.pi / 2))
    with torch.no_grad():
        need = dy[:, None] / lateral[None, :]
        n_lat = torch.where(dy[:, None] > 0, torch.ceil(need - 1e-9), torch.zeros_like(need))
        n_lat = torch.where(torch.isfinite(n_lat), n_lat, torch.full_like(n_lat, math.inf))
        turns = (m[None, :] - ak[:, None].double()).clamp(min=0) + (m[None, :] - k0).clamp(min=0)
        total = turns + torch.maximum(n_dist[:, None], n_lat)
        total = torch.where(m[None, :] >= ak[:, None].double(), total, torch.full_like(total, math.inf))
        best = total.min(dim=1).values
    best = torch.where(torch.isfinite(best), best, torch.full_like(best, 1e9))
    return best.clamp(min=1).to(torch.int64)


@dataclass(frozen=True)
class HeuristicTable:
    """Admissible steps-to-dock of a coarsened world, ``distance[k + kmax, ix - ix0, iy - iy0]`` (int16).

    Square ``(ix, iy)`` holds the poses with ``ix * cell <= x < (ix + 1) * cell`` (same for y). Build it
    with :func:`heuristic_table`; :meth:`lookup` gives the bound for poses.
    """

    distance: torch.Tensor
    kmax: int
    ix0: int
    iy0: int
    cell: float

    def lookup(self, x: torch.Tensor, y: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
        """The bound for poses (int64, at least 1); 0 off the table (no running pose is), so still admissible."""
        nk, nx, ny = self.distance.shape
        ki = k + self.kmax
        ix = torch.floor(x.double() / self.cell).long() - self.ix0
        iy = torch.floor(y.double() / self.cell).long() - self.iy0
        inside = (ki >= 0) & (ki < nk) & (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        value = self.distance[ki.clamp(0, nk - 1), ix.clamp(0, nx - 1), iy.clamp(0, ny - 1)].long()
        return torch.where(inside, value, 0).clamp(min=1)


@lru_cache(maxsize=4)
def heuristic_table(cfg: WorldConfig, cell: float = DEFAULT_CELL) -> HeuristicTable:
    """Exact distances to docking in the coarsened world of ``cell`` px squares (see the module doc).

    Sound by construction: a square is a goal if any of its points (widened by float slack) could be
    docked, barred only if every point surely hits or loses the target, and a move from a square may
    land in every square that the move of any of its points, give or take float slack, reaches; so
    every real path maps to a path of the coarse world that is no longer. Distances come from
    Bellman sweeps over the headings until nothing changes (every move costs 1).
    """
    if cell <= 0:
        raise DockbotError(f"heuristic cell must be positive, got {cell}")
    step = abs(cfg.speed * cfg.dt)
    dphi = cfg.turn_rate * cfg.dt
    k0 = _dock_heading_index(cfg)
    margin = 1e-3  # px: float32 position error and heading drift over a trial stay far below it
    reach = math.hypot(cfg.field_height, cfg.half_width) + step + 1.0
    kmax = int(math.ceil(math.pi / dphi)) + 1
    ix0, ix1 = math.floor(-(step + 1.0) / cell), math.ceil(reach / cell)
    iy0, iy1 = math.floor(-reach / cell), math.ceil(reach / cell)
    nk, nx, ny = 2 * kmax + 1, ix1 - ix0 + 1, iy1 - iy0 + 1
    x_lo = (torch.arange(ix0, ix1 + 1, dtype=torch.float64) * cell - margin)[:, None]
    y_lo = (torch.arange(iy0, iy1 + 1, dtype=torch.float64) * cell - margin)[None, :]
    x_hi, y_hi = x_lo + cell + 2 * margin, y_lo + cell + 2 * margin
    infinity = 30000
    pad = int(math.ceil(step / cell)) + 2
    # Padded with "unreachable": every pose off the grid is lost, so no move may land there.
    distance = torch.full((nk, nx + 2 * pad, ny + 2 * pad), infinity, dtype=torch.int16)
    core = distance[:, pad : pad + nx, pad : pad + ny]
    barred = torch.zeros((nk, nx, ny), dtype=torch.int16)
    offsets: list[list[tuple[int, int]]] = []
    slack = margin / cell
    for index in range(nk):
        phi = (index - kmax) * dphi
        cos_phi, sin_phi = math.cos(phi), math.sin(phi)

        def span(a: float, b: float) -> tuple[torch.Tensor, torch.Tensor]:
            # a * x + b * y over the square: linear, so its extremes are at corners.
            lo = torch.minimum(a * x_lo, a * x_hi) + torch.minimum(b * y_lo, b * y_hi)
            hi = torch.maximum(a * x_lo, a * x_hi) + torch.maximum(b * y_lo, b * y_hi)
            return lo, hi

        fwd_lo, fwd_hi = span(cos_phi, sin_phi)
        lat_lo, lat_hi = span(-sin_phi, cos_phi)
        hit = (x_hi < 0) | (x_hi < abs(sin_phi) * cfg.shoulder_half_width - _BOUND_SLACK_RAD)
        hit = hit.expand(nx, ny)
        lost = (fwd_hi < 0) | (fwd_lo >= cfg.field_height) | (lat_lo >= cfg.half_width) | (lat_hi <= -cfg.half_width)
        goal = (fwd_lo < cfg.dock_max_fwd) & (lat_lo < cfg.dock_max_abs_lat) & (lat_hi > -cfg.dock_max_abs_lat)
        goal &= abs(index - kmax) <= k0
        core[index][goal] = 0
        barred[index] = ((hit | lost) & ~goal).to(torch.int16) * infinity
        moves = []
        for sign in (-1.0, 1.0):
            sx, sy = sign * step * cos_phi / cell, sign * step * sin_phi / cell
            for ox in range(math.floor(sx - slack), math.ceil(sx + slack) + 1):
                for oy in range(math.floor(sy - slack), math.ceil(sy + slack) + 1):
                    moves.append((ox, oy))
        offsets.append(moves)
    best = torch.empty((nx, ny), dtype=torch.int16)
    changed = True
    while changed:
        changed = False
        for index in range(nk):
            best.fill_(infinity)
            for ox, oy in offsets[index]:
                torch.minimum(best, distance[index, pad + ox : pad + ox + nx, pad + oy : pad + oy + ny], out=best)
            if index > 0:
                torch.minimum(best, core[index - 1], out=best)
            if index < nk - 1:
                torch.minimum(best, core[index + 1], out=best)
            new = (best + 1).clamp_(max=infinity)
            torch.maximum(new, barred[index], out=new)
            torch.minimum(new, core[index], out=new)  # goals stay 0; values only fall
            if not torch.equal(new, core[index]):
                core[index] = new
                changed = True
    return HeuristicTable(distance=core.clone(), kmax=kmax, ix0=ix0, iy0=iy0, cell=cell)


class _Packer:
    """Packs (start, heading index, rounded x, rounded y) into one int64 key for fast sort-based dedupe."""

    def __init__(self, cfg: WorldConfig, max_depth: int, count: int) -> None:
        # Any running pose is within the field's reach of the target; one move past it is the most a
        # child can be before classify rejects it, and only running children are keyed.
        reach = math.hypot(cfg.field_height, cfg.half_width) + abs(cfg.speed * cfg.dt) + 1.0
        self.offset = int(math.ceil(reach / POSITION_TOLERANCE))
        self.pos_bits = (2 * self.offset + 1).bit_length()
        self.k_offset = max_depth + 1
        self.k_bits = (2 * self.k_offset + 1).bit_length()
        self.sid_bits = max(1, (count - 1).bit_length())
        if self.sid_bits + self.k_bits + 2 * self.pos_bits > 63:
            raise DockbotError(
                f"shortest-path state keys do not fit 63 bits ({count} starts, max depth {max_depth}); "
                "use a smaller chunk or max_steps"
            )

    def __call__(self, sid: torch.Tensor, k: torch.Tensor, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        ix = torch.round(x.double() / POSITION_TOLERANCE).to(torch.int64) + self.offset
        iy = torch.round(y.double() / POSITION_TOLERANCE).to(torch.int64) + self.offset
        key = sid << self.k_bits | (k + self.k_offset)
        key = key << self.pos_bits | ix
        return key << self.pos_bits | iy


def _contains(sorted_keys: torch.Tensor, query: torch.Tensor) -> torch.Tensor:
    """Which of ``query`` are in the sorted 1-d ``sorted_keys``."""
    if sorted_keys.numel() == 0:
        return torch.zeros_like(query, dtype=torch.bool)
    pos = torch.searchsorted(sorted_keys, query).clamp(max=sorted_keys.numel() - 1)
    return sorted_keys[pos] == query


def _search_pass(
    cfg: WorldConfig,
    starts: torch.Tensor,
    bound: torch.Tensor,
    max_frontier: int,
    packer: _Packer,
    bound_of: Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor],
    stats: SearchStats,
) -> tuple[list[list[int] | None], torch.Tensor, torch.Tensor]:
    """One bounded breadth-first pass for every start: ``(paths, next_bound, overflowed)``.

    ``paths[i]`` is a shortest path if start i docks within ``bound[i]`` steps; otherwise ``next_bound[i]``
    is the least pruned ``depth + lower_bound`` (``_NO_BOUND`` if nothing was pruned: no path at all).
    """
    count = starts.shape[0]
    x, y, phi = (starts[:, i].to(torch.float32).clone() for i in range(3))
    k = torch.zeros(count, dtype=torch.int64)
    sid = torch.arange(count)
    alive = torch.ones(count, dtype=torch.bool)
    overflowed = torch.zeros(count, dtype=torch.bool)
    next_bound = torch.full((count,), _NO_BOUND, dtype=torch.int64)
    solution: dict[int, tuple[int, int, int]] = {}  # start -> (layer of the parent, parent index, action)
    parents: list[torch.Tensor] = [torch.full((count,), -1, dtype=torch.int64)]
    actions: list[torch.Tensor] = [torch.full((count,), -1, dtype=torch.int64)]
    # In a graph whose every move can be undone (forward/backward, left/right), a state's neighbours
    # lie in its own layer or the ones next to it, so checking the last two layers removes every
    # repeat that plain breadth-first search would; anything else it lets through is only extra work.
    previous: list[torch.Tensor] = [packer(sid, k, x, y).sort().values]
    all_actions = torch.arange(4, dtype=torch.int64)
    depth = 0
    while sid.numel():
        n = sid.numel()
        stats.expanded += n
        parent = torch.arange(n).repeat_interleave(4)
        act = all_actions.repeat(n)
        cx, cy, cphi = move(cfg, x[parent], y[parent], phi[parent], act)
        ck = k[parent] + (act == 2).long() - (act == 3).long()
        csid = sid[parent]
        outcome = classify(cfg, cx, cy, cphi)
        docked = torch.nonzero(outcome == Outcome.DOCKED).flatten()
        if docked.numel():
            # The first docked child of each start (children are ordered by parent, then action).
            dsid = csid[docked]
            order = torch.sort(dsid, stable=True).indices
            dsid, docked = dsid[order], docked[order]
            first = torch.ones_like(dsid, dtype=torch.bool)
            first[1:] = dsid[1:] != dsid[:-1]
            for s, child in zip(dsid[first].tolist(), docked[first].tolist(), strict=True):
                solution[s] = (depth, int(parent[child]), int(act[child]))
            alive[dsid[first]] = False
        keep = (outcome == Outcome.RUNNING) & alive[csid]
        parent, act, cx, cy, cphi, ck, csid = (t[keep] for t in (parent, act, cx, cy, cphi, ck, csid))
        f = depth + 1 + bound_of(cx, cy, ck)
        over = f > bound[csid]
        if over.any():
            next_bound.scatter_reduce_(0, csid[over], f[over], reduce="amin")
        ok = ~over
        parent, act, cx, cy, cphi, ck, csid = (t[ok] for t in (parent, act, cx, cy, cphi, ck, csid))
        keys = packer(csid, ck, cx, cy)
        sorted_keys, order = torch.sort(keys, stable=True)
        first = torch.ones_like(sorted_keys, dtype=torch.bool)
        first[1:] = sorted_keys[1:] != sorted_keys[:-1]
        for seen in previous:
            first &= ~_contains(seen, sorted_keys)
        chosen = torch.sort(order[first]).values  # back in parent order, so the search is deterministic
        layer_keys = sorted_keys[first]
        parent, act, cx, cy, cphi, ck, csid = (t[chosen] for t in (parent, act, cx, cy, cphi, ck, csid))
        sizes = torch.bincount(csid, minlength=count)
        too_big = sizes > max_frontier
        if too_big.any():
            overflowed |= too_big
            alive &= ~too_big
            small = ~too_big[csid]
            parent, act, cx, cy, cphi, ck, csid = (t[small] for t in (parent, act, cx, cy, cphi, ck, csid))
            layer_keys = layer_keys[~too_big[layer_keys >> (packer.k_bits + 2 * packer.pos_bits)]]
        stats.largest_layer = max(stats.largest_layer, int(sizes.max()) if sizes.numel() else 0)
        x, y, phi, k, sid = cx, cy, cphi, ck, csid
        parents.append(parent)
        actions.append(act)
        previous = [previous[-1], layer_keys]
        depth += 1
    paths: list[list[int] | None] = [None] * count
    for s, (layer, index, action) in solution.items():
        path = [action]
        while layer > 0:
            path.append(int(actions[layer][index]))
            index = int(parents[layer][index])
            layer -= 1
        paths[s] = path[::-1]
    return paths, next_bound, overflowed


def replay(cfg: WorldConfig, starts: torch.Tensor, paths: list[list[int]]) -> torch.Tensor:
    """Whether each path docks when replayed through :class:`DockingWorld` (bool, ``(B,)``).

    Valid means every pose before the last step is ``RUNNING`` and the last is ``DOCKED``, stepped in
    float32 exactly as an evaluation steps robots. An empty path is never valid.
    """
    count = starts.shape[0]
    if count == 0:
        return torch.zeros(0, dtype=torch.bool)
    lengths = torch.tensor([len(p) for p in paths], dtype=torch.int64)
    longest = int(lengths.max())
    padded = torch.zeros(count, max(longest, 1), dtype=torch.int64)
    for i, p in enumerate(paths):
        padded[i, : len(p)] = torch.tensor(p, dtype=torch.int64)
    world = DockingWorld(cfg, count, torch.Generator().manual_seed(0))
    world.set_poses(starts[:, 0], starts[:, 1], starts[:, 2])
    valid = lengths > 0
    for t in range(longest):
        _, outcome = world.step(padded[:, t])
        last = lengths == t + 1
        before = lengths > t + 1
        valid &= ~(before & (outcome != Outcome.RUNNING))
        valid &= ~(last & (outcome != Outcome.DOCKED))
    return valid


def shortest_paths(
    cfg: WorldConfig,
    starts: torch.Tensor,
    max_steps: int | None = None,
    max_frontier: int = DEFAULT_MAX_FRONTIER,
    chunk: int = DEFAULT_CHUNK,
    cell: float | None = DEFAULT_CELL,
    stats: SearchStats | None = None,
) -> list[list[int] | None]:
    """A shortest action sequence (0 fwd, 1 back, 2 left, 3 right) to ``DOCKED`` from each start.

    ``starts`` is ``(B, 3)`` with columns x, y, phi (radians, used as float32 like the world). Entry i is
    ``None`` when start i has no docking path of at most ``max_steps`` steps (default
    ``cfg.max_steps``: a longer one would time out), a layer of its search grew past ``max_frontier``
    states, or (never seen) the world did not accept the path found. Like the world, the start pose
    itself is not classified. Starts are searched ``chunk`` at a time, which bounds memory. ``cell`` is
    the square size of the :class:`HeuristicTable` lower bound (built once per config and cell, then
    cached); ``None`` uses the cheap geometric :func:`lower_bound`, good for short paths only. The search
    runs fastest on :data:`SEARCH_THREADS` torch threads, which the calling program sets.
    """
    if starts.ndim != 2 or starts.shape[1] != 3:
        raise DockbotError(f"starts must have shape (B, 3) with columns x, y, phi, got {tuple(starts.shape)}")
    max_depth = cfg.max_steps if max_steps is None else max_steps
    if max_depth < 1:
        raise DockbotError(f"max_steps must be at least 1, got {max_depth}")
    if max_frontier < 1 or chunk < 1:
        raise DockbotError(f"max_frontier and chunk must be at least 1, got {max_frontier} and {chunk}")
    stats = SearchStats() if stats is None else stats
    starts = starts.detach().to("cpu", torch.float32)
    result: list[list[int] | None] = [None] * starts.shape[0]
    if cell is None:

        def bound_of(x: torch.Tensor, y: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
            return lower_bound(cfg, x, y, k)
    else:
        began = time.perf_counter()
        bound_of = heuristic_table(cfg, cell).lookup
        stats.table_s += time.perf_counter() - began
    for lo in range(0, starts.shape[0], chunk):
        block = starts[lo : lo + chunk]
        bound = bound_of(block[:, 0], block[:, 1], torch.zeros(block.shape[0], dtype=torch.int64))
        todo = torch.nonzero(bound <= max_depth).flatten()
        while todo.numel():
            stats.passes += 1
            packer = _Packer(cfg, max_depth, todo.numel())
            paths, next_bound, overflowed = _search_pass(
                cfg, block[todo], bound[todo], max_frontier, packer, bound_of, stats
            )
            stats.overflowed += int(overflowed.sum())
            found = [i for i, p in enumerate(paths) if p is not None]
            if found:
                ok = replay(cfg, block[todo[found]], [paths[i] for i in found])
                for i, good in zip(found, ok.tolist(), strict=True):
                    # A path the world does not accept is dropped, never reported as a length.
                    stats.replay_failures += int(not good)
                    result[lo + int(todo[i])] = paths[i] if good else None
            again = torch.tensor([p is None for p in paths]) & ~overflowed & (next_bound <= max_depth)
            bound[todo[again]] = next_bound[again]
            todo = todo[again]
    return result


def shortest_path(
    cfg: WorldConfig, x: float, y: float, phi: float, max_steps: int | None = None, cell: float | None = DEFAULT_CELL
) -> list[int] | None:
    """A shortest action sequence from one start ``(x, y, phi)`` to ``DOCKED``, or ``None`` if not found.

    See :func:`shortest_paths` for the limits and ``cell``.
    """
    starts = torch.tensor([[x, y, phi]], dtype=torch.float32)
    return shortest_paths(cfg, starts, max_steps=max_steps, cell=cell)[0]


def shortest_lengths(cfg: WorldConfig, starts: torch.Tensor, **limits: Any) -> torch.Tensor:
    """The shortest number of steps to ``DOCKED`` from each start of ``(B, 3)``; int64 ``(B,)``, -1 if not found.

    ``limits`` are :func:`shortest_paths`'s keywords (``max_steps``, ``max_frontier``, ``chunk``, ``cell``,
    ``stats``), with its defaults.
    """
    paths = shortest_paths(cfg, starts, **limits)
    return torch.tensor([-1 if p is None else len(p) for p in paths], dtype=torch.int64)


def main(argv: list[str] | None = None) -> int:
    """CLI: shortest docking lengths over a seeded start set or a starts CSV; prints a JSON summary."""
    parser = argparse.ArgumentParser(prog="python -m dockbot.world.shortest", description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=1000, help="seeded starts to search (default 1000)")
    parser.add_argument("--seed", type=int, default=12345, help="seed of dockbot.world.starts.fixed_starts")
    parser.add_argument("--starts", help="CSV of starts with columns x, y, phi (radians) instead of a seeded set")
    parser.add_argument("--max-steps", type=int, default=None, help="longest path searched (default: max_steps)")
    parser.add_argument("--max-frontier", type=int, default=DEFAULT_MAX_FRONTIER, help="states a layer, per start")
    parser.add_argument("--chunk", type=int, default=DEFAULT_CHUNK, help="starts searched together")
    parser.add_argument("--cell", type=float, default=DEFAULT_CELL, help="heuristic table square, px (0: none)")
    parser.add_argument("--output", help="write per-start lengths to this CSV (x, y, phi, shortest)")
    args = parser.parse_args(argv)
    torch.set_num_threads(SEARCH_THREADS)
    cfg = WorldConfig()
    try:
        if args.starts:
            starts = read_starts(args.starts, cfg)
        else:
            if args.episodes < 1:
                raise DockbotError(f"--episodes must be at least 1, got {args.episodes}")
            starts = fixed_starts(cfg, args.episodes, args.seed)
        stats = SearchStats()
        began = time.perf_counter()
        lengths = shortest_lengths(
            cfg,
            starts,
            max_steps=args.max_steps,
            max_frontier=args.max_frontier,
            chunk=args.chunk,
            cell=args.cell or None,
            stats=stats,
        )
        wall = time.perf_counter() - began
    except DockbotError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    found = lengths[lengths >= 0].double()
    summary = {
        "starts": int(lengths.numel()),
        "source": args.starts or f"fixed_starts(seed={args.seed})",
        "found": int(found.numel()),
        "not_found": int((lengths < 0).sum()),
        "mean": round(float(found.mean()), 3) if found.numel() else None,
        "median": float(found.median()) if found.numel() else None,
        "min": int(found.min()) if found.numel() else None,
        "max": int(found.max()) if found.numel() else None,
        "wall_s": round(wall, 2),
        "table_build_s": round(stats.table_s, 2),
        "passes": stats.passes,
        "expanded_states": stats.expanded,
        "largest_layer": stats.largest_layer,
        "overflowed": stats.overflowed,
        "replay_failures": stats.replay_failures,
        "position_tolerance_px": POSITION_TOLERANCE,
    }
    if args.output:
        with open(args.output, "w") as handle:
            handle.write("x,y,phi,shortest\n")
            for (sx, sy, sphi), n in zip(starts.tolist(), lengths.tolist(), strict=True):
                handle.write(f"{sx!r},{sy!r},{sphi!r},{n}\n")
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
