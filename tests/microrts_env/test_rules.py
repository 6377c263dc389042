"""Hand-worked MicroRTS rule cases (docs/rules.md), each checked against the numbers worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from microrts_env import Game
from microrts_env.engine import layout as L
from microrts_env.engine.rules import can_execute
from tests.helpers import advance, raw_game, tiny

MOVE, ATTACK, NONE = L.A_MOVE, L.A_ATTACK, L.A_NONE


def unit(game: Game, i: int) -> np.ndarray:
    return game.state.units[i]


def step(game: Game, p0=(), p1=()) -> None:
    game.set_actions(0, list(p0))
    game.set_actions(1, list(p1))
    game.give_orders()
    game.cycle()


@pytest.mark.parametrize(
    "dx,dy,ok",
    [
        (3, 0, True),
        (0, 3, True),
        (2, 2, True),
        (1, 2, True),
        (2, 1, True),
        (1, 1, True),
        (1, 0, True),
        (0, -3, True),
        (-2, -2, True),
        (3, 1, False),
        (1, 3, False),
        (2, 3, False),
        (3, 2, False),
        (3, 3, False),
    ],
)
def test_ranged_attack_range_is_squared_euclidean(dx, dy, ok):
    g = raw_game(tiny(7, 7, (0, "Ranged", 3, 3), (1, "Light", 3 + dx, 3 + dy)))
    s = g.state
    assert bool(can_execute(s.arrays, 0, ATTACK, 0, 3 + dx, 3 + dy)) == ok


@pytest.mark.parametrize(
    "dx,dy,ok", [(1, 0, True), (0, 1, True), (-1, 0, True), (0, -1, True), (1, 1, False), (2, 0, False)]
)
def test_melee_attacks_only_orthogonal_neighbours(dx, dy, ok):
    g = raw_game(tiny(5, 5, (0, "Light", 2, 2), (1, "Light", 2 + dx, 2 + dy)))
    s = g.state
    assert bool(can_execute(s.arrays, 0, ATTACK, 0, 2 + dx, 2 + dy)) == ok


def test_own_units_and_empty_cells_cannot_be_attacked():
    g = raw_game(tiny(5, 5, (0, "Light", 2, 2), (0, "Light", 3, 2), (1, "Light", 0, 0)))
    s = g.state
    assert not can_execute(s.arrays, 0, ATTACK, 0, 3, 2)
    assert not can_execute(s.arrays, 0, ATTACK, 0, 2, 1)


def test_mutual_kill_is_a_draw():
    """Two 2-hp Lights attack each other at t=0: both attacks land at t=5 (the second by a dead attacker)."""
    g = raw_game(tiny(4, 1, (0, "Light", 1, 0, 2), (1, "Light", 2, 0, 2)))
    step(g, [(0, ATTACK, 0, 2, 0)], [(1, ATTACK, 0, 1, 0)])
    advance(g, 3)
    assert g.state.time == 4 and not g.over
    advance(g, 1)
    assert g.state.time == 5 and g.over and g.winner() == -1
    ev = g.state.events[: g.state.glob[L.G_N_EVENTS]]
    assert ev[:, L.E_BY].tolist() == [0, 1]
    assert ev[:, L.E_ATTACKER_ALIVE].tolist() == [1, 0]
    assert g.state.tally(L.G_KILLS) == [1, 1] and g.state.tally(L.G_DEAD_ATTACKS) == [0, 1]


def test_attack_misses_a_unit_that_moved_away():
    """Target's move (issued t=0, Light moveTime 8) lands at t=8; the attack issued at t=4 lands at t=9: miss."""
    g = raw_game(tiny(4, 1, (0, "Light", 0, 0), (1, "Light", 1, 0)))
    step(g, [(0, NONE, 4, 0, 0)], [(1, MOVE, L.RIGHT, 0, 0)])
    advance(g, 3)
    step(g, [(0, ATTACK, 0, 1, 0)])  # t=4: the target still stands in (1,0) and is attackable
    advance(g, 3)
    assert (unit(g, 1)[L.U_X], g.state.time) == (2, 8)
    advance(g, 1)
    ev = g.state.events[0]
    assert g.state.time == 9 and ev[L.E_VICTIM] == -1 and unit(g, 1)[L.U_HP] == 4
    assert g.state.tally(L.G_ATTACKS) == [1, 0] and g.state.tally(L.G_HITS) == [0, 0]


def test_move_completing_in_the_attacks_cycle_executes_first():
    """Move issued t=0 lands t=8; attack issued t=3 lands t=8 too, but executes after the older move: miss."""
    g = raw_game(tiny(4, 1, (0, "Light", 0, 0), (1, "Light", 1, 0)))
    step(g, [(0, NONE, 3, 0, 0)], [(1, MOVE, L.RIGHT, 0, 0)])
    advance(g, 2)
    step(g, [(0, ATTACK, 0, 1, 0)])
    advance(g, 4)
    assert g.state.time == 8 and g.state.events[0, L.E_VICTIM] == -1


