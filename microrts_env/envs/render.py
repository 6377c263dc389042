"""Viewers: a text board (``ansi``) and numpy-drawn RGB frames (``rgb_array``) of a :class:`GameState`, and the envs'
``render()`` over them."""

from __future__ import annotations

import numpy as np

from ..engine import layout as L
from ..engine.state import GameState

_LETTERS = "$BKWLHR"  # Resource, Base, barracKs, Worker, Light, Heavy, Ranged
_OWNER_RGB = {-1: (200, 170, 40), 0: (40, 90, 230), 1: (220, 50, 40)}
_BACKGROUND = (235, 235, 225)
_GRIDLINE = (200, 200, 190)
_WALL = (70, 70, 70)


def ansi(state: GameState) -> str:
    """The board as text: ``#`` wall, ``.`` empty, a letter per unit (upper case Blue/player 0, lower case Red,
    ``$`` Resource), then one line per unit with its hp and current action."""
    w, h = state.scenario.width, state.scenario.height
    rows = [["#" if state.grid[L.GR_TERRAIN, x + y * w] else "." for x in range(w)] for y in range(h)]
    lines = []
    for i in state.alive():
        u = state.units[i]
        c = _LETTERS[u[L.U_TYPE]]
        rows[u[L.U_Y]][u[L.U_X]] = c.lower() if u[L.U_PLAYER] == 1 else c
        act = "idle" if u[L.U_A_TYPE] == L.A_IDLE else L.ACTION_NAMES[u[L.U_A_TYPE]]
        lines.append(
            f"  {L.TYPE_NAMES[u[L.U_TYPE]]:<8} id={u[L.U_ID]:<3} p={u[L.U_PLAYER]:>2} "
            f"({u[L.U_X]},{u[L.U_Y]}) hp={u[L.U_HP]} {act}"
        )
    board = "\n".join("".join(r) for r in rows)
    return f"t={state.time}\n{board}\n" + "\n".join(lines) + "\n"


def rgb_array(state: GameState, cell: int = 16) -> np.ndarray:
    """An ``(H*cell, W*cell, 3)`` uint8 frame: grid, walls, units as owner-coloured squares (buildings larger,
    Ranged as a diamond, Light small, Heavy large) with a green hp bar along the top of their cell."""
    w, h = state.scenario.width, state.scenario.height
    img = np.empty((h * cell, w * cell, 3), dtype=np.uint8)
    img[:] = _BACKGROUND
    img[::cell, :] = _GRIDLINE
    img[:, ::cell] = _GRIDLINE
    walls = state.grid[L.GR_TERRAIN, : w * h].reshape(h, w)
    for y, x in zip(*np.nonzero(walls), strict=True):
        img[y * cell : (y + 1) * cell, x * cell : (x + 1) * cell] = _WALL
    yy, xx = np.mgrid[0:cell, 0:cell]
    centre = (cell - 1) / 2
    for i in state.alive():
        u = state.units[i]
        t = int(u[L.U_TYPE])
        if t == L.RANGED:
            shape = np.abs(yy - centre) + np.abs(xx - centre) <= cell * 0.42
        else:
            margin = {L.BASE: 1, L.BARRACKS: 1, L.HEAVY: 2, L.LIGHT: 4, L.WORKER: 5, L.RESOURCE: 3}[t]
            shape = (yy >= margin) & (yy < cell - margin) & (xx >= margin) & (xx < cell - margin)
        patch = img[u[L.U_Y] * cell : (u[L.U_Y] + 1) * cell, u[L.U_X] * cell : (u[L.U_X] + 1) * cell]
        patch[shape] = _OWNER_RGB[int(u[L.U_PLAYER])]
        full = max(int(state.utt[t, L.T_HP]), int(u[L.U_HP0]), 1)
        bar = round((cell - 2) * max(int(u[L.U_HP]), 0) / full)
        patch[1:3, 1 : cell - 1] = (60, 60, 60)
        patch[1:3, 1 : 1 + bar] = (40, 200, 60)
    return img


def render(state: GameState, mode: str | None) -> str | np.ndarray | None:
    """An env's ``render()`` in ``mode``: ``ansi`` the text board, ``rgb_array`` a frame, ``human`` prints the text
    board and returns None, ``None`` nothing."""
    if mode == "human":
        print(ansi(state))
        return None
    if mode == "ansi":
        return ansi(state)
    if mode == "rgb_array":
        return rgb_array(state)
    return None
