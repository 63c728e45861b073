"""The batched learner's step is the paper's steps 1-10, in the plain order, for every robot."""

from __future__ import annotations

import pytest
import torch

from dockbot.compute import set_matmul_precision
from dockbot.networks.actor_critic import (
    accumulate_traces,
    postsynaptic_factors,
    td_error,
    trace_weight_change,
    weight_change,
)
from dockbot.perception import PerceptConfig, perceptual_state
from dockbot.phases.rl_learner import ActorCriticLearner
from dockbot.runtime.policy import LearnerConfig
from dockbot.world.docking import Outcome, WorldConfig, target_in_view

WORLD = WorldConfig(max_steps=12)  # short trials: timeouts, which bootstrap, happen in the first steps
PERCEPT = PerceptConfig(heading_cells=5, heading_min_deg=-40, heading_max_deg=40, heading_sigma_deg=10)


def perceive(learner: ActorCriticLearner) -> torch.Tensor:
    """The dense f of every robot of ``learner`` where it stands, with its trial's offset."""
    world = learner.world
    return perceptual_state(*learner.encoder.codes_from_view(*target_in_view(world.x, world.y, world.phi),
                                                             world.phi, learner.where_offset))  # fmt: skip


def reference_step(learner: ActorCriticLearner) -> list[int]:
    """Steps 1-10 as the paper orders them, on the dense f: perceive f' where the move ended, learn, then
    restart the finished trials. It draws the same random numbers, in the same order, as the learner."""
    world, net, cfg = learner.world, learner.network, learner.cfg
    f = perceive(learner)
    value, drive = net(f)
    action, probabilities = net.choose(drive, generator=learner.generator, inverse_temperature=cfg.inverse_temperature)
    reward, outcome = world.step(action)
    next_value = net.value(perceive(learner))
    terminal = (outcome != Outcome.RUNNING) & (outcome != Outcome.TIMEOUT)
    delta = td_error(reward, value, next_value, terminal, cfg.gamma)
    factors = postsynaptic_factors(action, probabilities, net.num_motors, cfg.actor_rule)
    ended = (outcome != Outcome.RUNNING).nonzero().squeeze(1)
    if learner.traces is None:
        net.learn(weight_change(delta, factors, f), cfg.critic_rate, cfg.motor_rate)
    else:
        accumulate_traces(learner.traces, factors, f, cfg.gamma * cfg.trace_decay)
        net.learn(trace_weight_change(delta, learner.traces), cfg.critic_rate, cfg.motor_rate)
        learner.traces[ended] = 0.0
    world.restart(ended)
    learner.where_offset[ended] = learner._draw_offsets(ended.numel())
    return outcome[ended].tolist()


@pytest.mark.parametrize("trace_decay", [0.0, 0.5])
def test_the_learner_step_is_the_plain_algorithm(trace_decay):
    set_matmul_precision("ieee")  # exact float32 products on both sides
    learner_cfg = LearnerConfig(num_robots=32, critic_rate=0.05, motor_rate=0.05, actor_rule="advantage",
                                where_offset_px=0.3, trace_decay=trace_decay, window_tolerance=None)  # fmt: skip
    ours, plain = (ActorCriticLearner(WORLD, PERCEPT, learner_cfg, seed=4) for _ in range(2))
    with torch.no_grad():  # non-zero values from the start, so that every bootstrap counts
        ours.network.weight.normal_(std=0.3, generator=torch.Generator().manual_seed(5))
        plain.network.weight.copy_(ours.network.weight)
    outcomes_ours, outcomes_plain = [], []
    for _ in range(40):
        outcomes_ours += ours.step().outcome.tolist()
        outcomes_plain += reference_step(plain)
    assert outcomes_ours == outcomes_plain and outcomes_ours.count(int(Outcome.TIMEOUT)) > 10
    assert torch.allclose(ours.network.weight, plain.network.weight, atol=1e-5)
    assert torch.equal(ours.world.x, plain.world.x) and torch.equal(ours.where_offset, plain.where_offset)


def test_near_starts_fall_linearly_to_none_and_only_then_leave_the_random_stream_alone():
    def learner(**options) -> ActorCriticLearner:
        config = LearnerConfig(num_robots=400, near_start_env_steps=4000, window_tolerance=None, **options)
        return ActorCriticLearner(WORLD, PERCEPT, config, seed=3)

    guided, plain = learner(near_start_share=0.5), learner()
    near = (guided.world.y.abs() < WORLD.dock_max_abs_lat) & (guided.world.x < WORLD.dock_max_fwd + 3 * WORLD.speed)
    assert 150 < int(near.sum()) < 250  # about half of the first trials start near the docking window
    assert int(((plain.world.y.abs() < 1) & (plain.world.x < 4.2)).sum()) < 20  # the uniform starts: few there
    shares = []
    for env_steps in (0, 1000, 4000, 8000):
        guided.env_steps = env_steps
        shares.append(guided.near_start_share())
    assert shares == pytest.approx([0.5, 0.375, 0.0, 0.0])
    state = guided.generator.get_state()
    guided._start_some_near(torch.arange(400))  # past the fade: nothing drawn, nothing moved
    assert torch.equal(guided.generator.get_state(), state)
