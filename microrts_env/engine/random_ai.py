"""MicroRTS's random AIs as policies (docs/rules.md, "The random AIs"): ``RandomBiasedAI``
(``src/ai/RandomBiasedAI.java``), ``RandomBiasedSingleUnitAI`` (``src/ai/RandomBiasedSingleUnitAI.java``) and
``RandomAI`` (``src/ai/RandomAI.java`` through ``src/rts/PlayerActionGenerator.java``'s ``getRandom``).

Each draws among a unit's legal actions in ``Unit.getUnitActions``' order (:mod:`.unit_actions`) and keeps the
PlayerAction's accumulated ``ResourceUsage`` (``src/rts/ResourceUsage.java``): the cells reserved by every
assignment in progress and by the actions chosen so far (marked in the stamp plane ``GR_RESERVED``), and the
resources the PRODUCEs among them reserve for each player. The draws (:mod:`.jrandom`): under the java generator,
``util.Sampler.generator`` (``Sampler.weighted``, and RandomAI's picks) and RandomBiasedSingleUnitAI's own ``r``
seeded as the harness seeds them; under the fast generator, the fast generator. Every AI returns an empty
PlayerAction, drawing nothing, when none of its units is idle (``GameState.canExecuteAnyAction``).
"""

from __future__ import annotations

from .._jit import kernel, leaf_kernel
from .jrandom import own_int, sampler_double, sampler_int
from .layout import (
    A_ATTACK,
    A_HARVEST,
    A_IDLE,
    A_NONE,
    A_RETURN,
    G_H,
    G_N,
    G_PA_N,
    G_RES,
    G_W,
    GR_ORDER,
    GR_RESERVED,
    NONE_DURATION,
    P_RANDOM,
    P_RANDOM_BIASED,
    P_RANDOM_BIASED_SINGLE_UNIT,
    U_A_PARAM,
    U_A_TYPE,
    U_A_X,
    U_ALIVE,
    U_PLAYER,
)
from .rules import add_unit_action, mark, marked, new_round, reserved_cell, reserved_resources
from .state import State
from .unit_actions import action_at, unit_actions

BIASED_ACTION_WEIGHT = 5.0  # attack, harvest, return (RandomBiasedAI.java:27)
REGULAR_ACTION_WEIGHT = 1.0  # every other action (:26)


@leaf_kernel
def is_random_ai(policy: int) -> bool:
    """Whether ``policy`` (a ``layout.P_*`` code) is one of the random AIs."""
    return P_RANDOM_BIASED <= policy <= P_RANDOM


@leaf_kernel
def _ready(s: State, u: int, p: int) -> bool:
    """Unit ``u`` is on the board, player ``p``'s and without an assignment (``getActionAssignment(u) == null``)."""
    units = s.units
    return units[u, U_ALIVE] == 1 and units[u, U_PLAYER] == p and units[u, U_A_TYPE] == A_IDLE


@kernel
def can_execute_any_action(s: State, p: int) -> bool:
    """``GameState.canExecuteAnyAction(p)`` (GameState.java:384-391): some unit of ``p`` is idle."""
    for u in range(s.glob[G_N]):
        if _ready(s, u, p):
            return True
    return False


@kernel
def _base_usage(s: State) -> tuple:
    """The reserved resources of every assignment in progress (RandomBiasedAI.java:58-65,
    PlayerActionGenerator.java:56-62): their cells marked in a new round of ``GR_RESERVED``; returns the resources
    they reserve, (player 0's, player 1's)."""
    units, grid, glob = s.units, s.grid, s.glob
    cells = glob[G_W] * glob[G_H]
    new_round(grid, GR_RESERVED, cells)
    r0 = 0
    r1 = 0
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0 or units[v, U_A_TYPE] == A_IDLE:
            continue
        atype = units[v, U_A_TYPE]
        c = reserved_cell(s, v, atype, units[v, U_A_PARAM])
        if c >= 0:
            mark(grid, GR_RESERVED, cells, c)
        r0, r1 = _plus(r0, r1, units[v, U_PLAYER], reserved_resources(s, atype, units[v, U_A_X]))
    return r0, r1


