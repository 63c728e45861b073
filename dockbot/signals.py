"""Stop signals, handled one way by every program: a flag checked between whole steps, batches or frames.

Ctrl-C (SIGINT) and SIGTERM (kill, timeout, systemd, a scheduler) set :attr:`Interrupt.requested`; the
program finishes the step, batch or frame it is in, writes what it has, and exits with 128 + the signal
(130, 143) through :meth:`Interrupt.end`, without a traceback. A second signal while it ends is ignored.
"""

from __future__ import annotations

import signal
import sys
import threading
from pathlib import Path
from typing import Any, NoReturn

from dockbot.checkpoint import LAST

STOP_SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM)  # Ctrl-C; kill, timeout, systemd, SLURM
# submitit's: SLURM sends it ahead of a job's time limit or preemption, and submitit's handler requeues the job
REQUEUE_SIGNAL = signal.SIGUSR2


class Interrupt:
    """Turns Ctrl-C (SIGINT) and SIGTERM into a flag that a program checks between steps, batches or frames.

    In training, a checkpoint is never written from a half-done step, and a run stopped by ``kill``, ``timeout``,
    systemd or a scheduler's preemption keeps what it learnt, as on Ctrl-C. Where a launcher handles
    REQUEUE_SIGNAL (submitit under ``launcher=slurm``), that signal stops the loop the same way, and the
    launcher's handler then requeues the job, which continues from the checkpoint (``resume=auto``).
    Only the main thread can own signal handlers.
    """

    def __init__(self) -> None:
        self.signal: signal.Signals | None = None
        self._previous: dict[signal.Signals, Any] = {}
        if threading.current_thread() is threading.main_thread():
            self._previous = {sig: signal.signal(sig, self._request) for sig in STOP_SIGNALS}
            if callable(signal.getsignal(REQUEUE_SIGNAL)):  # a launcher's handler, not the default or ignore
                self._previous[REQUEUE_SIGNAL] = signal.signal(REQUEUE_SIGNAL, self._request)

    @classmethod
    def for_signal(cls, sig: signal.Signals) -> Interrupt:
        """An interrupt that has already received ``sig`` and handles nothing (to :meth:`end` a program)."""
        interrupt = cls.__new__(cls)
        interrupt.signal, interrupt._previous = sig, {}
        return interrupt

    @property
    def requested(self) -> bool:
        """Whether a stop signal arrived."""
        return self.signal is not None

    def _request(self, signum: int, frame: Any) -> None:
        if self.signal is None:  # the first one says how the run was stopped; more change nothing
            self.signal = signal.Signals(signum)

    def stop(self, checkpoints: Path, progress: str, command: str | None = None) -> None:
        """Report where the run stopped and how to continue it, then exit with 128 + the signal (130, 143).

        ``command`` says how to continue (default: ``python train.py resume=<checkpoints>/last.pt``).
        """
        how = self.describe()
        if self.signal == REQUEUE_SIGNAL:  # the checkpoint is written: now the launcher requeues the job
            launcher = self._previous[REQUEUE_SIGNAL]
            print(f"\n{how} at {progress}; {checkpoints / LAST} is written and the launcher requeues the job, "
                  "which continues from it (resume=auto)", file=sys.stderr)  # fmt: skip
            self.restore()
            launcher(int(self.signal), None)
        command = command or f"python train.py resume={checkpoints / LAST}"
        self.end(f"{how} at {progress}; continue with: {command}")

    def end(self, message: str) -> NoReturn:
        """Print ``message`` and exit with 128 + the signal (130, 143); from here a second signal is ignored.

        The program is ending: another Ctrl-C or SIGTERM (a user pressing twice, a supervisor's repeat)
        must not interrupt what is left of it with a traceback.
        """
        print(f"\n{message}", file=sys.stderr)
        self._previous = {}
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                signal.signal(sig, signal.SIG_IGN)
        raise SystemExit(stop_status(self.signal))

    def describe(self) -> str:
        """How the run was stopped: ``interrupted`` (Ctrl-C) or ``stopped by SIGTERM``."""
        return "interrupted" if self.signal == signal.SIGINT else f"stopped by {self.signal.name}"

    def __enter__(self) -> Interrupt:
        return self

    def __exit__(self, *exc: object) -> None:
        self.restore()

    def restore(self) -> None:
        """Give the stop signals back their previous meaning."""
        for sig, previous in self._previous.items():
            signal.signal(sig, previous)
        self._previous = {}


def stop_status(sig: signal.Signals) -> int:
    """The exit status of a run stopped by ``sig``, as a shell reports a process killed by it (128 + its number)."""
    return 128 + int(sig)


STOPPED_STATUSES: frozenset[int] = frozenset(stop_status(sig) for sig in STOP_SIGNALS)  # 130, 143
