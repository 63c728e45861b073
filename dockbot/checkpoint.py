"""Self-describing checkpoints: weights, resume state, phase and resolved config in one file.

Written atomically (temporary file, then rename) so an interrupted save never leaves a torn file,
and loaded with ``weights_only=True`` so a checkpoint cannot run code. Every problem is reported as
one :class:`DockbotError` naming the file.
"""

from __future__ import annotations

import io
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import torch

from dockbot.errors import DockbotError

FORMAT = "dockbot-checkpoint"
VERSION = 1
LAST = "last.pt"


def save_checkpoint(path: str | Path, phase: str, config: dict, state: dict[str, Any], **extra: Any) -> Path:
    """Write ``{format, version, phase, config, state, **extra}`` to ``path`` atomically.

    A folder that cannot be written, or a disk that fills up, is a :class:`DockbotError` naming the file;
    the file that was there before is left as it was.
    """
    path = Path(path)
    payload = {"format": FORMAT, "version": VERSION, "phase": phase, "config": config, "state": state, **extra}
    try:
        return _write_atomically(path, payload)
    except (OSError, RuntimeError) as error:  # torch reports a full disk as a RuntimeError of its writer
        reason = error.strerror if isinstance(error, OSError) and error.strerror else str(error).splitlines()[0]
        raise DockbotError(f"could not write the checkpoint {path}: {reason}") from None


def check_writable(folder: str | Path) -> Path:
    """Create ``folder`` and make sure checkpoints can be written there, before any work is done.

    Also removes the temporary files of saves that a killed process left behind. A folder that cannot be
    written is a :class:`DockbotError`.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for stale in folder.glob(".*.tmp"):
            stale.unlink(missing_ok=True)
        handle, probe = tempfile.mkstemp(prefix=".write-check.", suffix=".tmp", dir=folder)
        os.close(handle)
        Path(probe).unlink()
    except OSError as error:
        raise DockbotError(f"cannot write checkpoints into {folder}: {error.strerror or error}; give the run a "
                           "writable folder (hydra.run.dir=...)") from None  # fmt: skip
    return folder


def _write_atomically(path: Path, payload: dict[str, Any]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(tmp_name, 0o666 & ~umask)  # mkstemp makes 0600; a checkpoint is an ordinary file
        # Serialised in memory first: torch's writer reports a full disk as "unexpected pos", a plain write
        # as "No space left on device". Checkpoints are a few MB.
        buffer = io.BytesIO()
        torch.save(payload, buffer)
        with os.fdopen(handle, "wb") as tmp:
            tmp.write(buffer.getbuffer())
            tmp.flush()
            os.fsync(tmp.fileno())
        os.replace(tmp_name, path)
        directory = os.open(path.parent, os.O_RDONLY)  # make the rename itself durable
        try:
            os.fsync(directory)
        finally:
            os.close(directory)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise
    return path


def load_checkpoint(path: str | Path, phase: str | None) -> dict[str, Any]:
    """Load and check a checkpoint of ``phase`` (``None``: any phase).

    A missing, corrupt or foreign file is a DockbotError.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "checkpoints" / LAST if (path / "checkpoints").is_dir() else path / LAST
    if not path.is_file():
        raise DockbotError(f"checkpoint not found: {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as error:  # the unpickler raises many kinds on a torn or foreign file; all mean unusable
        # Not torch's own text: for a pickle that holds code it advises weights_only=False, which would run it.
        raise DockbotError(f"{path} is not a dockbot checkpoint, or it is corrupt (it cannot be read as "
                           f"weights alone: {type(error).__name__}); dockbot does not load it") from None  # fmt: skip
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise DockbotError(f"{path} is not a dockbot checkpoint")
    if payload.get("version") != VERSION:
        raise DockbotError(f"checkpoint {path} has format version {payload.get('version')}, expected {VERSION}")
    if phase is not None and payload.get("phase") != phase:
        raise DockbotError(f"checkpoint {path} is of phase {payload.get('phase')!r}, expected phase {phase!r}")
    missing = {"config", "state"} - set(payload)
    if missing:
        raise DockbotError(f"checkpoint {path} lacks {sorted(missing)}")
    for part in ("config", "state"):
        if not isinstance(payload[part], dict):
            raise DockbotError(f"checkpoint {path}: its {part} is a {type(payload[part]).__name__}, not a mapping; "
                               "it is not a dockbot checkpoint")  # fmt: skip

    broken = next(_non_finite(payload["state"], "state"), None)
    if broken:
        raise DockbotError(f"checkpoint {path} holds weights that are not finite (nan or inf) in {broken}; it was "
                           "saved from a run that diverged and can be neither deployed nor resumed")  # fmt: skip
    payload["path"] = str(path)
    return payload


def require_sections(payload: dict[str, Any], *names: str) -> None:
    """A :class:`DockbotError` unless the checkpoint's config has the sections its networks are rebuilt from."""
    absent = [name for name in names if not hasattr(payload["config"].get(name), "keys")]
    if absent:
        raise DockbotError(f"checkpoint {payload['path']}: its config lacks the section(s) {absent} that a "
                           f"{payload.get('phase')} run is rebuilt from")  # fmt: skip


def _non_finite(value: Any, name: str) -> Iterator[str]:
    """The names of the floating-point tensors in ``value`` (nested dicts and lists) that hold nan or inf."""
    if isinstance(value, torch.Tensor):
        if value.is_floating_point() and not bool(torch.isfinite(value).all()):
            yield name
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from _non_finite(item, f"{name}.{key}")
    elif isinstance(value, list | tuple):
        for index, item in enumerate(value):
            yield from _non_finite(item, f"{name}[{index}]")


def newest_checkpoint(root: str | Path, phase: str) -> Path:
    """The newest ``checkpoints/last.pt`` of a ``phase`` run under ``root`` (by modification time)."""
    root = Path(root)
    candidates = sorted(root.glob(f"**/checkpoints/{LAST}"), key=lambda p: p.stat().st_mtime, reverse=True)
    for candidate in candidates:
        try:
            found = load_checkpoint(candidate, None)
        except DockbotError as error:
            print(f"warning: skipped {candidate}: {error}", file=sys.stderr)
            continue
        if found["phase"] == phase:
            return candidate
    raise DockbotError(
        f"no {phase} checkpoint found under {root.resolve()}; train one with: python train.py phase={phase}"
    )
