"""Benchmark: each phase's and deploy's throughput on a quiet machine and beside one other busy process.

    python bench/contention.py                    # torch_threads 1 (the default) and 2, every job
    python bench/contention.py --threads 1        # one thread count
    python bench/contention.py --only rl vision   # some jobs

Each job is the real program (``train.py phase=... torch_threads=N`` or ``deploy.py``) with a short
budget, run once on the machine as it is ("quiet") and once beside a ``python -c "while True: pass"``
at normal priority ("contended"); its throughput comes from the run's own figures (vision: steps/s,
where: steps/s with the drawing of its scene pool, rl: env steps/s, deploy: episodes/s of the closed loop
with the eye in an unseen scene). The where phase and deploy start from short vision, where and rl runs
trained first (untimed). Beside each pair the bench prints the machine's state: the load average and
the share of CPU time stolen by the hypervisor while the job ran. It prints a Markdown table and JSON lines.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
JOBS = ("vision", "where", "rl", "deploy")
SETUP = {  # short runs the timed where and deploy jobs start from (trained once, untimed)
    "vision": ["phase=vision", "vision.training.steps=1000", "vision.training.pool_crops=20000"],
    "where": ["phase=where", "where.training.steps=300", "where.training.pool_scenes=5000"],
    "rl": ["phase=rl", "rl.budget.env_steps=1000000", "phase.eval.episodes=100"],
}
TIMED = {  # the timed jobs' budgets: a few seconds each on a quiet 2-core machine
    "vision": ["phase=vision", "vision.training.steps=1500", "vision.training.pool_crops=20000"],
    "where": ["phase=where", "where.training.steps=400", "where.training.pool_scenes=20000"],
    "rl": ["phase=rl", "rl.budget.env_steps=1000000", "phase.eval.episodes=100"],
    "deploy": ["perception=vision", "episodes=300", "camera.texture_contrast=1.0"],
}


def cpu_times() -> tuple[int, int]:
    """(total, steal) jiffies of all CPUs from /proc/stat (zeros where there is none)."""
    try:
        fields = [int(v) for v in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
    except (OSError, ValueError):
        return 0, 0
    return sum(fields), fields[7] if len(fields) > 7 else 0


def run(program: str, overrides: list[str], run_dir: Path) -> None:
    """Run ``program`` (train.py or deploy.py) with ``overrides`` into ``run_dir``; raise if it fails."""
    command = [sys.executable, str(ROOT / program), *overrides, f"hydra.run.dir={run_dir}"]
    result = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
    if result.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{result.stderr[-3000:]}")


def throughput(job: str, run_dir: Path) -> float:
    """The job's own throughput figure from its run folder."""
    if job == "deploy":
        summary = json.loads((run_dir / "summary.json").read_text())
        return summary["episodes"] / summary["episodes_seconds"]
    summary = json.loads((run_dir / "eval.json").read_text())
    if job == "rl":
        return summary["env_steps_per_second"]
    if job == "where":  # steps per second of the whole phase: drawing its scene pool, then training
        return summary["steps"] / (summary["train_seconds"] + summary["pool_seconds"])
    return summary["steps"] / summary["train_seconds"]


def run_beside(program: str, overrides: list[str], run_dir: Path, contended: bool) -> dict:
    """Run ``program`` into ``run_dir``, beside a busy process if ``contended``; the machine's state meanwhile.

    The state: the 1-minute load average as the run began and the share of CPU time the hypervisor stole.
    """
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if contended else None
    try:
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        total, steal = cpu_times()
        run(program, overrides, run_dir)
        total_after, steal_after = cpu_times()
    finally:
        if hog is not None:
            hog.kill()
            hog.wait()
    stolen = (steal_after - steal) / max(total_after - total, 1)
    return {"load_1min": round(load, 2), "steal": round(stolen, 4)}


def measure(job: str, overrides: list[str], folder: Path, contended: bool) -> dict:
    """One timed run of ``job``, beside a busy process if ``contended``; its throughput and the machine's state."""
    run_dir = folder / f"{job}_{'contended' if contended else 'quiet'}"
    state = run_beside("deploy.py" if job == "deploy" else "train.py", overrides, run_dir, contended)
    return {"rate": throughput(job, run_dir), **state}


def main() -> None:
    """Train the short runs the jobs start from, time every job quiet and contended, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="torch_threads to measure")
    parser.add_argument("--only", nargs="+", choices=JOBS, default=list(JOBS))
    parser.add_argument("--out", help="folder for the runs (default: a temporary one)")
    args = parser.parse_args()
    if any(t < 1 for t in args.threads):
        parser.error(f"--threads takes counts >= 1, got {args.threads}")
    folder = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="dockbot_contention_"))
    setup = folder / "setup"
    began = time.perf_counter()
    run("train.py", SETUP["vision"], setup / "vision")
    run("train.py", [*SETUP["where"], f"vision_checkpoint={setup / 'vision'}"], setup / "where")
    run("train.py", SETUP["rl"], setup / "rl")
    print(f"setup runs in {time.perf_counter() - began:.0f} s under {setup}", flush=True)
    starts_from = {"where": [f"vision_checkpoint={setup / 'vision'}"],
                   "deploy": [f"checkpoint={setup / 'rl'}", f"eye={setup / 'where'}"]}  # fmt: skip
    units = {"vision": "steps/s", "where": "steps/s", "rl": "env steps/s", "deploy": "episodes/s"}
    rows = []
    for threads in args.threads:
        for job in args.only:
            overrides = [*TIMED[job], *starts_from.get(job, []), f"torch_threads={threads}"]
            quiet = measure(job, overrides, folder / f"threads{threads}", contended=False)
            busy = measure(job, overrides, folder / f"threads{threads}", contended=True)
            rows.append({"job": job, "torch_threads": threads, "unit": units[job], "quiet": quiet, "contended": busy,
                         "kept": round(busy["rate"] / quiet["rate"], 3)})  # fmt: skip
            print(json.dumps(rows[-1]), flush=True)
    print(f'\n{os.cpu_count()} CPUs; the contended runs beside one `python -c "while True: pass"`\n')
    print("| job | torch_threads | quiet | contended | kept | load (quiet / contended) | steal (quiet / contended) |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        q, c = row["quiet"], row["contended"]
        print(f"| {row['job']} | {row['torch_threads']} | {q['rate']:.1f} {row['unit']} | {c['rate']:.1f} | "
              f"{100 * row['kept']:.0f}% | {q['load_1min']} / {c['load_1min']} | "
              f"{100 * q['steal']:.1f}% / {100 * c['steal']:.1f}% |")  # fmt: skip


if __name__ == "__main__":
    main()
