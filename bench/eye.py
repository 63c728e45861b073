"""Benchmark the eye in scenes it never saw: leave one photo out, train without it, test on it.

    python bench/eye.py                                   # every bundled photo in turn (~6 min a fold, 2 cores)
    python bench/eye.py --images-dir ~/photos             # the photos of your folder in turn
    python bench/eye.py --photos flower.jpg chelsea.png   # only these folds
    python bench/eye.py --rl outputs/rl/<run>             # also the closed loop in each fold's unseen scenes
    python bench/eye.py --override where.scenes.negatives_share=0   # an ablation (any train.py override)
    python bench/eye.py --out bench_runs/eye --reuse      # measure folds already trained there again
    python bench/eye.py --eye onelayer=where=onelayer --eye backprop=where=backprop   # more eyes, same folds

Each fold holds one photo out as its test photo and the photo listed before it (cyclically) as its
validation photo; phases vision and where train on the rest (the default presets, or ``--override``),
and the where phase chooses its "no orange" threshold on the validation photo. Nothing of a fold has
seen its test photo. On ``--count`` seeded crops of the test photo, half with an orange, clean and with
an orange-coloured distractor of another shape in every crop (``bench/where.py``'s sets), it measures
the eye and the HSV colour threshold of ``bench/where.py`` (whose threshold is chosen on crops of the
validation photo by the same rule as the eye's). With ``--rl``, it also runs ``deploy.py
perception=vision`` with the fold's eye on ``--episodes`` seeded starts, the test photo as table and
floor at texture contrasts 0.5 and 1.0, beside the paper's shortcut on the same starts.

``--eye NAME=OVERRIDE[,OVERRIDE...]`` adds an eye to compare (``local``, the default eye, always comes
first): each fold trains phase vision once and a where run per eye from it, into ``where_<NAME>/``, and
each eye is measured on the same crops. The closed loop (``--rl``) runs the first eye only.

Prints a JSON line per measurement as it ends, then Markdown tables: one row per fold, then the mean and
the worst fold of every column (the largest error or rate, missed + false included; the lowest success),
which end with the same summaries as JSON lines (``"summary": true``, the worst first).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import DictConfig
from where import calibrate, crops_with_oranges, eye_detector, hsv_detector, measure, stress_sets

from dockbot.checkpoint import LAST
from dockbot.conf import CONFIG_DIR
from dockbot.data.orange import OrangeCompositor, OrangeConfig
from dockbot.data.photos import DataConfig, bundled_photo_paths, folder_photo_paths, load_photo_sets
from dockbot.errors import DockbotError
from dockbot.runtime.eye import load_eye

ROOT = Path(__file__).resolve().parents[1]

CONTRASTS = (0.5, 1.0)
DISTRACTOR_CONTRAST = 1.0  # the distractor scene's texture contrast (as the main job's)
COLUMNS = ("median_px", "p95_px", "missed_rate", "false_rate")


def compose_config(name: str, *overrides: str) -> DictConfig:
    """The config ``name`` (train, deploy) as ``python train.py`` or ``deploy.py`` composes it with ``overrides``."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose(config_name=name, overrides=list(overrides))


def folds(names: list[str], chosen: list[str]) -> list[tuple[str, str]]:
    """``(test, validation)`` photo names: each photo (or each ``chosen`` one) with the one listed before it."""
    unknown = sorted(set(chosen) - set(names))
    if unknown:
        raise DockbotError(f"--photos names {unknown}, which are not among the photos {names}")
    return [(name, names[i - 1]) for i, name in enumerate(names) if not chosen or name in chosen]


def parse_eyes(specs: list[str]) -> dict[str, list[str]]:
    """``{name: where overrides}`` from ``--eye NAME=OVERRIDE,...`` (the default eye ``local`` first)."""
    eyes: dict[str, list[str]] = {"local": []}
    for spec in specs:
        name, _, overrides = spec.partition("=")
        if not name.isidentifier() or name in eyes:
            raise DockbotError(f"--eye takes NAME=OVERRIDE[,OVERRIDE...] with a new name, got {spec!r}")
        eyes[name] = [o for o in overrides.split(",") if o]
    return eyes


def train_fold(folder: Path, data: list[str], overrides: list[str], eyes: dict[str, list[str]],
               reuse: bool) -> dict[str, Path]:  # fmt: skip
    """Train phase vision of one fold into ``folder`` and a where run per eye (or reuse them); the where runs."""
    from dockbot.phases.options import TrainOptions
    from dockbot.phases.vision import train_vision
    from dockbot.phases.where import train_where

    def done(run: Path) -> bool:
        return reuse and (run / "eval.json").is_file()

    if not done(folder / "vision"):
        train_vision(TrainOptions.from_config(compose_config("train", "phase=vision", *data, *overrides)),
                     folder / "vision")  # fmt: skip
    vision = f"vision_checkpoint={folder / 'vision' / 'checkpoints' / LAST}"
    runs = {}
    for name, eye_overrides in eyes.items():
        runs[name] = folder / ("where" if name == "local" else f"where_{name}")
        if not done(runs[name]):
            cfg = compose_config("train", "phase=where", *data, vision, *overrides, *eye_overrides)
            train_where(TrainOptions.from_config(cfg), runs[name])
    return runs


