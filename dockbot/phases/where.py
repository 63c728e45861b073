"""Phase where (Section 2.2): lateral weights W^lat learn to complete the orange's location on the where area.

``train_where(options, run_dir)`` is the whole program behind ``python train.py phase=where``: it loads a
trained vision checkpoint, draws training scenes from the training photos (:mod:`dockbot.data.scenes`:
augmented photo crops, dead-leaves scenes, simulated camera frames, hard negatives) with simulated
oranges, trains a deep eye's convolutional what hierarchy by its local rule (``where.hierarchy``, for
its own steps) and then the associator with the attractor rule to the step budget with a progress bar,
logs to TensorBoard (errors, figures 4b/c and 5), chooses the "no orange" threshold on scenes of the validation
photos, writes checkpoints that carry the vision weights, and ends with an evaluation on crops of the
test photos, which no phase saw.
"""

from __future__ import annotations

import contextlib
import functools
import math
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import torch
from torch.utils.tensorboard import SummaryWriter

from dockbot.checkpoint import load_checkpoint, newest_checkpoint, save_checkpoint
from dockbot.data.orange import OrangeCompositor, Oranges
from dockbot.data.photos import DataConfig, PhotoSet, load_photo_sets
from dockbot.data.pool import draw_chunks
from dockbot.data.scenes import SceneMix
from dockbot.data.stream import BatchStream
from dockbot.errors import DockbotError, TrainingDiverged
from dockbot.figures import lateral_field_figure, relaxation_figure, save_rgb_png
from dockbot.perception import gaussian_at
from dockbot.phases.common import (
    log_hparams,
    prepare_run_dir,
    resume_config,
    resuming,
    save_summary,
    usable_cores,
)
from dockbot.phases.loop import PhaseLoop
from dockbot.phases.options import TrainOptions, WherePhase
from dockbot.runtime.eye import PHASE, Eye, WhereConfigs, WhereTrainingConfig
from dockbot.runtime.vision import vision_model_from_state
from dockbot.world.docking import WorldConfig

CALIBRATION_SEED_OFFSET = 104729  # the threshold's calibration crops are drawn apart from training
SCENE_POOL_SEED_OFFSET = 7919  # and so is the pool of training scenes
HIERARCHY_SEED_OFFSET = 31337  # a deep eye's initial and fixed feedback weights


def targets(oranges: Oranges, shape: tuple[int, int], sigma: float) -> torch.Tensor:
    """p^L: a unit-peak Gaussian at each present orange's centre, all zero where there is none."""
    rows, cols = shape
    return gaussian_at(oranges.col, oranges.row, cols, rows, sigma) * oranges.present[:, None, None]


def localisation_errors(eye: Eye, trajectory: torch.Tensor, oranges: Oranges) -> dict[str, torch.Tensor]:
    """Distance (px) between the read-out and the true centre after the first and the last relaxation step.

    ``trajectory`` is the where codes at each step, as :meth:`Eye.relax` returns them.
    """
    errors = {}
    for name, where in (("first", trajectory[0]), ("last", trajectory[-1])):
        sighting = eye.read(where)
        errors[name] = torch.hypot(sighting.col - oranges.col, sighting.row - oranges.row)
    return errors


def choose_threshold(strength: torch.Tensor, present: torch.Tensor) -> float:
    """The strength threshold that minimises the mean of the missed and the false-orange rates."""
    values = strength.double().sort().values
    candidates = torch.cat([values[:1] - 1e-6, (values[1:] + values[:-1]) / 2, values[-1:] + 1e-6])
    found = strength.double()[None, :] >= candidates[:, None]
    missed = (~found & present[None, :]).sum(1) / present.sum().clamp_min(1)
    false = (found & ~present[None, :]).sum(1) / (~present).sum().clamp_min(1)
    return float(candidates[torch.argmin(missed + false)])


def resolve_vision(options: TrainOptions) -> Path:
    """The vision checkpoint to start from: ``vision_checkpoint``, or the newest vision run under ``runs_root``."""
    if options.vision_checkpoint:
        return Path(options.vision_checkpoint)
    return newest_checkpoint(options.runs_root, "vision")


