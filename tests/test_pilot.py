"""The whole network in the loop: the chain equals its parts, the no-orange behaviour, deploy perception=vision."""

import json

import pytest
import torch
from conftest import compose_deploy, run_entry

from dockbot.errors import DockbotError
from dockbot.evaluation import FALSE_DOCK, STOPPED, run_episodes
from dockbot.perception import PerceptConfig, PerceptEncoder, decode_where, where_code
from dockbot.runtime.calibration import ReadoutCalibration
from dockbot.runtime.eye import load_eye
from dockbot.runtime.pilot import ChainedNetwork, Percept
from dockbot.runtime.policy import load_rl_model
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.docking import Outcome, WorldConfig, sample_starts, target_in_view

WORLD = WorldConfig()
PLAIN = {"table_photo": None, "floor_photo": None, "table_colour": [0.5, 0.5, 0.5], "floor_colour": [0.3, 0.3, 0.3]}
PLAIN_OVERRIDES = [f"camera.{k}={'null' if v is None else v}" for k, v in PLAIN.items()]


def rendered(count=50):
    x, y, phi = sample_starts(WORLD, count, torch.Generator().manual_seed(0))
    return Camera(CameraConfig.from_mapping(PLAIN), WORLD).render(x, y, phi), phi


@pytest.mark.parametrize("mode", ["decoded", "relaxed"])
def test_chain_equals_its_parts_by_hand(where_run, tiny_run, mode):
    eye, rl = load_eye(where_run), load_rl_model(tiny_run)
    chain = ChainedNetwork(eye, rl.encoder, rl.network, mode)
    images, phi = rendered()
    f, sighting = chain.percept(images, phi)
    last = eye.relax(images)[1][-1]
    seen = eye.read(last)
    if mode == "decoded":  # a unit Gaussian at the read-out, camera columns mirrored into the world's
        where = where_code(16 - seen.row, 12 - seen.col, 24, 16, rl.encoder.percept.where_sigma)
    else:
        where = torch.flip(last, dims=(-1,)) / torch.flip(last, dims=(-1,)).amax((1, 2), keepdim=True)
    expected = rl.encoder.from_where(where * seen.found[:, None, None], phi)
    assert torch.allclose(f, expected, atol=1e-6) and torch.equal(sighting.found, seen.found)
    assert seen.found.float().mean() > 0.9
    action = rl.network.act(f, greedy=True)[0]
    assert torch.equal(action, rl.network.act(expected, greedy=True)[0])


def test_decoded_where_code_matches_the_pose(where_run, tiny_run):
    eye, rl = load_eye(where_run), load_rl_model(tiny_run)
    chain = ChainedNetwork(eye, rl.encoder, rl.network)
    x, y, phi = sample_starts(WORLD, 100, torch.Generator().manual_seed(1))
    where, sighting = chain.where(Camera(CameraConfig.from_mapping(PLAIN), WORLD).render(x, y, phi))
    col, row, _ = decode_where(where)  # in the world's layout: column lat + 12, row 16 - fwd
    fwd, lat = target_in_view(x, y, phi)
    inside = sighting.found & (fwd > 1) & (fwd < 15) & (lat.abs() < 11)
    assert inside.sum() > 50
    assert torch.hypot(col - (lat + 12), row - (16 - fwd))[inside].max() <= 1.0


def test_a_blind_robot_keeps_its_last_action_then_stops():
    encoder = PerceptEncoder(WORLD, PerceptConfig())
    starts = torch.tensor([[5.0, 0.0, 0.0], [6.0, 1.0, 0.0]])
    calls = []

    def perceive(x, y, phi, generator, running):
        calls.append(1)
        seen = torch.full((2,), len(calls) == 1)  # sees the orange once, then never again
        return Percept(encoder.from_pose(x, y, phi), seen)

    def turn_left(f, generator):
        return torch.full((f.shape[0],), 2)

    episodes = run_episodes(WORLD, encoder, turn_left, starts, perceive=perceive, keep_blind_steps=3)
    assert (episodes.outcome == STOPPED).all() and episodes.steps.tolist() == [4, 4]
    assert episodes.blind_steps.tolist() == [4, 4]
    assert torch.allclose(episodes.final[:, 2], torch.full((2,), 0.4))  # 4 left turns of 0.1 rad
    blind = lambda x, y, p, g, r: Percept(encoder.from_pose(x, y, p), torch.zeros(2, dtype=torch.bool))  # noqa: E731
    never = run_episodes(WORLD, encoder, turn_left, starts, perceive=blind, keep_blind_steps=3)
    assert (never.outcome == STOPPED).all() and never.steps.tolist() == [0, 0]  # no last action to keep
    assert never.summary()["outcomes"]["stopped"] == 2


