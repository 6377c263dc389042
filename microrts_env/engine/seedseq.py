"""NumPy's seeding algorithms as kernels, bit-identical to ``numpy.random`` (numpy 2.x).

``SeedSequence`` (O'Neill's seed_seq hash: entropy coerced to 32-bit words, mixed into a pool of four words,
``generate_state`` hashed out of the pool), ``PCG64`` seeded from it (XSL-RR output) and numpy's Lemire bounded
draw, so that a compiled caller derives its seeds in one call instead of building ``SeedSequence`` and
``Generator`` objects (about 30 us an episode). Entropy here is a sequence of ints, each in [0, 2**63); an int
``v`` is the words ``v mod 2**32`` and, when ``v >= 2**32``, ``v >> 32`` (numpy's ``_int_to_uint32_array``; a
single int and a sequence of that one int hash the same words).

Integers are int64 and 32-bit words are int64 values in [0, 2**32); products of two words wrap compiled, so each is
masked to 32 bits at once (its low bits are right either way). 128-bit numbers are eight 16-bit limbs, least
significant first, in the caller's scratch array (no product of two limbs reaches 2**32). Kernels allocate nothing:
the caller passes ``scratch``, an int64 array of at least ``SCRATCH_WORDS`` (:func:`new_scratch`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._jit import kernel, leaf_kernel

POOL_SIZE = 4
"""Words in a ``SeedSequence`` pool (numpy's DEFAULT_POOL_SIZE)."""

_M32 = 0xFFFFFFFF
_M16 = 0xFFFF
_INIT_A = 0x43B0D7E5
_MULT_A = 0x931E8875
_INIT_B = 0x8B51F9DD
_MULT_B = 0x58F38DED
_MIX_MULT_L = 0xCA01F9DD
_MIX_MULT_R = 0x4973F715
_XSHIFT = 16
_2_63 = 2**63

_PCG_MULT = 0x2360ED051FC65DA44385DF649FCCF645  # PCG_DEFAULT_MULTIPLIER_128
_PCG_MULT_WORDS = tuple((_PCG_MULT >> (32 * k)) & _M32 for k in (3, 2, 1, 0))  # most significant first

ENGINE_SEEDS = 2**63 - 1
"""The range of an episode's engine seed: a reset draws it as ``np_random.integers(ENGINE_SEEDS)``, from
[0, 2**63 - 1) (numpy's inclusive ``rng`` is 2**63 - 2), so that seed + 1 is a Java long too
(``jrandom.seed_streams``)."""
_ENGINE_THRESHOLD = (2**64 - 1 - (ENGINE_SEEDS - 1)) % ENGINE_SEEDS
"""Lemire's rejection threshold ``(UINT64_MAX - rng) % (rng + 1)`` for that range: 2."""

# scratch layout: the pool, then the entropy words (read once, while the pool is mixed) or the generated state
# words, then seven 128-bit numbers
_POOL = 0
_WORDS = POOL_SIZE
_STATE, _INC, _MULT, _TMP, _X, _RNG, _PROD = (_WORDS + 8 + 8 * k for k in range(7))
SCRATCH_WORDS = _PROD + 8
"""The length of a kernel's ``scratch`` array (int64)."""
MAX_VALUES = (SCRATCH_WORDS - _WORDS) // 2
"""The most entropy values one kernel call takes (each value is at most two words)."""


def new_scratch() -> np.ndarray:
    """A scratch array for the kernels of this module: ``SCRATCH_WORDS`` int64."""
    return np.empty(SCRATCH_WORDS, dtype=np.int64)


def kernel_int(value: Any) -> bool:
    """Whether the kernels take ``value`` as one entropy value or seed: an exact ``int`` in [0, 2**63)."""
    return type(value) is int and 0 <= value < _2_63


def entropy_values(seed: Any) -> np.ndarray | None:
    """``seed`` as the kernels' int64 entropy array when they hash it exactly as ``numpy.random.SeedSequence(seed)``
    does: an ``int`` in [0, 2**63), or a list or tuple of at most ``MAX_VALUES`` such ints. Anything else (None,
    bools, numpy scalars, bigger or negative ints, ...) is None: the caller asks numpy, errors included."""
    if type(seed) is int:
        seed = (seed,)
    elif type(seed) not in (list, tuple) or len(seed) > MAX_VALUES:
        return None
    if not all(kernel_int(v) for v in seed):
        return None
    return np.array(seed, dtype=np.int64)


# --- SeedSequence ----------------------------------------------------------------------------------------------


@leaf_kernel
def _hashmix(value: int, hash_const: int) -> tuple[int, int]:
    """numpy's ``hashmix``: (the hashed word, the next hash constant)."""
    value ^= hash_const
    hash_const = (hash_const * _MULT_A) & _M32
    value = (value * hash_const) & _M32
    return value ^ (value >> _XSHIFT), hash_const


@leaf_kernel
def _mix(x: int, y: int) -> int:
    """numpy's ``mix`` of two words."""
    result = ((_MIX_MULT_L * x) & _M32) - ((_MIX_MULT_R * y) & _M32)
    result &= _M32
    return result ^ (result >> _XSHIFT)


@leaf_kernel
def _load_value(v: int, s: np.ndarray, k: int) -> int:
    """Append the words of ``v`` (in [0, 2**63)) to the entropy words ``s[_WORDS:_WORDS+k]``; the new count."""
    s[_WORDS + k] = v & _M32
    if v > _M32:
        s[_WORDS + k + 1] = v >> 32
        return k + 2
    return k + 1


@leaf_kernel
def _mix_entropy(s: np.ndarray, n_words: int) -> None:
    """numpy's ``SeedSequence.mix_entropy``: the pool ``s[_POOL:_POOL+4]`` from the entropy words
    ``s[_WORDS:_WORDS+n_words]``."""
    h = _INIT_A
    for i in range(POOL_SIZE):  # the first words, or zeros when there are fewer
        hashed, h = _hashmix(s[_WORDS + i] if i < n_words else 0, h)
        s[_POOL + i] = hashed
    for i_src in range(POOL_SIZE):  # every pool word into every other (reading the words as they change)
        for i_dst in range(POOL_SIZE):
            if i_src != i_dst:
                hashed, h = _hashmix(s[_POOL + i_src], h)
                s[_POOL + i_dst] = _mix(s[_POOL + i_dst], hashed)
    for i_src in range(POOL_SIZE, n_words):  # the remaining words, each into every pool word
        for i_dst in range(POOL_SIZE):
            hashed, h = _hashmix(s[_WORDS + i_src], h)
            s[_POOL + i_dst] = _mix(s[_POOL + i_dst], hashed)


@leaf_kernel
def _seed_pool(values: np.ndarray, n: int, s: np.ndarray) -> None:
    """The pool of ``SeedSequence([values[0], ..., values[n-1]])`` into ``s[_POOL:_POOL+4]``."""
    k = 0
    for j in range(n):
        k = _load_value(values[j], s, k)
    _mix_entropy(s, k)


@leaf_kernel
def _generate_state(s: np.ndarray, n_words: int, out: np.ndarray, o: int) -> None:
    """numpy's ``generate_state(n_words, np.uint32)`` from the pool ``s[_POOL:_POOL+4]`` into
    ``out[o:o+n_words]``. Its ``np.uint64`` words are the pairs ``out[o+2i] | out[o+2i+1] << 32``."""
    h = _INIT_B
    for i in range(n_words):
        value = s[_POOL + i % POOL_SIZE] ^ h
        h = (h * _MULT_B) & _M32
        value = (value * h) & _M32
        out[o + i] = value ^ (value >> _XSHIFT)


@kernel
def generate_state_kernel(
    values: np.ndarray, n: int, n_words: int, out: np.ndarray, o: int, scratch: np.ndarray
) -> None:
    """``numpy.random.SeedSequence([int(v) for v in values[:n]]).generate_state(n_words, np.uint32)`` into
    ``out[o:o+n_words]`` (int64 values in [0, 2**32)). ``values[:n]`` in [0, 2**63), ``n <= MAX_VALUES``."""
    _seed_pool(values, n, scratch)
    _generate_state(scratch, n_words, out, o)


@kernel
def derive_seed_kernel(values: np.ndarray, n: int, scratch: np.ndarray) -> int:
    """``bt_gp.evaluation.fitness.derive_seed(*values[:n])``: the first ``np.uint64`` word of ``generate_state`` of
    ``SeedSequence(values[:n])``, shifted right by one (a seed in [0, 2**63)). ``values[:n]`` in [0, 2**63),
    ``n <= MAX_VALUES``."""
    _seed_pool(values, n, scratch)
    _generate_state(scratch, 2, scratch, _WORDS)
    return (scratch[_WORDS + 1] << 31) | (scratch[_WORDS] >> 1)


# --- 128-bit arithmetic on 16-bit limbs ------------------------------------------------------------------------


@leaf_kernel
def _set_u128(s: np.ndarray, a: int, w3: int, w2: int, w1: int, w0: int) -> None:
    """``s[a:a+8]`` = the limbs of ``w3 << 96 | w2 << 64 | w1 << 32 | w0`` (32-bit words)."""
    s[a], s[a + 1] = w0 & _M16, w0 >> 16
    s[a + 2], s[a + 3] = w1 & _M16, w1 >> 16
    s[a + 4], s[a + 5] = w2 & _M16, w2 >> 16
    s[a + 6], s[a + 7] = w3 & _M16, w3 >> 16


@leaf_kernel
def _word(s: np.ndarray, a: int, k: int) -> int:
    """Bits ``32k`` to ``32k + 31`` of the 128-bit number at ``s[a:a+8]``."""
    return s[a + 2 * k] | (s[a + 2 * k + 1] << 16)


@leaf_kernel
def _mul_u128(s: np.ndarray, a: int, b: int, out: int) -> None:
    """``s[out:out+8]`` = (``s[a:a+8]`` * ``s[b:b+8]``) mod 2**128; ``out`` is neither ``a`` nor ``b``."""
    carry = 0
    for k in range(8):
        acc = carry
        for i in range(k + 1):
            acc += s[a + i] * s[b + k - i]
        s[out + k] = acc & _M16
        carry = acc >> 16


@leaf_kernel
def _add_u128(s: np.ndarray, a: int, b: int) -> None:
    """``s[a:a+8]`` += ``s[b:b+8]`` mod 2**128."""
    carry = 0
    for k in range(8):
        acc = s[a + k] + s[b + k] + carry
        s[a + k] = acc & _M16
        carry = acc >> 16


# --- PCG64 and the bounded draw --------------------------------------------------------------------------------


@leaf_kernel
def _pcg_step(s: np.ndarray) -> None:
    """PCG64's LCG step: state = state * multiplier + increment (mod 2**128)."""
    _mul_u128(s, _STATE, _MULT, _TMP)
    _add_u128(s, _TMP, _INC)
    for k in range(8):
        s[_STATE + k] = s[_TMP + k]


@leaf_kernel
def _pcg_seed(s: np.ndarray) -> None:
    """numpy's ``PCG64(seed_seq)`` from ``generate_state(4, np.uint64)``, whose 32-bit words are
    ``s[_WORDS:_WORDS+8]``: the uint64 words u0..u3 give ``initstate = u0 << 64 | u1`` and
    ``initseq = u2 << 64 | u3``; then pcg64_srandom_r: increment = initseq << 1 | 1, state = increment (one step
    from 0), state += initstate, one more step."""
    w = _WORDS
    _set_u128(s, _MULT, _PCG_MULT_WORDS[0], _PCG_MULT_WORDS[1], _PCG_MULT_WORDS[2], _PCG_MULT_WORDS[3])
    _set_u128(s, _INC, s[w + 5], s[w + 4], s[w + 7], s[w + 6])
    carry = 1  # increment = initseq << 1 | 1, its top bit dropped
    for k in range(8):
        shifted = (s[_INC + k] << 1) | carry
        s[_INC + k] = shifted & _M16
        carry = shifted >> 16
    _set_u128(s, _STATE, s[w + 1], s[w], s[w + 3], s[w + 2])
    _add_u128(s, _STATE, _INC)
    _pcg_step(s)


@leaf_kernel
def _rotr64(hi: int, lo: int, r: int) -> tuple[int, int]:
    """The 64-bit ``hi << 32 | lo`` rotated right by ``r`` in [0, 64), as its (high, low) 32-bit words."""
    if r >= 32:
        hi, lo = lo, hi
        r -= 32
    low_bits = (1 << r) - 1  # the bits that wrap into the other word
    return (hi >> r) | ((lo & low_bits) << (32 - r)), (lo >> r) | ((hi & low_bits) << (32 - r))


@leaf_kernel
def _pcg_next64(s: np.ndarray) -> tuple[int, int]:
    """PCG64's next output (step, then XSL-RR: the state's halves xor-ed, rotated right by its top 6 bits), as its
    (high, low) 32-bit words."""
    _pcg_step(s)
    hi = _word(s, _STATE, 3) ^ _word(s, _STATE, 1)
    lo = _word(s, _STATE, 2) ^ _word(s, _STATE, 0)
    return _rotr64(hi, lo, s[_STATE + 7] >> 10)


@kernel
def lemire_step(x_hi: int, x_lo: int, rng_excl: int, threshold: int, scratch: np.ndarray) -> int:
    """One round of numpy's ``bounded_lemire_uint64``: for the 64-bit draw ``x = x_hi << 32 | x_lo`` and a range of
    ``rng_excl`` values (in [1, 2**63)), ``(x * rng_excl) >> 64``, or -1 when numpy rejects ``x`` and draws again
    (``x * rng_excl mod 2**64`` below ``threshold = (2**64 - rng_excl) % rng_excl``)."""
    _set_u128(scratch, _X, 0, 0, x_hi, x_lo)
    _set_u128(scratch, _RNG, 0, 0, rng_excl >> 32, rng_excl & _M32)
    _mul_u128(scratch, _X, _RNG, _PROD)
    left_hi = _word(scratch, _PROD, 1)
    if left_hi < (1 << 31) and ((left_hi << 32) | _word(scratch, _PROD, 0)) < threshold:
        return -1
    return (_word(scratch, _PROD, 3) << 32) | _word(scratch, _PROD, 2)


@leaf_kernel
def _bounded_uint64(s: np.ndarray, rng_excl: int, threshold: int) -> int:
    """numpy's ``bounded_lemire_uint64``: a draw from [0, ``rng_excl``) of the PCG64 generator in ``s`` (its 64-bit
    outputs, rejected while below ``threshold``, see :func:`lemire_step`)."""
    while True:
        hi, lo = _pcg_next64(s)
        drawn = lemire_step(hi, lo, rng_excl, threshold, s)
        if drawn >= 0:
            return drawn


@kernel
def engine_seed_kernel(seed: int, scratch: np.ndarray) -> int:
    """``int(gymnasium.utils.seeding.np_random(seed)[0].integers(ENGINE_SEEDS))`` for ``seed`` in [0, 2**63): the
    first draw of ``Generator(PCG64(SeedSequence(seed)))`` from [0, ENGINE_SEEDS), the engine seed of an episode."""
    _mix_entropy(scratch, _load_value(seed, scratch, 0))
    _generate_state(scratch, 8, scratch, _WORDS)
    _pcg_seed(scratch)
    return _bounded_uint64(scratch, ENGINE_SEEDS, _ENGINE_THRESHOLD)


# --- a numpy Generator's stream: Generator(PCG64).integers(n), draw after draw --------------------------------
# A generator array is a scratch array (the PCG64 state and increment at _STATE / _INC, the multiplier at _MULT)
# followed by PCG64's buffered half of a 64-bit output (numpy's ``has_uint32`` / ``uinteger``).
_HAS32 = SCRATCH_WORDS
_U32 = SCRATCH_WORDS + 1
GENERATOR_WORDS = SCRATCH_WORDS + 2
"""The length of a generator array (int64), see :func:`load_generator`."""


def _limbs(value: int, out: np.ndarray, a: int) -> None:
    """``out[a:a+8]`` = the 16-bit limbs of the 128-bit ``value``, least significant first."""
    out[a : a + 8] = [(value >> (16 * k)) & _M16 for k in range(8)]


def _from_limbs(g: np.ndarray, a: int) -> int:
    return sum(int(g[a + k]) << (16 * k) for k in range(8))


def load_generator(rng: np.random.Generator, out: np.ndarray) -> None:
    """Copy the state of ``rng`` (a ``numpy.random.Generator`` over ``PCG64``, as ``gymnasium.utils.seeding.np_random``
    makes) into the generator array ``out`` (int64, at least ``GENERATOR_WORDS``): :func:`generator_integers` on
    ``out`` then draws what ``rng.integers`` would, one draw after another. ``rng`` itself is not advanced."""
    state = rng.bit_generator.state
    if state["bit_generator"] != "PCG64":
        raise ValueError(f"the generator kernels follow PCG64, not {state['bit_generator']}")
    _limbs(state["state"]["state"], out, _STATE)
    _limbs(state["state"]["inc"], out, _INC)
    _limbs(_PCG_MULT, out, _MULT)
    out[_HAS32] = state["has_uint32"]
    out[_U32] = state["uinteger"]


def generator_state(g: np.ndarray) -> dict:
    """The ``bit_generator.state`` dict of numpy's PCG64 that the generator array ``g`` holds."""
    return {
        "bit_generator": "PCG64",
        "state": {"state": _from_limbs(g, _STATE), "inc": _from_limbs(g, _INC)},
        "has_uint32": int(g[_HAS32]),
        "uinteger": int(g[_U32]),
    }


@leaf_kernel
def _next_uint32(g: np.ndarray) -> int:
    """PCG64's ``next_uint32``: the buffered high half of the last 64-bit output, else a new output's low half."""
    if g[_HAS32] == 1:
        g[_HAS32] = 0
        return g[_U32]
    hi, lo = _pcg_next64(g)
    g[_HAS32] = 1
    g[_U32] = hi
    return lo


@leaf_kernel
def _pow64_mod(m: int) -> int:
    """2**64 mod ``m`` for ``m`` in [1, 2**63), without leaving int64 (numpy's threshold ``(UINT64_MAX - rng) %
    (rng + 1)`` for ``m = rng + 1``)."""
    if m > 1 << 62:  # 2**63 mod m = 2**63 - m, and twice that is below 2**63
        return (((1 << 62) - m) + (1 << 62)) * 2 % m
    r = (1 << 62) % m
    return (r * 2 % m) * 2 % m


@kernel
def generator_integers(g: np.ndarray, n: int) -> int:
    """``rng.integers(n)`` of the numpy Generator held in the generator array ``g`` (:func:`load_generator`),
    advancing it as numpy does, for ``n`` in [1, 2**63): ranges below 2**32 draw 32-bit outputs with numpy's
    buffered Lemire rejection, larger ones 64-bit outputs; ``n == 1`` draws nothing."""
    rng = n - 1
    if rng == 0:
        return 0
    if rng > _M32:
        return _bounded_uint64(g, n, _pow64_mod(n))
    if rng == _M32:
        return _next_uint32(g)
    threshold = ((1 << 32) - n) % n
    while True:  # buffered_bounded_lemire_uint32: m = x * n, rejected while its low word is below the threshold
        _set_u128(g, _X, 0, 0, 0, _next_uint32(g))
        _set_u128(g, _RNG, 0, 0, 0, n)
        _mul_u128(g, _X, _RNG, _PROD)
        if _word(g, _PROD, 0) >= threshold:
            return _word(g, _PROD, 1)
