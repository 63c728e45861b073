"""Calibrating the eye's read-out to the floor: the orange's floor position from where the eye sees it.

The eye reports the orange's position in the image (col, row in px). The chain needs it on the floor,
as ``(fwd, lat)`` in the world's visual field. Without calibration the chain assumes the ideal camera
(straight down, the image the visual field). A :class:`ReadoutCalibration` instead maps the eye's
reading to the floor with a low-degree polynomial fitted by least squares on frames taken at known
poses: it absorbs the eye's systematic errors in the scene it works in (the table above the orange pulls
its reading up) and the camera's geometry (a tilt). In simulation the poses come from the world
(:func:`fit_calibration`); for a real camera, ``python -m dockbot.calibrate`` (:mod:`dockbot.calibrate`) fits
it on frames taken where the orange's place was measured.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from dockbot.errors import DockbotError
from dockbot.outputs import write_json
from dockbot.runtime.eye import Eye
from dockbot.world.camera import Camera
from dockbot.world.docking import Outcome, WorldConfig, classify, target_in_view

CALIBRATION_FILE = "calibration.json"  # what deploy.py robot=sim leaves in its run folder


def polynomial_features(col: torch.Tensor, row: torch.Tensor, degree: int, width: int, height: int) -> torch.Tensor:
    """All monomials col^i row^j with i + j <= degree of image positions scaled to [-1, 1], ``(B, terms)``."""
    c, r = (col - width / 2) / (width / 2), (row - height / 2) / (height / 2)
    terms = [c**i * r ** (total - i) for total in range(degree + 1) for i in range(total + 1)]
    return torch.stack(terms, dim=1)


@dataclass
class ReadoutCalibration:
    """A polynomial map from image positions (col, row) to floor positions (fwd, lat) of one camera."""

    degree: int
    coefficients: torch.Tensor  # (terms, 2): columns fwd, lat
    width: int
    height: int
    dock_margin: float | None = None  # px: the largest read-out error toward the docking window (dock_margin_for)

    @classmethod
    def fit(cls, col: torch.Tensor, row: torch.Tensor, fwd: torch.Tensor, lat: torch.Tensor, degree: int,
            width: int, height: int) -> ReadoutCalibration:  # fmt: skip
        """Least squares on readings (col, row) and the true floor positions (fwd, lat), all ``(N,)``."""
        features = polynomial_features(col.double(), row.double(), degree, width, height)
        if features.shape[0] < 2 * features.shape[1]:
            raise DockbotError(
                f"a degree-{degree} calibration needs at least {2 * features.shape[1]} sightings, "
                f"got {features.shape[0]}"
            )
        target = torch.stack([fwd, lat], dim=1).double()
        solution = torch.linalg.lstsq(features, target).solution
        return cls(degree, solution.float(), width, height)

    def save(self, path: str | Path) -> None:
        """Write it as JSON (``deploy.py robot=sim`` leaves one for ``robot.calibration`` of a real robot)."""
        fields = {"degree": self.degree, "width": self.width, "height": self.height,
                  "coefficients": self.coefficients.tolist(), "dock_margin": self.dock_margin}  # fmt: skip
        write_json(path, fields)

    @classmethod
    def load(cls, path: str | Path, width: int, height: int) -> ReadoutCalibration:
        """Read what :meth:`save` wrote, for a ``width`` x ``height`` field (a :class:`DockbotError` if unfit)."""
        path = Path(path).expanduser()
        try:
            fields = json.loads(path.read_text())
            degree, coefficients = fields["degree"], torch.tensor(fields["coefficients"], dtype=torch.float32)
            if isinstance(degree, bool) or int(degree) != degree:
                raise ValueError(f"degree must be a whole number, got {degree!r}")
            degree = int(degree)
            size = (int(fields["width"]), int(fields["height"]))
            margin = fields.get("dock_margin")  # absent in calibrations written before it was measured
            margin = None if margin is None else float(margin)
        except FileNotFoundError:
            raise DockbotError(f"the read-out calibration {path} does not exist") from None
        except (OSError, ValueError, TypeError, KeyError, RuntimeError) as error:
            raise DockbotError(f"{path} is not a read-out calibration (deploy.py robot=sim writes one as "
                               f"calibration.json): {type(error).__name__}: {error}") from None  # fmt: skip
        terms = (degree + 1) * (degree + 2) // 2
        if degree < 0 or coefficients.shape != (terms, 2) or not bool(torch.isfinite(coefficients).all()):
            raise DockbotError(f"{path}: a degree-{degree} calibration needs {terms} x 2 finite coefficients, "
                               f"got {tuple(coefficients.shape)}")  # fmt: skip
        if size != (width, height):
            raise DockbotError(f"{path} was fitted for a {size[0]}x{size[1]} visual field, the motor units "
                               f"read a {width}x{height} one")  # fmt: skip
        if margin is not None and not (math.isfinite(margin) and margin >= 0):
            raise DockbotError(f"{path}: dock_margin must be a number of at least 0, got {margin}")
        calibration = cls(degree, coefficients, width, height, margin)
        calibration.check_floor_like(path)
        return calibration

    def check_floor_like(self, path: str | Path) -> None:
        """A :class:`DockbotError` unless the map lays the visual field out as a floor before the robot.

        As any camera looking ahead sees it: farther ahead up the image, further left to the image's left,
        and within ten visual fields of the robot. A map of zeros (every reading at the gripper, so every
        decision a stop) or of huge numbers is refused here, not found out by a robot that never docks.
        """
        rows, cols = torch.meshgrid(torch.linspace(0.5, self.height - 0.5, 5), torch.linspace(0.5, self.width - 0.5, 5),
                                    indexing="ij")  # fmt: skip
        fwd, lat = (v.reshape(5, 5) for v in self.view(cols.flatten(), rows.flatten()))
        bound = 10 * max(self.width, self.height)
        if not (bool(torch.isfinite(fwd).all() & torch.isfinite(lat).all())
                and float(fwd.abs().max()) <= bound and float(lat.abs().max()) <= bound):  # fmt: skip
            raise DockbotError(f"{path}: the calibration maps the visual field beyond {bound} px of the robot; "
                               "fit it again (python -m dockbot.calibrate)")  # fmt: skip
        if not (float(fwd[0].mean()) > float(fwd[-1].mean()) and float(lat[:, 0].mean()) > float(lat[:, -1].mean())):
            raise DockbotError(f"{path}: the calibration does not lay the visual field out as a floor ahead (the "
                               "image's top must read farther, its left further left); fit it again "
                               "(python -m dockbot.calibrate)")  # fmt: skip

    def view(self, col: torch.Tensor, row: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The floor positions ``(fwd, lat)`` of readings at image positions (col, row)."""
        features = polynomial_features(col, row, self.degree, self.width, self.height)
        floor = features @ self.coefficients.to(features.dtype)
        return floor[:, 0], floor[:, 1]


