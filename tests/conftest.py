"""Shared fixtures: Hydra-composed configs with tiny budgets, tiny trained runs, RNG isolation."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

from dockbot.conf import CONFIG_DIR
from dockbot.phases.options import TrainOptions
from dockbot.robots.options import DeployOptions

ROOT = Path(__file__).resolve().parents[1]
TINY = [
    "phase=rl",
    "rl.learner.num_robots=8",
    "rl.budget.env_steps=4000",
    "rl.budget.trials=null",
    "phase.log_every_env_steps=1000",
    "phase.figure_every_env_steps=2000",
    "phase.checkpoint_every_env_steps=2000",
    "phase.eval.episodes=20",
    "phase.eval.top_views=1",
]
VISION_TINY = [
    "phase=vision",
    "vision.data.short_side=64",
    "vision.data.eval_crops=100",
    "vision.preprocess.fit_crops=500",
    "vision.network.sheet_rows=6",
    "vision.network.sheet_cols=6",
    "vision.training.steps=300",
    "vision.training.batch_size=50",
    "vision.training.pool_crops=2000",
    "phase.log_every_steps=50",
    "phase.figure_every_steps=150",
    "phase.checkpoint_every_steps=150",
]

# Tiny where runs train on plain crops: the hand-made what area of pixel_vision_run is a pixel-wise orange
# detector, which a red disc of the default scene mix would fool (tests/test_scenes.py tests the mix). They
# read it directly (the one-layer eye); tests/test_hierarchy.py trains the deep eye, and so does ALL_TINY.
ONE_LAYER = "where.network.what_input=drive"
WHERE_TINY = [
    "phase=where",
    "where=plain",
    ONE_LAYER,
    "where.training.steps=200",
    "where.training.batch_size=50",
    "where.training.validation_crops=100",
    "where.training.pool_scenes=3000",  # two chunks, so two processes can draw the pool
    "where.hierarchy.steps=60",
    "where.hierarchy.channels=[4,4]",
    "where.readout.calibration_crops=200",
    "phase.log_every_steps=50",
    "phase.figure_every_steps=100",
    "phase.checkpoint_every_steps=100",
]


def _in_main_job(overrides: list[str], phase: str) -> list[str]:
    """A phase's tiny overrides as the main job takes them: ``phase.<key>`` becomes ``phase.<phase>.<key>``."""
    return [o.replace("phase.", f"phase.{phase}.", 1) if o.startswith("phase.") else o
            for o in overrides if not o.startswith("phase=") and o not in ("where=plain", ONE_LAYER)]  # fmt: skip


# The main job (phase=all) with every phase tiny (the where phase on the default scene mix), one short movie
# and a small calibration.
ALL_TINY = [
    *_in_main_job(VISION_TINY, "vision"),
    *_in_main_job(WHERE_TINY, "where"),
    *_in_main_job(TINY, "rl"),
    "phase.loop.calibration_frames=300",
    "phase.loop.videos=1",
    "phase.loop.top_views=1",
]


def compose_train(*overrides: str, tiny: tuple[str, ...] | list[str] = TINY) -> DictConfig:
    """The train config as ``python train.py`` would compose it, with ``tiny`` budgets and ``overrides``."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose(config_name="train", overrides=[*tiny, *overrides])


def compose_deploy(*overrides: str) -> DeployOptions:
    """The deploy options as ``python deploy.py`` would type them from its config, with ``overrides``."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return DeployOptions.from_config(compose(config_name="deploy", overrides=list(overrides)))


def train_options(*overrides: str, tiny: tuple[str, ...] | list[str] = TINY) -> TrainOptions:
    """The train options as ``python train.py`` would type them from its config (:func:`compose_train`)."""
    return TrainOptions.from_config(compose_train(*overrides, tiny=tiny))


def compose_vision(*overrides: str) -> TrainOptions:
    """The train options of a tiny phase vision run, with ``overrides``."""
    return train_options(*overrides, tiny=VISION_TINY)


ORANGE_PIXEL_VISION = [
    "vision.preprocess.center=none",
    "vision.preprocess.whiten=none",
    "vision.preprocess.contrast=none",
    "vision.network.sheet_rows=16",
    "vision.network.sheet_cols=24",
    "vision.network.threshold=0.05",
]


def orange_pixel_vision(*overrides: str):
    """A hand-made what area: one unit per pixel that fires on orange (red minus blue), no preprocessing.

    Its code carries the orange's location plainly, so the where phase can be tested on its own.
    """

    from dockbot.runtime.vision import VisionConfigs, VisionModel, build_vision

    config = compose_vision(*ORANGE_PIXEL_VISION, *overrides).config
    preprocessor, network, _ = build_vision(VisionConfigs.from_config(config), 0)
    pixels = torch.eye(16 * 24)
    network.w_bu.copy_(torch.cat([pixels, torch.zeros_like(pixels), -pixels], 1))  # channel-major input
    return VisionModel(preprocessor, network, config)


