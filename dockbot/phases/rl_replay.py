"""A memory of the robots' transitions, replayed to the same local rules (``rl.learner.replay_*``).

Each learner step stores every robot's transition as poses, not percepts: the pose before and after the
move, the perceived orange's offset, the motor unit chosen, the reward and whether the trial ended there.
A replay recomputes f and f' from the stored poses, reads c, c' and the motor drives with the weights of
now, and applies the TD error and the actor rule as for a new transition. So a replayed memory is learnt
from exactly as an experienced one is, with local quantities only; the world is deterministic, so the
transition itself is still true. A ring buffer: once full, the newest transitions overwrite the oldest.
"""

from __future__ import annotations

from typing import Any

import torch

FIELDS: dict[str, tuple[tuple[int, ...], torch.dtype]] = {
    "pose": ((3,), torch.float32),  # x, y, phi before the move
    "next_pose": ((3,), torch.float32),  # after it (before a finished trial restarts)
    "offset": ((2,), torch.float32),  # the trial's offset of the perceived orange (fwd, lat)
    "action": ((), torch.long),
    "probability": ((), torch.float32),  # P(m) of the chosen motor unit when it was chosen
    "reward": ((), torch.float32),
    "terminal": ((), torch.bool),  # the trial ended in a terminal state (a timeout is none)
}


class ReplayMemory:
    """The last ``capacity`` transitions, each a row of every field of :data:`FIELDS`."""

    def __init__(self, capacity: int) -> None:
        """An empty memory for ``capacity`` transitions."""
        self.capacity = capacity
        self.data = {name: torch.zeros(capacity, *shape, dtype=dtype) for name, (shape, dtype) in FIELDS.items()}
        self.size, self.cursor = 0, 0

    def add(self, **rows: torch.Tensor) -> None:
        """Store a batch of transitions (one tensor per field, ``(B, ...)`` each), overwriting the oldest."""
        count = len(rows["action"])
        index = (self.cursor + torch.arange(count)) % self.capacity
        for name, values in rows.items():
            self.data[name][index] = values.to(self.data[name].dtype)
        self.cursor = int((self.cursor + count) % self.capacity)
        self.size = min(self.size + count, self.capacity)

    def sample(self, count: int, generator: torch.Generator) -> dict[str, torch.Tensor]:
        """``count`` stored transitions drawn uniformly (with replacement) with ``generator``."""
        index = torch.randint(self.size, (count,), generator=generator)
        return {name: values[index] for name, values in self.data.items()}

    def state_dict(self) -> dict[str, Any]:
        """The stored transitions and the ring's position, to continue bit for bit."""
        return {"data": {k: v[: self.size].clone() for k, v in self.data.items()}, "cursor": self.cursor}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`state_dict` returned (same capacity assumed)."""
        self.size, self.cursor = len(state["data"]["action"]), int(state["cursor"])
        for name, values in state["data"].items():
            self.data[name][: self.size] = values
