"""MicroRTS pathfinders: the exact ``AStarPathFinding`` (docs/rules.md, "A* pathfinding") and ``BFSPathFinding``.

Both search the 4-connected grid from the unit's cell for the first *popped* cell within squared Euclidean distance
``range**2`` of the target cell, expanding neighbours in the order up, right, down, left, and return the direction of
the first step (-1 when no cell in range is reachable or the start is already in range). A cell is passable when it
is ``GameState.free`` (no wall, no unit, not reserved by an in-progress move: ``GR_RESERVED``) and not claimed by
the deciding player's earlier desires this cycle (``GR_RU``). Opened cells are stamp marks, so a search starts
without clearing the board.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel, leaf_kernel
from .layout import (
    DOWN,
    GR_BELOW,
    GR_BUCKET,
    GR_CLOSED,
    GR_COST,
    GR_OCC,
    GR_OPEN,
    GR_PARENT,
    GR_RESERVED,
    GR_RU,
    GR_SEEN,
    GR_TERRAIN,
    LEFT,
    PF_BFS,
    RIGHT,
    UP,
)
from .rules import new_round


@leaf_kernel
def _first_step(grid: np.ndarray, w: int, goal: int) -> int:
    """Walk the parent links back from ``goal`` and return the direction of the path's first step."""
    pos = goal
    parent = grid[GR_CLOSED, pos]
    last = pos
    while parent != pos:
        last = pos
        pos = parent
        parent = grid[GR_CLOSED, pos]
    if last == pos + w:
        return DOWN
    if last == pos - 1:
        return LEFT
    if last == pos - w:
        return UP
    if last == pos + 1:
        return RIGHT
    return -1


@leaf_kernel
def _open_start(grid: np.ndarray, start: int, seen: int, f: int) -> None:
    """:func:`_search`'s first open entry: the ``start`` cell (its own parent, seen, cost 0), alone on the stack
    of its ``f``."""
    grid[GR_OPEN, 0] = start
    grid[GR_PARENT, 0] = start
    grid[GR_SEEN, start] = seen
    grid[GR_COST, start] = 0
    grid[GR_BUCKET, f] = 0
    grid[GR_BELOW, 0] = -1


@kernel
def _search(grid: np.ndarray, fifo: bool, w: int, h: int, sx: int, sy: int, tx: int, ty: int, sq_range: int) -> int:
    """The shared search loop over the open entries ``GR_OPEN`` / ``GR_PARENT`` (cell, parent cell), appended as
    cells are opened (each cell at most once): BFS pops them in order (FIFO); A* pops what ``AStarPathFinding``'s
    array pops.

    Java keeps A*'s open list sorted by decreasing f = cost + Manhattan distance, inserts a cell just after the last
    element whose f is >= its own and pops the end: so the smallest f goes first, and among equal f the cell opened
    last (LIFO). That order is kept here with one LIFO stack per f (``GR_BUCKET[f]`` the top entry, ``GR_BELOW`` the
    next one down): O(1) per push and pop instead of a scan and shift. The Manhattan heuristic is consistent, so no
    cell is ever opened with an f below the one being expanded, and the lowest non-empty stack only moves up.

    A neighbour is opened when it is on the board, not yet seen and passable. The stamp planes are compared with
    their current stamps inline (the ``marked`` test of ``engine``, spelled out in this innermost loop: it is most
    of the reference interpreter's time)."""
    cells = w * h
    new_round(grid, GR_SEEN, cells)
    seen = grid[GR_SEEN, cells]
    reserved = grid[GR_RESERVED, cells]
    claimed = grid[GR_RU, cells]
    f_min = abs(sx - tx) + abs(sy - ty)  # A*: the lowest f whose stack may be non-empty ...
    f_max = f_min  # ... and the highest f whose stack is initialised
    _open_start(grid, sx + sy * w, seen, f_min)
    n = 1  # entries opened so far
    head = 0  # BFS: the next entry to pop
    while True:
        if fifo:
            if head == n:
                return -1
            k = head
            head += 1
        else:
            while f_min <= f_max and grid[GR_BUCKET, f_min] < 0:
                f_min += 1
            if f_min > f_max:
                return -1
            k = grid[GR_BUCKET, f_min]
            grid[GR_BUCKET, f_min] = grid[GR_BELOW, k]
        pos = grid[GR_OPEN, k]  # popped once: a cell is opened at most once, so it is never closed twice
        grid[GR_CLOSED, pos] = grid[GR_PARENT, k]
        x = pos % w
        y = pos // w
        if (x - tx) * (x - tx) + (y - ty) * (y - ty) <= sq_range:
            return _first_step(grid, w, pos)
        for c, ok, hc in (
            (pos - w, y > 0, abs(x - tx) + abs(y - 1 - ty)),
            (pos + 1, x < w - 1, abs(x + 1 - tx) + abs(y - ty)),
            (pos + w, y < h - 1, abs(x - tx) + abs(y + 1 - ty)),
            (pos - 1, x > 0, abs(x - 1 - tx) + abs(y - ty)),
        ):  # up, right, down, left
            if (
                ok
                and grid[GR_SEEN, c] != seen
                and grid[GR_TERRAIN, c] == 0
                and grid[GR_OCC, c] < 0
                and grid[GR_RESERVED, c] != reserved
                and grid[GR_RU, c] != claimed
            ):
                grid[GR_SEEN, c] = seen
                grid[GR_OPEN, n] = c
                grid[GR_PARENT, n] = pos
                if not fifo:
                    cost = grid[GR_COST, pos] + 1
                    grid[GR_COST, c] = cost
                    f = cost + hc
                    while f_max < f:
                        f_max += 1
                        grid[GR_BUCKET, f_max] = -1
                    grid[GR_BELOW, n] = grid[GR_BUCKET, f]
                    grid[GR_BUCKET, f] = n
                n += 1


@kernel
def astar(grid: np.ndarray, w: int, h: int, sx: int, sy: int, tx: int, ty: int, sq_range: int) -> int:
    """``AStarPathFinding.findPathToPositionInRange`` (AStarPathFinding.java:50-182)."""
    return _search(grid, False, w, h, sx, sy, tx, ty, sq_range)


@kernel
def bfs(grid: np.ndarray, w: int, h: int, sx: int, sy: int, tx: int, ty: int, sq_range: int) -> int:
    """``BFSPathFinding``: FIFO breadth-first search with the same neighbour order and goal test as A*."""
    return _search(grid, True, w, h, sx, sy, tx, ty, sq_range)


@kernel
def find_path(grid: np.ndarray, pf: int, w: int, h: int, sx: int, sy: int, tx: int, ty: int, sq_range: int) -> int:
    """Direction of the first step from (sx, sy) towards a cell within ``sq_range`` of (tx, ty), or -1."""
    if pf == PF_BFS:
        return bfs(grid, w, h, sx, sy, tx, ty, sq_range)
    return astar(grid, w, h, sx, sy, tx, ty, sq_range)
