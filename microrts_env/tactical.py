"""Tactical-scenario kernels shared by the envs and the fused evaluation path: the paper's actuators (ACE, ACB,
MTCA, IDLE) as abstract actions, their masks, the per-unit feature vector, and the Table 2 reward components.

All functions are engine kernels (numba-compiled when available) over the packed state of :mod:`.layout`.
"""

from __future__ import annotations

import numpy as np

from ._jit import kernel, leaf_kernel
from .abstraction import closest_enemy, in_sight, is_building, set_abstract_action, visible_to
from .layout import (A_IDLE, A_NONE, AA_ATTACK, AA_IDLE, AA_MOVE_NEAR, AA_NONE, E_BY, E_DMG,
                     E_HP_BEFORE, E_VICTIM, G_FOG, G_N, G_N_EVENTS, G_TIME, HEAVY, LIGHT, RANGED, T_CAN_MOVE, T_HP,
                     T_RANGE, U_A_TYPE, U_AA_TYPE, U_ALIVE, U_HP, U_PLAYER, U_TYPE, U_X, U_Y, WORKER)

# ---- tactical actions (ids fixed by DESIGN.md) -----------------------------------------------------------------
ACE, ACB, MTCA, IDLE = 0, 1, 2, 3
TACTICAL_NAMES = ("ACE", "ACB", "MTCA", "IDLE")
N_TACTICAL = 4

# results of applying an action to a unit
ISSUED, IGNORED_BUSY, NOT_APPLICABLE, ALREADY_THERE = 0, 1, 2, 3
RESULT_NAMES = ("issued", "ignored_busy", "not_applicable", "already_there")

# ---- reward components (DESIGN.md "Reward (Table 2)"), columns of the component array ---------------------------
(RC_LOCAL_DAMAGE, RC_TEAM_DAMAGE, RC_SELF_DAMAGE, RC_SPACING, RC_FORMATION, RC_IDLE, RC_KILL,
 RC_TIME_PRESSURE) = range(8)
N_COMPONENTS = 8
COMPONENT_NAMES = ("local_damage", "team_damage", "self_damage", "spacing", "formation", "idle", "kill",
                   "time_pressure")
DEFAULT_REWARD_WEIGHTS = {"local_damage": 1.0, "team_damage": 0.25, "self_damage": -1.0, "spacing": 0.05,
                          "formation": 0.05, "idle": -0.05, "kill": 0.5, "time_pressure": -0.0005}
KILL_RADIUS = 3  # Manhattan distance within which a destroyed enemy earns the kill bonus

# ---- feature vector (see :func:`unit_features`) ---------------------------------------------------------------
N_FEATURES = 30
FEATURE_NAMES = (
    "is_worker", "is_light", "is_heavy", "is_ranged", "hp_ratio", "x", "y", "busy",
    "enemy0_exists", "enemy0_dx", "enemy0_dy", "enemy0_hp_ratio", "enemy0_in_range",
    "enemy1_exists", "enemy1_dx", "enemy1_dy", "enemy1_hp_ratio", "enemy1_in_range",
    "ally_exists", "ally_dx", "ally_dy", "ally_hp_ratio",
    "building_exists", "building_dx", "building_dy", "building_hp_ratio",
    "enemies_alive_ratio", "allies_alive_ratio", "time_ratio", "enemy_in_sight",
)


@leaf_kernel
def manhattan(units: np.ndarray, a: int, b: int) -> int:
    """Manhattan distance between units ``a`` and ``b`` in cells."""
    return abs(units[a, U_X] - units[b, U_X]) + abs(units[a, U_Y] - units[b, U_Y])


@kernel
def closest_ally(units: np.ndarray, glob: np.ndarray, utt: np.ndarray, u: int) -> int:
    """The closest other mobile unit of ``u``'s player (Manhattan, first in unit-list order on ties), or -1."""
    best = -1
    best_d = 1 << 30
    for v in range(glob[G_N]):
        if v == u or units[v, U_ALIVE] == 0 or units[v, U_PLAYER] != units[u, U_PLAYER]:
            continue
        if utt[units[v, U_TYPE], T_CAN_MOVE] == 0:
            continue
        d = manhattan(units, u, v)
        if d < best_d:
            best_d = d
            best = v
    return best