def compose_where(vision_run: Path, *overrides: str) -> TrainOptions:
    """The train options of a tiny phase where run on the tiny vision run, with ``overrides``."""
    return train_options(f"vision_checkpoint={vision_run}", *overrides, tiny=WHERE_TINY)


def tensorboard_tags(run_dir: Path) -> dict[str, list[str]]:
    """The tags a run's ``tensorboard/`` folder holds, by kind (``scalars``, ``images``, ...)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(run_dir / "tensorboard"))
    events.Reload()
    return events.Tags()


def without_first_training_photo(load_photo_sets):
    """A stand-in for ``load_photo_sets`` whose training set lacks its first photo (a resume must refuse it)."""

    def fewer_photos(data):
        split = load_photo_sets(data)
        train = split.train
        return split._replace(train=type(train)(train.photos[1:], train.names[1:], train.crop_rows, train.crop_cols))

    return fewer_photos


def load_script(path: str, name: str):
    """The repository's script at ``path`` (not a module of a package), imported by its path as ``name``."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the class is made
    spec.loader.exec_module(module)
    return module


def run_entry(script: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``train.py`` or ``deploy.py`` in a fresh interpreter, as a user would."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, str(ROOT / script), *args], capture_output=True, text=True, cwd=ROOT, env=env, timeout=300
    )


def require_extra(module: str, extra: str):
    """Import ``module`` of an optional extra: skip without it, except in CI (``.ci/run`` installs it)."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail(f"CI needs {module} (pip install -e '.[{extra}]', as .ci/run does)")
        pytest.skip(f"{module} is not installed: pip install -e '.[{extra}]'")


def interrupt_at_call(monkeypatch, owner: type, method: str, call: int, sig: int = signal.SIGINT) -> None:
    """Make ``owner.method`` raise ``sig`` (SIGINT: as Ctrl-C would) on its ``call``-th call, then carry on."""
    original, calls = getattr(owner, method), []

    def interrupting(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == call:  # the signal arrives in the middle of the run
            signal.raise_signal(sig)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(owner, method, interrupting)


@pytest.fixture(autouse=True)
def _restore_global_rng():
    """Tests must not leak global torch RNG state into each other."""
    state = torch.random.get_rng_state()
    yield
    torch.random.set_rng_state(state)


@pytest.fixture(autouse=True)
def _restore_stop_signals():
    """Nor the stop signals' handlers: a program that ends on one ignores any more (dockbot.signals)."""
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    yield
    for sig, handler in handlers.items():
        signal.signal(sig, handler)


@pytest.fixture(autouse=True)
def _restore_torch_compute():
    """Nor torch's thread count and matrix-product precision, which the entry points set (a run's floats
    depend on both)."""
    threads, precision = torch.get_num_threads(), torch.backends.mkldnn.matmul.fp32_precision
    yield
    torch.set_num_threads(threads)
    torch.backends.mkldnn.matmul.fp32_precision = precision


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory) -> Path:
    """A finished tiny rl run folder (checkpoints, eval.json, TensorBoard events)."""
    from dockbot.phases.rl import train_rl

    run_dir = tmp_path_factory.mktemp("rl_run")
    train_rl(train_options(), run_dir)
    return run_dir


@pytest.fixture(scope="session")
def vision_run(tmp_path_factory) -> Path:
    """A finished tiny vision run folder."""
    from dockbot.phases.vision import train_vision

    run_dir = tmp_path_factory.mktemp("vision_run")
    train_vision(compose_vision(), run_dir)
    return run_dir


@pytest.fixture(scope="session")
def pixel_vision_run(tmp_path_factory) -> Path:
    """A vision run folder whose checkpoint holds :func:`orange_pixel_vision`, on plain grey photos.

    The last of the four photos is held out. On grey the what code is silent except on the orange.
    """
    import cv2
    import numpy as np

    from dockbot.checkpoint import save_checkpoint

    photos = tmp_path_factory.mktemp("plain_photos")
    for i, level in enumerate((60, 100, 140, 90)):
        cv2.imwrite(str(photos / f"grey{i}.png"), np.full((64, 96, 3), level, np.uint8))
    model = orange_pixel_vision(f"vision.data.images_dir={photos}")
    run_dir = tmp_path_factory.mktemp("pixel_vision_run")
    state = {"preprocessor": model.preprocessor.state_dict(), "network": model.network.state_dict()}
    save_checkpoint(run_dir / "checkpoints" / "last.pt", "vision", model.config, state)
    return run_dir


@pytest.fixture(scope="session")
def where_run(tmp_path_factory, pixel_vision_run) -> Path:
    """A finished tiny where run folder, trained on the hand-made what area on plain crops (``where=plain``).

    The hand-made area is a pixel-wise orange detector: a red disc of the default scene mix would fool it.
    """
    from dockbot.phases.where import train_where

    run_dir = tmp_path_factory.mktemp("where_run")
    train_where(compose_where(pixel_vision_run), run_dir)
    return run_dir
