"""bench/rl.py: the network's share of a learner step is timed without touching the learner."""

import torch
from conftest import load_script

from dockbot.phases.rl_learner import ActorCriticLearner
from dockbot.runtime.policy import build_configs


def test_the_network_is_timed_on_the_learners_percept_without_changing_a_weight():
    bench = load_script("bench/rl.py", "bench_rl")
    world, percept, learner_cfg, _ = build_configs(bench.preset("default", "rl.learner.num_robots=8"))
    learner = ActorCriticLearner(world, percept, learner_cfg, seed=0)
    for _ in range(30):
        learner.step()
    weights, where = learner.network.weight.clone(), learner.percept[0].clone()
    assert weights.abs().sum() > 0  # it has learnt, so a change by the timing would show
    # Positive and finite; how fast is the bench's to print, not a test's (a loaded host is slower).
    assert 0 < bench.network_seconds(learner, 0.05) < float("inf")
    assert torch.equal(learner.network.weight, weights) and torch.equal(learner.percept[0], where)


def test_each_throughput_row_names_the_heading_code_it_timed():
    bench = load_script("bench/rl.py", "bench_rl")
    row = bench.throughput(bench.preset("default", *bench.PAPER_HEADING), robots=8, seconds=0.05)
    assert row["heading_cells"] == 7 and row["robots"] == 8
    assert row["env_steps_per_s"] > 0 and row["network_ceiling"] > 0


def test_a_collapse_run_is_evaluated_at_each_budget_and_summed_up_worst_first():
    bench = load_script("bench/rl.py", "bench_rl")
    tiny = ("rl.learner.num_robots=8", "phase.eval.episodes=20")
    rows = bench.collapse_runs("default", 0, tiny, (800, 1600))
    assert [r["budget"] for r in rows] == [800, 1600] and [r["env_steps"] for r in rows] == [800, 1600]
    assert all(not r["collapsed"] and 0 <= r["greedy_success"] <= 1 for r in rows)  # 100 000 is not reached
    collapsed = bench.collapse_runs("default", 0, (*tiny, "phase.collapse_env_steps=8"), (800,))
    assert collapsed[0]["collapsed"] and collapsed[0]["env_steps"] == 8  # stopped where train.py would
    summary = bench.collapse_summary(rows + collapsed)
    assert [(r["budget"], r["runs"], r["collapsed"]) for r in summary] == [(800, 2, 1), (1600, 1, 0)]
    assert summary[0]["worst"] == min(r["greedy_success"] for r in rows[:1] + collapsed)
