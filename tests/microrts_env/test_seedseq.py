"""NumPy's seeding as kernels (``microrts_env.engine.seedseq``): bit-identical to numpy and gymnasium compiled and
interpreted, numpy's Lemire rejection on its edge draws, and the unchanged numpy path for other seeds."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from gymnasium.utils import seeding
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_gp.evaluation.seeds import derive_seed
from microrts_env.engine.prng import seed_words, seed_words_kernel
from microrts_env.engine.seedseq import (
    GENERATOR_WORDS,
    MAX_VALUES,
    derive_seed_kernel,
    engine_seed_kernel,
    entropy_values,
    generate_state_kernel,
    generator_integers,
    generator_state,
    lemire_step,
    load_generator,
    new_scratch,
)

EDGES = [0, 1, 2, 5, 2**31, 2**32 - 1, 2**32, 2**32 + 1, 2**62, 2**63 - 2, 2**63 - 1]
VALUES = st.one_of(st.sampled_from(EDGES), st.integers(0, 2**32 - 1), st.integers(0, 2**63 - 1))
ENTROPY = st.lists(VALUES, min_size=1, max_size=4)
SETTINGS = settings(max_examples=300, deadline=None)
EDGE_DRAWS = [0, 1, 2**63 - 1, 2**63, 2**63 + 1, 2**64 - 1]


def numpy_derive_seed(values: list[int]) -> int:
    """What ``bt_gp.evaluation.seeds.derive_seed`` must equal: numpy's SeedSequence's first 64-bit word, shifted to 63
    bits."""
    return int(np.random.SeedSequence(values).generate_state(1, np.uint64)[0] >> np.uint64(1))


def numpy_seed_words(seed) -> np.ndarray:
    """What ``microrts_env.engine.prng.seed_words`` must equal: numpy's SeedSequence's first four 32-bit words (all
    zero made ``[1, 0, 0, 0]``)."""
    words = np.random.SeedSequence(seed).generate_state(4, np.uint32).astype(np.int64)
    if not words.any():
        words[0] = 1
    return words


def gymnasium_engine_seed(seed: int) -> int:
    """The engine seed an episode reset with ``seed`` gets (``microrts_env.envs.parallel``,
    ``bt_gp.evaluation.fused``)."""
    return int(seeding.np_random(seed)[0].integers(2**63 - 1))


def lemire_reference(x: int, rng_excl: int) -> int:
    """numpy's ``bounded_lemire_uint64`` (``rng = rng_excl - 1``) for one 64-bit draw ``x``, in Python ints: the
    draw ``m >> 64``, or -1 where numpy rejects ``x`` and draws again."""
    m = x * rng_excl
    leftover = m & (2**64 - 1)
    if leftover < rng_excl:
        threshold = (2**64 - 1 - (rng_excl - 1)) % rng_excl
        if leftover < threshold:
            return -1
    return m >> 64


def as_array(values: list[int]) -> np.ndarray:
    return np.array(values, dtype=np.int64)


@SETTINGS
@given(ENTROPY, st.integers(1, 12))
def test_generate_state_equals_numpy(values, n_words):
    out = np.full(n_words + 2, -7, dtype=np.int64)
    generate_state_kernel(as_array(values), len(values), n_words, out, 1, new_scratch())
    expected = np.random.SeedSequence(values).generate_state(n_words, np.uint32)
    assert out[1:-1].tolist() == expected.tolist() and out[0] == out[-1] == -7


@SETTINGS
@given(ENTROPY)
def test_derive_seed_equals_numpy(values):
    expected = numpy_derive_seed(values)
    assert derive_seed_kernel(as_array(values), len(values), new_scratch()) == expected
    assert derive_seed(*values) == expected


@SETTINGS
@given(ENTROPY)
def test_seed_words_equal_numpy(values):
    out = np.zeros(6, dtype=np.int64)
    seed_words_kernel(as_array(values), len(values), out, 2, new_scratch())
    expected = numpy_seed_words(values)
    assert out[2:].tolist() == expected.tolist() and out[:2].tolist() == [0, 0]
    assert seed_words(values).tolist() == seed_words(tuple(values)).tolist() == expected.tolist()
    assert seed_words(values[0]).tolist() == numpy_seed_words(values[0]).tolist()


@SETTINGS
@given(VALUES)
def test_engine_seed_equals_gymnasium(seed):
    assert engine_seed_kernel(seed, new_scratch()) == gymnasium_engine_seed(seed)


BOUNDS = st.one_of(
    st.sampled_from([1, 2, 3, 25, 2**31, 2**32 - 1, 2**32, 2**32 + 1, 2**62, 2**62 + 1, 2**63 - 1]),
    st.integers(1, 64),
    st.integers(1, 2**32),
    st.integers(1, 2**63 - 1),
)


@SETTINGS
@given(VALUES, st.lists(BOUNDS, min_size=1, max_size=40))
def test_generator_integers_follow_numpys_stream(seed, bounds):
    """Draw after draw, ``generator_integers`` on a loaded generator gives what ``Generator.integers`` gives (32-bit
    buffered draws below 2**32, 64-bit ones above, nothing drawn for 1), and leaves numpy's exact state."""
    rng, _ = seeding.np_random(seed)
    g = np.zeros(GENERATOR_WORDS, dtype=np.int64)
    load_generator(rng, g)
    assert generator_state(g) == rng.bit_generator.state
    assert [generator_integers(g, n) for n in bounds] == [int(rng.integers(n)) for n in bounds]
    assert generator_state(g) == rng.bit_generator.state


