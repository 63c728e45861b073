"""The ROS 2 driver's teardown is bounded: a hang in it ends the process, saying where it hung."""

import subprocess
import sys
import textwrap
import time

PROGRAM = textwrap.dedent(
    """
    import sys, time
    from dockbot.robots.ros2 import bounded

    def hanging_teardown():
        time.sleep(float(sys.argv[1]))

    with bounded(0.5):
        hanging_teardown()
    time.sleep(1.0)  # past the bound: a cancelled watchdog must not fire afterwards
    print("ended")
    """
)


def run(block_seconds: float) -> tuple[subprocess.CompletedProcess, float]:
    started = time.monotonic()
    done = subprocess.run([sys.executable, "-c", PROGRAM, str(block_seconds)], capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    return done, time.monotonic() - started


def test_a_teardown_that_hangs_ends_the_process_with_its_stack():
    done, seconds = run(60.0)
    assert done.returncode == 1 and "ended" not in done.stdout
    assert "Timeout" in done.stderr and "hanging_teardown" in done.stderr  # where it hung
    assert seconds < 50  # well before the block would have ended


def test_a_teardown_within_its_bound_ends_normally():
    done, _ = run(0.0)
    assert done.returncode == 0 and done.stdout.strip() == "ended" and "Timeout" not in done.stderr
