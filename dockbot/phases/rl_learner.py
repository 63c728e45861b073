"""The TD actor-critic learner of Section 2.3.2, batched over robots that learn at once.

One :meth:`ActorCriticLearner.step` is steps 1-10 of the paper for every robot: perceive f, choose a
motor unit, move, perceive f', compute delta and apply the local rules. With one robot, no traces
(``trace_decay = 0``), the ``"active"`` actor rule and a fixed inverse temperature it is the paper's
algorithm exactly; the other settings are dockbot's extensions, all local rules on the same f.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import torch

from dockbot.compute import matmul_precision
from dockbot.errors import TrainingDiverged
from dockbot.networks.actor_critic import (
    ActorCritic,
    accumulate_traces,
    postsynaptic_factors,
    td_error,
    trace_weight_change,
)
from dockbot.networks.windowed import LANES, WindowedWeights, WindowShape, vectorised
from dockbot.perception import PerceptConfig, PerceptEncoder, WindowedPercept, perceptual_state
from dockbot.phases.rl_fused import fused_step
from dockbot.phases.rl_replay import ReplayMemory
from dockbot.runtime.policy import LearnerConfig
from dockbot.world.docking import (
    NEAR_START_MOVES,
    DockingWorld,
    Outcome,
    WorldConfig,
    kernel_tables,
    sample_near_starts,
    target_in_view,
)

_fused = vectorised(fused_step)


def _diverged() -> TrainingDiverged:
    return TrainingDiverged(
        "rl training diverged: the motor drives are no longer finite; lower rl.learner.critic_rate and "
        "rl.learner.motor_rate"
    )


def window_shape(encoder: PerceptEncoder, tolerance: float) -> WindowShape:
    """The windows of f whose left-out entries are all below ``tolerance`` of its peak, for ``encoder``'s codes."""
    percept, world = encoder.percept, encoder.world
    cells = percept.heading_cells
    spacing = (percept.heading_max_deg - percept.heading_min_deg) / (cells - 1) if cells > 1 else math.inf
    sigmas = (percept.where_sigma, percept.where_sigma, percept.heading_sigma_deg / spacing)
    return WindowShape.of(world.field_height, world.field_width, cells, sigmas, tolerance)


@dataclass
class StepReport:
    """What one learner step produced, for logging: outcomes and lengths of the trials that ended."""

    outcome: torch.Tensor
    length: torch.Tensor
    abs_delta: float


