"""Benchmark phase where: dockbot's eye against an HSV colour threshold and template matching.

    python bench/where.py --run outputs/where/<run>     # a trained where run (default: the newest one)
    python bench/where.py --orange radius=[2.5,3.5]     # another rendering of the orange than in training
    python bench/where.py --at-missed 0.2 0.35          # also each method at fixed missed shares (see below)
    python bench/where.py --cnn-steps 3000              # also a small CNN trained by backprop (see below)

All three methods see the same seeded crops of the held-out photos (half with an orange at a random
place, half without) and the same stressed versions of them:
- clean: as composited;
- distractor: an orange-coloured flat ellipse or box elsewhere in every crop (not an orange: it has no shading
  or highlight and another shape); the eye and the baselines must not report it;
- contrast: the crop's contrast about its mean doubled (clipped to [0, 1]);
- brightness: the whole image times a factor drawn from [0.5, 1.5];
- noise: Gaussian sensor noise, std 0.06, on every pixel.
The baselines are what a user would pick: the HSV threshold takes the orange's hue range from the where
config and reports the centroid of the matching pixels; template matching correlates (normalised) with an
orange rendered at the config's mid values. Each method's "no orange" threshold (eye: its own, chosen
in training on validation scenes; HSV: pixel count; template: peak score) is chosen on clean crops of the
validation photos by the same rule, so no threshold sees the test photos. Localisation errors are over
crops with an orange that the method found. Prints a Markdown table and JSON lines.

``--at-missed`` separates how well a method tells and places oranges from how well its threshold was
chosen: on the clean held-out crops, each method is also measured at the lowest threshold that misses
at most that share of their oranges (fewer where scores tie). That threshold is read off the test
crops, so these rows compare methods at equal missed rates; they are not figures a method reaches on
its own.

``--cnn-steps`` adds a reference that is not dockbot's eye and breaks its rules on purpose: three 3x3
convolution layers (32 channels, ReLU) and a 1x1 read-out, trained by backpropagation (Adam) to output
the where run's own Gaussian targets p^L, on fresh batches of the where run's own training scene mix
(its photos, its ``where.scenes``, its orange). It reads out and decides like the eye. It answers
whether the data are enough to learn an eye that generalises, apart from what local rules and a
linear what->where association can learn from them.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
import torch

from dockbot.checkpoint import load_checkpoint, newest_checkpoint
from dockbot.data.orange import OrangeCompositor, OrangeConfig, Oranges, hsv_to_rgb, paint_orange
from dockbot.data.photos import DataConfig, PhotoSet, load_photo_sets
from dockbot.data.scenes import SceneMix
from dockbot.perception import decode_where
from dockbot.phases.where import choose_threshold, targets
from dockbot.runtime.eye import Eye, WhereConfigs, load_eye
from dockbot.world.docking import WorldConfig

ROOT = Path(__file__).resolve().parents[1]

Detector = Callable[[torch.Tensor], tuple[np.ndarray, np.ndarray, np.ndarray]]  # -> col, row, score


def to_uint8(images: torch.Tensor) -> np.ndarray:
    """``(B, 3, H, W)`` float RGB → ``(B, H, W, 3)`` uint8 RGB."""
    return (images.clamp(0, 1) * 255).round().byte().permute(0, 2, 3, 1).numpy()


def hsv_detector(orange: OrangeConfig) -> Detector:
    """Colour threshold on the orange's hue range (with margin), then the centroid of the matching pixels."""
    low_h, high_h = (orange.hue_deg[0] - 6) / 2, (orange.hue_deg[1] + 6) / 2  # OpenCV hue is degrees / 2
    low = (max(low_h, 0), 255 * orange.saturation[0] * 0.8, 255 * orange.value[0] * orange.shading * 0.8)
    high = (min(high_h, 179), 255, 255)

    def detect(images: torch.Tensor) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        cols, rows, scores = [], [], []
        for rgb in to_uint8(images):
            mask = cv2.inRange(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV), low, high)
            m = cv2.moments(mask, binaryImage=True)
            area = m["m00"]
            cols.append(m["m10"] / area + 0.5 if area else rgb.shape[1] / 2)
            rows.append(m["m01"] / area + 0.5 if area else rgb.shape[0] / 2)
            scores.append(area)
        return np.array(cols), np.array(rows), np.array(scores, dtype=np.float64)

    return detect


