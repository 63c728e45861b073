"""The what-where associator: masks, the attractor rule against its formula, relaxation, read-out."""

import pytest
import torch
from conftest import orange_pixel_vision

from dockbot.networks.associator import Associator, association_weight_change, block_mask
from dockbot.perception import decode_where, gaussian_at
from dockbot.phases.where import choose_threshold


def trained_at_random(blocks=("what_to_where", "where_to_where"), seed=0) -> Associator:
    net = Associator(3, (2, 2), blocks=blocks, init_scale=0.0)
    net.weight.copy_(torch.randn(7, 7, generator=torch.Generator().manual_seed(seed)) * 0.3 * net.mask)
    return net


def test_block_mask_layout_and_zero_diagonal():
    mask = block_mask(2, 3, ["what_to_where", "where_to_where"])
    assert mask[2:, :2].eq(1).all() and mask[:2].eq(0).all()  # nothing into the what area
    assert mask[2:, 2:].sum() == 6 and mask.diagonal().eq(0).all()
    full = block_mask(2, 3, ["what_to_where", "where_to_where", "where_to_what", "what_to_what"])
    assert torch.equal(full, 1 - torch.eye(5))
    with pytest.raises(ValueError, match="unknown associator blocks"):
        block_mask(2, 3, ["where_to_nowhere"])


@pytest.mark.parametrize("blocks", [("what_to_where", "where_to_where"), ("what_to_where", "where_to_where",
                                    "where_to_what", "what_to_what")])  # fmt: skip
def test_self_connections_stay_zero_and_only_blocks_learn(blocks):
    net = Associator(4, (3, 3), blocks=blocks)
    generator = torch.Generator().manual_seed(0)
    for _ in range(20):
        what = torch.rand(8, 4, generator=generator)
        where = torch.rand(8, 3, 3, generator=generator)
        net.learn(what, where, steps=2, rate=0.5)
    assert net.weight.diagonal().eq(0).all()
    assert net.weight[net.mask == 0].eq(0).all() and net.weight[net.mask == 1].ne(0).any()


def test_learn_equals_its_formula_on_a_tiny_case():
    net = trained_at_random()
    what = torch.tensor([[0.5, 0.0, 1.0], [0.0, 0.2, 0.0]])
    where = torch.tensor([[[1.0, 0.5], [0.0, 0.0]], [[0.0, 0.0], [0.3, 1.0]]])
    before = net.weight.clone()
    original = torch.cat([what, where.flatten(1)], 1)
    state = original
    for _ in range(2):  # relaxation by hand: u clamped (nothing projects into it), p = relu(W A)
        drive = state @ before.T
        state = torch.cat([what, drive[:, 3:].clamp_min(0)], 1)
    change = ((original - state).T @ state / 2) * net.mask
    net.learn(what, where, steps=2, rate=0.1, normalise=False)
    assert torch.allclose(net.weight, before + 0.1 * change, atol=1e-6)
    net.weight.copy_(before)
    net.learn(what, where, steps=2, rate=0.1)  # normalised: the rate over the mean squared norm of A_attrac
    assert torch.allclose(net.weight, before + 0.1 / state.pow(2).sum(1).mean() * change, atol=1e-6)
    assert torch.allclose(association_weight_change(original, state), (original - state).T @ state / 2)


def test_relaxation_never_changes_weights_and_clamps_what():
    net = trained_at_random(blocks=("what_to_where", "where_to_where", "where_to_what"))
    before = net.weight.clone()
    what = torch.rand(5, 3)
    trajectory = net.complete(what, steps=4)
    assert trajectory.shape == (4, 5, 2, 2) and torch.equal(net.weight, before)
    states = net.relax(net.joint(what, trajectory[-1]), steps=3, clamp_what=True)
    assert all(torch.equal(s[:, :3], what) for s in states)
    free = net.relax(net.joint(what, trajectory[-1]), steps=1)[0]  # where_to_what exists: u moves
    assert not torch.equal(free[:, :3], what)
    first = (what @ before[3:, :3].T).clamp_min(0).reshape(5, 2, 2)  # step 1 is purely feed-forward
    assert torch.allclose(trajectory[0], first, atol=1e-6)


