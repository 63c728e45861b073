"""Hydra sweep helpers: a callback that keeps every sweep root self-describing.

Hydra's basic sweeper saves the sweep's composed config as ``<sweep dir>/multirun.yaml``; other sweepers,
such as Optuna's, do not. ``conf/hparams_search/*.yaml`` add :class:`SaveMultirunConfig` as a callback so
their sweep roots keep it too.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

MULTIRUN_CONFIG = "multirun.yaml"


class SaveMultirunConfig(Callback):
    """Before any job starts, save the composed config to ``<sweep dir>/multirun.yaml`` unless it is there."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        """Hydra calls this once per sweep, on the machine that launches it."""
        path = Path(config.hydra.sweep.dir) / MULTIRUN_CONFIG
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            OmegaConf.save(config, path)
