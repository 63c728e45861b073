"""Phase vision (Section 2.1): the 'what' area learns a sparse code of natural images by wake-sleep.

``train_vision(options, run_dir)`` is the whole program behind ``python train.py phase=vision``: it loads the
photos, fits the preprocessing on training crops, alternates wake and sleep phases to the step budget
with a progress bar, logs to TensorBoard, writes periodic and ``last`` checkpoints that carry the
resolved config, and ends with an evaluation on crops of the held-out photos.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from contextlib import nullcontext
from pathlib import Path
from typing import Any

import torch
from torch.utils.tensorboard import SummaryWriter

from dockbot.checkpoint import save_checkpoint
from dockbot.data.photos import DataConfig, PhotoSet, load_photo_sets
from dockbot.data.preprocess import Preprocessor
from dockbot.errors import DockbotError, TrainingDiverged
from dockbot.figures import receptive_field_figure, save_rgb_png
from dockbot.networks.helmholtz import Dream, WakeSleep
from dockbot.phases import common
from dockbot.phases.common import (
    log_hparams,
    prepare_run_dir,
    resume_config,
    resuming,
    save_summary,
)
from dockbot.phases.loop import PhaseLoop
from dockbot.phases.options import TrainOptions, VisionPhase
from dockbot.receptive_fields import active_share, field_shares, kurtosis
from dockbot.runtime.vision import PHASE, TrainingConfig, VisionConfigs, VisionModel, build_vision

POOL_SEED_OFFSET = 7919  # the crop pool's generator is seeded apart from the training generator
DREAM_SEED_OFFSET = 104729  # so are the sleep phase's codes
NOISE_SEED_OFFSET = 130363  # and its pixel noise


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


def train_vision(options: TrainOptions, run_dir: str | Path) -> dict[str, Any]:
    """Train phase vision into ``run_dir`` (resuming from ``options.resume`` if set); return the eval summary."""
    run_dir = Path(run_dir)
    options, resumed = resume_config(options, PHASE, "steps")
    configs = VisionConfigs.from_config(options.config)
    training = configs.training
    split = load_photo_sets(configs.data)
    train_set, held_out = split.train, split.test
    config = prepare_run_dir(options, run_dir)
    seed = options.seed
    preprocessor, network, generator = build_vision(configs, seed)
    model = VisionModel(preprocessor, network, config)
    counters = {"steps": 0, "crops": 0}
    dream_generator = torch.Generator().manual_seed(seed + DREAM_SEED_OFFSET)
    noise_generator = torch.Generator().manual_seed(seed + NOISE_SEED_OFFSET)
    photos = split.record()
    if resumed and resumed.get("photos") != photos:
        raise DockbotError(f"the photos differ from those the checkpoint was trained on ({resumed.get('photos')}); "
                           "a resumed run must see the same photos")  # fmt: skip
    if resumed:
        with resuming(options.resume):
            preprocessor.load_state_dict(resumed["preprocessor"])
            network.load_state_dict(resumed["network"])
            generator.set_state(resumed["generator"])
            counters = dict(resumed["counters"])
            # A checkpoint from before the sleep draws had their own generators: fresh, seeded streams.
            for name, generator_of, offset in (("dream_generator", dream_generator, DREAM_SEED_OFFSET),
                                               ("noise_generator", noise_generator, NOISE_SEED_OFFSET)):  # fmt: skip
                if name in resumed:
                    generator_of.set_state(resumed[name])
                else:
                    generator_of.manual_seed(seed + offset + counters["steps"])
    else:
        preprocessor.fit(train_set.crops(configs.preprocess.fit_crops, generator))
    start_steps = counters["steps"]
    draw = _batch_source(train_set, preprocessor, training, seed=seed)
    validation = preprocessor(eval_crops(held_out, configs.data)[:500])
    checkpoints = run_dir / "checkpoints"

    def checkpoint(name: str) -> None:
        state = {"preprocessor": preprocessor.state_dict(), "network": network.state_dict(),
                 "generator": generator.get_state(), **dreams.state(), "counters": dict(counters),
                 "photos": photos}  # fmt: skip
        save_checkpoint(checkpoints / name, PHASE, config, state)

    window = {"wake": 0.0, "sleep": 0.0, "active": 0.0, "steps": 0}
    dreams = DreamDraws(network, training.batch_size, dream_generator, noise_generator)  # checkpoint() reads it
    # With a core to spare, each step's sleep phase runs on a thread beside its wake phase (the same weights;
    # so a checkpoint from before the setting resumes with it on).
    phase = options.settings(VisionPhase)
    sleep_beside = phase.sleep_beside and common.usable_cores() >= 2 * torch.get_num_threads()
    with (
        ThreadPoolExecutor(1, thread_name_prefix="dockbot-sleep") if sleep_beside else nullcontext() as beside,
        PhaseLoop(PHASE, run_dir, phase, counters, "steps", training.steps, checkpoint) as loop,
    ):
        for _ in loop:
            images = draw(generator)
            share = training.rate_share(counters["steps"])
            rates = (training.wake_rate * share, training.sleep_rate * share, training.threshold_rate)
            wake, sleep = network.wake_sleep(
                images, dreams.take(), *rates, beside=beside, after_wake=dreams.draw_noise, after_sleep=dreams.draw_code
            )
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
        crops = (counters["steps"] - start_steps) * training.batch_size
        summary = {**evaluate_vision(model, eval_crops(held_out, configs.data)), **split.names(),
                   "train_seconds": round(loop.seconds, 2), **counters,
                   "crops_per_second": loop.rate(crops)}  # fmt: skip
        _log_summary(loop.writer, config, summary)
        trained = f"vision: trained {counters['steps']} steps ({counters['crops']} crops) in {loop.seconds:.1f} s"
        save_summary(run_dir, summary, trained)
    return summary


class DreamDraws:
    """The sleep phases' random numbers, each step's drawn during the step before.

    The codes come from one generator and the pixel noise from another, so that the wake-sleep step can
    draw the next codes on the sleep phase's thread and the next noise on the wake phase's, each once its
    phase has learnt (:meth:`WakeSleep.wake_sleep`'s ``after_sleep`` and ``after_wake``): then neither
    waits for a third thread, and the draws are the same whichever thread makes them. :meth:`state` holds
    both generators' states before the draws not yet taken, so a checkpoint of it resumes to the same draws.
    """

    def __init__(self, network: WakeSleep, batch: int, codes: torch.Generator, noise: torch.Generator) -> None:
        self._network, self._batch, self._codes, self._noise = network, batch, codes, noise
        self.draw_code()
        self.draw_noise()

    def draw_code(self) -> None:
        """Draw the next sleep phase's codes (sleep step 1)."""
        self._code_state = self._codes.get_state()
        self._code = self._network.sample_code(self._batch, self._codes)

    def draw_noise(self) -> None:
        """Draw the next sleep phase's pixel noise (sleep step 2)."""
        self._noise_state = self._noise.get_state()
        self._pixel_noise = self._network.sample_noise(self._batch, self._noise)

    def take(self) -> Dream:
        """The dream of the step now beginning: the codes and the noise drawn last."""
        return Dream(self._code, self._pixel_noise)

    def state(self) -> dict[str, torch.Tensor]:
        """The generators' states from which the dream not yet taken was drawn (for a checkpoint)."""
        return {"dream_generator": self._code_state, "noise_generator": self._noise_state}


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
    pool = _crop_pool(train_set, preprocessor, training.pool_crops, pool_generator)
    return lambda generator: pool.index_select(0, torch.randint(len(pool), (training.batch_size,), generator=generator))


def _crop_pool(train_set: PhotoSet, preprocessor: Preprocessor, crops: int, generator: torch.Generator,
               chunk: int = 5000) -> torch.Tensor:  # fmt: skip
    """``crops`` preprocessed crops, drawn ``chunk`` at a time with ``generator``.

    The chunks are drawn here, in order, and preprocessed on one thread for every ``torch_threads``
    cores (two on 2 cores by default). Each chunk is preprocessed alone with the run's thread count, so it
    gets the same floats on whichever thread and however many there are: the pool does not depend on the
    core count. On 2 cores that takes 1.5 s instead of 2.5 s. Raw crops are drawn at most one chunk ahead
    of the threads, so they need little memory.
    """
    threads = torch.get_num_threads()
    workers = max(1, common.usable_cores() // threads)
    sizes = [chunk] * (crops // chunk) + ([crops % chunk] if crops % chunk else [])
    # A new thread's OpenMP count is not the process's: without the initializer each op would use every core.
    with ThreadPoolExecutor(workers, thread_name_prefix="dockbot-pool", initializer=torch.set_num_threads,
                            initargs=(threads,)) as pool:  # fmt: skip
        preprocess, pending, done = torch.no_grad()(preprocessor), [], []  # grad mode is each thread's own
        for size in sizes:
            pending.append(pool.submit(preprocess, train_set.crops(size, generator)))
            if len(pending) > workers + 1:
                done.append(pending.pop(0).result())
        return torch.cat(done + [future.result() for future in pending])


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
