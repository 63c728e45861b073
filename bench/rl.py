"""Benchmark phase rl: the paper's algorithm, dockbot's default preset, throughput, path optimality.

    python bench/rl.py                 # default, throughput and paper (about 15 minutes on 2 cores)
    python bench/rl.py --only ablation # or: paper, default, throughput; repeat --only for several
    python bench/rl.py --only collapse [--preset lean] [--seeds 20] [--budget N] [--workers 2] [--set KEY=VALUE]

Every figure is measured here, on the same 1000 seeded starts (``phase.eval.seed``) that
``python train.py`` evaluates on; the shortest paths come from :mod:`dockbot.world.shortest`.
Prints a Markdown table a part (and JSON lines with the raw numbers).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir

from dockbot.compute import MATMUL_PRECISIONS, set_matmul_precision
from dockbot.conf import CONFIG_DIR
from dockbot.errors import DockbotError
from dockbot.evaluation import path_vs_shortest
from dockbot.phases.options import RlPhase
from dockbot.phases.rl import CollapseWatch, evaluate
from dockbot.phases.rl_learner import ActorCriticLearner
from dockbot.runtime.policy import build_configs
from dockbot.world.docking import Outcome
from dockbot.world.shortest import SEARCH_THREADS, shortest_lengths
from dockbot.world.starts import fixed_starts

ROOT = Path(__file__).resolve().parents[1]
PAPER_HEADING = ("rl.percept.heading_cells=7", "rl.percept.heading_min_deg=-45", "rl.percept.heading_max_deg=45",
                 "rl.percept.heading_sigma_deg=15")  # fmt: skip
DENSE = ("rl.learner.window_tolerance=null",)  # the reference: the products over every entry of f
VALIDATION_SEED = 777  # the starts the presets were chosen on, apart from phase.eval.seed's
COLLAPSE_BUDGETS = (200_000, 500_000, 1_000_000, 2_000_000)
COLLAPSE_TARGETS = {**{("lean", budget): 0.90 for budget in COLLAPSE_BUDGETS}, ("default", 2_000_000): 0.99}


def preset(name: str, *overrides: str):
    """The composed train config for ``rl=<name>``, as ``python train.py`` would build it."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose(config_name="train", overrides=["phase=rl", f"rl={name}", *overrides])


def evaluation_row(label: str, cfg, learner: ActorCriticLearner, shortest: torch.Tensor, extra: dict) -> dict:
    """Greedy and sampled success on the fixed starts, and the greedy path against the shortest."""
    world = learner.world_cfg
    episodes, seed = cfg.phase.eval.episodes, cfg.phase.eval.seed
    greedy = evaluate(world, learner.encoder, learner.network, episodes, seed, greedy=True)
    sampled = evaluate(world, learner.encoder, learner.network, episodes, seed, greedy=False)
    docked = (greedy.outcome == Outcome.DOCKED) & (shortest > 0)
    return {
        "run": label,
        "greedy_success": greedy.summary()["success_rate"],
        "sampled_success": sampled.summary()["success_rate"],
        "greedy_outcomes": greedy.summary()["outcomes"],
        "mean_steps_docked": greedy.summary()["mean_steps_docked"],
        "mean_shortest_same_starts": round(float(shortest[docked].float().mean()), 2) if docked.any() else None,
        "path_vs_shortest": round(path_vs_shortest(greedy, shortest), 3),
        **extra,
    }


def train_and_evaluate(part: str, label: str, cfg, checkpoints: list[tuple[str, int]],
                       shortest: torch.Tensor) -> list[dict]:  # fmt: skip
    """Train one preset as ``train_rl`` does; at each (counter, value) mark pause the clock and evaluate.

    Each row names the bench's ``part`` (default, ablation, paper) and the run's ``label``.
    """
    world, percept, learner_cfg, budget = build_configs(cfg)
    learner = ActorCriticLearner(world, percept, learner_cfg, seed=int(cfg.seed))
    rows, env_steps, trials, seconds = [], 0, 0, 0.0
    for counter, target in checkpoints:
        started = time.perf_counter()
        while (env_steps if counter == "env_steps" else trials) < target:
            report = learner.step()
            env_steps += learner_cfg.num_robots
            trials += int(report.outcome.numel())
        seconds += time.perf_counter() - started
        extra = {"part": part, "trials": trials, "env_steps": env_steps, "train_seconds": round(seconds, 1),
                 "env_steps_per_s": round(env_steps / seconds)}  # fmt: skip
        rows.append(evaluation_row(label, cfg, learner, shortest, extra))
        print(json.dumps(rows[-1]), flush=True)
    return rows


