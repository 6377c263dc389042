"""The abstraction layer's economy actions: ``Harvest``, ``Train`` and ``Build`` (``src/ai/abstraction/``) and
``findBuildingPosition`` (docs/rules.md, "The abstraction layer's economy actions").

Each ``*_execute`` is the abstract action's ``execute(gs, ru)`` for an idle unit: ``(action type, param, x, y)``,
type -1 for ``null`` (the unit then gets NONE(10) from ``fillWithNones``). Reservations are :mod:`.reservations`'.
"""

from __future__ import annotations

from .._jit import kernel, leaf_kernel
from .layout import (
    A_HARVEST,
    A_MOVE,
    A_PRODUCE,
    A_RETURN,
    DOWN,
    G_H,
    G_N,
    G_W,
    GR_OCC,
    GR_RESERVED,
    GR_TERRAIN,
    LEFT,
    RIGHT,
    T_CAN_HARVEST,
    T_IS_RESOURCE,
    U_AA_BASE,
    U_AA_TARGET,
    U_AA_UTYPE,
    U_AA_X,
    U_AA_Y,
    U_ALIVE,
    U_PLAYER,
    U_RES,
    U_TYPE,
    U_X,
    U_Y,
    UP,
)
from .reservations import action_allowed, path_step
from .rules import marked, move_target
from .state import State


@leaf_kernel
def direction_to(s: State, u: int, x: int, y: int) -> int:
    """The direction from unit ``u`` to the orthogonally adjacent cell (x, y), or -1 if it is not adjacent (the
    four tests of Harvest.java:78-85 / Build.java:72-79)."""
    dx = x - s.units[u, U_X]
    dy = y - s.units[u, U_Y]
    if dx == 0 and dy == -1:
        return UP
    if dx == 1 and dy == 0:
        return RIGHT
    if dx == 0 and dy == 1:
        return DOWN
    if dx == -1 and dy == 0:
        return LEFT
    return -1


@kernel
def _go_or_act(s: State, u: int, x: int, y: int, atype: int, ptype: int) -> tuple:
    """The shared body of Harvest and Build: A*'s step towards a cell next to (x, y) (``findPathToAdjacentPosition``,
    range 1) if there is one (``null`` unless ``isUnitActionAllowed``), else ``atype`` (of type ``ptype``) towards
    (x, y) when the unit is next to it (a Build's PRODUCE only if allowed), else ``null``."""
    d = path_step(s, u, x, y, 1)
    if d >= 0:
        if action_allowed(s, u, A_MOVE, d, 0):
            return A_MOVE, d, 0, 0
        return -1, 0, 0, 0
    d = direction_to(s, u, x, y)
    if d < 0 or (atype == A_PRODUCE and not action_allowed(s, u, A_PRODUCE, d, ptype)):
        return -1, 0, 0, 0
    return atype, d, ptype, 0


@kernel
def harvest_execute(s: State, u: int) -> tuple:
    """``Harvest.execute`` (Harvest.java:66-106): a Worker carrying nothing walks next to its Resource and harvests
    it; one carrying resources walks next to its base (where that unit is, or was when it died) and returns them."""
    units = s.units
    v = units[u, U_AA_TARGET] if units[u, U_RES] == 0 else units[u, U_AA_BASE]
    atype = A_HARVEST if units[u, U_RES] == 0 else A_RETURN
    return _go_or_act(s, u, units[v, U_X], units[v, U_Y], atype, 0)


@kernel
def build_execute(s: State, u: int) -> tuple:
    """``Build.execute`` (Build.java:60-84): walk next to the site, then PRODUCE the building towards it."""
    units = s.units
    return _go_or_act(s, u, units[u, U_AA_X], units[u, U_AA_Y], A_PRODUCE, units[u, U_AA_UTYPE])


