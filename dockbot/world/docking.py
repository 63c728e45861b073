"""The simulated docking world of Section 2.3.1, batched over robots as torch tensors.

Units are pixels of the 24x16 visual field. The orange sits at the origin on the table edge, the table
is the half-plane x < 0, and a robot's front-middle is at (x, y) with heading phi (phi = 0 faces the
table perpendicularly). Motor unit 0 drives forward, 1 backward, 2 turns "left" (phi grows), 3 "right".

Conventions (kept from the paper's equations): the target is seen at ``fwd`` rows above the lower edge
of the visual field (the gripper tips) and ``lat`` columns off its centre line; with phi growing on a
left turn, ``lat > 0`` is the robot's left side, and the where area's column is ``lat + width / 2``.

The world knows no network: it moves robots, says how each move ended and draws start poses.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

import numpy as np
import torch
from numba import njit

from dockbot.config import build_section
from dockbot.errors import DockbotError


class Outcome(IntEnum):
    """How a move ended. ``RUNNING`` means the trial goes on."""

    RUNNING = 0
    DOCKED = 1
    HIT = 2
    LOST = 3
    TIMEOUT = 4


OUTCOME_NAMES: tuple[str, ...] = ("docked", "hit", "lost", "timeout")  # outcome k is OUTCOME_NAMES[k - 1]
ACTION_NAMES: tuple[str, ...] = ("forward", "backward", "left", "right")


@dataclass(frozen=True)
class WorldConfig:
    """Every number of the world; defaults are the paper's (``conf/world/paper.yaml``)."""

    # the visual field, in where-area pixels
    field_width: int = 24
    field_height: int = 16
    # one step's motion: px forward or back, radians of turn
    speed: float = 0.9
    turn_rate: float = 0.1
    dt: float = 1.0
    # the robot's shoulders, and the window in which it has docked (degrees, px ahead, px aside)
    shoulder_half_width: float = 4.0
    dock_max_abs_phi_deg: float = 0.5
    dock_max_fwd: float = 1.5
    dock_max_abs_lat: float = 1.0
    # the rewards of Eq. 1's outcomes
    reward_docked: float = 1.0
    reward_hit: float = -0.3
    reward_lost: float = -0.3
    # an episode's length, and the range of start headings
    max_steps: int = 300
    start_phi_min_deg: float = 0.0
    start_phi_max_deg: float = 0.0

    @classmethod
    def from_mapping(cls, values: Any) -> WorldConfig:
        """Build from a dict or OmegaConf node; an unknown key or a wrong type is a :class:`DockbotError`."""
        config = build_section(cls, values, "world")
        positive = ("field_width", "field_height", "speed", "turn_rate", "dt", "dock_max_abs_phi_deg", "dock_max_fwd",
                    "dock_max_abs_lat")  # fmt: skip
        for key in positive:
            value = getattr(config, key)
            if not value > 0:  # finite: build_section checked
                raise DockbotError(f"world.{key} must be above 0, got {value}")
        if config.dock_max_fwd >= config.field_height or config.dock_max_abs_lat >= config.half_width:
            raise DockbotError(f"the docking window (world.dock_max_fwd {config.dock_max_fwd}, dock_max_abs_lat "
                               f"{config.dock_max_abs_lat}) must lie inside the visual field ({config.field_height} "
                               f"rows, half width {config.half_width}): else no start could be outside it")  # fmt: skip
        if config.start_phi_min_deg > config.start_phi_max_deg:
            raise DockbotError("world.start_phi_min_deg must not exceed world.start_phi_max_deg")
        if config.max_steps < 1:
            raise DockbotError(f"world.max_steps must be at least 1, got {config.max_steps}")
        if config.shoulder_half_width < 0:
            raise DockbotError(f"world.shoulder_half_width must not be negative, got {config.shoulder_half_width}")
        return config

    @property
    def half_width(self) -> float:
        """Half the visual field's width: the largest |lat| still in view."""
        return self.field_width / 2.0


