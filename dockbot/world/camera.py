"""The robot's camera in the simulated world: the 24x16 RGB image it sees from a pose.

The camera looks down at the floor in front of the gripper: its image covers the visual field of the
world, ``fwd`` in [0, field_height] rows ahead of the gripper tips and ``lat`` in +-field_width/2 to the
sides. It renders the table (the half-plane x < 0, with a darker edge strip) and the floor, each
textured with a natural photo anchored to the world (so the texture moves with the robot's moves), and
the orange at the target with the where phase's orange model (:func:`dockbot.data.orange.paint_orange`).
Options: a perspective tilt (a camera that does not point straight down sees far rows compressed), a
lighting gain and gradient, sensor noise, and distractors: flat orange-coloured objects of other shapes
(bars, ellipses) and red and yellow discs lying on the table and the floor at seeded places around the
target, anchored to the world as the textures are. All other randomness comes from the caller's generator.

The image is a camera image: its left is the robot's left. The world's where code has its columns the
other way round (column = lat + width/2, with lat > 0 on the robot's left), so the target seen at
``lat`` is at image column ``width/2 - lat`` (:func:`image_position`); row ``height - fwd`` is shared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
import torch.nn.functional as F

from dockbot.config import build_section
from dockbot.data.orange import Oranges, hsv_to_rgb, paint_orange
from dockbot.data.photos import bundled_photo_paths, load_photo
from dockbot.errors import DockbotError
from dockbot.world.docking import WorldConfig, target_in_view


@dataclass(frozen=True)
class CameraConfig:
    """``camera``: how the simulated camera image is rendered."""

    table_photo: str | None = "flower.jpg"  # a bundled photo (file name) or a path; null: a plain table
    floor_photo: str | None = "flower.jpg"  # the same for the floor (default: the default test photo)
    texels_per_pixel: float = 2.0  # photo pixels per pixel of the visual field (larger: finer texture)
    # RGB of a plain table, and the tint a textured one is blended with
    table_colour: tuple[float, float, float] = (0.55, 0.42, 0.3)
    floor_colour: tuple[float, float, float] = (0.35, 0.35, 0.38)
    texture_contrast: float = 0.5  # 0: plain colours; 1: the photos as they are
    edge_width: float = 0.5  # px: the darker strip along the table edge
    orange_radius: float = 2.0  # px at the gripper tips (the lower edge of the field)
    orange_hue_deg: float = 27.0
    orange_saturation: float = 0.9
    orange_value: float = 0.85
    orange_highlight: float = 0.3
    orange_shading: float = 0.5  # how much darker the side away from the light is (as where.orange.shading)
    light_deg: float = 225.0  # direction the light comes from, in the image plane
    perspective: float = 0.0  # 0: looking straight down (the paper); toward 1: far rows ever more compressed
    brightness: tuple[float, float] = (1.0, 1.0)  # a gain drawn per image from this range
    gradient: float = 0.0  # the brightest side is this much brighter than the darkest (random direction)
    noise: float = 0.0  # std of Gaussian sensor noise per pixel
    supersampling: int = 3  # samples per pixel side (anti-aliasing of the edge and the textures)
    distractors: int = 0  # flat orange bars and ellipses, red and yellow discs lying around the target
    distractor_seed: int = 0  # places, shapes and colours of the distractors
    distractor_spread: float = 14.0  # px: they lie within this distance of the target, each >= 4 px clear of it

    @classmethod
    def from_mapping(cls, values: Any) -> CameraConfig:
        """Build from ``camera``, checking the values."""
        config = build_section(cls, values, "camera")
        for name in ("table_colour", "floor_colour"):
            colour = getattr(config, name)
            if len(colour) != 3 or not all(isinstance(c, int | float) and 0 <= c <= 1 for c in colour):
                raise DockbotError(f"camera.{name} must be three numbers in [0, 1], got {colour}")
        low, high = config.brightness if len(config.brightness) == 2 else (-1, -1)
        if not 0 < low <= high:
            raise DockbotError(
                f"camera.brightness must be a [low, high] pair with 0 < low <= high, got {config.brightness}"
            )
        if not 0 <= config.perspective < 1:
            raise DockbotError(f"camera.perspective must be in [0, 1), got {config.perspective}")
        if config.supersampling < 1 or config.texels_per_pixel <= 0 or config.orange_radius <= 0:
            raise DockbotError("camera.supersampling must be >= 1, texels_per_pixel and orange_radius > 0")
        if config.noise < 0 or config.gradient < 0 or not 0 <= config.texture_contrast <= 1:
            raise DockbotError("camera.noise and gradient must be >= 0, texture_contrast in [0, 1]")
        if config.distractors < 0 or config.distractor_spread < DISTRACTOR_CLEARANCE + 2:
            raise DockbotError(f"camera.distractors must be >= 0 and distractor_spread >= {DISTRACTOR_CLEARANCE + 2} "
                               f"px, got {config.distractors} and {config.distractor_spread}")  # fmt: skip
        return config


DISTRACTOR_CLEARANCE = 4.0  # px between the target's centre and a distractor's nearest point
DISTRACTOR_KINDS = ("bar", "ellipse", "red disc", "yellow disc")


@dataclass(frozen=True)
class Distractors:
    """Flat objects lying in the world: centres ``x, y``, half sizes, orientation, kind and RGB, ``(K,)`` each."""

    x: torch.Tensor
    y: torch.Tensor
    half_long: torch.Tensor
    half_short: torch.Tensor
    angle: torch.Tensor
    kind: torch.Tensor  # index into DISTRACTOR_KINDS
    rgb: torch.Tensor  # (K, 3)

    @classmethod
    def draw(cls, count: int, spread: float, seed: int) -> Distractors:
        """``count`` objects around the target (the world's origin), each clear of it (seeded, see the module)."""
        generator = torch.Generator().manual_seed(seed)

        def uniform(low: float, high: float) -> torch.Tensor:
            return low + (high - low) * torch.rand(count, generator=generator)

        kind = torch.randint(len(DISTRACTOR_KINDS), (count,), generator=generator)
        disc = kind >= 2
        half_long = torch.where(disc, uniform(1.2, 2.8), uniform(2.0, 4.5))
        half_short = torch.where(disc, half_long, uniform(0.6, 1.4))
        angle = uniform(0.0, math.pi)
        radius = DISTRACTOR_CLEARANCE + half_long + uniform(0.0, 1.0) * (spread - DISTRACTOR_CLEARANCE - half_long)
        bearing = uniform(-math.pi, math.pi)
        hue = torch.where(kind == 2, uniform(-8.0, 6.0) % 360, torch.where(kind == 3, uniform(48.0, 60.0),
                                                                           uniform(15.0, 40.0)))  # fmt: skip
        rgb = hsv_to_rgb(hue, uniform(0.7, 1.0), uniform(0.6, 1.0))
        return cls(radius * torch.cos(bearing), radius * torch.sin(bearing), half_long, half_short, angle, kind, rgb)

    def paint(self, image: torch.Tensor, px: torch.Tensor, py: torch.Tensor) -> torch.Tensor:
        """``image`` ``(B, 3, h, w)`` with the objects over it, ``px, py`` ``(B, h, w)`` each sample's world point."""
        for k in range(len(self.x)):
            dx, dy = px - self.x[k], py - self.y[k]
            c, s = torch.cos(self.angle[k]), torch.sin(self.angle[k])
            u, v = (dx * c + dy * s) / self.half_long[k], (-dx * s + dy * c) / self.half_short[k]
            inside = (u.abs() <= 1) & (v.abs() <= 1) if int(self.kind[k]) == 0 else u**2 + v**2 <= 1
            image = torch.where(inside[:, None], self.rgb[k][None, :, None, None], image)
        return image


def image_to_view(rows: torch.Tensor, cols: torch.Tensor, world: WorldConfig,
                  perspective: float) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
    """Image points (px from the top-left) → ``(fwd, lat)`` on the floor, for a camera tilted by ``perspective``.

    A projective map that is the identity layout at 0: ``fwd = H v (1 - k) / (1 - k v)`` with ``v`` the
    share of the image height above the lower edge, and lateral distances scaled by the same factor.
    """
    height, half = world.field_height, world.half_width
    v = (height - rows) / height
    scale = (1 - perspective) / (1 - perspective * v)
    return height * v * scale, (half - cols) * scale


def image_position(fwd: torch.Tensor, lat: torch.Tensor, world: WorldConfig,
                   perspective: float) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:  # fmt: skip
    """The inverse of :func:`image_to_view`: ``(col, row, scale)`` of floor points, scale = image px per px."""
    height, half = world.field_height, world.half_width
    v = fwd / (height * (1 - perspective) + perspective * fwd)
    scale = (1 - perspective * v) / (1 - perspective)
    return half - lat * scale, height * (1 - v), scale


class Camera:
    """Renders camera images ``(B, 3, H, W)`` in [0, 1] of the world from robot poses."""

    def __init__(self, config: CameraConfig, world: WorldConfig, table: torch.Tensor | None = None,
                 floor: torch.Tensor | None = None) -> None:  # fmt: skip
        """Load the texture photos (bundled name or path) once; ``table``/``floor`` ``(3, h, w)`` replace them."""
        self.config, self.world = config, world
        self.table = texture(_photo(config.table_photo) if table is None else table, config.table_colour,
                             config.texture_contrast)  # fmt: skip
        self.floor = texture(_photo(config.floor_photo) if floor is None else floor, config.floor_colour,
                             config.texture_contrast)  # fmt: skip
        self.atlas, self.floor_offset = texture_atlas(self.table, self.floor)
        self.distractors = Distractors.draw(config.distractors, config.distractor_spread, config.distractor_seed)

    def render(self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor,
               generator: torch.Generator | None = None) -> torch.Tensor:  # fmt: skip
        """The images seen from poses ``(B,)`` each; ``generator`` draws lighting and noise (if any)."""
        image = self._paint_orange(self.background(x, y, phi), x, y, phi)
        return self._expose(image, x.shape[0], generator)

    def background(self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor) -> torch.Tensor:
        """The table and the floor seen from poses ``(B,)``, without the orange, lighting or noise."""
        cfg, world = self.config, self.world
        height, width, n = world.field_height, world.field_width, cfg.supersampling
        offsets = (torch.arange(n, dtype=torch.float32) + 0.5) / n
        rows = (torch.arange(height, dtype=torch.float32)[:, None] + offsets).flatten()  # (H n)
        cols = (torch.arange(width, dtype=torch.float32)[:, None] + offsets).flatten()  # (W n)
        fwd, lat = image_to_view(rows[:, None], cols[None, :], world, cfg.perspective)  # (H n, W n)
        cos_phi, sin_phi = torch.cos(phi)[:, None, None], torch.sin(phi)[:, None, None]
        # A floor point at (fwd, lat) in view is at robot + fwd * (-cos, -sin) + lat * (sin, -cos).
        px = x[:, None, None] - fwd * cos_phi + lat * sin_phi
        py = y[:, None, None] - fwd * sin_phi - lat * cos_phi
        on_table = px < 0
        image = self._sample(on_table, px, py)
        edge = (on_table & (px > -cfg.edge_width)).float()[:, None]
        image = self.distractors.paint(image * (1 - 0.5 * edge), px, py)
        return F.avg_pool2d(image, n)  # the supersampled picture to one value per pixel

    def _sample(self, on_table: torch.Tensor, px: torch.Tensor, py: torch.Tensor) -> torch.Tensor:
        """Bilinear samples ``(B, 3, h, w)`` of the table's or the floor's world-anchored, tiled texture at ``px, py``.

        Each point samples only its own surface's texture, through the atlas that holds both.
        """
        texels = self.config.texels_per_pixel
        (_, table_height, table_width), (_, floor_height, floor_width) = self.table.shape, self.floor.shape
        # Texture coordinates wrap around (mirrored tiling keeps the seams invisible), each folded with its
        # surface's size as a number (and once where both surfaces have the same): the same coordinates as
        # folding with a tensor of sizes, in a third of the time.
        u, v = _mirror(py * texels, table_width), _mirror(px * texels, table_height)
        floor_u = u if floor_width == table_width else _mirror(py * texels, floor_width)
        u = torch.where(on_table, u, floor_u + self.floor_offset)
        if floor_height != table_height:
            v = torch.where(on_table, v, _mirror(px * texels, floor_height))
        _, atlas_height, atlas_width = self.atlas.shape
        grid = torch.empty(*px.shape, 2)  # written in place: stacking u and v costs three times as much
        for axis, (coordinate, size) in enumerate(((u, atlas_width), (v, atlas_height))):
            torch.div(coordinate, size - 1, out=grid[..., axis]).mul_(2).sub_(1)
        return F.grid_sample(self.atlas.expand(px.shape[0], -1, -1, -1), grid, mode="bilinear", align_corners=True)

    def target_position(self, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Where the orange's centre is in the image (col, row in px), for checking the eye against the world."""
        fwd, lat = target_in_view(x, y, phi)
        col, row, _ = image_position(fwd, lat, self.world, self.config.perspective)
        return col, row

    def _paint_orange(self, image: torch.Tensor, x: torch.Tensor, y: torch.Tensor, phi: torch.Tensor) -> torch.Tensor:
        cfg = self.config
        fwd, lat = target_in_view(x, y, phi)
        col, row, scale = image_position(fwd, lat, self.world, cfg.perspective)
        batch = x.shape[0]

        def full(value: float) -> torch.Tensor:
            return torch.full((batch,), float(value))

        light = full(math.radians(cfg.light_deg)) - phi  # the room's light turns with the camera
        rgb = hsv_to_rgb(full(cfg.orange_hue_deg), full(cfg.orange_saturation), full(cfg.orange_value))
        in_front = fwd > -cfg.orange_radius  # behind the gripper tips it cannot be seen
        oranges = Oranges(col, row, cfg.orange_radius * scale, rgb, full(cfg.orange_highlight), light, in_front)
        return paint_orange(image, oranges, cfg.orange_shading)

    def _expose(self, image: torch.Tensor, batch: int, generator: torch.Generator | None) -> torch.Tensor:
        cfg = self.config
        low, high = cfg.brightness
        needs_random = low != high or cfg.gradient > 0 or cfg.noise > 0
        if needs_random and generator is None:
            raise ValueError("a camera with random lighting or noise needs a generator")
        if low != high:
            image = image * (low + (high - low) * torch.rand(batch, 1, 1, 1, generator=generator))
        if cfg.gradient > 0:
            angle = 2 * math.pi * torch.rand(batch, generator=generator)
            ys = torch.linspace(-0.5, 0.5, image.shape[2])[None, :, None]
            xs = torch.linspace(-0.5, 0.5, image.shape[3])[None, None, :]
            ramp = torch.cos(angle)[:, None, None] * xs + torch.sin(angle)[:, None, None] * ys
            image = image * (1 + cfg.gradient * ramp)[:, None]
        if cfg.noise > 0:
            image = image + cfg.noise * torch.randn(image.shape, generator=generator)
        return image.clamp(0.0, 1.0)


def _photo(photo: str | None) -> torch.Tensor | None:
    """A camera photo setting (a bundled photo's name, a path, or None for a plain surface) loaded."""
    if photo is None:
        return None
    bundled = {p.name: p for p in bundled_photo_paths()}
    path = bundled.get(photo)
    if path is None:
        path = Path(photo).expanduser()
        if not path.is_file():
            raise DockbotError(f"camera photo {photo!r} is neither a bundled photo {sorted(bundled)} nor a file")
    return load_photo(path)


def texture(image: torch.Tensor | None, colour: list, contrast: float) -> torch.Tensor:
    """A ``(3, h, w)`` texture: the photo's detail (its deviation from its mean) around ``colour``.

    ``image`` None is a plain surface of ``colour``.
    """
    base = torch.tensor([float(c) for c in colour])[:, None, None]
    if image is None:
        return base.expand(3, 2, 2).clone()
    return (base + contrast * (image - image.mean((1, 2), keepdim=True))).clamp(0.0, 1.0)


def texture_atlas(table: torch.Tensor, floor: torch.Tensor) -> tuple[torch.Tensor, int]:
    """The table's and the floor's textures ``(3, h, w)`` side by side in one, and the floor's column offset.

    Each is padded with copies of its last row and column, so a bilinear sample at its far edge never
    weighs in the other texture (or the padding below a lower one).
    """
    height = max(table.shape[1], floor.shape[1]) + 1

    def padded(image: torch.Tensor) -> torch.Tensor:
        return F.pad(image[None], (0, 1, 0, height - image.shape[1]), mode="replicate")[0]

    return torch.cat([padded(table), padded(floor)], 2), table.shape[2] + 1


def _mirror(coordinate: torch.Tensor, size: int) -> torch.Tensor:
    """Fold a coordinate into [0, size - 1] by mirrored repetition."""
    period = 2 * (size - 1)
    folded = torch.remainder(coordinate, period)
    return torch.where(folded > size - 1, period - folded, folded)