def test_a_robot_that_judges_docking_by_perception_can_dock_falsely_unless_its_margin_covers_the_error():
    encoder = PerceptEncoder(WORLD, PerceptConfig())
    step = WORLD.speed * WORLD.dt
    starts = torch.tensor([[1.52 + step, 0.0, 0.0], [1.2, 0.0, 0.0]])  # one step from 1.52 px; docked already

    def short_sighted(x, y, phi, generator, running):  # sees every target 0.05 px nearer than it is
        fwd, lat = target_in_view(x, y, phi)
        seen = torch.ones_like(x, dtype=torch.bool)
        return Percept(encoder.from_pose(x, y, phi), seen, fwd - 0.05, lat, seen)

    def forward(f, generator):
        return torch.zeros(f.shape[0], dtype=torch.int64)

    world_judged = run_episodes(WORLD, encoder, forward, starts, perceive=short_sighted)
    assert world_judged.outcome.tolist() == [Outcome.DOCKED, Outcome.DOCKED] and world_judged.steps.tolist() == [2, 1]
    bare = run_episodes(WORLD, encoder, forward, starts, perceive=short_sighted, dock_margin=0.0)
    assert bare.outcome.tolist() == [FALSE_DOCK, Outcome.DOCKED] and bare.steps.tolist() == [1, 0]
    assert bare.summary()["outcomes"]["false_dock"] == 1
    covered = run_episodes(WORLD, encoder, forward, starts, perceive=short_sighted, dock_margin=0.1)
    assert covered.outcome.tolist() == [Outcome.DOCKED, Outcome.DOCKED] and covered.steps.tolist() == [2, 0]
    assert covered.final[0, 0] == pytest.approx(1.52 - step)  # one step further in, still between the tips
    blind_to_it = lambda x, y, p, g, r: short_sighted(x, y, p, g, r)._replace(fwd=torch.full_like(x, -1.0))  # noqa: E731
    # Forward from a docked pose: the world calls every pose ahead docked (its docked test comes first), and a
    # perception that never reads it so would drive on forever without the step limit.
    stuck = run_episodes(WORLD, encoder, forward, starts[1:], perceive=blind_to_it, dock_margin=0.0)
    assert stuck.outcome.tolist() == [Outcome.TIMEOUT] and stuck.steps.tolist() == [WORLD.max_steps]
    with pytest.raises(DockbotError, match="needs a perception that gives the target's position"):
        run_episodes(
            WORLD,
            encoder,
            forward,
            starts,
            dock_margin=0.1,
            perceive=lambda x, y, p, g, r: Percept(encoder.from_pose(x, y, p), torch.ones_like(x).bool()),
        )


def test_a_robot_that_has_not_seen_the_orange_steps_back_to_search_then_stops():
    encoder = PerceptEncoder(WORLD, PerceptConfig())
    starts = torch.tensor([[0.3, 0.0, 0.0], [0.4, 11.5, 0.0]])  # the orange below the view, and at its edge

    def perceive(x, y, phi, generator, running):  # sees the orange once it is a pixel ahead and in the field
        return Percept(encoder.from_pose(x, y, phi), (x > 1.0) & (y.abs() < 11.0))

    def forward(f, generator):
        return torch.zeros(f.shape[0], dtype=torch.int64)

    episodes = run_episodes(WORLD, encoder, forward, starts, perceive=perceive, search_steps=2, record_path=True)
    step = WORLD.speed * WORLD.dt
    assert episodes.path[1, 0, 0] == pytest.approx(0.3 + step)  # its first move is a step back
    assert episodes.outcome[0] != STOPPED  # then it sees the orange and drives on it
    assert episodes.outcome[1] == STOPPED and episodes.steps[1] == 2  # two steps back do not bring it in: stop
    assert episodes.final[1, 0] == pytest.approx(0.4 + 2 * step)
    plain = run_episodes(WORLD, encoder, forward, starts, perceive=perceive)
    assert (plain.outcome == STOPPED).all() and plain.steps.tolist() == [0, 0]  # no search: stop at once


@pytest.mark.slow
def test_deploy_with_the_eye_in_the_loop(where_run, tiny_run, tmp_path):
    run = tmp_path / "run"
    result = run_entry("deploy.py", f"checkpoint={tiny_run}", f"eye={where_run}", "perception=vision", "episodes=20",
                       *PLAIN_OVERRIDES, f"hydra.run.dir={run}")  # fmt: skip
    assert result.returncode == 0, result.stderr
    summary = json.loads((run / "summary.json").read_text())
    assert summary["perception"] == "vision" and summary["episodes"] == 20 and summary["eye"] == str(where_run)
    calibration = summary["calibration"]  # fitted by default on frames of this camera
    assert (
        calibration["frames"] > 1000
        and calibration["calibrated"]["median_px"] <= calibration["ideal_camera"]["median_px"]
    )
    assert sum(summary["outcomes"].values()) == 20
    bad = run_entry("deploy.py", f"checkpoint={tiny_run}", f"eye={tiny_run}", "perception=vision",
                    f"hydra.run.dir={tmp_path / 'x'}")  # fmt: skip
    assert bad.returncode == 2 and "of phase 'rl', expected phase 'where'" in bad.stderr
    bad = run_entry("deploy.py", f"checkpoint={tiny_run}", "perception=telepathy", f"hydra.run.dir={tmp_path / 'y'}")
    assert bad.returncode == 2 and "perception must be one of ['oracle', 'vision']" in bad.stderr


