"""The where phase's visual world: far more scenes than a few photos, with nothing downloaded.

A :class:`SceneMix` draws each image of a batch from one of three sources:

- **photo crops** of its photos at several scales, flipped at random and, for a share, colour-shuffled
  (the RGB channels permuted, each channel's gain and the contrast jittered): a blue sky becomes an
  orange one, so the eye cannot take "orange-ish surroundings" for the orange;
- **dead-leaves scenes**: occluding discs and boxes with a power law of sizes (the classic procedural
  model of natural-image statistics), coloured with pixels of the photos;
- **camera frames**: the simulated camera (:class:`dockbot.world.camera.Camera`) at random poses, its table
  and floor textured with the photos at a random contrast, tilt and texture scale, the orange at the
  target on the table edge (as the robot will see it).

Onto a share of the images it paints **hard negatives** first: orange-coloured objects of other shapes
(bars, long ellipses, blobs too big for an orange), red and yellow shaded discs, bright highlights and
strong edges. Then the orange (:class:`~dockbot.data.orange.OrangeCompositor`'s random looks) on top, and
last a random lighting gain and gradient and sensor noise. All randomness comes from the caller's
generator, so a seed gives the same scenes. The sources see only the photos they are given: the where
phase gives them its training photos, and its validation photos for the "no orange" threshold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import torch
import torch.nn.functional as F

from dockbot.config import build_section
from dockbot.data.orange import OrangeCompositor, Oranges, hsv_to_rgb, paint_orange
from dockbot.data.photos import PhotoSet
from dockbot.errors import DockbotError
from dockbot.world.camera import Camera, CameraConfig, image_position, image_to_view
from dockbot.world.docking import WorldConfig

NEGATIVE_KINDS: tuple[str, ...] = ("bar", "ellipse", "blob", "red_disc", "yellow_disc", "highlight", "edge")


@dataclass(frozen=True)
class SceneConfig:
    """``where.scenes``: the mix of sources and what is painted on them (module docstring)."""

    leaves_share: float = 0.25  # share of each batch that is dead-leaves scenes
    camera_share: float = 0.25  # share that is simulated camera frames (the rest: photo crops)
    photo_scales: tuple[float, ...] = (0.5, 1.0, 2.0)  # photo crops are drawn from the photos rescaled by these factors
    flip: bool = True  # photo crops and leaves flipped left-right and up-down at random
    colour_shuffle: float = 0.5  # share of photo crops and leaves with permuted, jittered colour channels
    negatives_share: float = 0.5  # share of images that get one or two hard negatives
    gain: tuple[float, float] = (0.6, 1.3)  # lighting gain drawn per image
    gradient: float = 0.4  # up to this much brighter on one side than the other
    noise: float = 0.04  # sensor noise: a std drawn per image from [0, noise]
    max_tilt: float = 0.5  # camera frames: perspective drawn from [0, max_tilt] per batch

    @classmethod
    def from_mapping(cls, values: Any) -> SceneConfig:
        """Build from ``where.scenes``, checking the values."""
        config = build_section(cls, values, "where.scenes")
        shares = (config.leaves_share, config.camera_share, config.colour_shuffle, config.negatives_share)
        if not all(0 <= s <= 1 for s in shares) or config.leaves_share + config.camera_share > 1:
            raise DockbotError("where.scenes shares must be in [0, 1], leaves_share + camera_share at most 1")
        if not config.photo_scales or not all(isinstance(s, int | float) and s > 0 for s in config.photo_scales):
            raise DockbotError(f"where.scenes.photo_scales must be positive numbers, got {config.photo_scales}")
        low, high = config.gain if len(config.gain) == 2 else (-1, -1)
        if not 0 < low <= high:
            raise DockbotError(f"where.scenes.gain must be a [low, high] pair with 0 < low <= high, got {config.gain}")
        if config.gradient < 0 or config.noise < 0 or not 0 <= config.max_tilt < 1:
            raise DockbotError("where.scenes.gradient and noise must be >= 0, max_tilt in [0, 1)")
        return config


def _uniform(count: int, low: float, high: float, generator: torch.Generator) -> torch.Tensor:
    return low + (high - low) * torch.rand(count, generator=generator)


def shuffle_colours(images: torch.Tensor, share: float, generator: torch.Generator) -> torch.Tensor:
    """A ``share`` of the images with their RGB channels permuted and each channel's gain and the contrast jittered."""
    batch = images.shape[0]
    chosen = torch.rand(batch, generator=generator) < share
    order = torch.argsort(torch.rand(batch, 3, generator=generator), dim=1)
    order[~chosen] = torch.arange(3)
    shuffled = images.gather(1, order[:, :, None, None].expand_as(images))
    gains = torch.where(chosen[:, None], _uniform(batch * 3, 0.75, 1.25, generator).reshape(batch, 3), 1.0)
    contrast = torch.where(chosen, _uniform(batch, 0.6, 1.6, generator), 1.0)[:, None, None, None]
    mean = shuffled.mean((1, 2, 3), keepdim=True)
    jittered = (mean + contrast * (shuffled * gains[:, :, None, None] - mean)).clamp(0.0, 1.0)
    return torch.where(chosen[:, None, None, None], jittered, images)


