"""The robot's eye: camera image -> what activity -> where code p (relaxation) -> location of the orange.

The what activity is the top read-out of a convolutional what hierarchy (``what_input="deep"``, the
default) or the vision model's what sheet (the one-layer eye). :class:`Eye` chains it, with the trained
vision model (preprocessing and W^bu), and the associator (W^lat) with the
sub-pixel read-out and the "no orange in view" decision. :func:`load_eye` rebuilds it from a where
checkpoint alone, which carries the vision weights it was trained on. :class:`WhereConfigs` is the schema
of the ``where`` config group, which the trainer (:mod:`dockbot.phases.where`) and the loader share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch

from dockbot.checkpoint import load_checkpoint
from dockbot.config import ConfigGroup, build_section
from dockbot.data.orange import OrangeConfig
from dockbot.data.scenes import SceneConfig
from dockbot.errors import DockbotError
from dockbot.networks.associator import BLOCKS, WHERE_TRANSFERS, Associator
from dockbot.networks.hierarchy import FEEDBACKS, RULES, ConvHierarchy
from dockbot.perception import decode_where
from dockbot.runtime.vision import VisionModel, vision_model_from_state

PHASE = "where"
STARTS = ("target", "what")
WHAT_INPUTS = ("code", "drive", "onoff", "deep")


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
    what_input: str = "drive"  # drive: W^bu I | onoff: its rectified halves | code: u (the paper) | deep
    hierarchy: ConvHierarchy | None = None  # what_input "deep": the convolutional what layers it reads
    drive_matrix: torch.Tensor | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if (self.what_input == "deep") != (self.hierarchy is not None):
            raise ValueError("an eye has a hierarchy exactly when its what_input is 'deep'")
        # An eye's vision is trained and stays as it is, so whitening and W^bu can be one matrix: 1152 x 256
        # multiply-adds per pixel value of a centred image, not 1152 x 1152 and then 1152 x 256.
        self.drive_matrix = self.vision.drive_matrix() if self.what_input in ("drive", "onoff") else None

    @property
    def input_shape(self) -> tuple[int, int, int]:
        """``(3, rows, cols)`` of the images the eye takes."""
        return self.vision.preprocessor.shape

    @torch.no_grad()
    def relax(self, images: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The what codes ``(B, units)`` and the where codes at each relaxation step ``(steps, B, rows, cols)``."""
        what = self.what(images)
        return what, self.complete(what)

    @torch.no_grad()
    def complete(self, what: torch.Tensor) -> torch.Tensor:
        """The where codes at each relaxation step ``(steps, B, rows, cols)`` from what activity (:meth:`what`)."""
        return self.associator.complete(what, self.relax_steps)

    @torch.no_grad()
    def what(self, images: torch.Tensor) -> torch.Tensor:
        """The what area's activity that the associator reads, ``(B, what units)`` (see ``what_input``).

        ``onoff`` splits the drive into its rectified positive and negative halves (ON and OFF cells), so the
        associator's linear what->where weights read a piecewise-linear, not a linear, function of the image.
        ``deep`` is the top read-out of the convolutional hierarchy, a map over the where area.
        """
        if self.hierarchy is not None:
            return self.hierarchy(images)
        return what_activity(self.vision, images, self.what_input, self.drive_matrix)

    @property
    def what_sheet(self) -> tuple[int, int]:
        """The sheet on which the what activity is laid out in figures: the vision sheet, or the where area."""
        return self.associator.where_shape if self.hierarchy is not None else self.vision.network.sheet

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
        if (rgb.ndim != 3 or rgb.shape[2] != 3 or not rgb.shape[0] or not rgb.shape[1]
                or not (rgb.dtype == np.uint8 or np.issubdtype(rgb.dtype, np.floating))):  # fmt: skip
            raise DockbotError(f"the eye takes RGB images (H, W, 3) of uint8 or floats in [0, 1], got {rgb.dtype} "
                               f"{rgb.shape}")  # fmt: skip
        image = rgb.astype(np.float32) / 255.0 if rgb.dtype == np.uint8 else rgb.astype(np.float32)
        small = cv2.resize(image, (cols, rows), interpolation=cv2.INTER_AREA)
        return torch.from_numpy(np.ascontiguousarray(small)).permute(2, 0, 1).clamp(0.0, 1.0)


def what_activity(
    vision: VisionModel, images: torch.Tensor, what_input: str, drive_matrix: torch.Tensor | None = None
) -> torch.Tensor:
    """The what activity ``what_input`` (drive | onoff | code) of a vision model for RGB images.

    With ``drive_matrix`` (the model's :meth:`~dockbot.runtime.vision.VisionModel.drive_matrix`) the drive
    is one product with the centred images.
    """
    if what_input == "code":
        return vision.encode(images)
    drive = vision.drive(images) if drive_matrix is None else vision.preprocessor.center(images) @ drive_matrix
    return torch.cat([drive.clamp_min(0.0), (-drive).clamp_min(0.0)], 1) if what_input == "onoff" else drive


