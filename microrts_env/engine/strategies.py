"""MicroRTS's scripted AIs of the AbstractionLayerAI family (``src/ai/abstraction/``; docs/rules.md, "MicroRTS's
scripted AIs") and :func:`player_action`, the ``getAction`` of every policy.

``WorkerRush`` / ``WorkerDefense`` train Workers and send all but one to fight; ``LightRush``, ``HeavyRush``,
``RangedRush`` and the three ``*Defense`` keep one Worker, build a Barracks and train their army type. The Rush AIs
attack the closest enemy; the Defense AIs only when it is closer than half the map's height or they are that close
to their base. Every getAction runs the strategy over the current state (bases, barracks, fighters, then all the
Workers, busy or not), then ``abstraction.translate_actions``.
"""

from __future__ import annotations

from .._jit import kernel, leaf_kernel
from .abstraction import (
    delete_abstract_action,
    fill_with_nones,
    put_abstract_action,
    scripted_orders,
    translate_actions,
)
from .economy import find_building_position
from .layout import (
    A_IDLE,
    AA_ATTACK,
    AA_BUILD,
    AA_HARVEST,
    AA_TRAIN,
    BARRACKS,
    BASE,
    G_AA_CHANGES,
    G_H,
    G_N,
    G_PA_N,
    G_RES,
    G_UNSETTLED,
    G_W,
    LIGHT,
    NONE_DURATION,
    P_IDLE,
    P_LIGHT_DEFENSE,
    P_LIGHT_RUSH,
    P_RANGED_DEFENSE,
    P_RAW,
    P_WORKER_DEFENSE,
    P_WORKER_RUSH,
    T_CAN_ATTACK,
    T_CAN_HARVEST,
    T_COST,
    T_IS_RESOURCE,
    T_IS_STOCKPILE,
    U_A_TYPE,
    U_AA_BASE,
    U_AA_TARGET,
    U_AA_TYPE,
    U_AA_UTYPE,
    U_ALIVE,
    U_PLAYER,
    U_TYPE,
    U_X,
    U_Y,
    WORKER,
)
from .random_ai import is_random_ai, random_ai_action
from .state import State


@leaf_kernel
def _distance(s: State, u: int, v: int) -> int:
    """Manhattan distance between units ``u`` and ``v``."""
    units = s.units
    return abs(units[v, U_X] - units[u, U_X]) + abs(units[v, U_Y] - units[u, U_Y])


@leaf_kernel
def _owned(s: State, v: int, p: int, t: int) -> bool:
    """Unit ``v`` is on the board, of player ``p`` and of type ``t``."""
    units = s.units
    return units[v, U_ALIVE] == 1 and units[v, U_PLAYER] == p and units[v, U_TYPE] == t


@kernel
def _count(s: State, p: int, t: int) -> int:
    """How many units of type ``t`` player ``p`` has."""
    n = 0
    for v in range(s.glob[G_N]):
        if _owned(s, v, p, t):
            n += 1
    return n


@kernel
def _closest(s: State, u: int, p: int, stockpile: bool) -> int:
    """The closest Resource to unit ``u`` (``stockpile`` False) or stockpile of player ``p`` (True), Manhattan
    distance, the first in unit-list order on ties; -1 if none (LightRush.java:205-227)."""
    units, glob, utt = s.units, s.glob, s.utt
    best = -1
    best_d = 0
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0:
            continue
        t = units[v, U_TYPE]
        if stockpile:
            if utt[t, T_IS_STOCKPILE] == 0 or units[v, U_PLAYER] != p:
                continue
        elif utt[t, T_IS_RESOURCE] == 0:
            continue
        d = _distance(s, u, v)
        if best < 0 or d < best_d:
            best = v
            best_d = d
    return best


