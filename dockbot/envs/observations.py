"""What a docking environment shows its agent: one observation mode, computed for a batch of poses.

Shared by the single and the vector environment, so both see exactly the same arrays. The modes:

- ``"percept"``: the perceptual state f = p ⊗ Φ of Eq. 2 with the paper's shortcut (a Gaussian placed
  on the where area at the orange's true position), ``(heading cells, rows, cols)`` in [0, 1];
- ``"pose"``: ``(x, y, phi)`` in the world's units (pixels of the visual field, radians);
- ``"image"``: the simulated camera's RGB image ``(3, rows, cols)`` in [0, 1], as the eye gets it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch
from gymnasium import spaces

from dockbot.errors import DockbotError
from dockbot.perception import PerceptConfig, PerceptEncoder
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.docking import WorldConfig

OBSERVATIONS: tuple[str, ...] = ("percept", "pose", "image")


# The keywords that set up the task, besides render_mode: DockingEnv's, and DockingVectorEnv's beside num_envs.
TASK_KEYWORDS = ("observation", "world", "percept", "camera")


def world_config(world: WorldConfig | Mapping[str, Any] | None) -> WorldConfig:
    """A :class:`WorldConfig` from itself, a mapping of ``world`` keys, or ``None`` (the paper's world)."""
    return world if isinstance(world, WorldConfig) else WorldConfig.from_mapping(dict(world or {}))


class Observer:
    """Computes one observation mode for batched poses; ``space`` is the single-robot observation space."""

    def __init__(
        self,
        mode: str,
        world: WorldConfig,
        percept: PerceptConfig | Mapping[str, Any] | None = None,
        camera: CameraConfig | Mapping[str, Any] | None = None,
    ) -> None:
        """Check the mode and build what it needs (the percept encoder, or the camera's renderer)."""
        if mode not in OBSERVATIONS:
            raise DockbotError(f"observation must be one of {OBSERVATIONS}, got {mode!r}")
        self.mode, self.world = mode, world
        if not isinstance(percept, PerceptConfig):
            percept = PerceptConfig.from_mapping(dict(percept or {}))
        self.encoder = PerceptEncoder(world, percept)
        self.camera = None
        if mode == "image":
            config = camera if isinstance(camera, CameraConfig) else CameraConfig.from_mapping(dict(camera or {}))
            self.camera = Camera(config, world)
        rows, cols = world.field_height, world.field_width
        if mode == "percept":
            self.space = spaces.Box(0.0, 1.0, self.encoder.shape, dtype=np.float32)
        elif mode == "image":
            self.space = spaces.Box(0.0, 1.0, (3, rows, cols), dtype=np.float32)
        else:
            self.space = spaces.Box(-np.inf, np.inf, (3,), dtype=np.float32)

    @torch.no_grad()
    def __call__(
        self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor, generator: torch.Generator | None = None
    ) -> np.ndarray:
        """Observations of robots at poses ``(B,)`` each, ``(B, *space.shape)`` float32.

        ``generator`` draws the camera's lighting and noise, where the camera config has any.
        """
        if self.mode == "percept":
            observation = self.encoder.from_pose(x, y, phi).reshape(-1, *self.encoder.shape)
        elif self.mode == "image":
            observation = self.camera.render(x, y, phi, generator)
        else:
            observation = torch.stack([x, y, phi], dim=1)
        return observation.to(torch.float32).numpy()
