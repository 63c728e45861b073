import math
import re

import pytest
import torch

from dockbot.errors import DockbotError
from dockbot.world.docking import (
    NEAR_START_MOVES,
    DockingWorld,
    Outcome,
    WorldConfig,
    classify,
    move,
    sample_near_starts,
    sample_starts,
    target_in_view,
)

CFG = WorldConfig()


def t(*values: float) -> torch.Tensor:
    return torch.tensor(values, dtype=torch.float32)


def test_eq1_kinematics_by_hand():
    phi = math.radians(30)
    x, y, p = move(CFG, t(10.0, 10.0, 10.0, 10.0), t(2.0, 2.0, 2.0, 2.0), t(phi, phi, phi, phi), torch.arange(4))
    expected_x = [10 - 0.9 * math.cos(phi), 10 + 0.9 * math.cos(phi), 10.0, 10.0]
    expected_y = [2 - 0.9 * math.sin(phi), 2 + 0.9 * math.sin(phi), 2.0, 2.0]
    assert x.tolist() == pytest.approx(expected_x, abs=1e-6)
    assert y.tolist() == pytest.approx(expected_y, abs=1e-6)
    assert p.tolist() == pytest.approx([phi, phi, phi + 0.1, phi - 0.1], abs=1e-6)


def test_perceived_target_matches_angle_and_distance():
    x, y, phi = t(8.0), t(3.0), t(0.2)
    fwd, lat = target_in_view(x, y, phi)
    theta, d = math.atan2(3, 8) - 0.2, math.hypot(8, 3)
    assert float(fwd) == pytest.approx(d * math.cos(theta), abs=1e-5)
    assert float(lat) == pytest.approx(d * math.sin(theta), abs=1e-5)


@pytest.mark.parametrize(
    ("x", "y", "phi_deg", "outcome"),
    [
        (1.4, 0.9, 0.0, Outcome.DOCKED),
        (1.4, 0.9, 0.49, Outcome.DOCKED),
        (1.4, 0.9, 0.6, Outcome.RUNNING),  # heading off by more than 0.5 deg
        (1.6, 0.0, 0.0, Outcome.RUNNING),  # not close enough
        (1.4, 1.1, 0.0, Outcome.RUNNING),  # too far to the side
        (-0.5, 0.0, 0.0, Outcome.DOCKED),  # docked is checked before hit
        (-0.1, 5.0, 0.0, Outcome.HIT),  # front beyond the table edge
        (1.0, 5.0, 20.0, Outcome.HIT),  # shoulders: 1 < sin(20 deg) * 4 = 1.37
        (1.5, 5.0, 20.0, Outcome.RUNNING),  # 1.5 > 1.37
        (1.5, 5.0, -20.0, Outcome.LOST),  # no shoulder hit, but fwd = 1.5 cos 20 - 5 sin 20 < 0
        (1.0, 5.0, -20.0, Outcome.HIT),  # target lost too, but hit is checked before lost
        (5.0, 11.99, 0.0, Outcome.RUNNING),
        (5.0, 12.0, 0.0, Outcome.LOST),  # |lat| >= 12: on the border
        (5.0, -12.0, 0.0, Outcome.LOST),
        (15.99, 0.0, 0.0, Outcome.RUNNING),
        (16.0, 0.0, 0.0, Outcome.LOST),  # fwd >= 16
        (5.0, -5.0, 60.0, Outcome.LOST),  # fwd = 5 cos 60 - 5 sin 60 < 0, and 5 > 4 sin 60
    ],
)
def test_outcomes_by_hand(x, y, phi_deg, outcome):
    assert int(classify(CFG, t(x), t(y), t(math.radians(phi_deg)))) == outcome


def test_step_rewards_and_timeout():
    world = DockingWorld(WorldConfig(max_steps=3), 3, torch.Generator().manual_seed(0))
    world.set_poses(t(2.0, 0.5, 8.0), t(0.0, 5.0, 0.0), t(0.0, 0.0, 0.0))
    reward, outcome = world.step(torch.tensor([0, 0, 2]))
    assert outcome.tolist() == [Outcome.DOCKED, Outcome.HIT, Outcome.RUNNING]
    assert reward.tolist() == pytest.approx([1.0, -0.3, 0.0])
    world.step(torch.tensor([0, 0, 3]))
    _, outcome = world.step(torch.tensor([0, 0, 2]))
    assert int(outcome[2]) == Outcome.TIMEOUT


@pytest.mark.parametrize("cfg", [CFG, WorldConfig(start_phi_min_deg=-60, start_phi_max_deg=60, max_steps=7)])
def test_the_compiled_step_is_the_tensor_operations_bit_for_bit(cfg):
    worlds = [DockingWorld(cfg, 3000, torch.Generator().manual_seed(5)) for _ in range(2)]
    actions = torch.Generator().manual_seed(6)
    seen = set()
    for _ in range(60):  # trials end and restart on the way
        action = torch.randint(0, 4, (3000,), generator=actions)
        compiled, tensors = worlds[0].step(action), worlds[1]._step_tensors(action)
        assert all(torch.equal(a, b) for a, b in zip(compiled, tensors, strict=True))
        seen |= set(compiled[1].tolist())
        for world in worlds:
            world.restart(compiled[1] != Outcome.RUNNING)
    assert all(torch.equal(getattr(worlds[0], k), getattr(worlds[1], k)) for k in ("x", "y", "phi", "steps"))
    assert seen >= {Outcome.RUNNING, Outcome.DOCKED, Outcome.HIT, Outcome.LOST}  # and timeouts with max_steps=7
    assert Outcome.TIMEOUT in seen or cfg.max_steps > 60


