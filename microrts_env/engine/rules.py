"""The MicroRTS game cycle: ``issueSafe`` / ``issue`` / ``cycle`` and game over (docs/rules.md), the economy's
actions (harvest, return, produce) included.

Plain functions over the packed arrays of :mod:`microrts_env.engine.layout`, written in the subset of Python that numba
compiles. Each function cites the Java it mirrors (gym-microrts 0.4.3, ``src/rts/GameState.java`` and
``src/rts/UnitAction.java``). Times are game cycles.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel, leaf_kernel
from .jrandom import JR_CONFLICT, JR_DAMAGE, engine_randint
from .layout import (
    A_ATTACK,
    A_HARVEST,
    A_IDLE,
    A_MOVE,
    A_NONE,
    A_PRODUCE,
    A_RETURN,
    AA_ATTACK,
    AA_MOVE_NEAR,
    AA_NONE,
    DX,
    DY,
    E_ATTACKER_ALIVE,
    E_BY,
    E_DMG,
    E_HP_AFTER,
    E_HP_BEFORE,
    E_VICTIM,
    E_X,
    E_Y,
    G_ATTACKS,
    G_CANCEL_COUNTER,
    G_CANCELLED,
    G_CONFLICT,
    G_DAMAGE,
    G_DAMAGE_RAW,
    G_DEAD_ATTACKS,
    G_FRIENDLY,
    G_H,
    G_HITS,
    G_ILLEGAL,
    G_KILLS,
    G_N,
    G_N_EVENTS,
    G_N_MOVES,
    G_N_PRODUCED,
    G_NEXT_ID,
    G_PA_N,
    G_PRODUCED,
    G_RES,
    G_SEQ,
    G_TIME,
    G_UNSETTLED,
    G_W,
    GR_OCC,
    GR_ORDER,
    GR_TERRAIN,
    N_TYPES,
    PA_PARAM,
    PA_TYPE,
    PA_UNIT,
    PA_X,
    PA_Y,
    R_CONFLICT,
    R_ILLEGAL,
    T_ATTACK_TIME,
    T_CAN_ATTACK,
    T_CAN_HARVEST,
    T_CAN_MOVE,
    T_COST,
    T_HARVEST_AMOUNT,
    T_HARVEST_TIME,
    T_HP,
    T_IS_RESOURCE,
    T_IS_STOCKPILE,
    T_MAX_DMG,
    T_MIN_DMG,
    T_MOVE_TIME,
    T_PRODUCE_TIME,
    T_PRODUCES,
    T_RANGE,
    U_A_PARAM,
    U_A_SEQ,
    U_A_START,
    U_A_TYPE,
    U_A_X,
    U_A_Y,
    U_AA_TARGET,
    U_AA_TYPE,
    U_ALIVE,
    U_BY,
    U_FIELDS,
    U_HP,
    U_HP0,
    U_I_PARAM,
    U_I_REASON,
    U_I_TIME,
    U_I_TYPE,
    U_I_X,
    U_I_Y,
    U_ID,
    U_PLAYER,
    U_RES,
    U_TYPE,
    U_X,
    U_Y,
)
from .state import State


@leaf_kernel
def new_round(grid: np.ndarray, row: int, cells: int) -> None:
    """Start a new marking round of stamp plane ``row`` (every cell becomes unmarked)."""
    if grid[row, cells] >= 1 << 30:  # keep stamps far from int32 overflow
        for c in range(cells + 1):
            grid[row, c] = 0
    grid[row, cells] += 1


@leaf_kernel
def marked(grid: np.ndarray, row: int, cells: int, c: int) -> bool:
    """Whether cell ``c`` of stamp plane ``row`` is marked in the current round."""
    return grid[row, c] == grid[row, cells]


@leaf_kernel
def mark(grid: np.ndarray, row: int, cells: int, c: int) -> None:
    """Mark cell ``c`` of stamp plane ``row`` in the current round."""
    grid[row, c] = grid[row, cells]


@leaf_kernel
def action_eta(s: State, u: int, atype: int, param: int, x: int) -> int:
    """``UnitAction.ETA`` (UnitAction.java:342-364): cycles from issue to effect. NONE(d) -> d, MOVE and RETURN ->
    the unit's moveTime, ATTACK -> attackTime, HARVEST -> harvestTime, PRODUCE -> the produced type's (``x``)
    produceTime."""
    units, utt = s.units, s.utt
    if atype == A_MOVE or atype == A_RETURN:
        return utt[units[u, U_TYPE], T_MOVE_TIME]
    if atype == A_ATTACK:
        return utt[units[u, U_TYPE], T_ATTACK_TIME]
    if atype == A_HARVEST:
        return utt[units[u, U_TYPE], T_HARVEST_TIME]
    if atype == A_PRODUCE:
        return utt[x, T_PRODUCE_TIME]
    return param


@leaf_kernel
def assignment_eta(s: State, u: int) -> int:
    """:func:`action_eta` of unit ``u``'s current assignment."""
    units = s.units
    return action_eta(s, u, units[u, U_A_TYPE], units[u, U_A_PARAM], units[u, U_A_X])


