"""``java.util.Random`` exactly, as kernels over a state slot of an int64 array, and the engine's choice of generator.

MicroRTS draws its randomness from two static ``java.util.Random`` objects (docs/rules.md, "Randomness and seeding"):
``UnitAction.r`` for v3 damage (``min + r.nextInt(max - min + 1)`` per attack that hits) and ``GameState.r`` for
CANCEL_RANDOM conflicts (``r.nextInt(2) == 0`` cancels the new order, else the old one). With the engine's
generator set to ``java`` (``glob[G_RNG_KIND] == RNG_JAVA``), the two 48-bit states live in
``glob[G_JAVA_RNG + JR_DAMAGE]`` and ``glob[G_JAVA_RNG + JR_CONFLICT]`` and are seeded by the harness convention of
docs/trace-format.md: seed ``S`` gives ``new Random(S)`` and ``new Random(S + 1)``. The default ``fast`` generator
(xoshiro128**, :mod:`microrts_env.engine.prng`) is unchanged.

The random AIs (:mod:`microrts_env.engine.random_ai`) draw from three more streams, in
``glob[G_JAVA_AI_RNG + JR_SAMPLER]`` and ``glob[G_JAVA_AI_RNG + JR_OWN + p]``: MicroRTS's one JVM-wide
``util.Sampler.generator`` (``new Random(S + 2)``, shared by both players) and player ``p``'s AI's own field
``Random r`` (``new Random(S + 3 + p)``, drawn by RandomBiasedSingleUnitAI only), as the harness seeds them. Under
the ``fast`` generator they draw from the fast generator's one stream instead (:func:`sampler_double`,
:func:`sampler_int`, :func:`own_int`).

The generator is the 48-bit linear congruential one of the ``java.util.Random`` specification:
``seed = (seed * 0x5DEECE66D + 0xB) mod 2**48``, ``next(bits)`` = the top ``bits`` of the new seed. The
multiplication is split in 24-bit halves so that every intermediate value stays below 2**60: the same source gives
the same numbers interpreted (Python integers) and compiled (int64, no overflow).
"""

from __future__ import annotations

import secrets

import numpy as np

from .._jit import leaf_kernel
from ..validation import as_integer
from .layout import G_JAVA_AI_RNG, G_JAVA_RNG, G_RNG, G_RNG_KIND, RNG_JAVA
from .prng import integers, next_u32

MULTIPLIER = 0x5DEECE66D
ADDEND = 0xB
MASK = (1 << 48) - 1
_LOW24 = (1 << 24) - 1
JR_DAMAGE = 0  # UnitAction.r
JR_CONFLICT = 1  # GameState.r
N_STREAMS = 2
JR_SAMPLER = 0  # util.Sampler.generator, at G_JAVA_AI_RNG
JR_OWN = 1  # player p's AI's own Random r at G_JAVA_AI_RNG + JR_OWN + p
N_AI_STREAMS = 3
_DOUBLE_UNIT = 1.0 / (1 << 53)
_LONG_MIN, _LONG_MAX = -(1 << 63), (1 << 63) - 1


@leaf_kernel
def initial_state(seed: int) -> int:
    """The 48-bit state of ``new java.util.Random(seed)`` (``seed`` a Java long): ``(seed ^ 0x5DEECE66D) mod 2**48``
    (the same bits from a Python int and from an int64: both xor in two's complement)."""
    return (seed ^ MULTIPLIER) & MASK


@leaf_kernel
def seed_streams(seed: int, states: np.ndarray, o: int) -> None:
    """``states[o + JR_DAMAGE]`` and ``states[o + JR_CONFLICT]`` = the states of ``new Random(S)`` and ``new
    Random(S + 1)`` for a seed ``S`` in ``[-2**63, 2**63 - 1)`` (so that ``S + 1`` is a Java long too):
    :func:`stream_states` in a kernel."""
    states[o + JR_DAMAGE] = initial_state(seed)
    states[o + JR_CONFLICT] = initial_state(seed + 1)


def java_long(value: int) -> int:
    """``value`` wrapped to a Java long (two's complement, 64 bits), as Java's ``long`` arithmetic does."""
    return (int(value) - _LONG_MIN) % (1 << 64) + _LONG_MIN


def java_seed(seed: int | None) -> int:
    """``seed`` checked to be a Java long, or a fresh one from OS entropy for ``None``."""
    if seed is None:
        return java_long(secrets.randbits(64))
    if as_integer(seed) is None:
        raise ValueError(f"the java generator takes an integer seed (a Java long), got {seed!r}")
    if not _LONG_MIN <= int(seed) <= _LONG_MAX:
        raise ValueError(f"the java generator's seed must be a Java long in [-2**63, 2**63), got {seed}")
    return int(seed)


