"""The whole network in the loop: camera image -> u -> p (relaxation) -> f with Phi(phi) -> motor units.

:class:`ChainedNetwork` joins the trained eye (a where checkpoint) and the trained motor units (an rl
checkpoint). The rl phase learnt on unit-peak Gaussians placed where the world says (the paper's
shortcut); the eye's relaxed where activity is weaker and in camera layout, so the chain hands the motor
units either a unit-peak Gaussian at the eye's sub-pixel read-out (``where_code="decoded"``) or the relaxed
activity itself, mirrored to the world's layout and scaled to a unit peak (``"relaxed"``).
"""

from __future__ import annotations

from collections.abc import Callable

import torch

from dockbot.eye import Eye, Sighting
from dockbot.networks.actor_critic import ActorCritic
from dockbot.perception import PerceptEncoder, camera_where_to_world, where_code
from dockbot.world.camera import Camera

WHERE_CODES: tuple[str, ...] = ("decoded", "relaxed")

# A perception maps poses (x, y, phi) and a generator to (f, seen): seen False where no orange is seen.
Perception = Callable[
    [torch.Tensor, torch.Tensor, torch.Tensor, torch.Generator | None], tuple[torch.Tensor, torch.Tensor | None]
]


class ChainedNetwork:
    """Eye (what, where, read-out) and motor units as one network from camera images and headings."""

    def __init__(self, eye: Eye, encoder: PerceptEncoder, motor: ActorCritic, where: str = "decoded") -> None:
        """Chain ``eye`` to ``motor`` through ``encoder``'s perceptual code; ``where`` is one of WHERE_CODES."""
        if where not in WHERE_CODES:
            raise ValueError(f"where must be one of {WHERE_CODES}, got {where!r}")
        if tuple(eye.associator.where_shape) != (encoder.world.field_height, encoder.world.field_width):
            raise ValueError(f"the eye's where area {eye.associator.where_shape} is not the world's visual field")
        self.eye, self.encoder, self.motor, self.where_mode = eye, encoder, motor, where

    @torch.no_grad()
    def where(self, images: torch.Tensor) -> tuple[torch.Tensor, Sighting]:
        """The where code in the world's layout ``(B, H, W)`` (zero where no orange is seen), and the sighting."""
        _, trajectory = self.eye.relax(images)
        sighting = self.eye.read(trajectory[-1])
        world = self.encoder.world
        if self.where_mode == "decoded":
            fwd, lat = world.field_height - sighting.row, world.half_width - sighting.col
            where = where_code(fwd, lat, world.field_width, world.field_height, self.encoder.percept.where_sigma)
        else:
            relaxed = camera_where_to_world(trajectory[-1])
            where = relaxed / relaxed.amax((1, 2), keepdim=True).clamp_min(1e-12)
        return where * sighting.found[:, None, None], sighting

    @torch.no_grad()
    def percept(self, images: torch.Tensor, phi: torch.Tensor) -> tuple[torch.Tensor, Sighting]:
        """The perceptual state f of camera images and odometry headings, and the sighting."""
        where, sighting = self.where(images)
        return self.encoder.from_where(where, phi), sighting

    def perception(self, camera: Camera) -> Perception:
        """A perception for :func:`dockbot.evaluation.run_episodes`: render, see, encode."""

        def perceive(x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor,
                     generator: torch.Generator | None) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
            f, sighting = self.percept(camera.render(x, y, phi, generator), phi)
            return f, sighting.found

        return perceive