def test_deploy_judges_docking_as_the_robot_would_with_the_calibration_s_margin(where_run, tiny_run, tmp_path):
    import dockbot.robots.sim as sim
    from dockbot.errors import DockbotError

    tiny = [f"checkpoint={tiny_run}", f"eye={where_run}", "perception=vision", "episodes=10", "calibration_frames=300",
            *PLAIN_OVERRIDES]  # fmt: skip
    for folder in "abcd":
        (tmp_path / folder).mkdir()
    summary = sim.deploy_sim(compose_deploy(*tiny, "docked_by=perception"), tmp_path / "a")
    record = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert record["docked_by"] == "perception" and sum(summary["outcomes"].values()) == 10
    assert record["dock_margin"] == record["calibration"]["dock_margin"]["margin_px"] >= 0  # auto: the measured one
    saved = ReadoutCalibration.load(tmp_path / "a" / "calibration.json", 24, 16)
    assert saved.dock_margin == record["dock_margin"]  # the robot's robot.dock_margin=auto reads it from here
    fixed = sim.deploy_sim(compose_deploy(*tiny, "docked_by=perception", "dock_margin=0.3"), tmp_path / "b")
    assert json.loads((tmp_path / "b" / "summary.json").read_text())["dock_margin"] == 0.3 and fixed["episodes"] == 10
    for override, message in (("docked_by=eye", "docked_by must be one of"),
                              ("dock_margin=2.0", "dock_margin must be at least 0 and below"),
                              ("dock_margin=wide", "dock_margin must be auto or a number")):  # fmt: skip
        with pytest.raises(DockbotError, match=message):
            sim.deploy_sim(compose_deploy(*tiny, "docked_by=perception", override), tmp_path / "c")
    with pytest.raises(DockbotError, match="docked_by=perception needs perception=vision"):
        sim.deploy_sim(compose_deploy(f"checkpoint={tiny_run}", "docked_by=perception"), tmp_path / "d")


def test_deploy_warns_of_a_scene_the_eye_saw_and_of_photos_it_cannot_read(where_run, tiny_run, tmp_path, monkeypatch,
                                                                         capsys):  # fmt: skip
    import dockbot.robots.sim as sim
    from dockbot.data.photos import load_photo_sets
    from dockbot.errors import DockbotError

    tiny = [f"checkpoint={tiny_run}", f"eye={where_run}", "perception=vision", "episodes=3", "calibration_frames=300"]
    for folder in "abc":
        (tmp_path / folder).mkdir()
    seen = load_photo_sets(sim.DataConfig.from_mapping(load_eye(where_run).vision.config["vision"]["data"])).paths
    sim.deploy_sim(compose_deploy(*tiny, f"camera.table_photo={seen['grey0.png']}"), tmp_path / "a")
    assert "camera.table_photo" in capsys.readouterr().err  # grey0.png is one of the eye's training photos
    from dockbot.runtime.calibration import ReadoutCalibration

    left = ReadoutCalibration.load(tmp_path / "a" / "calibration.json", 24, 16)  # for a robot's robot.calibration
    assert left.degree == 2 and left.coefficients.shape == (6, 2)

    def gone(data):
        raise DockbotError("vision.data.images_dir is not a folder: /gone")

    monkeypatch.setattr(sim, "load_photo_sets", gone)
    summary = sim.deploy_sim(compose_deploy(*tiny, *PLAIN_OVERRIDES), tmp_path / "b")
    assert "the eye's photos cannot be read" in capsys.readouterr().err and summary["episodes"] == 3
    with pytest.raises(DockbotError, match="calibration_scene must be"):
        sim.deploy_sim(compose_deploy(*tiny, "calibration_scene=test"), tmp_path / "c")


def test_a_recording_perception_renders_the_running_robots_and_the_recorded_ones(where_run, tiny_run):
    from dockbot.movies import FrameRecorder

    rl = load_rl_model(tiny_run)
    chain = ChainedNetwork(load_eye(where_run), rl.encoder, rl.network, "decoded")
    camera = Camera(CameraConfig.from_mapping(PLAIN), WORLD)
    render, counts = camera.render, []
    camera.render = lambda x, y, phi, generator=None: counts.append(len(x)) or render(x, y, phi, generator)
    x, y, phi = sample_starts(WORLD, 8, torch.Generator().manual_seed(0))
    active = torch.tensor([False, False, True, False, True, True, False, False])
    recorder = FrameRecorder(2)
    recorded_f, recorded_seen, *_ = chain.perception(camera, recorder)(x, y, phi, None, active)
    f, seen, *_ = chain.perception(camera)(x, y, phi, None, active)
    assert counts == [5, 3]  # the three running robots and the two recorded ones; then only the running ones
    assert torch.allclose(recorded_f[active], f[active], atol=1e-6) and torch.equal(recorded_seen[active], seen[active])
    assert torch.equal(recorder.images[0], render(x[:2], y[:2], phi[:2]))  # robots 0 and 1, as if all were rendered
    assert recorder.where[0].shape[0] == 2
