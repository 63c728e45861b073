"""Where trials begin: the seeded evaluation start set, and start poses from a user's CSV file."""

from __future__ import annotations

from pathlib import Path

import torch

from dockbot.data.tables import read_number_table
from dockbot.errors import DockbotError
from dockbot.world.docking import Outcome, WorldConfig, classify, sample_starts

START_COLUMNS = ("x", "y", "phi")


def fixed_starts(cfg: WorldConfig, count: int, seed: int) -> torch.Tensor:
    """The seeded start set used for evaluation, ``(count, 3)`` columns x, y, phi."""
    generator = torch.Generator().manual_seed(seed)
    return torch.stack(sample_starts(cfg, count, generator), dim=1)


def read_starts(path: str | Path, world: WorldConfig) -> torch.Tensor:
    """Start poses from a CSV with columns x, y, phi (radians; extra columns ignored), ``(B, 3)``.

    Every start must be a pose where a trial can begin: target in view, not hitting, not docked.
    """
    rows = read_number_table(path, START_COLUMNS, "starts file")
    starts = torch.tensor(rows, dtype=torch.float32)
    outcome = classify(world, starts[:, 0], starts[:, 1], starts[:, 2])
    for index in torch.nonzero(outcome != Outcome.RUNNING).flatten().tolist():
        x, y, phi = rows[index]
        why = "lies inside the table (x < 0)" if x < 0 else {  # the paper's order would call it docked
            Outcome.DOCKED: "is already docked", Outcome.HIT: "hits the table",
            Outcome.LOST: "has the target outside the visual field"}[Outcome(int(outcome[index]))]  # fmt: skip
        raise DockbotError(f"starts file {path}, line {index + 2}: start x={x}, y={y}, phi={phi} {why}")
    return starts
