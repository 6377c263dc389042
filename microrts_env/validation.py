"""The checks every setting goes through, in one place: what counts as an integer (a Python or numpy integer, never
a bool), a flag (a Python or numpy bool) or a number, the standard messages of a value out of its range or not
among its choices, and :class:`Problems`, the list a configuration table collects so that one error names every
field at fault.

Used by :class:`~microrts_env.envs.spec.EpisodeSpec`, the env constructors, ``bt_gp``'s configuration tables
(``Config``, ``EnvConfig``, ``GateConfig``) and the arguments ``bt_gp`` and ``experiments`` check.

```python
problems = Problems()
problems.add(integer_problem("max_cycles", 0, low=1))  # "max_cycles must be a positive integer, got 0"
problems.add(choice_problem("rng", "mersenne", ("fast", "java")))
problems.raise_if_any(ValueError)  # one ValueError: both messages, joined by "; "
```
"""

from __future__ import annotations

import numbers
import operator
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np


def as_integer(value: Any) -> int | None:
    """``value`` as an int when it is a Python or numpy integer (anything ``operator.index`` takes) and not a bool
    (Python or numpy); else None."""
    if is_flag(value):
        return None
    try:
        return operator.index(value)
    except TypeError:
        return None


def is_flag(value: Any) -> bool:
    """Whether ``value`` is a Python or numpy bool."""
    return isinstance(value, (bool, np.bool_))


def is_number(value: Any) -> bool:
    """Whether ``value`` is a real number (Python or numpy, an integer too) and not a bool."""
    return isinstance(value, numbers.Real) and not is_flag(value)


def integer_problem(name: str, value: Any, low: int) -> str | None:
    """None when ``value`` is an integer >= ``low``, else the message ``"<name> must be an integer, got <value>"``
    or ``"<name> must be a positive integer, got <n>"`` (``non-negative`` for ``low`` 0, ``>= low`` otherwise)."""
    number = as_integer(value)
    if number is None:
        return f"{name} must be an integer, got {value!r}"
    if number < low:
        kind = {0: "a non-negative integer", 1: "a positive integer"}.get(low, f"an integer >= {low}")
        return f"{name} must be {kind}, got {number}"
    return None


def flag_problem(name: str, value: Any) -> str | None:
    """None when ``value`` is a bool (Python or numpy; not a number, not a string), else
    ``"<name> must be a bool, got <value>"``."""
    return None if is_flag(value) else f"{name} must be a bool, got {value!r}"


def choice_problem(name: str, value: Any, options: Iterable[str]) -> str | None:
    """None when ``value`` is one of ``options``, else ``"unknown <name> <value>; expected one of <options>"``."""
    options = tuple(options)
    return None if value in options else f"unknown {name} {value!r}; expected one of {', '.join(options)}"


def bounds_problem(name: str, value: float, low: float, high: float | None = None, note: str = "") -> str | None:
    """None when ``low <= value`` (and ``value <= high``), else ``"<name> must be >= <low><note>, got <value>"``
    or, with ``high``, ``"<name> must be in [<low>, <high>]<note>, got <value>"`` (``note`` says what a bound
    means, e.g. ``" (0 = no limit)"``)."""
    if high is None:
        return None if value >= low else f"{name} must be >= {low}{note}, got {value}"
    return None if low <= value <= high else f"{name} must be in [{low}, {high}]{note}, got {value}"


def checked_integer(value: Any, low: int, what: str) -> int:
    """``value`` as an int >= ``low`` (a Python or numpy integer; a bool is not one), else a ValueError
    ``"<what>, got <value>"`` (``what`` says what was expected: ``"num_envs must be a positive integer"``)."""
    number = as_integer(value)
    if number is None:
        raise ValueError(f"{what}, got {value!r}")
    if number < low:
        raise ValueError(f"{what}, got {number}")
    return number


def checked_flag(name: str, value: Any) -> bool:
    """``value`` as a bool (a Python or numpy bool), else a ValueError ``"<name> must be a bool, got <value>"``."""
    problem = flag_problem(name, value)
    if problem:
        raise ValueError(problem)
    return bool(value)


class Problems:
    """The problems a table's validation finds, as ``(field, message)`` pairs in the order they were found (the
    table's field order): a validation checks every field, then raises them once (:meth:`raise_if_any`)."""

    def __init__(self) -> None:
        self.found: list[tuple[str, str]] = []

    def add(self, message: str | None, field: str = "") -> None:
        """Record ``message`` (about ``field``) unless it is None (what the ``*_problem`` checks give for a good
        value)."""
        if message is not None:
            self.found.append((field, message))

    def check(self, ok: bool, message: str, field: str = "") -> None:
        """Record ``message`` (about ``field``) unless ``ok``."""
        if not ok:
            self.found.append((field, message))

    def __bool__(self) -> bool:
        return bool(self.found)

    def messages(self) -> list[str]:
        """The messages, in order."""
        return [message for _, message in self.found]

    def raise_if_any(self, error: Callable[[str], Exception]) -> None:
        """Raise ``error`` of the messages joined by ``"; "`` if there is any."""
        if self.found:
            raise error("; ".join(self.messages()))
