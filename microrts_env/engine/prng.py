"""The kernels' random numbers: xoshiro128** with its state in four slots of an int64 array.

Kernels draw from a state array they already receive (the engine's from ``glob[G_RNG:G_RNG+4]``, the Q-gate's
from a 4-word array) instead of a ``numpy.random.Generator`` argument: a Generator needs numba's reference-counting
runtime and costs two atomic updates at every compiled call it is passed through, the largest cost of the engine
before this module. xoshiro128** (Blackman & Vigna, 2018) has four 32-bit words of state and period 2**128 - 1;
every intermediate value here stays below 2**41, so the same source gives the same stream interpreted (Python
integers) and compiled (int64).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._jit import kernel, leaf_kernel
from .seedseq import entropy_values, generate_state_kernel, new_scratch

N_WORDS = 4
_M32 = 0xFFFFFFFF


def seed_words(seed: int | Sequence[int] | None) -> np.ndarray:
    """The four state words (int64 values in [0, 2**32)) for ``seed``: an int, a sequence of ints (hashed with
    ``numpy.random.SeedSequence``, like ``default_rng``), or ``None`` for fresh OS entropy. Ints in [0, 2**63)
    are hashed by :func:`seed_words_kernel`, anything else by numpy itself (the same words, the same errors)."""
    values = entropy_values(seed)
    if values is not None:
        words = np.empty(N_WORDS, dtype=np.int64)
        seed_words_kernel(values, len(values), words, 0, new_scratch())
        return words
    words = np.random.SeedSequence(seed).generate_state(N_WORDS, np.uint32).astype(np.int64)
    if not words.any():  # the all-zero state is xoshiro's one fixed point (probability 2**-128)
        words[0] = 1
    return words


@kernel
def seed_words_kernel(values: np.ndarray, n: int, out: np.ndarray, o: int, scratch: np.ndarray) -> None:
    """``seed_words(list(values[:n]))`` into ``out[o:o+4]``, for ``values[:n]`` in [0, 2**63) and ``n`` at most
    ``seedseq.MAX_VALUES`` (``scratch``: ``seedseq.new_scratch()``)."""
    generate_state_kernel(values, n, N_WORDS, out, o, scratch)
    if out[o] == 0 and out[o + 1] == 0 and out[o + 2] == 0 and out[o + 3] == 0:
        out[o] = 1


@leaf_kernel
def _rotl(x: int, k: int) -> int:
    return ((x << k) | (x >> (32 - k))) & _M32


@leaf_kernel
def next_u32(s: np.ndarray, o: int) -> int:
    """The next 32-bit output of the generator whose words are ``s[o:o+4]`` (advanced in place)."""
    s0 = s[o]
    s1 = s[o + 1]
    s2 = s[o + 2]
    s3 = s[o + 3]
    result = (_rotl((s1 * 5) & _M32, 7) * 9) & _M32
    t = (s1 << 9) & _M32
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 11)
    s[o] = s0
    s[o + 1] = s1
    s[o + 2] = s2
    s[o + 3] = s3
    return result


@leaf_kernel
def integers(s: np.ndarray, o: int, n: int) -> int:
    """A uniform integer in ``[0, n)`` (``n >= 1``), exactly uniform by rejection of the top partial range."""
    n = int(n)  # interpreted, a numpy int32 ``n`` would make the arithmetic below int32
    limit = (1 << 32) - (1 << 32) % n
    r = next_u32(s, o)
    while r >= limit:
        r = next_u32(s, o)
    return r % n


@leaf_kernel
def uniform(s: np.ndarray, o: int) -> float:
    """A float in ``[0, 1)`` with 32 random bits."""
    return next_u32(s, o) / 4294967296.0