def dock_margin_for(world: WorldConfig, fwd_read: torch.Tensor, lat_read: torch.Tensor, fwd: torch.Tensor,
                    lat: torch.Tensor) -> float:  # fmt: skip
    """The largest error toward the docking window of the readings of targets outside it (px, rounded up).

    A target beyond the window's forward bound read short (``fwd - fwd_read``), or beyond its lateral bound
    read nearer the middle (``|lat| - |lat_read|``), moves toward the window by that error. With a margin of
    the largest such error, no such target can be read inside the window by the margin, wherever beyond the
    bound it lies (a target right at the bound needs the whole error). Heading is odometry's, not the eye's.
    """
    beyond_fwd, beyond_lat = fwd >= world.dock_max_fwd, lat.abs() >= world.dock_max_abs_lat
    toward = torch.maximum(torch.where(beyond_fwd, fwd - fwd_read, 0.0),
                           torch.where(beyond_lat, lat.abs() - lat_read.abs(), 0.0))  # fmt: skip
    if not toward.numel():
        return 0.0
    return math.ceil(float(toward.max().clamp_min(0.0)) * 1000) / 1000  # up, to a thousandth of a px


def dock_margin_setting(value: Any, calibration: ReadoutCalibration | None, world: WorldConfig,
                        key: str = "dock_margin") -> float:  # fmt: skip
    """The docking margin a config asks for: a number of px, or ``auto``: the one ``calibration`` measured.

    ``auto`` without a measured margin (the ideal camera, or a calibration written before margins were
    measured) is 0, and says so. A measured margin that leaves no window (an eye that misreads the orange
    near the gripper by more than the window is wide) is capped at 90% of the window's smaller bound, and
    says so: such a robot can hardly ever tell that it has docked.
    """
    if value == "auto":
        if calibration is None or calibration.dock_margin is None:
            print(f"warning: {key}=auto, but no calibration with a measured margin is loaded: docking is "
                  "judged on the bare window (0 px)", file=sys.stderr)  # fmt: skip
            return 0.0
        bound = min(world.dock_max_fwd, world.dock_max_abs_lat)
        if calibration.dock_margin >= bound:
            print(f"warning: {key}=auto: the calibration's dock margin {calibration.dock_margin} px leaves no "
                  f"docking window (its smaller bound is {bound} px): the eye misreads the orange near the "
                  f"gripper by more than that; capped at {0.9 * bound:.3f} px", file=sys.stderr)  # fmt: skip
            return round(0.9 * bound, 3)
        return calibration.dock_margin
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise DockbotError(f"{key} must be auto or a number of px, got {value!r}")
    return float(value)


def approach_poses(world: WorldConfig, count: int, generator: torch.Generator) -> torch.Tensor:
    """Poses ``(count, 3)`` straight on to the table with the target just outside the docking window.

    Where a driver decides whether it has docked: the target up to one forward step beyond the window's
    forward bound, or up to one lateral bound beyond its lateral one. Targets inside the window need no
    margin, so none is drawn there: the frames lie where the margin is decided.
    """
    fwd_max, lat_max = world.dock_max_fwd + world.speed * world.dt, 2 * world.dock_max_abs_lat
    poses = torch.empty(0, 3)
    while poses.shape[0] < count:
        fwd = fwd_max * torch.rand(2 * count, generator=generator)
        lat = lat_max * (2 * torch.rand(2 * count, generator=generator) - 1)
        # At phi = 0 the pose's (x, y) is the target's (fwd, lat).
        poses = torch.cat([poses, torch.stack([fwd, lat, torch.zeros_like(fwd)], dim=1)[just_outside(world, fwd, lat)]])
    return poses[:count]