@kernel
def apply_tactical(units: np.ndarray, glob: np.ndarray, utt: np.ndarray, u: int, action: int) -> int:
    """Give unit ``u`` the abstract action of tactical ``action``; returns a ``RESULT`` code.

    ACE = Attack the closest enemy non-building unit; ACB = Attack the closest enemy building; MTCA = MoveNear the
    closest ally (to a cell within range 1); IDLE = MicroRTS ``Idle``. Busy units ignore orders. An action that
    cannot apply (no target) or MTCA next to the ally removes the unit's abstract action, so it waits NONE(10).
    """
    if units[u, U_ALIVE] == 0 or units[u, U_A_TYPE] != A_IDLE:
        return IGNORED_BUSY
    target = -1
    if action == ACE:
        target = closest_enemy(units, glob, utt, u, 1, True)
    elif action == ACB:
        target = closest_enemy(units, glob, utt, u, 2, True)
    elif action == MTCA:
        target = closest_ally(units, glob, utt, u)
        if target >= 0 and manhattan(units, u, target) <= 1:
            units[u, U_AA_TYPE] = AA_NONE
            return ALREADY_THERE
    else:
        set_abstract_action(units, glob, u, AA_IDLE, -1, 0)
        return ISSUED
    if target < 0:
        units[u, U_AA_TYPE] = AA_NONE
        return NOT_APPLICABLE
    if action == MTCA:
        set_abstract_action(units, glob, u, AA_MOVE_NEAR, target, 1)
    else:
        set_abstract_action(units, glob, u, AA_ATTACK, target, 0)
    return ISSUED


@kernel
def tactical_mask(units: np.ndarray, glob: np.ndarray, utt: np.ndarray, u: int, out: np.ndarray) -> None:
    """``out[a] = 1`` where tactical action ``a`` applies to unit ``u`` now (all zero for a busy or dead unit)."""
    for a in range(N_TACTICAL):
        out[a] = 0
    if units[u, U_ALIVE] == 0 or units[u, U_A_TYPE] != A_IDLE:
        return
    out[ACE] = 1 if closest_enemy(units, glob, utt, u, 1, True) >= 0 else 0
    out[ACB] = 1 if closest_enemy(units, glob, utt, u, 2, True) >= 0 else 0
    out[MTCA] = 1 if closest_ally(units, glob, utt, u) >= 0 else 0
    out[IDLE] = 1


@leaf_kernel
def _relative(units: np.ndarray, utt: np.ndarray, u: int, v: int, w: int, h: int, out: np.ndarray, k: int) -> None:
    """exists, dx/W, dy/H, hp ratio of unit ``v`` seen from ``u`` into ``out[k:k+4]`` (zeros when v < 0)."""
    if v < 0:
        for i in range(4):
            out[k + i] = 0.0
        return
    out[k] = 1.0
    out[k + 1] = (units[v, U_X] - units[u, U_X]) / w
    out[k + 2] = (units[v, U_Y] - units[u, U_Y]) / h
    out[k + 3] = units[v, U_HP] / utt[units[v, U_TYPE], T_HP]


@leaf_kernel
def in_range_of(units: np.ndarray, utt: np.ndarray, u: int, v: int) -> bool:
    """Whether unit ``v`` is within ``u``'s attack range (the abstraction layer's Euclidean test)."""
    dx = units[v, U_X] - units[u, U_X]
    dy = units[v, U_Y] - units[u, U_Y]
    r = utt[units[u, U_TYPE], T_RANGE]
    return dx * dx + dy * dy <= r * r


@kernel
def enemy_in_sight(units: np.ndarray, glob: np.ndarray, utt: np.ndarray, u: int) -> bool:
    """An enemy non-building unit within ``u``'s sight radius."""
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 1 and units[v, U_PLAYER] >= 0 and units[v, U_PLAYER] != units[u, U_PLAYER]:
            if not is_building(units[v, U_TYPE]) and in_sight(units, utt, u, v):
                return True
    return False


