"""Shared fixtures: Hydra-composed configs with tiny budgets, a tiny trained checkpoint, RNG isolation."""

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


def compose_train(*overrides: str) -> DictConfig:
    """The train config as ``python train.py`` would compose it, with tiny budgets and ``overrides``."""
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(config_name="train", overrides=[*TINY, *overrides])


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
