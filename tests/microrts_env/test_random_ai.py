"""MicroRTS's random AIs (engine/random_ai.py): the Sampler's draws as Java makes them, the ResourceUsage checks,
RandomBiasedSingleUnitAI's one unit, RandomAI's and RandomBiasedAI's spread of actions (chi-squared against the
distributions Java's code gives), and no draw while no unit is idle (so the loop's quiet stretches never change a
game)."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from scipy.stats import chi2

from microrts_env import Game, Scenario, UnitSpec
from microrts_env.engine import layout as L
from microrts_env.engine.jrandom import JR_SAMPLER, initial_state, next_double
from microrts_env.engine.random_ai import random_ai_action, weighted_biased
from microrts_env.engine.unit_actions import pack

RANDOM_AIS = L.RANDOM_AI_NAMES
L_COST = {L.WORKER: 1, L.LIGHT: 2, L.HEAVY: 2, L.RANGED: 2}  # version 1


def bases_workers_8x8() -> Scenario:
    """maps/8x8/basesWorkers8x8.xml: a Resource (20) in two corners, a Base and a Worker each, 5 resources each."""
    units = (
        UnitSpec(-1, "Resource", 0, 0, id=4, resources=20),
        UnitSpec(-1, "Resource", 7, 7, id=5, resources=20),
        UnitSpec(0, "Base", 2, 1, id=6),
        UnitSpec(1, "Base", 5, 6, id=7),
        UnitSpec(0, "Worker", 1, 1, id=8),
        UnitSpec(1, "Worker", 6, 6, id=9),
    )
    return Scenario(8, 8, units, resources=(5, 5))


def test_next_double_is_javas():
    """``new Random(s).nextDouble()`` twice, as a JDK prints them."""
    for seed, first, second in [
        (0, 0.730967787376657, 0.24053641567148587),
        (42, 0.7275636800328681, 0.6832234717598454),
        (-7, 0.2691218093260761, 0.6731811902798038),
    ]:
        state = np.array([initial_state(seed)], dtype=np.int64)
        assert (next_double(state, 0), next_double(state, 0)) == (first, second)


def test_sampler_weighted_picks_as_java_does():
    """``Sampler.weighted({5, 1, 1, 5, 1})`` 20 times from ``new Random(2)``: the indices a JDK gives."""
    game = Game(Scenario(4, 4, (UnitSpec(0, "Worker", 0, 0), UnitSpec(1, "Worker", 3, 3))), rng="java", seed=0)
    s = game.state
    s.glob[L.G_JAVA_AI_RNG + JR_SAMPLER] = initial_state(2)
    kinds = [L.A_ATTACK, L.A_MOVE, L.A_NONE, L.A_HARVEST, L.A_PRODUCE]  # weights 5, 1, 1, 5, 1
    s.grid[L.GR_ORDER, :5] = [pack(a, 0, 0) for a in kinds]
    assert "".join(str(weighted_biased(s.arrays, 5)) for _ in range(20)) == "33243400340330104320"


def test_the_sampler_stream_is_seeded_as_the_harness_seeds_it():
    s = Game(Scenario.default(), rng="java", seed=11).state
    assert list(s.glob[L.G_JAVA_AI_RNG : L.G_JAVA_AI_RNG + 3]) == [initial_state(11 + k) for k in (2, 3, 4)]


def decisions(game: Game, p: int, policy: str, n: int) -> list[list[tuple[int, ...]]]:
    """``n`` PlayerActions of ``policy`` for player ``p`` on the same state (getAction changes no unit), each a
    list of ``(unit, action type, param, x, y)``."""
    s = game.state
    out = []
    for _ in range(n):
        random_ai_action(s.arrays, p, L.POLICY_NAMES.index(policy))
        out.append([tuple(int(v) for v in s.pa[p, k]) for k in range(int(s.glob[L.G_PA_N + p]))])
    return out


def producers(resources: int) -> Game:
    # a Barracks (Light, Heavy, Ranged cost 2) and a Base (Worker, 1) of player 0, far apart
    units = (UnitSpec(0, "Barracks", 1, 1), UnitSpec(0, "Base", 5, 5), UnitSpec(1, "Worker", 7, 0))
    return Game(Scenario(8, 8, units, resources=(resources, 0)), seed=3)


@pytest.mark.parametrize("policy", ["RandomBiasedAI", "RandomAI"])
def test_produces_never_reserve_more_than_the_player_has(policy):
    both = Counter()
    for resources, can_both in [(2, False), (3, True)]:
        for pa in decisions(producers(resources), 0, policy, 400):
            produced = [a for a in pa if a[1] == L.A_PRODUCE]
            both[can_both] += len(produced) == 2
            assert sum(int(L_COST[a[3]]) for a in produced) <= resources
    assert both[False] == 0 and both[True] > 0


@pytest.mark.parametrize("policy", ["RandomBiasedAI", "RandomAI"])
def test_two_moves_never_reserve_one_cell(policy):
    """Two Workers diagonal to the free cell (1, 1), walls elsewhere: each may move there, never both. Java's code
    gives the first the move with probability 1/2 and the second 1/4 (RandomAI redraws NONE, RandomBiasedAI's
    inconsistent draw becomes NONE): chi-squared with 2 degrees of freedom."""
    units = (UnitSpec(0, "Worker", 0, 1), UnitSpec(0, "Worker", 1, 0), UnitSpec(1, "Worker", 3, 3))
    game = Game(Scenario(4, 4, units, walls=((0, 0), (0, 2), (2, 0))), seed=5)
    targets = Counter()
    for pa in decisions(game, 0, policy, 600):
        cells = [(u, d) for u, a, d, _, _ in pa if a == L.A_MOVE]
        ends = {
            (int(game.state.units[u, L.U_X]) + L.DX[d], int(game.state.units[u, L.U_Y]) + L.DY[d]) for u, d in cells
        }
        assert len(ends) == len(cells)
        targets[cells[0][0] if cells else -1] += 1
    assert chi2.sf(_chi2(targets, {0: 1 / 2, 1: 1 / 4, -1: 1 / 4}, 600), 2) > 1e-3


def test_the_single_unit_ai_orders_one_unit_and_gives_the_others_none():
    units = tuple(UnitSpec(0, "Worker", x, 2) for x in (0, 2, 4)) + (UnitSpec(1, "Worker", 4, 4),)
    game = Game(Scenario(6, 6, units), seed=9)
    first = Counter()
    for pa in decisions(game, 0, "RandomBiasedSingleUnitAI", 600):
        assert sorted(a[0] for a in pa) == [0, 1, 2]
        assert all(a[1:3] == (L.A_NONE, 10) for a in pa[1:])
        assert [a[0] for a in pa[1:]] == sorted(a[0] for a in pa[1:])
        first[pa[0][0]] += 1
    assert chi2.sf(_chi2(first, dict.fromkeys((0, 1, 2), 1 / 3), 600), 2) > 1e-3


def _chi2(observed: Counter, expected: dict, n: int) -> float:
    return sum((observed[k] - n * p) ** 2 / (n * p) for k, p in expected.items())


def spread_board() -> Scenario:
    """A Worker at (1, 1) of player 0: an enemy Worker right (attack), a Resource up (harvest), free cells left and
    down (moves, and a Barracks with 5 resources), so 7 actions with NONE."""
    units = (
        UnitSpec(0, "Worker", 1, 1),
        UnitSpec(1, "Worker", 2, 1),
        UnitSpec(-1, "Resource", 1, 0, resources=10),
        UnitSpec(1, "Base", 3, 3),
    )
    return Scenario(4, 4, units, resources=(5, 0))


@pytest.mark.parametrize("rng", ["fast", "java"])
@pytest.mark.parametrize("policy", ["RandomAI", "RandomBiasedAI"])
def test_actions_spread_as_javas_code_spreads_them(policy, rng):
    """6000 decisions of one state: RandomAI uniform over the unit's 7 legal actions (PlayerActionGenerator.getRandom:
    every action is consistent here), RandomBiasedAI 5 for the attack and the harvest, 1 for the others;
    chi-squared with 6 degrees of freedom, rejected below p = 0.001."""
    n = 6000
    seen = Counter(pa[0][1:] for pa in decisions(Game(spread_board(), seed=4, rng=rng), 0, policy, n))
    biased = policy == "RandomBiasedAI"
    weights = {a: 5.0 if biased and a[0] in (L.A_ATTACK, L.A_HARVEST) else 1.0 for a in seen}
    assert len(weights) == 7
    total = sum(weights.values())
    stat = _chi2(seen, {a: w / total for a, w in weights.items()}, n)
    assert chi2.sf(stat, 6) > 1e-3, (stat, seen)


@pytest.mark.parametrize("policy", RANDOM_AIS)
def test_no_draw_while_no_unit_is_idle(policy):
    game = Game(spread_board(), seed=2)
    s = game.state
    s.units[: int(s.glob[L.G_N]), L.U_A_TYPE] = L.A_NONE
    s.units[: int(s.glob[L.G_N]), L.U_A_PARAM] = 10
    before = s.glob.copy()
    decisions(game, 0, policy, 3)
    assert (s.glob == before).all()


@pytest.mark.parametrize("rng", ["fast", "java"])
@pytest.mark.parametrize("p0", RANDOM_AIS)
def test_skipping_quiet_stretches_never_changes_a_game(p0, rng):
    """``Game.run`` (the compiled loop, which jumps over cycles in which nobody can act) ends where the cycle-by-cycle
    loop ends, for every random AI against RandomBiasedAI."""
    scenario = bases_workers_8x8()
    for seed in range(3):
        whole = Game(scenario, p0, "RandomBiasedAI", 600, seed, rng=rng).run()
        steps = Game(scenario, p0, "RandomBiasedAI", 600, seed, rng=rng)
        while not steps.done:
            steps.give_orders()
            steps.cycle()
        assert (whole.state.units == steps.state.units).all() and whole.state.time == steps.state.time