@leaf_kernel
def move_target(s: State, u: int, direction: int) -> int:
    """Cell index one step from unit ``u`` in ``direction``, or -1 when that leaves the map."""
    units, glob = s.units, s.glob
    x = units[u, U_X] + DX[direction]
    y = units[u, U_Y] + DY[direction]
    if x < 0 or y < 0 or x >= glob[G_W] or y >= glob[G_H]:
        return -1
    return x + y * glob[G_W]


@leaf_kernel
def reserved_cell(s: State, u: int, atype: int, param: int) -> int:
    """``UnitAction.resourceUsage`` (UnitAction.java:281-331): the cell a MOVE or a PRODUCE reserves (its
    destination), else -1."""
    if atype == A_MOVE or atype == A_PRODUCE:
        return move_target(s, u, param)
    return -1


@leaf_kernel
def reserved_resources(s: State, atype: int, x: int) -> int:
    """``UnitAction.resourceUsage``: the resources a PRODUCE of type ``x`` reserves for its player (its cost), else
    0."""
    if atype == A_PRODUCE:
        return s.utt[x, T_COST]
    return 0


@leaf_kernel
def neighbour(s: State, u: int, direction: int) -> int:
    """The unit in the cell one step from unit ``u`` in ``direction`` (``PhysicalGameState.getUnitAt``), or -1."""
    c = move_target(s, u, direction)
    if c < 0:
        return -1
    return s.grid[GR_OCC, c]


@leaf_kernel
def in_attack_range(s: State, u: int, x: int, y: int) -> bool:
    """Whether cell (x, y) is in unit ``u``'s attack range: orthogonal neighbours for range 1, squared
    Euclidean distance ``<= range**2`` otherwise (``Unit.getUnitActions``, Unit.java:369-386)."""
    units, utt = s.units, s.utt
    dx = x - units[u, U_X]
    dy = y - units[u, U_Y]
    r = utt[units[u, U_TYPE], T_RANGE]
    if r == 1:
        return abs(dx) + abs(dy) == 1
    return dx * dx + dy * dy <= r * r