@kernel
def unit_features(units: np.ndarray, glob: np.ndarray, utt: np.ndarray, u: int, w: int, h: int, n_enemy0: int,
                  n_ally0: int, max_cycles: int, out: np.ndarray) -> None:
    """The float32 feature vector of unit ``u`` (``FEATURE_NAMES``) into ``out``; all zero for a dead unit.

    Distances are relative offsets divided by the board width/height; "enemy" means enemy non-building units,
    nearest first (Manhattan, unit-list order on ties); ratios are hp / the type's full hp and alive / initial.
    """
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
    out[5] = units[u, U_X] / max(w - 1, 1)
    out[6] = units[u, U_Y] / max(h - 1, 1)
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
        if is_building(units[v, U_TYPE]) or (fog and not visible_to(units, glob, utt, p, v)):
            continue
        n_enemy += 1
        d = manhattan(units, u, v)
        if d < d0:
            e1, d1 = e0, d0
            e0, d0 = v, d
        elif d < d1:
            e1, d1 = v, d
    _relative(units, utt, u, e0, w, h, out, 8)
    out[12] = 1.0 if e0 >= 0 and in_range_of(units, utt, u, e0) else 0.0
    _relative(units, utt, u, e1, w, h, out, 13)
    out[17] = 1.0 if e1 >= 0 and in_range_of(units, utt, u, e1) else 0.0
    _relative(units, utt, u, closest_ally(units, glob, utt, u), w, h, out, 18)
    _relative(units, utt, u, closest_enemy(units, glob, utt, u, 2, True), w, h, out, 22)
    out[26] = n_enemy / max(n_enemy0, 1)
    out[27] = n_ally / max(n_ally0, 1)
    out[28] = glob[G_TIME] / max(max_cycles, 1)
    out[29] = 1.0 if enemy_in_sight(units, glob, utt, u) else 0.0


@kernel
def snapshot_tick(units: np.ndarray, glob: np.ndarray, hp: np.ndarray, waiting: np.ndarray) -> None:
    """Before ``cycle()``: remember every unit's hp and whether its current order is a wait (NONE)."""
    for u in range(glob[G_N]):
        hp[u] = units[u, U_HP] if units[u, U_ALIVE] == 1 else 0
        waiting[u] = 1 if units[u, U_ALIVE] == 1 and units[u, U_A_TYPE] == A_NONE else 0


