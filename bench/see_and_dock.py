"""Benchmark the eye in the loop: docking with perception=oracle against perception=vision, and disturbances.

    python bench/see_and_dock.py --rl outputs/rl/<run> --eye outputs/where/<run>   # default: the newest runs
    python bench/see_and_dock.py --episodes 300                                     # a quicker, coarser table

Every row runs the same seeded starts (``phase.eval.seed`` of the rl phase, 12345) greedily: the oracle
(the paper's shortcut, f from the pose), then the chained network on the default camera and on the camera
with one disturbance each: perspective tilt, lighting (gain 0.6-1.4 and a gradient), sensor noise, and
all three. Each camera runs twice: with the ideal camera's read-out (image rows and columns taken as the
visual field) and with the read-out calibrated on 2000 frames of that camera at random poses
(``dockbot/runtime/calibration.py``, as ``deploy.py`` does; its own seed, apart from the starts). Besides the
outcomes, each vision row reports the eye on the rendered first frames of its starts: how often it sees
the orange, and its median error and mean row bias (px, in the image) against the world's position.
Prints a Markdown table and JSON lines.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch

from dockbot.checkpoint import newest_checkpoint
from dockbot.evaluation import run_episodes
from dockbot.runtime.calibration import fit_calibration
from dockbot.runtime.eye import load_eye
from dockbot.runtime.pilot import ChainedNetwork, Perception
from dockbot.runtime.policy import greedy_policy, load_rl_model
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.starts import fixed_starts

ROOT = Path(__file__).resolve().parents[1]

DISTURBANCES: dict[str, dict] = {
    "default camera": {},
    "tilt (perspective 0.3)": {"perspective": 0.3},
    "lighting (gain 0.6-1.4, gradient 0.5)": {"brightness": [0.6, 1.4], "gradient": 0.5},
    "noise (std 0.03)": {"noise": 0.03},
    "all three": {"perspective": 0.3, "brightness": [0.6, 1.4], "gradient": 0.5, "noise": 0.03},
}


def eye_on_first_frames(network: ChainedNetwork, camera: Camera, starts: torch.Tensor, seed: int) -> dict:
    """How the eye reads the rendered first frame of every start, against the world's target position."""
    x, y, phi = starts.T
    sighting = network.eye.see(camera.render(x, y, phi, torch.Generator().manual_seed(seed)))
    col, row = camera.target_position(x, y, phi)
    found = sighting.found
    error = torch.hypot(sighting.col - col, sighting.row - row)[found]
    return {
        "seen": round(float(found.float().mean()), 4),
        "median_px": round(float(error.median()), 3) if len(error) else None,
        "row_bias_px": round(float((sighting.row - row)[found].mean()), 3) if len(error) else None,
    }


def main() -> None:
    """Run the oracle and every camera setting on the same starts; print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rl", help="an rl run or checkpoint (default: the newest under outputs/)")
    parser.add_argument("--eye", help="a where run or checkpoint (default: the newest under outputs/)")
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--calibration-frames", type=int, default=2000)
    parser.add_argument("--calibration-seed", type=int, default=1)
    args = parser.parse_args()
    rl_path = Path(args.rl) if args.rl else newest_checkpoint(ROOT / "outputs", "rl")
    eye_path = Path(args.eye) if args.eye else newest_checkpoint(ROOT / "outputs", "where")
    model, eye = load_rl_model(rl_path), load_eye(eye_path)
    network = ChainedNetwork(eye, model.encoder, model.network)
    starts = fixed_starts(model.world, args.episodes, args.seed)
    policy = greedy_policy(model.network)
    rows = []

    def run(name: str, perceive: Perception | None = None, extra: dict | None = None) -> None:
        started = time.perf_counter()
        generator = torch.Generator().manual_seed(args.seed)
        summary = run_episodes(model.world, model.encoder, policy, starts, generator, perceive=perceive).summary()
        rows.append(
            {"perception": name, **summary, **(extra or {}), "seconds": round(time.perf_counter() - started, 1)}
        )
        print(json.dumps(rows[-1]), flush=True)

    run("oracle")
    for name, change in DISTURBANCES.items():
        camera = Camera(CameraConfig.from_mapping(change), model.world)
        first = eye_on_first_frames(network, camera, starts, args.seed)
        network.calibration = None
        run(f"vision, {name}", network.perception(camera), {"read-out": "ideal camera", **first})
        generator = torch.Generator().manual_seed(args.calibration_seed)
        network.calibration, report = fit_calibration(eye, camera, args.calibration_frames, 2, generator)
        run(f"vision, {name}", network.perception(camera),
            {"read-out": "calibrated", **first, "calibrated_p95_px": report["calibrated"]["p95_px"]})  # fmt: skip
    print(f"\nrl {rl_path}; eye {eye_path}; {args.episodes} starts (seed {args.seed}); the decoded where code\n")
    print("| perception | read-out | success | docked / hit / lost / timeout / stopped | mean docked path | eye sees | "
          "median px | row bias px | calibrated p95 px |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        counts = " / ".join(str(row["outcomes"][k]) for k in ("docked", "hit", "lost", "timeout", "stopped"))
        print(f"| {row['perception']} | {row.get('read-out', '')} | {row['success_rate']:.3f} | {counts} | "
              f"{row['mean_steps_docked']} | {row.get('seen', '')} | {row.get('median_px', '')} | "
              f"{row.get('row_bias_px', '')} | {row.get('calibrated_p95_px', '')} |")  # fmt: skip


if __name__ == "__main__":
    main()
