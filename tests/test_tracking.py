"""Dead reckoning of a lost orange: exact under Eq. 1, bounded in time, in the sim loop and the robot driver."""

import math

import numpy as np
import pytest
import torch

from dockbot.evaluation import STOPPED, run_episodes
from dockbot.perception import PerceptConfig, PerceptEncoder, where_code
from dockbot.runtime.eye import Sighting
from dockbot.runtime.pilot import Percept
from dockbot.runtime.tracking import TargetTracker
from dockbot.world.docking import Outcome, WorldConfig, move, sample_starts, target_in_view

WORLD = WorldConfig()


def test_a_tracked_target_follows_every_move_exactly():
    generator = torch.Generator().manual_seed(0)
    x, y, phi = sample_starts(WORLD, 64, generator)
    tracker = TargetTracker(WORLD, 64, max_steps=10)
    tracker.observe(torch.ones(64, dtype=torch.bool), *target_in_view(x, y, phi))
    for _ in range(10):
        action = torch.randint(4, (64,), generator=generator)
        tracker.moved(action)
        x, y, phi = move(WORLD, x, y, phi, action)
        fwd, lat, known = tracker.observe(torch.zeros(64, dtype=torch.bool), torch.zeros(64), torch.zeros(64))
        true_fwd, true_lat = target_in_view(x, y, phi)
        assert known.all() and torch.allclose(fwd, true_fwd, atol=1e-4) and torch.allclose(lat, true_lat, atol=1e-4)


def test_the_tracker_forgets_after_its_steps_and_a_sighting_replaces_it():
    tracker = TargetTracker(WORLD, 2, max_steps=2)
    seen, blind = torch.tensor([True, False]), torch.zeros(2, dtype=torch.bool)
    assert tracker.observe(seen, torch.tensor([5.0, 1.0]), torch.tensor([1.0, 1.0]))[2].tolist() == [True, False]
    tracker.moved(torch.tensor([-1, -1]))  # stopped: nothing moves
    knowledge = [tracker.observe(blind, torch.zeros(2), torch.zeros(2)) for _ in range(3)]
    assert [k[2].tolist() for k in knowledge] == [[True, False], [True, False], [False, False]]
    assert knowledge[0][0][0] == 5.0 and tracker.tracked_steps == 0  # no move was decided on a prediction
    counting = TargetTracker(WORLD, 2, max_steps=2)
    counting.observe(torch.tensor([True, True]), torch.ones(2), torch.zeros(2))
    counting.moved(torch.tensor([0, 0]))  # on sightings
    counting.observe(torch.zeros(2, dtype=torch.bool), torch.zeros(2), torch.zeros(2))
    counting.moved(torch.tensor([0, -1]))  # robot 0 moves on a prediction; robot 1 has stopped
    assert counting.tracked_steps == 1
    fwd, _, known = tracker.observe(torch.tensor([True, True]), torch.tensor([3.0, 4.0]), torch.zeros(2))
    assert known.all() and fwd.tolist() == [3.0, 4.0]
    with pytest.raises(ValueError, match="max_steps"):
        TargetTracker(WORLD, 1, -1)


def test_tracking_carries_an_approach_over_missed_frames():
    """An eye that misses every third frame: without tracking the robot stops, with it it docks."""
    encoder = PerceptEncoder(WORLD, PerceptConfig())
    starts = torch.tensor([[6.0, 0.0, 0.0], [8.0, 0.0, 0.0]])  # straight ahead: forward docks
    calls = []

    def make(tracker):
        def perceive(x, y, phi, generator, running):
            calls.append(1)
            found = torch.full((2,), len(calls) % 3 != 0)
            fwd, lat = target_in_view(x, y, phi)
            if tracker is None:
                return Percept(encoder.from_pose(x, y, phi), found)
            fwd, lat, known = tracker.observe(found, fwd, lat)
            where = where_code(fwd, lat, WORLD.field_width, WORLD.field_height, 1.0)
            return Percept(encoder.from_where(where, phi), known)

        return perceive

    def forward(f, generator):
        return torch.zeros(f.shape[0], dtype=torch.int64)

    blind = run_episodes(WORLD, encoder, forward, starts, perceive=make(None))
    assert (blind.outcome == STOPPED).all()
    calls.clear()
    tracker = TargetTracker(WORLD, 2, max_steps=1)
    tracked = run_episodes(WORLD, encoder, forward, starts, perceive=make(tracker), on_action=tracker.moved)
    assert (tracked.outcome == Outcome.DOCKED).all() and tracker.tracked_steps > 0