@kernel
def can_execute(s: State, u: int, atype: int, param: int, x: int, y: int) -> bool:
    """``Unit.canExecuteAction``: is the action among the unit's legal actions in the current state
    (``Unit.getUnitActions``, Unit.java:335-440)? HARVEST: a harvester carrying nothing, next to a Resource; RETURN: a
    harvester carrying resources, next to its own stockpile; PRODUCE of type ``x``: a type its producer produces, the
    player's resources at least its cost, a free cell (no wall, no unit) on the board."""
    units, grid, glob, utt = s.units, s.grid, s.glob, s.utt
    t = units[u, U_TYPE]
    if atype == A_NONE:
        return True
    if atype == A_MOVE:
        if utt[t, T_CAN_MOVE] == 0 or param < 0 or param > 3:
            return False
        c = move_target(s, u, param)
        return c >= 0 and grid[GR_TERRAIN, c] == 0 and grid[GR_OCC, c] < 0
    if atype == A_ATTACK:
        if utt[t, T_CAN_ATTACK] == 0 or x < 0 or y < 0 or x >= glob[G_W] or y >= glob[G_H]:
            return False
        v = grid[GR_OCC, x + y * glob[G_W]]
        if v < 0 or units[v, U_PLAYER] < 0 or units[v, U_PLAYER] == units[u, U_PLAYER]:
            return False
        return in_attack_range(s, u, x, y)
    if param < 0 or param > 3:
        return False
    if atype == A_HARVEST or atype == A_RETURN:
        if utt[t, T_CAN_HARVEST] == 0:
            return False
        v = neighbour(s, u, param)
        if v < 0:
            return False
        if atype == A_HARVEST:  # a Worker carrying nothing, next to any Resource
            return units[u, U_RES] == 0 and utt[units[v, U_TYPE], T_IS_RESOURCE] == 1
        # a Worker carrying something, next to its own stockpile
        return (
            units[u, U_RES] > 0
            and utt[units[v, U_TYPE], T_IS_STOCKPILE] == 1
            and units[v, U_PLAYER] == units[u, U_PLAYER]
        )
    if atype == A_PRODUCE:
        if x < 0 or x >= N_TYPES or (utt[t, T_PRODUCES] >> x) & 1 == 0 or units[u, U_PLAYER] < 0:
            return False
        if glob[G_RES + units[u, U_PLAYER]] < utt[x, T_COST]:
            return False
        c = move_target(s, u, param)
        return c >= 0 and grid[GR_TERRAIN, c] == 0 and grid[GR_OCC, c] < 0
    return False


@leaf_kernel
def put_in_order(s: State, u: int, new: bool, seq: int, counter: int) -> None:
    """A ``LinkedHashMap.put`` of unit ``u``'s entry: a ``new`` key goes to the end of the insertion order (column
    ``seq`` of its row gets the next number of ``glob[counter]``), an existing key keeps its place."""
    if new:
        s.units[u, seq] = s.glob[counter]
        s.glob[counter] += 1


@leaf_kernel
def insert_in_order(s: State, n: int, u: int, seq: int) -> int:
    """Insert unit ``u`` into ``grid[GR_ORDER, :n]``, kept sorted by column ``seq`` of the units' rows (the
    insertion order of a ``LinkedHashMap``, :func:`put_in_order`); returns ``n + 1``."""
    units, grid = s.units, s.grid
    j = n
    while j > 0 and units[grid[GR_ORDER, j - 1], seq] > units[u, seq]:
        grid[GR_ORDER, j] = grid[GR_ORDER, j - 1]
        j -= 1
    grid[GR_ORDER, j] = u
    return n + 1


@leaf_kernel
def _assign(s: State, u: int, atype: int, param: int, x: int, y: int) -> None:
    """``unitActions.put(u, new UnitActionAssignment(u, action, time))`` (:func:`put_in_order`)."""
    units = s.units
    put_in_order(s, u, units[u, U_A_TYPE] == A_IDLE, U_A_SEQ, G_SEQ)
    units[u, U_A_TYPE] = atype
    units[u, U_A_PARAM] = param
    units[u, U_A_X] = x
    units[u, U_A_Y] = y
    units[u, U_A_START] = s.glob[G_TIME]


