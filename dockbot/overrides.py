"""Overrides on a command line checked before Hydra runs: what does not compose is one line and exit 2."""

from __future__ import annotations

import sys
from typing import NoReturn

MULTIRUN_FLAGS = frozenset({"-m", "--multirun"})


def check_overrides(config_name: str, argv: list[str]) -> None:
    """Exit with one clear error (status 2) when the overrides on this command line do not compose.

    Hydra's own report of a misspelt key, an unknown preset or an unreadable value is several lines and
    exit status 1; this says what is wrong in one. ``+key=value`` is refused: it adds an option that
    nothing reads. A command line with Hydra's flags (``-m`` and its sweep syntax, ``--cfg``, ``--help``,
    ``--config-name``) is left to Hydra.
    """
    if any(arg.startswith("-") for arg in argv):
        return
    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    from dockbot.conf import CONFIG_DIR

    overrides = [arg for arg in argv if not arg.lstrip("+").startswith("hydra.")]
    added = [arg for arg in overrides if arg.startswith("+") and not arg.startswith("++")]
    if added:
        key = added[0].lstrip("+").split("=", 1)[0]
        _refuse(f"{config_name} has no option {key}: {added[0]} would add one that nothing reads")
    try:
        with initialize_config_dir(str(CONFIG_DIR), version_base="1.3", job_name=config_name):
            compose(config_name, overrides=overrides)
    except (HydraException, OmegaConfBaseException, ValueError) as error:
        _refuse(_one_line(config_name, str(error)))


def _one_line(config_name: str, message: str) -> str:
    """Hydra's report of an override that does not compose, as one line."""
    lines = [line.strip() for line in message.splitlines() if line.strip()]
    first = lines[0] if lines else message
    if first.startswith("Could not override '"):
        key = first.split("'")[1]
        return f"{config_name} has no option {key} (misspelt? --cfg job lists the options)"
    if "Could not find '" in first and "Available options in '" in message:
        options = lines[lines.index(next(line for line in lines if line.startswith("Available options"))) + 1 :]
        choices = [line for line in options if not line.startswith(("Config search path", "provider="))]
        group, name = first.split("Could not find '")[1].rstrip("'").split("/", 1)
        return f"{group}={name} is not a preset; choose one of {', '.join(choices)}"
    return f"cannot read the command line's overrides: {first}"


def _refuse(message: str) -> NoReturn:
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(2)
