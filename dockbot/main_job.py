"""The main job, ``python train.py`` (``phase=all``): vision -> where -> rl -> the whole network in the loop.

Every phase runs as it would alone, each into its own sub-folder of the job's run folder (``vision/``,
``where/``, ``rl/``: each a complete run with its resolved config, TensorBoard events, checkpoints and
figures); the where phase starts from this job's vision checkpoint. Then ``loop/`` holds the closed-loop
evaluations in the simulator: camera -> eye -> motor units on the rl phase's evaluation starts, beside
the paper's shortcut on the same starts (the rl phase's own evaluation), in unseen scenes: one run for
each test photo (which neither the vision nor the where phase saw) as table and floor at each of
``phase.loop.texture_contrasts``, into ``loop/<photo>_contrast<c>/``, and with ``phase.loop.distractors``
orange-coloured objects and red and yellow discs around the target at each of
``phase.loop.distractor_contrasts``, into ``loop/<photo>_contrast<c>_distractors<n>/``. ``summary.json`` gathers the
figures of all of it: ``vision_success`` is the mean over those scenes, ``vision_success_worst`` the
worst scene's. ``python train.py resume=<job folder>`` continues an interrupted job in place.

The rl phase needs nothing from the other two, so with ``phase.rl_beside`` and cores for both (twice the
job's torch threads) it trains in its own process while where trains in this one, each with the job's
threads (one by default: ``bench/contention.py`` shows why one thread each, not two in turn). It starts
when the where phase's associator starts learning: before that, every core draws the training scenes,
and a deep eye's hierarchy learns on ``phase.where.hierarchy_threads`` (both cores). Vision comes first
with the cores to itself: its sleep phases run on the second one (``phase.vision.sleep_beside``).
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf

from dockbot.checkpoint import LAST
from dockbot.children import end_with_parent
from dockbot.compute import matmul_precision, set_matmul_precision
from dockbot.data.photos import DataConfig, load_photo_sets
from dockbot.errors import DockbotError, TrainingDiverged
from dockbot.outputs import write_json
from dockbot.phases.common import prepare_run_dir, usable_cores
from dockbot.phases.options import JobPhase, TrainOptions
from dockbot.robots.options import DeployOptions
from dockbot.signals import REQUEUE_SIGNAL, STOPPED_STATUSES

PHASE = "all"
PHASES: tuple[str, ...] = ("vision", "where", "rl")
SUMMARY = "summary.json"
TIMINGS = "seconds.json"  # each phase's seconds as it ends, so that a resumed job keeps them
DIVERGED_EXIT = 3  # the exit status of a phase process whose training diverged
# The paper's figures as the phases write them, relative to the job folder.
FIGURES: dict[str, str] = {
    "fig4a_receptive_fields": "vision/receptive_fields.png",
    "fig4bc_lateral_fields": "where/where_fields.png",
    "fig5_relaxation": "where/relaxation.png",
    "fig6_weights": "rl/weights.png",
}


def is_job_folder(path: str | Path) -> bool:
    """Whether ``path`` is the run folder of a main job (its resolved config names phase ``all``)."""
    config = Path(path) / "resolved_config.yaml"
    if not config.is_file():
        return False
    try:
        return OmegaConf.load(config).get("phase", {}).get("name") == PHASE
    except Exception:  # unreadable: taken for a job's, so that continuing it says the config is corrupt
        return True


def train_all(options: TrainOptions, run_dir: str | Path) -> dict[str, Any]:
    """Run the phases and the closed loop into ``run_dir`` (or continue the job ``options.resume``); the summary."""
    run_dir, resuming = Path(run_dir), bool(options.resume)
    if resuming:
        run_dir = Path(options.resume)
        options = _read_config(run_dir / "resolved_config.yaml")
        print(f"continuing the main job in {run_dir} with its config (other overrides are ignored)")
    else:
        prepare_run_dir(options, run_dir, checkpoints=False)  # each phase has its own
    job = options.settings(JobPhase)
    # Each phase's seconds are kept as it ends, so a resumed job reports the times its phases really took.
    seconds: dict[str, float] = _read_json(run_dir / TIMINGS, {}) if resuming else {}
    earlier = float(seconds.pop("elapsed", 0.0))  # the wall time of the job's earlier starts
    results: dict[str, Any] = {}
    started = time.perf_counter()

    def record(name: str, value: float) -> None:
        seconds[name] = value
        write_json(run_dir / TIMINGS, {**seconds, "elapsed": round(earlier + time.perf_counter() - started, 1)})

    threads = torch.get_num_threads()  # the job's (dockbot.tasks.set_threads); the phase beside takes as many
    spare = job.rl_beside and usable_cores() >= 2 * threads
    beside: list[_Beside] = []  # the rl phase's process, once started

    def start_rl() -> None:
        beside.append(_start_beside(options, run_dir, "rl", threads))

    try:
        for name in PHASES:
            phase_started = time.perf_counter()
            if name == "rl" and beside:
                results[name], took = beside[0].finish()
                record(name, took)
                continue
            if (run_dir / name / "eval.json").is_file():
                results[name] = _read_json(run_dir / name / "eval.json")
                print(f"main job: phase {name} already done in {run_dir / name}")
                seconds.setdefault(name, 0.0)  # a job folder from before the timings were kept
                continue
            # Vision had the cores to itself; rl shares them with the associator's training, once where's
            # scenes are drawn and its hierarchy has learnt. A where phase already done starts nothing, and rl
            # then trains here.
            results[name] = _run_phase(options, run_dir, name, start_rl if name == "where" and spare else None)
            record(name, round(time.perf_counter() - phase_started, 1))
    finally:
        for process in beside:
            process.stop()
    loop_started = time.perf_counter()
    loop = _closed_loop(options, run_dir)
    record("loop", round(time.perf_counter() - loop_started, 1))
    seconds["total"] = round(earlier + time.perf_counter() - started, 1)
    summary = _summary(run_dir, results, loop, seconds)
    write_json(run_dir / SUMMARY, summary)
    shown = ("oracle_success", "vision_success", "vision_success_worst", "seconds")
    print(f"main job: {json.dumps({k: summary[k] for k in shown})}")
    return summary


def _read_json(path: Path, default: Any = None) -> Any:
    """A JSON file of the job folder; a missing one is ``default`` (when given), a corrupt one a clear error."""
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        if default is not None:
            return default
        raise DockbotError(f"the job folder lacks {path}") from None
    except (OSError, ValueError) as error:
        raise DockbotError(f"{path} is corrupt ({error}); delete it to run that part of the job again") from None


def _read_config(path: Path) -> TrainOptions:
    """The options of a job folder being continued (its resolved config); a missing or corrupt one is a clear error."""
    try:
        cfg = OmegaConf.load(path)
    except FileNotFoundError:
        raise DockbotError(f"{path.parent} holds no resolved_config.yaml: it is not a main job's folder") from None
    except Exception as error:  # yaml's and OmegaConf's many kinds all mean unreadable
        raise DockbotError(f"{path} is corrupt ({type(error).__name__}); it cannot be continued") from None
    if not isinstance(cfg, DictConfig) or cfg.get("phase", {}).get("name") != PHASE:
        raise DockbotError(f"{path} is not a main job's config; it cannot be continued")
    return TrainOptions.from_config({**OmegaConf.to_container(cfg, resolve=True), "resume": None})


def _run_phase(
    options: TrainOptions, run_dir: Path, name: str, before_associator: Callable[[], None] | None = None
) -> dict[str, Any]:
    """One phase into ``run_dir/name``: skipped when already done, resumed when interrupted, else trained.

    ``before_associator`` goes to the where phase (:func:`dockbot.phases.where.train_where`).
    """
    from dockbot.phases.rl import train_rl
    from dockbot.phases.vision import train_vision
    from dockbot.phases.where import train_where

    folder = run_dir / name
    last = folder / "checkpoints" / LAST
    changes: dict[str, Any] = {"resume": str(last) if last.is_file() else None}
    if name == "where":
        changes["vision_checkpoint"] = str(run_dir / "vision" / "checkpoints" / LAST)
    # What Ctrl-C says in any phase: continue all of the job.
    sub = options.for_phase(name, **changes).with_resume_command(f"python train.py resume={run_dir}")
    print(f"main job: phase {name} into {folder}")
    if name == "where":
        return train_where(sub, folder, before_associator)
    return {"vision": train_vision, "rl": train_rl}[name](sub, folder)


class _Beside:
    """A phase of the job training in its own process (see the module docstring)."""

    def __init__(self, process: multiprocessing.process.BaseProcess, name: str, timing: Any, folder: Path) -> None:
        self.process, self.name, self.timing, self.folder = process, name, timing, folder

    def finish(self) -> tuple[dict[str, Any], float]:
        """Wait for the phase; its summary and seconds. Its failure or Ctrl-C is this job's."""
        self.process.join()
        if self.process.exitcode in STOPPED_STATUSES:  # it said how to continue the job
            raise SystemExit(self.process.exitcode)
        if self.process.exitcode == DIVERGED_EXIT:
            raise TrainingDiverged(f"phase {self.name} of the main job diverged in its own process (its error is "
                                   "printed above)")  # fmt: skip
        if self.process.exitcode != 0:
            raise DockbotError(f"phase {self.name} of the main job failed in its own process (exit status "
                               f"{self.process.exitcode}; its error is printed above)")  # fmt: skip
        return json.loads((self.folder / "eval.json").read_text()), self.timing.value

    def stop(self) -> None:
        """On every exit path: a phase still running is interrupted (it keeps its checkpoint) and waited for."""
        if self.process.is_alive():
            os.kill(self.process.pid, signal.SIGINT)
            self.process.join(timeout=60)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()


