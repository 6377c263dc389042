"""``Unit.getUnitActions`` (engine/unit_actions.py): Java's list order on hand-worked boards, and the list is exactly
the set of actions ``rules.can_execute`` accepts, on random boards in the middle of random games."""

from __future__ import annotations

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st

from microrts_env import Game, Scenario, UnitSpec
from microrts_env.engine import layout as L
from microrts_env.engine.rules import can_execute
from microrts_env.engine.unit_actions import action_at, unit_actions
from tests.microrts_env.test_properties import scenarios

NONE10 = (L.A_NONE, 10, 0, 0)
UP, RIGHT, DOWN, LEFT = L.UP, L.RIGHT, L.DOWN, L.LEFT


def listed(game: Game, u: int, none_duration: int = 10) -> list[tuple[int, int, int, int]]:
    """Unit ``u``'s list, each entry ``(action type, param, x, y)``."""
    s = game.state.arrays
    n = unit_actions(s, u, none_duration)
    return [tuple(int(v) for v in action_at(s, k)) for k in range(n)]


def board(*units: UnitSpec, walls=(), resources=(0, 0), utt_version: int = 1, w: int = 5, h: int = 5) -> Game:
    return Game(Scenario(w, h, units, tuple(walls), utt_version, resources=resources), "raw", "raw")


def test_a_worker_lists_attack_harvest_produce_move_then_none():
    # Worker (index 0) at (1, 1): a Resource up, an enemy right, its Base down, the left cell free; 5 resources pay
    # for a Barracks (5) but not a Base (10)
    game = board(
        UnitSpec(0, "Worker", 1, 1),
        UnitSpec(-1, "Resource", 1, 0, resources=10),
        UnitSpec(1, "Worker", 2, 1),
        UnitSpec(0, "Base", 1, 2),
        resources=(5, 0),
    )
    assert listed(game, 0) == [
        (L.A_ATTACK, 0, 2, 1),
        (L.A_HARVEST, UP, 0, 0),
        (L.A_PRODUCE, LEFT, L.BARRACKS, 0),
        (L.A_MOVE, LEFT, 0, 0),
        NONE10,
    ]


def test_a_carrying_worker_lists_returns_to_its_own_stockpiles_only():
    game = board(
        UnitSpec(0, "Worker", 2, 2, resources=1),
        UnitSpec(0, "Base", 2, 1),
        UnitSpec(1, "Base", 3, 2),  # an enemy Base: attacked, not returned to
        UnitSpec(-1, "Resource", 2, 3),  # no harvest while carrying
        UnitSpec(0, "Base", 1, 2),
    )
    assert listed(game, 0, 7) == [
        (L.A_ATTACK, 0, 3, 2),
        (L.A_RETURN, UP, 0, 0),
        (L.A_RETURN, LEFT, 0, 0),
        (L.A_NONE, 7, 0, 0),
    ]


def test_produce_lists_each_type_in_table_order_then_each_direction():
    # a Barracks in the corner (0, 0) with a wall right of it: Light, Heavy, Ranged, each down only
    game = board(UnitSpec(0, "Barracks", 0, 0), walls=[(1, 0)], resources=(3, 0))
    assert listed(game, 0) == [(L.A_PRODUCE, DOWN, t, 0) for t in (L.LIGHT, L.HEAVY, L.RANGED)] + [NONE10]
    # 2 resources: Light and Ranged (cost 2) but not Heavy (cost 3 in v2)
    game = board(UnitSpec(0, "Barracks", 2, 2), resources=(2, 0), utt_version=2)
    costs = {t: int(game.state.utt[t, L.T_COST]) for t in (L.LIGHT, L.HEAVY, L.RANGED)}
    affordable = [t for t in (L.LIGHT, L.HEAVY, L.RANGED) if costs[t] <= 2]
    assert affordable == [L.LIGHT, L.RANGED]
    assert listed(game, 0) == [(L.A_PRODUCE, d, t, 0) for t in affordable for d in (UP, RIGHT, DOWN, LEFT)] + [NONE10]