@kernel
def issue(s: State, u: int, atype: int, param: int, x: int, y: int) -> None:
    """``GameState.issue`` for one (unit, action) pair (GameState.java:226-304).

    The new action conflicts with an assignment whose ``ResourceUsage`` is not ``consistentWith`` its own
    (ResourceUsage.java): both reserve the same cell (a MOVE's or a PRODUCE's destination), or both are PRODUCEs of
    the same player whose costs together exceed the player's resources. The assignments are compared in
    ``unitActions``' insertion order, each with the new action's original usage (the loop does not stop). One
    issued this cycle: resolved by the move-conflict policy, the loser(s) getting NONE(min ETA) (CANCEL_BOTH cancels
    both). An older one (only a buggy controller does that): the new order becomes NONE(-1), done next cycle.
    """
    units, grid, glob = s.units, s.grid, s.glob
    cell = reserved_cell(s, u, atype, param)
    cost = reserved_resources(s, atype, x)
    p = units[u, U_PLAYER]
    units[u, U_I_TIME] = -1
    if cell < 0 and cost == 0:
        _assign(s, u, atype, param, x, y)
        return
    n_conflicts = 0
    for v in range(glob[G_N]):
        if v == u or units[v, U_ALIVE] == 0 or units[v, U_A_TYPE] == A_IDLE:
            continue
        va, vp = units[v, U_A_TYPE], units[v, U_A_PARAM]
        clash = cell >= 0 and reserved_cell(s, v, va, vp) == cell
        if cost > 0 and units[v, U_PLAYER] == p:
            clash = clash or reserved_resources(s, va, units[v, U_A_X]) + cost > glob[G_RES + p]
        if clash:
            n_conflicts = insert_in_order(s, n_conflicts, v, U_A_SEQ)
    for k in range(n_conflicts):
        v = grid[GR_ORDER, k]
        if units[v, U_A_START] == glob[G_TIME]:
            policy = glob[G_CONFLICT]
            cancel_old = True
            cancel_new = True
            if policy == 2:
                if engine_randint(glob, JR_CONFLICT, 2) == 0:  # GameState.r.nextInt(2) under rng="java"
                    cancel_old = False
                else:
                    cancel_new = False
            elif policy == 3:
                if glob[G_CANCEL_COUNTER] % 2 == 0:
                    cancel_old = False
                else:
                    cancel_new = False
                glob[G_CANCEL_COUNTER] += 1
            d = min(assignment_eta(s, v), action_eta(s, u, atype, param, x))
            if cancel_old:
                _assign_intent(
                    s, v, units[v, U_A_TYPE], units[v, U_A_PARAM], units[v, U_A_X], units[v, U_A_Y], R_CONFLICT
                )
                units[v, U_A_TYPE] = A_NONE
                units[v, U_A_PARAM] = d
            if cancel_new:
                if atype != A_NONE:
                    _assign_intent(s, u, atype, param, x, y, R_CONFLICT)
                atype = A_NONE
                param = d
        else:
            if atype != A_NONE:
                _assign_intent(s, u, atype, param, x, y, R_ILLEGAL)
            atype = A_NONE
            param = -1
    _assign(s, u, atype, param, x, y)


@leaf_kernel
def _assign_intent(s: State, u: int, atype: int, param: int, x: int, y: int, reason: int) -> None:
    """Record that the proposed (atype, param, x, y) of unit ``u`` was replaced this cycle for ``reason``."""
    units, glob = s.units, s.glob
    units[u, U_I_TYPE] = atype
    units[u, U_I_PARAM] = param
    units[u, U_I_X] = x
    units[u, U_I_Y] = y
    units[u, U_I_REASON] = reason
    units[u, U_I_TIME] = glob[G_TIME]
    if reason == R_CONFLICT:
        glob[G_CANCELLED + units[u, U_PLAYER]] += 1
    else:
        glob[G_ILLEGAL + units[u, U_PLAYER]] += 1


@leaf_kernel
def add_unit_action(s: State, p: int, k: int, u: int, atype: int, param: int, x: int, y: int) -> int:
    """``pa.addUnitAction(u, action)`` (PlayerAction.java) as entry ``k`` of player ``p``'s PlayerAction ``pa[p]``;
    returns ``k + 1``, the entry count after it. The callers keep the count in ``glob[G_PA_N + p]``."""
    pa = s.pa
    pa[p, k, PA_UNIT] = u
    pa[p, k, PA_TYPE] = atype
    pa[p, k, PA_PARAM] = param
    pa[p, k, PA_X] = x
    pa[p, k, PA_Y] = y
    return k + 1