def test_the_driver_decides_on_a_tracked_target_then_stops(where_run, tiny_run):
    from dockbot.robots.controller import DockingController, DriveConfig
    from dockbot.runtime.eye import load_eye
    from dockbot.runtime.pilot import ChainedNetwork
    from dockbot.runtime.policy import load_rl_model
    from dockbot.world.camera import Camera, CameraConfig

    eye, rl = load_eye(where_run), load_rl_model(tiny_run)
    chain = ChainedNetwork(eye, rl.encoder, rl.network)
    plain = {"table_photo": None, "floor_photo": None, "table_colour": [0.5] * 3, "floor_colour": [0.3] * 3}
    camera = Camera(CameraConfig.from_mapping(plain), WORLD)
    frame = camera.render(torch.tensor([8.0]), torch.tensor([0.0]), torch.tensor([0.0]))[0]
    rgb = (frame.permute(1, 2, 0).numpy() * 255).astype(np.uint8)
    empty = np.full_like(rgb, 100)
    driver = DockingController(chain, DriveConfig(), track_steps=2)
    first = driver.decide(rgb, 0.0)
    assert first.found and first.unit >= 0
    tracked = driver.decide(empty, 0.0)
    assert tracked.found and math.isnan(tracked.col) and tracked.unit >= 0 and not tracked.docked
    driver.decide(empty, 0.0)
    assert driver.decide(empty, 0.0).unit == -1  # a third blind frame: it stops
    assert DockingController(chain, DriveConfig()).decide(empty, 0.0).unit == -1  # no tracking: stop at once
    # Seen before the last move, carried into the gripper by it: docked, though out of view now; not a move later.
    for age, docked in ((0, True), (1, False)):
        driver.tracker.fwd[0], driver.tracker.lat[0], driver.tracker.age[0] = 1.2, 0.1, age
        decision = driver.decide(empty, 0.0)
        assert decision.docked is docked and (decision.unit == -1) is docked


def test_the_driver_docks_only_on_a_target_inside_the_window_by_its_margin(where_run, tiny_run):
    from dockbot.errors import DockbotError
    from dockbot.robots.controller import DockingController, DriveConfig
    from dockbot.runtime.eye import load_eye
    from dockbot.runtime.pilot import ChainedNetwork
    from dockbot.runtime.policy import load_rl_model

    chain = ChainedNetwork(load_eye(where_run), load_rl_model(tiny_run).encoder, load_rl_model(tiny_run).network)
    empty = np.full((16, 24, 3), 100, dtype=np.uint8)  # no orange: the decision rests on the tracked target
    for margin, fwd, lat, docked in ((0.0, 1.45, 0.0, True), (0.1, 1.45, 0.0, False), (0.1, 1.35, 0.0, True),
                                     (0.1, 1.0, 0.95, False), (0.1, -0.2, 0.0, False)):  # fmt: skip
        driver = DockingController(chain, DriveConfig(), track_steps=2, dock_margin=margin)
        driver.tracker.fwd[0], driver.tracker.lat[0], driver.tracker.age[0] = fwd, lat, 0
        assert driver.decide(empty, 0.0).docked is docked, (margin, fwd, lat)
    for bad in (-0.1, 1.0, float("nan")):
        with pytest.raises(DockbotError, match="dock_margin must be at least 0"):
            DockingController(chain, DriveConfig(), dock_margin=bad)


def test_the_driver_steps_back_until_it_has_seen_the_orange_once(where_run, tiny_run):
    from dockbot.errors import DockbotError
    from dockbot.robots.controller import DockingController, DriveConfig
    from dockbot.runtime.eye import load_eye
    from dockbot.runtime.pilot import ChainedNetwork
    from dockbot.runtime.policy import load_rl_model
    from dockbot.runtime.tracking import BACKWARD
    from dockbot.world.camera import Camera, CameraConfig

    eye, rl = load_eye(where_run), load_rl_model(tiny_run)
    chain = ChainedNetwork(eye, rl.encoder, rl.network)
    plain = {"table_photo": None, "floor_photo": None, "table_colour": [0.5] * 3, "floor_colour": [0.3] * 3}
    frame = Camera(CameraConfig.from_mapping(plain), WORLD).render(torch.tensor([8.0]), torch.tensor([0.0]),
                                                                   torch.tensor([0.0]))[0]  # fmt: skip
    rgb = (frame.permute(1, 2, 0).numpy() * 255).astype(np.uint8)
    empty = np.full_like(rgb, 100)
    driver = DockingController(chain, DriveConfig(), track_steps=2, search_steps=2)
    backs = [driver.decide(empty, 0.0) for _ in range(2)]
    assert all(d.unit == BACKWARD and not d.found and d.linear < 0 and d.angular == 0 for d in backs)
    assert driver.decide(empty, 0.0).unit == -1  # searched enough: it stops (and waits)
    late = DockingController(chain, DriveConfig(), search_steps=2)
    assert late.decide(rgb, 0.0).found
    assert late.decide(empty, 0.0).unit == -1  # lost after a sighting: no search, the tracker's job
    with pytest.raises(DockbotError, match="search_steps must be >= 0"):
        DockingController(chain, DriveConfig(), search_steps=-1)


def test_tracking_needs_a_decoded_where_code(where_run, tiny_run):
    from dockbot.runtime.eye import load_eye
    from dockbot.runtime.pilot import ChainedNetwork
    from dockbot.runtime.policy import load_rl_model

    eye, rl = load_eye(where_run), load_rl_model(tiny_run)
    chain = ChainedNetwork(eye, rl.encoder, rl.network, "relaxed")
    sighting = Sighting(*(torch.zeros(1) for _ in range(4)))
    with pytest.raises(ValueError, match="decoded"):
        chain.tracked_where(sighting, TargetTracker(WORLD, 1, 1))


def test_the_tracker_refuses_sightings_of_other_robots():
    with pytest.raises(ValueError, match="follows 3 robots"):
        TargetTracker(WORLD, 3, 1).observe(torch.ones(1, dtype=torch.bool), torch.zeros(1), torch.zeros(1))
