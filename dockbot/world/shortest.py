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
``depth + lower_bound > bound``; the lower bound (:func:`lower_bound`) is admissible, so the first
layer that docks is the optimum as long as the bound is at least the optimum. The bound starts at the
start's lower bound and, IDA*-style, rises to the least pruned ``depth + lower_bound`` until a path
is found, which never overshoots the optimum. Every path found is replayed through
:class:`~dockbot.world.docking.DockingWorld` (float32, exactly as an evaluation steps robots) before
it is returned.

"Not found within limits" (a start needing more than ``max_steps`` steps, a layer of one start over
``max_frontier`` states, or no path at all) is ``None`` / ``-1``, never a guessed number.

Command line: ``python -m dockbot.world.shortest --episodes 1000 --seed 12345`` (the seeded set of
:func:`dockbot.evaluation.fixed_starts`) or ``--starts starts.csv`` (columns x, y, phi).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass

import torch

from dockbot.errors import DockbotError
from dockbot.world.docking import DockingWorld, Outcome, WorldConfig, classify, move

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
DEFAULT_CHUNK = 128
_NO_BOUND = torch.iinfo(torch.int64).max


@dataclass
class SearchStats:
    """What a batched search did: passes (bound raises) and the largest layer seen, for tuning."""

    passes: int = 0
    expanded: int = 0
    largest_layer: int = 0
    overflowed: int = 0
    replay_failures: int = 0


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
        f = depth + 1 + lower_bound(cfg, cx, cy, ck)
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
    """Whether each path, run through :class:`DockingWorld` from its start, docks on its last step
    with every pose before it ``RUNNING`` (bool, ``(B,)``). An empty path is never valid.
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
    stats: SearchStats | None = None,
) -> list[list[int] | None]:
    """A shortest action sequence (0 fwd, 1 back, 2 left, 3 right) to ``DOCKED`` from each start.

    ``starts`` is ``(B, 3)`` with columns x, y, phi (radians, used as float32 like the world). Entry i is
    ``None`` when start i has no docking path of at most ``max_steps`` steps (default
    ``cfg.max_steps``: a longer one would time out) or a layer of its search grew past
    ``max_frontier`` states. Like the world, the start pose itself is not classified. Starts are
    searched ``chunk`` at a time, which bounds memory.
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
    for lo in range(0, starts.shape[0], chunk):
        block = starts[lo : lo + chunk]
        zero = torch.zeros(block.shape[0], dtype=torch.int64)
        bound = lower_bound(cfg, block[:, 0], block[:, 1], zero)
        todo = torch.nonzero(bound <= max_depth).flatten()
        while todo.numel():
            stats.passes += 1
            paths, next_bound, overflowed = _search_pass(
                cfg, block[todo], bound[todo], max_frontier, _Packer(cfg, max_depth, todo.numel()), stats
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
    cfg: WorldConfig, x: float, y: float, phi: float, max_steps: int | None = None
) -> list[int] | None:
    """A shortest action sequence from one start ``(x, y, phi)`` to ``DOCKED``, or ``None`` if not found.

    See :func:`shortest_paths` for the limits.
    """
    return shortest_paths(cfg, torch.tensor([[x, y, phi]], dtype=torch.float32), max_steps=max_steps)[0]


def shortest_lengths(
    cfg: WorldConfig,
    starts: torch.Tensor,
    max_steps: int | None = None,
    max_frontier: int = DEFAULT_MAX_FRONTIER,
    chunk: int = DEFAULT_CHUNK,
    stats: SearchStats | None = None,
) -> torch.Tensor:
    """The shortest number of steps to ``DOCKED`` from each start of ``(B, 3)``; int64 ``(B,)``, -1 if not found."""
    paths = shortest_paths(cfg, starts, max_steps=max_steps, max_frontier=max_frontier, chunk=chunk, stats=stats)
    return torch.tensor([-1 if p is None else len(p) for p in paths], dtype=torch.int64)


def main(argv: list[str] | None = None) -> int:
    """CLI: shortest docking lengths over a seeded start set or a starts CSV; prints a JSON summary."""
    parser = argparse.ArgumentParser(prog="python -m dockbot.world.shortest", description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=1000, help="seeded starts to search (default 1000)")
    parser.add_argument("--seed", type=int, default=12345, help="seed of dockbot.evaluation.fixed_starts")
    parser.add_argument("--starts", help="CSV of starts with columns x, y, phi (radians) instead of a seeded set")
    parser.add_argument("--max-steps", type=int, default=None, help="longest path searched (default: max_steps)")
    parser.add_argument("--max-frontier", type=int, default=DEFAULT_MAX_FRONTIER, help="states a layer, per start")
    parser.add_argument("--chunk", type=int, default=DEFAULT_CHUNK, help="starts searched together")
    parser.add_argument("--output", help="write per-start lengths to this CSV (x, y, phi, shortest)")
    args = parser.parse_args(argv)
    cfg = WorldConfig()
    try:
        if args.starts:
            from dockbot.robots.sim import read_starts  # lazily: it pulls in the networks

            starts = read_starts(args.starts, cfg)
        else:
            if args.episodes < 1:
                raise DockbotError(f"--episodes must be at least 1, got {args.episodes}")
            from dockbot.evaluation import fixed_starts

            starts = fixed_starts(cfg, args.episodes, args.seed)
        stats = SearchStats()
        began = time.perf_counter()
        lengths = shortest_lengths(
            cfg, starts, max_steps=args.max_steps, max_frontier=args.max_frontier, chunk=args.chunk, stats=stats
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
