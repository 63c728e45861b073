"""Gymnasium environments: importing this package registers ``dockbot/Docking-v0``.

Usage: ``import dockbot.envs`` (it registers the id), then
``gymnasium.make("dockbot/Docking-v0", observation="percept")`` (or ``"pose"``, ``"image"``) for one
robot, or ``gymnasium.make_vec("dockbot/Docking-v0", num_envs=64)`` for the natively batched env.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

ENV_ID = "dockbot/Docking-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="dockbot.envs.docking:DockingEnv",
        vector_entry_point="dockbot.envs.vector:DockingVectorEnv",
    )

__all__ = ["ENV_ID"]
