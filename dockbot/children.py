"""The processes dockbot starts (a phase beside the others, a batch worker) end with the one that started them.

A parent killed outright (SIGKILL, or SIGTERM before it handles it) cannot stop its children, so each
child watches its parent itself.
"""

from __future__ import annotations

import os
import signal
import threading
import time

WATCH_SECONDS = 1.0  # how often a child looks whether its parent is still there


def end_with_parent(parent: int, how: signal.Signals = signal.SIGINT) -> None:
    """Send this process ``how`` once process ``parent`` is gone (its parent changes), from a daemon thread.

    ``SIGINT`` lets a training loop keep its checkpoint and stop as on Ctrl-C; ``SIGTERM`` just ends it.
    """

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCH_SECONDS)
        os.kill(os.getpid(), how)

    threading.Thread(target=watch, name="dockbot-parent-watch", daemon=True).start()
