"""Tables of numbers that users hand to dockbot as CSV files (start poses, odometry logs)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from dockbot.errors import DockbotError


def read_number_table(path: str | Path, columns: tuple[str, ...], what: str) -> list[list[float]]:
    """The ``columns`` of a CSV file as rows of finite numbers (extra columns ignored).

    A missing file or column, a value that is not a finite number and a file with no rows are each one
    clear error naming ``what`` the file is, the file and the line.
    """
    path = Path(path)
    if not path.is_file():
        raise DockbotError(f"{what} not found (or not a file): {path}")
    names = ",".join(columns)
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise DockbotError(f"{what} {path} lacks column(s) {missing}; it needs {names}")
        rows = []
        for line, row in enumerate(reader, start=2):
            try:
                rows.append([float(row[c]) for c in columns])
            except (TypeError, ValueError):
                raise DockbotError(f"{what} {path}, line {line}: {names} must be numbers, got {row}") from None
            if not all(math.isfinite(v) for v in rows[-1]):
                raise DockbotError(f"{what} {path}, line {line}: {names} must be finite")
    if not rows:
        raise DockbotError(f"{what} {path} has no rows")
    return rows
