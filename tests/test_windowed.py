"""The windowed read and learning of the actor-critic: the dense products over f's window, nothing else."""

import math

import pytest
import torch
from conftest import compose_train

from dockbot.networks.windowed import FIXED_WINDOWS, WindowedWeights, WindowShape, window_width
from dockbot.perception import PerceptConfig, PerceptEncoder, WindowedPercept, perceptual_state
from dockbot.phases.rl_learner import ActorCriticLearner, window_shape
from dockbot.runtime.policy import LearnerConfig, build_configs
from dockbot.world.docking import WorldConfig, target_in_view
from dockbot.world.starts import fixed_starts

WORLD = WorldConfig()
PERCEPT = PerceptConfig(
    heading_cells=21, heading_min_deg=-57.29578, heading_max_deg=57.29578, heading_sigma_deg=5.729578
)  # fmt: skip  (the default preset's: sigma one cell)


Percept = tuple[tuple[torch.Tensor, torch.Tensor], torch.Tensor, torch.Tensor]


def percepts(
    encoder: PerceptEncoder, count: int, seed: int, tolerance: float = 0.01, anywhere: bool = False
) -> Percept:
    """At seeded random starts, each with a random offset of the target: the windowed percept, dense f and
    the full profiles of :meth:`PerceptEncoder.profiles_from_view`. ``anywhere``: at poses drawn from a box
    of 120 px around the target at any heading instead, most with the target far outside the field."""
    if anywhere:
        x, y, phi = torch.rand(3, count, generator=torch.Generator().manual_seed(seed)).mul(2).sub(1).unbind(0)
        x, y, phi = 60 * x, 60 * y, math.pi * phi
    else:
        starts = fixed_starts(WORLD, count, seed)
        x, y, phi = starts[:, 0], starts[:, 1], starts[:, 2]
    offset = 2.0 * torch.randn(count, 2, generator=torch.Generator().manual_seed(seed))
    view = (*target_in_view(x, y, phi), phi, offset)
    windowed = WindowedPercept(encoder, window_shape(encoder, tolerance))(x, y, phi, offset)
    return windowed, perceptual_state(*encoder.codes_from_view(*view)), encoder.profiles_from_view(*view)


def window_mask(shape: WindowShape, anchors: torch.Tensor) -> torch.Tensor:
    """1 on each robot's window of the heading-major f ``(B, K * H * W)``, 0 elsewhere."""
    mask = torch.zeros(len(anchors), shape.cells, shape.rows, shape.cols)
    for b, (row, col, cell) in enumerate(anchors.tolist()):
        mask[b, cell : cell + shape.cell_window, row : row + shape.row_window, col : col + shape.col_window] = 1
    return mask.flatten(1)


@pytest.mark.parametrize("tolerance", [0.1, 0.012, 0.01, 1e-3])  # odd and even widths: 5, 6, 7, 8
def test_every_entry_of_f_left_out_is_below_the_tolerance(tolerance):
    encoder = PerceptEncoder(WORLD, PERCEPT)
    shape = window_shape(encoder, tolerance)
    (_, anchors), f, _ = percepts(encoder, 500, seed=1, tolerance=tolerance)
    outside = f * (1 - window_mask(shape, anchors))
    assert float(outside.max()) < tolerance
    assert shape.size < f.shape[1] / 5  # and the window is a small part of f
    # The width is the least that bounds it: a window one cell narrower leaves out a cell (w - 1) / 2 cells
    # from some peak, above the tolerance.
    w = window_width(1.0, tolerance)
    assert math.exp(-((w / 2) ** 2) / 2) <= tolerance < math.exp(-(((w - 1) / 2) ** 2) / 2)


