"""MicroRTS pathfinders: the exact ``AStarPathFinding`` (RULES.md section 7.3) and ``BFSPathFinding``.

Both search the 4-connected grid from the unit's cell for the first *popped* cell within squared Euclidean
distance ``range**2`` of the target cell, expanding neighbours in the order up, right, down, left, and return the
direction of the first step (-1 when no cell in range is reachable or the start is already in range).
A cell is passable when ``GR_FREE`` (``GameState.free``: no wall, no unit, no in-progress move into it) is set
and ``GR_RU`` (cells claimed by the deciding player's earlier desires this cycle) is not.
"""

from __future__ import annotations

import numpy as np

from ._jit import kernel
from .layout import (DOWN, GR_CLOSED, GR_COST, GR_FREE, GR_HEUR, GR_OPEN, GR_PARENT, GR_RU, GR_SEEN, LEFT, PF_BFS,
                     RIGHT, UP)


@kernel
def _passable(grid: np.ndarray, c: int) -> bool:
    return grid[GR_FREE, c] == 1 and grid[GR_RU, c] == 0


@kernel
def _first_step(grid: np.ndarray, w: int, goal: int) -> int:
    """Walk the parent links back from ``goal`` and return the direction of the path's first step."""
    closed = grid[GR_CLOSED]
    pos = goal
    parent = closed[pos]
    last = pos
    while parent != pos:
        last = pos
        pos = parent
        parent = closed[pos]
    if last == pos + w:
        return DOWN
    if last == pos - 1:
        return LEFT
    if last == pos - w:
        return UP
    if last == pos + 1:
        return RIGHT
    return -1


@kernel
def _astar_add(grid: np.ndarray, n_open: int, new_pos: int, old_pos: int, h: int) -> int:
    """``AStarPathFinding.addToOpen``: insert just after the last element whose f >= the new f (so the array stays
    sorted by decreasing f and ties pop LIFO); returns the new open-list length."""
    open_ = grid[GR_OPEN]
    heur = grid[GR_HEUR]
    parents = grid[GR_PARENT]
    cost = grid[GR_COST]
    cost[new_pos] = cost[old_pos] + 1
    f = h + cost[new_pos]
    at = 0
    for i in range(n_open - 1, -1, -1):
        if heur[i] + cost[open_[i]] >= f:
            at = i + 1
            break
    for j in range(n_open, at, -1):
        open_[j] = open_[j - 1]
        heur[j] = heur[j - 1]
        parents[j] = parents[j - 1]
    open_[at] = new_pos
    heur[at] = h
    parents[at] = old_pos
    grid[GR_SEEN, new_pos] = 1
    return n_open + 1


@kernel
def astar(grid: np.ndarray, w: int, h: int, sx: int, sy: int, tx: int, ty: int, sq_range: int) -> int:
    """``AStarPathFinding.findPathToPositionInRange`` (AStarPathFinding.java:52-79, runAStar :175-295)."""
    cells = w * h
    closed = grid[GR_CLOSED]
    seen = grid[GR_SEEN]
    for i in range(cells):
        closed[i] = -1
        seen[i] = 0
    open_ = grid[GR_OPEN]
    heur = grid[GR_HEUR]
    parents = grid[GR_PARENT]
    start = sx + sy * w
    open_[0] = start
    heur[0] = abs(sx - tx) + abs(sy - ty)
    parents[0] = start
    seen[start] = 1
    grid[GR_COST, start] = 0
    n_open = 1
    while n_open > 0:
        n_open -= 1
        pos = open_[n_open]
        parent = parents[n_open]
        if closed[pos] != -1:
            continue
        closed[pos] = parent
        x = pos % w
        y = pos // w
        if (x - tx) * (x - tx) + (y - ty) * (y - ty) <= sq_range:
            return _first_step(grid, w, pos)
        if y > 0 and seen[pos - w] == 0 and _passable(grid, pos - w):
            n_open = _astar_add(grid, n_open, pos - w, pos, abs(x - tx) + abs(y - 1 - ty))
        if x < w - 1 and seen[pos + 1] == 0 and _passable(grid, pos + 1):
            n_open = _astar_add(grid, n_open, pos + 1, pos, abs(x + 1 - tx) + abs(y - ty))
        if y < h - 1 and seen[pos + w] == 0 and _passable(grid, pos + w):
            n_open = _astar_add(grid, n_open, pos + w, pos, abs(x - tx) + abs(y + 1 - ty))
        if x > 0 and seen[pos - 1] == 0 and _passable(grid, pos - 1):
            n_open = _astar_add(grid, n_open, pos - 1, pos, abs(x - 1 - tx) + abs(y - ty))
    return -1


@kernel
def _bfs_push(grid: np.ndarray, tail: int, pos: int, parent: int) -> int:
    grid[GR_OPEN, tail] = pos
    grid[GR_PARENT, tail] = parent
    grid[GR_SEEN, pos] = 1
    return tail + 1


@kernel
def bfs(grid: np.ndarray, w: int, h: int, sx: int, sy: int, tx: int, ty: int, sq_range: int) -> int:
    """``BFSPathFinding``: FIFO breadth-first search with the same neighbour order and goal test as A*."""
    cells = w * h
    closed = grid[GR_CLOSED]
    seen = grid[GR_SEEN]
    for i in range(cells):
        closed[i] = -1
        seen[i] = 0
    start = sx + sy * w
    tail = _bfs_push(grid, 0, start, start)
    head = 0
    while head < tail:
        pos = grid[GR_OPEN, head]
        parent = grid[GR_PARENT, head]
        head += 1
        if closed[pos] != -1:
            continue
        closed[pos] = parent
        x = pos % w
        y = pos // w
        if (x - tx) * (x - tx) + (y - ty) * (y - ty) <= sq_range:
            return _first_step(grid, w, pos)
        if y > 0 and seen[pos - w] == 0 and _passable(grid, pos - w):
            tail = _bfs_push(grid, tail, pos - w, pos)
        if x < w - 1 and seen[pos + 1] == 0 and _passable(grid, pos + 1):
            tail = _bfs_push(grid, tail, pos + 1, pos)
        if y < h - 1 and seen[pos + w] == 0 and _passable(grid, pos + w):
            tail = _bfs_push(grid, tail, pos + w, pos)
        if x > 0 and seen[pos - 1] == 0 and _passable(grid, pos - 1):
            tail = _bfs_push(grid, tail, pos - 1, pos)
    return -1


@kernel
def find_path(grid: np.ndarray, pf: int, w: int, h: int, sx: int, sy: int, tx: int, ty: int,
              sq_range: int) -> int:
    """Direction of the first step from (sx, sy) towards a cell within ``sq_range`` of (tx, ty), or -1."""
    if pf == PF_BFS:
        return bfs(grid, w, h, sx, sy, tx, ty, sq_range)
    return astar(grid, w, h, sx, sy, tx, ty, sq_range)
