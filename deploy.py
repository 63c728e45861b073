"""Run trained dockbot networks: ``python deploy.py robot=sim [checkpoint=PATH]`` (the same as ``dockbot-deploy``)."""

from dockbot.cli import deploy

if __name__ == "__main__":
    deploy()
