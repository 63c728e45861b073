"""Run trained dockbot networks: ``python deploy.py robot=sim [checkpoint=PATH] [episodes=N]`` (see README)."""

import hydra
from omegaconf import DictConfig

from dockbot.tasks import deploy


@hydra.main(version_base="1.3", config_path="conf", config_name="deploy")
def main(cfg: DictConfig) -> float:
    """Compose the config and hand it to :func:`dockbot.tasks.deploy`."""
    return deploy(cfg)


if __name__ == "__main__":
    main()
