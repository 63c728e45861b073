"""The trained 'what' area as deployment loads it: preprocessing and the wake-sleep network, with its config.

:class:`VisionConfigs` is the schema of the ``vision`` config group, which the trainer
(:mod:`dockbot.phases.vision`) and every loader share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from dockbot.checkpoint import load_checkpoint
from dockbot.config import ConfigGroup, build_section
from dockbot.data.photos import DataConfig
from dockbot.data.preprocess import PreprocessConfig, Preprocessor
from dockbot.errors import DockbotError
from dockbot.networks.helmholtz import TRANSFERS, WakeSleep

PHASE = "vision"


@dataclass(frozen=True)
class NetworkConfig:
    """``vision.network``: the 'what' sheet, its transfer function and the sleep phase's generator."""

    sheet_rows: int = 16
    sheet_cols: int = 16
    transfer: str = "hard_threshold"
    threshold: float = 0.1
    code_active_share: float = 0.04
    code_amplitude: float = 0.2
    topographic_sigma: float = 0.0
    sleep_noise: float = 3.0
    td_column_norm: float | None = 1.0
    wake_relaxation_steps: int = 0
    wake_relaxation_rate: float = 1.0

    @classmethod
    def from_mapping(cls, values: Any) -> NetworkConfig:
        """Build from ``vision.network``, checking the values."""
        net = build_section(cls, values, "vision.network")
        if net.transfer not in TRANSFERS:
            raise DockbotError(f"vision.network.transfer must be one of {list(TRANSFERS)}, got {net.transfer!r}")
        if min(net.sheet_rows, net.sheet_cols) < 1:
            raise DockbotError("vision.network.sheet_rows and sheet_cols must be at least 1")
        if net.threshold < 0:
            raise DockbotError(f"vision.network.threshold must be >= 0 (a code is never negative), got {net.threshold}")
        if not 0 < net.code_active_share <= 1 or net.code_amplitude <= 0:
            raise DockbotError("vision.network.code_active_share must be in (0, 1] and code_amplitude positive")
        if net.topographic_sigma < 0 or net.sleep_noise < 0 or (net.td_column_norm or 1) <= 0:
            raise DockbotError("vision.network.topographic_sigma and sleep_noise must be >= 0, td_column_norm > 0")
        if net.wake_relaxation_steps < 0 or not 0 < net.wake_relaxation_rate <= 1:
            raise DockbotError("vision.network.wake_relaxation_steps must be >= 0 and wake_relaxation_rate in (0, 1], "
                               f"got {net.wake_relaxation_steps} and {net.wake_relaxation_rate}")  # fmt: skip
        return net

    def build(self, inputs: int, generator: torch.Generator) -> WakeSleep:
        """The network for preprocessed images of length ``inputs``, with weights drawn from ``generator``."""
        return WakeSleep(
            inputs, (self.sheet_rows, self.sheet_cols), transfer=self.transfer, threshold=self.threshold,
            code_active_share=self.code_active_share, code_amplitude=self.code_amplitude,
            topographic_sigma=self.topographic_sigma, sleep_noise=self.sleep_noise,
            td_column_norm=self.td_column_norm, wake_relaxation_steps=self.wake_relaxation_steps,
            wake_relaxation_rate=self.wake_relaxation_rate, generator=generator,
        )  # fmt: skip