@kernel
def issue_safe(s: State, p: int) -> None:
    """``GameState.issueSafe`` of player ``p``'s PlayerAction (GameState.java:314-376): an action the unit cannot
    execute becomes NONE of the same duration, then every pair is issued in list order."""
    glob, pa = s.glob, s.pa
    for k in range(glob[G_PA_N + p]):
        u = pa[p, k, PA_UNIT]
        atype = pa[p, k, PA_TYPE]
        param = pa[p, k, PA_PARAM]
        x = pa[p, k, PA_X]
        y = pa[p, k, PA_Y]
        if not can_execute(s, u, atype, param, x, y):
            d = action_eta(s, u, atype, param, x)
            issue(s, u, A_NONE, d, x, y)
            _assign_intent(s, u, atype, param, x, y, R_ILLEGAL)
        else:
            issue(s, u, atype, param, x, y)


@leaf_kernel
def _kill(s: State, v: int) -> None:
    """``GameState.removeUnit``: the unit leaves the board and loses its pending action (a due action that was
    already collected by ``cycle`` still executes)."""
    units, grid, glob = s.units, s.grid, s.glob
    units[v, U_ALIVE] = 0
    grid[GR_OCC, units[v, U_X] + units[v, U_Y] * glob[G_W]] = -1


@kernel
def _execute_attack(s: State, u: int, x: int, y: int) -> None:
    """``UnitAction.execute`` for ATTACK_LOCATION (UnitAction.java:395-411): whoever stands in the target cell now
    takes the damage (a miss if nobody); v3 draws ``min + U{0..max-min}`` from the engine's generator
    (``jrandom.engine_randint``)."""
    units, grid, glob, utt, events = s.units, s.grid, s.glob, s.utt, s.events
    p = units[u, U_PLAYER]
    v = grid[GR_OCC, x + y * glob[G_W]]
    k = glob[G_N_EVENTS]
    glob[G_N_EVENTS] = k + 1
    events[k, E_BY] = u
    events[k, E_X] = x
    events[k, E_Y] = y
    events[k, E_ATTACKER_ALIVE] = units[u, U_ALIVE]
    events[k, E_VICTIM] = v
    glob[G_ATTACKS + p] += 1
    if units[u, U_ALIVE] == 0:
        glob[G_DEAD_ATTACKS + p] += 1
    if v < 0:
        return
    t = units[u, U_TYPE]
    lo = utt[t, T_MIN_DMG]
    hi = utt[t, T_MAX_DMG]
    dmg = lo
    if hi != lo:
        dmg = lo + engine_randint(glob, JR_DAMAGE, hi - lo + 1)  # UnitAction.r.nextInt under rng="java"
    before = units[v, U_HP]
    units[v, U_HP] = before - dmg
    events[k, E_HP_BEFORE] = before
    events[k, E_HP_AFTER] = before - dmg
    events[k, E_DMG] = dmg
    glob[G_HITS + p] += 1
    if units[v, U_PLAYER] == p:
        glob[G_FRIENDLY + p] += 1
    else:
        glob[G_DAMAGE_RAW + p] += dmg
        glob[G_DAMAGE + p] += min(dmg, before)
    if before - dmg <= 0:
        if units[v, U_PLAYER] != p:
            glob[G_KILLS + p] += 1
        _kill(s, v)


