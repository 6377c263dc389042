"""One decorator for every engine kernel: numba-compiled when available, plain Python otherwise.

The engine is written once, in the subset of Python that numba compiles. Interpreted, it is the readable
reference; compiled, the fast path. Set ``MICRORTS_JIT=0`` in the environment (before the first import of
``microrts_env``) to run the reference interpreter; ``MICRORTS_JIT=1`` requires numba.
"""

from __future__ import annotations

import collections
import functools
import hashlib
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

F = TypeVar("F", bound=Callable)
R = TypeVar("R", bound=type)

_setting = os.environ.get("MICRORTS_JIT", "auto").strip().lower()
if _setting not in ("auto", "0", "1"):
    raise ValueError(f"MICRORTS_JIT must be 0, 1 or auto, got {_setting!r}")


def _source_digest() -> str:
    """A hash of every module that defines kernels. numba's on-disk cache does not notice when a *called*
    kernel in another file changes, so compiled code is cached per source version instead."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    for package in ("microrts_env", "bt_gp"):
        for path in sorted((root / package).rglob("*.py")):
            h.update(path.relative_to(root).as_posix().encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "microrts-bt-gp", f"numba-{_source_digest()}")


try:
    import numba as _numba
    import numba.core.config as _numba_config

    if "NUMBA_CACHE_DIR" not in os.environ:  # an explicit user setting wins
        _numba_config.CACHE_DIR = _cache_dir()  # type: ignore[attr-defined]  # set at run time, not in the stubs
except ImportError:  # pragma: no cover - numba is a declared dependency
    _numba = None  # type: ignore[assignment]
    if _setting == "1":
        raise

JIT_ENABLED: bool = _numba is not None and _setting != "0"


# ``_nrt=False``: no reference-counting runtime. Kernels never allocate (callers pass scratch arrays) and never
# raise, so they need none, and without it passing an array to a compiled call costs no atomic increments
# (measured: 4,050 -> 12,000 games/s of the default scenario).
_OPTIONS: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy", "_nrt": False}


_RECORDS: dict[type, tuple[type, dict[str, int]]] = {}  # record class -> (its interpreted twin, split depths)


def record(cls: R | None = None, *, split: Mapping[str, int] | None = None) -> Any:
    """Register ``cls`` (a ``typing.NamedTuple`` of arrays and scalars) as a kernel record: compiled kernels take
    it as a numba named tuple; interpreted, :func:`_on_buffers` hands kernels a twin of it whose arrays are
    memoryviews (the same fields, so ``s.units`` reads the same memory).

    ``split`` names the fields that kernels index row by row (``buffers.obs[k]`` is agent k's row, ``games.units[i]``
    game i's array) with how many leading axes they index so: a memoryview has no sub-views, so interpreted such a
    field is a tuple of memoryviews of its rows (nested ``depth`` times). Use as ``@record`` or
    ``@record(split={...})``."""

    def register(c: R) -> R:
        twin = collections.namedtuple(c.__name__ + "Views", c._fields)  # type: ignore[attr-defined, misc]
        _RECORDS[c] = (twin, dict(split or {}))
        return c

    return register if cls is None else register(cls)


def _view(a: Any) -> Any:
    """``a`` as interpreted kernels take it: an array as a memoryview, a record as its twin of memoryviews."""
    t = type(a)
    if t is np.ndarray:
        return memoryview(a)
    twin = _RECORDS.get(t)
    if twin is not None:
        depths = twin[1]
        return twin[0](*[_field_view(x, depths.get(name, 0)) for name, x in zip(a._fields, a, strict=True)])
    return a


def _field_view(x: Any, depth: int) -> Any:
    """An array field as a memoryview, or as nested tuples of its rows' memoryviews ``depth`` levels deep."""
    if type(x) is not np.ndarray:
        return x
    if depth == 0:
        return memoryview(x)  # type: ignore[arg-type]  # numpy's stubs make ndarray a Buffer on Python 3.12+ only
    return tuple(_field_view(row, depth - 1) for row in x)


def _on_buffers(fn: F) -> F:
    """Interpreted, ``fn`` with every numpy-array argument replaced by a ``memoryview`` of the same memory, and
    every record (:func:`record`) by its twin of memoryviews.

    Kernels read and write arrays one element at a time, numpy's slowest operation; a memoryview does it in about
    half the time and hands out Python ints and floats, whose arithmetic is several times faster than numpy
    scalars'. Kernels called from kernels already get memoryviews and twins, so only the first check runs for
    them."""

    ndarray = np.ndarray
    records = _RECORDS.keys()

    @functools.wraps(fn)
    def run(*args: Any) -> Any:
        types = set(map(type, args))
        if ndarray in types or not records.isdisjoint(types):
            return fn(*map(_view, args))
        return fn(*args)

    return run  # type: ignore[return-value]


def kernel(fn: F) -> F:
    """Compile ``fn`` with ``numba.njit(cache=True)`` when JIT is enabled, else run it interpreted on memoryviews
    of its array arguments (:func:`_on_buffers`)."""
    if JIT_ENABLED:
        return _numba.njit(**_OPTIONS)(fn)
    return _on_buffers(fn)


def leaf_kernel(fn: F) -> F:
    """:func:`kernel` for a small helper called in inner loops: inlined into its callers at numba-IR level."""
    if JIT_ENABLED:
        return _numba.njit(inline="always", **_OPTIONS)(fn)
    return fn


def specialise(fn: F, *args: Any) -> F:
    """``fn`` (a :func:`kernel`) compiled for the types of ``args`` and returned as that compiled entry point: its
    calls skip numba's per-call type dispatch, which costs about 10 us for a few record arguments (numba types a
    NamedTuple in Python, not in its C fast path) against about 1 us for the kernel of an env step. Every later
    call must pass arguments of exactly these types (the same dtypes, dimensions and layouts, records of the same
    class): the entry point does not check them. Interpreted, ``fn`` itself."""
    if not JIT_ENABLED:
        return fn
    return fn.compile(tuple(_numba.typeof(a) for a in args))  # type: ignore[attr-defined]
