"""What a deciding AbstractionLayerAI player sees as taken (docs/rules.md, "The abstraction layer's economy actions").

Two ``ResourceUsage``s decide which of its desires a player keeps: the usage of the assignments in progress
(``GameState.getResourceUsage``: the cells MOVEs and PRODUCEs will fill, the costs of PRODUCEs, both players'; kept
in ``GR_RESERVED`` and ``glob[G_RESERVED_RES]``) and the usage of the player's own earlier desires of the cycle
(``translateActions``' ``ru``, ``GR_RU``), which A* treats as blocked (AStarPathFinding.java:70-74).
:func:`action_allowed` is ``GameState.isUnitActionAllowed`` (GameState.java:402-427) and :func:`desire_consistent`
the ``PlayerAction.consistentWith`` test of translateActions' composition (AbstractionLayerAI.java:100-109).
"""

from __future__ import annotations

from .._jit import kernel, leaf_kernel
from .layout import (
    A_MOVE,
    A_PRODUCE,
    G_H,
    G_N,
    G_PF,
    G_RES,
    G_RESERVED_RES,
    G_W,
    GR_OCC,
    GR_RESERVED,
    GR_RU,
    GR_TERRAIN,
    U_A_PARAM,
    U_A_TYPE,
    U_A_X,
    U_ALIVE,
    U_PLAYER,
    U_X,
    U_Y,
)
from .pathfinding import find_path
from .rules import mark, marked, move_target, new_round, reserved_resources
from .state import State


@kernel
def begin_decision(s: State) -> None:
    """Before a player's first abstract action executes: ``GR_RESERVED`` = the cells of the MOVEs and PRODUCEs in
    progress (``GameState.free``, GameState.java:168-184), ``G_RESERVED_RES`` = the costs of the PRODUCEs in
    progress per player, ``GR_RU`` empty."""
    units, grid, glob = s.units, s.grid, s.glob
    cells = glob[G_W] * glob[G_H]
    new_round(grid, GR_RESERVED, cells)
    new_round(grid, GR_RU, cells)
    glob[G_RESERVED_RES] = 0
    glob[G_RESERVED_RES + 1] = 0
    for v in range(glob[G_N]):
        atype = units[v, U_A_TYPE]
        if units[v, U_ALIVE] == 1 and (atype == A_MOVE or atype == A_PRODUCE):
            c = move_target(s, v, units[v, U_A_PARAM])
            if c >= 0:
                mark(grid, GR_RESERVED, cells, c)
            glob[G_RESERVED_RES + units[v, U_PLAYER]] += reserved_resources(s, atype, units[v, U_A_X])


@leaf_kernel
def in_progress_resources_allow(s: State, p: int, cost: int) -> bool:
    """``ua.resourceUsage().consistentWith(inProgress)`` on resources (ResourceUsage.java:38-47): for each player
    whose PRODUCEs in progress reserve something (a player reserving nothing is skipped, however much ``cost`` is),
    those reservations plus the new action's ``cost`` (player ``p``'s) must not exceed its resources."""
    glob = s.glob
    for i in range(2):
        held = glob[G_RESERVED_RES + i]
        if held == 0:
            continue
        total = held + (cost if i == p else 0)
        if total > 0 and total > glob[G_RES + i]:
            return False
    return True


@leaf_kernel
def action_allowed(s: State, u: int, atype: int, param: int, x: int) -> bool:
    """``GameState.isUnitActionAllowed`` (GameState.java:402-427) for unit ``u``'s MOVE or PRODUCE (of type ``x``):
    a MOVE's destination on the board, no wall, no unit; then the action's cell not among the cells in progress and
    its cost consistent with the reservations in progress (:func:`in_progress_resources_allow`). A PRODUCE's cell
    itself is not tested for units or walls (issueSafe does that)."""
    grid, glob = s.grid, s.glob
    cells = glob[G_W] * glob[G_H]
    c = move_target(s, u, param)
    if atype == A_MOVE and (c < 0 or grid[GR_TERRAIN, c] != 0 or grid[GR_OCC, c] >= 0):
        return False
    if c >= 0 and marked(grid, GR_RESERVED, cells, c):
        return False
    return in_progress_resources_allow(s, s.units[u, U_PLAYER], reserved_resources(s, atype, x))


@leaf_kernel
def claim_desire(s: State, u: int, atype: int, param: int) -> None:
    """``ru.merge(ua.resourceUsage(...))`` (AbstractionLayerAI.java:89): a MOVE's or PRODUCE's cell on the board
    becomes blocked for the player's later searches this cycle (``GR_RU``)."""
    if atype == A_MOVE or atype == A_PRODUCE:
        c = move_target(s, u, param)
        if c >= 0:
            mark(s.grid, GR_RU, s.glob[G_W] * s.glob[G_H], c)


@leaf_kernel
def desire_consistent(s: State, u: int, atype: int, param: int, x: int) -> bool:
    """``pa.consistentWith(r2, gs)`` then ``merge`` (AbstractionLayerAI.java:103-108): a desire whose cell is taken
    by the assignments in progress or an accepted desire, or whose cost with the player's reservations exceeds its
    resources, is dropped; an accepted one reserves its cell and cost."""
    grid, glob = s.grid, s.glob
    cells = glob[G_W] * glob[G_H]
    if atype != A_MOVE and atype != A_PRODUCE:
        return True
    c = move_target(s, u, param)
    if c >= 0 and marked(grid, GR_RESERVED, cells, c):
        return False
    p = s.units[u, U_PLAYER]
    cost = reserved_resources(s, atype, x)
    if cost > 0 and glob[G_RESERVED_RES + p] + cost > glob[G_RES + p]:
        return False
    if c >= 0:
        mark(grid, GR_RESERVED, cells, c)
    glob[G_RESERVED_RES + p] += cost
    return True


@kernel
def path_step(s: State, u: int, tx: int, ty: int, sq_range: int) -> int:
    """The pathfinder's first step from unit ``u`` towards a cell within ``sq_range`` (squared Euclidean) of cell
    (``tx``, ``ty``), or -1 (none reachable, or ``u`` already in range). The target may be off the board (a Build
    site of ``(-1, 0)``): only cells on the board are searched."""
    units, grid, glob = s.units, s.grid, s.glob
    return find_path(grid, glob[G_PF], glob[G_W], glob[G_H], units[u, U_X], units[u, U_Y], tx, ty, sq_range)