def train_where(
    options: TrainOptions, run_dir: str | Path, before_associator: Callable[[], None] | None = None
) -> dict[str, Any]:
    """Train phase where into ``run_dir`` (resuming from ``options.resume`` if set); return the eval summary.

    ``before_associator`` is called once, before the associator's first step in this run: after the pool of
    training scenes is drawn (on every core) and a deep eye's hierarchy has learnt (on
    ``phase.hierarchy_threads``); the main job starts its rl phase beside the training from there.
    """
    run_dir = Path(run_dir)
    options, resumed = resume_config(options, PHASE, "steps")
    phase = options.settings(WherePhase)
    configs = WhereConfigs.from_config(options.config)
    training, readout = configs.training, configs.readout
    if resumed:
        vision_record = resumed["vision"]
    else:
        source = load_checkpoint(resolve_vision(options), "vision")
        vision_record = {"path": source["path"], "config": source["config"],
                         "state": {k: source["state"][k] for k in ("preprocessor", "network")},
                        "photos": source["state"].get("photos")}  # fmt: skip
    vision = vision_model_from_state(vision_record["config"], vision_record["state"], vision_record["path"])
    split = load_photo_sets(DataConfig.from_mapping(vision_record["config"]["vision"]["data"]))
    train_set, held_out = split.train, split.test
    _check_unseen(vision_record, split.validation.names + held_out.names)
    photos = split.record()
    options = options.with_config(vision=vision_record["config"]["vision"])  # names the vision it really uses
    config = prepare_run_dir(options, run_dir)
    seed = options.seed
    generator = torch.Generator().manual_seed(seed)
    associator = configs.network.build(vision, generator)
    compositor = OrangeCompositor(configs.orange)
    world = WorldConfig.from_mapping(options.config["world"])
    scenes = SceneMix(configs.scenes, train_set, compositor, world)
    validation_scenes = SceneMix(configs.scenes, split.validation, compositor, world)
    counters = {"steps": 0, "images": 0}
    threshold = readout.threshold if readout.threshold is not None else math.inf
    if resumed:
        if resumed.get("photos") != photos:
            raise DockbotError("the photos differ from those the checkpoint was trained on; a resumed run must see "
                               "the same photos")  # fmt: skip
        with resuming(options.resume):
            associator.load_state_dict(resumed["associator"])
            generator.set_state(resumed["generator"])
            counters, threshold = dict(resumed["counters"]), float(resumed["threshold"])
    deep = configs.network.what_input == "deep"
    hierarchy = configs.hierarchy.build(torch.Generator().manual_seed(seed + HIERARCHY_SEED_OFFSET)) if deep else None
    if resumed and deep:
        with resuming(options.resume):
            hierarchy.load_state_dict(resumed["hierarchy"])
            hierarchy.load_extra_state(resumed["hierarchy_rates"])
    eye = Eye(vision, associator, configs.network.relax_steps, readout.window, threshold, configs.network.what_input,
              hierarchy)  # fmt: skip
    # A deep eye's hierarchy learns first, for its own steps; then the associator learns on its fixed what activity.
    hierarchy_steps = configs.hierarchy.steps if deep else 0
    shape = associator.where_shape
    validation = _validation_set(split.validation, compositor, training.validation_crops, seed)
    calibration = (
        None if readout.threshold is not None else _calibration_set(validation_scenes, readout.calibration_crops, seed)
    )
    checkpoints = run_dir / "checkpoints"

    calibrated_at = {"steps": -1}
    # The scene mix takes longer to draw than the associator to learn from: every core draws a pool of
    # scenes once, or (no pool) a spare core draws each batch ahead.
    spare_cores = phase.scene_worker and usable_cores() > torch.get_num_threads()
    pool_seconds = 0.0
    if training.pool_scenes is None:
        stream = BatchStream(functools.partial(scenes, training.batch_size), generator, worker=spare_cores)
        what_of = eye.what
    else:
        started = time.perf_counter()
        pool = _scene_pool(eye, scenes, training.pool_scenes, seed, usable_cores() if spare_cores else 1)
        pool_seconds = time.perf_counter() - started
        stream = BatchStream(functools.partial(_pool_batch, pool, training.batch_size), generator, worker=False)
        what_of = _same
    # The vision weights stay as they are, and so does a hierarchy once it has learnt: the what activity of
    # the logged crops (and of a pool of images) is computed once, when the associator starts learning.
    fixed_what: dict[str, torch.Tensor] = {}

    def validation_what() -> torch.Tensor:
        if "validation" not in fixed_what:
            fixed_what["validation"] = eye.what(validation[0])
        return fixed_what["validation"]

    def checkpoint(name: str) -> None:
        # Every checkpoint is a usable eye: an unfinished run's threshold is chosen on its weights of now
        # (once per weights: the numbered checkpoint and last.pt share it).
        if readout.threshold is None and calibrated_at["steps"] != counters["steps"]:
            eye.threshold = _calibrate(eye, *calibration)
            calibrated_at["steps"] = counters["steps"]
        state = {"associator": associator.state_dict(), "vision": vision_record, "threshold": eye.threshold,
                 "generator": stream.state, "counters": dict(counters), "photos": photos}  # fmt: skip
        if hierarchy is not None:
            state |= {"hierarchy": hierarchy.state_dict(), "hierarchy_rates": hierarchy.extra_state()}
        save_checkpoint(checkpoints / name, PHASE, config, state)

    threads = torch.get_num_threads()
    hierarchy_threads = _hierarchy_threads(phase, threads)

    def start_associator() -> None:
        if deep and training.pool_scenes is not None:
            pool[0] = _what_in_chunks(eye, pool[0])  # the next batches are what activity
        torch.set_num_threads(threads)
        if before_associator is not None:
            before_associator()

    window = {"where": 0.0, "joint": 0.0, "hierarchy": 0.0, "steps": 0}
    start_steps = counters["steps"]
    total = hierarchy_steps + training.steps
    with (
        stream,
        _threads_restored(),
        PhaseLoop(PHASE, run_dir, phase, counters, "steps", total, checkpoint) as loop,
    ):
        if counters["steps"] < hierarchy_steps:
            torch.set_num_threads(hierarchy_threads)
        for _ in loop:
            step = counters["steps"]
            if step == max(hierarchy_steps, start_steps):
                start_associator()
            examples, oranges = next(stream)
            target = targets(oranges, shape, configs.network.where_sigma)
            if step < hierarchy_steps:
                images = _as_images(examples)
                error = hierarchy.learn(images, target, configs.hierarchy.rate_at(step)).error
                if not math.isfinite(error):
                    raise TrainingDiverged(f"where training diverged at step {step}; lower where.hierarchy.rate "
                                           f"(now {configs.hierarchy.rate})")  # fmt: skip
                window["hierarchy"] += error
            else:
                stats = associator.learn(
                    what_of(examples),
                    target,
                    training.relax_steps,
                    training.rate_at(step - hierarchy_steps),
                    training.start,
                    training.normalise_rate,
                )
                if not math.isfinite(stats.error):
                    raise TrainingDiverged(f"where training diverged at step {step}; "
                                           f"lower where.training.rate (now {training.rate})")  # fmt: skip
                window["where"] += stats.where_error
                window["joint"] += stats.error
            counters["steps"] += 1
            counters["images"] += training.batch_size
            window["steps"] += 1
            if loop.due("log"):
                if step < hierarchy_steps:
                    loop.writer.add_scalar("where/hierarchy_error", window["hierarchy"] / window["steps"], step + 1)
                    loop.show(hierarchy_error=f"{window['hierarchy'] / window['steps']:.5f}")
                else:
                    errors = _log_window(loop.writer, window, eye, validation_what(), validation[1], step + 1)
                    loop.show(median_px=f"{errors['last'].median():.2f}")
                window = dict.fromkeys(window, 0.0)
            if loop.due("figure"):
                _log_figures(loop.writer, eye, validation, counters["steps"])
        figures = _log_figures(loop.writer, eye, validation, counters["steps"])
        save_rgb_png(run_dir / "relaxation.png", figures["relaxation"], zoom=2)
        save_rgb_png(run_dir / "where_fields.png", figures["fields"], zoom=3)
        images = (counters["steps"] - start_steps) * training.batch_size
        summary = {**evaluate_eye(eye, held_out, compositor, configs.network.where_sigma, training, seed),
                   "threshold": round(eye.threshold, 5), **split.names(),
                   "vision_checkpoint": vision_record["path"], "train_seconds": round(loop.seconds, 2),
                   "pool_seconds": round(pool_seconds, 2), **counters, "hierarchy_steps": hierarchy_steps,
                   "images_per_second": loop.rate(images)}  # fmt: skip
        _log_summary(loop.writer, config, summary)
        trained = f"where: trained {counters['steps']} steps ({counters['images']} images) in {loop.seconds:.1f} s"
        save_summary(run_dir, summary, trained)
    return summary