def measure_eyes(where_runs: dict[str, Path], count: int, seed: int) -> list[dict]:
    """Each eye and the HSV threshold on clean and distractor crops of the fold's test photo."""
    from dockbot.checkpoint import load_checkpoint

    payload = load_checkpoint(next(iter(where_runs.values())), "where")
    orange = OrangeConfig.from_mapping(payload["config"]["where"]["orange"])
    split = load_photo_sets(DataConfig.from_mapping(payload["state"]["vision"]["config"]["vision"]["data"]))
    hsv = hsv_detector(orange)
    validation = crops_with_oranges(split.validation, OrangeCompositor(orange), count, seed + 1)
    methods = {}
    for name, run in where_runs.items():
        eye = load_eye(run)
        methods[eye_method(name)] = (eye_detector(eye)[0], eye.threshold)
    methods["HSV threshold"] = (hsv, calibrate(hsv, *validation))
    images, oranges = crops_with_oranges(split.test, OrangeCompositor(orange), count, seed)
    sets = stress_sets(images, oranges, orange, seed)
    rows = []
    for set_name in ("clean", "distractor"):
        for method, (detect, threshold) in methods.items():
            rows.append({"set": set_name, "method": method, **measure(detect, threshold, sets[set_name], oranges)})
    return rows


def eye_method(name: str) -> str:
    """The table's name of an eye of ``--eye``."""
    return "dockbot eye" if name == "local" else f"eye {name}"


def closed_loop(where_run: Path, rl: str, test_photo: Path, episodes: int, folder: Path,
                distractors: int = 0) -> list[dict]:  # fmt: skip
    """Success of the eye in the loop with the test photo as table and floor, per contrast, beside the shortcut.

    With ``distractors``, one more scene: that many orange-coloured objects and red / yellow discs around
    the target (``camera.distractors``) at contrast :data:`DISTRACTOR_CONTRAST`.

    Everything else is ``deploy.py``'s defaults (``conf/deploy.yaml``): greedy, calibrated in the scene of the
    fold's validation photo, the lost orange tracked for ``track_steps`` decisions.
    """
    from dockbot.robots.options import DeployOptions
    from dockbot.robots.sim import deploy_sim

    def deploy(*overrides: str) -> DeployOptions:
        return DeployOptions.from_config(compose_config("deploy", f"checkpoint={rl}", f"eye={where_run}",
                                                        f"episodes={episodes}", "top_views=0", *overrides))  # fmt: skip

    oracle = deploy_sim(deploy("perception=oracle"), _mkdir(folder / "oracle"))
    rows = []
    scenes = [(contrast, 0) for contrast in CONTRASTS] + ([(DISTRACTOR_CONTRAST, distractors)] if distractors else [])
    for contrast, count in scenes:
        scene = [f"camera.table_photo={test_photo}", f"camera.floor_photo={test_photo}",
                 f"camera.texture_contrast={contrast}", f"camera.distractors={count}"]  # fmt: skip
        name = f"loop_contrast{contrast:g}" + (f"_distractors{count}" if count else "")
        summary = deploy_sim(deploy("perception=vision", *scene), _mkdir(folder / name))
        rows.append({"contrast": contrast, "distractors": count, "vision_success": summary["success_rate"],
                     "oracle_success": oracle["success_rate"], "outcomes": summary["outcomes"],
                     "points_behind": round(100 * (oracle["success_rate"] - summary["success_rate"]), 1)})  # fmt: skip
    return rows


def _mkdir(path: Path) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    return path


def print_tables(eye_rows: list[dict], loop_rows: list[dict]) -> None:
    """The per-fold rows, then the mean and the worst fold of every column (also as JSON lines, worst first)."""
    summaries = []
    print("\n| set | method | test photo | median px | 95th px | missed | false | missed + false |")
    print("|---|---|---|---|---|---|---|---|")
    methods = list(dict.fromkeys(r["method"] for r in eye_rows))
    for set_name in ("clean", "distractor"):
        for method in methods:
            rows = [r for r in eye_rows if r["set"] == set_name and r["method"] == method]
            for row in rows:
                print(_eye_line(set_name, method, row["photo"], row))
            if len(rows) > 1:
                for label, pick in (("mean", _mean), ("worst", _worst)):
                    summary = {c: pick([r[c] for r in rows], c) for c in (*COLUMNS, "both")}
                    print(_eye_line(set_name, method, f"**{label}**", summary))
                    summaries.append({"set": set_name, "method": method, "photo": label, **summary})
    if loop_rows:
        print("\n| test photo | contrast | distractors | eye in the loop | shortcut | points behind |")
        print("|---|---|---|---|---|---|")
        for row in loop_rows:
            gap = 100 * (row["oracle_success"] - row["vision_success"])
            print(f"| {row['photo']} | {row['contrast']} | {row['distractors']} | {100 * row['vision_success']:.1f}% | "
                  f"{100 * row['oracle_success']:.1f}% | {gap:.1f} |")  # fmt: skip
        worst = min(loop_rows, key=lambda r: r["vision_success"] - r["oracle_success"])
        mean = sum(r["vision_success"] for r in loop_rows) / len(loop_rows)
        print(f"| **mean** | | | {100 * mean:.1f}% | | |")
        gap = 100 * (worst["oracle_success"] - worst["vision_success"])
        print(f"| **worst** ({worst['photo']}) | {worst['contrast']} | {worst['distractors']} | "
              f"{100 * worst['vision_success']:.1f}% | {100 * worst['oracle_success']:.1f}% | {gap:.1f} |")  # fmt: skip
        summaries.append({"loop": "worst", **worst, "points_behind": round(gap, 1)})
        summaries.append({"loop": "mean", "vision_success": round(mean, 4)})
    summaries.sort(key=lambda row: row["photo"] != "worst" if "photo" in row else row["loop"] != "worst")
    for row in summaries:
        print(json.dumps({"summary": True, **row}))


