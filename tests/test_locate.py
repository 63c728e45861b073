"""``python -m dockbot.locate``: sources (folder, glob, image, video), the CSV it writes, and bad input."""

import csv
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest
import torch
from conftest import ROOT

from dockbot.data.frames import frames, image_paths
from dockbot.errors import DockbotError
from dockbot.locate import COLUMNS, locate_source
from dockbot.runtime.eye import load_eye


def write_images(folder, count=3, size=(48, 32)):
    folder.mkdir(parents=True, exist_ok=True)
    generator = np.random.default_rng(0)
    for i in range(count):
        cv2.imwrite(str(folder / f"img{i}.png"), generator.integers(0, 255, (size[1], size[0], 3), dtype=np.uint8))
    return folder


def write_video(path, count=4, size=(48, 32)):
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 10, size)
    assert writer.isOpened()
    for i in range(count):
        writer.write(np.full((size[1], size[0], 3), 40 * i, np.uint8))
    writer.release()
    return path


def read_rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_folder_glob_and_single_image_sources(tmp_path):
    folder = write_images(tmp_path / "images")
    (folder / "notes.txt").write_text("not an image")
    assert [p.name for p in image_paths(str(folder))] == ["img0.png", "img1.png", "img2.png"]
    assert [p.name for p in image_paths(str(folder / "img[12].png"))] == ["img1.png", "img2.png"]
    assert [p.name for p in image_paths(str(folder / "img0.png"))] == ["img0.png"]
    name, rgb = next(frames(str(folder)))
    assert name == "img0.png" and rgb.shape == (32, 48, 3) and rgb.dtype == np.uint8


def test_a_glob_skips_files_that_are_not_images(tmp_path):
    folder = write_images(tmp_path / "images", count=2)
    (folder / "notes.txt").write_text("not an image")
    (folder / "UPPER.PNG").write_bytes((folder / "img0.png").read_bytes())
    assert [p.name for p in image_paths(str(folder / "*"))] == ["UPPER.PNG", "img0.png", "img1.png"]


def test_locate_reports_input_pixels_of_a_large_image(where_run, tmp_path):
    from dockbot.data.orange import Oranges, hsv_to_rgb, paint_orange

    one = torch.ones(1)
    orange = Oranges(torch.tensor([125.0]), torch.tensor([112.5]), torch.tensor([20.0]), hsv_to_rgb(30 * one, one, one),
                     torch.zeros(1), torch.zeros(1), torch.tensor([True]))  # fmt: skip
    big = paint_orange(torch.full((1, 3, 160, 240), 0.4), orange, shading=0.0)[0]  # 10x the eye's input
    folder = tmp_path / "big"
    folder.mkdir()
    cv2.imwrite(str(folder / "big.png"), (big.permute(1, 2, 0).numpy()[:, :, ::-1] * 255).round().astype(np.uint8))
    locate_source(load_eye(where_run), str(folder), tmp_path / "out.csv")
    row = read_rows(tmp_path / "out.csv")[0]
    assert row["found"] == "1"
    assert float(row["col"]) == pytest.approx(12.5, abs=0.3) and float(row["row"]) == pytest.approx(11.25, abs=0.3)


def test_a_failing_source_leaves_no_csv(where_run, tmp_path):
    folder = write_images(tmp_path / "images", count=2)
    (folder / "z_broken.png").write_bytes(b"not a png")
    with pytest.raises(DockbotError, match="z_broken.png"):
        locate_source(load_eye(where_run), str(folder), tmp_path / "out" / "locations.csv", batch_size=1)
    assert list((tmp_path / "out").iterdir()) == []


