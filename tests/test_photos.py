"""Photos and crops: the bundled photos, the user's folder and every way it can be wrong."""

import socket

import cv2
import numpy as np
import pytest
import torch

from dockbot.data.photos import DataConfig, PhotoSet, bundled_photo_paths, load_photo, load_photo_sets
from dockbot.errors import DockbotError


def test_bundled_photos_load_without_network(monkeypatch):
    def no_network(*args, **kwargs):
        raise AssertionError("tried to use the network")

    monkeypatch.setattr(socket, "socket", no_network)
    monkeypatch.setattr(socket, "create_connection", no_network)
    train, validation, held, _ = load_photo_sets(DataConfig())
    assert len(train) + len(validation) + len(held) == len(bundled_photo_paths()) == 6
    assert held.names == ["flower.jpg"] and validation.names == ["china.jpg"]
    assert not {"flower.jpg", "china.jpg"} & set(train.names)
    for photo in train.photos + validation.photos + held.photos:
        assert photo.shape[0] == 3 and min(photo.shape[1:]) == 128 and photo.min() >= 0 and photo.max() <= 1


def test_crops_are_slices_of_the_photos():
    rows, cols = torch.meshgrid(torch.arange(30.0), torch.arange(40.0), indexing="ij")
    photo = torch.stack([rows, cols, rows * 100 + cols])  # every pixel says where it is
    crops = PhotoSet([photo], ["p"], 16, 24).crops(50, torch.Generator().manual_seed(0))
    assert crops.shape == (50, 3, 16, 24)
    for crop in crops:
        top, left = int(crop[0, 0, 0]), int(crop[1, 0, 0])
        assert torch.equal(crop, photo[:, top : top + 16, left : left + 24])
    tops = {int(c[0, 0, 0]) for c in crops}
    assert len(tops) > 5  # positions vary


def test_crops_are_seeded():
    train = load_photo_sets(DataConfig(short_side=48)).train
    a = train.crops(10, torch.Generator().manual_seed(4))
    b = train.crops(10, torch.Generator().manual_seed(4))
    assert torch.equal(a, b) and not torch.equal(a, train.crops(10, torch.Generator().manual_seed(5)))


def _write(path, height, width):
    cv2.imwrite(str(path), np.random.default_rng(0).integers(0, 255, (height, width, 3), dtype=np.uint8))


def test_own_folder_and_holdout(tmp_path):
    for name in ("b.png", "a.jpg", "c.PNG", "d.png"):
        _write(tmp_path / name, 40, 60)
    (tmp_path / "notes.txt").write_text("not a photo, and not picked up")
    split = load_photo_sets(DataConfig(images_dir=str(tmp_path), short_side=None, holdout=["a.jpg"]))
    assert split.train.names == ["b.png", "c.PNG"] and split.validation.names == ["d.png"]
    assert split.test.names == ["a.jpg"] and split.paths["a.jpg"] == tmp_path / "a.jpg"
    chosen = load_photo_sets(DataConfig(images_dir=str(tmp_path), holdout=["a.jpg"], validation=["b.png"]))
    assert chosen.train.names == ["c.PNG", "d.png"] and chosen.validation.names == ["b.png"]
    assert set(chosen.record()) == {"train", "validation", "test"}
    rgb = load_photo(tmp_path / "b.png")
    bgr = cv2.imread(str(tmp_path / "b.png"))
    assert torch.allclose(rgb[0], torch.from_numpy(bgr[:, :, 2] / 255.0).float())  # channel 0 is red


def test_grey_and_alpha_photos(tmp_path):
    grey = np.random.default_rng(1).integers(0, 255, (30, 40), dtype=np.uint8)
    cv2.imwrite(str(tmp_path / "grey.png"), grey)
    photo = load_photo(tmp_path / "grey.png")
    assert photo.shape == (3, 30, 40) and torch.equal(photo[0], photo[2])
    rgba = np.dstack([np.full((30, 40, 3), 200, np.uint8), np.zeros((30, 40), np.uint8)])
    cv2.imwrite(str(tmp_path / "alpha.png"), rgba)
    assert torch.allclose(load_photo(tmp_path / "alpha.png"), torch.full((3, 30, 40), 200 / 255))


def test_truncated_jpeg(tmp_path):
    cv2.imwrite(str(tmp_path / "whole.jpg"), np.random.default_rng(0).integers(0, 255, (40, 60, 3), dtype=np.uint8))
    data = (tmp_path / "whole.jpg").read_bytes()
    assert load_photo(tmp_path / "whole.jpg").shape == (3, 40, 60)
    for name, kept in (("cut.jpg", len(data) - 2), ("half.jpg", len(data) // 2)):  # cv2.imread half-decodes these
        (tmp_path / name).write_bytes(data[:kept])
        with pytest.raises(DockbotError, match=f"cannot read .*{name} as an image"):
            load_photo(tmp_path / name)


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        (lambda d: None, r"no photos \(png/jpg\) in"),
        (lambda d: (d / "broken.png").write_bytes(b"not an image"), "cannot read"),
        (
            lambda d: [_write(d / f"big{i}.png", 40, 60) for i in range(2)] + [_write(d / "small.png", 10, 12)],
            "small.png",
        ),
    ],
    ids=["empty", "not-an-image", "too-small"],
)
def test_folder_errors_name_the_problem(tmp_path, setup, message):
    setup(tmp_path)
    with pytest.raises(DockbotError, match=message):
        load_photo_sets(DataConfig(images_dir=str(tmp_path), short_side=None))


def test_config_errors(tmp_path):
    with pytest.raises(DockbotError, match="not a folder"):
        load_photo_sets(DataConfig(images_dir=str(tmp_path / "missing")))
    _write(tmp_path / "one.png", 40, 60)
    _write(tmp_path / "two.png", 40, 60)
    with pytest.raises(DockbotError, match=r"at least 3 photos .* has 2"):  # a folder too small to split
        load_photo_sets(DataConfig(images_dir=str(tmp_path)))
    with pytest.raises(DockbotError, match="not among the photos"):
        load_photo_sets(DataConfig(holdout=["nope.png"]))
    with pytest.raises(DockbotError, match="both name"):
        load_photo_sets(DataConfig(holdout=["china.jpg"], validation=["china.jpg"]))
    with pytest.raises(DockbotError, match="keep one for training"):
        names = [p.name for p in bundled_photo_paths()]
        load_photo_sets(DataConfig(holdout=names[:3], validation=names[3:]))
    assert DataConfig.from_mapping({"holdout": "a.jpg"}).holdout == ["a.jpg"]
    with pytest.raises(DockbotError, match="vision.data.holdout must be of type list"):
        DataConfig.from_mapping({"holdout": 3})
    with pytest.raises(DockbotError, match="unknown vision.data key"):
        DataConfig.from_mapping({"imagesdir": "x"})
