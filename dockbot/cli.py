"""dockbot's command lines ``dockbot-train`` and ``dockbot-deploy``, also ``python train.py`` and ``deploy.py``.

Hydra finds the configs inside the package (``dockbot/conf``), so the commands work from any folder and
from an installed wheel; each run writes into its own folder under ``outputs/`` of the working directory.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from dockbot import tasks


@hydra.main(version_base="1.3", config_path="conf", config_name="train")
def train(cfg: DictConfig) -> float:
    """``dockbot-train phase=vision|where|rl|all [key=value ...]``: compose, run :func:`dockbot.tasks.train`."""
    return tasks.train(cfg)


@hydra.main(version_base="1.3", config_path="conf", config_name="deploy")
def deploy(cfg: DictConfig) -> float:
    """``dockbot-deploy robot=sim|video|ros2 [key=value ...]``: compose, run :func:`dockbot.tasks.deploy`."""
    return tasks.deploy(cfg)
