"""What every phase's training program does the same way around its loop: resume, run folder, hparams, summary.

The loop itself (schedule, progress, Ctrl-C, checkpoints) is :mod:`dockbot.phases.loop`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf
from torch.utils.tensorboard import SummaryWriter

from dockbot.checkpoint import check_writable, load_checkpoint
from dockbot.errors import DockbotError
from dockbot.outputs import write_json
from dockbot.phases.options import TrainOptions


def resume_config(options: TrainOptions, phase: str, counter: str) -> tuple[TrainOptions, dict[str, Any] | None]:
    """If ``resume`` is set: the options of the checkpoint's config and its saved state, else ``(options, None)``.

    A resumed run continues with the checkpoint's config, so it ends where the original would have;
    other overrides given with ``resume=`` are ignored, and the run says so. ``counter`` names the
    progress counter to report.
    """
    if not options.resume:
        return options, None
    payload = load_checkpoint(options.resume, phase)
    state = payload["state"]
    with resuming(payload["path"]):
        done = state["counters"][counter]
        resumed = TrainOptions.from_config({**payload["config"], "resume": str(options.resume)})
    print(f"resuming from {payload['path']} at {done} {counter.replace('_', ' ')} with the checkpoint's config "
          "(other overrides given with resume= are ignored)")  # fmt: skip
    return resumed, state


@contextmanager
def resuming(path: str | Path) -> Iterator[None]:
    """Restoring a run's state from checkpoint ``path``: a state that does not fit is one clear error."""
    try:
        yield
    except (KeyError, IndexError, TypeError, ValueError, RuntimeError, AttributeError) as error:
        detail = f"{type(error).__name__}: {str(error).splitlines()[0] if str(error) else ''}"
        raise DockbotError(f"checkpoint {path} does not match its config or is incomplete ({detail}); it cannot be "
                           "resumed") from None  # fmt: skip


def prepare_run_dir(options: TrainOptions, run_dir: Path, checkpoints: bool = True) -> dict[str, Any]:
    """Create the run folder, save what the run really uses there; return the resolved config.

    With ``checkpoints`` the checkpoint folder is checked now (:func:`dockbot.checkpoint.check_writable`),
    so a folder that cannot be written is one clear error before any training, not after the whole budget.
    """
    if checkpoints:
        check_writable(run_dir / "checkpoints")
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        OmegaConf.save(OmegaConf.create(options.config), run_dir / "resolved_config.yaml")
    except OSError as error:
        raise DockbotError(f"cannot write into the run folder {run_dir}: {error.strerror or error}") from None
    return options.config


def log_hparams(writer: SummaryWriter, config: dict, section: str, metrics: dict[str, float]) -> None:
    """Log the run's ``section`` settings and seed as hparams, with its final ``metrics``."""
    hparams = {
        key: value
        for key, value in flatten({section: config[section], "seed": config["seed"]}).items()
        if isinstance(value, int | float | str | bool)
    }
    writer.add_hparams(hparams, metrics, run_name=".")


def flatten(tree: dict, prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` → ``{"a.b": 1}``."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def save_summary(run_dir: Path, summary: dict[str, Any], trained: str) -> None:
    """Write ``eval.json`` into the run folder (whole or not at all) and print what was trained and the summary."""
    write_json(run_dir / "eval.json", summary)
    print(trained)
    print("eval:", json.dumps(summary))


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity, e.g. a container's or a SLURM allocation's)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1