@kernel
def _execute_harvest(s: State, u: int, direction: int) -> None:
    """``UnitAction.execute`` for HARVEST (UnitAction.java:413-439): a harvester carrying nothing takes its
    harvestAmount from whatever unit stands in the cell now (a Resource, or a unit that stepped into the cell of a
    Resource gone since the order), which leaves the board when its resources fall to 0 or below. Executed for a
    harvester killed earlier in the same cycle too, as Java does."""
    units, utt = s.units, s.utt
    v = neighbour(s, u, direction)
    t = units[u, U_TYPE]
    if v < 0 or utt[t, T_CAN_HARVEST] == 0 or units[u, U_RES] != 0:
        return
    amount = utt[t, T_HARVEST_AMOUNT]
    units[v, U_RES] -= amount
    if units[v, U_RES] <= 0:
        _kill(s, v)
    units[u, U_RES] = amount


@kernel
def _execute_return(s: State, u: int, direction: int) -> None:
    """``UnitAction.execute`` for RETURN (UnitAction.java:441-467): a unit carrying resources next to a stockpile
    (any player's, as Java checks only the type) adds them to its player's resources."""
    units, glob, utt = s.units, s.glob, s.utt
    v = neighbour(s, u, direction)
    if v >= 0 and utt[units[v, U_TYPE], T_IS_STOCKPILE] == 1 and units[u, U_RES] > 0:
        glob[G_RES + units[u, U_PLAYER]] += units[u, U_RES]
        units[u, U_RES] = 0


@kernel
def _execute_produce(s: State, u: int, direction: int, ptype: int) -> None:
    """``UnitAction.execute`` for PRODUCE (UnitAction.java:469-497): a new unit of ``ptype`` (full hit points, no
    resources, the next ``Unit.next_ID``) joins the end of the unit list in the cell of ``direction``, and its
    player pays the cost. Java executes it for a producer killed earlier in the same cycle too."""
    units, grid, glob, utt = s.units, s.grid, s.glob, s.utt
    c = move_target(s, u, direction)
    n = glob[G_N]
    if c < 0 or n >= units.shape[0]:  # neither can happen after issueSafe (state.unit_capacity)
        return
    p = units[u, U_PLAYER]
    for f in range(U_FIELDS):
        units[n, f] = 0
    units[n, U_ID] = glob[G_NEXT_ID]
    units[n, U_PLAYER] = p
    units[n, U_TYPE] = ptype
    units[n, U_X] = c % glob[G_W]
    units[n, U_Y] = c // glob[G_W]
    units[n, U_HP] = utt[ptype, T_HP]
    units[n, U_HP0] = utt[ptype, T_HP]
    units[n, U_ALIVE] = 1
    units[n, U_A_TYPE] = A_IDLE
    units[n, U_AA_TARGET] = -1
    units[n, U_I_TIME] = -1
    units[n, U_BY] = u
    grid[GR_OCC, c] = n
    glob[G_N] = n + 1
    glob[G_NEXT_ID] += 1
    glob[G_RES + p] -= utt[ptype, T_COST]
    glob[G_PRODUCED + p] += 1
    glob[G_N_PRODUCED] += 1


@kernel
def cycle(s: State) -> bool:
    """``GameState.cycle`` (GameState.java:531-549): advance time by one, then execute every assignment with
    ``start + ETA <= time`` in issue order, even those of units killed earlier in the same cycle.
    Records attack executions in ``events``; returns whether the game is over."""
    units, grid, glob = s.units, s.grid, s.glob
    glob[G_TIME] += 1
    time = glob[G_TIME]
    glob[G_N_EVENTS] = 0
    glob[G_N_PRODUCED] = 0
    n = glob[G_N]
    n_ready = 0
    for u in range(n):
        if units[u, U_ALIVE] == 0 or units[u, U_A_TYPE] == A_IDLE:
            continue
        if units[u, U_A_START] + assignment_eta(s, u) <= time:
            n_ready = insert_in_order(s, n_ready, u, U_A_SEQ)  # by issue stamp
    moves = 0
    for k in range(n_ready):
        u = grid[GR_ORDER, k]
        atype = units[u, U_A_TYPE]
        units[u, U_A_TYPE] = A_IDLE
        if atype == A_MOVE:
            if units[u, U_ALIVE] == 1:
                moves += 1
                w = glob[G_W]
                grid[GR_OCC, units[u, U_X] + units[u, U_Y] * w] = -1
                units[u, U_X] += DX[units[u, U_A_PARAM]]
                units[u, U_Y] += DY[units[u, U_A_PARAM]]
                grid[GR_OCC, units[u, U_X] + units[u, U_Y] * w] = u
        elif atype == A_ATTACK:
            _execute_attack(s, u, units[u, U_A_X], units[u, U_A_Y])
        elif atype == A_HARVEST:
            _execute_harvest(s, u, units[u, U_A_PARAM])
        elif atype == A_RETURN:
            _execute_return(s, u, units[u, U_A_PARAM])
        elif atype == A_PRODUCE:
            _execute_produce(s, u, units[u, U_A_PARAM], units[u, U_A_X])
    glob[G_N_MOVES] = moves
    return game_over(s)