def test_load_generator_takes_pcg64_only():
    with pytest.raises(ValueError, match="follow PCG64, not MT19937"):
        load_generator(np.random.Generator(np.random.MT19937(0)), np.zeros(GENERATOR_WORDS, dtype=np.int64))


def test_an_int_hashes_as_the_sequence_of_that_int():
    """numpy coerces ``5`` and ``[5]`` to the same words, so ``entropy_values`` may treat an int as a sequence."""
    for v in (0, 5, 2**32 + 3, 2**63 - 1):
        assert (
            np.random.SeedSequence(v).generate_state(4).tolist()
            == np.random.SeedSequence([v]).generate_state(4).tolist()
        )
        assert entropy_values(v).tolist() == entropy_values([v]).tolist() == [v]


def test_entropy_longer_than_the_pool_and_empty():
    """Up to ``MAX_VALUES`` values of two words each (numpy mixes the words beyond the pool in a third phase), and
    no values at all."""
    for values in ([2**63 - 1] * MAX_VALUES, list(range(2**40, 2**40 + 9)), []):
        assert derive_seed_kernel(as_array(values), len(values), new_scratch()) == numpy_derive_seed(values)
        assert seed_words(values).tolist() == numpy_seed_words(values).tolist()


@pytest.mark.parametrize("x", EDGE_DRAWS)
@pytest.mark.parametrize("rng_excl", [1, 3, 2**32 + 1, 10**18 + 9, 2**63 - 1])
def test_lemire_step_equals_the_big_int_reference(x, rng_excl):
    threshold = (2**64 - rng_excl) % rng_excl
    assert lemire_step(x >> 32, x & 0xFFFFFFFF, rng_excl, threshold, new_scratch()) == lemire_reference(x, rng_excl)


def test_lemire_rejects_two_draws_for_the_engine_range():
    """For ``integers(2**63 - 1)`` the threshold is 2: numpy redraws after x = 0 and x = 2**63 - 1 only."""
    assert (2**64 - (2**63 - 1)) % (2**63 - 1) == 2
    rejected = [x for x in EDGE_DRAWS if lemire_reference(x, 2**63 - 1) < 0]
    assert rejected == [0, 2**63 - 1]


