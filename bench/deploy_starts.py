"""Benchmark: ``deploy.py starts=FILE`` on a large starts file: time, peak memory and files written.

    python bench/deploy_starts.py                          # 20 000 starts, a short rl run trained first
    python bench/deploy_starts.py --starts 100000 --checkpoint outputs/rl/<run>
    python bench/deploy_starts.py --perception vision --eye outputs/where/<run> --starts 5000

The starts are seeded random starts of the world (``dockbot.world.starts.fixed_starts``) written to a CSV.
``deploy.py`` runs in its own process (``batch_episodes`` at its default unless ``--batch`` is given);
the bench prints its wall time, its peak resident memory (its own ``ru_maxrss``, from ``os.wait4``), the number of files
it wrote and their size, as a JSON line.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dockbot.world.docking import WorldConfig  # noqa: E402
from dockbot.world.starts import fixed_starts  # noqa: E402

SETUP_RL = ["phase=rl", "rl.budget.env_steps=1000000", "phase.eval.episodes=100"]  # a short run to deploy


def write_starts(path: Path, count: int, seed: int) -> None:
    """``count`` seeded random starts of the default world as a CSV with columns x, y, phi."""
    starts = fixed_starts(WorldConfig(), count, seed)
    with path.open("w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(["x", "y", "phi"])
        out.writerows([[f"{float(v):.6f}" for v in row] for row in starts])


def run(program: str, overrides: list[str]) -> tuple[float, float]:
    """Run ``program`` with ``overrides``; its wall seconds and peak resident MiB (exit with its error if it fails)."""
    command = [sys.executable, str(ROOT / program), *overrides]
    began = time.perf_counter()
    with tempfile.TemporaryFile("w+") as errors:
        child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=errors, cwd=ROOT)
        _, status, usage = os.wait4(child.pid, 0)  # this child's own peak, not that of earlier children
        child.returncode = os.waitstatus_to_exitcode(status)
        if child.returncode != 0:
            errors.seek(0)
            raise SystemExit(f"{' '.join(command)} failed:\n{errors.read()[-3000:]}")
    return time.perf_counter() - began, usage.ru_maxrss / 1024


def main() -> None:
    """Parse the arguments, write the starts, run deploy.py on them and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--starts", type=int, default=20000, help="how many starts (default 20000)")
    parser.add_argument("--seed", type=int, default=7, help="the starts' seed")
    parser.add_argument("--checkpoint", help="an rl run or checkpoint (default: a short rl run trained first)")
    parser.add_argument("--perception", default="oracle", choices=["oracle", "vision"])
    parser.add_argument("--eye", help="perception=vision: a where run or checkpoint")
    parser.add_argument("--batch", type=int, help="deploy.py's batch_episodes (default: its own default)")
    args = parser.parse_args()
    if args.starts < 1:
        parser.error("--starts must be at least 1")
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        checkpoint = args.checkpoint
        if checkpoint is None:
            checkpoint = str(folder / "rl")
            run("train.py", [*SETUP_RL, f"hydra.run.dir={checkpoint}"])
        starts = folder / "starts.csv"
        write_starts(starts, args.starts, args.seed)
        overrides = [f"checkpoint={checkpoint}", f"starts={starts}", f"perception={args.perception}",
                     f"hydra.run.dir={folder / 'deploy'}"]  # fmt: skip
        if args.eye:
            overrides.append(f"eye={args.eye}")
        if args.batch is not None:
            overrides.append(f"batch_episodes={args.batch}")
        seconds, peak_mib = run("deploy.py", overrides)
        files = [p for p in (folder / "deploy").rglob("*") if p.is_file()]
        summary = json.loads((folder / "deploy" / "summary.json").read_text())
        print(json.dumps({
            "starts": args.starts, "perception": args.perception, "batch_episodes": args.batch,
            "seconds": round(seconds, 1), "episodes_seconds": summary["episodes_seconds"],
            "peak_rss_mib": round(peak_mib, 1),
            "files": len(files), "files_mib": round(sum(p.stat().st_size for p in files) / 2**20, 1),
            "success_rate": summary["success_rate"],
        }))  # fmt: skip


if __name__ == "__main__":
    main()