def just_outside(world: WorldConfig, fwd: torch.Tensor, lat: torch.Tensor) -> torch.Tensor:
    """Targets outside the docking window by up to one forward step beyond its far edge or one bound beside it."""
    outside = (fwd >= world.dock_max_fwd) | (lat.abs() >= world.dock_max_abs_lat)
    return outside & (fwd < world.dock_max_fwd + world.speed * world.dt) & (lat.abs() < 2 * world.dock_max_abs_lat)


def ideal_readout(col: torch.Tensor, row: torch.Tensor, width: int, height: int) -> tuple[torch.Tensor, torch.Tensor]:
    """``(fwd, lat)`` of readings (col, row) for the ideal camera: straight down, the image the visual field."""
    return height - row, width / 2 - col


def floor_errors(fwd_read: torch.Tensor, lat_read: torch.Tensor, fwd: torch.Tensor,
                 lat: torch.Tensor) -> dict[str, float]:  # fmt: skip
    """The median and 95th percentile of the distance between read and true floor positions (px)."""
    error = torch.hypot(fwd_read - fwd, lat_read - lat)
    return {"median_px": round(float(error.median()), 3), "p95_px": round(float(error.quantile(0.95)), 3)}


def calibration_poses(world: WorldConfig, count: int, max_abs_phi: float,
                      generator: torch.Generator) -> torch.Tensor:  # fmt: skip
    """Poses ``(n <= count, 3)`` whose target lies uniformly over the visual field, headings in +-max_abs_phi.

    Poses that hit the table or are already docked are left out (a trial never sees them).
    """
    fwd = world.field_height * torch.rand(count, generator=generator)
    lat = world.half_width * (2 * torch.rand(count, generator=generator) - 1)
    phi = max_abs_phi * (2 * torch.rand(count, generator=generator) - 1)
    # The pose from which the target is seen at (fwd, lat): the inverse rotation of target_in_view.
    x = fwd * torch.cos(phi) - lat * torch.sin(phi)
    y = fwd * torch.sin(phi) + lat * torch.cos(phi)
    keep = classify(world, x, y, phi) == Outcome.RUNNING
    return torch.stack([x, y, phi], dim=1)[keep]


@torch.no_grad()
def fit_calibration(eye: Eye, camera: Camera, frames: int, degree: int, generator: torch.Generator,
                    max_abs_phi: float = 1.0,
                    approach_frames: int = 1000) -> tuple[ReadoutCalibration, dict]:  # fmt: skip
    """Fit the eye's read-out on ``frames`` rendered frames at random poses; return it and a report.

    The report gives the frames used, the share in which the eye saw the orange, and the floor error's
    median and 95th percentile (px) before (ideal camera) and after calibration, on the fitting frames.
    Then ``approach_frames`` more frames, not fitted on, just outside the docking window (:func:`approach_poses`)
    measure the calibration's ``dock_margin`` (:func:`dock_margin_for`; 0 frames: none).
    """
    world = camera.world
    poses = calibration_poses(world, frames, max_abs_phi, generator)
    x, y, phi = poses.unbind(1)
    sighting = eye.see(camera.render(x, y, phi, generator))
    found = sighting.found
    if not bool(found.any()):
        raise DockbotError("calibration: the eye saw the orange in none of the rendered frames")
    fwd, lat = (v[found] for v in target_in_view(x, y, phi))
    col, row = sighting.col[found], sighting.row[found]
    width, height = world.field_width, world.field_height
    calibration = ReadoutCalibration.fit(col, row, fwd, lat, degree, width, height)
    report = {
        "frames": int(poses.shape[0]),
        "seen": round(float(found.float().mean()), 4),
        "degree": degree,
        "ideal_camera": floor_errors(*ideal_readout(col, row, width, height), fwd, lat),
        "calibrated": floor_errors(*calibration.view(col, row), fwd, lat),
    }
    if not all(math.isfinite(v) for v in report["calibrated"].values()):
        raise DockbotError("calibration: the fit is not finite; use fewer terms (a lower degree) or more frames")
    if approach_frames > 0:
        fwd, lat, phi = approach_poses(world, approach_frames, generator).unbind(1)
        sighting = eye.see(camera.render(fwd, lat, phi, generator))
        found = sighting.found
        read = calibration.view(sighting.col[found], sighting.row[found])
        calibration.dock_margin = dock_margin_for(world, *read, fwd[found], lat[found])
        report["dock_margin"] = {"approach_frames": approach_frames, "seen": round(float(found.float().mean()), 4),
                                 "margin_px": calibration.dock_margin}  # fmt: skip
    return calibration, report
