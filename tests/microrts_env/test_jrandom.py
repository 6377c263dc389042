"""The engine's java generator: ``java.util.Random`` exactly (sequences printed by real Java), the same draws
compiled and interpreted, MicroRTS's seeding convention, and the two draw sites (v3 damage, CANCEL_RANDOM)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import microrts_env
from microrts_env import EpisodeSpec, Game, Scenario, SpecError, _jit
from microrts_env.engine import layout as L
from microrts_env.engine.jrandom import initial_state, java_long, next_int, stream_states
from microrts_env.engine.state import GameState
from tests.helpers import advance, raw_game, tiny

# Printed by OpenJDK 17 (java.util.Random):
#   for (long s : new long[]{0L, 1L, 2L, 42L, -1L, Long.MIN_VALUE})
#     for (int b : new int[]{2, 3, 7, 1 << 30, 2000000011}) {
#       Random r = new Random(s);
#       for (int i = 0; i < 8; i++) System.out.print(r.nextInt(b) + ", ");
#     }
# Bounds 2 and 2**30 take the power-of-two branch; 3 and 7 are MicroRTS's v3 damage ranges (Worker / Light, Heavy);
# 2000000011 rejects about 7% of draws (u - r + bound - 1 overflows a Java int).
JAVA_NEXT_INT = {
    (0, 2): [1, 1, 0, 1, 1, 0, 1, 0],
    (0, 3): [0, 1, 1, 2, 2, 2, 2, 0],
    (0, 7): [5, 2, 4, 2, 4, 0, 2, 1],
    (0, 1 << 30): [784870680, 892752974, 258274014, 651058223, 684421757, 331840526, 591027245, 125634880],
    (0, 2000000011): [1569741360, 1785505948, 516548029, 1302116447, 1368843515, 663681053, 1182054491, 251269761],
    (1, 2): [1, 0, 0, 0, 0, 0, 0, 1],
    (1, 3): [0, 1, 1, 0, 2, 1, 2, 1],
    (1, 7): [4, 4, 1, 0, 6, 6, 0, 1],
    (1, 1 << 30): [784774492, 107882294, 440320923, 437485156, 223032127, 38907452, 357252217, 707453303],
    (1, 2000000011): [1569548985, 215764588, 880641847, 874970313, 446064254, 77814904, 714504434, 1414906606],
    (2, 2): [1, 0, 1, 0, 0, 1, 1, 0],
    (2, 3): [1, 0, 2, 1, 0, 0, 0, 0],
    (2, 7): [5, 1, 4, 4, 5, 1, 0, 3],
    (2, 1 << 30): [785063054, 315010686, 967922020, 4462533, 533459194, 917706675, 1058577303, 35739859],
    (2, 2000000011): [1570126108, 630021372, 1935844040, 8925067, 1066918389, 1835413350, 71479719, 1840659847],
    (42, 2): [1, 0, 1, 0, 0, 1, 0, 1],
    (42, 3): [2, 0, 0, 2, 0, 1, 2, 2],
    (42, 7): [1, 5, 6, 3, 5, 4, 1, 3],
    (42, 1 << 30): [781215565, 58696381, 733605624, 51474442, 331484985, 1011543762, 297510752, 759898459],
    (42, 2000000011): [1562431130, 117392763, 1467211248, 102948884, 662969970, 595021505, 1519796918, 1429255519],
    (-1, 2): [0, 0, 0, 1, 1, 1, 0, 0],
    (-1, 3): [2, 2, 0, 2, 2, 0, 0, 0],
    (-1, 7): [3, 6, 4, 6, 6, 4, 6, 2],
    (-1, 1 << 30): [288774956, 471976112, 13174789, 588447719, 710907802, 645099219, 447147238, 428732739],
    (-1, 2000000011): [577549913, 943952225, 26349579, 1176895439, 1421815604, 1290198438, 894294477, 857465478],
    (-(2**63), 2): [1, 1, 0, 1, 1, 0, 1, 0],
    (-(2**63), 3): [0, 1, 1, 2, 2, 2, 2, 0],
    (-(2**63), 7): [5, 2, 4, 2, 4, 0, 2, 1],
}


def _draws(seed: int, bounds: list[int]) -> tuple[list[int], int]:
    """``new Random(seed)``'s ``nextInt(b)`` for each ``b`` of ``bounds``, and the final 48-bit state."""
    s = np.array([initial_state(seed)], dtype=np.int64)
    return [int(next_int(s, 0, b)) for b in bounds], int(s[0])


