"""Calibrate the eye's read-out for a real camera: ``python -m dockbot.calibrate checkpoint=PATH source=... truth=CSV``.

The simulator fits its own calibration (``deploy.py robot=sim perception=vision`` leaves ``calibration.json``);
a real camera, with its own height, tilt and lens, needs frames taken where the orange's place is known.
Photograph it (or record a rosbag2 bag) from places in front of the robot, measure each time where the
orange lay on the floor, and write ``truth.csv``: ``name, fwd_m, lat_m``, one row a frame, named as
``python -m dockbot.locate`` names them. ``fwd_m`` is the orange's distance ahead of the point between the
gripper tips, ``lat_m`` its offset to the robot's left, both in metres; ``field_width_m`` (as
``robot.drive.field_width_m``) turns them into pixels of the visual field.

The program runs the eye on every frame (as ``dockbot.locate``, writing ``locations.csv``), pairs each
sighting with its measured place, fits the map on all but a seeded ``holdout_share`` of the pairs and
measures its floor error on those it was not fitted on, beside the ideal camera's on the same frames.
Then it fits on every pair and writes ``calibration.json`` (for ``robot.calibration``) and
``calibration_report.json`` in the run folder. ``calibration.json`` carries the dock margin measured on the frames
just outside the docking window (``robot.dock_margin=auto`` uses it): measure a dozen or more there.
"""

from __future__ import annotations

import csv
import math
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import hydra
import torch
from omegaconf import DictConfig

from dockbot.checkpoint import newest_checkpoint
from dockbot.config import finite_number, positive_number, required, whole_number
from dockbot.errors import DockbotError
from dockbot.locate import locate_source
from dockbot.outputs import write_json
from dockbot.overrides import check_overrides
from dockbot.robots.messages import FrameCrop
from dockbot.runtime.calibration import (
    CALIBRATION_FILE,
    ReadoutCalibration,
    dock_margin_for,
    floor_errors,
    ideal_readout,
    just_outside,
)
from dockbot.runtime.eye import PHASE, load_eye
from dockbot.signals import Interrupt
from dockbot.tasks import clear_errors, run_dir, set_compute
from dockbot.world.docking import WorldConfig

TRUTH_COLUMNS = ("name", "fwd_m", "lat_m")
REPORT_FILE = "calibration_report.json"
NEAR_FRAMES = 10  # frames just outside the docking window below which the measured dock margin is called weak


def read_truth(path: str | Path) -> dict[str, tuple[float, float]]:
    """``name -> (fwd_m, lat_m)`` from a truth CSV; a missing file, column or number is one clear error."""
    path = Path(path).expanduser()
    if not path.is_file():
        raise DockbotError(f"truth file {path} does not exist (a CSV with columns {', '.join(TRUTH_COLUMNS)})")
    try:
        return _truth_rows(path)
    except UnicodeDecodeError as error:
        raise DockbotError(f"truth file {path} is not UTF-8 text (byte {error.start}: {error.reason}); save it as "
                           "UTF-8 CSV") from None  # fmt: skip


def _truth_rows(path: Path) -> dict[str, tuple[float, float]]:
    truth: dict[str, tuple[float, float]] = {}
    with open(path, newline="", encoding="utf-8-sig") as handle:  # -sig: a spreadsheet's byte-order mark
        reader = csv.DictReader(handle, skipinitialspace=True)
        reader.fieldnames = [field.strip() for field in reader.fieldnames or []]
        missing = [column for column in TRUTH_COLUMNS if column not in reader.fieldnames]
        if missing:
            found = ", ".join(reader.fieldnames) or "none"
            raise DockbotError(f"truth file {path} lacks the column(s) {', '.join(missing)} (it has {found}; "
                               f"it needs {', '.join(TRUTH_COLUMNS)})")  # fmt: skip
        for line, row in enumerate(reader, start=2):
            try:
                place = (float(row["fwd_m"]), float(row["lat_m"]))
            except (TypeError, ValueError):
                raise DockbotError(f"{path}, line {line}: fwd_m and lat_m must be numbers, got "
                                   f"{row['fwd_m']!r}, {row['lat_m']!r}") from None  # fmt: skip
            if not all(math.isfinite(v) for v in place):
                raise DockbotError(f"{path}, line {line}: fwd_m and lat_m must be finite, got {place}")
            if row["name"] in truth:
                raise DockbotError(f"{path}, line {line}: frame {row['name']!r} is measured twice")
            truth[row["name"]] = place
    if not truth:
        raise DockbotError(f"truth file {path} has no rows")
    return truth


