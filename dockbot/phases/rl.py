"""Phase rl (Section 2.3): train the critic and motor units in the simulated world, then evaluate.

``train_rl(options, run_dir)`` is the whole program behind ``python train.py phase=rl``: it builds the
world, the perceptual code and the learner from the config, steps the learner to its budget with a
progress bar, logs to TensorBoard, writes periodic and ``last`` checkpoints that carry the resolved
config, and ends with a greedy evaluation on a fixed seeded set of starts.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path
from typing import Any

import torch
from torch.utils.tensorboard import SummaryWriter

from dockbot.checkpoint import save_checkpoint
from dockbot.evaluation import Episodes, run_episodes
from dockbot.figures import save_grey_png, save_top_view, weight_figure
from dockbot.networks.actor_critic import ActorCritic
from dockbot.perception import PerceptEncoder
from dockbot.phases.common import (
    log_hparams,
    prepare_run_dir,
    resume_config,
    resuming,
    save_summary,
)
from dockbot.phases.loop import PhaseLoop
from dockbot.phases.options import RlPhase, TrainOptions
from dockbot.phases.rl_learner import ActorCriticLearner
from dockbot.runtime.policy import PHASE, build_configs, greedy_policy, sampled_policy
from dockbot.world.docking import OUTCOME_NAMES, Outcome, WorldConfig
from dockbot.world.starts import fixed_starts


class _Window:
    """Trials that ended since the last log line: outcome counts, lengths and mean |delta|."""

    def __init__(self) -> None:
        self.outcomes: Counter[int] = Counter()
        self.length_sum = 0
        self.delta_sum, self.steps = 0.0, 0

    def add(self, outcome: torch.Tensor, length: torch.Tensor, abs_delta: float) -> None:
        self.outcomes.update(outcome.tolist())
        self.length_sum += int(length.sum())
        self.delta_sum, self.steps = self.delta_sum + abs_delta, self.steps + 1

    @property
    def trials(self) -> int:
        return sum(self.outcomes.values())

    def success_rate(self) -> float:
        return self.outcomes[int(Outcome.DOCKED)] / self.trials if self.trials else math.nan

    def write(self, writer: SummaryWriter, env_steps: int) -> None:
        if self.trials:
            writer.add_scalar("rl/success_rate", self.success_rate(), env_steps)
            writer.add_scalar("rl/trial_length", self.length_sum / self.trials, env_steps)
            for index, name in enumerate(OUTCOME_NAMES, start=1):
                writer.add_scalar(f"rl/outcomes/{name}", self.outcomes[index], env_steps)
        writer.add_scalar("rl/abs_delta", self.delta_sum / max(self.steps, 1), env_steps)


class CollapseWatch:
    """Whether a run has collapsed: no trial docked in ``env_steps`` env steps in a row (None: never checked).

    A collapsed run's robots learnt to shun the table: with nothing docked there is no reward to learn
    from, and training on only ends at 0%. The window slides, so a run that docked a few trials early and
    then none is caught as well as one that never docked.
    """

    def __init__(self, env_steps: int | None) -> None:
        """Watch the run's counters with a window of ``env_steps``."""
        self.env_steps, self.collapsed = env_steps, False
        self.last_dock: int | None = None

    def observe(self, counters: dict[str, int], outcome: torch.Tensor) -> bool:
        """Count a step's docks into ``counters``; True when the run has just collapsed.

        ``outcome`` holds the step's ended trials, ``counters`` the run's ``env_steps`` after it, ``docked``
        and ``docked_at`` (the env steps at the last dock), which this keeps.
        """
        docked = int((outcome == Outcome.DOCKED).sum())
        counters["docked"] += docked
        if docked:
            counters["docked_at"] = counters["env_steps"]
        if self.env_steps is None or self.collapsed or counters["env_steps"] - counters["docked_at"] < self.env_steps:
            return False
        self.collapsed, self.last_dock = True, counters["docked_at"] if counters["docked"] else None
        return True

    def message(self) -> str:
        """What a collapse is, for the log and ``eval.json``."""
        when = f"in the first {self.env_steps} env steps" if self.last_dock is None else (
            f"in the {self.env_steps} env steps after the last dock (at {self.last_dock})")  # fmt: skip
        return (
            f"rl collapsed: no trial docked {when}: the robots learnt to shun the table, so training stopped "
            "there; try another seed or a higher rl.learner.near_start_share"
        )


def evaluate(
    world: WorldConfig, encoder: PerceptEncoder, network: ActorCritic, episodes: int, seed: int, greedy: bool = True
) -> Episodes:
    """Run the network on the fixed seeded set of ``episodes`` starts (greedy or sampled with ``seed``)."""
    starts = fixed_starts(world, episodes, seed)
    policy = greedy_policy(network) if greedy else sampled_policy(network)
    return run_episodes(world, encoder, policy, starts, torch.Generator().manual_seed(seed), record_path=True)


