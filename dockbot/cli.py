"""dockbot's command lines ``dockbot-train`` and ``dockbot-deploy``, also ``python train.py`` and ``deploy.py``.

Hydra finds the configs inside the package (``dockbot/conf``), so the commands work from any folder and
from an installed wheel; each run writes into its own folder under ``outputs/`` of the working directory.
Two things happen before Hydra starts: a run folder that cannot be created is one clear error (Hydra's
own would be a traceback), and ``resume=<a main job's folder>`` continues the job in that folder instead
of leaving a new, empty one (:func:`resume_in_place`).
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import hydra
from omegaconf import DictConfig

from dockbot import tasks
from dockbot.overrides import MULTIRUN_FLAGS, check_overrides


def _option(argv: list[str], key: str) -> str | None:
    """The value of the last ``key=value`` override in ``argv`` (None: not given)."""
    values = [arg.split("=", 1)[1] for arg in argv if arg.startswith(f"{key}=")]
    return values[-1] if values else None


def folder_problem(folder: str) -> str | None:
    """Why ``folder`` cannot be created and written (None: it can).

    Its nearest existing ancestor must be a folder in which a folder can be made (tried, then removed); a
    path with Hydra interpolations in it (``${now:...}``) is judged by the part before them.
    """
    path = Path(folder.split("${", 1)[0] or ".").expanduser().absolute()
    ancestor = next(candidate for candidate in (path, *path.parents) if candidate.exists())
    if not ancestor.is_dir():
        return f"{ancestor} is not a folder"
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".dockbot-check-", dir=ancestor))
    except OSError as error:
        return f"nothing can be created in {ancestor} ({error.strerror or error})"
    return None


def check_run_folder(argv: list[str], default: str) -> None:
    """Exit with one clear error when the run (or sweep) folder of this command line cannot be created."""
    key = "hydra.sweep.dir" if MULTIRUN_FLAGS & set(argv) else "hydra.run.dir"
    folder = _option(argv, key) or default
    problem = folder_problem(folder)
    if problem is not None:
        print(f"error: the run folder {folder} cannot be created: {problem}; choose another with {key}=...",
              file=sys.stderr)  # fmt: skip
        raise SystemExit(2)


def resume_in_place(argv: list[str]) -> list[str]:
    """``argv``, plus ``hydra.run.dir=<the job folder>`` when it resumes a main job and names no run folder.

    The job continues in its own folder, so Hydra must not make a new one; its ``.hydra/`` record of the
    first command line is kept (``hydra.output_subdir=null``) and its log is appended to.
    """
    from dockbot.main_job import is_job_folder

    resume = _option(argv, "resume")
    if not resume or _option(argv, "hydra.run.dir") or "'" in resume or not is_job_folder(resume):
        return argv
    folder = Path(resume).expanduser().absolute()
    return [*argv, f"hydra.run.dir='{folder}'", "hydra.output_subdir=null"]


@hydra.main(version_base="1.3", config_path="conf", config_name="train")
def _train(cfg: DictConfig) -> float:
    return tasks.train(cfg)


@hydra.main(version_base="1.3", config_path="conf", config_name="deploy")
def _deploy(cfg: DictConfig) -> float:
    return tasks.deploy(cfg)


def train() -> None:
    """``dockbot-train phase=vision|where|rl|all [key=value ...]``: compose, run :func:`dockbot.tasks.train`."""
    sys.argv = [sys.argv[0], *resume_in_place(sys.argv[1:])]
    check_overrides("train", sys.argv[1:])
    check_run_folder(sys.argv[1:], "outputs")
    _train()


def deploy() -> None:
    """``dockbot-deploy robot=sim|video|ros2 [key=value ...] [--ros-args ...]``: run :func:`dockbot.tasks.deploy`.

    ROS arguments (robot=ros2's parameters and remappings) are cut off before Hydra reads the command line;
    the driver reads them from the process's (:mod:`dockbot.robots.ros2_parameters`).
    """
    from dockbot.robots.ros2_parameters import split_ros_arguments

    own, ros = split_ros_arguments(sys.argv[1:])
    if ros and _option(own, "robot") != "ros2":
        print("error: --ros-args configures the ROS 2 driver; add robot=ros2 (or leave the ROS arguments out)",
              file=sys.stderr)  # fmt: skip
        raise SystemExit(2)
    sys.argv = [sys.argv[0], *own]
    check_overrides("deploy", sys.argv[1:])
    check_run_folder(sys.argv[1:], "outputs")
    _deploy()