def what_units(units: int, what_input: str, places: int) -> int:
    """How many what units the associator reads for a what sheet of ``units`` and a where area of ``places``."""
    return {"onoff": 2 * units, "deep": places}.get(what_input, units)


def load_eye(path: str | Path) -> Eye:
    """Rebuild the whole eye from a where checkpoint (file or run folder) and the config it carries."""
    payload = load_checkpoint(path, PHASE)
    state = payload["state"]
    try:
        vision = vision_model_from_state(state["vision"]["config"], state["vision"]["state"], payload["path"])
        configs = WhereConfigs.from_config(payload["config"])
        associator = configs.network.build(vision)
        associator.load_state_dict(state["associator"])
        hierarchy = None
        if configs.network.what_input == "deep":
            hierarchy = configs.hierarchy.build()
            hierarchy.load_state_dict(state["hierarchy"])
        threshold = float(state["threshold"])
    except DockbotError:
        raise
    except (KeyError, TypeError, ValueError, RuntimeError) as error:
        raise DockbotError(f"checkpoint {payload['path']} does not match its config: {error}") from None
    if not math.isfinite(threshold):
        raise DockbotError(f"checkpoint {payload['path']} has no 'no orange' threshold")
    net = configs.network
    return Eye(vision, associator, net.relax_steps, configs.readout.window, threshold, net.what_input, hierarchy)


@dataclass(frozen=True)
class HierarchyConfig:
    """``where.hierarchy``: the convolutional what layers of ``what_input: deep`` and their local rule."""

    rule: str = "local"  # local | dfa | backprop (not local: the reference, never the default)
    feedback: str = "readout"  # local rule: a layer's error through its own read-out weights | random (fixed)
    channels: tuple[int, ...] = (16, 16, 16, 16)  # units per place of each layer
    kernel: int = 3
    readout_kernel: int = 3  # side of each layer's read-out: 3 also reads the neighbours' units (1: a place's own)
    position: bool = True  # the first layer also reads each place's row and column
    steps: int = 3000  # training steps (batches of where.training.batch_size), before the associator's
    rate: float = 0.002  # per-synapse normalised rate (see dockbot.networks.hierarchy)
    final_rate_share: float = 0.05  # cosine annealing of the rate to this share

    @classmethod
    def from_mapping(cls, values: Any) -> HierarchyConfig:
        """Build from ``where.hierarchy``, checking the values.

        A section without ``readout_kernel`` was written before read-outs were kernels: its read-outs are 1x1.
        """
        if values and "readout_kernel" not in values:
            values = {**values, "readout_kernel": 1}
        hierarchy = build_section(cls, values, "where.hierarchy")
        if hierarchy.rule not in RULES:
            raise DockbotError(f"where.hierarchy.rule must be one of {list(RULES)}, got {hierarchy.rule!r}")
        if hierarchy.feedback not in FEEDBACKS:
            raise DockbotError(f"where.hierarchy.feedback must be one of {list(FEEDBACKS)}, got {hierarchy.feedback!r}")
        kernel, readout_kernel = hierarchy.kernel, hierarchy.readout_kernel
        if (
            not hierarchy.channels
            or min(hierarchy.channels) < 1
            or min(kernel, readout_kernel) < 1
            or (kernel * readout_kernel % 2 == 0)
        ):
            raise DockbotError(
                "where.hierarchy.channels must be a non-empty list of positive counts, kernel and "
                f"readout_kernel odd, got {list(hierarchy.channels)}, {kernel} and {readout_kernel}"
            )
        if hierarchy.steps < 1 or hierarchy.rate <= 0:
            raise DockbotError("where.hierarchy.steps must be >= 1 and rate > 0")
        if not 0 < hierarchy.final_rate_share <= 1:
            raise DockbotError(f"where.hierarchy.final_rate_share must be in (0, 1], got {hierarchy.final_rate_share}")
        return hierarchy

    def build(self, generator: torch.Generator | None = None) -> ConvHierarchy:
        """An untrained hierarchy with this shape and rule."""
        return ConvHierarchy(self.channels, self.kernel, self.rule, self.feedback, self.readout_kernel,
                             position=self.position, generator=generator)  # fmt: skip

    def rate_at(self, step: int) -> float:
        """The rate at ``step`` (cosine annealing from ``rate``)."""
        return self.rate * cosine_share(step, self.steps, self.final_rate_share)


def cosine_share(step: int, steps: int, final_share: float) -> float:
    """The share of a rate at ``step`` of ``steps``: 1 at the first step, ``final_share`` at the last (cosine)."""
    progress = step / max(steps - 1, 1)
    return final_share + (1 - final_share) * 0.5 * (1 + math.cos(math.pi * progress))


