"""One decorator for every engine kernel: numba-compiled when available, plain Python otherwise.

The engine is written once, in the subset of Python that numba compiles. Interpreted, it is the readable
reference; compiled, the fast path. Set ``MICRORTS_JIT=0`` in the environment (before the first import of
``microrts_env``) to run the reference interpreter; ``MICRORTS_JIT=1`` requires numba.
"""

from __future__ import annotations

import os
from typing import Callable, TypeVar

F = TypeVar("F", bound=Callable)

_setting = os.environ.get("MICRORTS_JIT", "auto").strip().lower()
if _setting not in ("auto", "0", "1"):
    raise ValueError(f"MICRORTS_JIT must be 0, 1 or auto, got {_setting!r}")

try:
    import numba as _numba
except ImportError:  # pragma: no cover - numba is a declared dependency
    _numba = None
    if _setting == "1":
        raise

JIT_ENABLED: bool = _numba is not None and _setting != "0"


def kernel(fn: F) -> F:
    """Compile ``fn`` with ``numba.njit(cache=True)`` when JIT is enabled, else return it unchanged."""
    if JIT_ENABLED:
        return _numba.njit(cache=True, nogil=True)(fn)  # type: ignore[return-value]
    return fn
