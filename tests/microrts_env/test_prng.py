"""The kernels' PRNG (xoshiro128**): the published reference stream, exact uniformity, seeding, and the same
stream compiled and interpreted."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from microrts_env.engine.prng import integers, next_u32, seed_words, uniform
from tests.helpers import TRACES


def test_reference_stream_from_state_1_2_3_4():
    """xoshiro128** (Blackman & Vigna) from s = {1, 2, 3, 4}: 11520, 0, 5927040 (worked by hand from the
    reference C code: the first output is rotl(2 * 5, 7) * 9)."""
    s = np.array([1, 2, 3, 4], dtype=np.int64)
    assert [int(next_u32(s, 0)) for _ in range(3)] == [11520, 0, 5927040]


def test_state_at_an_offset_leaves_the_rest_alone():
    s = np.array([7, 1, 2, 3, 4, 9], dtype=np.int64)
    assert int(next_u32(s, 1)) == 11520 and s[0] == 7 and s[5] == 9


@pytest.mark.parametrize("n", [1, 2, 3, 7])
def test_integers_are_uniform_and_in_range(n):
    s = seed_words(11)
    draws = np.array([int(integers(s, 0, n)) for _ in range(7000)])
    counts = np.bincount(draws, minlength=n)
    assert draws.min() >= 0 and draws.max() < n and len(counts) == n
    assert np.all(np.abs(counts - 7000 / n) < 5 * np.sqrt(7000 / n))  # five binomial standard deviations


def test_uniform_is_in_the_unit_interval_with_mean_one_half():
    s = seed_words(3)
    u = np.array([uniform(s, 0) for _ in range(5000)])
    assert u.min() >= 0.0 and u.max() < 1.0 and abs(u.mean() - 0.5) < 0.02


def test_seed_words_are_deterministic_and_distinct():
    assert np.array_equal(seed_words(5), seed_words(5))
    assert not np.array_equal(seed_words(5), seed_words(6))
    assert not np.array_equal(seed_words([5, 1]), seed_words(5))
    w = seed_words(None)
    assert w.dtype == np.int64 and w.shape == (4,) and w.min() >= 0 and w.max() < 2**32 and w.any()


def test_v3_trace_is_the_same_compiled_and_interpreted(tmp_path):
    """v3's random damage and CANCEL_RANDOM draw from the PRNG; both modes write byte-identical traces."""
    ref = next(p for p in TRACES if p.name.startswith("s1_"))
    outs = []
    for jit in ("1", "0"):
        out = tmp_path / f"v3_{jit}.jsonl"
        subprocess.run(
            [sys.executable, "-m", "microrts_env.trace", str(ref), "--utt", "3", "--seed", "4", "--out", str(out)],
            check=True,
            env=dict(os.environ, MICRORTS_JIT=jit),
        )
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    assert json.loads(outs[0].splitlines()[0])["scenario"]["utt"] == 3
