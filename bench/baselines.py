"""Baselines side by side: dockbot's ``rl=paper``, default and lean presets against Stable-Baselines3 PPO and DQN.

    pip install -e '.[baselines]'
    python -m bench.baselines                                   # the docs table (from the project root)
    python -m bench.baselines --only ppo --observations pose --steps 20000   # a smoke run

PPO and DQN train on ``dockbot/Docking-v0`` (the batched env, through :mod:`dockbot.envs.sb3`) with the
percept observation (the same f as dockbot's default preset: its 21 heading cells) and the pose
observation (standardised by SB3's ``VecNormalize``). Every run is evaluated greedily, every
``--eval-every`` env steps with its clock paused, on the same 1000 seeded starts as ``python train.py
phase=rl`` (``phase.eval``), and its greedy paths are compared with the shortest paths of
:mod:`dockbot.world.shortest`. Prints JSON lines as it goes and one
Markdown table at the end: env steps and training seconds until the greedy success first reached 90%,
and the success and path length at the end of the budget.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import torch

from bench.rl import preset, table, train_and_evaluate
from dockbot.compute import MATMUL_PRECISIONS, set_matmul_precision
from dockbot.envs.observations import Observer
from dockbot.evaluation import path_vs_shortest, run_episodes
from dockbot.runtime.pilot import Percept
from dockbot.runtime.policy import build_configs
from dockbot.world.shortest import SEARCH_THREADS, shortest_lengths
from dockbot.world.starts import fixed_starts

ROOT = Path(__file__).resolve().parents[1]

TARGET = 0.9
# Observations SB3 gets standardised (VecNormalize, as the RL Zoo does for such inputs): the pose is in
# pixels and radians, and unscaled it left PPO at 0% after 500k steps. The percept is already in [0, 1].
NORMALISED = ("pose",)

# SB3's defaults except where noted: 16 robots; PPO's rollout of 128 steps a robot (2048 a batch, SB3's
# default batch size) and DQN's replay settings, scaled for 16 robots and 300-step episodes.
SB3_SETTINGS = {
    "ppo": {"n_steps": 128, "batch_size": 256},
    "dqn": {"buffer_size": 200_000, "learning_starts": 10_000, "batch_size": 64, "train_freq": 1,
            "gradient_steps": 2, "target_update_interval": 2_000, "exploration_fraction": 0.2,
            "exploration_final_eps": 0.02},
}  # fmt: skip


def finite(value: float) -> float | None:
    """``value``, or ``None`` for NaN (no docked episode), so the JSON lines stay valid JSON."""
    return None if math.isnan(value) else value


def first_at_target(rows: list[dict]) -> dict:
    """The first evaluation row whose greedy success reached :data:`TARGET` (or an empty dict)."""
    return next((row for row in rows if row["greedy_success"] >= TARGET), {})


def summary_row(label: str, observation: str, rows: list[dict]) -> dict:
    """One line of the table from a run's evaluation rows (in training order)."""
    reached, last = first_at_target(rows), rows[-1]
    return {"run": label, "observation": observation,
            "env_steps_to_90": reached.get("env_steps", "not reached"),
            "train_s_to_90": reached.get("train_seconds", "not reached"),
            "env_steps": last["env_steps"], "train_seconds": last["train_seconds"],
            "greedy_success": last["greedy_success"], "path_vs_shortest": last["path_vs_shortest"]}  # fmt: skip


