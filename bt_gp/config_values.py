"""The values a configuration table holds (:class:`~bt_gp.config.Config`, its ``[env]`` table
:class:`~bt_gp.config.EnvConfig` and its ``[rl]`` table :class:`~bt_gp.gate.GateConfig`): a field's value has its
default's type, read from TOML or given in Python, and a table with values of other types raises one
:class:`ConfigError` naming each of them (the checks of what counts as an integer or a bool are
:mod:`microrts_env.validation`'s)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, TypeVar

from microrts_env.validation import Problems, as_integer, is_flag, is_number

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
    if kind is bool:
        if is_flag(value):
            return bool(value)
    elif kind is int:
        if as_integer(value) is not None:
            return as_integer(value)
    elif kind is float:
        if is_number(value):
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
    (a numpy number, an int given for a float) or a new sub-table; one ConfigError names every field of the wrong
    type. A copy of a dict or list field of the same value is not a change."""
    changes, problems = {}, Problems()
    for f in dataclasses.fields(obj):
        try:
            value, fixed = getattr(obj, f.name), _field_value(obj, f, prefix)
        except ConfigError as e:
            problems.add(str(e), prefix + f.name)
            continue
        if fixed is not value and (type(fixed) is not type(value) or dataclasses.is_dataclass(fixed)):
            changes[f.name] = fixed
    problems.raise_if_any(ConfigError)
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