def pair_sightings(locations: Path, truth: dict[str, tuple[float, float]]) -> tuple[dict[str, torch.Tensor], dict]:
    """The eye's sightings in ``locations.csv`` joined with the measured places by frame name.

    Returns the pairs (``col``, ``row`` in px of the input; ``fwd_m``, ``lat_m``) of the frames in which the eye
    found the orange, and counts: frames read, measured, measured but not seen, measured but not in the source.
    """
    with open(locations, newline="") as handle:
        rows = list(csv.DictReader(handle))
    names = {row["name"] for row in rows}
    if len(names) < len(rows):
        twice = next(name for name, count in Counter(row["name"] for row in rows).items() if count > 1)
        raise DockbotError(f"the source names {len(rows) - len(names)} frame(s) as others are named (e.g. "
                           f"{twice!r}), so a truth row cannot tell them apart; give each its own name")  # fmt: skip
    seen = [row for row in rows if row["name"] in truth and row["found"] == "1"]
    counts = {"frames": len(rows), "measured": sum(row["name"] in truth for row in rows),
              "measured_not_seen": sum(row["name"] in truth and row["found"] != "1" for row in rows),
              "measured_not_in_source": sum(name not in names for name in truth)}  # fmt: skip
    if not counts["measured"]:
        example = ", ".join(repr(name) for name in list(truth)[:3])
        raise DockbotError(f"no frame of the source is named in the truth file (it names {example}, ...); "
                           "name its rows as python -m dockbot.locate names the frames")  # fmt: skip
    if not seen:
        raise DockbotError(f"the eye found the orange in none of the {counts['measured']} measured frames; "
                           "check the frames (and crop) with python -m dockbot.locate")  # fmt: skip
    pairs = {
        "col": torch.tensor([float(row["col"]) for row in seen]),
        "row": torch.tensor([float(row["row"]) for row in seen]),
        "fwd_m": torch.tensor([truth[row["name"]][0] for row in seen]),
        "lat_m": torch.tensor([truth[row["name"]][1] for row in seen]),
    }
    return pairs, counts


def check_truth_against_readings(pairs: dict[str, torch.Tensor], px_per_m: float, width: int, height: int) -> None:
    """Refuse measured places that cannot be the readings' (mirrored, or in other units than metres).

    A polynomial fit absorbs a mirror or a scale, and its own error would look small; the robot would then
    steer the wrong way. So the measured places must grow with the ideal camera's reading of the frames
    (fwd ahead, lat to the left) and span a range within a factor of 4 of it.
    """
    if len(pairs["col"]) < 3:
        return
    ideal_fwd, ideal_lat = ideal_readout(pairs["col"], pairs["row"], width, height)
    measured = {"fwd_m": (pairs["fwd_m"] * px_per_m, ideal_fwd, "further ahead", "ahead of the gripper tips"),
                "lat_m": (pairs["lat_m"] * px_per_m, ideal_lat, "further left", "to the robot's left")}  # fmt: skip
    for column, (truth, ideal, further, meaning) in measured.items():
        if (
            float(truth.std()) > 0
            and float(ideal.std()) > 0
            and float(torch.corrcoef(torch.stack([truth, ideal]))[0, 1]) <= 0
        ):
            raise DockbotError(f"{column} shrinks where the eye sees the orange {further}: is it mirrored? "
                               f"{column} is positive {meaning}")  # fmt: skip
    spread = float(torch.hypot(pairs["fwd_m"].std(), pairs["lat_m"].std())) * px_per_m
    seen_spread = float(torch.hypot(ideal_fwd.std(), ideal_lat.std()))
    if seen_spread > 0 and not 0.25 < spread / seen_spread < 4:
        raise DockbotError(f"the measured places span {spread / seen_spread:.2g} times the range the eye sees them "
                           f"in: are fwd_m and lat_m in metres, and is field_width_m ({width / px_per_m:g} m) the "
                           "floor width of the camera's field?")  # fmt: skip


def check_holdout_share(share: float) -> None:
    """A share of sightings to hold out must leave some to fit on: [0, 1)."""
    if not 0 <= share < 1:
        raise DockbotError(f"holdout_share must be in [0, 1), got {share}")


def fit_with_holdout(pairs: dict[str, torch.Tensor], px_per_m: float, degree: int, width: int, height: int,
                     holdout_share: float, seed: int) -> tuple[ReadoutCalibration, dict[str, Any]]:  # fmt: skip
    """Fit on all pairs; report the floor error (px and m) of a fit without a seeded held-out share on that share."""
    check_holdout_share(holdout_share)
    col, row = pairs["col"], pairs["row"]
    fwd, lat = pairs["fwd_m"] * px_per_m, pairs["lat_m"] * px_per_m
    calibration = ReadoutCalibration.fit(col, row, fwd, lat, degree, width, height)
    report: dict[str, Any] = {"pairs": len(col), "degree": degree, "px_per_m": px_per_m}
    held = round(holdout_share * len(col))
    if held:
        order = torch.randperm(len(col), generator=torch.Generator().manual_seed(seed))
        test, train = order[:held], order[held:]
        partial = ReadoutCalibration.fit(col[train], row[train], fwd[train], lat[train], degree, width, height)

        def on_held(fwd_read: torch.Tensor, lat_read: torch.Tensor) -> dict[str, float]:
            error = floor_errors(fwd_read, lat_read, fwd[test], lat[test])
            return {**error, **{key.replace("_px", "_m"): round(value / px_per_m, 4) for key, value in error.items()}}

        report["held_out"] = {
            "pairs": held,
            "ideal_camera": on_held(*ideal_readout(col[test], row[test], width, height)),
            "calibrated": on_held(*partial.view(col[test], row[test])),
        }
    report["dock_margin"] = measure_dock_margin(calibration, fwd, lat, col, row, partial if held else None,
                                                test if held else None)  # fmt: skip
    return calibration, report