def test_starts_are_valid_uniform_and_seeded():
    starts = torch.stack(sample_starts(CFG, 4000, torch.Generator().manual_seed(3)), 1)
    again = torch.stack(sample_starts(CFG, 4000, torch.Generator().manual_seed(3)), 1)
    assert torch.equal(starts, again)
    assert (classify(CFG, *starts.T) == Outcome.RUNNING).all()
    assert (starts[:, 2] == 0).all()
    assert starts[:, 0].min() >= 0 and starts[:, 0].max() < 16 and starts[:, 1].abs().max() < 12
    assert float(starts[:, 1].mean()) == pytest.approx(0.0, abs=0.4)
    assert float(starts[:, 0].mean()) == pytest.approx(8.0, abs=0.4)


def test_starts_with_heading_range_are_valid():
    cfg = WorldConfig(start_phi_min_deg=-30, start_phi_max_deg=30)
    starts = torch.stack(sample_starts(cfg, 500, torch.Generator().manual_seed(1)), 1)
    assert (classify(cfg, *starts.T) == Outcome.RUNNING).all()
    assert starts[:, 2].abs().max() <= math.radians(30) + 1e-6
    turns = starts[:, 2] / 0.1
    assert torch.allclose(turns, turns.round(), atol=1e-4)  # whole turn steps: every start can dock
    assert set(turns.round().int().tolist()) == set(range(-5, 6))


@pytest.mark.parametrize("cfg", [CFG, WorldConfig(field_height=4, dock_max_fwd=2.5, speed=2.0)])
def test_near_starts_are_running_and_dock_within_a_few_forward_moves(cfg):
    x, y, phi = sample_near_starts(cfg, 2000, torch.Generator().manual_seed(2))
    assert (classify(cfg, x, y, phi) == Outcome.RUNNING).all()
    world = DockingWorld(cfg, 2000, torch.Generator())
    world.set_poses(x, y, phi)
    outcomes = torch.stack([world.step(torch.zeros(2000, dtype=torch.int64))[1] for _ in range(NEAR_START_MOVES)])
    first_end = outcomes[(outcomes != Outcome.RUNNING).int().argmax(0), torch.arange(2000)]
    assert (first_end == Outcome.DOCKED).all()  # forward alone docks from every one, within the moves


def test_heading_range_without_a_turn_step_is_a_clear_error():
    with pytest.raises(DockbotError, match="no whole turn step"):
        sample_starts(WorldConfig(start_phi_min_deg=1, start_phi_max_deg=2), 5, torch.Generator())


def test_unknown_world_key_is_a_clear_error():
    with pytest.raises(DockbotError, match="speeed"):
        WorldConfig.from_mapping({"speeed": 1.0})


def test_wrong_value_type_is_a_clear_error():
    with pytest.raises(DockbotError, match=r"world.max_steps must be of type int, got 'abc'"):
        WorldConfig.from_mapping({"max_steps": "abc"})
    assert WorldConfig.from_mapping({"speed": 1}).speed == 1  # an int where a float is asked is fine


def test_a_negative_shoulder_half_width_is_a_clear_error():
    with pytest.raises(DockbotError, match="shoulder_half_width must not be negative"):
        WorldConfig.from_mapping({"shoulder_half_width": -1.0})


def test_restart_by_indices_equals_restart_by_mask():
    worlds = [DockingWorld(WorldConfig(), 12, torch.Generator().manual_seed(4)) for _ in range(2)]
    mask = torch.zeros(12, dtype=torch.bool)
    mask[[1, 5, 6]] = True
    worlds[0].restart(mask)
    worlds[1].restart(mask.nonzero().squeeze(1))
    states = [world.state_dict() for world in worlds]
    assert states[0].keys() == states[1].keys() and all(torch.equal(states[0][k], states[1][k]) for k in states[0])


@pytest.mark.parametrize("count", [1, 77, 1000, 5000])
@pytest.mark.parametrize("phi_range", [(0.0, 0.0), (-60.0, 60.0)])
def test_streamed_starts_are_the_fixed_starts_in_blocks(count, phi_range):
    from dockbot.world.docking import stream_starts
    from dockbot.world.starts import fixed_starts

    world = WorldConfig(start_phi_min_deg=phi_range[0], start_phi_max_deg=phi_range[1])
    for chunk in (5, 333, 1 << 16):
        blocks = list(stream_starts(world, count, 12345, chunk))
        assert max(len(block) for block in blocks) <= chunk
        assert torch.equal(torch.cat(blocks), fixed_starts(world, count, 12345))


@pytest.mark.parametrize(
    ("values", "said"),
    [
        ({"field_width": 0}, "world.field_width must be above 0, got 0"),
        ({"speed": -0.9}, "world.speed must be above 0, got -0.9"),
        ({"dt": float("inf")}, "world.dt must be finite"),
        ({"reward_hit": float("nan")}, "world.reward_hit must be finite"),
        ({"dock_max_fwd": 16.0}, "the docking window"),
        ({"dock_max_abs_lat": 12.0}, "the docking window"),
    ],
)
def test_a_world_without_room_for_a_start_is_refused(values, said):
    with pytest.raises(DockbotError, match=re.escape(said)):
        WorldConfig.from_mapping(values)


def test_a_world_whose_every_start_hits_gives_up_instead_of_drawing_forever():
    from dockbot.world.docking import sample_starts, stream_starts

    world = WorldConfig.from_mapping({"shoulder_half_width": 1000.0, "start_phi_min_deg": 28.0,
                                      "start_phi_max_deg": 29.0})  # fmt: skip
    with pytest.raises(DockbotError, match="this world has no start"):
        sample_starts(world, 10, torch.Generator().manual_seed(0))
    with pytest.raises(DockbotError, match="this world has no start"):
        list(stream_starts(world, 10, 0))
