"""A pool drawn in seeded chunks is the same whether one process or several drew it."""

import pytest
import torch

from dockbot.data.orange import Oranges
from dockbot.data.pool import CHUNK, chunk_seed, chunk_sizes, draw_chunks


def draw(count, generator):
    return torch.rand(count, 2, generator=generator), {"k": torch.randint(10, (count,), generator=generator)}


def test_chunks_cover_the_pool_and_have_their_own_seeds():
    assert chunk_sizes(2 * CHUNK + 7) == [CHUNK, CHUNK, 7]
    assert chunk_sizes(CHUNK) == [CHUNK]
    assert len({chunk_seed(seed, index) for seed in range(3) for index in range(100)}) == 300


@pytest.mark.parametrize("workers", [2, 3])
def test_workers_draw_the_serial_pool_in_order(workers):
    count = 3 * CHUNK + 11
    serial = list(draw_chunks(draw, count, seed=5, workers=1))
    parallel = list(draw_chunks(draw, count, seed=5, workers=workers))
    assert [len(x) for x, _ in serial] == chunk_sizes(count)
    for (a, ka), (b, kb) in zip(serial, parallel, strict=True):
        assert torch.equal(a, b) and torch.equal(ka["k"], kb["k"])
    other = next(draw_chunks(draw, count, seed=6, workers=1))
    assert not torch.equal(serial[0][0], other[0])


def test_a_failing_draw_in_a_worker_reaches_the_caller():
    with pytest.raises(ZeroDivisionError):
        list(draw_chunks(divide_by_zero, 2 * CHUNK, seed=0, workers=2))


def divide_by_zero(count, generator):
    return 1 / 0


def test_oranges_take_and_cat():
    def oranges(start):
        n = torch.arange(start, start + 3, dtype=torch.float32)
        return Oranges(n, n + 1, n, torch.stack([n, n, n], 1), n, n, n > start)

    both = Oranges.cat([oranges(0), oranges(10)])
    assert torch.equal(both.col, torch.tensor([0.0, 1, 2, 10, 11, 12]))
    taken = both.take(torch.tensor([4, 0]))
    assert torch.equal(taken.row, torch.tensor([12.0, 1.0])) and taken.rgb.shape == (2, 3)
    assert torch.equal(taken.present, torch.tensor([True, False]))
