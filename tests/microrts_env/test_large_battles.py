"""The large battles (docs/envs.md, "Scenarios"): MicroRTS's ``melee*Mixed*`` maps of 12 and 18 units a side, the
24-a-side layout built the same way, every env face on them, and Table 2's formation term read for teams (each
Ranged against its closest Heavy)."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pettingzoo.test import parallel_api_test

import microrts_env
from microrts_env import Scenario
from microrts_env.engine.scenario import ScenarioError
from tests.helpers import tiny

LARGE = {  # name: (MicroRTS map, width, height, units of each type a side)
    "melee12x12": ("maps/12x12/melee12x12Mixed12.xml", 12, 12, 4),
    "melee14x12": ("maps/melee14x12Mixed18.xml", 14, 12, 6),
    "melee16x16": ("maps/16x16/melee16x16Mixed12.xml", 16, 16, 4),
}


def _layout(sc: Scenario) -> list[tuple[int, str, int, int, int]]:
    return [(u.player, u.type, u.x, u.y, hp) for u, hp in zip(sc.units, sc.unit_hp(), strict=True)]


@pytest.mark.parametrize("name", sorted(LARGE))
def test_the_melee_layout_is_microrts_own_map(name):
    """``Scenario.melee`` reproduces MicroRTS's map files unit for unit (positions, types, order, hit points)."""
    map_name, w, h, k = LARGE[name]
    shipped = Scenario.named(name)
    assert shipped.map_file == map_name
    assert _layout(shipped) == _layout(Scenario.load(map_name)) == _layout(Scenario.melee(w, h, k))
    assert sum(u.player == 0 for u in shipped.units) == sum(u.player == 1 for u in shipped.units) == 3 * k


def test_melee24x24_is_the_same_layout_with_24_units_a_side():
    sc = Scenario.named("melee24x24")
    assert sc == Scenario.melee(24, 24, 8)
    blue = [(u.type, u.x, u.y) for u in sc.units if u.player == 0]
    red = {(u.type, 23 - u.x, 23 - u.y) for u in sc.units if u.player == 1}
    assert len(blue) == 24 and set(blue) == red  # Red is Blue turned through the centre
    assert {t for t, _, _ in blue} == {"Light", "Heavy", "Ranged"}
    assert {x for t, x, _ in blue if t == "Light"} == {2} and {y for _, _, y in blue} == set(range(1, 9))


def test_melee_rejects_bad_sizes():
    with pytest.raises(ScenarioError, match="per_type must be a positive integer, got 0"):
        Scenario.melee(8, 8, 0)
    with pytest.raises(ScenarioError, match="needs width >= 6 and height >= 10, got 12x9"):
        Scenario.melee(12, 9, 8)


@pytest.mark.parametrize("name", ["melee12x12", "melee24x24"])
def test_every_env_face_plays_a_large_battle(name):
    n = len([u for u in Scenario.named(name).units if u.player == 0])
    par = microrts_env.parallel_env(scenario=name, max_cycles=60)
    parallel_api_test(par, num_cycles=60)
    assert len(par.possible_agents) == n
    g = gymnasium.make("MicroRTS/Tactical-v0", scenario=name, max_cycles=60)
    g.reset(seed=1)
    assert len(g.action_space.nvec) == n
    done = False
    while not done:
        _, _, term, trunc, _ = g.step(np.zeros(n, dtype=np.int64))  # every unit ACE
        done = term or trunc
    aec = microrts_env.env(scenario=name, max_cycles=5)
    aec.reset(seed=2)
    assert len(aec.agents) == n


def test_formation_is_the_share_of_rangeds_behind_their_closest_heavy():
    """Two Heavies, two Rangeds, one Red Light at (7,7), Red holding. Ranged (1,1): closest Heavy (2,2), Light 12
    away from it and 10 from that Heavy: in formation. Ranged (3,7): closest Heavy (2,6) (2 cells; the other is 6),
    Light 4 away from it and 6 from that Heavy: in front. Share 1/2, so every Blue unit's formation term is
    0.05 / 2 (the first Heavy and first Ranged alone would give 0.05)."""
    sc = tiny(
        9,
        9,
        (0, "Heavy", 2, 2),
        (0, "Heavy", 2, 6),
        (0, "Ranged", 1, 1),
        (0, "Ranged", 3, 7),
        (1, "Light", 7, 7),
    )
    env = microrts_env.parallel_env(scenario=sc, opponent="hold")
    env.reset(seed=0)
    _, _, _, _, infos = env.step(dict.fromkeys(env.agents, 3))  # everyone IDLE: nobody moves this cycle
    for agent in env.possible_agents:
        assert infos[agent]["reward_formation"] == pytest.approx(0.025), agent


def test_formation_with_one_heavy_and_one_ranged_is_the_papers_term():
    """The paper's two units: the Ranged (1,1) is farther than the Heavy (2,2) from the Light (6,6): 0.05 each;
    with the Light at (0,3) the Ranged (3 away) is closer than the Heavy (3 away, not farther): 0."""
    for light, want in (((6, 6), 0.05), ((0, 3), 0.0)):
        sc = tiny(8, 8, (0, "Heavy", 2, 2), (0, "Ranged", 1, 1), (1, "Light", *light))
        env = microrts_env.parallel_env(scenario=sc, opponent="hold")
        env.reset(seed=0)
        _, _, _, _, infos = env.step({"heavy_0": 3, "ranged_0": 3})
        assert [infos[a]["reward_formation"] for a in ("heavy_0", "ranged_0")] == pytest.approx([want, want])


def _formation_by_hand(units: list[tuple[int, str, int, int]]) -> float:
    """The team reading of the formation term from the unit list alone (docs/envs.md, "Large battles")."""

    def d(a, b):
        return abs(a[2] - b[2]) + abs(a[3] - b[3])

    heavies = [u for u in units if u[0] == 0 and u[1] == "Heavy"]
    rangeds = [u for u in units if u[0] == 0 and u[1] == "Ranged"]
    enemies = [u for u in units if u[0] == 1]
    if not heavies or not rangeds:
        return 0.0
    covered = 0
    for r in rangeds:
        h = min(heavies, key=lambda v: d(r, v))  # min keeps the first on ties: unit-list order
        e = min(enemies, key=lambda v: d(r, v))
        covered += d(r, e) > d(h, e)
    return covered / len(rangeds)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.sampled_from(["Heavy", "Ranged", "Light"]), min_size=1, max_size=7),
    st.lists(st.sampled_from(["Light", "Heavy", "Base"]), min_size=1, max_size=4),
    st.randoms(use_true_random=False),
)
def test_formation_is_the_share_worked_from_the_unit_list(blue, red, rnd):
    cells = rnd.sample([(x, y) for x in range(9) for y in range(9)], len(blue) + len(red))
    units = [(0, t, *c) for t, c in zip(blue, cells, strict=False)]
    units += [(1, t, *c) for t, c in zip(red, cells[len(blue) :], strict=True)]
    env = microrts_env.parallel_env(scenario=tiny(9, 9, *units), opponent="idle")
    env.reset(seed=0)
    _, _, _, _, infos = env.step(dict.fromkeys(env.agents, 3))  # everyone IDLE: nobody moves or is hit this cycle
    want = 0.05 * _formation_by_hand(units)
    for agent in env.possible_agents:
        assert infos[agent]["reward_formation"] == pytest.approx(want), (agent, units)