def test_cannot_enter_a_cell_that_is_being_vacated():
    """The leaver occupies its origin until its move completes: the follower's move is illegal -> NONE(ETA)."""
    g = raw_game(tiny(4, 1, (0, "Light", 0, 0), (0, "Light", 1, 0), (1, "Base", 3, 0)))
    step(g, [(1, MOVE, L.RIGHT, 0, 0), (0, MOVE, L.RIGHT, 0, 0)])
    u0 = unit(g, 0)
    assert (u0[L.U_A_TYPE], u0[L.U_A_PARAM], u0[L.U_I_TYPE], u0[L.U_I_REASON]) == (NONE, 8, MOVE, L.R_ILLEGAL)
    advance(g, 7)  # t=8: both the leaver's move and the follower's wait complete
    assert g.state.time == 8 and unit(g, 1)[L.U_X] == 2 and unit(g, 0)[L.U_A_TYPE] == L.A_IDLE
    step(g, [(0, MOVE, L.RIGHT, 0, 0)])  # now the cell is empty: legal
    assert unit(g, 0)[L.U_A_TYPE] == MOVE and unit(g, 0)[L.U_I_TIME] == -1


@pytest.mark.parametrize("t0,t1,wait", [("Light", "Light", 8), ("Heavy", "Light", 8), ("Ranged", "Heavy", 10)])
def test_same_cycle_conflict_cancels_both(t0, t1, wait):
    g = raw_game(tiny(3, 1, (0, t0, 0, 0), (1, t1, 2, 0)))
    step(g, [(0, MOVE, L.RIGHT, 0, 0)], [(1, MOVE, L.LEFT, 0, 0)])
    for i in (0, 1):
        u = unit(g, i)
        assert (u[L.U_A_TYPE], u[L.U_A_PARAM], u[L.U_I_REASON]) == (NONE, wait, L.R_CONFLICT)
    assert g.state.tally(L.G_CANCELLED) == [1, 1]
    advance(g, wait - 1)
    assert unit(g, 0)[L.U_A_TYPE] == L.A_IDLE and unit(g, 1)[L.U_A_TYPE] == L.A_IDLE
    assert unit(g, 0)[L.U_X] == 0 and unit(g, 1)[L.U_X] == 2


@pytest.mark.parametrize("conflict", [2, 3])
def test_cancel_random_and_alternating_cancel_exactly_one(conflict):
    winners = []
    for seed in range(12):
        g = raw_game(tiny(3, 1, (0, "Light", 0, 0), (1, "Light", 2, 0), conflict=conflict), seed=seed)
        step(g, [(0, MOVE, L.RIGHT, 0, 0)], [(1, MOVE, L.LEFT, 0, 0)])
        moving = [i for i in (0, 1) if unit(g, i)[L.U_A_TYPE] == MOVE]
        assert len(moving) == 1
        winners.append(moving[0])
    if conflict == 3:  # counter 0 is even: the new (player 1's) move is cancelled
        assert set(winners) == {0}
    else:
        assert set(winners) == {0, 1}


def test_move_into_an_older_reservation_becomes_none_minus_one():
    g = raw_game(tiny(3, 2, (0, "Light", 0, 0), (0, "Heavy", 2, 1), (1, "Base", 0, 1)))
    step(g, [(0, MOVE, L.RIGHT, 0, 0)])  # reserves (1,0) until t=8
    step(g, [(1, MOVE, L.UP, 0, 0)])  # t=1: (2,0) free -> fine
    g2 = raw_game(tiny(3, 2, (0, "Light", 0, 0), (0, "Heavy", 1, 1), (1, "Base", 2, 1)))
    step(g2, [(0, MOVE, L.RIGHT, 0, 0)])
    g2.set_actions(0, [(1, MOVE, L.UP, 0, 0)])  # t=1: (1,0) is reserved by the Light's older move
    g2.set_actions(1, [])
    g2.give_orders()
    u = unit(g2, 1)
    assert (u[L.U_A_TYPE], u[L.U_A_PARAM], u[L.U_I_REASON]) == (NONE, -1, L.R_ILLEGAL)
    g2.cycle()  # NONE(-1) is due at once
    assert unit(g2, 1)[L.U_A_TYPE] == L.A_IDLE and unit(g, 1)[L.U_A_TYPE] == MOVE


def test_lone_base_keeps_a_player_alive():
    g = Game(tiny(3, 1, (0, "Heavy", 0, 0), (1, "Base", 1, 0, 4)), "rush", "idle")
    g.give_orders()
    g.cycle()
    assert not g.over and g.winner() == -1
    while not g.done:
        g.give_orders()
        g.cycle()
    assert g.over and g.winner() == 0 and g.state.time == 5  # Heavy (4 dmg) kills the 4-hp Base at t=5


def test_empty_opponent_means_game_over_after_first_cycle():
    g = Game(tiny(3, 1, (0, "Light", 0, 0)), "rush", "rush").run()
    assert g.over and g.winner() == 0 and g.state.time == 1


def test_max_cycles_cap_is_a_time_out():
    g = Game(tiny(5, 1, (0, "Light", 0, 0), (1, "Light", 4, 0)), "idle", "idle", max_cycles=37).run()
    assert g.state.time == 37 and not g.over and g.winner() == -1


def test_v3_damage_is_uniform_in_range_and_seeded():
    def damages(seed):
        out = []
        g = raw_game(tiny(2, 1, (0, "Heavy", 0, 0), (1, "Base", 1, 0, 10_000), utt_version=3), seed=seed)
        for _ in range(700):
            step(g, [(0, ATTACK, 0, 1, 0)])
            advance(g, 4)
            out.append(int(g.state.events[0, L.E_DMG]))
        return out

    a = damages(7)
    assert a == damages(7) and a != damages(8)
    counts = np.bincount(a, minlength=7)
    assert set(a) == set(range(7)) and counts.min() > 60  # 700 draws over {0..6}, 100 expected each
