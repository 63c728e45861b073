"""Keeping the orange in mind when the eye loses it for a moment: dead reckoning with the robot's own moves.

A glare, a hard patch of texture or motion blur can hide the orange from the eye for a frame. The robot
still knows how it moved since it last saw it: each motor unit is one move of Eq. 1. A
:class:`TargetTracker` keeps the last sighting's floor position ``(fwd, lat)`` in the robot's frame and
moves it with every move the robot makes (forward and backward shift ``fwd`` by the step length; a turn
by ``dphi`` rotates the point by ``-dphi``). For up to ``max_steps`` decisions in a row without a
sighting it hands on that prediction as the perceived target; after that it knows nothing, and the
robot stops. A new sighting always replaces the prediction. The tracker knows the world's move sizes, not
the world's state, so the same code serves the simulator and a real robot.
"""

from __future__ import annotations

import torch

from dockbot.world.docking import WorldConfig

# The motor units' moves (Section 2.3.1): forward, backward, turn left, turn right.
FORWARD, BACKWARD, LEFT, RIGHT = range(4)


class TargetTracker:
    """The perceived target of ``batch`` robots, predicted from their moves while the eye does not see it."""

    def __init__(self, world: WorldConfig, batch: int, max_steps: int) -> None:
        """Track ``batch`` robots of ``world``; ``max_steps`` blind decisions at most (0: no tracking)."""
        if max_steps < 0:
            raise ValueError(f"max_steps must be >= 0, got {max_steps}")
        self.world, self.max_steps = world, max_steps
        self.fwd = torch.full((batch,), float("nan"))
        self.lat = torch.full((batch,), float("nan"))
        self.age = torch.full((batch,), max_steps + 1, dtype=torch.int64)  # decisions since the last sighting
        self.tracked_steps = 0  # moves decided on a prediction, over all robots

    def observe(self, found: torch.Tensor, fwd: torch.Tensor,
                lat: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:  # fmt: skip
        """The target to act on: the sighting where ``found``, else the prediction; and whether it is known."""
        if found.shape != self.fwd.shape:
            raise ValueError(f"the tracker follows {self.fwd.shape[0]} robots, got sightings of {found.shape[0]}")
        self.fwd = torch.where(found, fwd, self.fwd)
        self.lat = torch.where(found, lat, self.lat)
        self.age = torch.where(found, 0, self.age + 1)
        known = found | (self.age <= self.max_steps)
        return self.fwd.clone(), self.lat.clone(), known

    def moved(self, action: torch.Tensor) -> None:
        """Move the remembered targets by each robot's move (``action`` ``(B,)``: a motor unit, -1 for none)."""
        predicted = (self.age > 0) & (self.age <= self.max_steps)
        self.tracked_steps += int(((action >= 0) & predicted).sum())  # robots that stopped do not count
        world = self.world
        step = world.speed * world.dt
        self.fwd = self.fwd - step * (action == FORWARD) + step * (action == BACKWARD)
        dphi = world.turn_rate * world.dt * ((action == LEFT).float() - (action == RIGHT).float())
        cos, sin = torch.cos(dphi), torch.sin(dphi)
        self.fwd, self.lat = self.fwd * cos + self.lat * sin, self.lat * cos - self.fwd * sin