@kernel
def next_event_time(s: State) -> int:
    """When no player could act now, the time at which the first pending action completes; else -1.

    "Could act" means a unit owned by a player is idle (it would get an order, even a NONE), an abstract action
    waits to be deleted because its target died (translateActions would change the insertion order), or the state
    is unsettled (``glob[G_UNSETTLED]``: a full-game AI's last getAction changed its abstract actions, e.g. a
    Train's completion, a Harvest whose Resource is gone, a Build whose site got a unit, or new orders to busy
    Workers, so its next getAction may change them again; every action that executes leaves its unit idle, or dead
    with its entry, so the getAction after a change of the state is never skipped). Until that
    time every cycle is a no-op apart from ``time++``, so a loop may jump to the cycle before it; and while it is
    >= 0 both players' getAction + issueSafe change nothing, so a loop may skip them.
    """
    units, glob = s.units, s.glob
    if glob[G_UNSETTLED] != 0:
        return -1
    t_next = -1
    for u in range(glob[G_N]):
        if units[u, U_PLAYER] < 0:
            continue
        if units[u, U_ALIVE] == 0:
            if units[u, U_AA_TYPE] != AA_NONE:  # translateActions would delete a dead unit's entry
                return -1
            continue
        if units[u, U_A_TYPE] == A_IDLE:
            return -1
        aa = units[u, U_AA_TYPE]
        if (aa == AA_ATTACK or aa == AA_MOVE_NEAR) and units[units[u, U_AA_TARGET], U_ALIVE] == 0:
            return -1
        t = units[u, U_A_START] + assignment_eta(s, u)
        if t_next < 0 or t < t_next:
            t_next = t
    return t_next


COUNT = -1
"""The ``column`` of :func:`team_totals` that counts units."""


@leaf_kernel
def team_totals(s: State, column: int) -> tuple:
    """(player 0's, player 1's) sum of ``units[u, column]`` over the living units each owns (Resources excluded,
    buildings included); with ``column`` :data:`COUNT`, the number of those units."""
    units, glob = s.units, s.glob
    t0 = 0
    t1 = 0
    for u in range(glob[G_N]):
        if units[u, U_ALIVE] == 1:
            x = 1 if column == COUNT else units[u, column]
            if units[u, U_PLAYER] == 0:
                t0 += x
            elif units[u, U_PLAYER] == 1:
                t1 += x
    return t0, t1


@kernel
def game_over(s: State) -> bool:
    """``PhysicalGameState.gameover``: nobody, or only one player, owns units."""
    c0, c1 = team_totals(s, COUNT)
    return c0 == 0 or c1 == 0


@kernel
def winner(s: State) -> int:
    """``PhysicalGameState.winner``: the only player that still owns units, else -1 (draw or time-out)."""
    c0, c1 = team_totals(s, COUNT)
    if c0 > 0 and c1 == 0:
        return 0
    if c1 > 0 and c0 == 0:
        return 1
    return -1
