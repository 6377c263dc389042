"""The observations of the tactical envs as engine kernels: the per-unit feature vector (``FEATURE_NAMES``) and the
board planes (``GRID_PLANES``)."""

from __future__ import annotations

import numpy as np

from .._jit import kernel, leaf_kernel
from ..engine.abstraction import closest_enemy, in_sight, is_building, visible_to
from ..engine.layout import (
    A_ATTACK,
    A_IDLE,
    A_MOVE,
    G_FOG,
    G_H,
    G_N,
    G_TIME,
    G_W,
    GR_TERRAIN,
    HEAVY,
    LIGHT,
    RANGED,
    T_CAN_MOVE,
    T_HP,
    T_RANGE,
    U_A_TYPE,
    U_ALIVE,
    U_HP,
    U_PLAYER,
    U_TYPE,
    U_X,
    U_Y,
    WORKER,
)
from ..engine.state import State
from .actions import closest_ally, manhattan

N_FEATURES = 30
FEATURE_NAMES = (
    "is_worker",
    "is_light",
    "is_heavy",
    "is_ranged",
    "hp_ratio",
    "x",
    "y",
    "busy",
    "enemy0_exists",
    "enemy0_dx",
    "enemy0_dy",
    "enemy0_hp_ratio",
    "enemy0_in_range",
    "enemy1_exists",
    "enemy1_dx",
    "enemy1_dy",
    "enemy1_hp_ratio",
    "enemy1_in_range",
    "ally_exists",
    "ally_dx",
    "ally_dy",
    "ally_hp_ratio",
    "building_exists",
    "building_dx",
    "building_dy",
    "building_hp_ratio",
    "enemies_alive_ratio",
    "allies_alive_ratio",
    "time_ratio",
    "enemy_in_sight",
)
TIME_FEATURE = FEATURE_NAMES.index("time_ratio")
BUSY_FEATURE = FEATURE_NAMES.index("busy")
"""The two features that change in a cycle that moves and hits nobody (positions, hit points and living units stay)."""
GRID_PLANES = (
    "hp_0",
    "hp_1",
    "hp_2",
    "hp_3",
    "hp_4plus",
    "owner_none",
    "owner_self",
    "owner_enemy",
    "type_none",
    "type_resource",
    "type_base",
    "type_barracks",
    "type_worker",
    "type_light",
    "type_heavy",
    "type_ranged",
    "action_idle",
    "action_move",
    "action_wait",
    "action_attack",
    "wall",
    "this_unit",
)
"""The one-hot planes of ``obs_type="grid"`` (gym-microrts style; written by ``step.board_planes``)."""
N_GRID_PLANES = len(GRID_PLANES)
PLANE_OWNER, PLANE_TYPE, PLANE_ACTION, PLANE_WALL, PLANE_SELF = (
    GRID_PLANES.index(p) for p in ("owner_none", "type_none", "action_idle", "wall", "this_unit")
)


@leaf_kernel
def _relative(s: State, u: int, v: int, w: int, h: int, sign: int, out: np.ndarray, k: int) -> None:
    """exists, dx/W, dy/H, hp ratio of unit ``v`` seen from ``u`` into ``out[k:k+4]`` (zeros when v < 0); the
    offsets times ``sign`` (-1: the board turned by 180 degrees)."""
    units, utt = s.units, s.utt
    if v < 0:
        for i in range(4):
            out[k + i] = 0.0
        return
    out[k] = 1.0
    out[k + 1] = sign * (units[v, U_X] - units[u, U_X]) / w
    out[k + 2] = sign * (units[v, U_Y] - units[u, U_Y]) / h
    out[k + 3] = units[v, U_HP] / utt[units[v, U_TYPE], T_HP]


@leaf_kernel
def view_cell(x: int, y: int, w: int, h: int, turned: bool) -> int:
    """The index ``x + y*W`` of cell (x, y) on a ``w`` x ``h`` board, or of the cell it lands on when the board is
    turned by 180 degrees (``turned``: Red's view in the two-team env)."""
    if turned:
        return (w - 1 - x) + (h - 1 - y) * w
    return x + y * w


@leaf_kernel
def in_range_of(s: State, u: int, v: int) -> bool:
    """Whether unit ``v`` is within ``u``'s attack range (the abstraction layer's Euclidean test)."""
    units, utt = s.units, s.utt
    dx = units[v, U_X] - units[u, U_X]
    dy = units[v, U_Y] - units[u, U_Y]
    r = utt[units[u, U_TYPE], T_RANGE]
    return dx * dx + dy * dy <= r * r


@kernel
def enemy_in_sight(s: State, u: int) -> bool:
    """An enemy non-building unit within ``u``'s sight radius."""
    units, glob = s.units, s.glob
    for v in range(glob[G_N]):
        if (
            units[v, U_ALIVE] == 1
            and units[v, U_PLAYER] >= 0
            and units[v, U_PLAYER] != units[u, U_PLAYER]
            and not is_building(units[v, U_TYPE])
            and in_sight(s, u, v)
        ):
            return True
    return False


@kernel
def unit_features(
    s: State, u: int, w: int, h: int, n_enemy0: int, n_ally0: int, max_cycles: int, out: np.ndarray
) -> None:
    """The float32 feature vector of unit ``u`` (``FEATURE_NAMES``) into ``out``, on the board as it is
    (:func:`view_features` unturned)."""
    view_features(s, u, w, h, n_enemy0, n_ally0, max_cycles, False, out)