@leaf_kernel
def _plus(r0: int, r1: int, p: int, amount: int) -> tuple:
    """The pair of per-player resources ``(r0, r1)`` with ``amount`` added to player ``p``'s (none to a neutral)."""
    if p == 0:
        return r0 + amount, r1
    if p == 1:
        return r0, r1 + amount
    return r0, r1


@leaf_kernel
def _resources_consistent(s: State, x0: int, x1: int, y0: int, y1: int) -> bool:
    """The resource half of ``X.consistentWith(Y, gs)`` (ResourceUsage.java:31-50) for X's and Y's reserved
    resources (``x0, x1``; ``y0, y1``): a player Y reserves nothing for is skipped, else X's and Y's together must
    not exceed that player's resources (when positive)."""
    glob = s.glob
    if y0 != 0 and x0 + y0 > 0 and x0 + y0 > glob[G_RES]:
        return False
    return not (y1 != 0 and x1 + y1 > 0 and x1 + y1 > glob[G_RES + 1])


@leaf_kernel
def _bias(atype: int) -> float:
    """RandomBiasedAI's weight of an action type (RandomBiasedAI.java:77-87)."""
    if atype == A_ATTACK or atype == A_HARVEST or atype == A_RETURN:
        return BIASED_ACTION_WEIGHT
    return REGULAR_ACTION_WEIGHT


@kernel
def weighted_biased(s: State, n: int) -> int:
    """``Sampler.weighted(distribution)`` (Sampler.java:118-135) over the ``n`` actions of the list in
    ``grid[GR_ORDER]`` weighted by :func:`_bias`: ``tmp = nextDouble() * total``, then the first index whose running
    sum reaches ``tmp``, summed in list order in float64 as Java does (the total is never 0: every weight is >= 1)."""
    total = 0.0
    for k in range(n):
        total += _bias(action_at(s, k)[0])
    tmp = sampler_double(s.glob) * total
    accum = 0.0
    for k in range(n):
        accum += _bias(action_at(s, k)[0])
        if accum >= tmp:
            return k
    return n - 1  # not reached: the sum ends at total >= tmp


@kernel
def _biased_choice(s: State, p: int, u: int, k: int, r0: int, r1: int) -> tuple:
    """One unit's turn of RandomBiasedAI (RandomBiasedAI.java:70-101): a weighted draw among its legal actions,
    kept if its usage is consistent with the PlayerAction's (``ua.resourceUsage.consistentWith(pa's)``, then
    merged), else NONE(10). Appends to ``pa[p]`` at entry ``k``; returns ``(k + 1, r0, r1)``."""
    grid, glob = s.grid, s.glob
    n = unit_actions(s, u, NONE_DURATION)
    atype, param, x, y = action_at(s, weighted_biased(s, n))
    c = reserved_cell(s, u, atype, param)
    x0, x1 = _plus(0, 0, p, reserved_resources(s, atype, x))
    cells = glob[G_W] * glob[G_H]
    if (c >= 0 and marked(grid, GR_RESERVED, cells, c)) or not _resources_consistent(s, x0, x1, r0, r1):
        return add_unit_action(s, p, k, u, A_NONE, NONE_DURATION, 0, 0), r0, r1
    if c >= 0:
        mark(grid, GR_RESERVED, cells, c)
    return add_unit_action(s, p, k, u, atype, param, x, y), r0 + x0, r1 + x1


@kernel
def random_biased_ai(s: State, p: int, r0: int, r1: int) -> None:
    """``RandomBiasedAI.getAction`` after its reservations (RandomBiasedAI.java:67-106): every idle unit of ``p``
    in unit-list order takes its turn (:func:`_biased_choice`)."""
    k = 0
    for u in range(s.glob[G_N]):
        if _ready(s, u, p):
            k, r0, r1 = _biased_choice(s, p, u, k, r0, r1)
    s.glob[G_PA_N + p] = k