def evaluate_eye(eye: Eye, photos: PhotoSet, compositor: OrangeCompositor, sigma: float,
                 training: WhereTrainingConfig, seed: int, count: int = 2000) -> dict[str, Any]:  # fmt: skip
    """Localisation error (median, 95th percentile; first and last step), decision rates and the errors.

    On ``count`` seeded crops of ``photos``, half with an orange, half without. Localisation errors are over
    the crops with an orange that the eye found. ``association_error`` is the training rule's error (where
    area relaxed from A_orig as in ``training``); ``completion_error`` compares the performance relaxation
    (p from zero) with p^L.
    """
    generator = torch.Generator().manual_seed(seed + 1)
    images, oranges = compositor(photos.crops(count, generator), generator, absent_share=0.5)
    what, trajectory = eye.relax(images)  # one relaxation serves every figure below
    errors = localisation_errors(eye, trajectory, oranges)
    sighting = eye.read(trajectory[-1])
    present, found = oranges.present, sighting.found
    hits = present & found
    summary: dict[str, Any] = {"eval_images": count}
    for step in ("first", "last"):
        chosen = errors[step][hits]  # none found: no error to report (None, NaN to a sweeper)
        summary[f"median_px_{step}"] = round(float(chosen.median()), 3) if len(chosen) else None
        summary[f"p95_px_{step}"] = round(float(chosen.quantile(0.95)), 3) if len(chosen) else None
    summary["missed_rate"] = round(float((present & ~found).sum() / present.sum().clamp_min(1)), 4)
    summary["false_rate"] = round(float((~present & found).sum() / (~present).sum().clamp_min(1)), 4)
    target = targets(oranges, eye.associator.where_shape, sigma)
    with torch.no_grad():
        stats = eye.associator.stats(*eye.associator.attract(what, target, training.relax_steps, training.start))
    summary["association_error"] = round(stats.where_error, 4)  # as in training: relaxed from A_orig
    completion = (trajectory[-1] - target).pow(2).sum() / target.pow(2).sum()
    summary["completion_error"] = round(float(completion), 4)
    return summary


