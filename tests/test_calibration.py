"""Calibrating the eye's read-out: the fit, the poses it uses, and what it fixes (a tilted camera)."""

import json

import pytest
import torch
from test_pilot import PLAIN

from dockbot.errors import DockbotError
from dockbot.runtime.calibration import (
    ReadoutCalibration,
    calibration_poses,
    dock_margin_for,
    dock_margin_setting,
    fit_calibration,
    polynomial_features,
)
from dockbot.runtime.eye import load_eye
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.docking import Outcome, WorldConfig, classify, docked_in_view, target_in_view

WORLD = WorldConfig()


@pytest.mark.parametrize(("degree", "terms"), [(1, 3), (2, 6), (3, 10)])
def test_polynomial_features_hold_every_monomial(degree, terms):
    col, row = torch.tensor([0.0, 12.0, 24.0]), torch.tensor([0.0, 8.0, 16.0])
    features = polynomial_features(col, row, degree, 24, 16)
    assert features.shape == (3, terms)
    assert torch.allclose(features[1], torch.eye(terms)[0])  # the centre is (0, 0): only the constant
    assert torch.allclose(features[:, 0], torch.ones(3))


def test_fit_recovers_a_polynomial_map_exactly():
    generator = torch.Generator().manual_seed(0)
    col, row = 24 * torch.rand(200, generator=generator), 16 * torch.rand(200, generator=generator)
    fwd = 16 - row + 0.3 + 0.01 * (col - 12) * (row - 8)  # a bias and a twist
    lat = 12 - col - 0.2 + 0.02 * (row - 8) ** 2
    calibration = ReadoutCalibration.fit(col, row, fwd, lat, 2, 24, 16)
    got_fwd, got_lat = calibration.view(col, row)
    assert torch.allclose(got_fwd, fwd, atol=1e-4) and torch.allclose(got_lat, lat, atol=1e-4)


def test_fit_needs_enough_sightings():
    few = torch.zeros(5)
    with pytest.raises(DockbotError, match="needs at least 12 sightings, got 5"):
        ReadoutCalibration.fit(few, few, few, few, 2, 24, 16)


def test_calibration_poses_see_the_target_and_trials_could_start_there():
    poses = calibration_poses(WORLD, 2000, 1.0, torch.Generator().manual_seed(0))
    x, y, phi = poses.unbind(1)
    fwd, lat = target_in_view(x, y, phi)
    assert 1500 < poses.shape[0] <= 2000
    assert (classify(WORLD, x, y, phi) == Outcome.RUNNING).all()
    assert fwd.min() >= 0 and fwd.max() <= 16 and lat.abs().max() <= 12 and phi.abs().max() <= 1.0


def test_calibration_absorbs_a_tilted_camera(where_run):
    eye = load_eye(where_run)
    tilted = Camera(CameraConfig.from_mapping({**PLAIN, "perspective": 0.3}), WORLD)
    calibration, report = fit_calibration(eye, tilted, 1500, 2, torch.Generator().manual_seed(0))
    assert report["seen"] > 0.9 and report["degree"] == 2
    # The ideal camera reads the tilted image wrongly by pixels; the fitted map by less than half of that.
    assert report["ideal_camera"]["p95_px"] > 1.5
    assert report["calibrated"]["p95_px"] < 0.5 * report["ideal_camera"]["p95_px"]
    x, y, phi = calibration_poses(WORLD, 300, 1.0, torch.Generator().manual_seed(1)).unbind(1)  # fresh poses
    sighting = eye.see(tilted.render(x, y, phi))
    fwd, lat = target_in_view(x, y, phi)
    got_fwd, got_lat = calibration.view(sighting.col, sighting.row)
    error = torch.hypot(got_fwd - fwd, got_lat - lat)[sighting.found]
    assert error.quantile(0.95) < 0.5 * report["ideal_camera"]["p95_px"]


def test_an_eye_that_sees_nothing_cannot_be_calibrated(where_run):
    eye = load_eye(where_run)
    eye.threshold = float("inf")
    camera = Camera(CameraConfig.from_mapping(PLAIN), WORLD)
    with pytest.raises(DockbotError, match="saw the orange in none"):
        fit_calibration(eye, camera, 100, 2, torch.Generator().manual_seed(0))


def test_the_chain_reads_the_floor_through_its_calibration(where_run, tiny_run):
    from dockbot.perception import where_code
    from dockbot.runtime.pilot import ChainedNetwork
    from dockbot.runtime.policy import load_rl_model

    eye, rl = load_eye(where_run), load_rl_model(tiny_run)
    # A calibration that is the ideal camera moved 0.5 px forward and 0.25 px to the left.
    coefficients = torch.zeros(3, 2)
    # Terms 1, r, c of the scaled positions r = (row - 8) / 8, c = (col - 12) / 12: fwd = 16 - row, lat = 12 - col.
    coefficients[0] = torch.tensor([16 - 8 + 0.5, 12 - 12 + 0.25])
    coefficients[1, 0], coefficients[2, 1] = -8.0, -12.0
    shifted = ReadoutCalibration(1, coefficients, 24, 16)
    x, y, phi = calibration_poses(WORLD, 40, 0.5, torch.Generator().manual_seed(2)).unbind(1)
    images = Camera(CameraConfig.from_mapping(PLAIN), WORLD).render(x, y, phi)
    where, sighting = ChainedNetwork(eye, rl.encoder, rl.network, calibration=shifted).where(images)
    fwd, lat = 16 - sighting.row + 0.5, 12 - sighting.col + 0.25
    expected = where_code(fwd, lat, 24, 16, rl.encoder.percept.where_sigma) * sighting.found[:, None, None]
    assert torch.allclose(where, expected, atol=1e-5)
    with pytest.raises(ValueError, match="applies to where='decoded' only"):
        ChainedNetwork(eye, rl.encoder, rl.network, "relaxed", shifted)