@kernel
def view_features(
    s: State, u: int, w: int, h: int, n_enemy0: int, n_ally0: int, max_cycles: int, turned: bool, out: np.ndarray
) -> None:
    """The float32 feature vector of unit ``u`` (``FEATURE_NAMES``) into ``out``; all zero for a dead unit.

    Distances are relative offsets divided by the board width/height; "enemy" means enemy non-building units,
    nearest first (Manhattan, unit-list order on ties); ratios are hp / the type's full hp and alive / initial.
    ``turned``: on the board turned by 180 degrees (Red's view in the two-team env): the position is that of
    the cell the unit lands on, the offsets change sign (Blue's features of the same units on the turned board).
    """
    units, glob, utt = s.units, s.glob, s.utt
    for i in range(N_FEATURES):
        out[i] = 0.0
    if units[u, U_ALIVE] == 0:
        return
    t = units[u, U_TYPE]
    out[0] = 1.0 if t == WORKER else 0.0
    out[1] = 1.0 if t == LIGHT else 0.0
    out[2] = 1.0 if t == HEAVY else 0.0
    out[3] = 1.0 if t == RANGED else 0.0
    out[4] = units[u, U_HP] / utt[t, T_HP]
    sign = -1 if turned else 1
    x = w - 1 - units[u, U_X] if turned else units[u, U_X]
    y = h - 1 - units[u, U_Y] if turned else units[u, U_Y]
    out[5] = x / max(w - 1, 1)
    out[6] = y / max(h - 1, 1)
    out[7] = 0.0 if units[u, U_A_TYPE] == A_IDLE else 1.0
    # two nearest enemy units (only visible ones under partial observability)
    p = units[u, U_PLAYER]
    fog = glob[G_FOG] == 1 and p == 0
    e0 = -1
    e1 = -1
    d0 = 1 << 30
    d1 = 1 << 30
    n_enemy = 0
    n_ally = 0
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0 or units[v, U_PLAYER] < 0:
            continue
        if units[v, U_PLAYER] == p:
            if utt[units[v, U_TYPE], T_CAN_MOVE] == 1:
                n_ally += 1
            continue
        if is_building(units[v, U_TYPE]) or (fog and not visible_to(s, p, v)):
            continue
        n_enemy += 1
        d = manhattan(units, u, v)
        if d < d0:
            e1, d1 = e0, d0
            e0, d0 = v, d
        elif d < d1:
            e1, d1 = v, d
    _relative(s, u, e0, w, h, sign, out, 8)
    out[12] = 1.0 if e0 >= 0 and in_range_of(s, u, e0) else 0.0
    _relative(s, u, e1, w, h, sign, out, 13)
    out[17] = 1.0 if e1 >= 0 and in_range_of(s, u, e1) else 0.0
    _relative(s, u, closest_ally(s, u), w, h, sign, out, 18)
    _relative(s, u, closest_enemy(s, u, 2, True), w, h, sign, out, 22)
    out[26] = n_enemy / max(n_enemy0, 1)
    out[27] = n_ally / max(n_ally0, 1)
    out[28] = glob[G_TIME] / max(max_cycles, 1)
    out[29] = 1.0 if enemy_in_sight(s, u) else 0.0


@leaf_kernel
def fill(a: np.ndarray, value: float) -> None:
    """Every element of the 1-D ``a`` set to ``value``."""
    for c in range(len(a)):
        a[c] = value


@kernel
def board_planes(s: State, fog: bool, viewer: int, out: np.ndarray) -> None:
    """The board as ``observations.GRID_PLANES`` one-hot planes into the float32 ``out`` (``H*W*22``, cell-major:
    plane p of cell ``x + y*W`` at ``(x + y*W)*22 + p``), no agent's own cell marked, seen by player ``viewer``:
    owners relative to it, and for Red (1) the board turned by 180 degrees (:func:`view_cell`); with ``fog`` the
    enemies out of Blue's sight are left off."""
    units, grid, glob = s.units, s.grid, s.glob
    w, h = glob[G_W], glob[G_H]
    turned = viewer == 1
    fill(out, 0.0)
    for c in range(w * h):
        o = view_cell(c % w, c // w, w, h, turned) * N_GRID_PLANES
        out[o + PLANE_OWNER] = 1.0
        out[o + PLANE_TYPE] = 1.0
        out[o + PLANE_WALL] = 1.0 if grid[GR_TERRAIN, c] == 1 else 0.0
    for i in range(glob[G_N]):
        if units[i, U_ALIVE] == 0:
            continue
        p = units[i, U_PLAYER]
        if fog and p == 1 and not visible_to(s, 0, i):
            continue
        o = view_cell(units[i, U_X], units[i, U_Y], w, h, turned) * N_GRID_PLANES
        out[o + min(max(units[i, U_HP], 0), 4)] = 1.0
        out[o + PLANE_OWNER] = 0.0
        out[o + PLANE_OWNER + (0 if p < 0 else 1 if p == viewer else 2)] = 1.0
        out[o + PLANE_TYPE] = 0.0
        out[o + PLANE_TYPE + 1 + units[i, U_TYPE]] = 1.0
        a = units[i, U_A_TYPE]
        action = 0 if a == A_IDLE else 1 if a == A_MOVE else 3 if a == A_ATTACK else 2
        out[o + PLANE_ACTION + action] = 1.0
