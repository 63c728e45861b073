"""Make the pictures of the README and the docs from a finished main job's run folder.

    OMP_NUM_THREADS=1 python docs/make_figures.py --run outputs/all/<date>_<time>

Everything is drawn from the run's own files with dockbot's plotting and movie code; nothing is trained or
simulated again. It writes into ``docs/images/`` (``--out``):

- ``docking.png`` (the README's picture): the first, middle and last frame of the first movie of the main
  job's closed loop (``loop/<first scene>/movies/episode_0000.mp4``, made by :mod:`dockbot.movies`): each
  frame is the camera image over the where activity the robot acted on, beside the top view so far;
- ``receptive_fields.png`` (Fig. 4a): the recognition fields W^bu of the centre of the what sheet, drawn
  by :func:`dockbot.figures.receptive_field_figure` from ``vision/``'s last checkpoint;
- ``where_fields.png`` (Figs. 4b/c) and ``relaxation.png`` (Fig. 5): the where phase's own figures
  (``where/where_fields.png``, ``where/relaxation.png``, drawn by :func:`dockbot.figures.lateral_field_figure`
  and :func:`dockbot.figures.relaxation_figure` at the end of the phase), copied;
- ``weights.png`` (Fig. 6): W^c and the four W^m, drawn by :func:`dockbot.figures.weight_figure` from
  ``rl/``'s last checkpoint;
- ``top_views.png`` (Fig. 7): the first three episodes of the closed loop in the first scene, from their
  ``paths.csv``, drawn by :func:`dockbot.figures.top_view`.

The eye's pictures ``eye_camera.png`` and ``eye_crops.png`` are made by ``bench/eye_pictures.py`` instead.
"""

from __future__ import annotations

import argparse
import csv
import shutil
from pathlib import Path

import cv2
import numpy as np
import torch

from dockbot.errors import DockbotError
from dockbot.figures import receptive_field_figure, save_grey_png, save_rgb_png, top_view, weight_figure
from dockbot.runtime.policy import load_rl_model
from dockbot.runtime.vision import load_vision_model

IMAGES = Path(__file__).resolve().parent / "images"
GAP = 12  # white pixels between the panels of a composed picture


def write_png(path: Path, bgr: np.ndarray) -> Path:
    """Write a BGR uint8 image as a PNG; a file that cannot be written is an error."""
    if not cv2.imwrite(str(path), bgr):
        raise DockbotError(f"could not write image {path}")
    return path


def movie_frames(path: Path) -> list[np.ndarray]:
    """Every frame of an MP4 file as BGR uint8 arrays."""
    capture = cv2.VideoCapture(str(path))
    frames = []
    try:
        while True:
            ok, frame = capture.read()
            if not ok:
                break
            frames.append(frame)
    finally:
        capture.release()
    if not frames:
        raise DockbotError(f"{path}: no frames could be read")
    return frames


def side_by_side(images: list[np.ndarray], gap: int = GAP) -> np.ndarray:
    """BGR images in a row, top-aligned on white, ``gap`` pixels apart."""
    height = max(image.shape[0] for image in images)
    padded = []
    for image in images:
        padded.append(np.pad(image, ((0, height - image.shape[0]), (0, 0), (0, 0)), constant_values=255))
        padded.append(np.full((height, gap, 3), 255, np.uint8))
    return np.concatenate(padded[:-1], axis=1)


def first_scene(run: Path) -> Path:
    """The first scene folder of the main job's closed loop (``loop/<scene>/``), in the order of summary.json."""
    scenes = sorted(path for path in (run / "loop").glob("*") if (path / "episodes.csv").is_file())
    if not scenes:
        raise DockbotError(f"{run}: no loop/<scene>/episodes.csv; is this a finished main job (python train.py)?")
    return scenes[0]


def docking_picture(run: Path, out: Path) -> Path:
    """The README's picture: first, middle and last frame of the loop's first movie."""
    movies = sorted((first_scene(run) / "movies").glob("episode_*.mp4"))
    if not movies:
        raise DockbotError(f"{first_scene(run)}: no movies (phase.loop.videos=0?)")
    frames = movie_frames(movies[0])
    chosen = [frames[0], frames[len(frames) // 2], frames[-1]]
    return write_png(out / "docking.png", side_by_side(chosen))


def receptive_fields_picture(run: Path, out: Path, rows: int = 4, cols: int = 6) -> Path:
    """Fig. 4a for the ``rows`` x ``cols`` units at the centre of the what sheet."""
    model = load_vision_model(run / "vision")
    sheet_rows, sheet_cols = model.network.sheet
    top, left = (sheet_rows - rows) // 2, (sheet_cols - cols) // 2
    units = [r * sheet_cols + c for r in range(top, top + rows) for c in range(left, left + cols)]
    fields = model.receptive_fields()[torch.tensor(units)]
    return save_rgb_png(out / "receptive_fields.png", receptive_field_figure(fields, (rows, cols)), zoom=3)


def weights_picture(run: Path, out: Path) -> Path:
    """Fig. 6: the critic's and the four motor units' weights, one 24x16 field per heading cell."""
    model = load_rl_model(run / "rl")
    return save_grey_png(out / "weights.png", weight_figure(model.network.weight, model.encoder.shape), zoom=3)


def read_paths(path: Path, episodes: int) -> list[np.ndarray]:
    """The poses ``(T, 3)`` (x, y, phi) of the first ``episodes`` episodes in a ``paths.csv``."""
    poses: dict[int, list] = {}
    with path.open(newline="") as handle:
        for row in csv.DictReader(handle):
            episode = int(row["episode"])
            if episode >= episodes:
                break  # the rows come episode after episode
            poses.setdefault(episode, []).append((float(row["x"]), float(row["y"]), float(row["phi"])))
    return [np.asarray(rows) for _, rows in sorted(poses.items())]


def top_views_picture(run: Path, out: Path, episodes: int = 3) -> Path:
    """Fig. 7: the first ``episodes`` episodes of the loop's first scene from above."""
    scene = first_scene(run)
    model = load_rl_model(run / "rl")
    paths = read_paths(scene / "paths.csv", episodes) if (scene / "paths.csv").is_file() else []
    if not paths:
        raise DockbotError(f"{scene}: no paths.csv with episodes in it")
    return write_png(out / "top_views.png", side_by_side([top_view(model.world, poses) for poses in paths]))


def copy_figure(run: Path, name: str, out: Path) -> Path:
    """Copy one of the run's own figures (e.g. ``where/relaxation.png``) into ``out``."""
    source = run / name
    if not source.is_file():
        raise DockbotError(f"{source}: not found")
    return Path(shutil.copyfile(source, out / source.name))


def make_figures(run: Path, out: Path = IMAGES) -> list[Path]:
    """Every picture listed in the module docstring, from the main job's run folder ``run``."""
    out.mkdir(parents=True, exist_ok=True)
    return [
        docking_picture(run, out),
        receptive_fields_picture(run, out),
        copy_figure(run, "where/where_fields.png", out),
        copy_figure(run, "where/relaxation.png", out),
        weights_picture(run, out),
        top_views_picture(run, out),
    ]


def main() -> None:
    """Parse the command line and make the pictures."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--run", required=True, type=Path, help="a finished main job's folder (outputs/all/<run>)")
    parser.add_argument("--out", type=Path, default=IMAGES, help="where the PNGs go (default: docs/images)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    for path in make_figures(args.run, args.out):
        print(path)


if __name__ == "__main__":
    main()
