"""The AbstractionLayerAI machinery (``src/ai/abstraction/``, docs/rules.md) and the scripted policies.

Each unit has at most one abstract action (Attack a unit, Idle, or MoveNear a unit), kept in insertion order as
``AbstractionLayerAI.actions`` (a LinkedHashMap) does: giving a unit a new abstract action keeps its place, an entry
deleted because its target died is re-inserted at the end. ``translate_actions`` turns them into the player's
PlayerAction every cycle, and idle units without an order get NONE(10).

Policies (``layout.P_*``): ``rush`` = every idle Light/Heavy/Ranged attacks the closest enemy (Manhattan distance,
first in unit-list order wins ties) - the combat part of LightRush; ``hold`` = MicroRTS ``Idle`` for every unit that
can attack, Workers included (attack the first enemy in range, never move); ``idle`` = PassiveAI (everyone waits);
``focus`` = focus fire (every idle Light/Heavy/Ranged attacks the weakest enemy unit, closest on ties; buildings when
no unit is left, not a MicroRTS script); ``external`` = abstract actions set by the caller (the env), then
translated; ``raw`` = unit actions set by the caller.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel, leaf_kernel
from .layout import (
    A_ATTACK,
    A_IDLE,
    A_MOVE,
    A_NONE,
    AA_ATTACK,
    AA_IDLE,
    AA_MOVE_NEAR,
    AA_NONE,
    G_AA_SEQ,
    G_FOG,
    G_H,
    G_N,
    G_PA_N,
    G_PF,
    G_W,
    GR_OCC,
    GR_ORDER,
    GR_RESERVED,
    GR_RU,
    GR_TERRAIN,
    NONE_DURATION,
    P_FOCUS,
    P_HOLD,
    P_IDLE,
    P_RAW,
    P_RUSH,
    PA_PARAM,
    PA_TYPE,
    PA_UNIT,
    PA_X,
    PA_Y,
    T_CAN_ATTACK,
    T_CAN_HARVEST,
    T_RANGE,
    T_SIGHT,
    U_A_PARAM,
    U_A_TYPE,
    U_AA_RANGE,
    U_AA_SEQ,
    U_AA_TARGET,
    U_AA_TYPE,
    U_ALIVE,
    U_HP,
    U_MARK,
    U_PLAYER,
    U_TYPE,
    U_X,
    U_Y,
)
from .pathfinding import find_path
from .random_ai import is_random_ai, random_ai_action
from .rules import insert_in_order, mark, marked, move_target, new_round, put_in_order
from .state import State


@leaf_kernel
def set_abstract_action(s: State, u: int, aa: int, target: int, sq_range: int) -> None:
    """``actions.put(u, new AbstractAction(...))`` (``rules.put_in_order``: a unit without an entry goes to the end
    of the order). ``target`` is a unit index (-1 for Idle); ``sq_range`` the squared goal range of a MoveNear."""
    units = s.units
    put_in_order(s, u, units[u, U_AA_TYPE] == AA_NONE, U_AA_SEQ, G_AA_SEQ)
    units[u, U_AA_TYPE] = aa
    units[u, U_AA_TARGET] = target
    units[u, U_AA_RANGE] = sq_range


@leaf_kernel
def in_sight(s: State, w: int, v: int) -> bool:
    """Whether unit ``v`` is within unit ``w``'s sight radius (squared Euclidean, as MicroRTS's
    ``PartiallyObservableGameState``)."""
    units, utt = s.units, s.utt
    r = utt[units[w, U_TYPE], T_SIGHT]
    dx = units[v, U_X] - units[w, U_X]
    dy = units[v, U_Y] - units[w, U_Y]
    return dx * dx + dy * dy <= r * r


@kernel
def visible_to(s: State, p: int, v: int) -> bool:
    """Whether unit ``v`` is in sight of some unit of player ``p``."""
    units, glob = s.units, s.glob
    for w in range(glob[G_N]):
        if units[w, U_ALIVE] == 1 and units[w, U_PLAYER] == p and in_sight(s, w, v):
            return True
    return False


@kernel
def closest_enemy(s: State, u: int, kind: int, fog: bool) -> int:
    """The enemy unit closest to ``u`` by Manhattan distance, first in unit-list order on ties (strict ``<``),
    or -1. ``kind``: 0 any enemy (LightRush), 1 mobile units only, 2 buildings (immobile, non-Resource) only.
    With ``fog`` and partial observability on (``G_FOG``) player 0 only considers enemies it can see."""
    units, glob = s.units, s.glob
    best = -1
    best_d = 1 << 30
    p = units[u, U_PLAYER]
    hidden = fog and glob[G_FOG] == 1 and p == 0
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0 or units[v, U_PLAYER] < 0 or units[v, U_PLAYER] == p:
            continue
        building = is_building(units[v, U_TYPE])
        if (kind == 1 and building) or (kind == 2 and not building):
            continue
        d = abs(units[v, U_X] - units[u, U_X]) + abs(units[v, U_Y] - units[u, U_Y])
        if d < best_d and not (hidden and not visible_to(s, p, v)):
            best_d = d
            best = v
    return best


@kernel
def weakest_enemy(s: State, u: int) -> int:
    """Focus fire: the enemy non-building unit with the fewest hit points, then the closest (Manhattan), then the
    first in unit-list order; or -1."""
    units, glob = s.units, s.glob
    best = -1
    p = units[u, U_PLAYER]
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0 or units[v, U_PLAYER] < 0 or units[v, U_PLAYER] == p:
            continue
        if is_building(units[v, U_TYPE]):
            continue
        if best < 0 or units[v, U_HP] < units[best, U_HP]:
            best = v
        elif units[v, U_HP] == units[best, U_HP]:
            dv = abs(units[v, U_X] - units[u, U_X]) + abs(units[v, U_Y] - units[u, U_Y])
            db = abs(units[best, U_X] - units[u, U_X]) + abs(units[best, U_Y] - units[u, U_Y])
            if dv < db:
                best = v
    return best


@leaf_kernel
def is_building(t: int) -> bool:
    """Base (1) and Barracks (2) are the combat subset's buildings."""
    return t == 1 or t == 2


