"""Phase vision (Section 2.1): the 'what' area learns a sparse code of natural images by wake-sleep.

``train_vision(cfg, run_dir)`` is the whole program behind ``python train.py phase=vision``: it loads the
photos, fits the preprocessing on training crops, alternates wake and sleep phases to the step budget
with a progress bar, logs to TensorBoard, writes periodic and ``last`` checkpoints that carry the
resolved config, and ends with an evaluation on crops of the held-out photos.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig
from torch.utils.tensorboard import SummaryWriter

from dockbot.checkpoint import load_checkpoint, save_checkpoint
from dockbot.config import build_section, whole_number
from dockbot.data.photos import DataConfig, PhotoSet, load_photo_sets
from dockbot.data.preprocess import PreprocessConfig, Preprocessor
from dockbot.errors import DockbotError, TrainingDiverged
from dockbot.figures import receptive_field_figure, save_rgb_png
from dockbot.networks.helmholtz import TRANSFERS, WakeSleep
from dockbot.phases.common import ConfigGroup, log_hparams, prepare_run_dir, resume_config, save_summary
from dockbot.phases.loop import PhaseLoop
from dockbot.receptive_fields import active_share, field_shares, kurtosis

PHASE = "vision"
POOL_SEED_OFFSET = 7919  # the crop pool's generator is seeded apart from the training generator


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

    steps: int = 36000  # one step = one wake phase and one sleep phase, each on a batch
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

    def receptive_fields(self) -> torch.Tensor:
        """Each unit's W^bu as an RGB patch on the network's input, ``(units, 3, rows, cols)``."""
        return self.network.w_bu.reshape(self.network.units, *self.preprocessor.shape)


def _build(configs: VisionConfigs, seed: int) -> tuple[Preprocessor, WakeSleep, torch.Generator]:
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
    preprocessor, network, _ = _build(VisionConfigs.from_config(config), 0)
    try:
        preprocessor.load_state_dict(state["preprocessor"])
        network.load_state_dict(state["network"])
    except (KeyError, RuntimeError) as error:
        raise DockbotError(f"checkpoint {source} does not match its config: {error}") from None
    return VisionModel(preprocessor, network, config)


@torch.no_grad()
def evaluate_vision(model: VisionModel, crops: torch.Tensor) -> dict[str, Any]:
    """Reconstruction, sparseness and receptive-field shares on RGB crops ``(B, 3, rows, cols)``."""
    x = model.preprocessor(crops)
    code = model.network.recognise(x)
    return {
        "eval_crops": len(crops),
        "reconstruction_error": round(relative_error(x, model.network.generate(code)), 4),
        "active_share": round(active_share(code), 4),
        "kurtosis": None if math.isnan(k := kurtosis(code)) else round(k, 2),  # NaN: every unit silent
        "silent_units": int((code.amax(0) <= 0).sum()),
        "fields": field_shares(model.receptive_fields()).as_dict(),
        "image_fields": field_shares(model.preprocessor.receptive_fields(model.network.w_bu)).as_dict(),
    }


def relative_error(images: torch.Tensor, reconstruction: torch.Tensor) -> float:
    """Summed squared reconstruction error over the images' summed variance (about their mean)."""
    return float((images - reconstruction).pow(2).sum() / (images - images.mean(0)).pow(2).sum().clamp_min(1e-12))


def eval_crops(held_out: PhotoSet, data: DataConfig) -> torch.Tensor:
    """The fixed, seeded set of held-out crops that every evaluation of this data config uses."""
    return held_out.crops(data.eval_crops, torch.Generator().manual_seed(data.eval_seed))