def template_detector(orange: OrangeConfig) -> Detector:
    """Normalised cross-correlation with an orange rendered at the config's mid values, sub-pixel peak."""
    radius = sum(orange.radius) / 2
    half = int(np.ceil(radius)) + 1
    size = 2 * half + 1

    def mid(pair: list) -> torch.Tensor:
        return torch.tensor([sum(pair) / 2])

    rgb = hsv_to_rgb(mid(orange.hue_deg), mid(orange.saturation), mid(orange.value))
    template_orange = Oranges(torch.tensor([half + 0.5]), torch.tensor([half + 0.5]), torch.tensor([radius]), rgb,
                              mid(orange.highlight), torch.tensor([np.pi * 1.25]), torch.tensor([True]))  # fmt: skip
    template = to_uint8(paint_orange(torch.full((1, 3, size, size), 0.4), template_orange, orange.shading))[0]

    def detect(images: torch.Tensor) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        cols, rows, scores = [], [], []
        for image in to_uint8(images):
            padded = cv2.copyMakeBorder(image, half, half, half, half, cv2.BORDER_REPLICATE)
            score = cv2.matchTemplate(padded, template, cv2.TM_CCOEFF_NORMED)  # (H, W): centred on each pixel
            score = np.nan_to_num(score, nan=-1.0)
            r, c = np.unravel_index(int(score.argmax()), score.shape)
            dc = _parabola(score[r, c - 1], score[r, c], score[r, c + 1]) if 0 < c < score.shape[1] - 1 else 0.0
            dr = _parabola(score[r - 1, c], score[r, c], score[r + 1, c]) if 0 < r < score.shape[0] - 1 else 0.0
            cols.append(c + 0.5 + dc)
            rows.append(r + 0.5 + dr)
            scores.append(score[r, c])
        return np.array(cols), np.array(rows), np.array(scores, dtype=np.float64)

    return detect


def _parabola(left: float, centre: float, right: float) -> float:
    denominator = left - 2 * centre + right
    return float(np.clip(0.5 * (left - right) / denominator, -0.5, 0.5)) if denominator < 0 else 0.0


def eye_detector(eye: Eye) -> tuple[Detector, Detector]:
    """The eye after the last relaxation step, and after the first (to measure relaxation's gain)."""

    def at(step: int) -> Detector:
        def detect(images: torch.Tensor) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            sighting = eye.read(eye.relax(images)[1][step])
            return sighting.col.numpy(), sighting.row.numpy(), sighting.strength.double().numpy()

        return detect

    return at(-1), at(0)


def cnn_detector(scenes: SceneMix, eye: Eye, sigma: float, steps: int, seed: int, batch: int = 128) -> Detector:
    """A small CNN trained by backprop on ``scenes`` to output p^L, read out and decided like ``eye``.

    p^L: Gaussians of ``sigma`` px on the eye's where area; the reference is in the module docstring.
    """
    with torch.random.fork_rng():  # seeds the initial weights without touching the caller's random state
        torch.manual_seed(seed)
        net = torch.nn.Sequential(
            torch.nn.Conv2d(3, 32, 3, padding=1), torch.nn.ReLU(), torch.nn.Conv2d(32, 32, 3, padding=1),
            torch.nn.ReLU(), torch.nn.Conv2d(32, 32, 3, padding=1), torch.nn.ReLU(), torch.nn.Conv2d(32, 1, 1),
        )  # fmt: skip
    optimiser = torch.optim.Adam(net.parameters(), lr=2e-3)
    generator = torch.Generator().manual_seed(seed)
    shape = eye.associator.where_shape
    for _ in range(steps):
        images, oranges = scenes(batch, generator)
        loss = (net(images)[:, 0] - targets(oranges, shape, sigma)).pow(2).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()

    def detect(images: torch.Tensor) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        with torch.no_grad():
            col, row, strength = decode_where(net(images)[:, 0].clamp_min(0.0), eye.window)
        return col.numpy(), row.numpy(), strength.double().numpy()

    return detect


