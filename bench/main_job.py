"""Benchmark: the main job (``python train.py``) against its speed and quality targets.

    python bench/main_job.py                   # the default job, seed 0, on the machine as it is
    python bench/main_job.py --contended       # then the same job beside one busy process
    python bench/main_job.py --seed 1 --override vision.training.steps=36000

Runs the real main job (every phase at its defaults, then the closed loop in the unseen scenes) into a
folder of its own, once on the machine as it is ("quiet") and, with ``--contended``, once more beside a
``python -c "while True: pass"`` at normal priority. From each run's own ``summary.json`` and
``vision/eval.json`` it prints each phase's seconds (vision's training apart), the closed loop's docked
share in each unseen scene against the shortcut's, the vision figures on the test photo, and each target
as met or not: the whole job within 180 s, the vision phase within 90 s (its setup and evaluation too,
not just its training), the worst unseen scene within 3 points of the shortcut. Beside each run: the
load average and the share of CPU time stolen by the hypervisor. Prints a Markdown table and JSON lines: one
per run, then one per unseen scene of each run, worst first (docked share, the shortcut's, each outcome).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.contention import run_beside  # noqa: E402  (bench/ is a folder of scripts, not a package)

# Each target: the figure, the bound, and whether the figure must stay at most (True) or at least it.
TARGETS = {
    "job ≤ 180 s": ("total_seconds", 180.0, True),
    "vision phase ≤ 90 s": ("vision_seconds", 90.0, True),  # all of it: setup, training, evaluation
    "worst unseen scene within 3 points of the shortcut": ("worst_minus_oracle_points", -3.0, False),
}


def job_figures(run_dir: Path) -> dict:
    """The figures the targets are judged on, read from a finished main job's folder."""
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
        vision = json.loads((run_dir / "vision" / "eval.json").read_text())
        seconds = summary["seconds"]
        return {
            "total_seconds": seconds["total"],
            **{f"{phase}_seconds": seconds[phase] for phase in ("vision", "where", "rl", "loop")},
            "vision_train_seconds": vision["train_seconds"],
            "scenes": summary["scenes"],
            "oracle_success": summary["oracle_success"],
            "worst_minus_oracle_points": summary["worst_minus_oracle_points"],
            "reconstruction_error": vision["reconstruction_error"],
            "localised": vision["fields"]["localised"],
            "loop": summary["loop"],
        }
    except (OSError, ValueError, KeyError) as error:
        raise SystemExit(f"{run_dir} is not a finished main job: {error}") from None


def verdicts(figures: dict) -> dict[str, bool]:
    """Each target of :data:`TARGETS`: whether ``figures`` meet it."""
    return {
        name: figures[key] <= bound if at_most else figures[key] >= bound
        for name, (key, bound, at_most) in TARGETS.items()
    }


def main() -> None:
    """Run the main job quiet (and contended with ``--contended``), then print its figures and verdicts."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--contended", action="store_true", help="also run the job beside one busy process")
    parser.add_argument("--override", action="append", default=[], help="key=value for train.py (repeatable)")
    parser.add_argument("--out", help="folder for the runs (default: a temporary one)")
    args = parser.parse_args()
    folder = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="dockbot_main_job_"))
    rows = []
    for contended in (False, True) if args.contended else (False,):
        run_dir = folder / ("contended" if contended else "quiet")
        state = run_beside("train.py", [f"seed={args.seed}", *args.override], run_dir, contended)
        figures = job_figures(run_dir)
        loop = figures.pop("loop")
        rows.append({"run": run_dir.name, **state, **figures, "met": verdicts(figures)})
        print(json.dumps(rows[-1]), flush=True)
        for scene in sorted(loop, key=lambda name: loop[name]["success_rate"]):
            success = loop[scene]["success_rate"]
            print(json.dumps({"run": run_dir.name, "scene": scene, "success": success,
                              "shortcut": figures["oracle_success"],
                              "points_behind": round(100 * (figures["oracle_success"] - success), 1),
                              **loop[scene]["outcomes"]}), flush=True)  # fmt: skip
    print(f"\nseed {args.seed}, runs under {folder}\n")
    print("| run | vision (training) | where | rl (beside) | loop | total | docked, each unseen scene (shortcut) "
          "| worst vs shortcut | reconstruction / localised | load | steal |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        docked = ", ".join(f"{round(1000 * share)}" for share in row["scenes"].values())
        print(f"| {row['run']} | {row['vision_seconds']:.1f} ({row['vision_train_seconds']:.1f}) | "
              f"{row['where_seconds']:.1f} | {row['rl_seconds']:.1f} | {row['loop_seconds']:.1f} | "
              f"{row['total_seconds']:.1f} | {docked} of 1000 ({round(1000 * row['oracle_success'])}) | "
              f"{row['worst_minus_oracle_points']:+.1f} points | {row['reconstruction_error']:.4f} / "
              f"{row['localised']:.3f} | {row['load_1min']} | {100 * row['steal']:.1f}% |")  # fmt: skip
    print("\n| target | " + " | ".join(row["run"] for row in rows) + " |")
    print("|---|" + "---|" * len(rows))
    for name in TARGETS:
        print(f"| {name} | " + " | ".join("met" if row["met"][name] else "**not met**" for row in rows) + " |")


if __name__ == "__main__":
    main()
