"""Typed config sections: frozen dataclasses built from Hydra/OmegaConf nodes.

An unknown key or a value of the wrong type is one clear error, not a failure deep inside a loop.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Sequence
from dataclasses import fields
from typing import Any, TypeVar

from dockbot.errors import DockbotError

T = TypeVar("T")


def build_section(cls: type[T], values: Any, section: str) -> T:
    """``cls(**values)`` after checking every key is a field and every value has the field's type."""
    try:
        data = dict(values)
    except (TypeError, ValueError):
        raise DockbotError(f"{section} must be a mapping of keys to values, got {values!r}") from None
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise DockbotError(f"unknown {section} key(s) {unknown}; known keys: {sorted(known)}")
    hints = typing.get_type_hints(cls)
    for key, value in data.items():
        if list in _allowed(hints[key]) and isinstance(value, Sequence) and not isinstance(value, str):
            data[key] = value = list(value)  # an OmegaConf ListConfig or a tuple is taken as a list
        if not _has_type(value, hints[key]):
            raise DockbotError(f"{section}.{key} must be of type {_type_name(hints[key])}, got {value!r}")
    return cls(**data)


def _allowed(hint: Any) -> tuple[type, ...]:
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        return tuple(t for arg in typing.get_args(hint) for t in _allowed(arg))
    return (type(None),) if hint is type(None) else (hint,)


def _has_type(value: Any, hint: Any) -> bool:
    allowed = _allowed(hint)
    if isinstance(value, bool):  # bool is an int in Python; accept it only where a bool is asked for
        return bool in allowed
    if isinstance(value, int) and float in allowed:
        return True
    return isinstance(value, allowed)


def _type_name(hint: Any) -> str:
    return " or ".join("null" if t is type(None) else t.__name__ for t in _allowed(hint))


def whole_number(cfg: Any, key: str, minimum: int) -> int:
    """``cfg[key]`` as an int of at least ``minimum``, or one clear error naming the key."""
    value = cfg.get(key)
    try:
        number = int(value)
    except (TypeError, ValueError):
        raise DockbotError(f"{key} must be a whole number, got {value!r}") from None
    if number != value or number < minimum:
        raise DockbotError(f"{key} must be a whole number of at least {minimum}, got {value!r}")
    return number


def flag(cfg: Any, key: str) -> bool:
    """``cfg[key]`` as a bool (true/false only), or one clear error naming the key."""
    value = cfg.get(key)
    if not isinstance(value, bool):
        raise DockbotError(f"{key} must be true or false, got {value!r}")
    return value
