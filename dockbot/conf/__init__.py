"""dockbot's Hydra configs, shipped inside the package so that an installed wheel finds them.

``conf/`` at the top of the repository is a link to this folder.
"""

from pathlib import Path

CONFIG_DIR = Path(__file__).resolve().parent
