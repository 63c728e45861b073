"""Tables of numbers that users hand to dockbot as CSV files (start poses, odometry logs)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from dockbot.errors import DockbotError

FLOAT32_MAX = 3.4028234663852886e38  # dockbot's tensors are float32: a larger number would become infinite


def read_number_table(path: str | Path, columns: tuple[str, ...], what: str) -> list[list[float]]:
    """The ``columns`` of a CSV file as rows of finite float32 numbers (extra columns ignored).

    UTF-8 text, with or without the byte-order mark that spreadsheets write. A missing or empty file, a
    file in another encoding, a missing column, a value that is not a finite number within float32's range
    and a file with no rows are each one clear error naming ``what`` the file is, the file and the line.
    """
    path = Path(path)
    if not path.is_file():
        raise DockbotError(f"{what} not found (or not a file): {path}")
    names = ",".join(columns)
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            return _rows(csv.DictReader(handle), path, columns, what, names)
    except UnicodeDecodeError as error:
        raise DockbotError(f"{what} {path} is not UTF-8 text (byte {error.start}: {error.reason}); save it as "
                           "UTF-8 CSV") from None  # fmt: skip


def _rows(reader: csv.DictReader, path: Path, columns: tuple[str, ...], what: str, names: str) -> list[list[float]]:
    if reader.fieldnames is None:
        raise DockbotError(f"{what} {path} is empty; it needs a header line {names} and one row a line")
    missing = [c for c in columns if c not in reader.fieldnames]
    if missing:
        raise DockbotError(f"{what} {path} lacks column(s) {missing}; it needs {names}")
    rows = []
    for line, row in enumerate(reader, start=2):
        try:
            rows.append([float(row[c]) for c in columns])
        except (TypeError, ValueError):
            raise DockbotError(f"{what} {path}, line {line}: {names} must be numbers, got {row}") from None
        if not all(math.isfinite(v) and abs(v) <= FLOAT32_MAX for v in rows[-1]):
            raise DockbotError(f"{what} {path}, line {line}: {names} must be finite numbers of at most "
                               f"{FLOAT32_MAX:.3g} in size, got {rows[-1]}")  # fmt: skip
    if not rows:
        raise DockbotError(f"{what} {path} has no rows")
    return rows
