"""A pool of training examples drawn once, in seeded chunks, by as many processes as there are cores.

A phase whose examples cost more to draw than to learn from (the where phase's scene mix) can draw a pool
once and take its batches from it. Chunk ``i`` is drawn from a generator seeded with :func:`chunk_seed`
alone, so the pool is the same whether one process or several drew it, and a resumed run rebuilds it
exactly. The chunks come back in order, so the caller can reduce each one (the where phase keeps only the
what activity of each scene, not the scene) while the workers draw the next.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterator
from typing import Any

import torch
import torch.multiprocessing as mp

from dockbot.children import end_with_parent
from dockbot.data.stream import to_arrays, to_tensors

CHUNK = 2000  # examples per chunk: big enough to amortise a hand-over, small enough to keep memory flat
MAX_CHUNKS = 10**6  # chunk seeds of different pool seeds must not meet

DrawChunk = Callable[[int, torch.Generator], Any]  # draw(count, generator) -> a picklable tree of tensors


def chunk_seed(seed: int, index: int) -> int:
    """The seed of chunk ``index`` of the pool seeded with ``seed``."""
    return seed * MAX_CHUNKS + index


def chunk_sizes(count: int, chunk: int = CHUNK) -> list[int]:
    """The sizes of the chunks of a pool of ``count`` examples."""
    return [chunk] * (count // chunk) + ([count % chunk] if count % chunk else [])


def draw_chunks(draw: DrawChunk, count: int, seed: int, workers: int) -> Iterator[Any]:
    """Chunk after chunk of a pool of ``count`` examples, in order, drawn by ``workers`` processes (1: here).

    The workers are fresh interpreters (spawn) on one torch thread each; they end with this process and
    leave Ctrl-C to it. Leaving the iterator early stops them.
    """
    sizes = chunk_sizes(count)
    if len(sizes) > MAX_CHUNKS:
        raise ValueError(f"a pool of {count} examples has more than {MAX_CHUNKS} chunks")
    jobs = [(draw, size, chunk_seed(seed, index)) for index, size in enumerate(sizes)]
    if workers <= 1 or len(jobs) <= 1:
        for job in jobs:
            yield _draw_chunk(job)
        return
    context = mp.get_context("spawn")
    with context.Pool(min(workers, len(jobs)), initializer=_start_worker, initargs=(os.getpid(),)) as pool:
        for arrays in pool.imap(_draw_chunk_arrays, jobs):
            yield to_tensors(arrays)


def _draw_chunk(job: tuple[DrawChunk, int, int]) -> Any:
    draw, size, seed = job
    return draw(size, torch.Generator().manual_seed(seed))


def _draw_chunk_arrays(job: tuple[DrawChunk, int, int]) -> Any:
    return to_arrays(_draw_chunk(job))


def _start_worker(parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the phase's to handle; leaving the pool stops us
    end_with_parent(parent, signal.SIGTERM)
    torch.set_num_threads(1)