def measure_dock_margin(calibration: ReadoutCalibration, fwd: torch.Tensor, lat: torch.Tensor, col: torch.Tensor,
                        row: torch.Tensor, partial: ReadoutCalibration | None,
                        test: torch.Tensor | None) -> dict[str, Any]:  # fmt: skip
    """Set ``calibration.dock_margin`` from the measured frames just outside the docking window; a report of it.

    The margin is the largest error toward the window of those frames' readings
    (:func:`~dockbot.runtime.calibration.dock_margin_for`): by the final fit on each of them, and by the fit
    without the held-out frames (``partial``, ``test``) on those. Frames far from the window do not count
    (a driver decides "docked" only near it), so too few near it is said.
    """
    world = WorldConfig()  # the paper's docking window, which every preset shares
    near = just_outside(world, fwd, lat)
    margin = dock_margin_for(world, *calibration.view(col[near], row[near]), fwd[near], lat[near])
    if partial is not None and test is not None:
        held = test[near[test]]
        margin = max(margin, dock_margin_for(world, *partial.view(col[held], row[held]), fwd[held], lat[held]))
    if int(near.sum()) < NEAR_FRAMES:
        print(f"calibrate: warning: only {int(near.sum())} measured frames lie just outside the docking window "
              f"(up to one step beyond it); the dock margin ({margin:.3f} px) rests on them: measure "
              f"{NEAR_FRAMES} or more there", file=sys.stderr)  # fmt: skip
    calibration.dock_margin = margin
    return {"margin_px": margin, "frames_near_window": int(near.sum())}


@clear_errors
def calibrate(cfg: DictConfig) -> dict[str, Any]:
    """The task behind ``python -m dockbot.calibrate``; returns the report it writes."""
    set_compute(cfg)
    source, truth = required(cfg, "source"), read_truth(required(cfg, "truth"))
    field_width_m = positive_number(cfg, "field_width_m", 0.0)
    holdout_share = finite_number(cfg, "holdout_share", 0.0)
    degree, seed = whole_number(cfg, "degree", 0), whole_number(cfg, "seed", 0)
    check_holdout_share(holdout_share)
    crop = FrameCrop.from_mapping(cfg.crop)
    path = cfg.checkpoint or newest_checkpoint(cfg.get("runs_root") or "outputs", PHASE)
    eye = load_eye(path)
    out = run_dir()
    with Interrupt() as interrupt:
        located = locate_source(eye, source, out / "locations.csv", whole_number(cfg, "batch_size", 1),
                                cfg.get("image_topic"), crop, interrupt)  # fmt: skip
    if interrupt.requested:  # a map fitted on part of the frames is not the one asked for
        interrupt.end(f"{interrupt.describe()} after {located['images']} frames; {out / 'locations.csv'} holds "
                      "their sightings, and no calibration was fitted")  # fmt: skip
    pairs, counts = pair_sightings(out / "locations.csv", truth)
    for key, what in (("measured_not_seen", "measured frames in which the eye found no orange"),
                      ("measured_not_in_source", "truth rows that name no frame of the source")):  # fmt: skip
        if counts[key]:
            print(f"calibrate: warning: {counts[key]} {what} (left out)")
    _, height, width = eye.input_shape
    px_per_m = width / field_width_m
    check_truth_against_readings(pairs, px_per_m, width, height)
    calibration, report = fit_with_holdout(pairs, px_per_m, degree, width, height, holdout_share, seed)
    report = {"eye": str(path), "source": source, "images": located["images"], **counts, **report}
    calibration.save(out / CALIBRATION_FILE)
    write_json(out / REPORT_FILE, report)
    held = report.get("held_out")
    summary = (f"; on {held['pairs']} held-out frames the floor error's median is "
               f"{held['calibrated']['median_m']:.3f} m (ideal camera {held['ideal_camera']['median_m']:.3f} m)"
               if held else "")  # fmt: skip
    print(f"calibrate: fitted on {report['pairs']} sightings of {counts['measured']} measured frames{summary}; "
          f"dock margin {calibration.dock_margin:.3f} px; wrote {out / CALIBRATION_FILE} "
          "(robot.calibration=...)")  # fmt: skip
    return report


@hydra.main(version_base="1.3", config_path="conf", config_name="calibrate")
def main(cfg: DictConfig) -> None:
    """Compose the config and hand it to :func:`calibrate`."""
    calibrate(cfg)


def command_line() -> None:
    """``dockbot-calibrate``, ``python -m dockbot.calibrate``: check the command line's overrides, then :func:`main`."""
    check_overrides("calibrate", sys.argv[1:])
    main()


if __name__ == "__main__":
    command_line()
