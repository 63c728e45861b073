"""Benchmark deploy.py robot=ros2 against the fake ROS 2 base: docking on seeded starts, command rate, stop time.

    .venv-ros/bin/python bench/ros2_dock.py --rl outputs/all/<run>/rl --eye outputs/all/<run>/where

Each start runs the fake base (``dockbot.robots.fake_base``, the default camera) and ``deploy.py robot=ros2``
as two ROS 2 processes on this host, with one world step per command (10 Hz, 0.09 m/s at 100 px/m,
1 rad/s). The starts are the first ``--episodes`` of the rl evaluation's seeded set (12345). Then
``--silence-runs`` runs where the base goes silent 0.5 s after the first move measure the time from sensor
silence to the first zero command (target: the 0.5 s timeout plus one 0.1 s command period). The same starts
in the simulator with the same eye (ideal camera read-out, as the ROS driver reads) are the reference.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

DRIVE = ["robot.rate_hz=10", "robot.drive.linear_speed=0.09", "robot.drive.angular_speed=1.0",
         "robot.drive.max_angular=1.0"]  # fmt: skip


def episode(start: list[float], rl: str, eye: str, folder: Path, *base_args: str, driver_args: tuple = ()) -> dict:
    """One run of the two peers; the fake base's result and the driver's summary."""
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": str(random.randint(1, 100)),
           "ROS_LOG_DIR": str(folder / "ros_log"), "PYTHONPATH": str(ROOT)}  # fmt: skip
    out = folder / "base.json"
    base = subprocess.Popen([sys.executable, "-m", "dockbot.robots.fake_base", "--start", ",".join(map(str, start)),
                             "--out", str(out), "--duration", "90", *base_args], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        driver = subprocess.run([sys.executable, str(ROOT / "deploy.py"), "robot=ros2", f"checkpoint={rl}",
                                 f"eye={eye}", *DRIVE, *driver_args, f"hydra.run.dir={folder / 'run'}"],
                                cwd=ROOT, env=env, capture_output=True, text=True, timeout=200)  # fmt: skip
        base.wait(timeout=100)
    finally:
        base.kill()
    summary = json.loads(driver.stdout.strip().splitlines()[-1]) if driver.returncode == 0 else {"error": driver.stderr}
    return {"driver": summary, "base": json.loads(out.read_text()) if out.is_file() else None}


def main() -> None:
    """Run the starts and the silence runs; print JSON lines and a summary table."""
    import torch

    from dockbot.evaluation import run_episodes
    from dockbot.runtime.eye import load_eye
    from dockbot.runtime.pilot import ChainedNetwork
    from dockbot.runtime.policy import greedy_policy, load_rl_model
    from dockbot.world.camera import Camera, CameraConfig
    from dockbot.world.starts import fixed_starts

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rl", required=True)
    parser.add_argument("--eye", required=True)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--silence-runs", type=int, default=5)
    args = parser.parse_args()
    model = load_rl_model(args.rl)
    starts = fixed_starts(model.world, args.episodes, 12345)
    network = ChainedNetwork(load_eye(args.eye), model.encoder, model.network)
    perceive = network.perception(Camera(CameraConfig(), model.world))
    sim = run_episodes(model.world, model.encoder, greedy_policy(model.network), starts,
                       torch.Generator().manual_seed(0), perceive=perceive)  # fmt: skip
    runs = []
    with tempfile.TemporaryDirectory() as scratch:
        for i, start in enumerate(starts.tolist()):
            runs.append(episode(start, args.rl, args.eye, Path(scratch) / f"e{i}"))
            print(json.dumps({"start": [round(v, 3) for v in start], **runs[-1]}), flush=True)
        silences = []
        for i in range(args.silence_runs):
            result = episode([14.0, 0.5 * (i - 2), 0.0], args.rl, args.eye, Path(scratch) / f"s{i}", "--silent-after",
                             "0.5", driver_args=("robot.max_run_s=4",))  # fmt: skip
            silences.append(result["base"]["zero_after_silence_s"] if result["base"] else None)
            print(json.dumps({"silence": i, **result}), flush=True)
    docked = sum(r["base"] is not None and r["base"]["outcome"] == "docked" for r in runs)
    rates = [r["base"]["command_rate_hz"] for r in runs if r["base"]]
    grips = sum(r["base"] is not None and r["base"]["gripper"] for r in runs)
    print("\n| through ROS 2 | docked | gripper command | median command rate | stop after silence (s) |")
    print("|---|---|---|---|---|")
    median_rate = sorted(rates)[len(rates) // 2]
    print(f"| {args.episodes} starts | {docked} / {args.episodes} | {grips} | {median_rate:.2f} Hz | "
          f"{', '.join(f'{s:.3f}' for s in silences if s is not None)} |")  # fmt: skip
    print(f"simulator, same starts, same eye (ideal camera): {int((sim.outcome == 1).sum())} / {args.episodes} docked")


if __name__ == "__main__":
    main()
