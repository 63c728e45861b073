"""Shared fixtures: Hydra-composed configs with tiny budgets, tiny trained runs, RNG isolation."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

ROOT = Path(__file__).resolve().parents[1]
TINY = [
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


def compose_train(*overrides: str, tiny: tuple[str, ...] | list[str] = TINY) -> DictConfig:
    """The train config as ``python train.py`` would compose it, with ``tiny`` budgets and ``overrides``."""
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(config_name="train", overrides=[*tiny, *overrides])


def compose_vision(*overrides: str) -> DictConfig:
    """The train config of a tiny phase vision run, with ``overrides``."""
    return compose_train(*overrides, tiny=VISION_TINY)


def run_entry(script: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``train.py`` or ``deploy.py`` in a fresh interpreter, as a user would."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, str(ROOT / script), *args], capture_output=True, text=True, cwd=ROOT, env=env, timeout=300
    )


@pytest.fixture(autouse=True)
def _restore_global_rng():
    """Tests must not leak global torch RNG state into each other."""
    state = torch.random.get_rng_state()
    yield
    torch.random.set_rng_state(state)


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory) -> Path:
    """A finished tiny rl run folder (checkpoints, eval.json, TensorBoard events)."""
    from dockbot.phases.rl import train_rl

    run_dir = tmp_path_factory.mktemp("rl_run")
    train_rl(compose_train(), run_dir)
    return run_dir


@pytest.fixture(scope="session")
def vision_run(tmp_path_factory) -> Path:
    """A finished tiny vision run folder."""
    from dockbot.phases.vision import train_vision

    run_dir = tmp_path_factory.mktemp("vision_run")
    train_vision(compose_vision(), run_dir)
    return run_dir