def _scene_pool(eye: Eye, scenes: SceneMix, count: int, seed: int, workers: int) -> list:
    """``[examples, oranges]`` of ``count`` training scenes, drawn by ``workers`` processes.

    For an eye without a hierarchy only the what activity is kept (the vision weights are fixed in this
    phase), a quarter of a scene's size. A deep eye's hierarchy learns on the scenes themselves: they are
    kept as 8-bit images (a camera's depth), a quarter of their float size, until the hierarchy has learnt.
    """
    examples, oranges = [], []
    for images, drawn in draw_chunks(scenes, count, seed + SCENE_POOL_SEED_OFFSET, workers):
        examples.append(_to_bytes(images) if eye.hierarchy is not None else eye.what(images))
        oranges.append(drawn)
    return [torch.cat(examples), Oranges.cat(oranges)]


def _pool_batch(pool: list, batch: int, generator: torch.Generator) -> tuple:
    """A batch of ``batch`` pool examples, chosen with ``generator``, from what the pool holds now."""
    examples, oranges = pool
    index = torch.randint(len(examples), (batch,), generator=generator)
    return examples[index], oranges.take(index)


def _to_bytes(images: torch.Tensor) -> torch.Tensor:
    return (images * 255).round_().to(torch.uint8)


def _as_images(examples: torch.Tensor) -> torch.Tensor:
    """RGB floats in [0, 1] from pool examples (8-bit) or fresh scenes."""
    return examples.float() / 255 if examples.dtype == torch.uint8 else examples


def _hierarchy_threads(phase: WherePhase, threads: int) -> int:
    """``phase.hierarchy_threads`` (unset: ``threads``, the run's), at most the usable cores."""
    return threads if phase.hierarchy_threads is None else min(phase.hierarchy_threads, usable_cores())


