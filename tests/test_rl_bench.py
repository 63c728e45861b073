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
        learner.step(0.0)
    weights, where = learner.network.weight.clone(), learner.percept[0].clone()
    assert weights.abs().sum() > 0  # it has learnt, so a change by the timing would show
    assert 0 < bench.network_seconds(learner, 0.05) < 0.05
    assert torch.equal(learner.network.weight, weights) and torch.equal(learner.percept[0], where)
