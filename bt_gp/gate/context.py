"""A unit's situation as the gate and the BT terminals read it: a small integer context vector (``CX_*`` fields)
with the paper's 72-state index, computed from the unit's env observation (the feature vector of
``microrts_env.envs.observations``) or, on the fused path, straight from the packed state (the same vector).

Gate state (docs/evolution.md): ``b_hp`` (hp ratio < 0.33 -> 0, < 0.66 -> 1, else 2), ``b_enemy`` (an enemy unit
within sight radius), ``b_inRange`` (the closest enemy unit within attack range), ``b_allyDist`` (nearest ally at
Manhattan distance <= 2 -> 0, <= 5 -> 1, farther or none -> 2), ``b_base`` (an enemy building exists): 3*2*2*3*2 = 72
states.
"""

from __future__ import annotations

import numpy as np

from microrts_env._jit import kernel, leaf_kernel
from microrts_env.engine import layout as L
from microrts_env.engine.abstraction import in_sight, is_building, visible_to
from microrts_env.engine.state import State
from microrts_env.envs.observations import in_range_of

N_STATES = 72

# context vector fields
CX_STATE, CX_ENEMY, CX_ALLY2, CX_BUILDING, CX_MTCA, CX_DETECTED, CX_IN_RANGE, CX_IDLE = range(8)
N_CONTEXT = 8
CX_FG_BITS = 8
"""A full-game context's extra field (``bt_gp.fullgame.context``): bit ``c`` set where terminal code ``c`` applies
(an actuator: the unit's type allows it, and a full-game one can issue its order now) or holds (a condition)."""
N_CONTEXT_FULLGAME = 9
MTCA_NO_ALLY, MTCA_ADJACENT, MTCA_GO = 0, 1, 2

# feature indices (microrts_env.envs.observations.FEATURE_NAMES)
_F_HP, _F_BUSY, _F_ENEMY, _F_IN_RANGE, _F_ALLY, _F_ALLY_DX, _F_ALLY_DY, _F_BUILDING, _F_SIGHT = (
    4,
    7,
    8,
    12,
    18,
    19,
    20,
    22,
    29,
)


@leaf_kernel
def _context(
    b_hp: int, detected: int, in_range: int, ally_d: int, building: int, enemy: int, idle: int, out: np.ndarray
) -> None:
    """Fill ``out`` from the gate-state buckets and flags (``ally_d``: Manhattan distance to the nearest ally,
    ``1 << 20`` for none)."""
    b_ally = 0 if ally_d <= 2 else (1 if ally_d <= 5 else 2)
    out[CX_STATE] = (((b_hp * 2 + detected) * 2 + in_range) * 3 + b_ally) * 2 + building
    out[CX_ENEMY] = enemy
    out[CX_ALLY2] = 1 if ally_d <= 2 else 0
    out[CX_BUILDING] = building
    out[CX_MTCA] = MTCA_NO_ALLY if ally_d == 1 << 20 else (MTCA_ADJACENT if ally_d <= 1 else MTCA_GO)
    out[CX_DETECTED] = detected
    out[CX_IN_RANGE] = in_range
    out[CX_IDLE] = idle


@kernel
def context_from_features(f: np.ndarray, w: int, h: int, out: np.ndarray) -> None:
    """Fill the context vector ``out`` from a unit's feature vector ``f`` on a ``w`` x ``h`` board."""
    d = 1 << 20
    if f[_F_ALLY] > 0.5:
        d = int(round(abs(f[_F_ALLY_DX] * w))) + int(round(abs(f[_F_ALLY_DY] * h)))  # noqa: RUF046 - numba
    hp = f[_F_HP]
    b_hp = 0 if hp < 0.33 else (1 if hp < 0.66 else 2)
    _context(
        b_hp,
        1 if f[_F_SIGHT] > 0.5 else 0,
        1 if f[_F_IN_RANGE] > 0.5 else 0,
        d,
        1 if f[_F_BUILDING] > 0.5 else 0,
        1 if f[_F_ENEMY] > 0.5 else 0,
        1 if f[_F_BUSY] < 0.5 else 0,
        out,
    )


@leaf_kernel
def unit_context(s: State, u: int, out: np.ndarray) -> None:
    """The context of unit ``u`` straight from the packed state, in one pass over the units: the same vector as
    ``context_from_features(observations.unit_features(...))`` (the env observation's route; the tests check they
    agree), without building the float feature vector. The fused path uses it for every decision and TD update.

    hp buckets compare integers (``100 * hp < 33 * full hp``), which is the float comparison of the feature's
    ratio for any full hp below 10**6; a dead unit gets the context of the all-zero feature vector."""
    units, glob, utt = s.units, s.glob, s.utt
    if units[u, L.U_ALIVE] == 0:
        _context(0, 0, 0, 1 << 20, 0, 0, 1, out)
        return
    p = units[u, L.U_PLAYER]
    fog = glob[L.G_FOG] == 1 and p == 0
    detected = 0
    building = 0
    e0 = -1
    d0 = 1 << 30
    ally_d = 1 << 20
    for v in range(glob[L.G_N]):
        if units[v, L.U_ALIVE] == 0 or units[v, L.U_PLAYER] < 0:
            continue
        d = abs(units[v, L.U_X] - units[u, L.U_X]) + abs(units[v, L.U_Y] - units[u, L.U_Y])
        if units[v, L.U_PLAYER] == p:
            if v != u and utt[units[v, L.U_TYPE], L.T_CAN_MOVE] == 1 and d < ally_d:
                ally_d = d
            continue
        if is_building(units[v, L.U_TYPE]):
            if building == 0 and not (fog and not visible_to(s, p, v)):
                building = 1
            continue
        if detected == 0 and in_sight(s, u, v):
            detected = 1
        if d < d0 and not (fog and not visible_to(s, p, v)):
            e0 = v
            d0 = d
    in_range = 1 if e0 >= 0 and in_range_of(s, u, e0) else 0
    hp100 = 100 * units[u, L.U_HP]
    full = utt[units[u, L.U_TYPE], L.T_HP]
    b_hp = 0 if hp100 < 33 * full else (1 if hp100 < 66 * full else 2)
    idle = 1 if units[u, L.U_A_TYPE] == L.A_IDLE else 0
    _context(b_hp, detected, in_range, ally_d, building, 1 if e0 >= 0 else 0, idle, out)
