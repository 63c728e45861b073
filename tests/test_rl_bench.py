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
