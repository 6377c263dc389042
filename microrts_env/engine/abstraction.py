"""The AbstractionLayerAI machinery (``src/ai/abstraction/``, docs/rules.md) and the scripted policies.

Each unit has at most one abstract action (Attack a unit, Idle, MoveNear a unit, or the economy's Harvest, Train
and Build of :mod:`.economy`), kept in insertion order as
``AbstractionLayerAI.actions`` (a LinkedHashMap) does: giving a unit a new abstract action keeps its place, an entry
deleted because its target died is re-inserted at the end. ``translate_actions`` turns them into the player's
PlayerAction every cycle, and idle units without an order get NONE(10).

Policies (``layout.P_*``): ``rush`` = every idle Light/Heavy/Ranged attacks the closest enemy (Manhattan distance,
first in unit-list order wins ties) - the combat part of LightRush; ``hold`` = MicroRTS ``Idle`` for every unit that
can attack, Workers included (attack the first enemy in range, never move); ``idle`` = PassiveAI (everyone waits);
``focus`` = focus fire (every idle Light/Heavy/Ranged attacks the weakest enemy unit, closest on ties; buildings when
no unit is left, not a MicroRTS script); ``external`` = abstract actions set by the caller (the env), then
translated; ``raw`` = unit actions set by the caller. MicroRTS's own AIs (``WorkerRush``, ``LightRush``, ...) are
:mod:`.strategies`', which also dispatches every policy (``player_action``).
"""

from __future__ import annotations

from .._jit import kernel, leaf_kernel
from .economy import build_completed, build_execute, harvest_execute, train_execute
from .layout import (
    A_ATTACK,
    A_IDLE,
    A_MOVE,
    A_NONE,
    AA_ATTACK,
    AA_BUILD,
    AA_HARVEST,
    AA_IDLE,
    AA_MOVE_NEAR,
    AA_NONE,
    AA_TRAIN,
    G_AA_CHANGES,
    G_AA_SEQ,
    G_FOG,
    G_N,
    G_PA_N,
    GR_ORDER,
    NONE_DURATION,
    P_FOCUS,
    P_HOLD,
    P_RUSH,
    PA_PARAM,
    PA_TYPE,
    PA_UNIT,
    PA_X,
    T_CAN_ATTACK,
    T_CAN_HARVEST,
    T_RANGE,
    T_SIGHT,
    U_A_TYPE,
    U_AA_BASE,
    U_AA_DONE,
    U_AA_RANGE,
    U_AA_SEQ,
    U_AA_TARGET,
    U_AA_TYPE,
    U_AA_UTYPE,
    U_AA_X,
    U_AA_Y,
    U_ALIVE,
    U_HP,
    U_MARK,
    U_PLAYER,
    U_TYPE,
    U_X,
    U_Y,
)
from .reservations import action_allowed, begin_decision, claim_desire, desire_consistent, path_step
from .rules import add_unit_action, insert_in_order, put_in_order
from .state import State


@leaf_kernel
def put_abstract_action(s: State, u: int, aa: int, target: int, base: int, utype: int, x: int, y: int) -> None:
    """``actions.put(u, new AbstractAction(...))`` of any kind (``rules.put_in_order``: a unit without an entry goes
    to the end of the order, one with an entry keeps its place): ``target`` a unit index (-1 for none), ``base`` a
    Harvest's stockpile, ``utype`` the type of a Train or Build, (``x``, ``y``) a Build's site. An entry put with new
    contents (a fresh Train included) counts in ``glob[G_AA_CHANGES]``."""
    units, glob = s.units, s.glob
    new = units[u, U_AA_TYPE] == AA_NONE
    if (
        new
        or units[u, U_AA_TYPE] != aa
        or units[u, U_AA_TARGET] != target
        or units[u, U_AA_BASE] != base
        or units[u, U_AA_UTYPE] != utype
        or units[u, U_AA_X] != x
        or units[u, U_AA_Y] != y
        or units[u, U_AA_DONE] != 0
    ):
        glob[G_AA_CHANGES] += 1
    put_in_order(s, u, new, U_AA_SEQ, G_AA_SEQ)
    units[u, U_AA_TYPE] = aa
    units[u, U_AA_TARGET] = target
    units[u, U_AA_BASE] = base
    units[u, U_AA_UTYPE] = utype
    units[u, U_AA_X] = x
    units[u, U_AA_Y] = y
    units[u, U_AA_DONE] = 0


@leaf_kernel
def delete_abstract_action(s: State, u: int) -> None:
    """``actions.remove(u)``: unit ``u`` loses its abstract action (a change, if it had one)."""
    if s.units[u, U_AA_TYPE] != AA_NONE:
        s.units[u, U_AA_TYPE] = AA_NONE
        s.glob[G_AA_CHANGES] += 1