def distractors(
    images: torch.Tensor, oranges: Oranges, orange: OrangeConfig, generator: torch.Generator
) -> torch.Tensor:
    """An orange-coloured flat ellipse or box in each image, away from the orange (>= 5 px between centres)."""
    batch, _, height, width = images.shape
    col, row = torch.rand(batch, generator=generator) * width, torch.rand(batch, generator=generator) * height
    for _ in range(50):  # redraw those too close to the orange
        close = oranges.present & (torch.hypot(col - oranges.col, row - oranges.row) < 5)
        if not close.any():
            break
        col[close] = torch.rand(int(close.sum()), generator=generator) * width
        row[close] = torch.rand(int(close.sum()), generator=generator) * height
    hue = orange.hue_deg[0] + (orange.hue_deg[1] - orange.hue_deg[0]) * torch.rand(batch, generator=generator)
    rgb = hsv_to_rgb(hue, torch.full((batch,), 0.9), torch.full((batch,), 0.9))
    half_w = 1.5 + 2.5 * torch.rand(batch, generator=generator)
    half_h = 0.8 + 1.2 * torch.rand(batch, generator=generator)
    box = torch.rand(batch, generator=generator) < 0.5
    xs, ys = torch.arange(width) + 0.5, torch.arange(height) + 0.5
    dx = (xs[None, None, :] - col[:, None, None]) / half_w[:, None, None]
    dy = (ys[None, :, None] - row[:, None, None]) / half_h[:, None, None]
    ellipse = (dx**2 + dy**2) <= 1
    rectangle = (dx.abs() <= 1) & (dy.abs() <= 1)
    shape = torch.where(box[:, None, None], rectangle, ellipse).float()[:, None]
    return images * (1 - shape) + rgb[:, :, None, None] * shape


def stress_sets(images: torch.Tensor, oranges: Oranges, orange: OrangeConfig, seed: int) -> dict[str, torch.Tensor]:
    """The clean images and their stressed versions (see the module docstring)."""
    generator = torch.Generator().manual_seed(seed + 99)
    mean = images.mean((1, 2, 3), keepdim=True)
    brightness = 0.5 + torch.rand(len(images), 1, 1, 1, generator=generator)
    return {
        "clean": images,
        "distractor": distractors(images, oranges, orange, generator),
        "contrast": (mean + 2 * (images - mean)).clamp(0, 1),
        "brightness": (images * brightness).clamp(0, 1),
        "noise": (images + 0.06 * torch.randn(images.shape, generator=generator)).clamp(0, 1),
    }


def measure(detect: Detector, threshold: float, images: torch.Tensor, oranges: Oranges) -> dict:
    """Median and 95th-percentile error (px) over found oranges, missed and false rates."""
    return summarise(detect(images), threshold, oranges)


def summarise(detection: tuple[np.ndarray, np.ndarray, np.ndarray], threshold: float, oranges: Oranges) -> dict:
    """:func:`measure`'s figures from a detector's ``(col, row, score)`` at a score threshold."""
    col, row, score = detection
    found = score >= threshold
    present = oranges.present.numpy()
    error = np.hypot(col - oranges.col.numpy(), row - oranges.row.numpy())[present & found]
    return {
        "median_px": round(float(np.median(error)), 3) if len(error) else None,
        "p95_px": round(float(np.quantile(error, 0.95)), 3) if len(error) else None,
        "missed_rate": round(float((present & ~found).sum() / max(present.sum(), 1)), 4),
        "false_rate": round(float((~present & found).sum() / max((~present).sum(), 1)), 4),
    }


def at_missed_shares(detect: Detector, images: torch.Tensor, oranges: Oranges, shares: list[float]) -> list[dict]:
    """:func:`summarise` at the thresholds that miss each share of the oranges in ``images`` (see docstring)."""
    detection = detect(images)
    scores = np.sort(detection[2][oranges.present.numpy()])
    rows = []
    for share in shares:
        missed = min(int(np.floor(share * len(scores))), len(scores) - 1)  # at least one orange stays found
        threshold = float(scores[missed]) if len(scores) else np.inf
        rows.append({"at_missed": share, "threshold": round(threshold, 5), **summarise(detection, threshold, oranges)})
    return rows


def calibrate(detect: Detector, images: torch.Tensor, oranges: Oranges) -> float:
    """The score threshold with the smallest mean of missed and false rates on these (training) images."""
    return choose_threshold(torch.from_numpy(detect(images)[2]), oranges.present)


def crops_with_oranges(photos: PhotoSet, compositor: OrangeCompositor, count: int, seed: int) -> tuple:
    """``count`` seeded crops, half with an orange."""
    generator = torch.Generator().manual_seed(seed)
    return compositor(photos.crops(count, generator), generator, absent_share=0.5)


