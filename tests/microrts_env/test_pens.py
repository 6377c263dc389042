"""The positive control's layouts, ``pens_base_open`` and ``pens_units_open`` (docs/envs.md, "Scenarios";
docs/results/positive_control): two walled pens, one around the Red Base and one around nine Red Workers, each
layout with exactly one door open. What makes them a control is checked here: the two hold the same units in the
same order (so they can be one ``EpisodeSpec.scenarios`` draw), differ only in their door cells, and everything in
the sealed pen is out of every unit's attack range from every cell Blue can reach, over every start a jitter of 1
gives."""

from __future__ import annotations

from collections import deque

from microrts_env import EpisodeSpec, Scenario
from microrts_env.engine import layout as L
from microrts_env.engine.utt import type_id, unit_type_table

PENS = ("pens_base_open", "pens_units_open")
DOORS = {(10, 2), (2, 9), (2, 10)}  # the Base pen's door, the Worker pen's two-cell door
JITTER = 1


def _cells_near(sc: Scenario, x: int, y: int, walls: set[tuple[int, int]]) -> list[tuple[int, int]]:
    """The free cells within Chebyshev distance ``JITTER`` of (x, y): where a random start may put a unit there."""
    return [
        (x + dx, y + dy)
        for dx in range(-JITTER, JITTER + 1)
        for dy in range(-JITTER, JITTER + 1)
        if 0 <= x + dx < sc.width and 0 <= y + dy < sc.height and (x + dx, y + dy) not in walls
    ]


def _reachable(sc: Scenario) -> set[tuple[int, int]]:
    """Every cell a Blue unit can walk to from any of its jittered starts (units are not obstacles: an
    over-estimate)."""
    walls = set(sc.walls)
    start = [c for u in sc.units if u.player == 0 for c in _cells_near(sc, u.x, u.y, walls)]
    seen, todo = set(start), deque(start)
    while todo:
        x, y = todo.popleft()
        for cell in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if 0 <= cell[0] < sc.width and 0 <= cell[1] < sc.height and cell not in walls and cell not in seen:
                seen.add(cell)
                todo.append(cell)
    return seen


def test_the_pens_hold_the_same_units_and_differ_only_in_their_doors():
    base, units = (Scenario.named(name) for name in PENS)
    assert base.units == units.units and (base.width, base.height, base.utt_version) == (16, 16, 1)
    assert set(base.walls) ^ set(units.walls) == DOORS
    assert EpisodeSpec(scenarios=PENS).game_scenarios == (base, units)


def test_everything_in_the_sealed_pen_is_out_of_range_from_every_reachable_cell():
    table = unit_type_table(1)
    reach = max(int(table[type_id(name), L.T_RANGE]) for name in ("Worker", "Light", "Heavy", "Ranged"))
    assert reach == 3  # the Ranged's: squared distances above 9 are out of range
    sealed_types = {}
    for name in PENS:
        sc = Scenario.named(name)
        walls, reachable = set(sc.walls), _reachable(sc)
        sealed = [u for u in sc.units if u.player == 1 and not set(_cells_near(sc, u.x, u.y, walls)) & reachable]
        sealed_types[name] = {u.type for u in sealed}
        for u in sealed:
            d2 = min((cx - x) ** 2 + (cy - y) ** 2 for cx, cy in _cells_near(sc, u.x, u.y, walls) for x, y in reachable)
            assert d2 >= 16 > reach**2, (name, u)
        open_red = [u for u in sc.units if u.player == 1 and u not in sealed]
        assert open_red and sealed, name  # one pen open, the other sealed
    assert sealed_types == {"pens_base_open": {"Worker"}, "pens_units_open": {"Base"}}
