"""Pictures of the eye in a scene it never saw: frames where it succeeds, misses and misplaces the orange.

    python bench/eye_pictures.py --run outputs/all/<run>/where --out docs/images/eye_camera.png
    python bench/eye_pictures.py --run outputs/all/<run>/where --source crops --out docs/images/eye_crops.png

``--source camera`` renders seeded frames of the simulated camera at random poses (target in view) with
the where run's test photo as table and floor (``--contrast``), with ``--distractors`` orange-coloured
objects and red / yellow discs lying around the target (``camera.distractors``); ``crops`` takes seeded
crops of the test photo with an orange composited at a random place (the where phase's orange). It runs
the eye on them and saves one PNG of up to three rows, each ``--per-row`` frames: found within 1 px, missed (no orange
reported), and misplaced by more than 2 px (a row with no such frame is left out).
Each frame is shown beside the eye's relaxed where activity; a green cross marks the true centre and a
red one the eye's reading. Prints how many frames fell in each row.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np
import torch

from dockbot.checkpoint import load_checkpoint
from dockbot.data.orange import OrangeCompositor, OrangeConfig
from dockbot.data.photos import DataConfig, load_photo_sets
from dockbot.figures import save_rgb_png
from dockbot.runtime.calibration import calibration_poses
from dockbot.runtime.eye import load_eye
from dockbot.world.camera import Camera, CameraConfig
from dockbot.world.docking import WorldConfig

ROOT = Path(__file__).resolve().parents[1]

ZOOM = 8


def panel(
    image: torch.Tensor, activity: torch.Tensor, true: tuple[float, float], read: tuple[float, float] | None
) -> np.ndarray:
    """One frame and its where activity side by side, zoomed, with the true (green) and read (red) centres."""
    rgb = (image.permute(1, 2, 0).clamp(0, 1).numpy() * 255).astype(np.uint8)
    level = (activity / max(float(activity.max()), 1e-6)).clamp(0, 1).numpy()
    heat = (np.stack([level] * 3, axis=-1) * 255).astype(np.uint8)
    big = [np.repeat(np.repeat(part, ZOOM, 0), ZOOM, 1).copy() for part in (rgb, heat)]
    for part in big:
        for point, colour in ((true, (0, 255, 0)), (read, (255, 40, 40))):
            if point is not None:
                centre = (int(point[0] * ZOOM), int(point[1] * ZOOM))
                cv2.drawMarker(part, centre, colour, cv2.MARKER_CROSS, 2 * ZOOM, 2)
    gap = np.full((big[0].shape[0], ZOOM, 3), 255, np.uint8)
    return np.concatenate([big[0], gap, big[1]], axis=1)


def main() -> None:
    """Render, see, sort the frames and save the picture."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--run", required=True, help="a where run folder or checkpoint")
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--source", choices=("camera", "crops"), default="camera")
    parser.add_argument("--contrast", type=float, default=1.0, help="the camera's texture contrast")
    parser.add_argument("--distractors", type=int, default=0, help="camera: distractors around the target")
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--per-row", type=int, default=4)
    parser.add_argument("--seed", type=int, default=3)
    args = parser.parse_args()
    payload = load_checkpoint(args.run, "where")
    eye = load_eye(args.run)
    split = load_photo_sets(DataConfig.from_mapping(payload["state"]["vision"]["config"]["vision"]["data"]))
    photo = str(split.paths[split.test.names[0]])
    generator = torch.Generator().manual_seed(args.seed)
    if args.source == "camera":
        world = WorldConfig()
        settings = CameraConfig(table_photo=photo, floor_photo=photo, texture_contrast=args.contrast,
                                distractors=args.distractors)  # fmt: skip
        camera = Camera(settings, world)
        x, y, phi = calibration_poses(world, args.frames, 0.5, generator).unbind(1)
        images = camera.render(x, y, phi, generator)
        col, row = camera.target_position(x, y, phi)
    else:
        orange = OrangeConfig.from_mapping(payload["config"]["where"]["orange"])
        images, oranges = OrangeCompositor(orange)(split.test.crops(args.frames, generator), generator, 0.0)
        col, row = oranges.col, oranges.row
    _, trajectory = eye.relax(images)
    sighting = eye.read(trajectory[-1])
    error = torch.hypot(sighting.col - col, sighting.row - row)
    rows = {"found within 1 px": sighting.found & (error <= 1), "missed": ~sighting.found,
            "misplaced by more than 2 px": sighting.found & (error > 2)}  # fmt: skip
    lines = []
    for name, chosen in rows.items():
        print(f"{name}: {int(chosen.sum())} of {args.frames} frames")
        picks = chosen.nonzero().flatten()[: args.per_row].tolist()
        if not picks:
            continue
        panels = []
        for i in picks:
            read = (float(sighting.col[i]), float(sighting.row[i])) if sighting.found[i] else None
            panels.append(panel(images[i], trajectory[-1][i], (float(col[i]), float(row[i])), read))
        panels += [np.full_like(panels[0], 255)] * (args.per_row - len(panels))
        spaced = [np.pad(p, ((ZOOM, ZOOM), (ZOOM, ZOOM), (0, 0)), constant_values=255) for p in panels]
        lines.append(np.concatenate(spaced, axis=1))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_rgb_png(out, np.concatenate(lines, axis=0), zoom=1)
    camera_scene = f"contrast {args.contrast}, {args.distractors} distractors"
    scene = camera_scene if args.source == "camera" else "composited crops"
    print(f"wrote {out}: rows {[n for n, c in rows.items() if c.any()]}; test photo {split.test.names[0]}, {scene}")


if __name__ == "__main__":
    main()