def train_vision(cfg: DictConfig, run_dir: str | Path) -> dict[str, Any]:
    """Train phase vision into ``run_dir`` (resuming from ``cfg.resume`` if set); return the eval summary."""
    run_dir = Path(run_dir)
    cfg, resumed = resume_config(cfg, PHASE, "steps")
    configs = VisionConfigs.from_config(cfg)
    training = configs.training
    split = load_photo_sets(configs.data)
    train_set, held_out = split.train, split.test
    config = prepare_run_dir(cfg, run_dir)
    seed = whole_number(cfg, "seed", 0)
    preprocessor, network, generator = _build(configs, seed)
    model = VisionModel(preprocessor, network, config)
    counters = {"steps": 0, "crops": 0}
    photos = split.record()
    if resumed and resumed.get("photos") != photos:
        raise DockbotError(f"the photos differ from those the checkpoint was trained on ({resumed.get('photos')}); "
                           "a resumed run must see the same photos")  # fmt: skip
    if resumed:
        preprocessor.load_state_dict(resumed["preprocessor"])
        network.load_state_dict(resumed["network"])
        generator.set_state(resumed["generator"])
        counters = dict(resumed["counters"])
    else:
        preprocessor.fit(train_set.crops(configs.preprocess.fit_crops, generator))
    start_steps = counters["steps"]
    draw = _batch_source(train_set, preprocessor, training, seed=seed)
    validation = preprocessor(eval_crops(held_out, configs.data)[:500])
    checkpoints = run_dir / "checkpoints"

    def checkpoint(name: str) -> None:
        state = {"preprocessor": preprocessor.state_dict(), "network": network.state_dict(),
                 "generator": generator.get_state(), "counters": dict(counters), "photos": photos}  # fmt: skip
        save_checkpoint(checkpoints / name, PHASE, config, state)

    window = {"wake": 0.0, "sleep": 0.0, "active": 0.0, "steps": 0}
    with PhaseLoop(PHASE, run_dir, cfg.phase, counters, "steps", training.steps, checkpoint) as loop:
        for _ in loop:
            images = draw(generator)
            share = training.rate_share(counters["steps"])
            wake = network.wake(images, training.wake_rate * share, training.threshold_rate)
            sleep = network.sleep(training.batch_size, training.sleep_rate * share, generator)
            if not math.isfinite(wake.error + sleep.error):
                raise TrainingDiverged(
                    f"vision training diverged at step {counters['steps']}; lower vision.training.wake_rate "
                    f"(now {training.wake_rate}), sleep_rate (now {training.sleep_rate}) or "
                    f"vision.network.wake_relaxation_rate (now {configs.network.wake_relaxation_rate})"
                )
            counters["steps"] += 1
            counters["crops"] += training.batch_size
            for key, value in (("wake", wake.error), ("sleep", sleep.error), ("active", wake.active_share)):
                window[key] += value
            window["steps"] += 1
            if loop.due("log"):
                _log_window(loop.writer, window, network, validation, counters["steps"])
                loop.show(wake=f"{window['wake'] / window['steps']:.3f}")
                window = dict.fromkeys(window, 0.0)
            if loop.due("figure"):
                _log_fields(loop.writer, model, counters["steps"])
        figure = _log_fields(loop.writer, model, counters["steps"])
        save_rgb_png(run_dir / "receptive_fields.png", figure)
        summary = {**evaluate_vision(model, eval_crops(held_out, configs.data)), "held_out": held_out.names,
                   "validation": split.validation.names, "trained_on": train_set.names,
                   "train_seconds": round(loop.seconds, 2), **counters,
                   "crops_per_second": round((counters["steps"] - start_steps) * training.batch_size
                                             / max(loop.seconds, 1e-9), 1)}  # fmt: skip
        _log_summary(loop.writer, config, summary)
        save_summary(
            run_dir,
            summary,
            f"vision: trained {counters['steps']} steps ({counters['crops']} crops) in {loop.seconds:.1f} s",
        )
    return summary


def _batch_source(
    train_set: PhotoSet, preprocessor: Preprocessor, training: TrainingConfig, seed: int
) -> Callable[[torch.Generator], torch.Tensor]:
    """A function that draws one preprocessed training batch with the training generator.

    With a pool, the crops are drawn once from their own seeded generator (so a resumed run rebuilds the
    same pool) and preprocessed once; each batch then picks pool rows, which halves the cost of a step.
    """
    if training.pool_crops is None:
        return lambda generator: preprocessor(train_set.crops(training.batch_size, generator))
    pool_generator = torch.Generator().manual_seed(seed + POOL_SEED_OFFSET)
    with torch.no_grad():
        chunks = [preprocessor(train_set.crops(n, pool_generator))
                  for n in [5000] * (training.pool_crops // 5000) + [training.pool_crops % 5000] if n]  # fmt: skip
    pool = torch.cat(chunks)
    return lambda generator: pool[torch.randint(len(pool), (training.batch_size,), generator=generator)]


def _log_window(writer: SummaryWriter, window: dict, network: WakeSleep, validation: torch.Tensor, step: int) -> None:
    steps = max(window["steps"], 1)
    writer.add_scalar("vision/wake_error", window["wake"] / steps, step)
    writer.add_scalar("vision/sleep_error", window["sleep"] / steps, step)
    writer.add_scalar("vision/active_share", window["active"] / steps, step)
    with torch.no_grad():
        code = network.recognise(validation)
    writer.add_scalar("vision/heldout_error", relative_error(validation, network.generate(code)), step)
    writer.add_scalar("vision/heldout_kurtosis", kurtosis(code), step)


def _log_fields(writer: SummaryWriter, model: VisionModel, step: int) -> Any:
    figure = receptive_field_figure(model.receptive_fields(), model.network.sheet)
    writer.add_image("vision/receptive_fields", figure, step, dataformats="HWC")
    return figure


def _log_summary(writer: SummaryWriter, config: dict, summary: dict[str, Any]) -> None:
    metrics = {
        "eval/reconstruction_error": summary["reconstruction_error"],
        "eval/active_share": summary["active_share"],
        "eval/kurtosis": summary["kurtosis"] if summary["kurtosis"] is not None else math.nan,
        **{f"eval/{key}": value for key, value in summary["fields"].items()},
    }
    for key, value in metrics.items():
        writer.add_scalar(key, value, summary["steps"])
    log_hparams(writer, config, "vision", metrics)