@dataclass(frozen=True)
class WhereNetworkConfig:
    """``where.network``: the associator's blocks and transfer, the target's width, performance relaxation."""

    blocks: tuple[str, ...] = ("what_to_where", "where_to_where")
    transfer: str = "relu"
    where_sigma: float = 1.0  # width (px) of the Gaussian target p^L on the where area
    relax_steps: int = 3  # relaxation steps at performance time (u clamped, p from zero)
    init_scale: float = 0.01  # initial random weights (see Associator)
    what_input: str = "deep"  # deep: the hierarchy | drive: W^bu I | onoff: its halves | code: u (the paper)

    @classmethod
    def from_mapping(cls, values: Any) -> WhereNetworkConfig:
        """Build from ``where.network``, checking the values."""
        net = build_section(cls, values, "where.network")
        unknown = sorted(set(map(str, net.blocks)) - set(BLOCKS))
        if unknown or "what_to_where" not in net.blocks:
            raise DockbotError(f"where.network.blocks must name blocks of {list(BLOCKS)}, what_to_where among them "
                               f"(the where area learns nothing without it); got {list(net.blocks)}")  # fmt: skip
        if net.transfer not in WHERE_TRANSFERS:
            raise DockbotError(f"where.network.transfer must be one of {list(WHERE_TRANSFERS)}, got {net.transfer!r}")
        if net.what_input not in WHAT_INPUTS:
            raise DockbotError(f"where.network.what_input must be one of {list(WHAT_INPUTS)}, got {net.what_input!r}")
        if net.where_sigma <= 0 or net.relax_steps < 1 or net.init_scale < 0:
            raise DockbotError("where.network.where_sigma must be > 0, relax_steps >= 1 and init_scale >= 0")
        return net

    def build(self, vision: VisionModel, generator: torch.Generator | None = None) -> Associator:
        """An untrained associator over the vision model's what sheet and a where area of its input size."""
        _, rows, cols = vision.preprocessor.shape
        units = what_units(vision.network.units, self.what_input, rows * cols)
        return Associator(units, (rows, cols), blocks=tuple(self.blocks), transfer=self.transfer,
                          init_scale=self.init_scale, generator=generator)  # fmt: skip


@dataclass(frozen=True)
class ReadoutConfig:
    """``where.readout``: the sub-pixel read-out and the "no orange in view" decision."""

    window: int = 2  # the peak is fitted on the (2 window + 1)^2 units around the strongest one
    threshold: float | None = None  # strength below which there is no orange (null: chosen on validation scenes)
    calibration_crops: int = 2000  # validation scenes (half without an orange) that choose the threshold

    @classmethod
    def from_mapping(cls, values: Any) -> ReadoutConfig:
        """Build from ``where.readout``, checking the values."""
        readout = build_section(cls, values, "where.readout")
        if readout.window < 1 or readout.calibration_crops < 2:
            raise DockbotError("where.readout.window must be >= 1 and calibration_crops >= 2")
        return readout


@dataclass(frozen=True)
class WhereTrainingConfig:
    """``where.training``: budget, batch, the attractor rule's rate and its relaxation."""

    steps: int = 5000  # the associator's, after a deep eye's hierarchy's
    batch_size: int = 100
    rate: float = 1.0
    final_rate_share: float = 0.05  # the rate falls on a cosine to this share of itself by the last step
    relax_steps: int = 3  # "relaxate activations using W^lat for a couple of steps"
    start: str = "what"  # what: from (u, 0), as at performance | target: from A_orig = (u, p^L) (the paper)
    normalise_rate: bool = True  # divide the rate by the mean squared norm of A_attrac
    validation_crops: int = 500  # held-out crops with an orange for the logged localisation error
    pool_scenes: int | None = 100000  # batches come from this many scenes, drawn once (null: fresh scenes)

    @classmethod
    def from_mapping(cls, values: Any) -> WhereTrainingConfig:
        """Build from ``where.training``, checking the values."""
        training = build_section(cls, values, "where.training")
        if min(training.steps, training.batch_size, training.relax_steps, training.validation_crops) < 1:
            raise DockbotError("where.training steps, batch_size, relax_steps and validation_crops must be >= 1")
        if training.rate <= 0 or not 0 < training.final_rate_share <= 1:
            raise DockbotError("where.training.rate must be > 0 and final_rate_share in (0, 1]")
        if training.pool_scenes is not None and training.pool_scenes < training.batch_size:
            raise DockbotError(f"where.training.pool_scenes ({training.pool_scenes}) must hold at least one batch")
        if training.start not in STARTS:
            raise DockbotError(f"where.training.start must be one of {list(STARTS)}, got {training.start!r}")
        return training

    def rate_at(self, step: int) -> float:
        """The attractor rule's rate at ``step`` (cosine annealing from ``rate``)."""
        return self.rate * cosine_share(step, self.steps, self.final_rate_share)


@dataclass(frozen=True)
class WhereConfigs(ConfigGroup):
    """The typed sections of a resolved where config."""

    orange: OrangeConfig
    scenes: SceneConfig
    network: WhereNetworkConfig
    hierarchy: HierarchyConfig
    readout: ReadoutConfig
    training: WhereTrainingConfig

    GROUP = "where"