def _start_beside(options: TrainOptions, run_dir: Path, name: str, threads: int) -> _Beside:
    """Start phase ``name`` of the job in its own process, on ``threads`` torch threads."""
    context = multiprocessing.get_context("spawn")  # a fresh interpreter: no state shared with this one
    timing = context.Value("d", 0.0, lock=False)  # written once by the child, read after it ended
    config = options.config
    process = context.Process(target=_phase_process, args=(config, str(run_dir), name, threads, timing, os.getpid()),
                              name=f"dockbot-{name}")  # fmt: skip
    process.start()
    return _Beside(process, name, timing, run_dir / name)


def _phase_process(config: dict, run_dir: str, name: str, threads: int, timing: Any, parent: int) -> None:
    """The body of a phase's own process: train it into ``run_dir/name``; its seconds go to ``timing``.

    If the job's process dies, this one keeps its checkpoint and stops, as on Ctrl-C.
    """
    end_with_parent(parent)
    # A scheduler's requeue signal is the job's: it saves and requeues, then stops this phase by SIGINT.
    signal.signal(REQUEUE_SIGNAL, signal.SIG_IGN)
    torch.set_num_threads(threads)
    set_matmul_precision(config.get("matmul_precision") or "auto")  # the job's, as resolved there
    began = time.perf_counter()
    try:
        _run_phase(TrainOptions.from_config(config), Path(run_dir), name)
    except DockbotError as error:
        print(f"error: {error}", file=sys.stderr)
        raise SystemExit(DIVERGED_EXIT if isinstance(error, TrainingDiverged) else 2) from None
    timing.value = round(time.perf_counter() - began, 1)


