"""Natural photographs and random camera-sized RGB crops of them.

The default photos are files that installed wheels ship (nothing is downloaded): four colour photos of
scikit-image's ``skimage/data`` (public domain or CC0) and scikit-learn's ``china.jpg`` and
``flower.jpg`` (CC BY 2.0, see the README). ``images_dir`` names a folder of the user's own photos.
Every problem with a photo is one :class:`DockbotError` naming the file.

The photos are split three ways (:func:`load_photo_sets`): the phases train on ``train``; the where phase
chooses its decisions (the "no orange" threshold) on ``validation``; every figure of the eye is measured
on ``test`` (``vision.data.holdout``), which no phase trains or chooses anything on.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import cv2
import numpy as np
import torch

from dockbot.config import build_section
from dockbot.errors import DockbotError

# (package, path inside it) of the bundled colour photos of natural scenes.
BUNDLED_PHOTOS: tuple[tuple[str, str], ...] = (
    ("skimage", "data/astronaut.png"),
    ("skimage", "data/chelsea.png"),
    ("skimage", "data/coffee.png"),
    ("skimage", "data/rocket.jpg"),
    ("sklearn", "datasets/images/china.jpg"),
    ("sklearn", "datasets/images/flower.jpg"),
)
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")
MIN_PHOTOS = 3  # one each to train on, to validate the eye's decisions on, and to test on


@dataclass(frozen=True)
class DataConfig:
    """``vision.data``: where the photos come from, how they are scaled, cropped and split."""

    images_dir: str | None = None  # null: the bundled photos
    short_side: int | None = 128  # rescale each photo so its shorter side has this many pixels (null: as is)
    crop_rows: int = 16
    crop_cols: int = 24
    holdout: list | None = None  # test photos, held out of everything (null: the last photo listed)
    validation: list | None = None  # photos that choose the eye's decisions (null: the last listed of the rest)
    eval_crops: int = 2000  # held-out crops that the end-of-run evaluation uses
    eval_seed: int = 54321

    @classmethod
    def from_mapping(cls, values: Any) -> DataConfig:
        """Build from ``vision.data``, checking the sizes."""
        values = dict(values)
        for key in ("holdout", "validation"):
            names = values.get(key)
            if isinstance(names, str):  # holdout=flower.jpg on the command line means one name
                values[key] = [names]
            elif names is not None and not isinstance(names, int | float | bool):
                values[key] = [str(name) for name in names]
        data = build_section(cls, values, "vision.data")
        if data.crop_rows < 2 or data.crop_cols < 2:
            raise DockbotError(f"vision.data crops must be at least 2x2 pixels, got {data.crop_rows}x{data.crop_cols}")
        if data.short_side is not None and data.short_side < min(data.crop_rows, data.crop_cols):
            raise DockbotError(f"vision.data.short_side={data.short_side} is smaller than a crop")
        if data.eval_crops < 1:
            raise DockbotError(f"vision.data.eval_crops must be at least 1, got {data.eval_crops}")
        return data


def bundled_photo_paths() -> list[Path]:
    """The bundled photos' files inside the installed packages (no import of the packages needed)."""
    paths = []
    for package, relative in BUNDLED_PHOTOS:
        spec = importlib.util.find_spec(package)
        if spec is None or not spec.submodule_search_locations:
            raise DockbotError(f"the bundled photos need the package {package!r}; install dockbot's dependencies")
        path = Path(next(iter(spec.submodule_search_locations))) / relative
        if not path.is_file():
            raise DockbotError(f"bundled photo {path} is missing from the installed {package}")
        paths.append(path)
    return paths


def folder_photo_paths(folder: str | Path) -> list[Path]:
    """The png/jpg photos directly inside ``folder``, sorted by name (so the listing is reproducible)."""
    folder = Path(folder).expanduser()
    if not folder.is_dir():
        raise DockbotError(f"vision.data.images_dir is not a folder: {folder}")
    paths = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES)
    if not paths:
        raise DockbotError(f"no photos (png/jpg) in {folder}")
    return paths