def dockbot_rows(name: str, overrides: list[str], eval_every: int, shortest: torch.Tensor) -> dict:
    """Train a dockbot preset as ``python train.py phase=rl rl=<name>`` does, evaluating along the way."""
    cfg = preset(name, *overrides)
    budget = cfg.rl.budget
    if budget.trials is not None:  # the paper's budget is in trials: evaluate at fifths of it
        marks = [("trials", budget.trials * k // 5) for k in range(1, 6)]
    else:
        steps = range(eval_every, budget.env_steps + eval_every, eval_every)
        marks = [("env_steps", min(step, budget.env_steps)) for step in steps]
    rows = train_and_evaluate("baseline", f"rl={name}", cfg, marks, shortest)
    return summary_row(f"dockbot rl={name}", "percept", rows)


def sb3_rows(algo: str, observation: str, args: argparse.Namespace, shortest: torch.Tensor) -> dict:
    """Train SB3's ``algo`` on the batched env for ``args.steps`` env steps, evaluating greedily on the way."""
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from dockbot.envs.sb3 import SB3DockingVecEnv
    from dockbot.envs.vector import DockingVectorEnv

    cfg = preset("default", *args.overrides)
    world, percept, _, _ = build_configs(cfg)
    observer = Observer(observation, world, percept)
    starts = fixed_starts(world, cfg.phase.eval.episodes, cfg.phase.eval.seed)
    venv = VecMonitor(
        SB3DockingVecEnv(DockingVectorEnv(args.envs, observation=observation, world=world, percept=percept))
    )
    if observation in NORMALISED:  # running mean and std of each input; the evaluation uses the same
        venv = VecNormalize(venv, norm_obs=True, norm_reward=False)
    venv.seed(args.seed)
    model = {"ppo": PPO, "dqn": DQN}[algo]("MlpPolicy", venv, seed=args.seed, device="cpu", **SB3_SETTINGS[algo])

    def greedy(observations: torch.Tensor, _generator: torch.Generator | None) -> torch.Tensor:
        return torch.as_tensor(model.predict(observations.numpy(), deterministic=True)[0])

    def perceive(x, y, phi, _generator, _running):
        observations = observer(x, y, phi)
        if isinstance(venv, VecNormalize):
            observations = venv.normalize_obs(observations).astype("float32")
        return Percept(torch.from_numpy(observations), None)

    rows: list[dict] = []

    class GreedyEvaluation(BaseCallback):
        """Every ``eval_every`` env steps: pause the clock, evaluate on the fixed starts, go on."""

        def _on_training_start(self) -> None:
            self.next_eval, self.paused, self.started = args.eval_every, 0.0, time.perf_counter()

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_eval:
                evaluated = time.perf_counter()
                episodes = run_episodes(world, observer.encoder, greedy, starts, perceive=perceive)
                summary = episodes.summary()
                rows.append({"run": f"sb3 {algo}", "observation": observation, "env_steps": self.num_timesteps,
                             "train_seconds": round(evaluated - self.started - self.paused, 1),
                             "greedy_success": summary["success_rate"], "greedy_outcomes": summary["outcomes"],
                             "path_vs_shortest": finite(round(path_vs_shortest(episodes, shortest), 3))})  # fmt: skip
                print(json.dumps(rows[-1]), flush=True)
                self.next_eval += args.eval_every
                self.paused += time.perf_counter() - evaluated
            return True

    model.learn(total_timesteps=args.steps, callback=GreedyEvaluation())
    if not rows:
        raise SystemExit(f"--steps {args.steps} is below --eval-every {args.eval_every}: nothing was evaluated")
    return summary_row(f"sb3 {algo}", observation, rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", choices=["paper", "default", "lean", "ppo", "dqn"], action="append")
    parser.add_argument("--observations", nargs="+", choices=["percept", "pose"], default=["percept", "pose"])
    parser.add_argument("--steps", type=int, default=500_000, help="env steps per SB3 run")
    parser.add_argument("--eval-every", type=int, default=50_000, help="env steps between greedy evaluations")
    parser.add_argument("--dockbot-eval-every", type=int, default=500_000, help="the same for rl=default")
    parser.add_argument("--lean-eval-every", type=int, default=50_000, help="the same for rl=lean")
    parser.add_argument("--envs", type=int, default=16, help="robots of the batched env SB3 trains on")
    parser.add_argument("--episodes", type=int, default=None, help="evaluation starts (default: phase.eval's 1000)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a Hydra override for the composed configs, e.g. rl.budget.env_steps=100000",
    )
    parser.add_argument("--threads", type=int, default=1, help="torch threads (the README's table: 1)")
    parser.add_argument("--matmul-precision", default="auto", choices=MATMUL_PRECISIONS,
                        help="float32 products, as train.py's matmul_precision (default auto, as there)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    parts = args.only or ["paper", "default", "lean", "ppo", "dqn"]
    args.overrides = [
        f"seed={args.seed}",
        *([f"phase.eval.episodes={args.episodes}"] if args.episodes else []),
        *args.set,
    ]
    base = preset("default", *args.overrides)
    world = build_configs(base)[0]
    torch.set_num_threads(SEARCH_THREADS)
    shortest = shortest_lengths(world, fixed_starts(world, base.phase.eval.episodes, base.phase.eval.seed))
    torch.set_num_threads(args.threads)
    set_matmul_precision(args.matmul_precision)
    summaries = []
    dockbot = {"paper": 0, "default": args.dockbot_eval_every, "lean": args.lean_eval_every}  # they read f
    runs = [(part, obs) for part in parts for obs in (["percept"] if part in dockbot else args.observations)]
    for part, observation in runs:
        if part in dockbot:
            summaries.append(dockbot_rows(part, args.overrides, dockbot[part], shortest))
        else:
            summaries.append(sb3_rows(part, observation, args, shortest))
        print(json.dumps(summaries[-1]), flush=True)
    columns = ["run", "observation", "env_steps_to_90", "train_s_to_90", "env_steps", "train_seconds",
               "greedy_success", "path_vs_shortest"]  # fmt: skip
    print(table([{k: ("n/a" if v is None else v) for k, v in row.items()} for row in summaries], columns))


if __name__ == "__main__":
    main()