@leaf_kernel
def build_completed(s: State, u: int) -> bool:
    """``Build.completed`` (Build.java:33-38): any unit stands on the site (never for a site off the board)."""
    x, y = s.units[u, U_AA_X], s.units[u, U_AA_Y]
    if x < 0 or y < 0 or x >= s.glob[G_W] or y >= s.glob[G_H]:
        return False
    return s.grid[GR_OCC, x + y * s.glob[G_W]] >= 0


@kernel
def train_score(s: State, x: int, y: int, ptype: int, p: int) -> int:
    """``Train.score`` (Train.java:100-129): minus the Manhattan distance from (x, y) to the closest Resource for a
    type that harvests, else to the closest unit of another player (0 when there is none)."""
    units, glob, utt = s.units, s.glob, s.utt
    harvester = utt[ptype, T_CAN_HARVEST] == 1
    best = -1
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0:
            continue
        if harvester:
            if utt[units[v, U_TYPE], T_IS_RESOURCE] == 0:
                continue
        elif units[v, U_PLAYER] < 0 or units[v, U_PLAYER] == p:
            continue
        d = abs(units[v, U_X] - x) + abs(units[v, U_Y] - y)
        if best < 0 or d < best:
            best = d
    return -max(best, 0)


@kernel
def train_execute(s: State, u: int) -> tuple:
    """``Train.execute`` (Train.java:50-98): PRODUCE towards the free neighbour cell (``GameState.free``: no wall,
    no unit, no MOVE or PRODUCE in progress into it) of the highest :func:`train_score`, the first of up, right,
    down, left on ties; ``null`` when none is free or the PRODUCE is not ``isUnitActionAllowed``. The caller marks
    the Train completed whatever it returns."""
    units, grid, glob = s.units, s.grid, s.glob
    ptype = units[u, U_AA_UTYPE]
    cells = glob[G_W] * glob[G_H]
    best_d = -1
    best_score = -1
    for d in range(4):  # UP, RIGHT, DOWN, LEFT
        c = move_target(s, u, d)
        if c < 0 or grid[GR_TERRAIN, c] != 0 or grid[GR_OCC, c] >= 0 or marked(grid, GR_RESERVED, cells, c):
            continue
        score = train_score(s, c % glob[G_W], c // glob[G_W], ptype, units[u, U_PLAYER])
        if score > best_score or best_d == -1:
            best_score = score
            best_d = d
    if best_d >= 0 and action_allowed(s, u, A_PRODUCE, best_d, ptype):
        return A_PRODUCE, best_d, ptype, 0
    return -1, 0, 0, 0


@leaf_kernel
def _site_free(s: State, x: int, y: int, r0: int, r1: int) -> bool:
    """A cell of :func:`find_building_position`'s rings: on the board, not reserved, no wall and no unit
    (``PhysicalGameState.getAllFree``, PhysicalGameState.java:491-504)."""
    w = s.glob[G_W]
    if x < 0 or y < 0 or x >= w or y >= s.glob[G_H]:
        return False
    c = x + y * w
    return c != r0 and c != r1 and s.grid[GR_TERRAIN, c] == 0 and s.grid[GR_OCC, c] < 0


@kernel
def find_building_position(s: State, r0: int, r1: int, x0: int, y0: int) -> int:
    """``AbstractionLayerAI.findBuildingPosition`` (AbstractionLayerAI.java:143-229): the cell index of the first
    free cell (:func:`_site_free`; ``r0``, ``r1`` the cells reserved earlier in this getAction, -1 for none) on the
    square rings l = 1 .. max(w, h) - 1 around (x0, y0), each ring scanned as its top row (left to right), right
    column (top to bottom), bottom row, left column; -1 when none is free."""
    w, h = s.glob[G_W], s.glob[G_H]
    for ring in range(1, max(w, h)):
        for side in range(4):
            for k in range(-ring, ring + 1):
                if side == 0:
                    x, y = x0 + k, y0 - ring
                elif side == 1:
                    x, y = x0 + ring, y0 + k
                elif side == 2:
                    x, y = x0 + k, y0 + ring
                else:
                    x, y = x0 - ring, y0 + k
                if _site_free(s, x, y, r0, r1):
                    return x + y * w
    return -1