@pytest.mark.parametrize("blocks", [("what_to_where", "where_to_where"), ("what_to_where", "where_to_what")])
@pytest.mark.parametrize("transfer", ["relu", "clip", "linear"])
@pytest.mark.parametrize("where_start", ["zero", "random"])
def test_relaxation_equals_the_rule_applied_to_every_unit_then_clamped(blocks, transfer, where_start):
    net = trained_at_random(blocks=blocks, seed=1)
    net.transfer = transfer
    generator = torch.Generator().manual_seed(2)
    what = torch.rand(5, 3, generator=generator)
    where = torch.zeros(5, 2, 2) if where_start == "zero" else torch.rand(5, 2, 2, generator=generator)
    g = {"relu": lambda x: x.clamp_min(0), "clip": lambda x: x.clamp(0, 1), "linear": lambda x: x}[transfer]
    for clamp_what in (False, True):
        moving = torch.zeros(7, dtype=torch.bool)
        moving[net.free_rows] = True
        if clamp_what:
            moving[:3] = False
        state, expected = net.joint(what, where), []
        for _ in range(3):  # A <- g(W^lat A) for every unit; the clamped ones keep their values
            state = torch.where(moving, g(state @ net.weight.T), state)
            expected.append(state)
        relaxed = net.relax(net.joint(what, where), 3, clamp_what)
        assert all(torch.allclose(a, b, atol=1e-6) for a, b in zip(relaxed, expected, strict=True))


def test_readout_is_exact_on_gaussians_even_at_the_border():
    generator = torch.Generator().manual_seed(0)
    col, row = torch.rand(500, generator=generator) * 24, torch.rand(500, generator=generator) * 16
    for sigma in (1.0, 1.5):
        where = 0.7 * gaussian_at(col, row, 24, 16, sigma)
        found_col, found_row, strength = decode_where(where)
        assert torch.hypot(found_col - col, found_row - row).max() < 0.01
        assert torch.allclose(strength, where.flatten(1).amax(1))


def test_readout_of_a_single_active_unit_is_its_centre():
    where = torch.zeros(1, 16, 24)
    where[0, 3, 7] = 0.4
    col, row, strength = decode_where(where)
    assert (col.item(), row.item(), strength.item()) == pytest.approx((7.5, 3.5, 0.4))


def test_threshold_separates_present_from_absent():
    strength = torch.tensor([0.1, 0.2, 0.15, 0.8, 0.9, 0.7])
    present = torch.tensor([False, False, False, True, True, True])
    threshold = choose_threshold(strength, present)
    assert 0.2 < threshold <= 0.7


def test_trained_associator_finds_an_orange_on_a_plain_background():
    from dockbot.data.orange import OrangeCompositor, OrangeConfig
    from dockbot.phases.where import targets
    from dockbot.runtime.eye import Eye

    vision = orange_pixel_vision()
    compositor = OrangeCompositor(OrangeConfig(absent_share=0.2))
    associator = Associator(vision.network.units, (16, 24), generator=torch.Generator().manual_seed(0))
    generator = torch.Generator().manual_seed(0)

    def plain(count):
        return (0.2 + 0.3 * torch.rand(count, 1, 1, 1, generator=generator)).expand(count, 3, 16, 24)  # grey

    for step in range(300):
        images, oranges = compositor(plain(50), generator)
        associator.learn(vision.encode(images), targets(oranges, (16, 24), 1.0), steps=2, rate=0.5 * (1 - step / 300))
    eye = Eye(vision, associator, relax_steps=10, window=2, threshold=0.2)
    images, oranges = compositor(plain(200), generator, absent_share=0.5)
    sighting = eye.see(images)
    present = oranges.present
    error = torch.hypot(sighting.col - oranges.col, sighting.row - oranges.row)
    inside = (oranges.col > 1) & (oranges.col < 23) & (oranges.row > 1) & (oranges.row < 15)  # not cut off in a corner
    assert (sighting.found == present).float().mean() > 0.95
    assert error[present & inside].max() < 1.0 and error[present].quantile(0.95) < 1.0