def train_rl(options: TrainOptions, run_dir: str | Path) -> dict[str, Any]:
    """Train phase rl into ``run_dir`` (resuming from ``options.resume`` if set); return the eval summary."""
    run_dir = Path(run_dir)
    options, resumed = resume_config(options, PHASE, "env_steps")
    start_counters = {"env_steps": 0, "trials": 0, "updates": 0, "docked": 0, "docked_at": 0}
    start_counters.update(resumed["counters"] if resumed else {})
    if resumed and "docked_at" not in resumed["counters"]:  # written before the window slid: it starts here
        start_counters["docked_at"] = start_counters["env_steps"]
    world, percept, learner_cfg, budget = build_configs(options.config)
    phase = options.settings(RlPhase)
    eval_episodes, top_views, eval_seed = phase.eval.episodes, phase.eval.top_views, phase.eval.seed
    config = prepare_run_dir(options, run_dir)
    learner = ActorCriticLearner(world, percept, learner_cfg, seed=options.seed)
    if resumed:
        with resuming(options.resume):
            learner.load_state_dict(resumed["learner"])
    checkpoints = run_dir / "checkpoints"
    counters = dict(start_counters)

    def checkpoint(name: str) -> None:
        state = {"learner": learner.state_dict(), "counters": dict(counters)}
        save_checkpoint(checkpoints / name, PHASE, config, state)

    window = _Window()
    # A checkpoint written before runs counted their docked trials cannot tell a collapse: not watched.
    watch = CollapseWatch(None if resumed and "docked" not in resumed["counters"] else phase.collapse_env_steps)

    def used_up() -> bool:  # either limit of the budget ends the run, and so does a collapse
        return budget.progress(counters["env_steps"], counters["trials"]) >= 1.0 or watch.collapsed

    progress = "env_steps" if budget.env_steps else "trials"
    with PhaseLoop(PHASE, run_dir, phase, counters, "env_steps", budget.env_steps or budget.trials, checkpoint,
                   progress=progress, finished=used_up, digits=10) as loop:  # fmt: skip
        for _ in loop:
            report = learner.step()
            counters["env_steps"] += learner_cfg.num_robots
            counters["trials"] += int(report.outcome.numel())
            counters["updates"] += 1
            window.add(report.outcome, report.length, report.abs_delta)
            if watch.observe(counters, report.outcome):
                print(f"warning: {watch.message()}", flush=True)
            if loop.due("log"):
                window.write(loop.writer, counters["env_steps"])
                loop.show(success=f"{window.success_rate():.2f}", trials=counters["trials"])
                window = _Window()
            if loop.due("figure"):
                _log_weights(loop.writer, learner, counters["env_steps"])
        _log_weights(loop.writer, learner, counters["env_steps"])
        save_grey_png(run_dir / "weights.png", weight_figure(learner.network.weight, learner.encoder.shape))
        episodes = evaluate(world, learner.encoder, learner.network, eval_episodes, eval_seed)
        summary = {**episodes.summary(), "train_seconds": round(loop.seconds, 2), **counters,
                   "env_steps_per_second": loop.rate(counters["env_steps"] - start_counters["env_steps"]),
                   "collapsed": watch.message() if watch.collapsed else None}  # fmt: skip
        for i in range(min(top_views, episodes.outcome.numel())):
            save_top_view(run_dir / f"top_view_{i}.png", world, episodes.path[: episodes.steps[i] + 1, i].numpy())
        _log_summary(loop.writer, config, summary)
        trained = f"rl: trained {counters['env_steps']} env steps ({counters['trials']} trials) in {loop.seconds:.1f} s"
        save_summary(run_dir, summary, trained)
    return summary


def _log_weights(writer: SummaryWriter, learner: ActorCriticLearner, env_steps: int) -> None:
    image = weight_figure(learner.network.weight, learner.encoder.shape)
    writer.add_image("rl/weights", torch.from_numpy(image).float()[None], env_steps)


def _log_summary(writer: SummaryWriter, config: dict, summary: dict[str, Any]) -> None:
    for key in ("success_rate", "mean_steps_docked"):
        if summary[key] is not None:
            writer.add_scalar(f"eval/{key}", summary[key], summary["env_steps"])
    for name, count in summary["outcomes"].items():
        writer.add_scalar(f"eval/outcomes/{name}", count, summary["env_steps"])
    metrics = {
        "eval/success_rate": summary["success_rate"],
        "eval/mean_steps_docked": summary["mean_steps_docked"] or 0.0,
    }
    log_hparams(writer, config, "rl", metrics)
