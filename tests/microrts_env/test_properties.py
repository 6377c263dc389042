"""Property tests over random scenarios (with walls), tables, conflict policies and policies."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from microrts_env import Game, Scenario, UnitSpec
from microrts_env.engine import layout as L

TYPES = ["Worker", "Light", "Heavy", "Ranged", "Base", "Barracks"]


@st.composite
def scenarios(draw):
    w = draw(st.integers(3, 10))
    h = draw(st.integers(3, 10))
    cells = draw(st.permutations(range(w * h)))
    n_units = draw(st.integers(2, min(10, w * h - 1)))
    n_walls = draw(st.integers(0, min(12, w * h - n_units)))
    units = []
    for i, c in enumerate(cells[:n_units]):
        player = i % 2 if i < 2 else draw(st.integers(0, 1))
        units.append(UnitSpec(player, draw(st.sampled_from(TYPES)), c % w, c // w))
    walls = [(c % w, c // w) for c in cells[n_units : n_units + n_walls]]
    return Scenario(w, h, tuple(units), tuple(walls), draw(st.integers(1, 3)), draw(st.integers(1, 3)))


def occupancy_ok(game: Game) -> None:
    s = game.state
    u, w = s.units, s.scenario.width
    alive = s.alive()
    cells = [int(u[i, L.U_X] + u[i, L.U_Y] * w) for i in alive]
    assert len(set(cells)) == len(cells), "two units share a cell"
    assert all(s.grid[L.GR_TERRAIN, c] == 0 for c in cells), "a unit stands on a wall"
    occ = np.full(s.scenario.width * s.scenario.height, -1)
    occ[cells] = alive
    assert (s.grid[L.GR_OCC, : len(occ)] == occ).all(), "occupancy grid out of step with the units"


@settings(max_examples=60, deadline=None)
@given(
    scenarios(),
    st.sampled_from(L.SCRIPTED_POLICIES),
    st.sampled_from(L.SCRIPTED_POLICIES),
    st.integers(0, 2**31 - 1),
    st.sampled_from(L.PF_NAMES),
)
def test_invariants_hold_every_cycle(scenario, p0, p1, seed, pf):
    game = Game(scenario, p0, p1, max_cycles=250, seed=seed, pathfinder=pf)
    s = game.state
    occupancy_ok(game)
    while not game.done:
        game.give_orders()
        hp = s.units[:, L.U_HP].copy()
        pos = s.units[:, [L.U_X, L.U_Y]].copy()
        alive = s.units[:, L.U_ALIVE].copy()
        moving = (s.units[:, L.U_A_TYPE] == L.A_MOVE) & (alive == 1)
        lands = s.units[:, L.U_A_START] + s.utt[s.units[:, L.U_TYPE], L.T_MOVE_TIME]
        direction = s.units[:, L.U_A_PARAM]
        over = game.cycle()
        t = s.time
        assert (s.units[:, L.U_HP] <= hp).all(), "hp rose"
        occupancy_ok(game)
        for i in np.flatnonzero(s.units[:, L.U_ALIVE] == 1):
            moved = tuple(s.units[i, [L.U_X, L.U_Y]]) != tuple(pos[i])
            due = bool(moving[i] and lands[i] == t)
            assert moved == due, f"unit {i}: moved={moved} but a move due at t={t} is {due}"
            if moved:
                assert tuple(s.units[i, [L.U_X, L.U_Y]] - pos[i]) == (L.DX[direction[i]], L.DY[direction[i]])
        owners = {int(s.units[i, L.U_PLAYER]) for i in s.alive()} - {-1}
        assert over == (len(owners) <= 1), "game over iff at most one player has units"
        assert game.winner() == (owners.pop() if len(owners) == 1 else -1)


@settings(max_examples=25, deadline=None)
@given(scenarios(), st.sampled_from(L.SCRIPTED_POLICIES), st.integers(0, 2**31 - 1))
def test_fused_play_equals_stepwise_loop(scenario, p1, seed):
    """``Game.run`` (one compiled call) ends in exactly the state the Python-driven loop reaches."""
    a = Game(scenario, "rush", p1, max_cycles=200, seed=seed).run()
    b = Game(scenario, "rush", p1, max_cycles=200, seed=seed)
    while not b.done:
        b.give_orders()
        b.cycle()
    assert (a.state.units == b.state.units).all() and (a.state.glob == b.state.glob).all()
    assert a.over == b.over


def test_reset_replays_identically():
    g = Game(Scenario.default().with_utt(3), seed=1).run()
    first = g.state.units.copy(), g.state.glob.copy()
    g.reset(seed=1).run()
    assert (g.state.units == first[0]).all() and (g.state.glob == first[1]).all()
