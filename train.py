"""Train dockbot: ``python train.py phase=rl [rl=paper] [key=value ...]`` (see README)."""

import hydra
from omegaconf import DictConfig

from dockbot.tasks import train


@hydra.main(version_base="1.3", config_path="conf", config_name="train")
def main(cfg: DictConfig) -> float:
    """Compose the config and hand it to :func:`dockbot.tasks.train`."""
    return train(cfg)


if __name__ == "__main__":
    main()