@contextlib.contextmanager
def _threads_restored() -> Iterator[None]:
    """Give torch back its number of threads of now on the way out, however the block ends."""
    threads = torch.get_num_threads()
    try:
        yield
    finally:
        torch.set_num_threads(threads)


def _what_in_chunks(eye: Eye, images: torch.Tensor, chunk: int = 4096) -> torch.Tensor:
    """The what activity of 8-bit images, a chunk at a time (a float copy of the whole pool is not needed)."""
    return torch.cat([eye.what(_as_images(images[i : i + chunk])) for i in range(0, len(images), chunk)])


def _same(what: torch.Tensor) -> torch.Tensor:
    return what


def _check_unseen(vision_record: dict, names: list[str]) -> None:
    """Refuse a vision checkpoint that trained on photos this run validates or tests on."""
    trained = {name for name, _ in (vision_record.get("photos") or {}).get("train", [])}
    seen = sorted(trained & set(names))
    if seen:
        raise DockbotError(f"the vision checkpoint {vision_record['path']} trained on {seen}, which this where run "
                           "validates or tests on; train phase vision again with this data split")  # fmt: skip


def _validation_set(photos: PhotoSet, compositor: OrangeCompositor, count: int, seed: int) -> tuple:
    """Crops of the validation photos, each with an orange: the logged localisation error."""
    generator = torch.Generator().manual_seed(seed + 2)
    return compositor(photos.crops(count, generator), generator, absent_share=0.0)


def _calibration_set(scenes: SceneMix, count: int, seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    """The threshold's scenes of the validation photos (half without an orange): images, orange or not."""
    generator = torch.Generator().manual_seed(seed + CALIBRATION_SEED_OFFSET)
    images, oranges = scenes(count, generator, absent_share=0.5)
    return images, oranges.present


def _calibrate(eye: Eye, images: torch.Tensor, present: torch.Tensor) -> float:
    """Choose the "no orange" threshold on the calibration scenes (:func:`_calibration_set`)."""
    return choose_threshold(eye.read(eye.relax(images)[1][-1]).strength, present)


def _log_window(writer: SummaryWriter, window: dict, eye: Eye, what: torch.Tensor, oranges: Oranges,
                step: int) -> dict:  # fmt: skip
    steps = max(window["steps"], 1)
    writer.add_scalar("where/association_error", window["where"] / steps, step)
    writer.add_scalar("where/joint_error", window["joint"] / steps, step)
    errors = localisation_errors(eye, eye.complete(what), oranges)
    for name, values in errors.items():
        writer.add_scalar(f"where/median_px_{name}", float(values.median()), step)
        writer.add_scalar(f"where/p95_px_{name}", float(values.quantile(0.95)), step)
    return errors


def _log_figures(writer: SummaryWriter, eye: Eye, validation: tuple, step: int, examples: int = 6) -> dict:
    images = validation[0][:examples]
    what, trajectory = eye.relax(images)
    what_to_where = eye.associator.block("what_to_where")
    if eye.what_input == "onoff":  # on the sheet: the drive (ON - OFF), and each weight to it (ON - OFF)
        units = eye.vision.network.units
        what, what_to_where = what[:, :units] - what[:, units:], what_to_where[:, :units] - what_to_where[:, units:]
    figures = {
        "relaxation": relaxation_figure(images, what, eye.what_sheet, trajectory[0], trajectory[-1]),
        "fields": lateral_field_figure(
            what_to_where,
            eye.associator.block("where_to_where"),
            eye.what_sheet,
            eye.associator.where_shape,
        ),
    }
    writer.add_image("where/relaxation", figures["relaxation"], step, dataformats="HWC")
    writer.add_image("where/lateral_fields", figures["fields"], step, dataformats="HWC")
    return figures


def _log_summary(writer: SummaryWriter, config: dict, summary: dict[str, Any]) -> None:
    keys = ("median_px_first", "p95_px_first", "median_px_last", "p95_px_last", "missed_rate", "false_rate",
            "association_error", "completion_error")  # fmt: skip
    metrics = {f"eval/{k}": summary[k] if summary[k] is not None else math.nan for k in keys}
    for key, value in metrics.items():
        writer.add_scalar(key, value, summary["steps"])
    log_hparams(writer, config, "where", metrics)