@kernel
def _begin_decision(s: State) -> None:
    """Before a player's first abstract action executes: ``GR_RESERVED`` = the cells of in-progress moves,
    ``GR_RU`` empty."""
    units, grid, glob = s.units, s.grid, s.glob
    cells = glob[G_W] * glob[G_H]
    new_round(grid, GR_RESERVED, cells)
    new_round(grid, GR_RU, cells)
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 1 and units[v, U_A_TYPE] == A_MOVE:
            mark(grid, GR_RESERVED, cells, move_target(s, v, units[v, U_A_PARAM]))


@leaf_kernel
def _move_allowed(s: State, u: int, direction: int) -> bool:
    """``GameState.isUnitActionAllowed`` for a move: destination inside, no wall, no unit, not reserved."""
    grid, glob = s.grid, s.glob
    c = move_target(s, u, direction)
    return (
        c >= 0
        and grid[GR_TERRAIN, c] == 0
        and grid[GR_OCC, c] < 0
        and not marked(grid, GR_RESERVED, glob[G_W] * glob[G_H], c)
    )


@kernel
def _approach(s: State, u: int, target: int, sq_range: int) -> int:
    """One pathfinder step of ``u`` towards a cell within ``sq_range`` of ``target``'s cell, if allowed, else -1."""
    units, grid, glob = s.units, s.grid, s.glob
    d = find_path(
        grid,
        glob[G_PF],
        glob[G_W],
        glob[G_H],
        units[u, U_X],
        units[u, U_Y],
        units[target, U_X],
        units[target, U_Y],
        sq_range,
    )
    if d >= 0 and _move_allowed(s, u, d):
        return d
    return -1


@kernel
def _execute_abstract(s: State, u: int) -> tuple:
    """``AbstractAction.execute`` for an idle unit: (action type, param, x, y), type -1 for null (-> NONE(10))."""
    units, glob, utt = s.units, s.glob, s.utt
    aa = units[u, U_AA_TYPE]
    t = units[u, U_TYPE]
    if aa == AA_ATTACK:
        v = units[u, U_AA_TARGET]
        dx = units[v, U_X] - units[u, U_X]
        dy = units[v, U_Y] - units[u, U_Y]
        r = utt[t, T_RANGE]
        if dx * dx + dy * dy <= r * r:
            return A_ATTACK, 0, units[v, U_X], units[v, U_Y]
        d = _approach(s, u, v, r * r)
        if d >= 0:
            return A_MOVE, d, 0, 0
    elif aa == AA_IDLE:
        if utt[t, T_CAN_ATTACK] == 1:
            r = utt[t, T_RANGE]
            p = units[u, U_PLAYER]
            for v in range(glob[G_N]):
                if units[v, U_ALIVE] == 1 and units[v, U_PLAYER] >= 0 and units[v, U_PLAYER] != p:
                    dx = units[v, U_X] - units[u, U_X]
                    dy = units[v, U_Y] - units[u, U_Y]
                    if dx * dx + dy * dy <= r * r:
                        return A_ATTACK, 0, units[v, U_X], units[v, U_Y]
    elif aa == AA_MOVE_NEAR:
        d = _approach(s, u, units[u, U_AA_TARGET], units[u, U_AA_RANGE])
        if d >= 0:
            return A_MOVE, d, 0, 0
    return -1, 0, 0, 0


@leaf_kernel
def _abstract_completed(units: np.ndarray, u: int) -> bool:
    """``AbstractAction.completed``: an Attack or MoveNear whose target unit is gone; Idle never completes."""
    aa = units[u, U_AA_TYPE]
    if aa == AA_ATTACK or aa == AA_MOVE_NEAR:
        return units[units[u, U_AA_TARGET], U_ALIVE] == 0
    return False