def load_photo(path: str | Path, short_side: int | None = None) -> torch.Tensor:
    """One photo as float RGB in [0, 1], ``(3, H, W)``, rescaled so its shorter side is ``short_side``."""
    path = Path(path)
    # Decoding from memory refuses a cut-off JPEG, which cv2.imread would return as a partly grey picture.
    # Grey photos come back as three equal channels, 16-bit ones as 8-bit; an alpha channel is ignored.
    data = np.fromfile(path, dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if image is None:
        raise DockbotError(f"cannot read {path} as an image (not an image, or a truncated or corrupt file)")
    if short_side is not None:
        scale = short_side / min(image.shape[:2])
        size = (max(round(image.shape[1] * scale), 1), max(round(image.shape[0] * scale), 1))
        image = cv2.resize(image, size, interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR)
    rgb = np.ascontiguousarray(image[:, :, ::-1], dtype=np.float32) / 255.0
    return torch.from_numpy(rgb).permute(2, 0, 1).contiguous()


class PhotoSet:
    """Loaded photos from which random ``(3, crop_rows, crop_cols)`` crops are drawn."""

    def __init__(self, photos: list[torch.Tensor], names: list[str], crop_rows: int, crop_cols: int) -> None:
        if not photos:
            raise DockbotError("no photos to crop from")
        for photo, name in zip(photos, names, strict=True):
            if photo.shape[1] < crop_rows or photo.shape[2] < crop_cols:
                raise DockbotError(f"photo {name} ({photo.shape[2]}x{photo.shape[1]} px after rescaling) is "
                                   f"smaller than a {crop_cols}x{crop_rows} crop")  # fmt: skip
        self.photos, self.names = photos, names
        self.crop_rows, self.crop_cols = crop_rows, crop_cols
        # Crops are drawn uniformly over all positions of all photos, so a big photo is seen more often.
        positions = torch.tensor([(p.shape[1] - crop_rows + 1) * (p.shape[2] - crop_cols + 1) for p in photos])
        self._weights = positions.double() / positions.sum()

    def __len__(self) -> int:
        return len(self.photos)

    def crops(self, count: int, generator: torch.Generator) -> torch.Tensor:
        """``count`` random crops, ``(count, 3, crop_rows, crop_cols)``, drawn with ``generator``."""
        which = torch.multinomial(self._weights, count, replacement=True, generator=generator)
        out = torch.empty(count, 3, self.crop_rows, self.crop_cols)
        rows = torch.arange(self.crop_rows)[:, None]
        cols = torch.arange(self.crop_cols)[None, :]
        for index in which.unique().tolist():
            picked = (which == index).nonzero().squeeze(1)
            photo = self.photos[index]
            top = torch.randint(photo.shape[1] - self.crop_rows + 1, (len(picked),), generator=generator)
            left = torch.randint(photo.shape[2] - self.crop_cols + 1, (len(picked),), generator=generator)
            flat = (top[:, None, None] + rows) * photo.shape[2] + left[:, None, None] + cols  # (n, R, C)
            out[picked] = photo.flatten(1)[:, flat].permute(1, 0, 2, 3)
        return out


class PhotoSplit(NamedTuple):
    """The three disjoint photo sets of a run (see the module docstring)."""

    train: PhotoSet
    validation: PhotoSet
    test: PhotoSet
    paths: dict[str, Path]  # every photo's file, by name

    def names(self) -> dict[str, list[str]]:
        """The photos of each set, as a phase's summary names them: held out (test), validation, trained on."""
        return {"held_out": self.test.names, "validation": self.validation.names, "trained_on": self.train.names}

    def record(self) -> dict[str, list]:
        """Names and sizes of the photos, so a resumed run (of any phase) can check it crops from the same ones."""
        sets = (("train", self.train), ("validation", self.validation), ("test", self.test))
        return {name: [[n, list(p.shape)] for n, p in zip(s.names, s.photos, strict=True)] for name, s in sets}


def split_names(names: list[str], holdout: list[str] | None, validation: list[str] | None,
                source: str = "the photos") -> tuple[list[str], list[str], list[str]]:  # fmt: skip
    """``(train, validation, test)`` names; defaults: test the last listed, validation the last of the rest."""
    if len(names) < MIN_PHOTOS:
        raise DockbotError(f"vision.data needs at least {MIN_PHOTOS} photos (to train on, to validate the eye's "
                           f"decisions on, to test on), but {source} has {len(names)}: {names}")  # fmt: skip
    test = list(holdout) if holdout is not None else [names[-1]]
    rest = [n for n in names if n not in test]
    valid = list(validation) if validation is not None else rest[-1:]
    for key, chosen in (("holdout", test), ("validation", valid)):
        unknown = sorted(set(chosen) - set(names))
        if unknown:
            raise DockbotError(f"vision.data.{key} names {unknown}, which are not among the photos {names}")
        if not chosen:
            raise DockbotError(f"vision.data.{key} names no photo; it needs at least one of {names}")
    both = sorted(set(test) & set(valid))
    if both:
        raise DockbotError(f"vision.data.holdout and vision.data.validation both name {both}; they must differ")
    train = [n for n in names if n not in test and n not in valid]
    if not train:
        raise DockbotError(f"vision.data.holdout and validation take every photo {names}; keep one for training")
    return train, valid, test


def load_photo_sets(data: DataConfig) -> PhotoSplit:
    """The training, validation and test photo sets of ``data`` (bundled photos or ``images_dir``)."""
    paths = bundled_photo_paths() if data.images_dir is None else folder_photo_paths(data.images_dir)
    names = [p.name for p in paths]
    source = "the bundled set" if data.images_dir is None else str(data.images_dir)
    photos = {p.name: load_photo(p, data.short_side) for p in paths}  # every file's problem first
    train, valid, test = split_names(names, data.holdout, data.validation, source)

    def photo_set(chosen: list[str]) -> PhotoSet:
        return PhotoSet([photos[n] for n in chosen], chosen, data.crop_rows, data.crop_cols)

    return PhotoSplit(photo_set(train), photo_set(valid), photo_set(test), {p.name: p for p in paths})