def test_a_ranged_unit_lists_its_targets_in_unit_list_order():
    # Ranged (range 3) at (2, 2); the enemies in list order, (4, 4) in range (4 + 4 = 8 <= 9)
    game = board(
        UnitSpec(1, "Worker", 4, 4),
        UnitSpec(1, "Light", 2, 1),
        UnitSpec(0, "Ranged", 2, 2),
        UnitSpec(1, "Heavy", 0, 0),  # 4 + 4 = 8 <= 9: in range
        UnitSpec(0, "Worker", 3, 2),  # own unit: no attack, blocks the move right
        UnitSpec(-1, "Resource", 1, 2),  # neutral: no attack, blocks the move left
        w=6,
        h=6,
    )
    assert listed(game, 2) == [
        (L.A_ATTACK, 0, 4, 4),
        (L.A_ATTACK, 0, 2, 1),
        (L.A_ATTACK, 0, 0, 0),
        (L.A_MOVE, DOWN, 0, 0),
        NONE10,
    ]


def test_a_base_lists_workers_only_when_paid_and_a_resource_lists_none():
    game = board(UnitSpec(0, "Base", 0, 4), UnitSpec(-1, "Resource", 4, 4, resources=5), resources=(1, 0))
    assert listed(game, 0) == [(L.A_PRODUCE, UP, L.WORKER, 0), (L.A_PRODUCE, RIGHT, L.WORKER, 0), NONE10]
    assert listed(game, 1) == [NONE10]
    game.state.glob[L.G_RES] = 0
    assert listed(game, 0) == [NONE10]


@st.composite
def economies(draw):
    """A random board of ``test_properties.scenarios`` with an economy: some units (not the first two) turned into
    Resources holding resources, Workers carrying some, and resources for both players."""
    base = draw(scenarios())
    units = list(base.units[:2])
    for u in base.units[2:]:
        if draw(st.booleans()):
            u = UnitSpec(-1, "Resource", u.x, u.y, resources=draw(st.integers(1, 9)))
        elif u.type == "Worker":
            u = replace(u, resources=draw(st.integers(0, 1)))
        units.append(u)
    resources = (draw(st.integers(0, 12)), draw(st.integers(0, 12)))
    return replace(base, units=tuple(units), resources=resources)


def candidates(game: Game, u: int) -> list[tuple[int, int, int, int]]:
    """Every action a unit could be given: NONE(10), a move, harvest or return each way, a produce of each type each
    way, an attack on each cell."""
    w, h = game.state.scenario.width, game.state.scenario.height
    out = [NONE10]
    out += [(a, d, 0, 0) for a in (L.A_MOVE, L.A_HARVEST, L.A_RETURN) for d in range(4)]
    out += [(L.A_PRODUCE, d, t, 0) for t in range(L.N_TYPES) for d in range(4)]
    out += [(L.A_ATTACK, 0, x, y) for x in range(w) for y in range(h)]
    return out


@settings(max_examples=120, deadline=None)
@given(economies(), st.integers(0, 40), st.integers(0, 2**31 - 1))
def test_the_list_is_exactly_the_executable_actions(scenario, cycles, seed):
    """After ``cycles`` cycles of RandomBiasedAI against itself (units carrying, producing, dying), every alive unit's
    list holds each executable action once, and nothing else."""
    game = Game(scenario, "RandomBiasedAI", "RandomBiasedAI", max_cycles=cycles, seed=seed)
    while not game.done:
        game.give_orders()
        game.cycle()
    s = game.state
    for u in s.alive():
        got = listed(game, int(u))
        assert len(set(got)) == len(got), f"unit {u} lists an action twice: {got}"
        executable = [a for a in candidates(game, int(u)) if can_execute(s.arrays, int(u), *a)]
        assert set(got) == set(executable), f"unit {u}: listed {got}, executable {executable}"