def target_in_view(x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Where the robot sees the target: ``(fwd, lat)`` in pixels of its visual field."""
    return _rotate(x, y, torch.cos(phi), torch.sin(phi))


def _rotate(
    x: torch.Tensor, y: torch.Tensor, cos_phi: torch.Tensor, sin_phi: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """:func:`target_in_view` from the heading's cosine and sine."""
    return x * cos_phi + y * sin_phi, y * cos_phi - x * sin_phi


def classify(cfg: WorldConfig, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor) -> torch.Tensor:
    """The outcome of being at a pose, checked in the paper's order: docked, hit, lost (int64)."""
    sin_phi = torch.sin(phi)
    fwd, lat = _rotate(x, y, torch.cos(phi), sin_phi)
    abs_lat = lat.abs()
    docked = (phi.abs() < math.radians(cfg.dock_max_abs_phi_deg)) & (fwd < cfg.dock_max_fwd)
    docked &= abs_lat < cfg.dock_max_abs_lat
    # A shoulder reaches the table edge, or the front is past it (x < 0): with shoulder_half_width >= 0
    # (checked) the first test holds whenever the second does.
    hit = x < sin_phi.abs() * cfg.shoulder_half_width
    lost = (fwd < 0) | (fwd >= cfg.field_height) | (abs_lat >= cfg.half_width)
    outcome = torch.where(hit, int(Outcome.HIT), lost * int(Outcome.LOST))
    return torch.where(docked, int(Outcome.DOCKED), outcome)


def docked_in_view(cfg: WorldConfig, fwd: torch.Tensor, lat: torch.Tensor, phi: torch.Tensor,
                   margin: float = 0.0) -> torch.Tensor:  # fmt: skip
    """The docking condition on a target *seen* at ``(fwd, lat)`` with heading ``phi``, as a driver judges it.

    ``margin`` (px) moves the window's forward and lateral bounds inward, so that a perceived position a
    little off the truth still lies in the true window. A target behind the gripper tips (fwd < 0) is not
    docked: a driver cannot tell it from a front past the table edge. NaN (no target known) is not docked.
    """
    inside = (fwd >= 0) & (fwd < cfg.dock_max_fwd - margin) & (lat.abs() < cfg.dock_max_abs_lat - margin)
    return inside & (phi.abs() < math.radians(cfg.dock_max_abs_phi_deg))


def check_dock_margin(margin: float, cfg: WorldConfig) -> None:
    """A :class:`DockbotError` unless ``margin`` leaves some of the docking window (0 <= margin < its bounds)."""
    if not (0 <= margin < min(cfg.dock_max_fwd, cfg.dock_max_abs_lat)):
        raise DockbotError(f"dock_margin must be at least 0 and below the docking window's bounds "
                           f"({min(cfg.dock_max_fwd, cfg.dock_max_abs_lat)} px), got {margin}")  # fmt: skip


def move(
    cfg: WorldConfig, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor, action: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Eq. 1: the pose after each robot's motor unit ``action`` (0 fwd, 1 back, 2 left, 3 right)."""
    distance_table, turn_table = _motor_tables(cfg, x.device)
    distance = distance_table[action]
    return x - distance * torch.cos(phi), y - distance * torch.sin(phi), phi + turn_table[action]


def reward_of(cfg: WorldConfig, outcome: torch.Tensor) -> torch.Tensor:
    """The reward signal R for each outcome (0 while running and on timeout)."""
    return _reward_table(cfg, outcome.device)[outcome]


@functools.cache
def _motor_tables(cfg: WorldConfig, device: torch.device) -> tuple[torch.Tensor, torch.Tensor]:
    """Distance v * dt and turn phi_dot * dt of each motor unit's move (looked up, not branched)."""
    speed = torch.tensor([cfg.speed, -cfg.speed, 0.0, 0.0], device=device)
    turn = torch.tensor([0.0, 0.0, cfg.turn_rate, -cfg.turn_rate], device=device)
    return speed * cfg.dt, turn * cfg.dt


@functools.cache
def _reward_table(cfg: WorldConfig, device: torch.device) -> torch.Tensor:
    """R indexed by :class:`Outcome`."""
    return torch.tensor([0.0, cfg.reward_docked, cfg.reward_hit, cfg.reward_lost, 0.0, 0.0], device=device)


@njit(cache=True, nogil=True, boundscheck=False, inline="always")
def outcome_one(x: float, y: float, phi: float, c: float, s: float, steps: int, limits: np.ndarray,
                max_steps: int) -> int:  # fmt: skip
    """:func:`classify` of one pose (heading cosine ``c`` and sine ``s``) with a timeout after ``max_steps``.

    In float32 throughout, the operations of the tensor code in its order: ``limits`` is the last but one
    of :func:`kernel_tables`.
    """
    fwd, lat = x * c + y * s, y * c - x * s
    if abs(phi) < limits[0] and fwd < limits[1] and abs(lat) < limits[2]:
        return 1  # Outcome.DOCKED
    if x < abs(s) * limits[3]:
        return 2  # Outcome.HIT
    if fwd < 0 or fwd >= limits[4] or abs(lat) >= limits[5]:
        return 3  # Outcome.LOST
    return 4 if steps >= max_steps else 0  # Outcome.TIMEOUT, RUNNING


@njit(cache=True, nogil=True, boundscheck=False)
def _move_kernel(x: np.ndarray, y: np.ndarray, phi: np.ndarray, cos_phi: np.ndarray, sin_phi: np.ndarray,
                 action: np.ndarray, distance: np.ndarray, turn: np.ndarray, out: np.ndarray) -> None:  # fmt: skip
    """:func:`move` into ``out`` ``(3, B)``, the same float32 operations in the same order (no fused ones)."""
    for b in range(x.shape[0]):
        d = distance[action[b]]
        out[0, b] = x[b] - d * cos_phi[b]
        out[1, b] = y[b] - d * sin_phi[b]
        out[2, b] = phi[b] + turn[action[b]]


@njit(cache=True, nogil=True, boundscheck=False)
def _outcome_kernel(x: np.ndarray, y: np.ndarray, phi: np.ndarray, cos_phi: np.ndarray, sin_phi: np.ndarray,
                    steps: np.ndarray, limits: np.ndarray, max_steps: int, rewards: np.ndarray, reward: np.ndarray,
                    outcome: np.ndarray) -> None:  # fmt: skip
    """One more step counted, then :func:`outcome_one` and :func:`reward_of` for every robot."""
    for b in range(x.shape[0]):
        steps[b] += 1
        outcome[b] = outcome_one(x[b], y[b], phi[b], cos_phi[b], sin_phi[b], steps[b], limits, max_steps)
        reward[b] = rewards[outcome[b]]


@functools.cache
def kernel_tables(cfg: WorldConfig) -> tuple[np.ndarray, ...]:
    """The compiled step's tables, once a world: each motor unit's distance and turn, the bounds and the rewards.

    The bounds are those :func:`classify` compares with, as the float32 numbers torch compares a float32
    tensor with.
    """
    limits = torch.tensor([math.radians(cfg.dock_max_abs_phi_deg), cfg.dock_max_fwd, cfg.dock_max_abs_lat,
                           cfg.shoulder_half_width, cfg.field_height, cfg.half_width])  # fmt: skip
    cpu = torch.device("cpu")
    return (*(t.numpy() for t in _motor_tables(cfg, cpu)), limits.numpy(), _reward_table(cfg, cpu).numpy())


MAX_FRUITLESS_DRAWS = 1_000_000  # candidate poses without a valid one before a world is called startless


def sample_starts(
    cfg: WorldConfig, count: int, generator: torch.Generator, device: torch.device | str = "cpu"
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Uniform start poses where the target is in view and no outcome holds (rejection sampling).

    Headings are whole turn steps (k * turn_rate * dt) in ``[start_phi_min_deg, start_phi_max_deg]``:
    headings only change by turn steps and docking needs |phi| < 0.5 deg, so any other start heading
    could never dock. x and y are drawn from the box that bounds the visual field at any heading, so
    every valid pose has the same density whatever the heading range. A world in which
    :data:`MAX_FRUITLESS_DRAWS` candidates give no valid start is one :class:`DockbotError`.
    """
    region = _StartRegion.of(cfg)
    xs, ys, phis, have, drawn = [], [], [], 0, 0
    while have < count:
        batch = max(2 * (count - have), 64)
        u = torch.rand(3, batch, generator=generator, device=device)
        x, y, phi, ok = region.candidates(u[0], u[1], u[2])
        xs.append(x[ok]), ys.append(y[ok]), phis.append(phi[ok])
        have, drawn = have + int(ok.sum()), drawn + batch
        region.check(have, drawn)
    return torch.cat(xs)[:count], torch.cat(ys)[:count], torch.cat(phis)[:count]


NEAR_START_MOVES = 3  # a near start is at most this many forward moves short of the docking window


def sample_near_starts(
    cfg: WorldConfig, count: int, generator: torch.Generator, device: torch.device | str = "cpu"
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Start poses facing the table just short of the docking window: a few forward moves from docking.

    Heading 0, ``lat`` uniform inside the window's width and ``fwd`` uniform over the :data:`NEAR_START_MOVES`
    forward moves before it, so even a random policy docks from some of them. Training draws a share of its
    trials from here at first (``rl.learner.near_start_share``), so the first docks need no luck.
    """
    u = torch.rand(2, count, generator=generator, device=device)
    x = cfg.dock_max_fwd + NEAR_START_MOVES * cfg.speed * cfg.dt * u[0]
    y = cfg.dock_max_abs_lat * (2 * u[1] - 1)
    return x.clamp(max=cfg.field_height * (1 - 1e-6)), y, torch.zeros_like(x)


def stream_starts(cfg: WorldConfig, count: int, seed: int, chunk: int = 1 << 16) -> Iterator[torch.Tensor]:
    """The starts of :func:`sample_starts` with a generator seeded ``seed``, as ``(n, 3)`` blocks of x, y, phi.

    The same poses in the same order, drawn ``chunk`` candidates at a time, so memory stays flat in
    ``count``: each round's three uniform streams (x, y, heading of :func:`sample_starts`' ``(3, batch)``
    draw) are read by three generators set to where each begins.
    """
    region = _StartRegion.of(cfg)
    generator = torch.Generator().manual_seed(seed)
    have, drawn = 0, 0
    while have < count:
        batch = max(2 * (count - have), 64)
        streams = [_skipped(generator, row * batch) for row in range(3)]
        for begin in range(0, batch, chunk):
            size = min(chunk, batch - begin)
            x, y, phi, ok = region.candidates(*(torch.rand(size, generator=stream) for stream in streams))
            block = torch.stack([x[ok], y[ok], phi[ok]], dim=1)[: count - have]
            have, drawn = have + block.shape[0], drawn + size
            if block.shape[0]:
                yield block
            if have >= count:
                return
        region.check(have, drawn)
        generator = streams[2]  # after the round's last stream, as sample_starts' generator is


def _skipped(generator: torch.Generator, numbers: int, chunk: int = 1 << 20) -> torch.Generator:
    """A copy of ``generator`` that has drawn ``numbers`` uniform numbers more."""
    copy = torch.Generator()
    copy.set_state(generator.get_state())
    for begin in range(0, numbers, chunk):
        torch.rand(min(chunk, numbers - begin), generator=copy)
    return copy


@dataclass(frozen=True)
class _StartRegion:
    """Where :func:`sample_starts` draws candidates: whole turn steps ``k_lo..k_hi`` and a square of ``reach``."""

    cfg: WorldConfig
    k_lo: int
    k_hi: int
    step: float
    reach: float

    @classmethod
    def of(cls, cfg: WorldConfig) -> _StartRegion:
        step = cfg.turn_rate * cfg.dt
        k_lo = math.ceil(math.radians(cfg.start_phi_min_deg) / step - 1e-9)
        k_hi = math.floor(math.radians(cfg.start_phi_max_deg) / step + 1e-9)
        if k_lo > k_hi:
            raise DockbotError(
                f"world.start_phi_min_deg..start_phi_max_deg ({cfg.start_phi_min_deg}..{cfg.start_phi_max_deg}) "
                f"holds no whole turn step ({math.degrees(step):.3f} deg), so no start could ever dock"
            )
        return cls(cfg, k_lo, k_hi, step, math.hypot(cfg.field_height, cfg.half_width))

    def candidates(self, u_turn: torch.Tensor, u_x: torch.Tensor,
                   u_y: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:  # fmt: skip
        """Candidate poses from uniform numbers, and which of them are valid starts."""
        cfg = self.cfg
        turns = (self.k_lo + (u_turn * (self.k_hi - self.k_lo + 1)).floor()).clamp(max=self.k_hi)
        phi = turns * self.step
        if self.k_lo == self.k_hi == 0:  # the paper's starts: the field is the box itself
            x, y = cfg.field_height * u_x, cfg.half_width * (2 * u_y - 1)
        else:
            x, y = self.reach * u_x, self.reach * (2 * u_y - 1)
        return x, y, phi, classify(cfg, x, y, phi) == Outcome.RUNNING

    def check(self, have: int, drawn: int) -> None:
        """Give up on a world without valid starts, instead of drawing forever."""
        if have == 0 and drawn >= MAX_FRUITLESS_DRAWS:
            cfg = self.cfg
            raise DockbotError(
                f"this world has no start: none of {drawn} random poses has the target in view without docking "
                f"or hitting the table (world.field_width {cfg.field_width}, field_height {cfg.field_height}, "
                f"shoulder_half_width {cfg.shoulder_half_width}, start_phi_min_deg..max_deg "
                f"{cfg.start_phi_min_deg}..{cfg.start_phi_max_deg})"
            )


class DockingWorld:
    """B robots, each in its own trial; finished trials restart from fresh random starts on request.

    Attributes ``x``, ``y``, ``phi`` (float32) and ``steps`` (int64) are the state, one entry a robot.
    Restarts take their poses from a pool of pre-drawn starts (``pool_size`` at a time), which draws
    the same distribution with far fewer small tensor operations per step.
    """

    pool_size = 4096

    def __init__(
        self, cfg: WorldConfig, num_robots: int, generator: torch.Generator, device: torch.device | str = "cpu"
    ) -> None:
        """Create ``num_robots`` robots at random starts drawn with ``generator``."""
        if num_robots < 1:
            raise DockbotError(f"num_robots must be at least 1, got {num_robots}")
        self.cfg, self.generator, self.device = cfg, generator, torch.device(device)
        self.x, self.y, self.phi = sample_starts(cfg, num_robots, generator, self.device)
        self.steps = torch.zeros(num_robots, dtype=torch.int64, device=self.device)
        self.pool = torch.empty(0, 3, device=self.device)

    @property
    def num_robots(self) -> int:
        """How many robots the world simulates."""
        return self.x.shape[0]

    def set_poses(self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor) -> None:
        """Place the robots at given poses (e.g. a fixed evaluation set) and restart their step counts."""
        self.x, self.y, self.phi = (t.to(self.device, torch.float32).clone() for t in (x, y, phi))
        self.steps = torch.zeros_like(self.x, dtype=torch.int64)

    def step(self, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Move every robot by its motor unit; return ``(reward, outcome)`` with timeouts marked.

        On the CPU in two compiled loops around torch's sines and cosines: bit for bit the tensor
        operations of :func:`move` and :func:`classify` (which run on other devices), at a fraction of
        their cost for a few hundred robots.
        """
        if self.device.type != "cpu":
            return self._step_tensors(action)
        distance, turn, limits, rewards = kernel_tables(self.cfg)
        pose = torch.empty(3, self.num_robots)
        trig = torch.cos(self.phi).numpy(), torch.sin(self.phi).numpy()
        _move_kernel(self.x.numpy(), self.y.numpy(), self.phi.numpy(), *trig, action.numpy(), distance, turn,
                     pose.numpy())  # fmt: skip
        self.x, self.y, self.phi = pose.unbind(0)
        reward, outcome = torch.empty(self.num_robots), torch.empty(self.num_robots, dtype=torch.int64)
        trig = torch.cos(self.phi).numpy(), torch.sin(self.phi).numpy()
        _outcome_kernel(self.x.numpy(), self.y.numpy(), self.phi.numpy(), *trig, self.steps.numpy(), limits,
                        self.cfg.max_steps, rewards, reward.numpy(), outcome.numpy())  # fmt: skip
        return reward, outcome

    def _step_tensors(self, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """:meth:`step` in tensor operations, on any device."""
        self.x, self.y, self.phi = move(self.cfg, self.x, self.y, self.phi, action)
        self.steps += 1
        outcome = classify(self.cfg, self.x, self.y, self.phi)
        timeout = (outcome == Outcome.RUNNING) & (self.steps >= self.cfg.max_steps)
        outcome = torch.where(timeout, int(Outcome.TIMEOUT), outcome)
        return reward_of(self.cfg, outcome), outcome

    def restart(self, which: torch.Tensor) -> None:
        """Draw fresh random starts for the robots ``which`` names: a boolean mask or their indices."""
        count = int(which.sum()) if which.dtype == torch.bool else which.numel()
        if count == 0:
            return
        starts, self.pool = self.reserve_starts(count)[:count], self.pool[count:]
        self.x[which], self.y[which], self.phi[which] = starts.unbind(1)
        self.steps[which] = 0

    def reserve_starts(self, count: int) -> torch.Tensor:
        """The pool of pre-drawn starts ``(n, 3)``, drawn up to at least ``count`` rows first.

        The next restarts take its rows in order; whoever takes them drops them from :attr:`pool`.
        """
        if self.pool.shape[0] < count:
            fresh = sample_starts(self.cfg, max(self.pool_size, count), self.generator, self.device)
            self.pool = torch.cat([self.pool, torch.stack(fresh, dim=1)])
        return self.pool

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The robots' poses, step counts and unused pre-drawn starts, for checkpoints."""
        return {"x": self.x, "y": self.y, "phi": self.phi, "steps": self.steps, "pool": self.pool}

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        """Restore what :meth:`state_dict` returned."""
        self.x, self.y, self.phi = (state[k].to(self.device).clone() for k in ("x", "y", "phi"))
        self.steps = state["steps"].to(self.device).clone()
        self.pool = state["pool"].to(self.device).clone()