@pytest.mark.parametrize("seed,bound", sorted(JAVA_NEXT_INT))
def test_next_int_is_java_util_random(seed, bound):
    assert _draws(seed, [bound] * 8)[0] == JAVA_NEXT_INT[seed, bound]


def test_the_rejection_loop_runs_in_the_recorded_sequences():
    """For bound 2000000011 some of the recorded draws needed a second ``next(31)``: the state after eight draws
    is not the state after eight steps of the generator."""

    def after_steps(seed, n):
        s = initial_state(seed)
        for _ in range(n):
            s = (s * 0x5DEECE66D + 0xB) % 2**48
        return s

    rejected = [seed for seed in (0, 1, 2, 42, -1) if _draws(seed, [2000000011] * 8)[1] != after_steps(seed, 8)]
    assert rejected and all(_draws(seed, [7] * 8)[1] == after_steps(seed, 8) for seed in (0, 1, 2, 42, -1))


def test_streams_follow_the_harness_seed_convention():
    """Seed S: ``UnitAction.r = new Random(S)``, ``GameState.r = new Random(S + 1)`` in Java long arithmetic."""
    assert list(stream_states(41)) == [initial_state(41), initial_state(42)]
    assert list(stream_states(2**63 - 1)) == [initial_state(2**63 - 1), initial_state(-(2**63))]
    assert java_long(2**63) == -(2**63) and java_long(-1) == -1
    fresh = stream_states(None)
    assert fresh.dtype == np.int64 and fresh.shape == (2,) and fresh.min() >= 0 and fresh.max() < 2**48


@pytest.mark.parametrize(
    "seed,message", [(1.5, "integer seed"), (True, "integer seed"), ([1, 2], "integer seed"), (2**63, "Java long")]
)
def test_bad_java_seeds_are_clear_errors(seed, message):
    with pytest.raises(ValueError, match=message):
        stream_states(seed)


_INTERPRETED = """
import json, sys
import numpy as np
from microrts_env import _jit
from microrts_env.engine.jrandom import initial_state, next_int
assert not _jit.JIT_ENABLED
for line in sys.stdin:
    seed, bounds = json.loads(line)
    s = np.array([initial_state(seed)], dtype=np.int64)
    print(json.dumps([[int(next_int(s, 0, b)) for b in bounds], int(s[0])]), flush=True)
"""


@pytest.fixture(scope="module")
def interpreted():
    """A ``MICRORTS_JIT=0`` process answering ``[seed, bounds]`` lines with its draws and final state."""
    p = subprocess.Popen(
        [sys.executable, "-c", _INTERPRETED],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=dict(os.environ, MICRORTS_JIT="0"),
    )

    def ask(seed: int, bounds: list[int]) -> tuple[list[int], int]:
        p.stdin.write(json.dumps([seed, bounds]) + "\n")
        p.stdin.flush()
        draws, state = json.loads(p.stdout.readline())
        return draws, state

    yield ask
    p.stdin.close()
    p.wait(timeout=30)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(-(2**63), 2**63 - 1), bounds=st.lists(st.integers(1, 2**31 - 1), min_size=1, max_size=30))
def test_compiled_and_interpreted_draws_agree(interpreted, seed, bounds):
    assert _jit.JIT_ENABLED  # this process runs the compiled kernels
    assert _draws(seed, bounds) == interpreted(seed, bounds)