# Anywhere: the profiles far from their peaks too, where the percept takes one exp a cell, not its recurrence.
@pytest.mark.parametrize(("tolerance", "anywhere"), [(0.012, False), (0.01, False), (0.01, True)])
def test_the_windowed_percept_is_the_profiles_on_windows_placed_by_their_peaks(tolerance, anywhere):
    encoder = PerceptEncoder(WORLD, PERCEPT)
    shape = window_shape(encoder, tolerance)
    (profiles, anchors), _, full = percepts(encoder, 400, seed=8, tolerance=tolerance, anywhere=anywhere)
    starts, inside = 0, torch.zeros_like(full, dtype=torch.bool)
    for axis, (length, window) in enumerate([(shape.rows, shape.row_window), (shape.cols, shape.col_window),
                                             (shape.cells, shape.cell_window)]):  # fmt: skip
        for b, first in enumerate(anchors[:, axis].tolist()):
            inside[b, starts + first : starts + first + window] = True
        # The window holds the peak (of a profile not wholly below the cut-off), and no other placement of
        # it would keep more of the profile.
        axis_profile, axis_inside = full[:, starts : starts + length], inside[:, starts : starts + length]
        seen = axis_profile.amax(1) > 0
        assert seen.sum() >= len(full) // 10  # the test has peaks to check
        assert axis_inside.gather(1, axis_profile.argmax(1, keepdim=True)).squeeze(1)[seen].all()
        kept = (axis_profile * axis_inside).sum(1)
        best = axis_profile.unfold(1, window, 1).sum(2).max(1).values
        torch.testing.assert_close(kept, best)
        starts += length
    torch.testing.assert_close(profiles[inside], full[inside])
    assert not profiles[~inside].any()


def test_a_percept_whose_centres_are_not_evenly_spaced_is_refused():
    encoder = PerceptEncoder(WORLD, PERCEPT)
    source, scale, shift = encoder.view_to_distances
    shift = shift.clone()
    shift[3] += 0.25  # a row centre moved by a quarter of sigma
    encoder.view_to_distances = (source, scale, shift)
    with pytest.raises(ValueError, match="axis 0's centres are not evenly spaced"):
        WindowedPercept(encoder, window_shape(encoder, 0.01))


def test_a_tolerance_at_the_codes_tail_cut_off_leaves_out_only_exact_zeros():
    """rl=paper's window: every entry of f outside it is one the dense products multiply by exactly 0."""
    from dockbot.perception import TAIL_CUTOFF

    encoder = PerceptEncoder(WORLD, PERCEPT)
    (_, anchors), f, _ = percepts(encoder, 500, seed=4, tolerance=TAIL_CUTOFF)
    assert not (f * (1 - window_mask(window_shape(encoder, TAIL_CUTOFF), anchors))).any()


def test_one_percent_keeps_seven_cells_an_axis_and_just_over_it_six():
    encoder = PerceptEncoder(WORLD, PERCEPT)
    assert window_shape(encoder, 0.01).size == 7 * 7 * 7
    assert window_shape(encoder, 0.012).size == 6 * 6 * 6


def test_the_widths_compiled_as_constants_are_the_default_presets_windows():
    world, percept, learner, _ = build_configs(compose_train("phase=rl", "rl=default", tiny=()))
    shape = window_shape(PerceptEncoder(world, percept), learner.window_tolerance)
    assert (shape.row_window, shape.col_window, shape.cell_window) == FIXED_WINDOWS


# 0.1, 0.012 and 1e-3 run the kernel with the widths as variables; 0.01 its copy with the widths fixed.
@pytest.mark.parametrize("tolerance", [0.1, 0.012, 0.01, 1e-3])
def test_read_value_and_learning_are_the_dense_products_on_the_window(tolerance):
    encoder = PerceptEncoder(WORLD, PERCEPT)
    shape = window_shape(encoder, tolerance)
    generator = torch.Generator().manual_seed(0)
    weight = torch.randn(5, encoder.size, generator=generator)
    windowed = WindowedWeights(weight, shape)
    (profiles, anchors), f, _ = percepts(encoder, 64, seed=2, tolerance=tolerance)
    kept = f * window_mask(shape, anchors)
    value, drive = windowed.read(profiles, anchors)
    dense = kept @ weight.T
    torch.testing.assert_close(value, dense[:, 0], atol=1e-4, rtol=1e-4)
    torch.testing.assert_close(drive, dense[:, 1:], atol=1e-4, rtol=1e-4)
    torch.testing.assert_close(windowed.value(profiles, anchors), dense[:, 0], atol=1e-4, rtol=1e-4)
    gates = 0.01 * torch.randn(64, 5, generator=generator)
    windowed.learn(profiles, anchors, gates)
    torch.testing.assert_close(windowed.store(torch.empty_like(weight)), weight + gates.T @ kept, atol=1e-5, rtol=1e-5)