def throughput(cfg, robots: int, seconds: float = 10.0) -> dict:
    """Learner env steps per second (no evaluation) with ``robots`` robots learning at once.

    The preset's ``rate_robots`` keeps the summed change of more robots as stable as the preset's. ``path``
    is the network's: ``windowed`` (the preset's ``window_tolerance``; ``fused`` where the whole step is one
    compiled kernel, :mod:`dockbot.phases.rl_fused`) or ``dense`` (every entry of f, tensor operations).
    ``network_us`` is the network's part of a step alone (:func:`network_seconds`): reading the percept, the
    next state's value and the learning. ``network_ceiling`` is the env steps/s those three alone would
    allow: the most that any change to the world or the percept could reach on this machine.
    """
    world, percept, learner_cfg, _ = build_configs(cfg)
    learner = ActorCriticLearner(world, percept, replace(learner_cfg, num_robots=robots), seed=0)
    for _ in range(20):  # warm-up (and the windowed kernels' first call, compiled or loaded from the disk cache)
        learner.step()
    steps, started = 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        learner.step()
        steps += robots
    elapsed = time.perf_counter() - started
    network = network_seconds(learner, seconds / 4)
    path = "dense" if learner_cfg.window_tolerance is None else f"windowed {learner_cfg.window_tolerance:g}"
    path += ", fused" if learner.fused else ""
    return {"preset": cfg.rl.name, "path": path, "heading_cells": percept.heading_cells, "robots": robots,
            "env_steps_per_s": round(steps / elapsed),
            "us_per_learner_step": round(1e6 * elapsed / (steps / robots), 1),
            "network_us": round(1e6 * network, 1), "network_ceiling": round(robots / network)}  # fmt: skip


@torch.inference_mode()
def network_seconds(learner: ActorCriticLearner, seconds: float) -> float:
    """Seconds a step of the network alone takes: read, next value and learning, on the learner's percept.

    For a learner without traces (every preset the bench times). The learning is the learner's own, with
    delta 0: it adds exact zeros, so no weight changes.
    """
    percept = learner.percept
    delta, factors = torch.zeros(learner.cfg.num_robots), torch.ones(learner.cfg.num_robots, 5)

    def step() -> None:
        learner.read(percept), learner.read_value(percept)
        learner.learn(delta, factors, percept)

    for _ in range(5):
        step()
    steps, started = 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        step()
        steps += 1
    return (time.perf_counter() - started) / steps


def collapse_runs(name: str, seed: int, overrides: tuple[str, ...], budgets: tuple[int, ...]) -> list[dict]:
    """One training run of ``rl=<name>`` with ``seed`` to the largest budget, evaluated greedy at each budget.

    The exploration schedule runs in env steps whatever the budget, so the run's state at a budget is that
    of a run with that budget (tests/test_rl_phase.py checks it). Evaluated on the validation starts
    (:data:`VALIDATION_SEED`); ``collapsed`` is train.py's verdict (``phase.collapse_env_steps``): no
    trial docked in that many env steps in a row, and that run would have stopped there.
    """
    torch.set_num_threads(1)
    cfg = preset(name, f"seed={seed}", *overrides)
    world, percept, learner_cfg, _ = build_configs(cfg)
    phase = RlPhase.from_mapping(cfg.phase)
    learner = ActorCriticLearner(world, percept, learner_cfg, seed=seed)
    watch, seconds, rows = CollapseWatch(phase.collapse_env_steps), 0.0, []
    counters = {"env_steps": 0, "docked": 0, "docked_at": 0}
    for budget in budgets:
        started = time.perf_counter()
        while learner.env_steps < budget and not watch.collapsed:
            report = learner.step()
            counters["env_steps"] = learner.env_steps
            watch.observe(counters, report.outcome)
        seconds += time.perf_counter() - started
        episodes = evaluate(world, learner.encoder, learner.network, phase.eval.episodes, VALIDATION_SEED)
        rows.append({"preset": name, "seed": seed, "budget": budget, "env_steps": learner.env_steps,
                     "greedy_success": episodes.summary()["success_rate"], "collapsed": watch.collapsed,
                     "docked_in_training": counters["docked"], "train_seconds": round(seconds, 1)})  # fmt: skip
    return rows


