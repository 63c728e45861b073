"""The trained critic and motor units as deployment loads them, with the policies that drive robots.

The rl config group's schema lives here too (the learner, the budget), shared by the trainer
(:mod:`dockbot.phases.rl`) and :func:`load_rl_model`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from dockbot.checkpoint import load_checkpoint, require_sections
from dockbot.config import build_section
from dockbot.errors import DockbotError
from dockbot.evaluation import Policy
from dockbot.networks.actor_critic import ACTOR_RULES, ActorCritic
from dockbot.perception import PerceptConfig, PerceptEncoder
from dockbot.world.docking import WorldConfig

PHASE = "rl"


@dataclass(frozen=True)
class LearnerConfig:
    """The algorithm's settings (one ``conf/rl/*.yaml`` preset, less its budget and percept)."""

    num_robots: int = 1
    gamma: float = 0.9
    critic_rate: float = 0.1
    motor_rate: float = 0.1
    trace_decay: float = 0.0
    actor_rule: str = "active"
    inverse_temperature: float = 2.0
    final_inverse_temperature: float | None = None
    # beta rises linearly to final_inverse_temperature over this many env steps (every robot's moves), the
    # same for any budget; None with a final value: over the budget's env steps (configs before this key)
    anneal_env_steps: int | None = None
    # the most robots whose changes add up at the full rates: with more, a step's summed weight change is
    # scaled by rate_robots / num_robots (so num_robots can be raised alone); None: no limit
    rate_robots: int | None = None
    # read, next value and learning on the window of f whose left-out entries are all below this share of
    # its peak (dockbot/networks/windowed.py); the default leaves out only exact zeros (the codes' tails
    # below 1e-12), so its sums are the dense products'; None: the dense products in tensor operations
    window_tolerance: float | None = 1e-12
    # a share of the training trials starts a few forward moves short of the docking window
    # (dockbot.world.docking.sample_near_starts), falling linearly to 0 over near_start_env_steps env steps:
    # the first docks then need no luck, before the hits and losses have taught the robots to shun the table
    near_start_share: float = 0.0
    near_start_env_steps: int = 100_000
    # std (px) of a per-trial offset of the perceived orange: motor units for an eye with a systematic error
    where_offset_px: float = 0.0
    # replay (dockbot/phases/rl_replay.py): remember the last replay_capacity transitions (0: none) and
    # after each step learn from replay_updates batches of replay_batch of them, by the same rules
    replay_capacity: int = 0
    replay_batch: int = 256
    replay_updates: int = 1
    replay_start: int = 0  # replay begins once the memory holds this many transitions

    @classmethod
    def from_mapping(cls, values: Any) -> LearnerConfig:
        """Build from a dict or OmegaConf node, checking keys, types and ranges (a :class:`DockbotError`)."""
        config = build_section(cls, values, "rl.learner")
        if config.num_robots < 1:
            raise DockbotError(f"rl.learner.num_robots must be at least 1, got {config.num_robots}")
        if config.actor_rule not in ACTOR_RULES:
            raise DockbotError(f"rl.actor_rule must be one of {ACTOR_RULES}, got {config.actor_rule!r}")
        if not 0.0 <= config.trace_decay <= 1.0 or not 0.0 <= config.gamma <= 1.0:
            raise DockbotError("rl.gamma and rl.trace_decay must lie in [0, 1]")
        if config.inverse_temperature <= 0 or (config.final_inverse_temperature or 1) <= 0:
            raise DockbotError("rl.learner.inverse_temperature and final_inverse_temperature must be above 0, got "
                               f"{config.inverse_temperature} and {config.final_inverse_temperature}")  # fmt: skip
        if config.anneal_env_steps is not None and config.anneal_env_steps < 1:
            raise DockbotError(f"rl.learner.anneal_env_steps must be at least 1 (or null), got "
                               f"{config.anneal_env_steps}")  # fmt: skip
        if config.rate_robots is not None and config.rate_robots < 1:
            raise DockbotError(f"rl.learner.rate_robots must be at least 1 (or null), got {config.rate_robots}")
        if config.window_tolerance is not None and not 0.0 < config.window_tolerance < 1.0:
            raise DockbotError("rl.learner.window_tolerance must lie strictly between 0 and 1 (or be null for the "
                               f"dense products), got {config.window_tolerance}")  # fmt: skip
        if config.window_tolerance is not None and config.trace_decay > 0:
            raise DockbotError("rl.learner.window_tolerance and trace_decay exclude each other: eligibility traces "
                               "span all of f; set window_tolerance=null or trace_decay=0")  # fmt: skip
        if not 0.0 <= config.near_start_share <= 1.0 or config.near_start_env_steps < 1:
            raise DockbotError("rl.learner.near_start_share must lie in [0, 1] and near_start_env_steps be at least "
                               f"1, got {config.near_start_share} and {config.near_start_env_steps}")  # fmt: skip
        if config.where_offset_px < 0:
            raise DockbotError(f"rl.learner.where_offset_px must not be negative, got {config.where_offset_px}")
        if min(config.replay_capacity, config.replay_start) < 0 or min(config.replay_batch, config.replay_updates) < 1:
            raise DockbotError("rl.learner.replay_capacity must be >= 0 (0: no replay), replay_start >= 0, "
                               "replay_batch and replay_updates >= 1; got "
                               f"{config.replay_capacity}, {config.replay_start}, {config.replay_batch}, "
                               f"{config.replay_updates}")  # fmt: skip
        if config.replay_capacity and config.trace_decay > 0:
            raise DockbotError("rl.learner.replay_capacity and trace_decay exclude each other: a replayed "
                               "transition has no trace of its trial; set one of them to 0")  # fmt: skip
        return config


