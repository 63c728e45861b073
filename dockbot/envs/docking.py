"""``dockbot/Docking-v0``: the paper's docking task as a Gymnasium environment (one robot).

The physics is :class:`dockbot.world.docking.DockingWorld` with one robot: Eq. 1 moves it, and the
world's outcome ends the episode. Rewards are the paper's (``world.reward_docked``, ``reward_hit``,
``reward_lost``; 0 otherwise). Docking, hitting the table and losing the orange from view terminate an
episode; ``world.max_steps`` truncates it. All randomness (the start pose, the camera's lighting and
noise) comes from ``reset(seed=...)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces

from dockbot.envs.observations import Observer, world_config
from dockbot.errors import DockbotError
from dockbot.figures import top_view
from dockbot.perception import PerceptConfig
from dockbot.world.camera import CameraConfig
from dockbot.world.docking import (
    ACTION_NAMES,
    OUTCOME_NAMES,
    DockingWorld,
    Outcome,
    WorldConfig,
    classify,
    sample_starts,
)

# Outcomes that end an episode for good; a timeout truncates it instead.
TERMINAL = (Outcome.DOCKED, Outcome.HIT, Outcome.LOST)


def outcome_name(outcome: int) -> str:
    """``"running"`` or the name of a world :class:`Outcome`."""
    return "running" if outcome == Outcome.RUNNING else OUTCOME_NAMES[outcome - 1]


def torch_generator(rng: np.random.Generator) -> torch.Generator:
    """A torch generator seeded from a NumPy one, so one ``reset(seed=...)`` fixes every draw."""
    return torch.Generator().manual_seed(int(rng.integers(2**62)))


class DockingEnv(gym.Env[np.ndarray, np.int64]):
    """One robot docking at the table; actions are the four motor units (forward, backward, left, right).

    Args:
        observation: ``"percept"`` (the 24x16xK f), ``"pose"`` (x, y, phi) or ``"image"`` (the camera).
        world: a :class:`WorldConfig` or a mapping of its keys; ``None``: the paper's world.
        percept: the codes of f (``rl.percept`` keys); ``None``: the paper's seven heading cells.
        camera: the simulated camera (``camera`` keys) for ``observation="image"``; ``None``: its defaults.
        render_mode: ``"rgb_array"`` renders the episode so far as a top view (Fig. 7), or ``None``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        observation: str = "percept",
        world: WorldConfig | Mapping[str, Any] | None = None,
        percept: PerceptConfig | Mapping[str, Any] | None = None,
        camera: CameraConfig | Mapping[str, Any] | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            modes = self.metadata["render_modes"]
            raise DockbotError(f"render_mode must be None or one of {modes}, got {render_mode!r}")
        self.world_cfg = world_config(world)
        self.observer = Observer(observation, self.world_cfg, percept, camera)
        self.observation_space = self.observer.space
        self.action_space = spaces.Discrete(len(ACTION_NAMES))
        self.render_mode = render_mode
        self._world = DockingWorld(self.world_cfg, 1, torch.Generator().manual_seed(0))
        self._generator: torch.Generator | None = None
        self._outcome = Outcome.RUNNING
        self._path: list[list[float]] = []

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode at a random start pose, or at ``options["pose"]`` = (x, y, phi)."""
        super().reset(seed=seed)
        self._generator = torch_generator(self.np_random)
        pose = (options or {}).get("pose")
        if pose is None:
            x, y, phi = sample_starts(self.world_cfg, 1, self._generator)
        else:
            x, y, phi = start_pose(self.world_cfg, pose)
        self._world.set_poses(x, y, phi)
        self._outcome = Outcome.RUNNING
        self._path = [self._pose()]
        return self._observe(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Move by one motor unit (Eq. 1) and say how the move ended."""
        if self._generator is None:
            raise DockbotError("call reset() before step()")
        if self._outcome != Outcome.RUNNING:
            raise DockbotError(f"the episode has ended ({outcome_name(self._outcome)}); call reset()")
        if not self.action_space.contains(action):
            raise DockbotError(f"action must be one of 0..{self.action_space.n - 1} ({ACTION_NAMES}), got {action!r}")
        reward, outcome = self._world.step(torch.tensor([int(action)]))
        self._outcome = Outcome(int(outcome[0]))
        self._path.append(self._pose())
        terminated = self._outcome in TERMINAL
        truncated = self._outcome == Outcome.TIMEOUT
        return self._observe(), float(reward[0]), terminated, truncated, self._info()

    def render(self) -> np.ndarray | None:
        """The episode so far from above (table at the top), ``(H, W, 3)`` uint8; ``None`` without a render mode."""
        if self.render_mode is None:
            return None
        if not self._path:
            raise DockbotError("call reset() before render()")
        return top_view(self.world_cfg, np.asarray(self._path))

    def _pose(self) -> list[float]:
        world = self._world
        return [float(world.x[0]), float(world.y[0]), float(world.phi[0])]

    def _observe(self) -> np.ndarray:
        world = self._world
        return self.observer(world.x, world.y, world.phi, self._generator)[0]

    def _info(self) -> dict[str, Any]:
        return {"outcome": outcome_name(self._outcome), "steps": int(self._world.steps[0]),
                "pose": np.asarray(self._path[-1], dtype=np.float32)}  # fmt: skip


def start_pose(world: WorldConfig, pose: Sequence[float]) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Check a start pose ``(x, y, phi)``: three finite numbers where no trial would already have ended."""
    try:
        values = np.asarray(pose, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        values = np.empty(0)
    if values.shape != (3,) or not (np.isfinite(values) & (np.abs(values) <= np.finfo(np.float32).max)).all():
        raise DockbotError(f"options['pose'] must be three finite float32 numbers (x, y, phi), got {pose!r}")
    x, y, phi = (torch.tensor([v], dtype=torch.float32) for v in values)
    outcome = int(classify(world, x, y, phi)[0])
    if outcome != Outcome.RUNNING:
        raise DockbotError(
            f"options['pose'] {tuple(values)} is not a start pose: there the trial has {outcome_name(outcome)}"
        )
    return x, y, phi
