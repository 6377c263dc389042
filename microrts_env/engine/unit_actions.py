"""``Unit.getUnitActions`` (``src/rts/units/Unit.java:335-440``): a unit's legal actions, in Java's list order
(docs/rules.md, "The legal actions of a unit"), the list MicroRTS's random AIs draw from.

:func:`unit_actions` writes the list to the scratch row ``grid[GR_ORDER]`` (free outside the engine call that fills
it: ``issue``, ``cycle`` and ``translate_actions`` each start it afresh), one packed int per action (:func:`pack`);
:func:`action_at` reads an entry back as ``(action type, param, x, y)`` in the engine's form (``rules.can_execute``):
``param`` the direction or a NONE's duration, ``x, y`` the attacked cell, ``x`` the produced type of a PRODUCE.
The row holds every list: each neighbouring cell gives at most three actions (a Worker's two PRODUCEs and a MOVE, a
Barracks' three PRODUCEs, or one ATTACK / HARVEST / RETURN), and a longer-range attacker's ATTACKs and MOVEs go to
distinct cells, so a list has at most ``max(3 * neighbouring cells + 1, width*height)`` entries, fewer than the
row's ``width*height + width + height + 1``.
"""

from __future__ import annotations

from .._jit import kernel, leaf_kernel
from .layout import (
    A_ATTACK,
    A_HARVEST,
    A_MOVE,
    A_NONE,
    A_PRODUCE,
    A_RETURN,
    G_N,
    G_RES,
    G_W,
    GR_OCC,
    GR_ORDER,
    GR_TERRAIN,
    N_TYPES,
    T_CAN_ATTACK,
    T_CAN_HARVEST,
    T_CAN_MOVE,
    T_COST,
    T_IS_RESOURCE,
    T_IS_STOCKPILE,
    T_PRODUCES,
    T_RANGE,
    U_ALIVE,
    U_PLAYER,
    U_RES,
    U_TYPE,
    U_X,
    U_Y,
)
from .rules import move_target, neighbour
from .state import State

_TYPE_BITS = 3  # action types 0..5
_PARAM_BITS = 8  # a direction (0..3) or a NONE's duration (below 256)


@leaf_kernel
def pack(atype: int, param: int, arg: int) -> int:
    """One list entry: the action type, its ``param`` and ``arg`` (an ATTACK's target cell index ``x + y*width``, a
    PRODUCE's type id, else 0) in one non-negative int32 (``arg`` below 2**20)."""
    return atype | (param << _TYPE_BITS) | (arg << (_TYPE_BITS + _PARAM_BITS))


@leaf_kernel
def action_at(s: State, k: int) -> tuple:
    """Entry ``k`` of the list :func:`unit_actions` wrote, as ``(action type, param, x, y)``."""
    code = s.grid[GR_ORDER, k]
    atype = code & ((1 << _TYPE_BITS) - 1)
    param = (code >> _TYPE_BITS) & ((1 << _PARAM_BITS) - 1)
    arg = code >> (_TYPE_BITS + _PARAM_BITS)
    if atype == A_ATTACK:
        w = s.glob[G_W]
        return atype, param, arg % w, arg // w
    if atype == A_PRODUCE:
        return atype, param, arg, 0
    return atype, param, 0, 0


@leaf_kernel
def _push(s: State, n: int, atype: int, param: int, arg: int) -> int:
    s.grid[GR_ORDER, n] = pack(atype, param, arg)
    return n + 1


@leaf_kernel
def _free(s: State, c: int) -> bool:
    """A cell on the board with no wall and no unit."""
    return c >= 0 and s.grid[GR_TERRAIN, c] == 0 and s.grid[GR_OCC, c] < 0


@kernel
def _attacks(s: State, u: int, n: int) -> int:
    """The ATTACK_LOCATIONs (Unit.java:368-386): range 1, the enemy units up, right, down, left; a longer range,
    every enemy unit within squared Euclidean distance ``range**2``, in unit-list order."""
    units, glob, utt = s.units, s.glob, s.utt
    p = units[u, U_PLAYER]
    r = utt[units[u, U_TYPE], T_RANGE]
    w = glob[G_W]
    if r == 1:
        for d in range(4):
            v = neighbour(s, u, d)
            if v >= 0 and units[v, U_PLAYER] >= 0 and units[v, U_PLAYER] != p:
                n = _push(s, n, A_ATTACK, 0, units[v, U_X] + units[v, U_Y] * w)
        return n
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0 or units[v, U_PLAYER] < 0 or units[v, U_PLAYER] == p:
            continue
        dx = units[v, U_X] - units[u, U_X]
        dy = units[v, U_Y] - units[u, U_Y]
        if dx * dx + dy * dy <= r * r:
            n = _push(s, n, A_ATTACK, 0, units[v, U_X] + units[v, U_Y] * w)
    return n


@kernel
def _harvests_and_returns(s: State, u: int, n: int) -> int:
    """HARVEST towards each neighbouring Resource when the unit carries nothing, else RETURN towards each
    neighbouring stockpile of its own player (Unit.java:388-404), up, right, down, left."""
    units, utt = s.units, s.utt
    carrying = units[u, U_RES] > 0
    for d in range(4):
        v = neighbour(s, u, d)
        if v < 0:
            continue
        if not carrying and utt[units[v, U_TYPE], T_IS_RESOURCE] == 1:
            n = _push(s, n, A_HARVEST, d, 0)
        elif carrying and utt[units[v, U_TYPE], T_IS_STOCKPILE] == 1 and units[v, U_PLAYER] == units[u, U_PLAYER]:
            n = _push(s, n, A_RETURN, d, 0)
    return n


@kernel
def _produces(s: State, u: int, n: int) -> int:
    """For each type the unit produces (``type.produces``' order, the bits of ``T_PRODUCES``) that its player can
    pay, a PRODUCE into each free neighbouring cell, up, right, down, left (Unit.java:408-420)."""
    units, glob, utt = s.units, s.glob, s.utt
    produces = utt[units[u, U_TYPE], T_PRODUCES]
    if produces == 0:
        return n
    resources = glob[G_RES + units[u, U_PLAYER]]
    for t in range(N_TYPES):
        if (produces >> t) & 1 == 1 and resources >= utt[t, T_COST]:
            for d in range(4):
                if _free(s, move_target(s, u, d)):
                    n = _push(s, n, A_PRODUCE, d, t)
    return n


@kernel
def unit_actions(s: State, u: int, none_duration: int) -> int:
    """``u.getUnitActions(gs, none_duration)`` into ``grid[GR_ORDER, :n]``; returns ``n``. The order: attacks (if
    the type can attack), harvests or returns (if it can harvest), produces, moves into each free neighbouring cell
    up, right, down, left (if it can move, Unit.java:423-433), and NONE(``none_duration``) last (:436)."""
    utt = s.utt
    t = s.units[u, U_TYPE]
    n = 0
    if utt[t, T_CAN_ATTACK] == 1:
        n = _attacks(s, u, n)
    if utt[t, T_CAN_HARVEST] == 1:
        n = _harvests_and_returns(s, u, n)
    n = _produces(s, u, n)
    if utt[t, T_CAN_MOVE] == 1:
        for d in range(4):
            if _free(s, move_target(s, u, d)):
                n = _push(s, n, A_MOVE, d, 0)
    return _push(s, n, A_NONE, none_duration, 0)
