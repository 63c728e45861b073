"""Train dockbot: ``python train.py phase=rl [rl=paper] [key=value ...]`` (the same as ``dockbot-train``)."""

from dockbot.cli import train

if __name__ == "__main__":
    train()
