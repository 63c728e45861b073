"""Benchmark the eye's speed: frames per second batched (the simulator's loop) and one camera frame (the robot).

    python bench/eye_speed.py --run outputs/all/<job>/where      # a where run (default: the newest one)
    python bench/eye_speed.py --run <where run> --threads 2

Batched: ``eye.see`` on batches of ``--batch`` 24x16 frames, as the simulated closed loop calls it, for
about ``--seconds``. One frame: a 640x480 RGB camera frame resized to the eye's input and seen alone
(``eye.resize`` then ``eye.see``), as the ROS 2 driver does per camera message; median and 95th percentile
of ``--frames`` calls. Prints a Markdown table and a JSON line.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from dockbot.checkpoint import newest_checkpoint
from dockbot.runtime.eye import Eye, load_eye

ROOT = Path(__file__).resolve().parents[1]


def batched_rate(eye: Eye, batch: int, seconds: float) -> float:
    """Frames per second of ``eye.see`` on seeded batches of ``batch`` frames, over about ``seconds``."""
    frames = torch.rand(batch, *eye.input_shape, generator=torch.Generator().manual_seed(0))
    eye.see(frames)  # warm-up: the first call allocates
    calls, started = 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        eye.see(frames)
        calls += 1
    return calls * batch / (time.perf_counter() - started)


def single_frame_ms(eye: Eye, frames: int) -> tuple[float, float]:
    """Median and 95th percentile (ms) of resizing one 640x480 camera frame and seeing it."""
    camera = np.random.default_rng(0).integers(0, 256, (480, 640, 3), dtype=np.uint8)
    eye.see(eye.resize(camera)[None])
    times = []
    for _ in range(frames):
        started = time.perf_counter()
        eye.see(eye.resize(camera)[None])
        times.append(1000 * (time.perf_counter() - started))
    return float(np.median(times)), float(np.quantile(times, 0.95))


def main() -> None:
    """Load the eye, time it both ways, print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--run", help="a where run folder or checkpoint (default: the newest under outputs/)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (the loop and the robot use one)")
    parser.add_argument("--batch", type=int, default=100, help="frames per batched call (the loop's robots)")
    parser.add_argument("--seconds", type=float, default=5.0, help="how long to time the batched calls")
    parser.add_argument("--frames", type=int, default=300, help="single camera frames to time")
    args = parser.parse_args()
    if args.threads < 1 or args.batch < 1 or args.frames < 1 or args.seconds <= 0:
        parser.error("--threads, --batch and --frames must be >= 1 and --seconds > 0")
    torch.set_num_threads(args.threads)
    path = Path(args.run) if args.run else newest_checkpoint(ROOT / "outputs", "where")
    eye = load_eye(path)
    rate = batched_rate(eye, args.batch, args.seconds)
    median, p95 = single_frame_ms(eye, args.frames)
    kind = f"deep ({eye.hierarchy.rule}, {list(eye.hierarchy.channels)})" if eye.hierarchy else eye.what_input
    record = {"run": str(path), "eye": kind, "threads": args.threads, "batch": args.batch,
              "frames_per_second": round(rate, 1), "frame_ms_median": round(median, 3),
              "frame_ms_p95": round(p95, 3)}  # fmt: skip
    print(json.dumps(record))
    print("\n| eye | threads | batched frames/s | one camera frame, median ms | 95th ms |")
    print("|---|---|---|---|---|")
    print(f"| {kind} | {args.threads} | {rate:.0f} | {median:.2f} | {p95:.2f} |")


if __name__ == "__main__":
    main()
