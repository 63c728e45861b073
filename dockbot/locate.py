"""Find the orange in your own images: ``python -m dockbot.locate checkpoint=PATH source=FOLDER|GLOB|VIDEO|BAG``.

Runs the eye of a where checkpoint (what -> where -> relaxation -> read-out) on every image or video
frame, resized to the network's input, and writes ``locations.csv`` in the run folder, one row per image:
``name, found, col, row, strength``. ``col`` and ``row`` are pixels of the network's input (24x16 by
default) from the image's top-left corner (a pixel's centre at +0.5); they are empty when no orange is found.
"""

from __future__ import annotations

import csv
import sys
from contextlib import closing
from pathlib import Path
from typing import Any

import hydra
import torch
from omegaconf import DictConfig

from dockbot.checkpoint import newest_checkpoint
from dockbot.config import required, whole_number
from dockbot.data.frames import frames
from dockbot.outputs import published_text
from dockbot.overrides import check_overrides
from dockbot.robots.messages import FrameCrop
from dockbot.runtime.eye import PHASE, Eye, load_eye
from dockbot.signals import Interrupt
from dockbot.tasks import clear_errors, run_dir, set_compute

COLUMNS = ("name", "found", "col", "row", "strength")


def locate_source(eye: Eye, source: str, csv_path: Path, batch_size: int = 256, image_topic: str | None = None,
                  crop: FrameCrop | None = None, interrupt: Interrupt | None = None) -> dict[str, Any]:  # fmt: skip
    """Write the eye's sighting of every image of ``source`` to ``csv_path``; return counts.

    ``image_topic``: the camera topic of a rosbag2 ``source`` (None: its only one). ``crop``: the part of
    each frame the eye sees, as ``robot.crop`` cuts it on the robot (None: the whole frame).
    ``interrupt``: once it has a stop signal, the batch being read is seen and written, and no more.

    The CSV appears under its name only when complete (:mod:`dockbot.outputs`), so a source that fails
    half-way (an unreadable image) leaves no CSV that looks whole; an interrupted one leaves the images
    seen so far.
    """
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    counts = {"images": 0, "found": 0}
    with published_text(csv_path, newline="") as handle, closing(frames(source, image_topic)) as sources:
        writer = csv.writer(handle)
        writer.writerow(COLUMNS)
        names: list[str] = []
        batch: list[torch.Tensor] = []

        def flush() -> None:
            sighting = eye.see(torch.stack(batch))
            for i, name in enumerate(names):
                found = bool(sighting.found[i])
                place = [f"{float(sighting.col[i]):.3f}", f"{float(sighting.row[i]):.3f}"] if found else ["", ""]
                writer.writerow([name, int(found), *place, f"{float(sighting.strength[i]):.4f}"])
                counts["found"] += found
            counts["images"] += len(names)
            names.clear()
            batch.clear()

        for name, rgb in sources:
            names.append(name)
            batch.append(eye.resize(rgb if crop is None else crop.apply(rgb)))
            if len(batch) == batch_size or (interrupt is not None and interrupt.requested):
                flush()
            if interrupt is not None and interrupt.requested:
                break
        if batch:
            flush()
    return counts


@clear_errors
def locate(cfg: DictConfig) -> float:
    """The task behind ``python -m dockbot.locate``; returns the share of images with an orange found."""
    set_compute(cfg)
    source = required(cfg, "source")
    path = cfg.checkpoint or newest_checkpoint(cfg.get("runs_root") or "outputs", PHASE)
    eye = load_eye(path)
    out = run_dir() / "locations.csv"
    with Interrupt() as interrupt:
        counts = locate_source(eye, source, out, whole_number(cfg, "batch_size", 1),
                               cfg.get("image_topic"), interrupt=interrupt)  # fmt: skip
    print(f"locate: {counts['found']} of {counts['images']} images with an orange; wrote {out}")
    if interrupt.requested:
        interrupt.end(f"{interrupt.describe()} after {counts['images']} images; {out} holds them")
    return counts["found"] / max(counts["images"], 1)


@hydra.main(version_base="1.3", config_path="conf", config_name="locate")
def main(cfg: DictConfig) -> float:
    """Compose the config and hand it to :func:`locate`."""
    return locate(cfg)


def command_line() -> None:
    """``dockbot-locate`` and ``python -m dockbot.locate``: check the command line's overrides, then :func:`main`."""
    check_overrides("locate", sys.argv[1:])
    main()


if __name__ == "__main__":
    command_line()