def collapse_bench(presets: list[str], seeds: int, overrides: tuple[str, ...], workers: int,
                   budgets: tuple[int, ...] = COLLAPSE_BUDGETS) -> list[dict]:  # fmt: skip
    """:func:`collapse_runs` for every preset and training seed 0..seeds-1, ``workers`` runs at a time."""
    jobs = [(name, seed, overrides, budgets) for name in presets for seed in range(seeds)]
    rows = []
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        for result in pool.map(collapse_runs, *zip(*jobs, strict=True)):
            for row in result:
                print(json.dumps(row), flush=True)
            rows += result
    return rows


def collapse_summary(rows: list[dict]) -> list[dict]:
    """Per preset and budget: runs, collapses, the worst and mean greedy success, and the runs at the target."""
    summary = []
    for name in dict.fromkeys(r["preset"] for r in rows):
        for budget in dict.fromkeys(r["budget"] for r in rows if r["preset"] == name):
            cell = [r for r in rows if r["preset"] == name and r["budget"] == budget]
            success = [r["greedy_success"] for r in cell]
            target = COLLAPSE_TARGETS.get((name, budget))
            summary.append({"preset": name, "budget": budget, "runs": len(cell),
                            "collapsed": sum(r["collapsed"] for r in cell), "worst": min(success),
                            "mean": round(sum(success) / len(success), 4),
                            "at_target": f"{sum(s >= target for s in success)} of {len(cell)} >= {target:.0%}"
                            if target else "no target"})  # fmt: skip
    return summary


def compile_kernels() -> float:
    """Step a few robots of every learner path once, so that no timed run compiles a kernel; the seconds taken.

    numba compiles a kernel on its first use in a process and keeps it in a disk cache; a fresh checkout
    compiles them all, which takes seconds.
    """
    started = time.perf_counter()
    for name, overrides in (("default", ()), ("default", DENSE), ("lean", ("rl.learner.replay_start=0",))):
        world, percept, learner_cfg, _ = build_configs(preset(name, *overrides))
        learner = ActorCriticLearner(world, percept, replace(learner_cfg, num_robots=2, replay_batch=2), seed=0)
        learner.step(), learner.step()
    return time.perf_counter() - started