@kernel
def tick_rewards(units: np.ndarray, glob: np.ndarray, utt: np.ndarray, events: np.ndarray, hp: np.ndarray,
                 waiting: np.ndarray, p: int, weights: np.ndarray, out: np.ndarray) -> None:
    """Weighted Table 2 components of the tick that just ran, for every unit of player ``p`` that was alive when
    it started (``hp[u] > 0`` in the :func:`snapshot_tick` taken before ``cycle()``), into ``out[u, RC_*]`` (the
    rows of ``p``'s units are rewritten, zeros for those not alive at the start; other rows are never written).

    Damage terms count hp actually removed (capped at the victim's remaining hp) by this tick's attacks; the kill
    bonus counts enemies destroyed this tick within Manhattan distance 3; spacing, formation and idle are scored
    only for units still alive; the idle penalty applies when the unit's order during the tick was a wait while
    enemy units (buildings included) existed; time pressure counts the enemies alive after the tick; formation:
    the Ranged is farther than the Heavy from the enemy closest to the Ranged (``p``'s first alive Heavy and
    Ranged).
    """
    n = glob[G_N]
    for u in range(n):
        if units[u, U_PLAYER] == p:
            for c in range(N_COMPONENTS):
                out[u, c] = 0.0
    team = 0
    for k in range(glob[G_N_EVENTS]):
        a = events[k, E_BY]
        v = events[k, E_VICTIM]
        if units[a, U_PLAYER] == p and v >= 0 and units[v, U_PLAYER] != p and units[v, U_PLAYER] >= 0:
            dealt = min(events[k, E_DMG], events[k, E_HP_BEFORE])
            out[a, RC_LOCAL_DAMAGE] += dealt
            team += dealt
    # one pass: enemies alive before / after the tick, whether one died, p's first alive Heavy and Ranged
    enemies_before = 0
    enemies_now = 0
    died = False
    heavy = -1
    ranged = -1
    for v in range(n):
        pv = units[v, U_PLAYER]
        if pv < 0:
            continue
        if pv != p:
            if hp[v] > 0:
                enemies_before += 1
                died = died or units[v, U_ALIVE] == 0
            if units[v, U_ALIVE] == 1:
                enemies_now += 1
        elif units[v, U_ALIVE] == 1:
            if units[v, U_TYPE] == HEAVY and heavy < 0:
                heavy = v
            elif units[v, U_TYPE] == RANGED and ranged < 0:
                ranged = v
    formation = False
    if heavy >= 0 and ranged >= 0:
        e = closest_enemy(units, glob, utt, ranged, 0, False)
        formation = e >= 0 and manhattan(units, ranged, e) > manhattan(units, heavy, e)
    for u in range(n):
        if units[u, U_PLAYER] != p or hp[u] <= 0:
            continue
        out[u, RC_TEAM_DAMAGE] = team - out[u, RC_LOCAL_DAMAGE]
        out[u, RC_SELF_DAMAGE] = hp[u] - max(units[u, U_HP], 0)  # a dead unit's hp is <= 0
        kills = 0
        if died:
            for v in range(n):
                if hp[v] > 0 and units[v, U_ALIVE] == 0 and units[v, U_PLAYER] >= 0 and units[v, U_PLAYER] != p:
                    if manhattan(units, u, v) <= KILL_RADIUS:
                        kills += 1
        out[u, RC_KILL] = kills
        out[u, RC_TIME_PRESSURE] = enemies_now
        if units[u, U_ALIVE] == 1:
            for v in range(n):
                if v != u and units[v, U_ALIVE] == 1 and units[v, U_PLAYER] == p:
                    d = manhattan(units, u, v)
                    if d >= 1 and d <= 2:
                        out[u, RC_SPACING] = 1.0
                        break
            out[u, RC_FORMATION] = 1.0 if formation else 0.0
            out[u, RC_IDLE] = 1.0 if waiting[u] == 1 and enemies_before > 0 else 0.0
        for c in range(N_COMPONENTS):
            out[u, c] *= weights[c]


@kernel
def still_tick_rewards(units: np.ndarray, glob: np.ndarray, hp: np.ndarray, waiting: np.ndarray, p: int,
                       weights: np.ndarray, out: np.ndarray) -> None:
    """:func:`tick_rewards` of a tick that changed no unit (its cycle executed no move and no attack, or it was
    a skipped quiet tick), given ``out`` as the previous :func:`tick_rewards` or :func:`still_tick_rewards`
    left it on these same positions, hit points and living units. Spacing and formation depend on those alone
    and are kept; damage, kills and self-damage are zero; time pressure and idle are recomputed. The result is
    :func:`tick_rewards`'s, bit for bit (the tests check it); the fused path calls it for most ticks."""
    n = glob[G_N]
    enemies_before = 0
    enemies_now = 0
    for v in range(n):
        if units[v, U_PLAYER] >= 0 and units[v, U_PLAYER] != p:
            if hp[v] > 0:
                enemies_before += 1
            if units[v, U_ALIVE] == 1:
                enemies_now += 1
    for u in range(n):
        if units[u, U_PLAYER] != p:
            continue
        if hp[u] <= 0:
            for c in range(N_COMPONENTS):
                out[u, c] = 0.0
            continue
        for c in (RC_LOCAL_DAMAGE, RC_TEAM_DAMAGE, RC_SELF_DAMAGE, RC_KILL):
            out[u, c] = 0.0 * weights[c]
        out[u, RC_TIME_PRESSURE] = enemies_now * weights[RC_TIME_PRESSURE]
        out[u, RC_IDLE] = (1.0 if waiting[u] == 1 and enemies_before > 0 else 0.0) * weights[RC_IDLE]


@leaf_kernel
def unit_reward(components: np.ndarray, u: int) -> float:
    """The reward of unit ``u``: its weighted components summed in ``COMPONENT_NAMES`` order (left to right, so
    every path that scores an episode adds them up identically)."""
    total = 0.0
    for c in range(N_COMPONENTS):
        total += components[u, c]
    return total
