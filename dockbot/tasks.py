"""The task functions behind the entry points: ``train.py`` and ``deploy.py`` only compose a config.

Each one sets up the job (threads, run folder), turns a :class:`DockbotError` into one clear message
and exit status 2, and returns the job's metric so a Hydra sweeper can optimise it.
"""

from __future__ import annotations

import contextlib
import fcntl
import math
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from functools import wraps
from pathlib import Path
from typing import Any, TypeVar

import torch
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, open_dict

from dockbot.checkpoint import LAST, load_checkpoint
from dockbot.compute import set_matmul_precision
from dockbot.config import whole_number
from dockbot.errors import DockbotError, TrainingDiverged
from dockbot.phases.common import usable_cores
from dockbot.signals import Interrupt

T = TypeVar("T")
DEFAULT_THREADS = 1  # torch threads of a run that names none and is not a parallel sweep job (set_threads)


def clear_errors(task: Callable[[DictConfig], T]) -> Callable[[DictConfig], T]:
    """Report a :class:`DockbotError` as ``error: <message>`` on stderr and exit 2, without a traceback.

    Ctrl-C or SIGTERM where no loop is there to finish its step (loading, drawing a pool, the last
    evaluation) ends the program the same way, with one line and 130 / 143: the loops themselves stop
    between steps, batches or frames and save what they have first (:mod:`dockbot.signals`).
    """

    @wraps(task)
    def wrapper(cfg: DictConfig) -> T:
        with _sigterm_raises():
            try:
                with _own_run_folder(cfg):
                    return task(cfg)
            except DockbotError as error:
                print(f"error: {error}", file=sys.stderr)
                raise SystemExit(2) from None
            except (KeyboardInterrupt, Stopped) as stop:
                interrupt = Interrupt.for_signal(stop.signal if isinstance(stop, Stopped) else signal.SIGINT)
                interrupt.end(f"{interrupt.describe()}; {_what_is_kept(cfg)}")

    return wrapper


RUN_LOCK = ".dockbot-run.lock"  # in a run folder: a run is or was there (held locked while it runs)


@contextlib.contextmanager
def _own_run_folder(cfg: DictConfig) -> Iterator[None]:
    """Hold the Hydra run folder for this run alone: one run at a time, and none into another run's outputs.

    A second run into a folder that another run is using, or that holds one's outputs, would mix them
    (one's config beside the other's checkpoints); only a run that continues it (``resume=``) may go in.
    The lock is the operating system's (``flock``), so a killed run leaves none held. A run that ended
    before writing anything leaves the folder free again.
    """
    if not HydraConfig.initialized():
        yield
        return
    folder = run_dir()
    lock = folder / RUN_LOCK
    if lock.exists() and not cfg.get("resume"):
        raise DockbotError(f"{folder} already holds a run; give this one its own folder (hydra.run.dir=...), or "
                           "continue that one with resume=...")  # fmt: skip
    folder.mkdir(parents=True, exist_ok=True)
    handle = lock.open("a")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.close()
        raise DockbotError(
            f"another run is using {folder} now; give this one its own folder (hydra.run.dir=...)"
        ) from None
    try:
        yield
    finally:
        outputs = [p for p in folder.iterdir() if p.name not in (".hydra", RUN_LOCK) and p.suffix != ".log"]
        if not outputs:
            lock.unlink(missing_ok=True)
        handle.close()


