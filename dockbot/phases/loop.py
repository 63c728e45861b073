"""The training loop's plumbing, written once for every phase: schedule, progress, Ctrl-C, checkpoints, writer.

A phase supplies its step, its state (through a ``checkpoint(name)`` function) and its logging; the loop
owns everything around them, so resume, periodic checkpoints and Ctrl-C behave the same in every phase::

    with PhaseLoop("where", run_dir, options.phase, counters, "steps", training.steps, checkpoint) as loop:
        for _ in loop:                 # stops at the budget; Ctrl-C: checkpoint, then exit 130
            ...one training step, counters["steps"] += 1...
            if loop.due("log"):
                ...write scalars to loop.writer...
    seconds = loop.seconds            # training time; last.pt is written after the last step
"""

from __future__ import annotations

import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, TextIO

from torch.utils.tensorboard import SummaryWriter
from tqdm import tqdm

from dockbot.checkpoint import LAST, check_writable
from dockbot.errors import DockbotError
from dockbot.signals import Interrupt

LINE_SECONDS = 10.0  # progress to a file or pipe: one line this often, not a bar redrawn many times a second


class Schedule:
    """Periodic events of a training loop (log, figure, checkpoint) at multiples of their intervals.

    Intervals are the phase's ``<event>_every_<unit>`` settings (:mod:`dockbot.phases.options`). The first events
    fall on the next multiple after ``counter``, so a resumed run logs and checkpoints where the
    original would have.
    """

    def __init__(self, phase: Any, unit: str, counter: int) -> None:
        self._every = {e: int(getattr(phase, f"{e}_every_{unit}")) for e in ("log", "figure", "checkpoint")}
        self._next = {event: (counter // n + 1) * n for event, n in self._every.items()}

    def due(self, event: str, counter: int) -> bool:
        """Whether ``event`` is due at ``counter``; if so, its next one is one interval later."""
        if counter < self._next[event]:
            return False
        self._next[event] += self._every[event]
        return True


class LineProgress:
    """Progress for a log file: a line ``desc: n/total unit (rate/s) postfix`` every ``seconds``, and at the end.

    The part of tqdm's interface that the loop uses (``update``, ``set_postfix``, ``close``).
    """

    def __init__(self, total: int, initial: int, desc: str, unit: str, stream: TextIO,
                 seconds: float = LINE_SECONDS) -> None:  # fmt: skip
        self.total, self.n, self.desc, self.unit = total, initial, desc, unit
        self.stream, self.seconds = stream, seconds
        self._start_n, self._started = initial, time.perf_counter()
        self._last, self._postfix, self._closed = self._started, "", False

    def update(self, n: int = 1) -> None:
        """Count ``n`` more; write a line if the last one is ``seconds`` old."""
        self.n += n
        if time.perf_counter() - self._last >= self.seconds:
            self._write()

    def set_postfix(self, refresh: bool = False, **values: Any) -> None:
        """Figures to append to the next line (as tqdm's ``set_postfix``)."""
        self._postfix = ", ".join(f"{key}={value}" for key, value in values.items())

    def close(self) -> None:
        """Write the final line once."""
        if not self._closed:
            self._closed = True
            self._write()

    def _write(self) -> None:
        now = time.perf_counter()
        rate = (self.n - self._start_n) / max(now - self._started, 1e-9)
        postfix = f" {self._postfix}" if self._postfix else ""
        print(f"{self.desc}: {self.n}/{self.total} {self.unit} ({rate:.1f}/s){postfix}", file=self.stream, flush=True)
        self._last = now


def progress_bar(total: int, initial: int, desc: str, unit: str, stream: TextIO | None = None) -> tqdm | LineProgress:
    """A tqdm bar on a terminal; to a file or a pipe (a log, a cluster job), a :class:`LineProgress`."""
    stream = stream or sys.stderr
    if stream.isatty():
        return tqdm(total=total, initial=initial, desc=desc, unit=unit, dynamic_ncols=True, mininterval=0.5,
                    file=stream)  # fmt: skip
    return LineProgress(total, initial, desc, unit, stream)


class PhaseLoop:
    """One training run's loop around a phase's steps (see the module docstring).

    Args:
        name: the phase, as the progress shows it.
        run_dir: the run folder; TensorBoard events go to ``run_dir/tensorboard``.
        phase: the phase's settings, with ``log/figure/checkpoint_every_<unit>`` (:mod:`dockbot.phases.options`).
        counters: the run's counters, which the phase's steps advance (read, never written, here).
        unit: the counter that the schedule and the periodic checkpoints count (``steps``, ``env_steps``).
        total: the budget the progress shows, in counters[``progress``].
        checkpoint: writes the phase's state to ``checkpoints/<name>`` (``name`` may be an absolute path).
        progress: the counter the progress shows (default ``unit``).
        finished: whether the budget is used up (default: counters[``progress``] >= ``total``).
        digits: of the step in periodic checkpoints' names, ``step_<counter>.pt``.
    """

    def __init__(self, name: str, run_dir: Path, phase: Any, counters: dict[str, int], unit: str, total: int,
                 checkpoint: Callable[[str], None], progress: str | None = None,
                 finished: Callable[[], bool] | None = None, digits: int = 8) -> None:  # fmt: skip
        self.counters, self.unit, self.progress = counters, unit, progress or unit
        self.checkpoint, self.digits = checkpoint, digits
        self.checkpoints = check_writable(run_dir / "checkpoints")  # found now, not after the whole budget
        self._finished = finished or (lambda: counters[self.progress] >= total)
        self.schedule = Schedule(phase, unit, counters[unit])
        self.writer = SummaryWriter(str(run_dir / "tensorboard"))
        shown = self.progress.removeprefix("env_").removesuffix("s")  # step (steps, env steps) or trial
        self.bar = progress_bar(total, counters[self.progress], name, shown)
        self.interrupt = Interrupt()
        self.resume_command = phase.resume_command  # a main job's phase: the job's own command
        self.started, self.seconds = time.perf_counter(), 0.0

    def __enter__(self) -> PhaseLoop:
        return self

    def __exit__(self, *exc: object) -> None:
        """Every exit path: give Ctrl-C back, close the progress and the TensorBoard writer."""
        self.interrupt.restore()
        self.bar.close()
        self.writer.close()

    def __iter__(self) -> Iterator[None]:
        """Yield once per step until the budget is used; then time the run and write ``last.pt``.

        Before a step, a pending Ctrl-C writes ``last.pt`` and exits (130); after it, the progress advances
        and a periodic checkpoint is written when due.
        """
        shown = self.counters[self.progress]
        while not self._finished():
            if self.interrupt.requested:  # Ctrl-C or SIGTERM: keep what was learnt, between two whole steps
                self._final_checkpoint()
                progress = f"{self.counters[self.unit]} {self.unit.replace('_', ' ')}"
                self.interrupt.stop(self.checkpoints, progress, self.resume_command)
            yield
            self.bar.update(self.counters[self.progress] - shown)
            shown = self.counters[self.progress]
            if self.schedule.due("checkpoint", self.counters[self.unit]):
                self._periodic_checkpoint()
        # After the last step Ctrl-C and SIGTERM stop at once again: nothing is left to lose.
        self.interrupt.restore()
        self.bar.close()
        self.seconds = time.perf_counter() - self.started
        self._final_checkpoint()

    def rate(self, count: float) -> float:
        """``count`` per second of training time, to one decimal (a run too short to time is not a division by 0)."""
        return round(count / max(self.seconds, 1e-9), 1)

    def _periodic_checkpoint(self) -> None:
        """``step_<n>.pt`` and ``last.pt``; if they cannot be written, say so and train on (it is all in memory)."""
        try:
            self.checkpoint(f"step_{self.counters[self.unit]:0{self.digits}d}.pt")
            self.checkpoint(LAST)
        except DockbotError as error:
            print(f"\nwarning: {error}; training goes on with the weights in memory and tries again at the next "
                  "checkpoint", file=sys.stderr)  # fmt: skip

    def _final_checkpoint(self) -> None:
        """``last.pt``; if it cannot be written there, a rescue copy and a :class:`DockbotError` naming both.

        The rescue copy goes into a new folder of the system's temporary files.
        """
        try:
            self.checkpoint(LAST)
        except DockbotError as error:
            rescue = Path(tempfile.mkdtemp(prefix="dockbot-rescue-")) / LAST
            self.checkpoint(str(rescue))  # an absolute name: checkpoints / name is the name itself
            raise DockbotError(f"{error}; the trained run was saved to {rescue} instead "
                               f"(continue or deploy from there)") from None  # fmt: skip

    def due(self, event: str) -> bool:
        """Whether ``event`` (``log`` or ``figure``) is due after this step."""
        return self.schedule.due(event, self.counters[self.unit])

    def show(self, **figures: Any) -> None:
        """Figures to show beside the progress."""
        self.bar.set_postfix(refresh=False, **figures)
