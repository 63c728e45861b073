"""Files a run publishes (CSVs, summaries, calibrations, movies), written whole or not at all.

Each is written under a temporary name beside its final one (``.<name>.partial<suffix>``: the suffix is
kept, since OpenCV chooses a movie's codec by it) and renamed only when it is complete, so a run that
stops half-way, by an error, a signal or a full disk, never leaves a torn file under a final name. A
full disk (or any other failure to write) is one :class:`DockbotError` naming the file.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any, TextIO

from dockbot.errors import DockbotError

# The errors of writing, as opposed to those of the work whose output is written.
WRITE_ERRORS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EIO, errno.EACCES, errno.EPERM})


def partial_path(path: str | Path) -> Path:
    """The temporary name under which ``path`` is written until it is complete."""
    path = Path(path)
    return path.with_name(f".{path.stem}.partial{path.suffix}")


def write_failure(path: str | Path, error: OSError) -> DockbotError:
    """The one clear error of a file that could not be written (``no space left on device`` and the like)."""
    return DockbotError(f"could not write {path}: {error.strerror or error}")


@contextlib.contextmanager
def published(path: str | Path) -> Iterator[Path]:
    """Yield the temporary name to write ``path`` under; rename it to ``path`` when the block ends cleanly.

    On any exception the temporary file is removed and the file that was at ``path`` stays as it was; an
    ``OSError`` of writing (a full disk, a read-only folder) becomes one :class:`DockbotError` naming ``path``.
    """
    path = Path(path)
    partial = partial_path(path)
    try:
        yield partial
        os.replace(partial, path)
    except OSError as error:
        partial.unlink(missing_ok=True)
        if error.errno in WRITE_ERRORS:
            raise write_failure(path, error) from None
        raise
    except BaseException:
        partial.unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def published_text(path: str | Path, newline: str | None = None) -> Iterator[TextIO]:
    """A text file open for writing that appears at ``path`` only when complete (see :func:`published`).

    ``newline=""`` for the ``csv`` module. The data is flushed to the disk before the rename, so a full
    disk is found here, not after the file looks whole.
    """
    with published(path) as partial, _flushed(path, partial, "w", newline=newline, encoding="utf-8") as handle:
        yield handle


def write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path``, whole or not at all (flushed to the disk before the rename)."""
    with published(path) as partial, _flushed(path, partial, "wb") as handle:
        handle.write(data)


@contextlib.contextmanager
def _flushed(path: Path, partial: Path, mode: str, **options: Any) -> Iterator[Any]:
    """``partial`` open in ``mode``, flushed and synced to the disk when the block ends; write errors name ``path``."""
    try:
        with open(partial, mode, **options) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
    except OSError as error:
        if error.errno in WRITE_ERRORS:
            raise write_failure(path, error) from None
        raise


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path``, whole or not at all."""
    with published_text(path) as handle:
        handle.write(text)


def write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented JSON to ``path``, whole or not at all."""
    write_text(path, json.dumps(data, indent=2) + "\n")
