"""Preprocessing of camera-sized RGB images before the 'what' area sees them.

It works on one image at a time (a crop in training, the whole 24x16 camera frame on the robot), so the
robot's eye sees exactly what the vision phase trained on. The steps, in order, each a config choice:

- ``center``: ``crop`` subtracts each image's mean over all pixels *and* channels (colour contrasts
  survive, the paper's colour-selective units need them), ``channels`` each colour channel's own mean
  (the image's average colour goes too, local colour contrasts stay) or ``none``;
- ``whiten``: ``zca`` applies a regularised ZCA whitening matrix fitted on training crops (flattens the
  1/f^2 spectrum of natural images up to a cut-off, like a retina's centre-surround filter) or ``none``;
- ``contrast``: ``global`` divides by one scale fitted on training crops (their mean norm), ``crop`` by
  each image's own norm (contrast normalisation); either way a typical preprocessed image has unit
  norm, so the learning rates do not depend on the image size.

The fitted whitening matrix and scale are buffers: they travel in the vision checkpoint.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch
from torch import nn

from dockbot.config import build_section
from dockbot.errors import DockbotError

CENTER_MODES = ("crop", "channels", "none")
WHITEN_MODES = ("zca", "none")
CONTRAST_MODES = ("global", "crop", "none")


@dataclass(frozen=True)
class PreprocessConfig:
    """``vision.preprocess``: the steps above and how they are fitted."""

    center: str = "crop"
    whiten: str = "zca"
    zca_epsilon: float = 0.01  # added to the covariance's eigenvalues, as a share of the largest one
    contrast: str = "global"
    fit_crops: int = 20000  # training crops the whitening matrix and the global scale are fitted on

    @classmethod
    def from_mapping(cls, values: Any) -> PreprocessConfig:
        """Build from ``vision.preprocess``, checking the modes."""
        cfg = build_section(cls, values, "vision.preprocess")
        for key, modes in (("center", CENTER_MODES), ("whiten", WHITEN_MODES), ("contrast", CONTRAST_MODES)):
            if getattr(cfg, key) not in modes:
                raise DockbotError(f"vision.preprocess.{key} must be one of {list(modes)}, got {getattr(cfg, key)!r}")
        if cfg.zca_epsilon <= 0:
            raise DockbotError(f"vision.preprocess.zca_epsilon must be positive, got {cfg.zca_epsilon}")
        if cfg.fit_crops < 2:
            raise DockbotError(f"vision.preprocess.fit_crops must be at least 2, got {cfg.fit_crops}")
        return cfg


class Preprocessor(nn.Module):
    """``(B, 3, rows, cols)`` images in [0, 1] → ``(B, 3*rows*cols)`` network input (channel-major)."""

    def __init__(self, cfg: PreprocessConfig, shape: tuple[int, int, int]) -> None:
        super().__init__()
        self.cfg, self.shape = cfg, tuple(shape)
        size = shape[0] * shape[1] * shape[2]
        self.register_buffer("whitening", torch.eye(size))
        self.register_buffer("scale", torch.ones(()))

    @property
    def size(self) -> int:
        """The length of a preprocessed image."""
        return self.whitening.shape[0]

    def center(self, images: torch.Tensor) -> torch.Tensor:
        """The first step of preprocessing: images ``(B, 3, rows, cols)`` centred and flattened, ``(B, size)``."""
        if tuple(images.shape[1:]) != self.shape:
            raise DockbotError(f"images must be (batch, {', '.join(map(str, self.shape))}), got {tuple(images.shape)}")
        if self.cfg.center == "channels":
            images = images - images.float().mean((2, 3), keepdim=True)
        x = images.reshape(images.shape[0], -1).float()
        return x - x.mean(1, keepdim=True) if self.cfg.center == "crop" else x

    @torch.no_grad()
    def fit(self, images: torch.Tensor) -> None:
        """Fit the whitening matrix and the global scale on training images."""
        x = self.center(images)
        if self.cfg.whiten == "zca":
            deviation = x - x.mean(0)
            covariance = deviation.T @ deviation / (len(x) - 1)
            values, vectors = torch.linalg.eigh(covariance.double())
            values = values.clamp_min(0) + self.cfg.zca_epsilon * values.max()
            self.whitening.copy_((vectors * values.rsqrt()) @ vectors.T)
        x = x @ self.whitening
        if self.cfg.contrast == "global":
            self.scale.copy_(x.norm(dim=1).mean())

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """Preprocess a batch of images; the weights of the network are not involved."""
        x = self.center(images) @ self.whitening
        if self.cfg.contrast == "crop":
            # The floor keeps a flat image (a bare table top) from having its noise blown up to full contrast.
            return x / x.norm(dim=1, keepdim=True).clamp_min(1e-3 * self.size**0.5)
        return x / self.scale if self.cfg.contrast == "global" else x

    def linear_map(self) -> torch.Tensor | None:
        """What follows the centring as one matrix ``(size, size)`` where it is linear; None for ``contrast=crop``."""
        if self.cfg.contrast == "crop":  # each image's own scale
            return None
        return self.whitening / self.scale if self.cfg.contrast == "global" else self.whitening

    def receptive_fields(self, weight: torch.Tensor) -> torch.Tensor:
        """The filters on the (centred) image of units with input weights ``weight`` ``(H, size)``.

        A unit's drive is ``weight @ preprocess(image)``; whitening is linear, so the unit sees the
        centred image through ``weight @ whitening.T`` (up to the contrast scale): its receptive field.
        """
        return (weight @ self.whitening.T).reshape(weight.shape[0], *self.shape)
