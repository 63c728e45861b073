"""Stable-Baselines3 on the batched docking env (the optional extra ``[baselines]``).

SB3 has its own vector-env API, so :class:`SB3DockingVecEnv` adapts :class:`DockingVectorEnv` to it:
one batched world instead of ``DummyVecEnv`` over N Python environments. Finished episodes restart in
the same step, which is SB3's convention too; the finished episode's last observation goes to
``info["terminal_observation"]`` and a timeout is marked ``info["TimeLimit.truncated"]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from dockbot.envs.vector import DockingVectorEnv
from dockbot.errors import DockbotError

try:
    from stable_baselines3.common.vec_env import VecEnv
except ImportError as error:  # pragma: no cover - depends on the extra
    raise DockbotError(
        "Stable-Baselines3 is not installed: pip install -e '.[baselines]' (the optional baselines extra)"
    ) from error


class SB3DockingVecEnv(VecEnv):
    """``DockingVectorEnv`` with SB3's ``VecEnv`` interface; wrap it in ``VecMonitor`` for episode stats."""

    def __init__(self, env: DockingVectorEnv) -> None:
        self.env = env  # before VecEnv's constructor, which reads render_mode through get_attr
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        """Restart every robot; a seed set with :meth:`seed` (SB3 gives robot i seed + i) applies once."""
        if any(self._options):
            raise DockbotError(f"the batched docking env takes no reset options, got {self._options}")
        observation, _ = self.env.reset(seed=self._seeds[0])
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return observation

    def step_async(self, actions: np.ndarray) -> None:
        """Keep the actions for :meth:`step_wait`."""
        self._actions = np.asarray(actions).reshape(self.num_envs)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """Step the batched world with the kept actions."""
        observation, reward, terminated, truncated, info = self.env.step(self._actions)
        done = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for index in np.flatnonzero(done):
            infos[index] = {"terminal_observation": info["final_obs"][index],
                            "TimeLimit.truncated": bool(truncated[index] and not terminated[index]),
                            "outcome": str(info["final_info"]["outcome"][index])}  # fmt: skip
        return observation, reward.astype(np.float32), done, infos

    def close(self) -> None:
        """Close the batched env."""
        self.env.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The batched env's attribute, once per robot asked for (they share one env)."""
        return [getattr(self.env, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Robots share one env, so an attribute can only be set for all of them."""
        if len(list(self._get_indices(indices))) != self.num_envs:
            raise DockbotError("the batched docking env's robots share their attributes; set them for all")
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        """Call a method of the batched env once; its result is repeated per robot asked for."""
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> Sequence[bool]:
        """No robot's env is wrapped: there is one batched env and no per-robot Gymnasium wrapper."""
        return [False for _ in self._get_indices(indices)]