@dataclass(frozen=True)
class Budget:
    """When training stops: after ``env_steps`` robot moves or ``trials`` finished trials (first reached)."""

    env_steps: int | None = None
    trials: int | None = 20000  # the paper: 20 000 trials

    @classmethod
    def from_mapping(cls, values: Any) -> Budget:
        """Build from ``rl.budget``; at least one limit must be set."""
        budget = build_section(cls, values, "rl.budget")
        if budget.env_steps is None and budget.trials is None:
            raise DockbotError("rl.budget needs env_steps or trials (or both)")
        if any(limit is not None and limit < 1 for limit in (budget.env_steps, budget.trials)):
            raise DockbotError(f"rl.budget limits must be at least 1 (or null), got {budget}")
        return budget

    def progress(self, env_steps: int, trials: int) -> float:
        """The share of the budget used so far, in [0, 1]."""
        shares = [done / limit for done, limit in ((env_steps, self.env_steps), (trials, self.trials)) if limit]
        return min(max(shares), 1.0)


@dataclass
class RLModel:
    """What deployment needs from an rl checkpoint: the world, the perceptual code and the network."""

    world: WorldConfig
    encoder: PerceptEncoder
    network: ActorCritic
    config: dict


def build_configs(cfg: Mapping[str, Any]) -> tuple[WorldConfig, PerceptConfig, LearnerConfig, Budget]:
    """The typed configs of a resolved rl config (``world``, ``rl.percept``, ``rl.learner``, ``rl.budget``)."""
    cfg = cfg if OmegaConf.is_config(cfg) else OmegaConf.create(dict(cfg))
    learner, budget = LearnerConfig.from_mapping(cfg.rl.learner), Budget.from_mapping(cfg.rl.budget)
    if learner.final_inverse_temperature is not None and learner.anneal_env_steps is None:
        if budget.env_steps is None:
            raise DockbotError("rl.learner.final_inverse_temperature needs rl.learner.anneal_env_steps: over how many "
                               "env steps beta rises to it")  # fmt: skip
        learner = replace(learner, anneal_env_steps=budget.env_steps)  # how configs before the key annealed
    return WorldConfig.from_mapping(cfg.world), PerceptConfig.from_mapping(cfg.rl.percept), learner, budget


def load_rl_model(path: str | Path) -> RLModel:
    """Rebuild the trained networks from an rl checkpoint and its config alone."""
    payload = load_checkpoint(path, PHASE)
    require_sections(payload, "world", "rl")
    world, percept, learner, _ = build_configs(payload["config"])
    encoder = PerceptEncoder(world, percept)
    network = ActorCritic(encoder.size, inverse_temperature=learner.inverse_temperature)
    try:
        network.load_state_dict(payload["state"]["learner"]["network"])
    except (KeyError, RuntimeError) as error:
        raise DockbotError(f"checkpoint {payload['path']} does not match its config: {error}") from None
    return RLModel(world=world, encoder=encoder, network=network, config=payload["config"])


def greedy_policy(network: ActorCritic) -> Policy:
    """A policy for :func:`dockbot.evaluation.run_episodes` that picks the largest motor drive."""
    return lambda f, generator: network.act(f, greedy=True)[0]


def sampled_policy(network: ActorCritic) -> Policy:
    """A policy that draws the motor unit from Eq. 3 with the network's inverse temperature."""
    return lambda f, generator: network.act(f, generator=generator)[0]
