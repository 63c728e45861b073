"""Batches drawn ahead by a worker process are the serial loop's, state for state."""

import pytest
import torch

from dockbot.data.stream import BatchStream
from dockbot.errors import DockbotError


def draw(generator):
    return {"x": torch.rand(3, generator=generator), "k": torch.randint(10, (2,), generator=generator)}


def fail(generator):
    raise RuntimeError("cannot draw")


def test_a_worker_draws_the_serial_batches_and_states():
    serial, ahead = [], []
    with BatchStream(draw, torch.Generator().manual_seed(3), worker=False) as stream:
        for _ in range(6):
            serial.append((next(stream), stream.state))
    with BatchStream(draw, torch.Generator().manual_seed(3), worker=True) as stream:
        for _ in range(6):
            ahead.append((next(stream), stream.state))
    for (a, sa), (b, sb) in zip(serial, ahead, strict=True):
        assert torch.equal(a["x"], b["x"]) and torch.equal(a["k"], b["k"]) and torch.equal(sa, sb)


def test_a_stream_resumes_from_a_saved_state():
    with BatchStream(draw, torch.Generator().manual_seed(3), worker=False) as stream:
        next(stream)
        saved = stream.state
        expected = next(stream)
    generator = torch.Generator()
    generator.set_state(saved)
    with BatchStream(draw, generator, worker=True) as resumed:
        assert torch.equal(next(resumed)["x"], expected["x"])


def test_a_worker_that_fails_is_one_clear_error():
    stream = BatchStream(fail, torch.Generator().manual_seed(0), worker=True)
    with stream, pytest.raises(DockbotError, match="the process drawing training batches stopped"):
        next(stream)