@kernel
def _fighter(s: State, u: int, p: int, defense: bool) -> None:
    """``meleeUnitBehavior`` (LightRush.java:142-159): Attack the closest unit of another player (Manhattan, the
    first on ties). The Defense AIs (LightDefense.java:143-168, WorkerDefense.java:117-145) attack it only if it is
    closer than ``height / 2`` or ``u`` is that close to its player's base (the last Base in unit-list order; 0 when
    it has none), else ``attack(u, null)``: an Attack of nobody, which translateActions deletes as completed before
    it runs, so the unit loses its entry."""
    units, glob = s.units, s.glob
    closest = -1
    closest_d = 0
    my_base = 0
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0:
            continue
        if units[v, U_PLAYER] >= 0 and units[v, U_PLAYER] != p:
            d = _distance(s, u, v)
            if closest < 0 or d < closest_d:
                closest = v
                closest_d = d
        elif units[v, U_PLAYER] == p and units[v, U_TYPE] == BASE:
            my_base = _distance(s, u, v)
    half = glob[G_H] // 2
    if closest >= 0 and (not defense or closest_d < half or my_base < half):
        put_abstract_action(s, u, AA_ATTACK, closest, -1, -1, 0, 0)
    elif defense:
        delete_abstract_action(s, u)


@kernel
def _harvest_closest(s: State, u: int, p: int) -> None:
    """Harvest the closest Resource, returning to the closest own stockpile, unless ``u`` already harvests these two
    (LightRush.java:205-236); nothing if either is missing."""
    units = s.units
    r = _closest(s, u, p, False)
    b = _closest(s, u, p, True)
    if r < 0 or b < 0:
        return
    if units[u, U_AA_TYPE] == AA_HARVEST and units[u, U_AA_TARGET] == r and units[u, U_AA_BASE] == b:
        return
    put_abstract_action(s, u, AA_HARVEST, r, b, -1, 0, 0)


@kernel
def _build_if_not_already(s: State, u: int, t: int, r0: int) -> int:
    """``buildIfNotAlreadyBuilding`` (AbstractionLayerAI.java:231-245) at the Worker's own cell: unless ``u``
    already has a Build of type ``t``, a Build at :func:`economy.find_building_position` (``r0`` the cell reserved
    earlier, -1 for none); a search that finds nothing gives the site ``(-1 % w, -1 / w)`` = (-1, 0) in Java's
    integer arithmetic. Returns the reserved cell (-1 when nothing was reserved)."""
    units, glob = s.units, s.glob
    if units[u, U_AA_TYPE] == AA_BUILD and units[u, U_AA_UTYPE] == t:
        return -1
    pos = find_building_position(s, r0, -1, units[u, U_X], units[u, U_Y])
    x, y = -1, 0
    if pos >= 0:
        x, y = pos % glob[G_W], pos // glob[G_W]
    put_abstract_action(s, u, AA_BUILD, -1, -1, t, x, y)
    return pos


@kernel
def _nth_worker(s: State, p: int, k: int) -> int:
    """The ``k``-th (from 0) unit of player ``p`` that can harvest, in unit-list order, or -1."""
    units, glob, utt = s.units, s.glob, s.utt
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 1 and units[v, U_PLAYER] == p and utt[units[v, U_TYPE], T_CAN_HARVEST] == 1:
            if k == 0:
                return v
            k -= 1
    return -1


@kernel
def _workers(s: State, p: int, army: bool, defense: bool) -> None:
    """``workersBehavior`` over every Worker of ``p``, busy or not, in unit-list order (the ``freeWorkers`` list
    loses its head to each job): without a Base, the first builds one if the player has its cost; then, for the
    Barracks AIs (``army``; LightRush.java:161-238), the next builds a Barracks if there is none and the player has
    its cost besides, and all the rest harvest; for the Worker AIs (WorkerRush.java:124-188), the next harvests and
    all the rest fight (:func:`_fighter`)."""
    units, glob, utt = s.units, s.glob, s.utt
    if _nth_worker(s, p, 0) < 0:
        return
    res = glob[G_RES + p]
    used = 0
    taken = 0  # Workers removed from the head of freeWorkers
    reserved = -1
    if _count(s, p, BASE) == 0 and res >= utt[BASE, T_COST]:
        reserved = _build_if_not_already(s, _nth_worker(s, p, 0), BASE, -1)
        used += utt[BASE, T_COST]
        taken = 1
    if army and _count(s, p, BARRACKS) == 0 and res >= utt[BARRACKS, T_COST] + used:
        u = _nth_worker(s, p, taken)
        if u >= 0:
            _build_if_not_already(s, u, BARRACKS, reserved)
            taken += 1
    k = 0
    for u in range(glob[G_N]):
        if units[u, U_ALIVE] == 0 or units[u, U_PLAYER] != p or utt[units[u, U_TYPE], T_CAN_HARVEST] == 0:
            continue
        if k >= taken:
            if army or k == taken:
                _harvest_closest(s, u, p)
            else:
                _fighter(s, u, p, defense)
        k += 1


