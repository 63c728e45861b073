"""A process dockbot starts does not outlive the one that started it."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

CHILD = (
    "import os, signal, time\n"
    "from dockbot.children import end_with_parent\n"
    "end_with_parent(os.getppid(), signal.SIGTERM)\n"
    "time.sleep(60)\n"
)


def running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return False
    return state != "Z"  # a zombie has ended; only its exit status waits to be collected


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads process states from /proc")
def test_a_child_ends_soon_after_its_parent_is_killed(tmp_path):
    parent_script = tmp_path / "parent.py"
    parent_script.write_text(
        "import subprocess, sys, time\n"
        f"child = subprocess.Popen([sys.executable, '-c', {CHILD!r}])\n"
        "print(child.pid, flush=True)\n"
        "time.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, str(parent_script)], stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    try:
        time.sleep(0.5)
        assert running(child)
        parent.kill()  # SIGKILL: the parent can do nothing about its child
        parent.wait()
        deadline = time.monotonic() + 10
        while running(child) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not running(child), "the child outlived its parent"
    finally:
        if running(child):
            os.kill(child, 9)