def table(rows: list[dict], columns: list[str]) -> str:
    """A Markdown table of ``rows``."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(str(row.get(c, "")) for c in columns) + " |" for row in rows]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", choices=["paper", "default", "throughput", "ablation", "collapse"], action="append")
    parser.add_argument("--preset", action="append", help="an rl preset --only collapse trains (repeatable; "
                        "default: default and lean)")  # fmt: skip
    parser.add_argument("--seeds", type=int, default=20, help="training seeds 0..N-1 of --only collapse")
    parser.add_argument("--workers", type=int, default=2, help="--only collapse's runs at a time, one thread each")
    parser.add_argument("--budget", type=int, action="append", help="--only collapse's budgets in env steps "
                        "(repeatable; default 200000, 500000, 1000000, 2000000)")  # fmt: skip
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a Hydra override for --only collapse, e.g. rl.learner.inverse_temperature=4")  # fmt: skip
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--matmul-precision", default="auto", choices=MATMUL_PRECISIONS,
                        help="float32 products, as train.py's matmul_precision (default auto, as there)")  # fmt: skip
    args = parser.parse_args()
    print(f"matmul precision: {set_matmul_precision(args.matmul_precision)}")
    parts = args.only or ["default", "throughput", "paper"]
    base = preset("default", f"seed={args.seed}")
    world = build_configs(base)[0]
    if "collapse" in parts:
        budgets = tuple(sorted(args.budget or COLLAPSE_BUDGETS))
        rows = collapse_bench(args.preset or ["default", "lean"], args.seeds, tuple(args.set), args.workers, budgets)
        runs = {(r["preset"], r["seed"]): r["collapsed"] for r in rows}  # a run's rows share its verdict
        print(f"{sum(runs.values())} of {len(runs)} runs collapsed (no trial docked in phase.collapse_env_steps "
              "env steps in a row); greedy success on the validation starts, worst first:")  # fmt: skip
        summary = collapse_summary(rows)
        for row in summary:
            print(json.dumps(row), flush=True)
        print(table(summary, ["preset", "budget", "runs", "collapsed", "worst", "mean", "at_target"]))
        if parts == ["collapse"]:
            return
    torch.set_num_threads(args.threads)
    print(f"numba kernels compiled or loaded from the disk cache: {compile_kernels():.1f} s (not timed below)")
    if set(parts) & {"default", "ablation", "paper"}:  # the parts that evaluate against the shortest paths
        started = time.perf_counter()
        torch.set_num_threads(SEARCH_THREADS)
        shortest = shortest_lengths(world, fixed_starts(world, base.phase.eval.episodes, base.phase.eval.seed))
        torch.set_num_threads(args.threads)
        print(f"shortest paths of {shortest.numel()} starts: mean {shortest[shortest > 0].float().mean():.2f} "
              f"steps, {int((shortest < 0).sum())} not found, {time.perf_counter() - started:.0f} s")  # fmt: skip
    columns = ["run", "trials", "env_steps", "train_seconds", "env_steps_per_s", "greedy_success",
               "sampled_success", "mean_steps_docked", "mean_shortest_same_starts", "path_vs_shortest"]  # fmt: skip
    if "default" in parts:  # the preset, and beside it the same seed on the dense path (its reference)
        rows = []
        for label, overrides in (("rl=default", ()), ("rl=default, dense path", DENSE)):
            cfg = preset("default", f"seed={args.seed}", *overrides)
            budget = cfg.rl.budget.env_steps
            marks = [("env_steps", budget // 4), ("env_steps", budget // 2), ("env_steps", budget)]
            rows += train_and_evaluate("default", label, cfg, marks, shortest)
        print(table(rows, columns))
    if "throughput" in parts:
        # Each windowed row beside the dense path on the same robots; then the default preset on the paper's
        # heading code (7 cells), and rl=lean (whose replay takes a step one kernel at a time).
        runs = [("paper", 1, ()), ("paper", 1, DENSE), ("default", 256, ()), ("default", 256, DENSE),
                ("default", 1024, ()), ("default", 1024, DENSE), ("default", 4096, ()),
                ("default", 4096, PAPER_HEADING), ("lean", 16, ())]  # fmt: skip
        rows = [throughput(preset(name, *overrides), robots) for name, robots, overrides in runs]
        for row in rows:
            print(json.dumps(row), flush=True)
        print(f"{args.threads} torch threads, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
        print(table(rows, ["preset", "path", "heading_cells", "robots", "env_steps_per_s", "us_per_learner_step",
                           "network_us", "network_ceiling"]))  # fmt: skip
    if "ablation" in parts:
        # Each of the default preset's changes undone alone, for the default budget.
        variants = {
            "default": [],
            "paper heading code (7 cells, +-45 deg, sigma 15)": list(PAPER_HEADING),
            "paper actor rule (active unit only)": ["rl.learner.actor_rule=active"],
            "fixed beta = 2": ["rl.learner.final_inverse_temperature=null"],
            "no near starts": ["rl.learner.near_start_share=0"],
            "exact shortcut (no where offset)": ["rl.learner.where_offset_px=0"],
            "paper discount (gamma = 0.9)": ["rl.learner.gamma=0.9"],
        }  # fmt: skip
        rows = []
        for label, overrides in variants.items():
            cfg = preset("default", f"seed={args.seed}", *overrides)
            try:
                rows += train_and_evaluate("ablation", label, cfg, [("env_steps", cfg.rl.budget.env_steps)], shortest)
            except DockbotError as error:  # a variant that diverges is a result, not a crash
                rows.append({"part": "ablation", "run": label, "greedy_success": f"diverged ({error})"[:60]})
        print(table(rows, columns))
    if "paper" in parts:
        cfg = preset("paper", f"seed={args.seed}")
        marks = [("trials", 5000), ("trials", 10000), ("trials", 20000)]
        print(table(train_and_evaluate("paper", "rl=paper", cfg, marks, shortest), columns))


if __name__ == "__main__":
    main()