@kernel
def _idle_of_type(s: State, u: int, p: int, t: int) -> bool:
    """Unit ``u`` is player ``p``'s, of type ``t`` and has no unit action (``getActionAssignment(u) == null``)."""
    return _owned(s, u, p, t) and s.units[u, U_A_TYPE] == A_IDLE


@kernel
def ai_orders(s: State, p: int, policy: int) -> None:
    """The strategy part of ``getAction`` of the AI ``policy`` (``layout.P_WORKER_RUSH`` .. ``P_RANGED_DEFENSE``)
    for player ``p``, in Java's order (LightRush.java:77-121, WorkerRush.java:63-99): each idle Base trains a Worker
    if the player has its cost (the Barracks AIs only while it has no Worker), each idle Barracks trains the army
    type if the player has its cost, each idle unit that attacks and does not harvest fights, then the Workers."""
    units, glob, utt = s.units, s.glob, s.utt
    army = policy != P_WORKER_RUSH and policy != P_WORKER_DEFENSE
    defense = policy >= P_WORKER_DEFENSE
    army_type = LIGHT + (policy - (P_LIGHT_DEFENSE if defense else P_LIGHT_RUSH))
    res = glob[G_RES + p]
    n_workers = _count(s, p, WORKER)
    for u in range(glob[G_N]):
        if _idle_of_type(s, u, p, BASE) and res >= utt[WORKER, T_COST] and (not army or n_workers < 1):
            put_abstract_action(s, u, AA_TRAIN, -1, -1, WORKER, 0, 0)
    if army:
        for u in range(glob[G_N]):
            if _idle_of_type(s, u, p, BARRACKS) and res >= utt[army_type, T_COST]:
                put_abstract_action(s, u, AA_TRAIN, -1, -1, army_type, 0, 0)
    for u in range(glob[G_N]):
        t = units[u, U_TYPE]
        if (
            units[u, U_ALIVE] == 1
            and units[u, U_PLAYER] == p
            and units[u, U_A_TYPE] == A_IDLE
            and utt[t, T_CAN_ATTACK] == 1
            and utt[t, T_CAN_HARVEST] == 0
        ):
            _fighter(s, u, p, defense)
    _workers(s, p, army, defense)


@kernel
def player_action(s: State, p: int, policy: int) -> None:
    """``ai.getAction(p, gs)``: the PlayerAction of player ``p`` under ``policy`` into ``pa[p]`` (a ``raw``
    player's PlayerAction was set by the caller and is left as it is; ``idle`` is PassiveAI, PassiveAI.java:
    ``fillWithNones(gs, p, 10)``). A full-game AI whose getAction changed its abstract actions marks the state
    unsettled (``glob[G_UNSETTLED]``): its next getAction may change them again, so that cycle is not skipped."""
    glob = s.glob
    if policy == P_RAW:
        return
    if policy == P_IDLE:
        glob[G_PA_N + p] = 0
        fill_with_nones(s, p, NONE_DURATION)
        return
    if is_random_ai(policy):
        random_ai_action(s, p, policy)
        return
    changes = glob[G_AA_CHANGES]
    strategy = P_WORKER_RUSH <= policy <= P_RANGED_DEFENSE
    if strategy:
        ai_orders(s, p, policy)
    else:
        scripted_orders(s, p, policy)
    translate_actions(s, p)
    if strategy and glob[G_AA_CHANGES] != changes:
        glob[G_UNSETTLED] = 1


# the AbstractionLayerAI helpers other controllers reuse (bt_gp's full-game actuators give their orders with them)
harvest_closest = _harvest_closest
"""``harvest_closest(s, u, p)``: :func:`_harvest_closest`, the Harvest order of the AIs' Workers."""
build_if_not_already = _build_if_not_already
"""``build_if_not_already(s, u, t, r0)``: :func:`_build_if_not_already`, the AIs' Build order (the reserved cell)."""
closest_of = _closest
"""``closest_of(s, u, p, stockpile)``: :func:`_closest`, the closest Resource or own stockpile of a Worker."""
count_units = _count
"""``count_units(s, p, t)``: :func:`_count`, how many units of type ``t`` player ``p`` has."""
