"""The rules every configuration table follows (:class:`~bt_gp.config.Config`, its ``[env]`` table
:class:`~bt_gp.config.EnvConfig` and its ``[rl]`` table :class:`~bt_gp.gate.GateConfig`): a field's value has its
default's type, read from TOML or given in Python, and a table that breaks a rule raises :class:`ConfigError`."""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration is invalid (the message names the key)."""


def coerce(key: str, value: Any, f: dataclasses.Field[Any]) -> Any:
    """``value`` for field ``f`` (named ``key`` in messages) as the plain Python value of its default's type: a
    bool, an int (a numpy integer too), a float (an int or a numpy number too), a str, a dict, a list of strings.
    Else a :class:`ConfigError` ``"<key> must be <type>, got <value>"``."""
    if f.default is not dataclasses.MISSING:
        default = f.default
    else:
        assert f.default_factory is not dataclasses.MISSING  # every field of the config tables has a default
        default = f.default_factory()
    kind = type(default)
    flag = isinstance(value, (bool, np.bool_))
    if kind is bool:
        if flag:
            return bool(value)
    elif kind is int:
        if isinstance(value, numbers.Integral) and not flag:
            return int(value)
    elif kind is float:
        if isinstance(value, numbers.Real) and not flag:
            return float(value)
    elif kind is str:
        if isinstance(value, str):
            return value
    elif kind is dict:
        if isinstance(value, Mapping):
            return dict(value)
    elif kind is list:
        if isinstance(value, list) and all(isinstance(v, str) for v in value):
            return list(value)
        raise ConfigError(f"{key} must be a list of strings, got {value!r}")
    raise ConfigError(f"{key} must be {kind.__name__}, got {value!r}")


def _field_value(obj: Any, f: dataclasses.Field[Any], prefix: str) -> Any:
    """Field ``f`` of the table ``obj`` as :func:`coerce` gives it (``prefix`` + its name in messages); a sub-table
    must be an instance of its default's class, and is :func:`normalised` in turn."""
    value = getattr(obj, f.name)
    factory = f.default_factory
    if factory is not dataclasses.MISSING and dataclasses.is_dataclass(factory):
        if not isinstance(value, factory):
            raise ConfigError(f"{prefix}{f.name} must be {factory.__name__}, got {value!r}")
        return normalised(value, f"{prefix}{f.name}.")
    return coerce(prefix + f.name, value, f)


def changed_fields(obj: Any, prefix: str) -> dict[str, Any]:
    """``{name: plain value}`` of the fields of the table ``obj`` whose :func:`coerce`-d value is of another type
    (a numpy number, an int given for a float) or a new sub-table; a ConfigError names a field of the wrong type.
    A copy of a dict or list field of the same value is not a change."""
    changes = {}
    for f in dataclasses.fields(obj):
        value, fixed = getattr(obj, f.name), _field_value(obj, f, prefix)
        if fixed is not value and (type(fixed) is not type(value) or dataclasses.is_dataclass(fixed)):
            changes[f.name] = fixed
    return changes


def normalised(obj: T, prefix: str) -> T:
    """The table ``obj`` with its fields as plain Python values (``obj`` itself if none changes)."""
    changes = changed_fields(obj, prefix)
    return dataclasses.replace(obj, **changes) if changes else obj  # type: ignore[type-var]


def normalise(obj: Any, prefix: str) -> None:
    """:func:`normalised` in place, for a frozen table's ``__post_init__``: every field is then a plain Python value
    of its default's type, so that the table writes back as TOML."""
    for name, value in changed_fields(obj, prefix).items():
        object.__setattr__(obj, name, value)