class Stopped(BaseException):
    """SIGTERM outside a loop that handles it: raised like KeyboardInterrupt is for Ctrl-C."""

    def __init__(self, sig: signal.Signals) -> None:
        super().__init__(sig.name)
        self.signal = sig


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """SIGTERM raises :class:`Stopped` in the main thread, so it unwinds (closing files) as Ctrl-C does."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stopped(signum: int, frame: Any) -> None:
        raise Stopped(signal.Signals(signum))

    previous = signal.signal(signal.SIGTERM, stopped)
    try:
        yield
    finally:
        if signal.getsignal(signal.SIGTERM) is stopped:  # not if the program ended on a signal: then it ignores
            signal.signal(signal.SIGTERM, previous)


def _what_is_kept(cfg: DictConfig) -> str:
    """What a user stopping this command now keeps, and how to go on (the run's folder says)."""
    if not HydraConfig.initialized():
        return "nothing more was written"
    from dockbot.main_job import is_job_folder

    folder = run_dir()
    if is_job_folder(folder):
        return f"continue with: python train.py resume={folder}"
    last = folder / "checkpoints" / LAST
    if last.is_file():
        return f"continue with: python train.py resume={last}"
    if "phase" in cfg:  # a training run stopped before its first checkpoint
        return f"nothing was trained yet; to start again in {folder}, add resume=auto to the same command"
    return f"nothing more was written into {folder}"


def run_dir() -> Path:
    """The Hydra output folder of the running job (everything the job writes goes there)."""
    return Path(HydraConfig.get().runtime.output_dir)


def set_threads(cfg: DictConfig) -> None:
    """Set torch's CPU threads: ``torch_threads``, else the job's share under a parallel launcher, else one.

    One thread by default because dockbot's tensors are small: on 2 cores a second intra-op thread adds
    only a fifth to a quiet machine's throughput, and beside one other busy process every thread of a
    parallel op waits at each barrier for the one that lost its core, so a phase fell to a tenth of its
    speed (``bench/contention.py``). Parallel jobs in a sweep get their share of the usable cores (the
    joblib launcher), or the ``cpus_per_task`` that submitit gave them (:func:`launcher_share`). The count
    used is written back into ``torch_threads``, so the run's resolved config records it.
    """
    if cfg.get("torch_threads") is not None:
        threads = whole_number(cfg, "torch_threads", 1)
    else:
        threads = launcher_share() or DEFAULT_THREADS
    torch.set_num_threads(threads)
    with open_dict(cfg):
        cfg.torch_threads = threads


def set_compute(cfg: DictConfig) -> None:
    """Set torch's threads (:func:`set_threads`) and matrix-product precision (:mod:`dockbot.compute`).

    The precision used (``ieee`` or ``bf16``) is written back into ``matmul_precision``, so the run's
    resolved config records it.
    """
    set_threads(cfg)
    precision = cfg.get("matmul_precision")
    with open_dict(cfg):
        cfg.matmul_precision = set_matmul_precision("auto" if precision is None else str(precision))


def launcher_share() -> int | None:
    """The threads a sweep job of a parallel Hydra launcher should use; ``None`` for one job at a time.

    joblib: the usable cores over the jobs that run at once (the launcher's ``n_jobs``, or fewer when
    the sweeper hands it smaller batches, as Optuna's ``n_jobs`` does); submitit: ``cpus_per_task``.
    """
    if not in_sweep():  # a single run (even with launcher= given) runs on DEFAULT_THREADS
        return None
    hydra = HydraConfig.get()
    if hydra.launcher.get("cpus_per_task"):  # submitit (SLURM or local): the cores the scheduler gave the job
        return int(hydra.launcher.cpus_per_task)
    n_jobs = hydra.launcher.get("n_jobs")
    if n_jobs is None:
        return None
    cores = usable_cores()
    workers = cores + 1 + n_jobs if n_jobs < 0 else n_jobs  # joblib: -1 is every core, -2 all but one, ...
    batch = hydra.sweeper.get("n_jobs") or hydra.sweeper.get("max_batch_size")
    if batch:
        workers = min(workers, int(batch))
    return max(1, cores // max(1, min(workers, cores)))


@clear_errors
def train(cfg: DictConfig) -> float:
    """``python train.py``: run the selected phase; return its metric.

    all (the main job): the closed loop's success rate; rl: the success rate; vision: the reconstruction
    error; where: the median localisation error (px). A job of a sweep whose training diverged returns
    its worst value instead (0 success, NaN error), so one bad point does not end the sweep.
    """
    set_compute(cfg)
    resume_own_folder(cfg)
    phase = _phase_to_run(cfg)
    try:
        return _train_phase(cfg, phase)
    except TrainingDiverged as error:
        if not in_sweep():
            raise
        value = 0.0 if phase in ("all", "rl") else math.nan
        print(f"error: {error}\nthis sweep job returns {value} and the sweep goes on", file=sys.stderr)
        return value


AUTO_RESUME = "auto"


def resume_own_folder(cfg: DictConfig) -> None:
    """``resume=auto``: continue what an earlier start of this run left in its own folder, else start afresh.

    A requeued cluster job starts again with the same overrides in the same folder (``launcher=slurm``):
    a main job's folder is continued in place, a phase from its ``checkpoints/last.pt``. ``cfg.resume``
    becomes that folder or file, or null.
    """
    if cfg.get("resume") != AUTO_RESUME:
        return
    from dockbot.main_job import is_job_folder

    folder = run_dir()
    if cfg.phase.name == "all":
        found = folder if is_job_folder(folder) else None
    else:
        last = folder / "checkpoints" / LAST
        found = last if last.is_file() else None
        phase = load_checkpoint(found, None)["phase"] if found else cfg.phase.name
        if phase != cfg.phase.name:
            raise DockbotError(f"resume=auto: {found} is a phase {phase} checkpoint, and this run is phase "
                               f"{cfg.phase.name}; give this run its own folder (hydra.run.dir=...)")  # fmt: skip
    with open_dict(cfg):
        cfg.resume = None if found is None else str(found)
    print(f"resume=auto: continuing {found}" if found else f"resume=auto: nothing to continue in {folder}, "
          "starting afresh", file=sys.stderr)  # fmt: skip


def in_sweep() -> bool:
    """Whether this job is one of a Hydra multirun (``-m``, or a config that sets ``hydra.mode``)."""
    return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN


def _train_phase(cfg: DictConfig, phase: str) -> float:
    """Type the config (:class:`dockbot.phases.options.TrainOptions`) and train ``phase`` with it."""
    from dockbot.phases.options import TrainOptions

    options = TrainOptions.from_config(cfg)
    if phase == "all":
        from dockbot.main_job import train_all

        return float(train_all(options, run_dir())["vision_success"])
    if phase == "rl":
        from dockbot.phases.rl import train_rl

        summary: dict[str, Any] = train_rl(options, run_dir())
        return float(summary["success_rate"])
    if phase == "vision":
        from dockbot.phases.vision import train_vision

        return float(train_vision(options, run_dir())["reconstruction_error"])
    from dockbot.phases.where import train_where

    median = train_where(options, run_dir())["median_px_last"]
    return math.nan if median is None else float(median)  # None: the eye found no orange at all


def _phase_to_run(cfg: DictConfig) -> str:
    """The phase of the config, or of what ``resume`` names: a main job's folder or a phase's checkpoint."""
    if not cfg.get("resume"):
        return cfg.phase.name
    from dockbot.main_job import is_job_folder

    return "all" if is_job_folder(cfg.resume) else load_checkpoint(cfg.resume, None)["phase"]


@clear_errors
def deploy(cfg: DictConfig) -> float:
    """``python deploy.py``: run a trained network on the configured robot; its metric (sim: success rate).

    video: the share of frames in which the eye saw the orange (a replayed ROS 2 run: of its decisions taken
    again the same); ros2: 1.0 when docked, else it exits with
    the outcome's status (:data:`dockbot.robots.ros2.EXIT_STATUS`).
    """
    set_compute(cfg)
    from dockbot.robots.options import DeployOptions

    options = DeployOptions.from_config(cfg)
    if options.robot.name == "sim":
        from dockbot.robots.sim import deploy_sim

        return float(deploy_sim(options, run_dir())["success_rate"])
    if options.robot.name == "video":
        from dockbot.robots.replay import deploy_footage

        summary = deploy_footage(options, run_dir())  # a replayed ROS 2 run: the share of decisions taken again
        return float(summary["seen"] if "seen" in summary else summary["identical_share"])
    from dockbot.robots.ros2 import EXIT_STATUS, deploy_ros2

    outcome = deploy_ros2(options, run_dir())["outcome"]
    if EXIT_STATUS[outcome]:  # not docked: a supervising script must be able to tell
        raise SystemExit(EXIT_STATUS[outcome])
    return 1.0