@pytest.mark.parametrize("actor_rule", ["active", "advantage"])
def test_the_choice_and_the_td_learning_are_those_of_the_network(actor_rule):
    from dockbot.networks.actor_critic import ActorCritic, postsynaptic_factors, td_error

    encoder = PerceptEncoder(WORLD, PERCEPT)
    generator = torch.Generator().manual_seed(4)
    network = ActorCritic(encoder.size)
    network.weight.data = torch.randn(5, encoder.size, generator=generator)
    windowed = WindowedWeights(network.weight, window_shape(encoder, 0.01))
    percept, _, _ = percepts(encoder, 300, seed=6)
    value, drive = windowed.read(*percept)
    draws = [torch.Generator().manual_seed(9) for _ in range(2)]
    action, probabilities = windowed.choose(drive, 3.0, draws[0])
    expected_action, expected_probabilities = network.choose(drive, generator=draws[1], inverse_temperature=3.0)
    assert torch.equal(action, expected_action) and torch.equal(draws[0].get_state(), draws[1].get_state())
    torch.testing.assert_close(probabilities, expected_probabilities)
    reward = torch.randn(300, generator=generator)
    next_value, terminal = torch.randn(300, generator=generator), torch.rand(300, generator=generator) < 0.3
    delta = windowed.learn_td(percept, value, reward, next_value, terminal, action, probabilities, 0.9, (0.1, 0.05),
                              actor_rule)  # fmt: skip
    expected_delta = td_error(reward, value, next_value, terminal, 0.9)
    torch.testing.assert_close(delta, expected_delta)
    gates = expected_delta[:, None] * postsynaptic_factors(action, probabilities, 4, actor_rule)
    expected = WindowedWeights(network.weight, window_shape(encoder, 0.01))
    expected.learn(*percept, gates * torch.tensor([0.1, 0.05, 0.05, 0.05, 0.05]))
    torch.testing.assert_close(windowed.cells, expected.cells)


def test_reading_changes_no_weight_and_a_wrong_shape_is_refused():
    encoder = PerceptEncoder(WORLD, PERCEPT)
    windowed = WindowedWeights(torch.randn(5, encoder.size), window_shape(encoder, 0.01))
    before = windowed.cells.clone()
    (profiles, anchors), _, _ = percepts(encoder, 16, seed=3)
    windowed.read(profiles, anchors)
    assert torch.equal(windowed.cells, before)
    with pytest.raises(ValueError, match="5 units over"):
        WindowedWeights(torch.zeros(5, 10), window_shape(encoder, 0.01))
    with pytest.raises(TypeError):  # the kernels' types are fixed: another one is refused, never compiled slow
        windowed.read(profiles.double(), anchors)


def test_a_windowed_learner_shows_its_current_weights_and_resumes_exactly():
    config = LearnerConfig(num_robots=16, critic_rate=0.05, motor_rate=0.05, actor_rule="advantage",
                           where_offset_px=0.2, window_tolerance=0.01)  # fmt: skip
    learner = ActorCriticLearner(WORLD, PERCEPT, config, seed=0)
    for _ in range(40):
        learner.step()
    state = learner.state_dict()
    assert learner.network.weight.abs().sum() > 0 and learner.env_steps == 640
    again = ActorCriticLearner(WORLD, PERCEPT, config, seed=5)
    again.load_state_dict(state)
    for _ in range(20):
        learner.step(), again.step()
    assert torch.equal(learner.network.weight, again.network.weight) and again.env_steps == 960


def test_windowed_and_dense_learners_choose_alike_from_the_same_start():
    """The dropped tail is below 1% of f's peak: after 30 steps the weights are still close."""
    configs = [
        LearnerConfig(num_robots=64, critic_rate=0.05, motor_rate=0.05, window_tolerance=tol) for tol in (None, 0.01)
    ]
    dense, windowed = (ActorCriticLearner(WORLD, PERCEPT, config, seed=0) for config in configs)
    windowed.fused = False  # the stepwise path draws the dense path's random numbers
    for _ in range(30):
        dense.step(), windowed.step()
    torch.testing.assert_close(windowed.network.weight, dense.network.weight, atol=0.02, rtol=0.05)