def _mean(values: list, column: str) -> float | None:
    known = [v for v in values if v is not None]
    return sum(known) / len(known) if known else None


def _worst(values: list, column: str) -> float | None:
    known = [v for v in values if v is not None]
    return max(known) if known else None


def _eye_line(set_name: str, method: str, photo: str, row: dict) -> str:
    def px(value: float | None) -> str:
        return "-" if value is None else f"{value:.2f}"

    both = row["both"]
    return (f"| {set_name} | {method} | {photo} | {px(row['median_px'])} | {px(row['p95_px'])} | "
            f"{100 * row['missed_rate']:.1f}% | {100 * row['false_rate']:.1f}% | {100 * both:.1f}% |")  # fmt: skip


def main() -> None:
    """Train and measure every fold, then print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--images-dir", help="a folder of your photos (default: the bundled photos)")
    parser.add_argument("--photos", nargs="+", default=[], help="only the folds that test on these photos")
    parser.add_argument("--out", default=None, help="where the folds' runs go (default: outputs/bench_eye/<time>)")
    parser.add_argument("--reuse", action="store_true", help="keep the phases already trained in --out")
    parser.add_argument("--override", action="append", default=[], help="a train.py override for every fold")
    parser.add_argument("--seed", type=int, default=0, help="the training seed of every fold")
    parser.add_argument("--count", type=int, default=2000, help="test crops per set (half with an orange)")
    parser.add_argument("--rl", help="an rl run folder or checkpoint: also measure the closed loop per fold")
    parser.add_argument("--episodes", type=int, default=1000, help="closed-loop starts per scene")
    parser.add_argument("--distractors", type=int, default=8, help="objects in the loop's distractor scene (0: none)")
    parser.add_argument(
        "--eye",
        action="append",
        default=[],
        metavar="NAME=OVERRIDES",
        help="another eye to train and measure on the same folds, e.g. onelayer=where=onelayer",
    )
    args = parser.parse_args()
    try:
        eyes = parse_eyes(args.eye)
        paths = bundled_photo_paths() if args.images_dir is None else folder_photo_paths(args.images_dir)
        names = [p.name for p in paths]
        plan = folds(names, args.photos)
        if len(names) < 3:
            raise DockbotError(f"leave-one-photo-out needs at least 3 photos (train, validation, test); got {names}")
    except DockbotError as error:
        parser.error(str(error))
    out = Path(args.out or ROOT / "outputs" / "bench_eye" / time.strftime("%Y-%m-%d_%H-%M-%S"))
    eye_rows, loop_rows = [], []
    for test, validation in plan:
        data = [f"vision.data.holdout=[{test}]", f"vision.data.validation=[{validation}]", f"seed={args.seed}"]
        if args.images_dir:
            data.append(f"vision.data.images_dir={args.images_dir}")
        folder = out / f"fold_{Path(test).stem}"
        started = time.perf_counter()
        where_runs = train_fold(folder, data, args.override, eyes, args.reuse)
        where_run = where_runs["local"]
        trained = time.perf_counter() - started
        for row in measure_eyes(where_runs, args.count, 2024):
            eye_rows.append(
                {"photo": test, "validation": validation, **row, "both": row["missed_rate"] + row["false_rate"]}
            )
            print(json.dumps({**eye_rows[-1], "train_seconds": round(trained, 1)}), flush=True)
        if args.rl:
            path = dict(zip(names, paths, strict=True))[test]
            for row in closed_loop(where_run, args.rl, path, args.episodes, folder, args.distractors):
                loop_rows.append({"photo": test, **row})
                print(json.dumps(loop_rows[-1]), flush=True)
    print(f"\nleave-one-photo-out in {out}; seed {args.seed}; overrides {args.override}; {args.count} test crops per "
          "set, half with an orange")  # fmt: skip
    print_tables(eye_rows, loop_rows)


if __name__ == "__main__":
    main()
