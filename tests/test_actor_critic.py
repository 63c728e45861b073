import pytest
import torch

from dockbot.networks.actor_critic import ActorCritic, postsynaptic_factors, td_error, weight_change


def test_one_paper_td_update_equals_the_formula():
    net = ActorCritic(num_features=3)
    with torch.no_grad():
        net.weight.copy_(torch.tensor([[0.5, 0.0, 0.0], [0.1, 0.2, 0.3], [0.0, 0.0, 0.0], [0.3, 0.1, 0.0], [0, 0, 0]]))
    f, f_next = torch.tensor([[1.0, 0.5, 0.0]]), torch.tensor([[0.0, 1.0, 1.0]])
    value, drive = net(f)
    next_value, _ = net(f_next)
    assert float(value) == pytest.approx(0.5) and float(next_value) == pytest.approx(0.0)
    assert drive.tolist()[0] == pytest.approx([0.2, 0.0, 0.35, 0.0])
    probabilities = net.motor_probabilities(drive)
    assert probabilities.tolist()[0] == pytest.approx(torch.softmax(2 * drive, -1).tolist()[0])
    reward = torch.tensor([0.0])
    delta = td_error(reward, value, next_value, torch.tensor([False]), gamma=0.9)
    assert float(delta) == pytest.approx(0.0 + 0.9 * 0.0 - 0.5)
    action = torch.tensor([2])  # the "left" unit is the active one
    before = net.weight.clone()
    net.learn(weight_change(delta, postsynaptic_factors(action, probabilities, 4, "active"), f), 0.2, 0.3)
    expected = before.clone()
    expected[0] += 0.2 * -0.5 * f[0]  # step 9: dw^c = rate * delta * f
    expected[1 + 2] += 0.3 * -0.5 * f[0]  # step 10: only the active motor unit changes
    assert torch.allclose(net.weight, expected)


def test_terminal_step_does_not_bootstrap():
    delta = td_error(torch.tensor([1.0, 0.0]), torch.tensor([0.2, 0.2]), torch.tensor([5.0, 5.0]),
                     torch.tensor([True, False]), gamma=0.9)  # fmt: skip
    assert delta.tolist() == pytest.approx([0.8, 4.3])


def test_inference_does_not_change_weights():
    net = ActorCritic(num_features=6)
    with torch.no_grad():
        net.weight.normal_()
    before = net.weight.clone()
    f = torch.rand(4, 6)
    net(f), net.act(f, generator=torch.Generator().manual_seed(0)), net.act(f, greedy=True)
    assert torch.equal(before, net.weight) and not net.weight.requires_grad


def test_traces_with_zero_decay_equal_the_trace_free_rule():
    from dockbot.networks.actor_critic import accumulate_traces, trace_weight_change

    generator = torch.Generator().manual_seed(0)
    f, delta = torch.rand(3, 6, generator=generator), torch.randn(3, generator=generator)
    probabilities = torch.softmax(torch.randn(3, 4, generator=generator), -1)
    for rule in ("active", "advantage"):
        factors = postsynaptic_factors(torch.tensor([0, 2, 3]), probabilities, 4, rule)
        traces = accumulate_traces(torch.rand(3, 5, 6), factors, f, decay=0.0)
        assert torch.allclose(trace_weight_change(delta, traces), weight_change(delta, factors, f), atol=1e-6)


def random_case(seed: int, batch: int, cells: int, rows: int, cols: int):
    """Random factors of f, ``(batch, rows, cols)`` and ``(batch, cells)``, a network with random weights
    over them, its weights before and a copy of it, and a random TD error and set of unit factors."""
    generator = torch.Generator().manual_seed(seed)
    where, heading = torch.rand(batch, rows, cols, generator=generator), torch.rand(batch, cells, generator=generator)
    net, twin = ActorCritic(num_features=cells * rows * cols), ActorCritic(num_features=cells * rows * cols)
    with torch.no_grad():
        net.weight.normal_(generator=generator)
        twin.weight.copy_(net.weight)
    delta, factors = torch.randn(batch, generator=generator), torch.rand(batch, 5, generator=generator)
    return where, heading, net, twin, net.weight.clone(), delta, factors


def test_factored_paths_equal_the_dense_ones():
    from dockbot.networks.actor_critic import factored_weight_change
    from dockbot.perception import perceptual_state

    where, heading, net, fused, before, delta, factors = random_case(1, batch=4, cells=2, rows=3, cols=5)
    f = perceptual_state(where, heading)
    for dense, factored in zip(net(f), net.factored_forward(where, heading), strict=True):
        assert torch.allclose(dense, factored, atol=1e-5)
    assert torch.allclose(net.value(f), net(f)[0], atol=1e-5)
    assert torch.allclose(net.factored_value(where, heading), net(f)[0], atol=1e-5)
    assert torch.allclose(weight_change(delta, factors, f), factored_weight_change(delta, factors, where, heading),
                          atol=1e-5)  # fmt: skip
    net.learn(factored_weight_change(delta, factors, where, heading), 0.2, 0.05)
    fused.learn_factored(delta, factors, where, heading, 0.2, 0.05)  # the same rule and rates, in one product
    assert torch.allclose(fused.weight, net.weight, atol=1e-5) and (fused.weight - before).abs().max() > 0.01


def test_a_bfloat16_where_code_reads_and_learns_within_its_rounding_and_the_weights_stay_float32():
    where, heading, net, low, before, delta, factors = random_case(3, batch=64, cells=3, rows=6, cols=8)
    for exact, rounded in zip(net.factored_forward(where, heading), net.factored_forward(where.bfloat16(), heading),
                              strict=True):  # fmt: skip
        assert rounded.dtype == torch.float32
        assert (rounded - exact).norm() / exact.norm() < 0.01
    value = net.factored_value(where.bfloat16(), heading)
    assert value.dtype == torch.float32 and (value - net.factored_value(where, heading)).norm() / value.norm() < 0.01
    net.learn_factored(delta, factors, where, heading, 0.2, 0.05)
    low.learn_factored(delta, factors, where.bfloat16(), heading, 0.2, 0.05)
    assert low.weight.dtype == torch.float32
    assert ((low.weight - before) - (net.weight - before)).norm() / (net.weight - before).norm() < 0.01


def test_drawing_a_motor_unit_inverts_the_cumulative_probabilities():
    """:meth:`ActorCritic.choose` fires the unit whose cumulative interval holds one uniform number a robot."""
    probabilities = torch.softmax(torch.randn(500, 4, generator=torch.Generator().manual_seed(2)), -1)
    net, ours, reference = ActorCritic(num_features=1), torch.Generator(), torch.Generator()
    for seed in range(5):
        ours.manual_seed(seed), reference.manual_seed(seed)
        drive = torch.log(probabilities) / net.inverse_temperature
        action, _ = net.choose(drive, generator=ours)
        uniform = torch.rand(500, 1, generator=reference)
        expected = torch.searchsorted(net.motor_probabilities(drive).cumsum(1), uniform, right=True).squeeze(1)
        assert torch.equal(action, expected.clamp_max(3))
    never = net.choose(torch.tensor([[0.0, -1e9, 0.0, 0.0]]).expand(20000, 4), generator=ours)[0]
    assert not (never == 1).any()  # a unit of probability 0 never fires
    counts = torch.bincount(net.choose(torch.tensor([[0.0, 0.0, 0.0, 1.0]]).expand(20000, 4), generator=ours)[0])
    assert counts.tolist() == pytest.approx((20000 * torch.softmax(torch.tensor([0, 0, 0, 2.0]), 0)).tolist(), rel=0.05)