def main() -> None:
    """Load the where run, calibrate the baselines, measure every method on every set, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--run", help="a where run folder or checkpoint (default: the newest under outputs/)")
    parser.add_argument("--count", type=int, default=2000, help="held-out crops per set (half with an orange)")
    parser.add_argument("--seed", type=int, default=2024)
    parser.add_argument("--orange", action="append", default=[], help="key=value: render the test orange otherwise")
    parser.add_argument(
        "--at-missed",
        type=float,
        nargs="+",
        default=[],
        metavar="SHARE",
        help="also measure each method on the clean crops at the threshold that misses this share",
    )
    parser.add_argument("--cnn-steps", type=int, default=0, help="also train the backprop CNN reference this long")
    args = parser.parse_args()
    if any(not 0.0 <= share < 1.0 for share in args.at_missed):
        parser.error(f"--at-missed takes shares in [0, 1), got {args.at_missed}")
    if args.cnn_steps < 0:
        parser.error(f"--cnn-steps takes a number of steps >= 0, got {args.cnn_steps}")
    path = Path(args.run) if args.run else newest_checkpoint(ROOT / "outputs", "where")
    payload = load_checkpoint(path, "where")
    eye = load_eye(path)
    where = payload["config"]["where"]
    train_orange = OrangeConfig.from_mapping(where["orange"])
    changes = {k: json.loads(v) for k, v in (item.split("=", 1) for item in args.orange)}
    test_orange = OrangeConfig.from_mapping({**train_orange.as_dict(), **changes})
    data = DataConfig.from_mapping(payload["state"]["vision"]["config"]["vision"]["data"])
    split = load_photo_sets(data)
    held_out = split.test
    last, first = eye_detector(eye)
    methods = {"dockbot eye": (last, eye.threshold)}
    calibration = crops_with_oranges(split.validation, OrangeCompositor(train_orange), args.count, args.seed + 1)
    others = {"dockbot eye, first step": first, "HSV threshold": hsv_detector(train_orange),
              "template": template_detector(train_orange)}  # fmt: skip
    if args.cnn_steps:
        configs = WhereConfigs.from_config(payload["config"])
        world = WorldConfig.from_mapping(payload["config"]["world"])
        scenes = SceneMix(configs.scenes, split.train, OrangeCompositor(configs.orange), world)
        others["CNN by backprop (reference)"] = cnn_detector(
            scenes, eye, configs.network.where_sigma, args.cnn_steps, args.seed
        )
    for name, detect in others.items():
        methods[name] = (detect, calibrate(detect, *calibration))
    images, oranges = crops_with_oranges(held_out, OrangeCompositor(test_orange), args.count, args.seed)
    rows = []
    for set_name, stressed in stress_sets(images, oranges, test_orange, args.seed).items():
        for name, (detect, threshold) in methods.items():
            rows.append({"set": set_name, "method": name, **measure(detect, threshold, stressed, oranges)})
            print(json.dumps(rows[-1]), flush=True)
    print(f"\nwhere run {payload['path']}; held-out photos {held_out.names}; {args.count} crops per set, half "
          f"with an orange{'; test orange ' + json.dumps(changes) if changes else ''}\n")  # fmt: skip
    print("| set | method | median px | 95th px | missed | false |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        print(f"| {row['set']} | {row['method']} | {row['median_px']} | {row['p95_px']} | "
              f"{100 * row['missed_rate']:.1f}% | {100 * row['false_rate']:.1f}% |")  # fmt: skip
    if args.at_missed:
        print_at_missed(methods, images, oranges, args.at_missed)


def print_at_missed(methods: dict, images: torch.Tensor, oranges: Oranges, shares: list[float]) -> None:
    """Each method on the clean crops at fixed missed shares, as JSON lines and a Markdown table."""
    rows = []
    for name, (detect, _) in methods.items():
        for row in at_missed_shares(detect, images, oranges, shares):
            rows.append({"set": "clean", "method": name, **row})
            print(json.dumps(rows[-1]), flush=True)
    print("\nAt fixed missed shares (thresholds read off these test crops: a comparison, not a result)\n")
    print("| method | missed | threshold | median px | 95th px | false |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        print(f"| {row['method']} | {100 * row['missed_rate']:.1f}% | {row['threshold']} | {row['median_px']} | "
              f"{row['p95_px']} | {100 * row['false_rate']:.1f}% |")  # fmt: skip


if __name__ == "__main__":
    main()
