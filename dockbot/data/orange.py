"""A simulated orange fruit composited onto natural crops at a known location (Section 2.2).

The orange is a shaded disc: a Lambertian sphere lit from one side, with a specular highlight toward
the light, anti-aliased by its pixel coverage (a linear ramp across the rim, exact on average) so that
its centre is known to a fraction of a pixel.
Its size, hue, saturation, brightness, highlight and light direction are drawn per image from the ranges
of :class:`OrangeConfig`; its centre is drawn uniformly over the image, so near the border it is partly
cut off. :func:`paint_orange` draws given oranges (the camera renderer reuses it); :class:`OrangeCompositor`
draws random ones.

Positions are image pixels measured from the top-left corner: ``(col, row)``, a pixel's centre at +0.5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import torch

from dockbot.config import build_section
from dockbot.errors import DockbotError

RANGES = ("radius", "hue_deg", "saturation", "value", "highlight", "light_deg")


@dataclass(frozen=True)
class OrangeConfig:
    """``where.orange``: how the simulated orange looks; each ``[low, high]`` pair is a uniform range."""

    radius: tuple[float, float] = (1.4, 2.6)  # px of the 24x16 input
    hue_deg: tuple[float, float] = (18.0, 36.0)  # HSV hue: 0 red, 30 orange, 60 yellow
    saturation: tuple[float, float] = (0.75, 1.0)
    value: tuple[float, float] = (0.65, 1.0)  # HSV value (brightness) of the lit side
    highlight: tuple[float, float] = (0.0, 0.6)  # strength of the specular spot (0: matte)
    light_deg: tuple[float, float] = (0.0, 360.0)  # direction of the light in the image plane (0: right, 90: below)
    shading: float = 0.5  # how much darker the rim facing away from the light is (0: flat disc)
    absent_share: float = 0.2  # share of training images without an orange

    @classmethod
    def from_mapping(cls, values: Any) -> OrangeConfig:
        """Build from ``where.orange``, checking that every range is an ordered pair in its bounds."""
        config = build_section(cls, values, "where.orange")
        bounds = {"radius": (0.3, 1e9), "hue_deg": (-360.0, 720.0), "saturation": (0.0, 1.0), "value": (0.0, 1.0),
                  "highlight": (0.0, 1.0), "light_deg": (-720.0, 720.0)}  # fmt: skip
        for name in RANGES:
            pair = getattr(config, name)
            low, high = bounds[name]
            if (
                len(pair) != 2
                or not all(isinstance(v, int | float) for v in pair)
                or not low <= pair[0] <= pair[1] <= high
            ):
                raise DockbotError(f"where.orange.{name} must be a [low, high] pair within [{low}, {high}], got {pair}")
        if not 0 <= config.shading <= 1 or not 0 <= config.absent_share < 1:
            raise DockbotError("where.orange.shading must be in [0, 1] and absent_share in [0, 1)")
        return config

    def as_dict(self) -> dict[str, Any]:
        """The settings as plain lists and numbers (for configs and checkpoints)."""
        return {f.name: list(v) if isinstance(v := getattr(self, f.name), tuple | list) else v for f in fields(self)}


@dataclass
class Oranges:
    """One orange per image ``(B,)`` each; ``present`` False means the image gets none."""

    col: torch.Tensor
    row: torch.Tensor
    radius: torch.Tensor
    rgb: torch.Tensor  # (B, 3) colour of the lit side
    highlight: torch.Tensor
    light: torch.Tensor  # radians
    present: torch.Tensor  # bool

    def take(self, index: torch.Tensor) -> Oranges:
        """The oranges at ``index`` (a tensor of positions or a mask)."""
        return Oranges(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    @staticmethod
    def cat(parts: list[Oranges]) -> Oranges:
        """The oranges of ``parts`` one after the other."""
        return Oranges(**{f.name: torch.cat([getattr(part, f.name) for part in parts]) for f in fields(Oranges)})


def hsv_to_rgb(hue_deg: torch.Tensor, saturation: torch.Tensor, value: torch.Tensor) -> torch.Tensor:
    """HSV to RGB in [0, 1], ``(B,)`` each → ``(B, 3)``."""
    k = (torch.tensor([5.0, 3.0, 1.0]) + hue_deg[:, None] / 60.0) % 6
    ramp = torch.minimum(torch.minimum(k, 4 - k), torch.ones_like(k)).clamp_min(0.0)
    return value[:, None] - value[:, None] * saturation[:, None] * ramp


def paint_orange(images: torch.Tensor, oranges: Oranges, shading: float) -> torch.Tensor:
    """The images ``(B, 3, H, W)`` in [0, 1] with each present orange painted over them (a new tensor)."""
    dtype = torch.promote_types(images.dtype, oranges.rgb.dtype)
    painted = images.to(dtype, memory_format=torch.contiguous_format, copy=True)
    if not bool(oranges.present.any()):
        return painted
    # Only pixels whose centre lies within radius + 0.5 of a present orange's centre change: shading a
    # window that holds them (the same sums, pixel by pixel) costs about 40% of shading the whole image.
    batch, channels, height, width = images.shape
    reach = max(float(oranges.radius[oranges.present].max()) + 0.5, 0.0)
    side = math.ceil(2 * reach) + 2 if math.isfinite(reach) else max(height, width)  # not finite: everywhere
    rows = _window(oranges.row, reach, min(side, height), height)
    cols = _window(oranges.col, reach, min(side, width), width)
    dx = (cols.to(images.dtype) + 0.5)[:, None, :] - oranges.col[:, None, None]
    dy = (rows.to(images.dtype) + 0.5)[:, :, None] - oranges.row[:, None, None]
    radius = oranges.radius[:, None, None]
    distance = torch.sqrt(dx**2 + dy**2)
    # Coverage of a pixel by the disc, linear across the one-pixel band of the rim: exact on average.
    alpha = (radius - distance + 0.5).clamp(0.0, 1.0) * oranges.present[:, None, None]
    # Sphere normal at each covered pixel, and the light from direction `light`, 45 degrees above the image.
    nx, ny = (dx / radius).clamp(-1, 1), (dy / radius).clamp(-1, 1)
    nz = torch.sqrt((1 - nx**2 - ny**2).clamp_min(0.0))
    lx, ly = torch.cos(oranges.light)[:, None, None], torch.sin(oranges.light)[:, None, None]
    lambert = ((nx * lx + ny * ly) * math.sqrt(0.5) + nz * math.sqrt(0.5)).clamp_min(0.0)
    shade = (1 - shading) + shading * lambert
    spot_x, spot_y = 0.45 * lx, 0.45 * ly  # the highlight sits toward the light
    spot = torch.exp(-((nx - spot_x) ** 2 + (ny - spot_y) ** 2) / (2 * 0.3**2))
    specular = (oranges.highlight[:, None, None] * spot)[:, None]
    colour = oranges.rgb[:, :, None, None] * shade[:, None]
    colour = colour + specular * (1 - colour)
    # The windows' positions in the flattened images, (B, 3, window rows, window cols), each pixel once.
    planes = torch.arange(batch)[:, None, None, None] * channels + torch.arange(channels)[None, :, None, None]
    at = planes * (height * width) + (rows[:, :, None] * width + cols[:, None, :])[:, None]
    blended = images.take(at) * (1 - alpha[:, None]) + colour.clamp(0.0, 1.0) * alpha[:, None]
    painted.view(-1).index_copy_(0, at.view(-1), blended.view(-1))
    return painted


def _window(centre: torch.Tensor, reach: float, size: int, length: int) -> torch.Tensor:
    """``size`` pixel indices ``(B, size)`` along an axis of ``length`` px holding all within ``reach`` of ``centre``.

    Each window starts at floor(centre - reach), moved inside the axis where it would stick out; with
    ``size`` at least 2 * reach + 2 (or the whole axis) it holds every pixel centre within ``reach``.
    """
    start = (centre - reach).nan_to_num(nan=0.0).floor().clamp(0, length - size).long()
    return start[:, None] + torch.arange(size)


class OrangeCompositor:
    """Draws random oranges (and their absence) for a batch of crops, from a config and a generator."""

    def __init__(self, config: OrangeConfig) -> None:
        self.config = config

    def draw(self, batch: int, height: int, width: int, generator: torch.Generator,
             absent_share: float | None = None) -> Oranges:  # fmt: skip
        """Random oranges for ``batch`` images of ``height x width`` px; centres uniform over the image."""
        cfg = self.config

        def uniform(pair: list) -> torch.Tensor:
            return pair[0] + (pair[1] - pair[0]) * torch.rand(batch, generator=generator)

        share = cfg.absent_share if absent_share is None else absent_share
        col, row = uniform([0.0, float(width)]), uniform([0.0, float(height)])
        radius, hue, sat, value = uniform(cfg.radius), uniform(cfg.hue_deg), uniform(cfg.saturation), uniform(cfg.value)
        highlight, light = uniform(cfg.highlight), torch.deg2rad(uniform(cfg.light_deg))
        present = torch.rand(batch, generator=generator) >= share
        return Oranges(col, row, radius, hsv_to_rgb(hue, sat, value), highlight, light, present)

    def __call__(self, crops: torch.Tensor, generator: torch.Generator,
                 absent_share: float | None = None) -> tuple[torch.Tensor, Oranges]:  # fmt: skip
        """The crops with random oranges painted on, and the oranges (locations, looks, presence)."""
        oranges = self.draw(crops.shape[0], crops.shape[2], crops.shape[3], generator, absent_share)
        return paint_orange(crops, oranges, self.config.shading), oranges