def test_video_frames_are_named_by_index(tmp_path):
    video = write_video(tmp_path / "clip.mp4")
    assert [name for name, _ in frames(str(video))] == ["0", "1", "2", "3"]


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda d: d, "no images"),
        (lambda d: d / "missing", "source not found"),
        (lambda d: d / "*.png", "no image files match the pattern"),
        (lambda d: (d / "broken.mp4").write_bytes(b"no video") and d / "broken.mp4", "cannot open"),
    ],
)
def test_bad_sources_are_clear_errors(tmp_path, make, message):
    with pytest.raises(DockbotError, match=message):
        list(frames(str(make(tmp_path))))


def test_unreadable_image_is_named(tmp_path):
    folder = write_images(tmp_path / "images", count=1)
    (folder / "broken.jpg").write_bytes(b"\xff\xd8 not really a jpeg")
    with pytest.raises(DockbotError, match="cannot read .*broken.jpg as an image"):
        list(frames(str(folder)))


def test_locate_writes_one_row_per_image(where_run, tmp_path):
    eye = load_eye(where_run)
    folder = write_images(tmp_path / "images", count=5)
    out = tmp_path / "out" / "locations.csv"
    counts = locate_source(eye, str(folder), out, batch_size=2)  # batches of 2, 2 and 1
    rows = read_rows(out)
    assert tuple(rows[0]) == COLUMNS and counts["images"] == 5 and len(rows) == 5
    expected = eye.see(torch.stack([eye.resize(rgb) for _, rgb in frames(str(folder))]))
    for row, found, col, strength in zip(rows, expected.found, expected.col, expected.strength, strict=True):
        assert row["found"] == str(int(found)) and float(row["strength"]) == pytest.approx(float(strength), abs=1e-4)
        assert (row["col"] == "") != bool(found)
        if found:
            assert float(row["col"]) == pytest.approx(float(col), abs=1e-3)


def test_resize_keeps_the_picture(where_run):
    eye = load_eye(where_run)
    rgb = np.zeros((160, 240, 3), np.uint8)
    rgb[:80, :, 0] = 255  # the top half red
    image = eye.resize(rgb)
    assert image.shape == (3, 16, 24) and image[0, :8].min() == 1.0 and image[0, 8:].max() == 0.0


@pytest.mark.slow
def test_module_entry_point_on_a_video(where_run, tmp_path):
    video = write_video(tmp_path / "clip.mp4", count=3)
    run = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "dockbot.locate", f"checkpoint={where_run}", f"source={video}",
               f"hydra.run.dir={run}"]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert result.returncode == 0, result.stderr
    assert [row["name"] for row in read_rows(run / "locations.csv")] == ["0", "1", "2"]
    bad = [*command[:4], f"source={tmp_path / 'nothing'}", f"hydra.run.dir={tmp_path / 'x'}"]
    result = subprocess.run(bad, capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr and "source not found" in result.stderr


def test_a_stop_signal_writes_the_images_seen_so_far(where_run, tmp_path, monkeypatch):
    """Ctrl-C or SIGTERM on a long source: the batch being read is seen and written, and no more."""
    import signal

    from dockbot.signals import Interrupt

    folder = write_images(tmp_path / "images", count=7)
    eye = load_eye(where_run)
    see, calls = type(eye).see, []

    def seeing(self, images):
        calls.append(len(images))
        if len(calls) == 1:
            signal.raise_signal(signal.SIGTERM)
        return see(self, images)

    monkeypatch.setattr(type(eye), "see", seeing)
    with Interrupt() as interrupt:
        counts = locate_source(eye, str(folder), tmp_path / "locations.csv", 3, interrupt=interrupt)
    assert interrupt.signal == signal.SIGTERM and calls == [3] and counts["images"] == 3
    assert len(read_rows(tmp_path / "locations.csv")) == 3


@pytest.mark.slow
def test_a_missing_source_is_one_clear_error(where_run, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "dockbot.locate", f"checkpoint={where_run}", f"hydra.run.dir={tmp_path}"]
    result = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert (
        result.returncode == 2
        and result.stderr.strip() == "error: source must be given: add source=... to the command line"
    )