@leaf_kernel
def set_abstract_action(s: State, u: int, aa: int, target: int, sq_range: int) -> None:
    """An Attack, Idle or MoveNear for unit ``u`` of a tactical or external controller (``rules.put_in_order``, as
    :func:`put_abstract_action`, without counting the change: only a full-game AI's changes matter to the quiet-stretch
    skip): ``target`` is a unit index (-1 for Idle); ``sq_range`` the squared goal range of a MoveNear."""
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
def _approach(s: State, u: int, target: int, sq_range: int) -> int:
    """One pathfinder step of ``u`` towards a cell within ``sq_range`` of ``target``'s cell, if allowed, else -1."""
    units = s.units
    d = path_step(s, u, units[target, U_X], units[target, U_Y], sq_range)
    if d >= 0 and action_allowed(s, u, A_MOVE, d, 0):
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
    elif aa == AA_HARVEST:
        return harvest_execute(s, u)
    elif aa == AA_BUILD:
        return build_execute(s, u)
    elif aa == AA_TRAIN:
        units[u, U_AA_DONE] = 1  # completed = true, whatever execute returns (Train.java:87)
        glob[G_AA_CHANGES] += 1
        return train_execute(s, u)
    return -1, 0, 0, 0


@leaf_kernel
def _abstract_completed(s: State, u: int) -> bool:
    """``AbstractAction.completed``: an Attack, MoveNear or Harvest whose target unit is gone (Attack.java:30-34,
    Harvest.java:42-45), a Train that executed once (Train.java:29-31), a Build whose site holds a unit
    (``economy.build_completed``); Idle never completes."""
    units = s.units
    aa = units[u, U_AA_TYPE]
    if aa == AA_ATTACK or aa == AA_MOVE_NEAR or aa == AA_HARVEST:
        return units[units[u, U_AA_TARGET], U_ALIVE] == 0
    if aa == AA_TRAIN:
        return units[u, U_AA_DONE] == 1
    if aa == AA_BUILD:
        return build_completed(s, u)
    return False


@kernel
def fill_with_nones(s: State, p: int, duration: int) -> None:
    """``PlayerAction.fillWithNones(gs, p, duration)``: every idle unit of ``p`` without an order gets
    NONE(``duration``) (10 for the AbstractionLayerAI and PassiveAI, 1 for gym-microrts' JNIAI)."""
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
            n = add_unit_action(s, p, n, u, A_NONE, duration, 0, 0)
        units[u, U_MARK] = 0
    glob[G_PA_N + p] = n


@kernel
def translate_actions(s: State, p: int) -> None:
    """``AbstractionLayerAI.translateActions`` (AbstractionLayerAI.java:58-113) into ``pa[p]``: the entries of dead
    units and completed actions are deleted, every other entry of an idle unit executes in insertion order (its
    desire's cell blocked for the later ones' searches: ``reservations.claim_desire``), then the desires consistent
    with the reservations in progress and with each other are kept (``reservations.desire_consistent``) and idle
    units without one get NONE(10)."""
    units, grid, glob, pa = s.units, s.grid, s.glob, s.pa
    n = 0
    for u in range(glob[G_N]):
        if units[u, U_PLAYER] != p or units[u, U_AA_TYPE] == AA_NONE:
            continue
        if units[u, U_ALIVE] == 0:
            delete_abstract_action(s, u)  # the unit is dead: delete its entry
            continue
        n = insert_in_order(s, n, u, U_AA_SEQ)
    n_desires = 0
    decision_ready = False
    for k in range(n):
        u = grid[GR_ORDER, k]
        if _abstract_completed(s, u):
            delete_abstract_action(s, u)
            continue
        if units[u, U_A_TYPE] != A_IDLE:
            continue
        if not decision_ready:  # the reservation planes are needed only once some unit decides
            begin_decision(s)
            decision_ready = True
        atype, param, x, y = _execute_abstract(s, u)
        if atype < 0:
            continue
        n_desires = add_unit_action(s, p, n_desires, u, atype, param, x, y)
        claim_desire(s, u, atype, param)
    kept = 0
    for k in range(n_desires):
        if not desire_consistent(s, pa[p, k, PA_UNIT], pa[p, k, PA_TYPE], pa[p, k, PA_PARAM], pa[p, k, PA_X]):
            continue
        for f in range(5):
            pa[p, kept, f] = pa[p, k, f]
        kept += 1
    glob[G_PA_N + p] = kept
    fill_with_nones(s, p, NONE_DURATION)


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