INTERPRETED = """
import json
import numpy as np
from microrts_env import _jit
from microrts_env.engine import prng
from microrts_env.engine.seedseq import (derive_seed_kernel, engine_seed_kernel, generate_state_kernel, lemire_step,
                                  new_scratch)

assert not _jit.JIT_ENABLED
cases, s = json.loads(input()), new_scratch()
result = {"derive": [], "words": [], "state": [], "engine": [], "lemire": []}
for values in cases["entropy"]:
    a, out = np.array(values, dtype=np.int64), np.zeros(9, dtype=np.int64)
    result["derive"].append(derive_seed_kernel(a, len(values), s))
    prng.seed_words_kernel(a, len(values), out, 0, s)
    result["words"].append(out[:4].tolist())
    generate_state_kernel(a, len(values), 9, out, 0, s)
    result["state"].append(out.tolist())
result["engine"] = [engine_seed_kernel(seed, s) for seed in cases["seeds"]]
result["lemire"] = [lemire_step(x >> 32, x & 0xFFFFFFFF, 2**63 - 1, 2, s) for x in cases["draws"]]


def zeros(values, n, n_words, out, o, scratch):
    for i in range(n_words):
        out[o + i] = 0


prng.generate_state_kernel = zeros  # the all-zero state, which no seed is known to hash to
out = np.zeros(4, dtype=np.int64)
prng.seed_words_kernel(np.zeros(1, dtype=np.int64), 1, out, 0, s)
result["zero_fix"] = out.tolist()
print(json.dumps(result))
"""


def test_kernels_interpreted_give_the_same_answers():
    """The same source run by the interpreter (``MICRORTS_JIT=0``, Python ints on memoryviews)."""
    entropy = [[0], [5], [2**63 - 1, 2**32], [1, 2**32 - 1, 2**62, 7], [2**33 + 1] * 5]
    seeds = [0, 1, 2**32, 8_123_456_789_012_345_678, 2**63 - 1]
    cases = {"entropy": entropy, "seeds": seeds, "draws": EDGE_DRAWS}
    run = subprocess.run(
        [sys.executable, "-c", INTERPRETED],
        input=json.dumps(cases),
        capture_output=True,
        text=True,
        check=True,
        env=dict(os.environ, MICRORTS_JIT="0"),
    )
    got = json.loads(run.stdout)
    assert got["derive"] == [numpy_derive_seed(v) for v in entropy]
    assert got["words"] == [numpy_seed_words(v).tolist() for v in entropy]
    assert got["state"] == [np.random.SeedSequence(v).generate_state(9).tolist() for v in entropy]
    assert got["engine"] == [gymnasium_engine_seed(seed) for seed in seeds]
    assert got["lemire"] == [lemire_reference(x, 2**63 - 1) for x in EDGE_DRAWS]
    assert got["zero_fix"] == [1, 0, 0, 0]


@pytest.mark.parametrize(
    "seed",
    [
        2**63,
        2**64 + 5,
        [3, 2**63],
        [3, 2**70],
        np.int64(5),
        [np.uint32(5), 1],
        np.array([5, 1], dtype=np.uint32),
        [True, 2],
        True,
        list(range(MAX_VALUES + 1)),
        range(3),
    ],
)
def test_other_seeds_take_numpys_path(seed):
    assert entropy_values(seed) is None
    assert seed_words(seed).tolist() == numpy_seed_words(seed).tolist()


def test_fresh_entropy_for_none():
    w = seed_words(None)
    assert entropy_values(None) is None
    assert w.dtype == np.int64 and w.shape == (4,) and w.min() >= 0 and w.max() < 2**32 and w.any()


@pytest.mark.parametrize("seed", [-1, [3, -1], 5.0, [1.5], "7", {1, 2}])
def test_bad_seeds_raise_what_numpy_raises(seed):
    with pytest.raises(Exception) as numpy_error:  # noqa: PT011 - whatever numpy raises, seed_words must raise too
        np.random.SeedSequence(seed)
    with pytest.raises(type(numpy_error.value)):
        seed_words(seed)


@pytest.mark.parametrize("parts", [(2**63,), (1, 2**64 + 1), (np.int64(4), 2), (3.7, 1), (True,), ()])
def test_derive_seed_of_other_parts_equals_numpy(parts):
    assert derive_seed(*parts) == numpy_derive_seed([int(p) for p in parts])


def test_derive_seed_of_a_negative_part_raises_as_numpy_does():
    with pytest.raises(ValueError, match="expected non-negative integer"):
        numpy_derive_seed([-1])
    with pytest.raises(ValueError, match="expected non-negative integer"):
        derive_seed(2, -1)
