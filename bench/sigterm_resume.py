"""Benchmark: SIGTERM at a random moment of a phase, then ``resume=``; does it end as the uninterrupted run.

    python bench/sigterm_resume.py                       # phase rl, 5 random moments
    python bench/sigterm_resume.py --phase vision --trials 3 --seed 1

Each phase runs once uninterrupted with a short budget. Then, for each trial, the same command is sent
SIGTERM after a random delay (seeded; uniform over 20% to 95% of the uninterrupted run's wall time),
the bench checks the exit status (143) and the checkpoint it left, resumes it with
``train.py resume=<last.pt>`` to the end, and compares every tensor of the final checkpoint's state with
the uninterrupted run's. It prints one JSON line per trial and a summary line.
"""

from __future__ import annotations

import argparse
import json
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dockbot.checkpoint import load_checkpoint  # noqa: E402

BUDGETS = {  # a few seconds of training each on 2 cores
    "rl": ["phase=rl", "rl.budget.env_steps=2000000", "phase.eval.episodes=100"],
    "vision": ["phase=vision", "vision.training.steps=2000", "vision.training.pool_crops=20000"],
}


def train(overrides: list[str], run_dir: Path, stop_after: float | None = None) -> tuple[int, float]:
    """``train.py`` with ``overrides`` into ``run_dir``: its exit status and seconds (SIGTERM after ``stop_after``)."""
    command = [sys.executable, str(ROOT / "train.py"), *overrides, f"hydra.run.dir={run_dir}"]
    began = time.perf_counter()
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    if stop_after is not None:
        try:
            child.wait(timeout=stop_after)
        except subprocess.TimeoutExpired:
            child.send_signal(signal.SIGTERM)
    _, errors = child.communicate()
    if child.returncode not in (0, 128 + signal.SIGTERM):
        raise SystemExit(f"{' '.join(command)} failed ({child.returncode}):\n{errors[-3000:]}")
    return child.returncode, time.perf_counter() - began


def same_state(a: object, b: object) -> bool:
    """Whether two checkpoint states hold equal tensors and values throughout."""
    if isinstance(a, torch.Tensor):
        return isinstance(b, torch.Tensor) and a.shape == b.shape and bool(torch.equal(a, b))
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same_state(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple):
        return isinstance(b, list | tuple) and len(a) == len(b) and all(map(same_state, a, b))
    return a == b


def main() -> None:
    """Parse the arguments, run the uninterrupted and the interrupted runs, print the comparison."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--phase", default="rl", choices=sorted(BUDGETS))
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0, help="seeds the moments of the SIGTERMs")
    args = parser.parse_args()
    moments = random.Random(args.seed)
    overrides = BUDGETS[args.phase]
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        _, seconds = train(overrides, folder / "whole")
        whole = load_checkpoint(folder / "whole", args.phase)["state"]
        exact = 0
        for trial in range(args.trials):
            run = folder / f"stopped_{trial}"
            delay = moments.uniform(0.2 * seconds, 0.95 * seconds)  # the first fifth is mostly start-up
            status, _ = train(overrides, run, stop_after=delay)
            last = run / "checkpoints" / "last.pt"
            stopped_at = load_checkpoint(last, args.phase)["state"]["counters"] if last.is_file() else None
            resumed = run  # exit 0: it ended before the signal came
            if status != 0:
                resumed = folder / f"resumed_{trial}"
                train([f"resume={last}"], resumed)
            same = same_state(whole, load_checkpoint(resumed, args.phase)["state"])
            exact += same
            print(json.dumps({"trial": trial, "sigterm_after_s": round(delay, 2), "exit_status": status,
                              "checkpoint_counters": stopped_at, "resumed_state_equal": same}))  # fmt: skip
        print(json.dumps({"phase": args.phase, "uninterrupted_s": round(seconds, 1), "trials": args.trials,
                          "bit_exact": exact}))  # fmt: skip


if __name__ == "__main__":
    main()
