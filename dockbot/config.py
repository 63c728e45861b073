"""Typed config sections: frozen dataclasses built from Hydra/OmegaConf nodes.

An unknown key or a value of the wrong type is one clear error, not a failure deep inside a loop.
"""

from __future__ import annotations

import math
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import MISSING, fields
from typing import Any, ClassVar, TypeVar

from omegaconf import OmegaConf

from dockbot.errors import DockbotError

T = TypeVar("T")


def build_section(cls: type[T], values: Any, section: str, **built: Any) -> T:
    """``cls(**values, **built)`` after checking every key is a field and every value has the field's type.

    ``built`` are fields already built (nested sections, each typed by its own class): their keys in
    ``values`` are ignored. A field without a default that ``values`` lacks is one clear error.
    """
    try:
        data = {key: value for key, value in dict(values).items() if key not in built}
    except (TypeError, ValueError):
        raise DockbotError(f"{section or 'the config'} must be a mapping of keys to values, got {values!r}") from None
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise DockbotError(f"unknown {section or 'top-level'} key(s) {unknown}; known keys: {sorted(known)}")
    required = {f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING}
    missing = sorted(required - set(data) - set(built))
    if missing:
        raise DockbotError(f"{section or 'the config'} lacks the key(s) {missing}")
    hints = typing.get_type_hints(cls)
    for key, value in data.items():
        if _is_sequence(value):  # an OmegaConf ListConfig, a list or a tuple: as the field holds sequences
            value = list(value) if list in _allowed(hints[key]) else tuple(value)
        if not _has_type(value, hints[key]):
            raise DockbotError(f"{_key(section, key)} must be of type {_type_name(hints[key])}, got {value!r}")
        if any(isinstance(v, float) and not math.isfinite(v) for v in (value if isinstance(value, tuple) else [value])):
            raise DockbotError(f"{_key(section, key)} must be finite, got {value!r}")  # no option means nan or inf
        data[key] = value
    return cls(**data, **built)


def _key(section: str, key: str) -> str:
    """A key as the command line names it: ``section.key``, or ``key`` at the top level (``section`` empty)."""
    return f"{section}.{key}" if section else key


def _is_sequence(value: Any) -> bool:
    return isinstance(value, Sequence) and not isinstance(value, str)


def _allowed(hint: Any) -> tuple[type, ...]:
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        return tuple(t for arg in typing.get_args(hint) for t in _allowed(arg))
    return (type(None),) if hint is type(None) else (hint,)


def _has_type(value: Any, hint: Any) -> bool:
    allowed = _allowed(hint)
    tuples = [t for t in allowed if typing.get_origin(t) is tuple]
    if isinstance(value, tuple):  # tuple[float, float] (a pair) or tuple[str, ...] (any length)
        return any(_items_fit(value, typing.get_args(t)) for t in tuples)
    if isinstance(value, bool):  # bool is an int in Python; accept it only where a bool is asked for
        return bool in allowed
    if isinstance(value, int) and float in allowed:
        return True
    return isinstance(value, tuple(t for t in allowed if t not in tuples))


def _items_fit(items: tuple, args: tuple) -> bool:
    kinds = args[:1] * len(items) if len(args) == 2 and args[1] is Ellipsis else args
    return len(kinds) == len(items) and all(_has_type(item, kind) for item, kind in zip(items, kinds, strict=True))


def _type_name(hint: Any) -> str:
    def name(t: Any) -> str:
        if typing.get_origin(t) is tuple:
            args = typing.get_args(t)
            if len(args) == 2 and args[1] is Ellipsis:
                return f"list of {name(args[0])}s"
            return f"list of {len(args)} {' and '.join(sorted({name(a) for a in args}))}s"
        return "null" if t is type(None) else t.__name__

    return " or ".join(name(t) for t in _allowed(hint))


def whole_number(cfg: Any, key: str, minimum: int, name: str | None = None) -> int:
    """``cfg[key]`` as an int of at least ``minimum``, or one clear error naming the key (as ``name``, if given)."""
    value, name = cfg.get(key), name or key
    try:
        number = int(value)
    except (TypeError, ValueError, OverflowError):
        raise DockbotError(f"{name} must be a whole number, got {value!r}") from None
    if isinstance(value, bool) or number != value or number < minimum:
        raise DockbotError(f"{name} must be a whole number of at least {minimum}, got {value!r}")
    return number


def positive_number(cfg: Any, key: str, default: float, name: str | None = None) -> float:
    """``cfg[key]`` (``default`` if unset) as a finite number above 0, or one clear error naming the key."""
    number, name = finite_number(cfg, key, default, name), name or key
    if number <= 0:
        raise DockbotError(f"{name} must be a finite number above 0, got {cfg.get(key, default)!r}")
    return number


def finite_number(cfg: Any, key: str, default: float, name: str | None = None) -> float:
    """``cfg[key]`` (``default`` if unset) as a finite number, or one clear error naming the key."""
    value, name = cfg.get(key, default), name or key
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise DockbotError(f"{name} must be a number, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(number):
        raise DockbotError(f"{name} must be a finite number, got {value!r}")
    return number


def required(cfg: Any, key: str) -> str:
    """``cfg[key]``, a value the user must give (``???`` in the YAML), as a string; one clear error if not given."""
    if (OmegaConf.is_config(cfg) and OmegaConf.is_missing(cfg, key)) or cfg.get(key) in (None, ""):
        raise DockbotError(f"{key} must be given: add {key}=... to the command line")
    return str(cfg.get(key))


def flag(cfg: Any, key: str) -> bool:
    """``cfg[key]`` as a bool (true/false only), or one clear error naming the key."""
    value = cfg.get(key)
    if not isinstance(value, bool):
        raise DockbotError(f"{key} must be true or false, got {value!r}")
    return value


class ConfigGroup:
    """Base of a frozen dataclass holding the typed sections of one config group (``GROUP``).

    Each field is a section whose type has a ``from_mapping`` classmethod; the group may also hold a ``name``.
    """

    GROUP: ClassVar[str]

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any]) -> Any:
        """Build from a resolved config; a section that is not a field is one clear error naming the known ones."""
        cfg = cfg if OmegaConf.is_config(cfg) else OmegaConf.create(dict(cfg))
        hints = typing.get_type_hints(cls)
        sections = [f.name for f in fields(cls)]  # type: ignore[arg-type]
        known = {"name", *sections}
        unknown = sorted(set(cfg[cls.GROUP]) - known)
        if unknown:
            raise DockbotError(f"unknown {cls.GROUP} section(s) {unknown}; known: {sorted(known)}")
        # A section missing from the config (one written before the section existed) takes its defaults.
        return cls(*(hints[name].from_mapping(cfg[cls.GROUP].get(name) or {}) for name in sections))
