"""Training batches drawn ahead by a worker process, in the order and with the random numbers of a serial loop.

A phase whose batches take longer to draw than to learn from (the where phase's scene mix) can have a
second core draw them: :class:`BatchStream` with ``worker=True`` starts one process that draws batch after
batch from its own copy of the generator and hands each over with the generator's state after it. The
learner gets the very batches a serial loop would draw, and :attr:`BatchStream.state` is the state a
serial loop's generator would have, which is what a checkpoint saves to resume exactly.
"""

from __future__ import annotations

import dataclasses
import os
import queue
import signal
from collections.abc import Callable
from typing import Any

import numpy as np
import torch
import torch.multiprocessing as mp

from dockbot.children import end_with_parent
from dockbot.errors import DockbotError

AHEAD = 4  # batches the worker may draw ahead of the learner
POLL_SECONDS = 1.0  # how often a learner waiting for a batch checks that the worker is alive

Draw = Callable[[torch.Generator], Any]  # draws one batch (any picklable value of tensors) from a generator


class BatchStream:
    """``next(stream)``: the next batch of ``draw``; here, or drawn ahead by a worker process (module docstring).

    Use it as a context manager: leaving it stops the worker on every exit path.
    """

    def __init__(self, draw: Draw, generator: torch.Generator, worker: bool) -> None:
        self.draw, self.generator, self.state = draw, generator, generator.get_state()
        self._process: Any = None
        if worker:
            context = mp.get_context("spawn")  # a fresh interpreter: nothing of this one's state is shared
            self._batches = context.Queue(maxsize=AHEAD)
            self._process = context.Process(target=_work, args=(draw, self.state, self._batches, os.getpid()),
                                            daemon=True, name="dockbot-batches")  # fmt: skip
            self._process.start()

    def __enter__(self) -> BatchStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __iter__(self) -> BatchStream:
        return self

    def __next__(self) -> Any:
        """The next batch; :attr:`state` becomes the generator's state after it."""
        if self._process is None:
            batch = self.draw(self.generator)
            self.state = self.generator.get_state()
            return batch
        while True:
            try:
                batch, state = self._batches.get(timeout=POLL_SECONDS)
                self.state = torch.from_numpy(state)
                return to_tensors(batch)
            except queue.Empty:
                if not self._process.is_alive():
                    raise DockbotError(f"the process drawing training batches stopped (exit status "
                                       f"{self._process.exitcode}; its error is printed above)") from None  # fmt: skip

    def close(self) -> None:
        """Stop the worker (if any) and wait for it."""
        if self._process is not None and self._process.is_alive():
            self._process.terminate()
            self._process.join()
        self._process = None


def _work(draw: Draw, state: torch.Tensor, batches: Any, parent: int) -> None:
    """The worker: draw batch after batch from a generator at ``state``, each with the state after it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the learner's to handle; it stops this process
    end_with_parent(parent, signal.SIGTERM)  # nor is it left drawing (or waiting to hand over) for nobody
    torch.set_num_threads(1)
    generator = torch.Generator()
    generator.set_state(state)
    while True:
        batch = draw(generator)
        batches.put((to_arrays(batch), generator.get_state().numpy()))


def to_arrays(value: Any) -> Any:
    """``value`` with every tensor in it as a numpy array (how batches cross between processes, see :func:`_tree`)."""
    return _tree(value, lambda tensor: tensor.numpy())


def to_tensors(value: Any) -> Any:
    """``value`` with every numpy array in it as a tensor (the inverse of :func:`to_arrays`)."""
    return _tree(value, torch.from_numpy)


def _tree(value: Any, leaf: Callable[[Any], Any]) -> Any:
    """``value`` with ``leaf`` applied to every tensor (or array) in its tuples, lists, dicts and dataclasses.

    Batches cross between the processes as numpy arrays, pickled by value: a tensor would go as a handle to
    shared memory, one file descriptor each, which cost more than drawing the batch.
    """
    if isinstance(value, torch.Tensor | np.ndarray):
        return leaf(value)
    if isinstance(value, tuple | list):
        return type(value)(_tree(item, leaf) for item in value)
    if isinstance(value, dict):
        return {key: _tree(item, leaf) for key, item in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.replace(
            value, **{f.name: _tree(getattr(value, f.name), leaf) for f in dataclasses.fields(value)}
        )
    return value
