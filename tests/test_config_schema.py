"""The config dataclasses are the one source of every default; the YAML presets are checked against them."""

import typing
from dataclasses import MISSING, fields

import pytest
from omegaconf import OmegaConf

from dockbot.conf import CONFIG_DIR
from dockbot.perception import PerceptConfig
from dockbot.runtime.eye import WhereConfigs
from dockbot.runtime.policy import Budget, LearnerConfig
from dockbot.runtime.vision import VisionConfigs
from dockbot.world.camera import CameraConfig
from dockbot.world.docking import WorldConfig

RL_SECTIONS = {"learner": LearnerConfig, "percept": PerceptConfig, "budget": Budget}


def sections_of(group):
    """A config group's sections ``{name: dataclass}`` (``VisionConfigs``: data, preprocess, ...)."""
    hints = typing.get_type_hints(group)
    return {f.name: hints[f.name] for f in fields(group)}


def defaults(cls):
    out = {}
    for f in fields(cls):
        value = f.default if f.default is not MISSING else f.default_factory()
        out[f.name] = list(value) if isinstance(value, tuple) else value
    return out


# (file, its sections' dataclasses): the base presets, which must list every key at its dataclass default.
BASE = [
    ("vision/default.yaml", sections_of(VisionConfigs)),
    ("where/default.yaml", sections_of(WhereConfigs)),
    ("rl/paper.yaml", RL_SECTIONS),
    ("world/paper.yaml", {None: WorldConfig}),
    ("camera/default.yaml", {None: CameraConfig}),
]
# Other presets change some keys of their base; each key must be a field.
PRESETS = [
    ("vision/localised.yaml", sections_of(VisionConfigs)),
    ("where/paper.yaml", sections_of(WhereConfigs)),
    ("where/plain.yaml", sections_of(WhereConfigs)),
    ("rl/default.yaml", RL_SECTIONS),
]


def load(name):
    values = OmegaConf.to_container(OmegaConf.load(CONFIG_DIR / name), resolve=False)
    values.pop("name", None)
    values.pop("defaults", None)
    return values


@pytest.mark.parametrize(("name", "schema"), BASE, ids=[name for name, _ in BASE])
def test_a_base_preset_lists_every_key_at_its_dataclass_default(name, schema):
    values = load(name)
    if None in schema:
        values = {None: values}
    assert set(values) == set(schema), f"{name}: sections"
    for section, cls in schema.items():
        assert values[section] == defaults(cls), f"{name}: {section}"


@pytest.mark.parametrize(("name", "schema"), PRESETS, ids=[name for name, _ in PRESETS])
def test_every_key_of_a_preset_is_a_field(name, schema):
    for section, keys in load(name).items():
        assert section in schema, f"{name}: unknown section {section}"
        known = {f.name for f in fields(schema[section])}
        assert set(keys) <= known, f"{name}: {section}: {sorted(set(keys) - known)}"
