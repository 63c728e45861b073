"""The whole network in the loop: camera image -> u -> p (relaxation) -> f with Phi(phi) -> motor units.

:class:`ChainedNetwork` joins the trained eye (a where checkpoint) and the trained motor units (an rl
checkpoint). The rl phase learnt on unit-peak Gaussians placed where the world says (the paper's
shortcut); the eye's relaxed where activity is weaker and in camera layout, so the chain hands the motor
units either a unit-peak Gaussian at the eye's sub-pixel read-out (``where_code="decoded"``) or the relaxed
activity itself, mirrored to the world's layout and scaled to a unit peak (``"relaxed"``). The decoded
read-out goes to the floor through the ideal camera (straight down) or a fitted
:class:`~dockbot.runtime.calibration.ReadoutCalibration`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple, Protocol

import torch

from dockbot.networks.actor_critic import ActorCritic
from dockbot.perception import PerceptEncoder, camera_where_to_world, where_code
from dockbot.runtime.calibration import ReadoutCalibration, ideal_readout
from dockbot.runtime.eye import Eye, Sighting
from dockbot.runtime.tracking import TargetTracker
from dockbot.world.camera import Camera

WHERE_CODES: tuple[str, ...] = ("decoded", "relaxed")


class Percept(NamedTuple):
    """What a perception hands on: the perceptual state f, and what a driver judges docking on."""

    f: torch.Tensor  # (B, ...) the motor units' input
    seen: torch.Tensor | None  # (B,) the orange is seen (or tracked); None: the shortcut, which always sees it
    fwd: torch.Tensor | None = None  # (B,) the perceived target (NaN where none is known); None: the shortcut
    lat: torch.Tensor | None = None
    fresh: torch.Tensor | None = None  # (B,) seen in this frame, or one move of dead reckoning from a sighting


# A perception maps poses x, y, phi (B,), a generator and the robots still running (B,) to a Percept; it may
# leave the others' percepts at zero (f) and not seen, since their trials have ended.
Perception = Callable[[torch.Tensor, torch.Tensor, torch.Tensor, torch.Generator | None, torch.Tensor], Percept]


class Recorder(Protocol):
    """Takes what a perception saw of the first ``count`` robots (e.g. :class:`dockbot.movies.FrameRecorder`)."""

    count: int

    def __call__(self, images: torch.Tensor, where: torch.Tensor, seen: torch.Tensor | None) -> None:
        """Record one step: images, where activity in camera layout and seen, robots ``0 .. count - 1`` first.

        ``images`` ``(B', 3, H, W)`` may hold only the robots that were rendered; ``where`` ``(B, H, W)`` and
        ``seen`` ``(B,)`` hold every robot.
        """


class ChainedNetwork:
    """Eye (what, where, read-out) and motor units as one network from camera images and headings."""

    def __init__(self, eye: Eye, encoder: PerceptEncoder, motor: ActorCritic, where: str = "decoded",
                 calibration: ReadoutCalibration | None = None) -> None:  # fmt: skip
        """Chain ``eye`` to ``motor`` through ``encoder``'s perceptual code; ``where`` is one of WHERE_CODES.

        ``calibration`` maps the eye's reading to the floor (decoded code only); None: the ideal camera.
        """
        if where not in WHERE_CODES:
            raise ValueError(f"where must be one of {WHERE_CODES}, got {where!r}")
        if calibration is not None and where != "decoded":
            raise ValueError("a read-out calibration applies to where='decoded' only")
        if tuple(eye.associator.where_shape) != (encoder.world.field_height, encoder.world.field_width):
            raise ValueError(f"the eye's where area {eye.associator.where_shape} is not the world's visual field")
        self.eye, self.encoder, self.motor, self.where_mode = eye, encoder, motor, where
        self.calibration = calibration

    @torch.no_grad()
    def where(self, images: torch.Tensor) -> tuple[torch.Tensor, Sighting]:
        """The where code in the world's layout ``(B, H, W)`` (zero where no orange is seen), and the sighting."""
        where, sighting, _ = self.look(images)
        return where, sighting

    def floor_position(self, sighting: Sighting) -> tuple[torch.Tensor, torch.Tensor]:
        """Where the eye's readings are in the visual field, ``(fwd, lat)``: by the calibration or the ideal camera."""
        if self.calibration is not None:
            return self.calibration.view(sighting.col, sighting.row)
        world = self.encoder.world
        return ideal_readout(sighting.col, sighting.row, world.field_width, world.field_height)

    @torch.no_grad()
    def look(self, images: torch.Tensor) -> tuple[torch.Tensor, Sighting, torch.Tensor]:
        """:meth:`where`, and the eye's relaxed where activity in camera layout ``(B, H, W)`` (for pictures)."""
        _, trajectory = self.eye.relax(images)
        relaxed = trajectory[-1]
        sighting = self.eye.read(relaxed)
        world = self.encoder.world
        if self.where_mode == "decoded":
            fwd, lat = self.floor_position(sighting)
            where = where_code(fwd, lat, world.field_width, world.field_height, self.encoder.percept.where_sigma)
        else:
            mirrored = camera_where_to_world(relaxed)
            where = mirrored / mirrored.amax((1, 2), keepdim=True).clamp_min(1e-12)
        return where * sighting.found[:, None, None], sighting, relaxed

    @torch.no_grad()
    def percept(self, images: torch.Tensor, phi: torch.Tensor) -> tuple[torch.Tensor, Sighting]:
        """The perceptual state f of camera images and odometry headings, and the sighting."""
        where, sighting = self.where(images)
        return self.encoder.from_where(where, phi), sighting

    def tracked_where(self, sighting: Sighting, tracker: TargetTracker) -> tuple[torch.Tensor, torch.Tensor]:
        """The decoded where code of the sighting, or of the tracker's prediction where the eye saw nothing.

        Returns the code ``(B, H, W)`` (zero where the target is not known) and whether it is known ``(B,)``.
        """
        if self.where_mode != "decoded":
            raise ValueError("tracking the target needs where='decoded' (a position to move with the robot)")
        fwd, lat, known = tracker.observe(sighting.found, *self.floor_position(sighting))
        world = self.encoder.world
        where = where_code(fwd, lat, world.field_width, world.field_height, self.encoder.percept.where_sigma)
        return torch.nan_to_num(where) * known[:, None, None], known

    def perception(self, camera: Camera, record: Recorder | None = None,
                   tracker: TargetTracker | None = None) -> Perception:  # fmt: skip
        """A perception for :func:`dockbot.evaluation.run_episodes`: render, see, encode (and ``record``).

        With a ``tracker`` (which must hear every action: ``run_episodes(on_action=tracker.moved)``), a frame
        without a sighting is perceived as the tracker's prediction while it has one. Only the ``active``
        robots' cameras are rendered and seen, and those a ``record`` keeps (its movies show them to the end).
        """

        @torch.no_grad()
        def perceive(x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor, generator: torch.Generator | None,
                     active: torch.Tensor) -> Percept:  # fmt: skip
            if record is not None:
                active = active.clone()
                active[: record.count] = True
            images = camera.render(x[active], y[active], phi[active], generator)
            where, sighting, relaxed = _spread(active, *self.look(images))
            if record is not None:
                record(images, relaxed, sighting.found)
            if tracker is None:
                fwd, lat = self.floor_position(sighting)
                nan = torch.full_like(fwd, float("nan"))
                fwd, lat = torch.where(sighting.found, fwd, nan), torch.where(sighting.found, lat, nan)
                return Percept(self.encoder.from_where(where, phi), sighting.found, fwd, lat, sighting.found)
            where, known = self.tracked_where(sighting, tracker)
            fresh = known & (tracker.age <= 1)
            return Percept(self.encoder.from_where(where, phi), known, tracker.fwd.clone(), tracker.lat.clone(), fresh)

        return perceive


def oracle_perception(encoder: PerceptEncoder, camera: Camera, record: Recorder) -> Perception:
    """The paper's shortcut (f from the pose) that also renders and records what the camera would see.

    For movies of oracle runs: the recorded where activity is the shortcut's Gaussian in camera layout.
    """

    @torch.no_grad()
    def perceive(x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor, generator: torch.Generator | None,
                 active: torch.Tensor) -> Percept:  # fmt: skip
        where = encoder.where_from_pose(x, y, phi)
        record(camera.render(x, y, phi, generator), camera_where_to_world(where), None)
        return Percept(encoder.from_where(where, phi), None)

    return perceive


def _spread(active: torch.Tensor, where: torch.Tensor, sighting: Sighting,
            relaxed: torch.Tensor) -> tuple[torch.Tensor, Sighting, torch.Tensor]:  # fmt: skip
    """The active robots' where codes, sightings and relaxed activity laid out over the whole batch.

    The others see nothing: zero codes, ``found`` false.
    """
    if bool(active.all()):
        return where, sighting, relaxed

    def full(part: torch.Tensor) -> torch.Tensor:
        out = part.new_zeros((active.shape[0], *part.shape[1:]))
        out[active] = part
        return out

    spread = Sighting(full(sighting.found), full(sighting.col), full(sighting.row), full(sighting.strength))
    return full(where), spread, full(relaxed)