def _closed_loop(options: TrainOptions, run_dir: Path) -> dict[str, dict[str, Any]]:
    """The trained eye and motor units on the rl evaluation's starts in each unseen scene (``loop/<scene>/``).

    With ``phase.loop.parallel`` the scenes run in processes of their own, as many at a time as the cores
    hold at the job's threads each; each scene's figures are the same either way.
    """
    loop = options.settings(JobPhase).loop
    split = load_photo_sets(DataConfig.from_mapping(options.config["vision"]["data"]))
    scenes = [(contrast, 0) for contrast in loop.texture_contrasts]
    scenes += [(contrast, loop.distractors) for contrast in loop.distractor_contrasts if loop.distractors > 0]
    runs: list[tuple[str, DeployOptions, str]] = []
    for name in split.test.names:
        for contrast, count in scenes:
            scene = f"{Path(name).stem}_contrast{contrast:g}" + (f"_distractors{count}" if count else "")
            photo = str(split.paths[name])
            camera = replace(loop.scene.camera, table_photo=photo, floor_photo=photo, texture_contrast=contrast,
                             distractors=count)  # fmt: skip
            deploy = replace(
                loop.scene,
                checkpoint=str(run_dir / "rl" / "checkpoints" / LAST),
                eye=str(run_dir / "where" / "checkpoints" / LAST),
                episodes=loop.episodes,
                seed=loop.seed,
                video=loop.videos > 0 and not runs,  # movies of the first scene only
                video_episodes=loop.videos or None,
                camera=camera,
            )
            folder = run_dir / "loop" / scene
            folder.mkdir(parents=True, exist_ok=True)
            OmegaConf.save(OmegaConf.create(asdict(deploy)), folder / "resolved_config.yaml")
            runs.append((scene, deploy, str(folder)))
    threads = torch.get_num_threads()
    processes = min(len(runs), usable_cores() // threads) if loop.parallel else 1
    print(f"main job: the closed loop in the unseen scenes {[scene for scene, _, _ in runs]}"
          + (f", {processes} at a time" if processes > 1 else ""))  # fmt: skip
    if processes <= 1:
        return {scene: _deploy_scene((config, folder)) for scene, config, folder in runs}
    context = multiprocessing.get_context("spawn")
    initargs = (threads, matmul_precision(), os.getpid())
    # The scenes with distractors first: drawing them makes those scenes the slowest, and started last one
    # would run alone while the other cores wait.
    ordered = sorted(runs, key=lambda run: -run[1].camera.distractors)
    with context.Pool(processes, initializer=_start_loop_worker, initargs=initargs) as pool:
        summaries = pool.map(_deploy_scene, [(config, folder) for _, config, folder in ordered], chunksize=1)
    done = {scene: summary for (scene, _, _), summary in zip(ordered, summaries, strict=True)}
    return {scene: done[scene] for scene, _, _ in runs}


def _deploy_scene(run: tuple[DeployOptions, str]) -> dict[str, Any]:
    """One closed-loop evaluation: ``deploy.py`` in the simulator with these options, into this folder."""
    from dockbot.robots.sim import deploy_sim

    options, folder = run
    return deploy_sim(options, Path(folder))


def _start_loop_worker(threads: int, precision: str, parent: int) -> None:
    """A process of the parallel closed loop computes as the job does; Ctrl-C and the parent's end stop it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the job's to handle: leaving the pool ends this process
    end_with_parent(parent, signal.SIGTERM)
    torch.set_num_threads(threads)
    set_matmul_precision(precision)


def _summary(run_dir: Path, results: dict[str, Any], loop: dict[str, dict[str, Any]],
             seconds: dict[str, float]) -> dict:  # fmt: skip
    """The job's summary: each phase's evaluation, the loop in each scene beside the shortcut, timings, files."""
    figures = {key: path for key, path in FIGURES.items() if (run_dir / path).is_file()}
    figures["fig7_top_views"] = sorted(str(p.relative_to(run_dir)) for p in run_dir.glob("rl/top_view_*.png"))
    figures["loop_top_views"] = sorted(str(p.relative_to(run_dir)) for p in run_dir.glob("loop/*/top_view_*.png"))
    figures["movies"] = sorted(str(p.relative_to(run_dir)) for p in run_dir.glob("loop/*/movies/*.mp4"))
    oracle = results["rl"]["success_rate"]
    rates = {scene: summary["success_rate"] for scene, summary in loop.items()}
    mean, worst = sum(rates.values()) / len(rates), min(rates.values())
    return {
        "oracle_success": oracle,
        "vision_success": round(mean, 4),
        "vision_success_worst": worst,
        "vision_minus_oracle_points": round(100 * (mean - oracle), 2),
        "worst_minus_oracle_points": round(100 * (worst - oracle), 2),
        "scenes": rates,
        "phases": results,
        "loop": {scene: json.loads((run_dir / "loop" / scene / SUMMARY).read_text()) for scene in loop},
        "seconds": seconds,
        "figures": figures,
        "checkpoints": {name: f"{name}/checkpoints/{LAST}" for name in PHASES},
    }
