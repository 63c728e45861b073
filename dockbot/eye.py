"""The robot's eye: camera image -> what code u -> where code p (relaxation) -> location of the orange.

:class:`Eye` chains the trained vision model (preprocessing and W^bu) and the associator (W^lat) with the
sub-pixel read-out and the "no orange in view" decision. :func:`load_eye` rebuilds it from a where
checkpoint alone, which carries the vision weights it was trained on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import torch

from dockbot.checkpoint import load_checkpoint
from dockbot.errors import DockbotError
from dockbot.networks.associator import Associator
from dockbot.perception import decode_where
from dockbot.phases.vision import VisionModel, vision_model_from_state

PHASE = "where"


@dataclass
class Sighting:
    """What the eye reports per image ``(B,)``: whether it sees an orange, where (input px), how strongly."""

    found: torch.Tensor
    col: torch.Tensor
    row: torch.Tensor
    strength: torch.Tensor


@dataclass
class Eye:
    """The trained what and where areas with their read-out (see the module docstring)."""

    vision: VisionModel
    associator: Associator
    relax_steps: int
    window: int
    threshold: float
    what_input: str = "drive"  # drive: W^bu I | onoff: its rectified halves | code: the sparse code u (the paper)

    @property
    def input_shape(self) -> tuple[int, int, int]:
        """``(3, rows, cols)`` of the images the eye takes."""
        return self.vision.preprocessor.shape

    @torch.no_grad()
    def relax(self, images: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The what codes ``(B, units)`` and the where codes at each relaxation step ``(steps, B, rows, cols)``."""
        what = self.what(images)
        return what, self.associator.complete(what, self.relax_steps)

    @torch.no_grad()
    def what(self, images: torch.Tensor) -> torch.Tensor:
        """The what area's activity that the associator reads, ``(B, what units)`` (see ``what_input``).

        ``onoff`` splits the drive into its rectified positive and negative halves (ON and OFF cells), so the
        associator's linear what->where weights read a piecewise-linear, not a linear, function of the image.
        """
        return what_activity(self.vision, images, self.what_input)

    @torch.no_grad()
    def read(self, where: torch.Tensor) -> Sighting:
        """Location and decision from where codes ``(B, rows, cols)``."""
        col, row, strength = decode_where(where, self.window)
        return Sighting(strength >= self.threshold, col, row, strength)

    @torch.no_grad()
    def see(self, images: torch.Tensor) -> Sighting:
        """Find the orange in RGB images in [0, 1] of the eye's input size, ``(B, 3, rows, cols)``."""
        if tuple(images.shape[1:]) != tuple(self.input_shape):
            raise DockbotError(
                f"the eye takes images of shape {tuple(self.input_shape)}, got {tuple(images.shape[1:])}"
            )
        return self.read(self.relax(images)[1][-1])

    def resize(self, rgb: np.ndarray) -> torch.Tensor:
        """An RGB uint8 or float image ``(H, W, 3)`` of any size as the eye's input ``(3, rows, cols)``."""
        _, rows, cols = self.input_shape
        if rgb.ndim != 3 or rgb.shape[2] != 3 or not (rgb.dtype == np.uint8 or np.issubdtype(rgb.dtype, np.floating)):
            raise DockbotError(f"the eye takes RGB images (H, W, 3) of uint8 or floats in [0, 1], got {rgb.dtype} "
                               f"{rgb.shape}")  # fmt: skip
        image = rgb.astype(np.float32) / 255.0 if rgb.dtype == np.uint8 else rgb.astype(np.float32)
        small = cv2.resize(image, (cols, rows), interpolation=cv2.INTER_AREA)
        return torch.from_numpy(np.ascontiguousarray(small)).permute(2, 0, 1).clamp(0.0, 1.0)


def what_activity(vision: VisionModel, images: torch.Tensor, what_input: str) -> torch.Tensor:
    """The what activity ``what_input`` (drive | onoff | code) of a vision model for RGB images."""
    if what_input == "code":
        return vision.encode(images)
    drive = vision.drive(images)
    return torch.cat([drive.clamp_min(0.0), (-drive).clamp_min(0.0)], 1) if what_input == "onoff" else drive


def what_units(units: int, what_input: str) -> int:
    """How many what units the associator reads for a what sheet of ``units``."""
    return 2 * units if what_input == "onoff" else units


def load_eye(path: str | Path) -> Eye:
    """Rebuild the whole eye from a where checkpoint (file or run folder) and the config it carries."""
    from dockbot.phases.where import WhereConfigs

    payload = load_checkpoint(path, PHASE)
    state = payload["state"]
    try:
        vision = vision_model_from_state(state["vision"]["config"], state["vision"]["state"], payload["path"])
        configs = WhereConfigs.from_config(payload["config"])
        associator = configs.network.build(vision)
        associator.load_state_dict(state["associator"])
        threshold = float(state["threshold"])
    except DockbotError:
        raise
    except (KeyError, TypeError, ValueError, RuntimeError) as error:
        raise DockbotError(f"checkpoint {payload['path']} does not match its config: {error}") from None
    if not math.isfinite(threshold):
        raise DockbotError(f"checkpoint {payload['path']} has no 'no orange' threshold")
    net = configs.network
    return Eye(vision, associator, net.relax_steps, configs.readout.window, threshold, net.what_input)