@kernel
def fill_with_nones(s: State, p: int) -> None:
    """``PlayerAction.fillWithNones(gs, p, 10)``: every idle unit of ``p`` without an order gets NONE(10)."""
    units, glob, pa = s.units, s.glob, s.pa
    n = glob[G_PA_N + p]
    for k in range(n):
        units[pa[p, k, PA_UNIT], U_MARK] = 1
    for u in range(glob[G_N]):
        if (
            units[u, U_ALIVE] == 1
            and units[u, U_PLAYER] == p
            and units[u, U_A_TYPE] == A_IDLE
            and units[u, U_MARK] == 0
        ):
            pa[p, n, PA_UNIT] = u
            pa[p, n, PA_TYPE] = A_NONE
            pa[p, n, PA_PARAM] = NONE_DURATION
            pa[p, n, PA_X] = 0
            pa[p, n, PA_Y] = 0
            n += 1
        units[u, U_MARK] = 0
    glob[G_PA_N + p] = n


@kernel
def translate_actions(s: State, p: int) -> None:
    """``AbstractionLayerAI.translateActions`` (AbstractionLayerAI.java:58-113) into ``pa[p]``."""
    units, grid, glob, pa = s.units, s.grid, s.glob, s.pa
    n = 0
    for u in range(glob[G_N]):
        if units[u, U_PLAYER] != p or units[u, U_AA_TYPE] == AA_NONE:
            continue
        if units[u, U_ALIVE] == 0:
            units[u, U_AA_TYPE] = AA_NONE  # the unit is dead: delete its entry
            continue
        n = insert_in_order(s, n, u, U_AA_SEQ)
    n_desires = 0
    free_ready = False
    for k in range(n):
        u = grid[GR_ORDER, k]
        if _abstract_completed(units, u):
            units[u, U_AA_TYPE] = AA_NONE
            continue
        if units[u, U_A_TYPE] != A_IDLE:
            continue
        if not free_ready:  # the reservation planes are needed only once some unit decides
            _begin_decision(s)
            free_ready = True
        atype, param, x, y = _execute_abstract(s, u)
        if atype < 0:
            continue
        pa[p, n_desires, PA_UNIT] = u
        pa[p, n_desires, PA_TYPE] = atype
        pa[p, n_desires, PA_PARAM] = param
        pa[p, n_desires, PA_X] = x
        pa[p, n_desires, PA_Y] = y
        n_desires += 1
        if atype == A_MOVE:
            mark(grid, GR_RU, glob[G_W] * glob[G_H], move_target(s, u, param))
    # compose desires that are consistent with the in-progress reservations and each other
    kept = 0
    for k in range(n_desires):
        if pa[p, k, PA_TYPE] == A_MOVE:
            c = move_target(s, pa[p, k, PA_UNIT], pa[p, k, PA_PARAM])
            if marked(grid, GR_RESERVED, glob[G_W] * glob[G_H], c):
                continue
            mark(grid, GR_RESERVED, glob[G_W] * glob[G_H], c)
        for f in range(5):
            pa[p, kept, f] = pa[p, k, f]
        kept += 1
    glob[G_PA_N + p] = kept
    fill_with_nones(s, p)


@kernel
def scripted_orders(s: State, p: int, policy: int) -> None:
    """Give abstract actions to player ``p``'s idle units as ``policy`` dictates: Light/Heavy/Ranged units under
    rush and focus, every unit that can attack (Workers too) under hold."""
    units, glob, utt = s.units, s.glob, s.utt
    if policy != P_RUSH and policy != P_HOLD and policy != P_FOCUS:
        return
    for u in range(glob[G_N]):
        if units[u, U_ALIVE] == 0 or units[u, U_PLAYER] != p or units[u, U_A_TYPE] != A_IDLE:
            continue
        t = units[u, U_TYPE]
        if utt[t, T_CAN_ATTACK] == 0:
            continue
        if policy == P_HOLD:  # Idle for every unit that can attack, Workers included
            set_abstract_action(s, u, AA_IDLE, -1, 0)
            continue
        if utt[t, T_CAN_HARVEST] == 1:  # rush and focus: Light, Heavy and Ranged only (LightRush's melee units)
            continue
        v = -1
        if policy == P_FOCUS:
            v = weakest_enemy(s, u)
        if v < 0:
            v = closest_enemy(s, u, 0, False)
        if v >= 0:
            set_abstract_action(s, u, AA_ATTACK, v, 0)


@kernel
def player_action(s: State, p: int, policy: int) -> None:
    """``ai.getAction(p, gs)``: the PlayerAction of player ``p`` under ``policy`` into ``pa[p]`` (a ``raw``
    player's PlayerAction was set by the caller and is left as it is)."""
    glob = s.glob
    if policy == P_RAW:
        return
    if policy == P_IDLE:
        glob[G_PA_N + p] = 0
        fill_with_nones(s, p)
        return
    if is_random_ai(policy):
        random_ai_action(s, p, policy)
        return
    scripted_orders(s, p, policy)
    translate_actions(s, p)