class ActorCriticLearner:
    """Robots, their eligibility traces, the network and the random stream, stepped together.

    The robots' percept takes one of three forms, by the config (the same sums in other orders):

    - with eligibility traces, ``(f,)``: traces need f itself;
    - by default, the factors of f = p (x) Phi, ``(where (B, H, W), heading (B, K))``: the network reads and
      learns from the factors directly (:meth:`ActorCritic.factored_forward`), which saves building the
      K-fold larger f at every step. Under ``matmul_precision=bf16`` the where factor is kept in bfloat16
      (see :mod:`dockbot.compute`);
    - with ``window_tolerance``, ``(profiles (B, H + W + K), anchors (B, 3))``: the three Gaussian profiles
      of f on each robot's window of f and the windows' corners (:class:`WindowedPercept`), read and learnt
      on alone (:mod:`dockbot.networks.windowed`) in a cell-major copy of the weights, written back to
      :attr:`network` whenever it is asked for.
    """

    def __init__(self, world: WorldConfig, percept: PerceptConfig, learner: LearnerConfig, seed: int) -> None:
        """Zero weights and fresh random starts drawn from ``seed``."""
        self.world_cfg, self.cfg = world, learner
        self.encoder = PerceptEncoder(world, percept)
        self._network = ActorCritic(self.encoder.size, inverse_temperature=learner.inverse_temperature)
        self.generator = torch.Generator().manual_seed(seed)
        self.world = DockingWorld(world, learner.num_robots, self.generator)
        units = 1 + self._network.num_motors
        self.traces = torch.zeros(learner.num_robots, units, self.encoder.size) if learner.trace_decay > 0 else None
        self.windowed = self.window_percept = None
        if learner.window_tolerance is not None:
            shape = window_shape(self.encoder, learner.window_tolerance)
            self.windowed, self.window_percept = WindowedWeights(self._network.weight, shape), WindowedPercept(
                self.encoder, shape)  # fmt: skip
        # Each robot applies the rule at the given rates; beyond rate_robots robots the summed change is scaled
        # to that of rate_robots robots, so more robots cannot add up to an unstable step.
        scale = min(1.0, (learner.rate_robots or learner.num_robots) / learner.num_robots)
        self.critic_rate, self.motor_rate = learner.critic_rate * scale, learner.motor_rate * scale
        self.rates = torch.tensor([self.critic_rate] + [self.motor_rate] * self._network.num_motors)
        self.env_steps = 0  # every robot's moves so far: the clock of the exploration schedule
        self._start_some_near(torch.arange(learner.num_robots))
        self.where_offset = self._draw_offsets(learner.num_robots)
        self.where_dtype = torch.bfloat16 if matmul_precision() == "bf16" else torch.float32
        self.percept = self._perceive(self.world.x, self.world.y, self.world.phi, self.where_offset)
        self.memory = ReplayMemory(learner.replay_capacity) if learner.replay_capacity else None
        # Windowed without replay, a step is one compiled kernel (dockbot/phases/rl_fused.py); replay learns from
        # remembered poses between the robots' steps, so it takes the steps one kernel at a time.
        self.fused = self.windowed is not None and self.memory is None
        self._fused_args: tuple | None = None  # built at the first fused step (see _fused_constants)
        self._fused_robots: tuple | None = None  # the world's tensors and their numpy views
        self.restart_draws = torch.empty(0, 5)  # see _reserve_restart_draws

    @property
    def network(self) -> ActorCritic:
        """The critic and motor units with their current weights."""
        if self.windowed is not None:
            self.windowed.store(self._network.weight.data)
        return self._network

    def near_start_share(self) -> float:
        """The share of trials starting now that start near the docking window (linear to 0, in env steps)."""
        share, steps = self.cfg.near_start_share, self.cfg.near_start_env_steps
        return share * max(0.0, 1.0 - self.env_steps / steps)

    def _start_some_near(self, robots: torch.Tensor) -> None:
        """Move each of the just-started ``robots`` (indices) near the docking window with the share of now."""
        share = self.near_start_share()
        if share == 0.0:  # draws nothing, so runs without near starts keep their random stream
            return
        near = robots[torch.rand(robots.numel(), generator=self.generator) < share]
        if near.numel():
            x, y, phi = sample_near_starts(self.world_cfg, near.numel(), self.generator)
            self.world.x[near], self.world.y[near], self.world.phi[near] = x, y, phi

    def _draw_offsets(self, count: int) -> torch.Tensor:
        """Fresh per-trial offsets (fwd, lat) of the perceived orange, ``(count, 2)`` (zero without them)."""
        if self.cfg.where_offset_px == 0:
            return torch.zeros(count, 2)  # draws nothing, so runs without offsets keep their random stream
        return self.cfg.where_offset_px * torch.randn(count, 2, generator=self.generator)

    def _perceive(self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor,
                  offset: torch.Tensor) -> tuple[torch.Tensor, ...]:  # fmt: skip
        """Step 1 at these poses, in the learner's form of the percept (see the class)."""
        if self.window_percept is not None:
            return self.window_percept(x, y, phi, offset)
        view = (*target_in_view(x, y, phi), phi, offset)
        if self.traces is not None:
            return (perceptual_state(*self.encoder.codes_from_view(*view)),)
        return self.encoder.codes_from_view(*view, self.where_dtype)

    def read(self, percept: tuple[torch.Tensor, ...]) -> tuple[torch.Tensor, torch.Tensor]:
        """Steps 2-3: critic value and motor drives from a percept of any form."""
        if self.traces is not None:
            return self._network(percept[0])
        if self.windowed is not None:
            return self.windowed.read(*percept)
        return self._network.factored_forward(*percept)

    def read_value(self, percept: tuple[torch.Tensor, ...]) -> torch.Tensor:
        """Step 2 alone, for the next state's value: a fifth of :meth:`read`'s product."""
        if self.traces is not None:
            return self._network.value(percept[0])
        if self.windowed is not None:
            return self.windowed.value(*percept)
        return self._network.factored_value(*percept)

    def learn(self, delta: torch.Tensor, factors: torch.Tensor, percept: tuple[torch.Tensor, ...]) -> None:
        """Steps 9-10 without traces: each unit's weights change by rate * delta * factor * f, summed."""
        if self.windowed is not None:
            self.windowed.learn(*percept, delta[:, None] * factors * self.rates)
        else:
            self._network.learn_factored(delta, factors, *percept, self.critic_rate, self.motor_rate)

    def _value_at(self, robots: torch.Tensor) -> torch.Tensor:
        """The critic value at the current poses of the robots indexed by ``robots``."""
        world = self.world
        return self.read_value(self._perceive(world.x[robots], world.y[robots], world.phi[robots],
                                               self.where_offset[robots]))  # fmt: skip

    def inverse_temperature(self) -> float:
        """beta of Eq. 3 now: fixed, or linear to its final value over ``anneal_env_steps`` env steps."""
        final = self.cfg.final_inverse_temperature
        if final is None:
            return self.cfg.inverse_temperature
        share = min(self.env_steps / self.cfg.anneal_env_steps, 1.0)
        return self.cfg.inverse_temperature + (final - self.cfg.inverse_temperature) * share

    @torch.inference_mode()  # no autograd bookkeeping: about a fifth of a one-robot step's overhead
    def step(self) -> StepReport:
        """Steps 1-10 for every robot; finished trials restart at once from fresh random starts."""
        if self.fused:
            return self._fused_step()
        network, cfg = self._network, self.cfg
        value, drive = self.read(self.percept)
        if not math.isfinite(float(drive.sum())):  # a NaN or infinity anywhere makes the sum one
            raise _diverged()
        beta = self.inverse_temperature()
        if self.windowed is not None:
            action, probabilities = self.windowed.choose(drive, beta, self.generator)
        else:
            action, probabilities = network.choose(drive, generator=self.generator, inverse_temperature=beta)
        pose = None if self.memory is None else torch.stack([self.world.x, self.world.y, self.world.phi], 1)
        reward, outcome = self.world.step(action)
        ended = outcome != Outcome.RUNNING
        ended_at = ended.nonzero().squeeze(1)  # indices, so that no mask is turned into them twice below
        # A timeout ends the trial but is no terminal state of the task: bootstrap through it, from the value
        # of the pose it ended on (read before the robot restarts; timeouts are rare once robots learn).
        terminal = ended & (outcome != Outcome.TIMEOUT)
        timed_out = (outcome == Outcome.TIMEOUT).nonzero().squeeze(1)
        timeout_value = self._value_at(timed_out) if timed_out.numel() else None
        if self.memory is not None:
            chosen = probabilities.gather(1, action[:, None]).squeeze(1)
            next_pose = torch.stack([self.world.x, self.world.y, self.world.phi], 1)
            self.memory.add(pose=pose, next_pose=next_pose, offset=self.where_offset, action=action,
                            probability=chosen, reward=reward, terminal=terminal)  # fmt: skip
        lengths = self.world.steps[ended_at]  # a copy: restarting zeroes the steps
        if ended_at.numel():  # finished trials restart before f' is perceived, so one percept serves both
            self.world.restart(ended_at)
            self._start_some_near(ended_at)
            self.where_offset[ended_at] = self._draw_offsets(ended_at.numel())
        percept_next = self._perceive(self.world.x, self.world.y, self.world.phi, self.where_offset)
        next_value = self.read_value(percept_next)  # a restarted robot's is unused: its trial ended
        if timeout_value is not None:
            next_value[timed_out] = timeout_value
        if self.windowed is not None:  # steps 8-10 in one kernel and one walk
            delta = self.windowed.learn_td(self.percept, value, reward, next_value, terminal, action, probabilities,
                                           cfg.gamma, (self.critic_rate, self.motor_rate), cfg.actor_rule)  # fmt: skip
        else:
            delta = td_error(reward, value, next_value, terminal, cfg.gamma)
            factors = postsynaptic_factors(action, probabilities, network.num_motors, cfg.actor_rule)
            if self.traces is not None:
                accumulate_traces(self.traces, factors, self.percept[0], cfg.gamma * cfg.trace_decay)
                change = trace_weight_change(delta, self.traces)
                self.traces[ended_at] = 0.0
                network.learn(change, self.critic_rate, self.motor_rate)
            else:
                self.learn(delta, factors, self.percept)
        if self.memory is not None:
            for _ in range(cfg.replay_updates if self.memory.size >= cfg.replay_start else 0):
                self._replay(beta)
        self.percept = percept_next
        self.env_steps += cfg.num_robots
        return StepReport(outcome=outcome[ended_at], length=lengths, abs_delta=float(delta.abs().mean()))

    def _fused_step(self) -> StepReport:
        """:meth:`step` as one compiled kernel, with its random numbers drawn first (:mod:`dockbot.phases.rl_fused`)."""
        cfg, world, count = self.cfg, self.world, self.cfg.num_robots
        if self._fused_args is None:
            self._fused_args = self._fused_constants()
        tables, code, rule, out, scratch, ended = self._fused_args
        pool, restart = world.reserve_starts(count).numpy(), self._reserve_restart_draws(count).numpy()
        choice = torch.rand(count, generator=self.generator)
        profiles, anchors = self.percept
        percept_next = torch.zeros_like(profiles), torch.empty_like(anchors)
        w = self.world_cfg
        # Plain floats throughout: the kernel's types are fixed at its first call, and a config's 0 may be an int.
        starts = tuple(map(float, (self.near_start_share(), NEAR_START_MOVES * w.speed * w.dt, w.dock_max_fwd,
                                   w.dock_max_abs_lat, cfg.where_offset_px)))  # fmt: skip
        robots = (world.x, world.y, world.phi, world.steps, self.where_offset)
        if self._fused_robots is None or any(a is not b for a, b in zip(robots, self._fused_robots[0], strict=True)):
            self._fused_robots = robots, tuple(t.numpy() for t in robots)  # numpy views, again if a tensor is new
        taken, total, finite = _fused(
            self.windowed.flat, (profiles.numpy(), anchors.numpy()), (percept_next[0].numpy(), percept_next[1].numpy()),
            self._fused_robots[1], pool, choice.numpy(), restart, tables, starts, code,
            float(self.inverse_temperature()), rule, out, scratch,
        )  # fmt: skip
        if not finite:
            raise _diverged()
        world.pool, self.restart_draws = world.pool[taken:], self.restart_draws[taken:]
        self.percept = percept_next
        self.env_steps += count
        return StepReport(outcome=ended[0, :taken].clone(), length=ended[1, :taken].clone(), abs_delta=total / count)

    def _reserve_restart_draws(self, count: int) -> torch.Tensor:
        """The fused step's pre-drawn restart numbers ``(n, 5)``, drawn up to at least ``count`` rows first.

        A row is a restart's: uniform numbers for a near start and its fwd and lat, normal ones for its
        offset. Drawn a block at a time, as the world's start pool, and taken in order.
        """
        if self.restart_draws.shape[0] < count:
            size = max(self.world.pool_size, count)
            fresh = torch.cat([torch.rand(size, 3, generator=self.generator),
                               torch.randn(size, 2, generator=self.generator)], dim=1)  # fmt: skip
            self.restart_draws = torch.cat([self.restart_draws, fresh])
        return self.restart_draws

    def _fused_constants(self) -> tuple:
        """The fused kernel's arguments that stay the same from step to step: tables, code, rule, outputs, scratch.

        Built once: with a few robots, building them a step took most of its time. The outputs are
        overwritten each step (the pads of the gates stay 0), the ended trials' outcomes and lengths among
        them, the only output read after a step (copied into its report); then the kernel's scratch arrays;
        last, the ended trials' tensor.
        """
        count, w, cfg, percept = self.cfg.num_robots, self.world_cfg, self.cfg, self.window_percept
        tables = (*kernel_tables(w), w.max_steps)
        code = (percept.distances, percept.lengths, percept.windows, self.windowed.walk_shape)
        rule = (float(cfg.gamma), float(self.critic_rate), float(self.motor_rate), cfg.actor_rule == "advantage")
        reads, probabilities, gates = torch.empty(count, 8), torch.empty(count, 4), torch.zeros(count, 8)
        action, outcome = torch.empty(count, dtype=torch.int64), torch.empty(count, dtype=torch.int64)
        ended = torch.empty(2, count, dtype=torch.int64)
        out = tuple(t.numpy() for t in (reads, probabilities, action, outcome, ended, torch.empty(count), gates))
        scratch = tuple(t.numpy() for t in (torch.zeros(int(percept.lengths.sum())), torch.zeros(3, dtype=torch.int64),
                                            torch.zeros(LANES), torch.zeros(LANES)))  # fmt: skip
        return tables, code, rule, out, scratch, ended

    def _replay(self, inverse_temperature: float) -> None:
        """Learn from a batch of remembered transitions as from new ones (:mod:`dockbot.phases.rl_replay`)."""
        network, cfg = self._network, self.cfg
        memory = self.memory.sample(cfg.replay_batch, self.generator)
        pose, next_pose = memory["pose"], memory["next_pose"]
        percept = self._perceive(pose[:, 0], pose[:, 1], pose[:, 2], memory["offset"])
        percept_next = self._perceive(next_pose[:, 0], next_pose[:, 1], next_pose[:, 2], memory["offset"])
        value, drive = self.read(percept)
        next_value = self.read_value(percept_next)
        delta = td_error(memory["reward"], value, next_value, memory["terminal"], cfg.gamma)
        probabilities = network.motor_probabilities(drive, inverse_temperature)
        # A memory of a unit the robot would now seldom choose counts less: delta is weighted by the ratio of
        # its firing probability now to then, capped at 1 (truncated importance sampling, as in Retrace).
        now = probabilities.gather(1, memory["action"][:, None]).squeeze(1)
        weight = (now / memory["probability"].clamp_min(1e-6)).clamp_max(1.0)
        factors = postsynaptic_factors(memory["action"], probabilities, network.num_motors, cfg.actor_rule)
        self.learn(delta * weight, factors, percept)

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue bit-for-bit: weights, robots, traces and the random stream."""
        return {
            "network": self.network.state_dict(),
            "world": self.world.state_dict(),
            "traces": self.traces,
            "where_offset": self.where_offset,
            "generator": self.generator.get_state(),
            "learner": asdict(self.cfg),
            "env_steps": self.env_steps,
            "memory": None if self.memory is None else self.memory.state_dict(),
            "restart_draws": self.restart_draws,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`state_dict` returned (same configs assumed)."""
        self._network.load_state_dict(state["network"])
        if self.windowed is not None:
            self.windowed.load(self._network.weight)
        self.env_steps = int(state["env_steps"])
        self.world.load_state_dict(state["world"])
        self.traces = None if state["traces"] is None else state["traces"].clone()
        self.generator.set_state(state["generator"])
        self.where_offset = state["where_offset"].clone()
        self.restart_draws = state.get("restart_draws", torch.empty(0, 5)).clone()  # none in older checkpoints
        if self.memory is not None:
            self.memory.load_state_dict(state["memory"])
        self.percept = self._perceive(self.world.x, self.world.y, self.world.phi, self.where_offset)