@kernel
def random_biased_single_unit_ai(s: State, p: int, r0: int, r1: int) -> None:
    """``RandomBiasedSingleUnitAI.getAction`` after its reservations (RandomBiasedSingleUnitAI.java:67-114): one idle
    unit of ``p`` drawn by the AI's own ``r.nextInt`` takes RandomBiasedAI's turn, then ``fillWithNones(gs, p, 10)``
    gives every other idle unit NONE(10), in unit-list order."""
    glob = s.glob
    ready = 0
    for u in range(glob[G_N]):
        if _ready(s, u, p):
            ready += 1
    pick = own_int(glob, p, ready)
    chosen = -1
    for u in range(glob[G_N]):
        if _ready(s, u, p):
            if pick == 0:
                chosen = u
            pick -= 1
    k, r0, r1 = _biased_choice(s, p, chosen, 0, r0, r1)
    for u in range(glob[G_N]):
        if u != chosen and _ready(s, u, p):
            k = add_unit_action(s, p, k, u, A_NONE, NONE_DURATION, 0, 0)
    glob[G_PA_N + p] = k


@kernel
def _uniform_choice(s: State, p: int, u: int, r0: int, r1: int) -> tuple:
    """One unit's turn of ``PlayerActionGenerator.getRandom`` (PlayerActionGenerator.java:195-214): draw an action
    uniformly and remove it from the list until one is consistent (``pa's.consistentWith(ua.resourceUsage)``; NONE
    always is). Returns ``(action type, param, x, y, r0, r1)`` with its usage merged."""
    grid, glob = s.grid, s.glob
    cells = glob[G_W] * glob[G_H]
    n = unit_actions(s, u, NONE_DURATION)
    while True:
        j = sampler_int(glob, n)
        atype, param, x, y = action_at(s, j)
        for k in range(j, n - 1):  # l.remove(j)
            grid[GR_ORDER, k] = grid[GR_ORDER, k + 1]
        n -= 1
        c = reserved_cell(s, u, atype, param)
        x0, x1 = _plus(0, 0, p, reserved_resources(s, atype, x))
        if (c < 0 or not marked(grid, GR_RESERVED, cells, c)) and _resources_consistent(s, r0, r1, x0, x1):
            if c >= 0:
                mark(grid, GR_RESERVED, cells, c)
            return atype, param, x, y, r0 + x0, r1 + x1


@kernel
def random_ai(s: State, p: int, r0: int, r1: int) -> None:
    """``RandomAI.getAction`` after its reservations (RandomAI.java:39-48, PlayerActionGenerator.java:195-214):
    every idle unit of ``p`` in unit-list order takes a uniform consistent action (:func:`_uniform_choice`). Java
    draws from a fresh unseeded ``Random`` per call; the engine from the Sampler stream (java generator) or the
    fast generator."""
    k = 0
    for u in range(s.glob[G_N]):
        if _ready(s, u, p):
            atype, param, x, y, r0, r1 = _uniform_choice(s, p, u, r0, r1)
            k = add_unit_action(s, p, k, u, atype, param, x, y)
    s.glob[G_PA_N + p] = k


@kernel
def random_ai_action(s: State, p: int, policy: int) -> None:
    """``ai.getAction(p, gs)`` of the random AI ``policy`` into ``pa[p]``: empty when no unit of ``p`` is idle
    (``canExecuteAnyAction``, drawing nothing), else the AI's PlayerAction over the reservations of the assignments
    in progress."""
    s.glob[G_PA_N + p] = 0
    if not can_execute_any_action(s, p):
        return
    r0, r1 = _base_usage(s)
    if policy == P_RANDOM_BIASED:
        random_biased_ai(s, p, r0, r1)
    elif policy == P_RANDOM_BIASED_SINGLE_UNIT:
        random_biased_single_unit_ai(s, p, r0, r1)
    else:
        random_ai(s, p, r0, r1)
