"""Running a motor policy in the simulated world: batched episodes from given starts.

Shared by the rl phase's final evaluation, ``deploy.py robot=sim`` and the benchmarks, so every
success rate in dockbot is computed the same way.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import torch

from dockbot.errors import DockbotError
from dockbot.perception import PerceptEncoder
from dockbot.runtime.pilot import Percept
from dockbot.runtime.tracking import BACKWARD  # the move a robot that has not seen the orange yet searches with
from dockbot.world.docking import OUTCOME_NAMES, DockingWorld, Outcome, WorldConfig, classify, docked_in_view

# How an episode can end besides the world's outcomes: no move of the world stops a robot, its driver
# does, when the eye has seen no orange for too long (perceive=...); and where the robot's perception
# judges docking (dock_margin=...), it can close the gripper on a pose the world does not call docked.
STOPPED, FALSE_DOCK = len(Outcome), len(Outcome) + 1
EPISODE_OUTCOMES: tuple[str, ...] = (*OUTCOME_NAMES, "stopped", "false_dock")  # outcome k: EPISODE_OUTCOMES[k - 1]

# A policy maps (f, generator) to the chosen motor unit of every robot.
Policy = Callable[[torch.Tensor, torch.Generator | None], torch.Tensor]


@dataclass
class Episodes:
    """What happened in a batch of episodes; ``path`` holds every pose, ``(steps + 1, B, 3)``."""

    start: torch.Tensor
    outcome: torch.Tensor
    steps: torch.Tensor
    final: torch.Tensor
    path: torch.Tensor | None
    blind_steps: torch.Tensor | None = None  # steps in which the eye saw no orange

    @classmethod
    def cat(cls, batches: list[Episodes]) -> Episodes:
        """The episodes of consecutive batches as one (without paths, which differ in length)."""
        blind = [b.blind_steps for b in batches]
        return cls(
            start=torch.cat([b.start for b in batches]),
            outcome=torch.cat([b.outcome for b in batches]),
            steps=torch.cat([b.steps for b in batches]),
            final=torch.cat([b.final for b in batches]),
            path=None,
            blind_steps=None if any(b is None for b in blind) else torch.cat(blind),
        )

    def summary(self) -> dict:
        """The JSON-ready summary: episodes, success rate, mean steps of docked episodes, outcome counts."""
        tally = EpisodeTally()
        tally.add(self)
        return tally.summary()


@dataclass
class EpisodeTally:
    """The figures of :meth:`Episodes.summary` over batches of episodes, kept as counts (flat in their number)."""

    episodes: int = 0
    docked_steps: int = 0
    blind_steps: int = 0
    outcomes: dict[str, int] = field(default_factory=lambda: dict.fromkeys(EPISODE_OUTCOMES, 0))

    def add(self, episodes: Episodes) -> None:
        """Count a batch of episodes in."""
        docked = episodes.outcome == Outcome.DOCKED
        for index, name in enumerate(EPISODE_OUTCOMES, start=1):
            self.outcomes[name] += int((episodes.outcome == index).sum())
        self.episodes += int(episodes.outcome.numel())
        self.docked_steps += int(episodes.steps[docked].sum())
        self.blind_steps += 0 if episodes.blind_steps is None else int(episodes.blind_steps.sum())

    def summary(self) -> dict:
        """The JSON-ready summary: episodes, success rate, mean steps of docked episodes, outcome counts."""
        docked = self.outcomes["docked"]
        # float32 quotients, as torch's means of the episodes' tensors (exact sums below 2**24) give them
        success = float(torch.tensor(float(docked)) / self.episodes) if self.episodes else math.nan
        mean_steps = float(torch.tensor(float(self.docked_steps)) / docked) if docked else None
        return {
            "episodes": self.episodes,
            "success_rate": round(success, 4),
            "mean_steps_docked": None if mean_steps is None else round(mean_steps, 3),
            "outcomes": dict(self.outcomes),
            "blind_steps": self.blind_steps,
        }


def path_vs_shortest(episodes: Episodes, shortest: torch.Tensor) -> float:
    """Summed steps of the docked episodes over their shortest paths' (``shortest`` < 1: not found).

    NaN when no episode docked.
    """
    docked = (episodes.outcome == Outcome.DOCKED) & (shortest > 0)
    if not docked.any():
        return math.nan
    return float(episodes.steps[docked].sum() / shortest[docked].sum())


@torch.inference_mode()
def run_episodes(
    cfg: WorldConfig,
    encoder: PerceptEncoder,
    policy: Policy,
    starts: torch.Tensor,
    generator: torch.Generator | None = None,
    record_path: bool = False,
    perceive: Callable | None = None,
    keep_blind_steps: int = 0,
    on_action: Callable[[torch.Tensor], None] | None = None,
    search_steps: int = 0,
    dock_margin: float | None = None,
) -> Episodes:
    """Run one episode from each start (``(B, 3)``) until every robot's trial has ended.

    ``perceive(x, y, phi, generator, running) -> (f, seen)`` replaces the paper's shortcut (f from the
    pose); it needs to perceive only the robots still ``running`` (see :data:`dockbot.runtime.pilot.Perception`). A
    robot whose perception sees no orange repeats its last action for up to ``keep_blind_steps`` steps
    (0: none) and then stops: its episode ends as ``stopped``. ``Episodes.blind_steps`` counts them.
    A robot that has not seen the orange yet steps backward for up to ``search_steps`` steps first (close to
    the gripper the orange lies below the camera's view; a step back brings it in).
    ``on_action(action)`` hears every step's actions ``(B,)`` before the move (a perception's tracker).

    ``dock_margin=None``: the world says when a robot has docked (the paper's trials). A number: the robot
    says so, as a real robot's driver does (:class:`dockbot.robots.controller.DockingController`): it stops
    where its perception puts a fresh target inside the window by that margin
    (:func:`~dockbot.world.docking.docked_in_view`), docked if the world agrees and ``false_dock`` if not,
    and a pose the world calls docked ends nothing by itself. This needs a perception that gives positions.
    """
    world = DockingWorld(cfg, starts.shape[0], torch.Generator().manual_seed(0))
    world.set_poses(starts[:, 0], starts[:, 1], starts[:, 2])
    outcome = torch.zeros(starts.shape[0], dtype=torch.int64)
    steps = torch.zeros_like(outcome)
    blind_steps, blind_run = torch.zeros_like(outcome), torch.zeros_like(outcome)
    last_action = torch.full_like(outcome, -1)
    seen_once = torch.zeros_like(outcome, dtype=torch.bool)
    final = starts.clone().float()
    poses = [final.clone()] if record_path else []
    running = torch.ones_like(outcome, dtype=torch.bool)
    while running.any():
        if perceive is None:
            f, seen = encoder.from_pose(world.x, world.y, world.phi), None
        else:
            percept = perceive(world.x, world.y, world.phi, generator, running)
            f, seen = percept.f, percept.seen
            if dock_margin is not None:
                _end_perceived_docks(cfg, world, percept, dock_margin, running, outcome, steps, final)
        action = policy(f, generator)
        if seen is not None:
            blind_run = torch.where(seen, 0, blind_run + 1)
            blind_steps += (running & ~seen).long()
            seen_once |= seen
            keep = ~seen & (blind_run <= keep_blind_steps) & (last_action >= 0)
            search = ~seen_once & (blind_run <= search_steps)
            action = torch.where(search, BACKWARD, torch.where(keep, last_action, action))
            stop = running & ~seen & ~keep & ~search  # stops where it is, before this step's move
            here = torch.stack([world.x, world.y, world.phi], dim=1)
            outcome[stop], steps[stop], final[stop] = STOPPED, world.steps[stop], here[stop]
            running &= ~stop
            last_action = torch.where(seen, action, last_action)
        if on_action is not None:
            on_action(torch.where(running, action, -1))
        _, step_outcome = world.step(action)
        if dock_margin is not None:  # the robot, not the world, says it has docked; a docked pose runs out too
            out_of_steps = (step_outcome == Outcome.DOCKED) & (world.steps >= cfg.max_steps)
            step_outcome = torch.where(out_of_steps, int(Outcome.TIMEOUT), step_outcome)
            step_outcome = torch.where(step_outcome == Outcome.DOCKED, int(Outcome.RUNNING), step_outcome)
        now = torch.stack([world.x, world.y, world.phi], dim=1)
        ended = running & (step_outcome != Outcome.RUNNING)
        outcome[ended], steps[ended], final[ended] = step_outcome[ended], world.steps[ended], now[ended]
        if record_path:
            poses.append(torch.where(running[:, None], now, poses[-1]))
        running &= ~ended
    path = torch.stack(poses) if record_path else None
    return Episodes(start=starts, outcome=outcome, steps=steps, final=final, path=path, blind_steps=blind_steps)


def _end_perceived_docks(cfg: WorldConfig, world: DockingWorld, percept: Percept, margin: float,
                         running: torch.Tensor, outcome: torch.Tensor, steps: torch.Tensor,
                         final: torch.Tensor) -> None:  # fmt: skip
    """End (in place) the running robots whose perception says docked: docked if the world agrees, else false."""
    if percept.fwd is None or percept.lat is None or percept.fresh is None:
        raise DockbotError("docking judged by perception (dock_margin) needs a perception that gives the "
                           "target's position (perception=vision)")  # fmt: skip
    judged = running & percept.fresh & docked_in_view(cfg, percept.fwd, percept.lat, world.phi, margin)
    truly = classify(cfg, world.x, world.y, world.phi) == Outcome.DOCKED
    here = torch.stack([world.x, world.y, world.phi], dim=1)
    outcome[judged] = torch.where(truly, int(Outcome.DOCKED), FALSE_DOCK)[judged]
    steps[judged], final[judged] = world.steps[judged], here[judged]
    running &= ~judged