@dataclass(frozen=True)
class TrainingConfig:
    """``vision.training``: budget, batch and the rates of the two local rules (and of homeostasis)."""

    steps: int = 24000  # one step = one wake phase and one sleep phase, each on a batch
    batch_size: int = 100
    wake_rate: float = 15.0
    sleep_rate: float = 8.0
    final_rate_share: float = 0.05  # both rates fall on a cosine to this share of themselves by the last step
    threshold_rate: float = 0.01  # homeostasis of the thresholds toward code_active_share (0: off)
    pool_crops: int | None = 60000  # batches come from this many crops, preprocessed once (null: fresh crops)

    def rate_share(self, step: int) -> float:
        """The share of the initial rates used at ``step`` (cosine annealing, 1 at the first step)."""
        progress = step / max(self.steps - 1, 1)
        return self.final_rate_share + (1 - self.final_rate_share) * 0.5 * (1 + math.cos(math.pi * progress))

    @classmethod
    def from_mapping(cls, values: Any) -> TrainingConfig:
        """Build from ``vision.training``, checking the values."""
        training = build_section(cls, values, "vision.training")
        if training.steps < 1 or training.batch_size < 1:
            raise DockbotError("vision.training.steps and batch_size must be at least 1")
        if training.wake_rate <= 0 or training.sleep_rate <= 0 or training.threshold_rate < 0:
            raise DockbotError("vision.training rates must be positive (threshold_rate: >= 0)")
        if training.pool_crops is not None and training.pool_crops < training.batch_size:
            raise DockbotError(f"vision.training.pool_crops ({training.pool_crops}) must hold at least one batch")
        if not 0 < training.final_rate_share <= 1:
            raise DockbotError(f"vision.training.final_rate_share must be in (0, 1], got {training.final_rate_share}")
        return training


@dataclass(frozen=True)
class VisionConfigs(ConfigGroup):
    """The typed sections of a resolved vision config."""

    data: DataConfig
    preprocess: PreprocessConfig
    network: NetworkConfig
    training: TrainingConfig

    GROUP = "vision"


@dataclass
class VisionModel:
    """The trained eye up to the 'what' area: preprocessing and the wake-sleep network, with their config."""

    preprocessor: Preprocessor
    network: WakeSleep
    config: dict

    @torch.no_grad()
    def encode(self, images: torch.Tensor) -> torch.Tensor:
        """The 'what' code u of RGB images in [0, 1], ``(B, 3, rows, cols)`` → ``(B, units)``."""
        return self.network.recognise(self.preprocessor(images))

    @torch.no_grad()
    def drive(self, images: torch.Tensor) -> torch.Tensor:
        """The what units' input W^bu I before the sparse transfer function, ``(B, units)``."""
        return self.network.drive(self.preprocessor(images))

    def drive_matrix(self) -> torch.Tensor | None:
        """The drive as one product with the centred image, ``(inputs, units)``; None for nonlinear preprocessing."""
        linear = self.preprocessor.linear_map()
        return None if linear is None else linear @ self.network.w_bu.T

    def receptive_fields(self) -> torch.Tensor:
        """Each unit's W^bu as an RGB patch on the network's input, ``(units, 3, rows, cols)``."""
        return self.network.w_bu.reshape(self.network.units, *self.preprocessor.shape)


def build_vision(configs: VisionConfigs, seed: int) -> tuple[Preprocessor, WakeSleep, torch.Generator]:
    """An untrained preprocessor and network for ``configs``, and the generator (seeded) that drew the weights."""
    data = configs.data
    preprocessor = Preprocessor(configs.preprocess, (3, data.crop_rows, data.crop_cols))
    generator = torch.Generator().manual_seed(seed)
    return preprocessor, configs.network.build(preprocessor.size, generator), generator


def load_vision_model(path: str | Path) -> VisionModel:
    """Rebuild the trained eye up to the what area from a vision checkpoint and its config alone."""
    payload = load_checkpoint(path, PHASE)
    return vision_model_from_state(payload["config"], payload["state"], payload["path"])


def vision_model_from_state(config: dict, state: dict, source: str) -> VisionModel:
    """Rebuild a :class:`VisionModel` from a resolved vision config and its saved weights (from ``source``)."""
    preprocessor, network, _ = build_vision(VisionConfigs.from_config(config), 0)
    try:
        preprocessor.load_state_dict(state["preprocessor"])
        network.load_state_dict(state["network"])
    except (KeyError, RuntimeError) as error:
        raise DockbotError(f"checkpoint {source} does not match its config: {error}") from None
    return VisionModel(preprocessor, network, config)