def test_the_generator_is_part_of_the_state_and_reset_reseeds_it():
    sc = tiny(3, 1, (0, "Light", 0, 0), (1, "Light", 2, 0))
    state = GameState.from_scenario(sc, seed=5, rng="java")
    assert state.rng == "java" and list(state.glob[L.G_JAVA_RNG : L.G_JAVA_RNG + 2]) == list(stream_states(5))
    state.glob[L.G_JAVA_RNG] = 0
    state.reset(5)
    assert state.rng == "java" and list(state.glob[L.G_JAVA_RNG : L.G_JAVA_RNG + 2]) == list(stream_states(5))
    fast = GameState.from_scenario(sc, seed=5)
    assert fast.rng == "fast" and not fast.glob[L.G_JAVA_RNG : L.G_JAVA_RNG + 2].any()
    with pytest.raises(ValueError, match="unknown generator rng='numpy'"):
        GameState.from_scenario(sc, rng="numpy")
    with pytest.raises(ValueError, match="integer seed"):
        Game(sc, seed=[1, 2], rng="java")


@pytest.mark.parametrize("seed,cancelled", [(1, 0), (-2, 1)])
def test_cancel_random_draws_game_state_r(seed, cancelled):
    """Two Lights step into the same cell at t=0 under CANCEL_RANDOM. ``GameState.r = new Random(seed + 1)``:
    ``new Random(2).nextInt(2)`` = 1 cancels the old order (player 0's), ``new Random(-1).nextInt(2)`` = 0 the new
    one (player 1's); the loser waits 8 cycles, the winner lands at t=8."""
    game = raw_game(tiny(3, 1, (0, "Light", 0, 0), (1, "Light", 2, 0), conflict=2), seed=seed, rng="java")
    game.set_actions(0, [(0, L.A_MOVE, L.RIGHT, 0, 0)])
    game.set_actions(1, [(1, L.A_MOVE, L.LEFT, 0, 0)])
    game.give_orders()
    u = game.state.units
    assert u[cancelled, L.U_A_TYPE] == L.A_NONE and u[cancelled, L.U_A_PARAM] == 8
    assert u[1 - cancelled, L.U_A_TYPE] == L.A_MOVE
    advance(game, 8)
    assert (u[1 - cancelled, L.U_X], u[cancelled, L.U_X]) == (1, 2 * cancelled)


def test_v3_damage_draws_unit_action_r():
    """A v3 Heavy (damage 0 + nextInt(7)) holds next to a 10-hp Base; ``UnitAction.r = new Random(0)`` gives 5, 2,
    4: the Base has 5 hp at t=5, 3 at t=10 and dies at t=15."""
    game = Game(tiny(2, 1, (0, "Heavy", 0, 0), (1, "Base", 1, 0), utt_version=3), "hold", "idle", seed=0, rng="java")
    hp = []
    while not game.done:
        game.give_orders()
        game.cycle()
        hp.append(int(game.state.units[1, L.U_HP]))
    assert (hp[4], hp[9], hp[14], game.state.time, game.winner()) == (5, 3, -1, 15, 0)


def test_the_episode_spec_chooses_the_generator():
    """``EpisodeSpec.rng`` (default ``fast``) reaches the env's game; a java episode is seeded by the harness
    convention with the engine seed its trace header records (and the header needs no ``rng`` key for it)."""
    assert EpisodeSpec().rng == "fast"
    with pytest.raises(SpecError, match="unknown rng 'numpy'") as e:
        EpisodeSpec(rng="numpy")
    assert e.value.field == "rng"
    env = microrts_env.parallel_env(scenario=Scenario.default().with_utt(3), rng="java", record_trace=True)
    env.reset(seed=3)
    header = env.trace_lines()[0]["scenario"]
    glob = env.game.state.glob
    assert env.game.state.rng == "java" and "rng" not in header
    assert list(glob[L.G_JAVA_RNG : L.G_JAVA_RNG + 2]) == list(stream_states(header["seed"]))
    fast = microrts_env.parallel_env(record_trace=True)
    fast.reset(seed=3)
    assert fast.game.state.rng == "fast" and fast.trace_lines()[0]["scenario"]["rng"] == "fast"