@pytest.mark.parametrize(("actor_rule", "tolerance"), [("advantage", 0.01), ("active", 1e-12)])
def test_a_fused_step_is_the_stepwise_rules_on_its_draws(actor_rule, tolerance):
    """One compiled step against the same step in tensor operations and the tested kernels, on its draws."""
    from dockbot.world.docking import Outcome, classify, move

    world_cfg = WorldConfig(max_steps=12)  # timeouts, which bootstrap, within the first steps
    config = LearnerConfig(num_robots=64, critic_rate=0.05, motor_rate=0.05, actor_rule=actor_rule,
                           where_offset_px=0.3, window_tolerance=tolerance, near_start_share=0.5,
                           near_start_env_steps=10**6)  # fmt: skip
    learner = ActorCriticLearner(world_cfg, PERCEPT, config, seed=0)
    for _ in range(15):
        learner.step()
    world, b = learner.world, 64
    # drawn now, so that the step below draws only its choices
    pool, restart = world.reserve_starts(b).clone(), learner._reserve_restart_draws(b).clone()
    draws = torch.Generator()
    draws.set_state(learner.generator.get_state())
    choice = torch.rand(b, generator=draws)
    expected = WindowedWeights(learner.network.weight, learner.windowed.shape)
    value, drive = expected.read(*learner.percept)
    probabilities = torch.softmax(learner.inverse_temperature() * drive, dim=1)
    action = (probabilities.cumsum(1)[:, :3] <= choice[:, None]).sum(1)
    x, y, phi = move(world_cfg, world.x, world.y, world.phi, action)
    steps = world.steps + 1
    outcome = classify(world_cfg, x, y, phi)
    outcome = torch.where((outcome == Outcome.RUNNING) & (steps >= 12), int(Outcome.TIMEOUT), outcome)
    offset = learner.where_offset.clone()
    timeout_value = expected.value(*learner.window_percept(x, y, phi, offset))
    ended = (outcome != Outcome.RUNNING).nonzero().squeeze(1)
    x[ended], y[ended], phi[ended] = pool[: ended.numel()].unbind(1)
    draw = restart[: ended.numel()]  # a restart's row, in the robots' order
    is_near = draw[:, 0] < learner.near_start_share()
    near = ended[is_near]
    x[near], y[near], phi[near] = 1.5 + 2.7 * draw[is_near, 1], 2 * draw[is_near, 2] - 1, 0.0
    offset[ended] = 0.3 * draw[:, 3:]
    percept_next = learner.window_percept(x, y, phi, offset)
    next_value = torch.where(outcome == Outcome.TIMEOUT, timeout_value, expected.value(*percept_next))
    reward = torch.tensor([0.0, 1.0, -0.3, -0.3, 0.0])[outcome]
    terminal = (outcome != Outcome.RUNNING) & (outcome != Outcome.TIMEOUT)
    expected.learn_td(learner.percept, value, reward, next_value, terminal, action, probabilities, 0.9,
                      (0.05, 0.05), actor_rule)  # fmt: skip
    report = learner.step()
    torch.testing.assert_close(torch.stack([world.x, world.y, world.phi]), torch.stack([x, y, phi]))
    assert torch.equal(report.outcome, outcome[ended]) and torch.equal(learner.where_offset, offset)
    assert torch.equal(learner.restart_draws, restart[ended.numel() :])  # each restart took one row
    assert ended.numel() > 0 and near.numel() > 0 and (outcome == Outcome.TIMEOUT).any()
    torch.testing.assert_close(learner.percept[0], percept_next[0])
    torch.testing.assert_close(learner.windowed.cells, expected.cells)


def test_a_fused_learner_whose_config_holds_ints_steps_beside_one_with_floats():
    """The fused kernel's types are fixed at its first call in a process: a config's whole numbers are floats."""
    floats = LearnerConfig(num_robots=4, gamma=0.9, where_offset_px=0.2, near_start_share=0.1)
    ints = LearnerConfig(num_robots=4, gamma=1, where_offset_px=0, near_start_share=0, critic_rate=1, motor_rate=1)
    for config in (floats, ints):
        learner = ActorCriticLearner(WORLD, PERCEPT, config, seed=0)
        assert learner.fused
        learner.step()