def flip(images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """Each image flipped left-right and up-down, each with probability 1/2."""
    lr, ud = (torch.rand(images.shape[0], 1, 1, 1, generator=generator) < 0.5 for _ in range(2))
    images = torch.where(lr, images.flip(3), images)
    return torch.where(ud, images.flip(2), images)


def dead_leaves(count: int, height: int, width: int, palette: torch.Tensor, generator: torch.Generator,
                leaves: int = 40, sizes: tuple[float, float] = (0.7, 24.0)) -> torch.Tensor:  # fmt: skip
    """``count`` dead-leaves images ``(count, 3, height, width)``: occluding discs and boxes, sizes ~ r^-3.

    ``palette`` ``(N, 3)`` gives the leaves' colours. The first leaf covers everything (no empty gaps);
    each later one is painted over those before it, with an anti-aliased rim.
    """
    ys = torch.arange(height, dtype=torch.float32)[None, :, None] + 0.5
    xs = torch.arange(width, dtype=torch.float32)[None, None, :] + 0.5
    low, high = sizes
    image = palette[torch.randint(len(palette), (count,), generator=generator)][:, :, None, None].expand(
        count, 3, height, width
    )
    for _ in range(leaves):
        u = torch.rand(count, generator=generator)
        size = (low**-2 - u * (low**-2 - high**-2)) ** -0.5  # inverse CDF of p(r) ~ r^-3 on [low, high]
        col, row = _uniform(count, -2, width + 2, generator), _uniform(count, -2, height + 2, generator)
        colour = palette[torch.randint(len(palette), (count,), generator=generator)]
        box = torch.rand(count, generator=generator) < 0.5
        dx, dy = xs - col[:, None, None], ys - row[:, None, None]
        radius = size[:, None, None]
        disc = (radius - torch.sqrt(dx**2 + dy**2) + 0.5).clamp(0, 1)
        square = (radius - dx.abs() + 0.5).clamp(0, 1) * (radius * 0.6 - dy.abs() + 0.5).clamp(0, 1)
        alpha = torch.where(box[:, None, None], square, disc)[:, None]
        image = image * (1 - alpha) + colour[:, :, None, None] * alpha
    return image


def _shape_alpha(kind: torch.Tensor, dx: torch.Tensor, dy: torch.Tensor, half_long: torch.Tensor,
                 half_short: torch.Tensor, angle: torch.Tensor) -> torch.Tensor:  # fmt: skip
    """Anti-aliased coverage ``(B, H, W)`` of rotated boxes (kind 0) or ellipses (kind 1) around (dx, dy) = 0."""
    c, s = torch.cos(angle)[:, None, None], torch.sin(angle)[:, None, None]
    u, v = dx * c + dy * s, -dx * s + dy * c
    a, b = half_long[:, None, None], half_short[:, None, None]
    box = (a - u.abs() + 0.5).clamp(0, 1) * (b - v.abs() + 0.5).clamp(0, 1)
    # The ellipse's signed distance to first order, (1 - rho) / |grad rho|, so its rim is one pixel wide everywhere.
    rho = torch.sqrt((u / a) ** 2 + (v / b) ** 2).clamp_min(1e-6)
    gradient = torch.sqrt((u / a**2) ** 2 + (v / b**2) ** 2) / rho
    ellipse = ((1 - rho) / gradient.clamp_min(1e-6) + 0.5).clamp(0, 1)
    return torch.where(kind[:, None, None] == 0, box, ellipse)


def paint_negatives(images: torch.Tensor, oranges: Oranges, share: float, hue_range: tuple[float, float],
                    generator: torch.Generator) -> torch.Tensor:  # fmt: skip
    """A ``share`` of the images with one hard negative (a quarter of those two), away from the orange.

    Kinds (:data:`NEGATIVE_KINDS`, equally likely): an orange-hued box or bar of any aspect; an orange-hued
    ellipse at least 1.6 times longer than wide; an orange-hued blob too big for an orange (radius 5.5-9
    px); a shaded red (hue -10..6 deg) or yellow (50..65) disc of an orange's size; a small bright
    highlight; a strong straight edge (a half-plane of another colour). Small ones are placed at least
    their size plus 1.5 px from a present orange's rim; the orange is painted after them, on top.
    """
    batch, _, height, width = images.shape
    ys = torch.arange(height, dtype=torch.float32)[None, :, None] + 0.5
    xs = torch.arange(width, dtype=torch.float32)[None, None, :] + 0.5
    passes = (torch.rand(batch, generator=generator) < share).float()
    passes = passes + (passes > 0) * (torch.rand(batch, generator=generator) < 0.25)
    for number in range(2):
        todo = passes > number
        kind = torch.randint(len(NEGATIVE_KINDS), (batch,), generator=generator)
        hue = _uniform(batch, hue_range[0] - 4, hue_range[1] + 4, generator)
        hue = torch.where(kind == 3, _uniform(batch, -10, 6, generator), hue)
        hue = torch.where(kind == 4, _uniform(batch, 50, 65, generator), hue)
        rgb = hsv_to_rgb(hue % 360, _uniform(batch, 0.6, 1.0, generator), _uniform(batch, 0.55, 1.0, generator))
        # Boxes of any aspect (squares too), ellipses at least 1.6 times longer than wide, blobs too big.
        half_long = torch.where(kind == 2, _uniform(batch, 5.5, 9, generator), _uniform(batch, 1.2, 7, generator))
        half_short = half_long * torch.where(kind == 0, _uniform(batch, 0.15, 1.0, generator),
                                             _uniform(batch, 0.15, 1 / 1.6, generator))  # fmt: skip
        half_short = torch.where(kind == 2, half_long, half_short.clamp(0.5, 3.0))
        disc_radius = _uniform(batch, 1.4, 2.6, generator)
        half_long = torch.where((kind == 3) | (kind == 4), disc_radius, half_long)
        half_long = torch.where(kind == 5, _uniform(batch, 0.6, 1.3, generator), half_long)
        # How far a shape reaches from its centre (a box's corner; the anti-aliased rim); blobs may lie under
        # the orange.
        reach = torch.where(kind == 0, torch.hypot(half_long, half_short), half_long) + 0.5
        extent = torch.where(kind == 2, torch.zeros(batch), reach)
        col, row = _uniform(batch, 0, width, generator), _uniform(batch, 0, height, generator)
        for _ in range(30):  # redraw small negatives that would touch the orange
            close = oranges.present & (
                torch.hypot(col - oranges.col, row - oranges.row) < oranges.radius + extent + 1.5
            )
            close &= kind != 6
            if not close.any():
                break
            col = torch.where(close, _uniform(batch, 0, width, generator), col)
            row = torch.where(close, _uniform(batch, 0, height, generator), row)
        todo &= ~(oranges.present & (torch.hypot(col - oranges.col, row - oranges.row) < oranges.radius + extent + 1.5)
                  & (kind != 6))  # fmt: skip
        angle = _uniform(batch, 0, math.pi, generator)
        edge_rgb = torch.where(
            torch.rand(batch, 1, generator=generator) < 0.5, rgb, torch.rand(batch, 3, generator=generator)
        )
        colour = torch.where((kind == 6)[:, None], edge_rgb, rgb)
        colour = torch.where((kind == 5)[:, None], torch.tensor([1.0, 0.97, 0.9]), colour)
        spheres = (kind == 3) | (kind == 4)
        if spheres.any():  # red and yellow discs are shaded spheres, like the orange
            discs = Oranges(col, row, half_long, rgb, _uniform(batch, 0, 0.6, generator),
                            _uniform(batch, 0, 2 * math.pi, generator), spheres & todo)  # fmt: skip
            images = paint_orange(images, discs, 0.5)
        # Every image drew its shape above (so the draws do not depend on which get one); only those that
        # get a flat one are shaded: about half the batch in the first pass, an eighth in the second.
        flat = (todo & ~spheres).nonzero().squeeze(1)
        if not len(flat):
            continue
        dx, dy = xs - col[flat, None, None], ys - row[flat, None, None]
        shape = _shape_alpha((kind[flat] != 0).long(), dx, dy, half_long[flat], half_short[flat], angle[flat])
        # An edge: the half-plane beyond a line through (col, row), on the side away from the orange.
        cos, sin = torch.cos(angle[flat]), torch.sin(angle[flat])
        side = (oranges.col[flat] - col[flat]) * cos + (oranges.row[flat] - row[flat]) * sin
        sign = torch.where(oranges.present[flat] & (side > 0), -1.0, 1.0)[:, None, None]
        edge = (sign * (dx * cos[:, None, None] + dy * sin[:, None, None]) + 0.5).clamp(0, 1)
        alpha = torch.where(kind[flat, None, None] == 6, edge, shape)[:, None]
        images = images.index_put((flat,), images[flat] * (1 - alpha) + colour[flat, :, None, None] * alpha)
    return images


class SceneMix:
    """Random training scenes with an orange at a known place (or none), from a set of photos."""

    def __init__(self, config: SceneConfig, photos: PhotoSet, compositor: OrangeCompositor,
                 world: WorldConfig) -> None:  # fmt: skip
        """Prepare the photos at every scale, the leaves' palette and the camera (its textures are the photos)."""
        self.config, self.compositor, self.world = config, compositor, world
        self.height, self.width = photos.crop_rows, photos.crop_cols
        if (self.height, self.width) != (world.field_height, world.field_width):
            raise DockbotError(f"where.scenes: crops of {self.width}x{self.height} px are not the world's visual field "
                               f"({world.field_width}x{world.field_height})")  # fmt: skip
        scaled, names = [], []
        for photo, name in zip(photos.photos, photos.names, strict=True):
            for scale in config.photo_scales:
                size = (max(round(photo.shape[1] * scale), self.height), max(round(photo.shape[2] * scale), self.width))
                mode = "area" if scale < 1 else "bilinear"
                scaled.append(photo if scale == 1 else F.interpolate(photo[None], size=size, mode=mode)[0])
                names.append(f"{name}@{scale}")
        self.photos = PhotoSet(scaled, names, self.height, self.width)
        self.palette = torch.cat([p.flatten(1).T for p in photos.photos])  # every pixel of every photo
        self.textures = photos.photos

    def __call__(self, batch: int, generator: torch.Generator,
                 absent_share: float | None = None) -> tuple[torch.Tensor, Oranges]:  # fmt: skip
        """``batch`` scenes ``(batch, 3, H, W)`` in [0, 1] and their oranges (see the module docstring)."""
        cfg = self.config
        # Each step draws from the generator only when its option is on, so where=plain draws exactly what
        # plain crops with oranges did before the mix existed.
        no_source = torch.zeros(batch, dtype=torch.bool)
        leaves, camera = no_source, no_source
        if cfg.leaves_share > 0 or cfg.camera_share > 0:
            source = torch.rand(batch, generator=generator)
            leaves = source < cfg.leaves_share
            camera = (source >= cfg.leaves_share) & (source < cfg.leaves_share + cfg.camera_share)
        images = torch.empty(batch, 3, self.height, self.width)
        crops = ~leaves & ~camera
        if crops.any():
            images[crops] = self.photos.crops(int(crops.sum()), generator)
        if leaves.any():
            palette = self.palette[torch.randint(len(self.palette), (4096,), generator=generator)]
            images[leaves] = dead_leaves(int(leaves.sum()), self.height, self.width, palette, generator)
        oranges = self.compositor.draw(batch, self.height, self.width, generator, absent_share)
        outside_camera = ~camera[:, None, None, None]
        if cfg.flip:
            images = torch.where(outside_camera, flip(images, generator), images)
        if cfg.colour_shuffle > 0:
            images = torch.where(outside_camera, shuffle_colours(images, cfg.colour_shuffle, generator), images)
        if camera.any():
            chosen = camera.nonzero().squeeze(1)
            images[chosen], oranges = self._camera_frames(chosen, oranges, generator)
        if cfg.negatives_share > 0:
            hue = tuple(self.compositor.config.hue_deg)
            images = paint_negatives(images, oranges, cfg.negatives_share, hue, generator)
        images = paint_orange(images, oranges, self.compositor.config.shading)
        if tuple(cfg.gain) != (1.0, 1.0) or cfg.gradient > 0 or cfg.noise > 0:
            images = self._light(images, generator)
        return images, oranges

    def _camera_frames(self, chosen: torch.Tensor, oranges: Oranges,
                       generator: torch.Generator) -> tuple[torch.Tensor, Oranges]:  # fmt: skip
        """Camera backgrounds for the ``chosen`` images, the oranges moved to the target's place in them.

        A present orange keeps its drawn image position: the pose is the one that sees the target there. An
        absent one is out of view: beyond the far edge or to a side.
        """
        cfg, world, count = self.config, self.world, len(chosen)
        table, floor = (self.textures[int(i)] for i in torch.randint(len(self.textures), (2,), generator=generator))
        tilt = float(_uniform(1, 0, cfg.max_tilt, generator))
        settings = CameraConfig(texture_contrast=float(_uniform(1, 0.3, 1.0, generator)), perspective=tilt,
                                texels_per_pixel=float(_uniform(1, 1.0, 3.0, generator)), supersampling=2)  # fmt: skip
        camera = Camera(settings, world, table, floor)
        col, row = oranges.col[chosen].clone(), oranges.row[chosen].clone()
        absent = ~oranges.present[chosen]
        side = torch.randint(3, (count,), generator=generator)  # 0: beyond the far edge, 1: left, 2: right
        away = _uniform(count, 4, 12, generator)
        row = torch.where(absent & (side == 0), -away, row)
        col = torch.where(absent & (side == 1), -away, torch.where(absent & (side == 2), world.field_width + away, col))
        fwd, lat = image_to_view(row, col, world, tilt)
        phi = _uniform(count, -0.6, 0.6, generator)
        x = fwd * torch.cos(phi) - lat * torch.sin(phi)
        y = fwd * torch.sin(phi) + lat * torch.cos(phi)
        _, _, scale = image_position(fwd, lat, world, tilt)
        moved = Oranges(*(v.clone() for v in (oranges.col, oranges.row, oranges.radius, oranges.rgb,
                                              oranges.highlight, oranges.light, oranges.present)))  # fmt: skip
        moved.radius[chosen] = oranges.radius[chosen] * scale.clamp(0.5, 2.0)
        return camera.background(x, y, phi), moved

    def _light(self, images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        """A lighting gain and gradient and sensor noise, drawn per image."""
        cfg, batch = self.config, images.shape[0]
        gain = _uniform(batch, *cfg.gain, generator)[:, None, None, None]
        angle = _uniform(batch, 0, 2 * math.pi, generator)
        ys = torch.linspace(-0.5, 0.5, self.height)[None, :, None]
        xs = torch.linspace(-0.5, 0.5, self.width)[None, None, :]
        ramp = torch.cos(angle)[:, None, None] * xs + torch.sin(angle)[:, None, None] * ys
        strength = _uniform(batch, 0, cfg.gradient, generator)[:, None, None]
        noise = _uniform(batch, 0, cfg.noise, generator)[:, None, None, None]
        images = images * gain * (1 + strength * ramp)[:, None]
        return (images + noise * torch.randn(images.shape, generator=generator)).clamp(0.0, 1.0)