@leaf_kernel
def seed_ai_streams(seed: int, states: np.ndarray, o: int) -> None:
    """``states[o + JR_SAMPLER]`` and ``states[o + JR_OWN + p]`` = the states of ``util.Sampler.generator = new
    Random(S + 2)`` and of player ``p``'s AI's own ``r = new Random(S + 3 + p)`` for a seed ``S`` (a Java long;
    the sums may wrap, as Java's do: only their low 48 bits are kept)."""
    for k in range(N_AI_STREAMS):
        states[o + k] = initial_state(seed + 2 + k)


def ai_stream_states(seed: int) -> np.ndarray:
    """int64[N_AI_STREAMS]: :func:`seed_ai_streams` of seed ``S`` (a Java long) as an array."""
    states = np.empty(N_AI_STREAMS, dtype=np.int64)
    seed_ai_streams(seed, states, 0)
    return states


def stream_states(seed: int | None) -> np.ndarray:
    """int64[2]: the states of ``UnitAction.r = new Random(S)`` and ``GameState.r = new Random(S + 1)`` for seed
    ``S`` (a Java long), or of two fresh seeds from OS entropy for ``None``."""
    seed = java_seed(seed)
    states = np.empty(N_STREAMS, dtype=np.int64)
    states[JR_DAMAGE] = initial_state(seed)
    states[JR_CONFLICT] = initial_state(java_long(seed + 1))
    return states


@leaf_kernel
def next_bits(s: np.ndarray, o: int, bits: int) -> int:
    """``Random.next(bits)`` (1 <= bits <= 31) of the generator whose state is ``s[o]`` (advanced in place): the
    top ``bits`` bits of the new 48-bit state, a non-negative int below 2**bits."""
    x = s[o]
    x = ((x & _LOW24) * MULTIPLIER + ((((x >> 24) * MULTIPLIER) & _LOW24) << 24) + ADDEND) & MASK
    s[o] = x
    return x >> (48 - bits)


@leaf_kernel
def next_int(s: np.ndarray, o: int, bound: int) -> int:
    """``Random.nextInt(bound)`` (``bound >= 1``): ``(bound * next(31)) >> 31`` for a power of two, otherwise
    ``next(31) % bound`` with Java's rejection of the top partial range (``u - r + (bound - 1)`` overflowing a
    Java int, i.e. reaching 2**31, draws again)."""
    bound = int(bound)  # interpreted, a numpy int32 ``bound`` would make the arithmetic below int32
    r = next_bits(s, o, 31)
    m = bound - 1
    if bound & m == 0:
        return (bound * r) >> 31
    u = r
    r = u % bound
    while u - r + m >= 1 << 31:
        u = next_bits(s, o, 31)
        r = u % bound
    return r


@leaf_kernel
def next_double(s: np.ndarray, o: int) -> float:
    """``Random.nextDouble()``: ``((next(26) << 27) + next(27)) * 0x1.0p-53``, a multiple of 2**-53 in [0, 1)
    (exact in a float64: the integer is below 2**53)."""
    hi = next_bits(s, o, 26)
    return ((hi << 27) + next_bits(s, o, 27)) * _DOUBLE_UNIT


@leaf_kernel
def sampler_double(glob: np.ndarray) -> float:
    """``util.Sampler.generator.nextDouble()`` under the java generator; else a float64 in [0, 1) with 53 bits of
    the fast generator (two 32-bit draws, their top 26 and 27 bits, as Java splits them)."""
    if glob[G_RNG_KIND] == RNG_JAVA:
        return next_double(glob, G_JAVA_AI_RNG + JR_SAMPLER)
    hi = next_u32(glob, G_RNG) >> 6
    return ((hi << 27) + (next_u32(glob, G_RNG) >> 5)) * _DOUBLE_UNIT


@leaf_kernel
def sampler_int(glob: np.ndarray, n: int) -> int:
    """A uniform integer in ``[0, n)``: ``util.Sampler.generator.nextInt(n)`` under the java generator, else the
    fast generator's."""
    if glob[G_RNG_KIND] == RNG_JAVA:
        return next_int(glob, G_JAVA_AI_RNG + JR_SAMPLER, n)
    return integers(glob, G_RNG, n)


@leaf_kernel
def own_int(glob: np.ndarray, p: int, n: int) -> int:
    """A uniform integer in ``[0, n)``: ``r.nextInt(n)`` of player ``p``'s AI's own ``Random r`` under the java
    generator, else the fast generator's."""
    if glob[G_RNG_KIND] == RNG_JAVA:
        return next_int(glob, G_JAVA_AI_RNG + JR_OWN + p, n)
    return integers(glob, G_RNG, n)


@leaf_kernel
def engine_randint(glob: np.ndarray, stream: int, n: int) -> int:
    """A uniform integer in ``[0, n)`` for the engine's draw site ``stream`` (``JR_DAMAGE`` or ``JR_CONFLICT``):
    ``nextInt(n)`` of that stream's ``java.util.Random`` under the java generator, else the next draw of the
    shared fast generator (``glob[G_RNG:G_RNG+4]``)."""
    if glob[G_RNG_KIND] == RNG_JAVA:
        return next_int(glob, G_JAVA_RNG + stream, n)
    return integers(glob, G_RNG, n)