def test_a_saved_calibration_loads_as_it_was_and_a_bad_file_is_a_clear_error(tmp_path):
    generator = torch.Generator().manual_seed(1)
    col, row = 24 * torch.rand(100, generator=generator), 16 * torch.rand(100, generator=generator)
    calibration = ReadoutCalibration.fit(col, row, 16 - row + 0.2, 12 - col, 2, 24, 16)
    calibration.save(tmp_path / "calibration.json")
    loaded = ReadoutCalibration.load(tmp_path / "calibration.json", 24, 16)
    assert loaded.degree == 2 and torch.equal(loaded.coefficients, calibration.coefficients)
    assert not list(tmp_path.glob("*.tmp"))
    with pytest.raises(DockbotError, match="does not exist"):
        ReadoutCalibration.load(tmp_path / "missing.json", 24, 16)
    with pytest.raises(DockbotError, match="fitted for a 24x16 visual field, the motor units read a 32x16 one"):
        ReadoutCalibration.load(tmp_path / "calibration.json", 32, 16)
    (tmp_path / "bad.json").write_text('{"degree": 2}')
    with pytest.raises(DockbotError, match="is not a read-out calibration .*KeyError"):
        ReadoutCalibration.load(tmp_path / "bad.json", 24, 16)
    (tmp_path / "short.json").write_text('{"degree": 2, "width": 24, "height": 16, "coefficients": [[1, 2]]}')
    with pytest.raises(DockbotError, match="needs 6 x 2 finite coefficients"):
        ReadoutCalibration.load(tmp_path / "short.json", 24, 16)


def test_the_dock_margin_is_the_largest_error_toward_the_window_and_keeps_those_readings_out():
    generator = torch.Generator().manual_seed(3)
    fwd, lat = 2.4 * torch.rand(400, generator=generator), 2 * (2 * torch.rand(400, generator=generator) - 1)
    fwd_read, lat_read = fwd - 0.2 * torch.rand(400, generator=generator), lat * 0.9  # short, and pulled inward
    margin = dock_margin_for(WORLD, fwd_read, lat_read, fwd, lat)
    outside = (fwd >= WORLD.dock_max_fwd) | (lat.abs() >= WORLD.dock_max_abs_lat)
    zero = torch.zeros_like(fwd)
    short = torch.where(fwd >= WORLD.dock_max_fwd, fwd - fwd_read, 0.0)  # beyond the forward bound, read short
    inward = torch.where(lat.abs() >= WORLD.dock_max_abs_lat, 0.1 * lat.abs(), 0.0)  # beyond a side, read 0.9x
    toward = torch.maximum(short, inward)
    assert margin == pytest.approx(float(toward.max()), abs=1e-3) and 0 < margin < 0.3  # the largest error toward it
    assert not (outside & docked_in_view(WORLD, fwd_read, lat_read, zero, margin)).any()
    assert (outside & docked_in_view(WORLD, fwd_read, lat_read, zero, 0.0)).any()  # without it, false docks
    assert dock_margin_for(WORLD, fwd, lat, fwd, lat) == 0.0  # exact readings need none
    assert dock_margin_for(WORLD, fwd[:0], lat[:0], fwd[:0], lat[:0]) == 0.0


def test_fit_calibration_measures_a_dock_margin_that_saves_and_loads(where_run, tmp_path):
    eye = load_eye(where_run)
    camera = Camera(CameraConfig.from_mapping(PLAIN), WORLD)
    calibration, report = fit_calibration(eye, camera, 600, 2, torch.Generator().manual_seed(0), approach_frames=200)
    assert (
        report["dock_margin"]["approach_frames"] == 200
        and calibration.dock_margin == report["dock_margin"]["margin_px"]
    )
    calibration.save(tmp_path / "calibration.json")
    assert ReadoutCalibration.load(tmp_path / "calibration.json", 24, 16).dock_margin == calibration.dock_margin
    assert dock_margin_setting("auto", calibration, WORLD) == calibration.dock_margin
    none, _ = fit_calibration(eye, camera, 600, 2, torch.Generator().manual_seed(0), approach_frames=0)
    assert none.dock_margin is None


def test_dock_margin_settings_and_old_calibration_files(tmp_path, capsys):
    old = {"degree": 1, "width": 24, "height": 16, "coefficients": [[8.0, 0.0], [-8.0, 0.0], [0.0, -12.0]]}
    (tmp_path / "old.json").write_text(json.dumps(old))  # written before margins were measured
    loaded = ReadoutCalibration.load(tmp_path / "old.json", 24, 16)
    assert loaded.dock_margin is None
    assert (
        dock_margin_setting("auto", loaded, WORLD) == 0.0
        and "no calibration with a measured margin" in capsys.readouterr().err
    )
    assert dock_margin_setting("auto", None, WORLD) == 0.0 and dock_margin_setting(0.25, None, WORLD) == 0.25
    loaded.dock_margin = 1.9  # an eye that misreads the orange near the gripper by more than the window
    assert dock_margin_setting("auto", loaded, WORLD) == 0.9 and "leaves no docking window" in capsys.readouterr().err
    for bad in ("wide", True, float("nan"), None):
        with pytest.raises(DockbotError, match="dock_margin must be auto or a number"):
            dock_margin_setting(bad, None, WORLD)
    (tmp_path / "bad.json").write_text(json.dumps({**old, "dock_margin": -0.1}))
    with pytest.raises(DockbotError, match="dock_margin must be a number of at least 0"):
        ReadoutCalibration.load(tmp_path / "bad.json", 24, 16)
