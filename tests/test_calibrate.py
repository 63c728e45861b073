"""``python -m dockbot.calibrate``: a real camera's read-out fitted on frames at measured places, and bad input."""

import csv
import json
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest
import torch
from conftest import ROOT
from test_pilot import PLAIN

from dockbot.calibrate import check_truth_against_readings, fit_with_holdout, pair_sightings, read_truth
from dockbot.errors import DockbotError
from dockbot.locate import locate_source
from dockbot.robots.messages import FrameCrop
from dockbot.runtime.calibration import ReadoutCalibration, calibration_poses
from dockbot.runtime.eye import load_eye
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.docking import WorldConfig, target_in_view

WORLD = WorldConfig()
PX_PER_M = 100.0  # the default field_width_m: 24 px on 0.24 m


def write_truth(path, rows, header=("name", "fwd_m", "lat_m")):
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)
    return path


def tilted_frames(folder, count, seed):
    """Frames of a tilted camera (as a real one is) at seeded poses, and where the orange truly was (m)."""
    folder.mkdir(parents=True, exist_ok=True)
    camera = Camera(CameraConfig.from_mapping({**PLAIN, "perspective": 0.3}), WORLD)
    x, y, phi = calibration_poses(WORLD, count, 1.0, torch.Generator().manual_seed(seed)).unbind(1)
    images = camera.render(x, y, phi)
    fwd, lat = target_in_view(x, y, phi)
    rows = []
    for i, image in enumerate(images):
        rgb = (image.permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
        cv2.imwrite(str(folder / f"frame{i:04d}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        rows.append((f"frame{i:04d}.png", f"{float(fwd[i]) / PX_PER_M:.5f}", f"{float(lat[i]) / PX_PER_M:.5f}"))
    return folder, rows


def test_fit_with_holdout_measures_the_error_on_pairs_it_was_not_fitted_on():
    generator = torch.Generator().manual_seed(0)
    col, row = 24 * torch.rand(300, generator=generator), 16 * torch.rand(300, generator=generator)
    fwd = 16 - row + 1.0 + 0.03 * (row - 8) ** 2 + 0.05 * torch.randn(300, generator=generator)
    lat = 12 - col + 0.02 * (col - 12) * (row - 8) + 0.05 * torch.randn(300, generator=generator)
    pairs = {"col": col, "row": row, "fwd_m": fwd / PX_PER_M, "lat_m": lat / PX_PER_M}
    calibration, report = fit_with_holdout(pairs, PX_PER_M, 2, 24, 16, 0.2, seed=0)
    held = report["held_out"]
    assert report["pairs"] == 300 and held["pairs"] == 60
    assert held["calibrated"]["median_px"] < 0.1 < 1.0 < held["ideal_camera"]["median_px"]
    assert held["calibrated"]["median_m"] == pytest.approx(held["calibrated"]["median_px"] / PX_PER_M, abs=1e-4)
    got_fwd, _ = calibration.view(col, row)
    assert (got_fwd - fwd).abs().median() < 0.1
    _, no_holdout = fit_with_holdout(pairs, PX_PER_M, 2, 24, 16, 0.0, seed=0)
    assert "held_out" not in no_holdout
    with pytest.raises(DockbotError, match=r"holdout_share must be in \[0, 1\)"):
        fit_with_holdout(pairs, PX_PER_M, 2, 24, 16, 1.0, seed=0)


def test_the_calibration_carries_the_margin_its_frames_near_the_window_need(capsys):
    from dockbot.world.docking import docked_in_view

    generator = torch.Generator().manual_seed(1)
    fwd = torch.cat([16 * torch.rand(300, generator=generator), 3 * torch.rand(100, generator=generator)])
    lat = torch.cat([24 * torch.rand(300, generator=generator) - 12, 4 * torch.rand(100, generator=generator) - 2])
    near = fwd < 3.0  # the eye reads targets near the gripper 0.4 px short, which a degree-1 map cannot fit
    pairs = {"col": 12 - lat, "row": 16 - fwd + 0.4 * near, "fwd_m": fwd / PX_PER_M, "lat_m": lat / PX_PER_M}
    calibration, report = fit_with_holdout(pairs, PX_PER_M, 1, 24, 16, 0.2, seed=0)
    margin = report["dock_margin"]["margin_px"]
    assert margin == calibration.dock_margin and 0.05 < margin < 0.5
    outside = (fwd >= WORLD.dock_max_fwd) | (lat.abs() >= WORLD.dock_max_abs_lat)
    read_fwd, read_lat = calibration.view(pairs["col"], pairs["row"])
    assert not (outside & docked_in_view(WORLD, read_fwd, read_lat, torch.zeros(400), margin)).any()
    assert (outside & docked_in_view(WORLD, read_fwd, read_lat, torch.zeros(400), 0.0)).any()  # without it: some
    assert report["dock_margin"]["frames_near_window"] >= 10 and "warning" not in capsys.readouterr().err
    few = {key: value[:300] for key, value in pairs.items()}  # the uniform frames alone: few near the window
    _, report = fit_with_holdout(few, PX_PER_M, 1, 24, 16, 0.2, seed=0)
    assert report["dock_margin"]["frames_near_window"] < 10 and "only" in capsys.readouterr().err


def test_truth_file_errors_name_the_problem(tmp_path):
    with pytest.raises(DockbotError, match="does not exist"):
        read_truth(tmp_path / "none.csv")
    with pytest.raises(DockbotError, match="lacks the column"):
        read_truth(write_truth(tmp_path / "a.csv", [("a", "1")], header=("name", "fwd_m")))
    with pytest.raises(DockbotError, match="line 3: fwd_m and lat_m must be numbers"):
        read_truth(write_truth(tmp_path / "b.csv", [("a", "0.1", "0"), ("b", "far", "0")]))
    with pytest.raises(DockbotError, match="must be finite"):
        read_truth(write_truth(tmp_path / "c.csv", [("a", "nan", "0")]))
    with pytest.raises(DockbotError, match="'a' is measured twice"):
        read_truth(write_truth(tmp_path / "d.csv", [("a", "0.1", "0"), ("a", "0.2", "0")]))
    with pytest.raises(DockbotError, match="has no rows"):
        read_truth(write_truth(tmp_path / "e.csv", []))
    assert read_truth(write_truth(tmp_path / "f.csv", [("a", "0.1", "-0.02")])) == {"a": (0.1, -0.02)}


def test_truth_header_as_the_docs_write_it_or_a_spreadsheet_saves_it(tmp_path):
    spaced = tmp_path / "spaced.csv"
    spaced.write_text("name, fwd_m, lat_m\na, 0.1, -0.02\n")
    excel = tmp_path / "excel.csv"
    excel.write_bytes("name,fwd_m,lat_m\r\na,0.1,-0.02\r\n".encode("utf-8-sig"))  # with a byte-order mark
    assert read_truth(spaced) == read_truth(excel) == {"a": (0.1, -0.02)}
    with pytest.raises(DockbotError, match="it has name, fwd, lat"):
        read_truth(write_truth(tmp_path / "cm.csv", [("a", "1", "2")], header=("name", "fwd", "lat")))


def test_mirrored_or_wrongly_scaled_truth_is_refused():
    generator = torch.Generator().manual_seed(1)
    col, row = 24 * torch.rand(100, generator=generator), 16 * torch.rand(100, generator=generator)
    fwd, lat = (16 - row) / PX_PER_M, (12 - col) / PX_PER_M
    check_truth_against_readings({"col": col, "row": row, "fwd_m": fwd, "lat_m": lat}, PX_PER_M, 24, 16)
    with pytest.raises(DockbotError, match="lat_m shrinks where the eye sees the orange further left: is it mirrored"):
        check_truth_against_readings({"col": col, "row": row, "fwd_m": fwd, "lat_m": -lat}, PX_PER_M, 24, 16)
    with pytest.raises(DockbotError, match="fwd_m shrinks where the eye sees the orange further ahead"):
        check_truth_against_readings({"col": col, "row": row, "fwd_m": 0.2 - fwd, "lat_m": lat}, PX_PER_M, 24, 16)
    with pytest.raises(DockbotError, match="span 1e\\+02 times .* are fwd_m and lat_m in metres"):  # centimetres
        check_truth_against_readings({"col": col, "row": row, "fwd_m": fwd * 100, "lat_m": lat * 100}, PX_PER_M,
                                     24, 16)  # fmt: skip


def test_the_eye_sees_the_frames_cropped_as_the_robot_crops_them(where_run, tmp_path):
    folder, _ = tilted_frames(tmp_path / "frames", 20, seed=2)
    padded = tmp_path / "padded"
    padded.mkdir()
    for path in sorted(folder.iterdir()):  # 8 grey columns on the left: a quarter of the 32 of each frame
        frame = cv2.imread(str(path))
        cv2.imwrite(str(padded / path.name), np.concatenate([np.full((16, 8, 3), 128, np.uint8), frame], 1))
    eye = load_eye(where_run)
    locate_source(eye, str(folder), tmp_path / "plain.csv")
    locate_source(eye, str(padded), tmp_path / "cropped.csv", crop=FrameCrop(left=0.25))
    assert (tmp_path / "plain.csv").read_text() == (tmp_path / "cropped.csv").read_text()


def test_pairing_counts_frames_not_seen_and_names_not_in_the_source(tmp_path):
    locations = tmp_path / "locations.csv"
    write_truth(locations, [("a", 1, "3.0", "4.0", "0.9"), ("b", 0, "", "", "0.1"), ("c", 1, "5", "6", "0.8")],
                header=("name", "found", "col", "row", "strength"))  # fmt: skip
    pairs, counts = pair_sightings(locations, {"a": (0.1, 0.0), "b": (0.2, 0.0), "z": (0.3, 0.0)})
    assert counts == {"frames": 3, "measured": 2, "measured_not_seen": 1, "measured_not_in_source": 1}
    assert pairs["col"].tolist() == [3.0] and pairs["fwd_m"].tolist() == pytest.approx([0.1])
    with pytest.raises(DockbotError, match="no frame of the source is named in the truth file"):
        pair_sightings(locations, {"frame1.png": (0.1, 0.0)})
    with pytest.raises(DockbotError, match="found the orange in none of the 1 measured frames"):
        pair_sightings(locations, {"b": (0.1, 0.0)})
    write_truth(locations, [("a", 1, "3", "4", "0.9"), ("a", 1, "5", "6", "0.8")],
                header=("name", "found", "col", "row", "strength"))  # fmt: skip
    with pytest.raises(DockbotError, match="names 1 frame.* as others are named \\(e.g. 'a'\\)"):
        pair_sightings(locations, {"a": (0.1, 0.0)})


def test_module_fits_a_tilted_camera_and_writes_a_calibration_robots_load(where_run, tmp_path):
    folder, rows = tilted_frames(tmp_path / "frames", 400, seed=0)
    truth = write_truth(tmp_path / "truth.csv", rows)
    run = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "dockbot.calibrate", f"checkpoint={where_run}", f"source={folder}",
               f"truth={truth}", f"hydra.run.dir={run}"]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads((run / "calibration_report.json").read_text())
    held = report["held_out"]
    assert report["measured"] == len(rows) and report["pairs"] > 0.9 * len(rows)
    # The ideal camera misreads the tilted frames; the fit, on frames it was not fitted on, by less than half.
    assert held["calibrated"]["p95_px"] < 0.5 * held["ideal_camera"]["p95_px"]
    assert "calibrate: fitted on" in result.stdout
    calibration = ReadoutCalibration.load(run / "calibration.json", 24, 16)
    assert calibration.degree == 2
    bad = [*command[:5], f"truth={tmp_path / 'missing.csv'}", f"hydra.run.dir={tmp_path / 'x'}"]
    result = subprocess.run(bad, capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr and "does not exist" in result.stderr


@pytest.mark.slow
@pytest.mark.parametrize(
    ("override", "said"),
    [
        ("field_width_m=wide", "error: field_width_m must be a number, got 'wide'"),
        ("field_width_m=inf", "error: field_width_m must be a finite number, got inf"),
        ("holdout_share=some", "error: holdout_share must be a number, got 'some'"),
        ("degree=2.7", "error: degree must be a whole number of at least 0, got 2.7"),
        ("truth=LATIN1", "is not UTF-8 text"),
        (None, "error: truth must be given: add truth=... to the command line"),
    ],
)
def test_bad_calibrate_options_are_one_line_and_exit_2(where_run, tmp_path, override, said):
    folder, rows = tilted_frames(tmp_path / "frames", 3, seed=0)
    truth = write_truth(tmp_path / "truth.csv", rows)
    latin = tmp_path / "latin.csv"
    latin.write_bytes("name,fwd_m,lat_m\nbl\xe9,1,0\n".encode("latin-1"))
    extra = [] if override is None else [override.replace("LATIN1", str(latin))]
    if override is not None and not override.startswith("truth="):
        extra.append(f"truth={truth}")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "dockbot.calibrate", f"checkpoint={where_run}", f"source={folder}", *extra,
               f"hydra.run.dir={tmp_path / 'run'}"]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert said in result.stderr and len(result.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("change", "said"),
    [
        ({"coefficients": [[0.0, 0.0]] * 6}, "does not lay the visual field out as a floor"),
        ({"coefficients": [[1e30, 1e30]] * 6}, "beyond 240 px"),
        ({"degree": 2.7}, "degree must be a whole number"),
    ],
)
def test_a_calibration_that_is_no_floor_is_refused(tmp_path, change, said):
    good = tmp_path / "good.json"
    ReadoutCalibration(2, torch.tensor([[8.0, 0.0], [-8.0, 0.0], [0.0, -12.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]),
                       24, 16, 0.1).save(good)  # fmt: skip
    assert ReadoutCalibration.load(good, 24, 16).degree == 2  # the ideal camera's map, written as degree 2
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**json.loads(good.read_text()), **change}))
    with pytest.raises(DockbotError, match=said):
        ReadoutCalibration.load(bad, 24, 16)
