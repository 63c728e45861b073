"""A natively batched ``dockbot/Docking-v0``: N robots stepped as one torch batch.

``gymnasium.make_vec("dockbot/Docking-v0", num_envs=N)`` builds it (the registered vector entry point).
It steps all robots with one call of the world's batched physics instead of N Python environments, so
it is the fast way to feed a baseline. Finished episodes restart in the same step (Gymnasium's
``SAME_STEP`` autoreset): the returned observation is the new episode's first, and the finished one's
last observation and info are in ``info["final_obs"]`` and ``info["final_info"]`` (masks ``_final_obs``,
``_final_info``). ``info["outcome"]`` says how each robot's step ended; ``info["steps"]`` and
``info["pose"]`` describe each robot as it is now, in its new episode if it restarted.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from dockbot.envs.docking import TERMINAL, torch_generator
from dockbot.envs.observations import TASK_KEYWORDS, Observer, world_config
from dockbot.errors import DockbotError
from dockbot.world.docking import ACTION_NAMES, OUTCOME_NAMES, DockingWorld, Outcome

_OUTCOME_LABELS = np.array(["running", *OUTCOME_NAMES])
_TERMINAL = torch.tensor([int(kind) for kind in TERMINAL])


class DockingVectorEnv(VectorEnv):
    """``num_envs`` robots in one batched world.

    ``task`` are :class:`DockingEnv`'s keywords (``observation``, ``world``, ``percept``, ``camera``), with its
    defaults; it does not render.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 16, render_mode: str | None = None, **task: Any) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise DockbotError(f"num_envs must be a whole number >= 1, got {num_envs!r}")
        if render_mode is not None:
            raise DockbotError("the batched docking env does not render; gymnasium.make gives render_mode='rgb_array'")
        unknown = sorted(set(task) - set(TASK_KEYWORDS))
        if unknown:
            raise DockbotError(f"the batched docking env takes num_envs and {list(TASK_KEYWORDS)}, got {unknown}")
        self.num_envs, self.render_mode = num_envs, None
        self.world_cfg = world_config(task.get("world"))
        self.observer = Observer(task.get("observation", "percept"), self.world_cfg, task.get("percept"),
                                 task.get("camera"))  # fmt: skip
        self.single_observation_space = self.observer.space
        self.single_action_space = spaces.Discrete(len(ACTION_NAMES))
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._world: DockingWorld | None = None
        self._generator: torch.Generator | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Put every robot at a fresh random start; ``seed`` (one int) fixes all of them and what follows."""
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int | np.integer)):
            raise DockbotError(f"the batched docking env takes one int seed for all robots, got {seed!r}")
        if options:
            raise DockbotError(f"the batched docking env takes no reset options, got {sorted(options)}")
        super().reset(seed=None if seed is None else int(seed))
        self._generator = torch_generator(self.np_random)
        self._world = DockingWorld(self.world_cfg, self.num_envs, self._generator)
        return self._observe(), self._info(torch.zeros(self.num_envs, dtype=torch.int64))

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Move every robot by its motor unit; finished episodes restart at once (``SAME_STEP``)."""
        if self._world is None:
            raise DockbotError("call reset() before step()")
        actions = np.asarray(actions)
        integral = np.issubdtype(actions.dtype, np.integer)
        if (
            actions.shape != (self.num_envs,)
            or not integral
            or not self.action_space.contains(actions.astype(np.int64))
        ):
            raise DockbotError(
                f"actions must be {self.num_envs} motor units in 0..{len(ACTION_NAMES) - 1}, got {actions!r}"
            )
        world = self._world
        reward, outcome = world.step(torch.as_tensor(actions, dtype=torch.int64))
        terminated = torch.isin(outcome, _TERMINAL)
        truncated = outcome == Outcome.TIMEOUT
        done = terminated | truncated
        info = self._info(outcome)
        if done.any():
            final = self._observe()
            final_obs = np.full(self.num_envs, None, dtype=object)
            for index in torch.nonzero(done).flatten().tolist():
                final_obs[index] = final[index]
            mask = done.numpy()
            final_info = {key: value for key, value in info.items() if not key.startswith("_")}
            final_info |= {f"_{key}": mask for key in list(final_info)}  # only the finished robots have one
            info |= {"final_obs": final_obs, "_final_obs": mask, "final_info": final_info, "_final_info": mask}
            world.restart(done)
            info |= {"steps": world.steps.numpy().copy(), "pose": self._poses()}
        return (self._observe(), reward.numpy().astype(np.float64), terminated.numpy(), truncated.numpy(), info)

    def _poses(self) -> np.ndarray:
        world = self._world
        return torch.stack([world.x, world.y, world.phi], dim=1).numpy().copy()

    def _observe(self) -> np.ndarray:
        world = self._world
        return self.observer(world.x, world.y, world.phi, self._generator)

    def _info(self, outcome: torch.Tensor) -> dict[str, Any]:
        every = np.ones(self.num_envs, dtype=bool)
        return {"outcome": _OUTCOME_LABELS[outcome.numpy()], "_outcome": every,
                "steps": self._world.steps.numpy().copy(), "_steps": every,
                "pose": self._poses(), "_pose": every}  # fmt: skip
