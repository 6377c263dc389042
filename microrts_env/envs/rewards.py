"""The paper's Table 2 reward components per unit per tick, as engine kernels, and the scores built from them:
``F_base`` (Eq. 8) and the state terms' potential (docs/architecture.md names this module their one home)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .._jit import kernel, leaf_kernel
from ..engine.abstraction import closest_enemy
from ..engine.layout import (
    A_NONE,
    E_BY,
    E_DMG,
    E_HP_BEFORE,
    E_VICTIM,
    G_DAMAGE,
    G_N,
    G_N_EVENTS,
    HEAVY,
    RANGED,
    U_A_TYPE,
    U_ALIVE,
    U_HP,
    U_PLAYER,
    U_TYPE,
)
from ..engine.rules import team_totals
from ..engine.state import State
from .actions import closest_ally_of_type, manhattan

# ---- reward components (Table 2, docs/envs.md "PettingZoo": Rewards), columns of the component array ------------
(RC_LOCAL_DAMAGE, RC_TEAM_DAMAGE, RC_SELF_DAMAGE, RC_SPACING, RC_FORMATION, RC_IDLE, RC_KILL, RC_TIME_PRESSURE) = range(
    8
)
N_COMPONENTS = 8
COMPONENT_NAMES = (
    "local_damage",
    "team_damage",
    "self_damage",
    "spacing",
    "formation",
    "idle",
    "kill",
    "time_pressure",
)

DEFAULT_REWARD_WEIGHTS = {
    "local_damage": 1.0,
    "team_damage": 0.25,
    "self_damage": -1.0,
    "spacing": 0.05,
    "formation": 0.05,
    "idle": -0.05,
    "kill": 0.5,
    "time_pressure": -0.0005,
}
FBASE_WEIGHTS = {
    "local_damage": 1.0,
    "team_damage": 0.0,
    "self_damage": -1.0,
    "spacing": 0.0,
    "formation": 0.0,
    "idle": 0.0,
    "kill": 0.0,
    "time_pressure": 0.0,
}
"""Weights under which an episode's team return is ``damage_Blue - damage_Red`` (hp actually removed), so that
``F_base = hp0_Blue - hp0_Red + 2 * return``: the training reward of the deep-RL baselines."""
KILL_RADIUS = 3  # Manhattan distance within which a destroyed enemy earns the kill bonus
POTENTIAL_TERMS = (RC_SPACING, RC_FORMATION)
"""The state terms: the components whose weighted sum over a tick's units is the tick's potential Phi (potential-
based shaping, ``bt_gp.config``'s ``total_reward = "potential"``)."""
_POTENTIAL_NAMES = tuple(COMPONENT_NAMES[c] for c in POTENTIAL_TERMS)


@leaf_kernel
def snapshot_tick(s: State, hp: np.ndarray, waiting: np.ndarray) -> None:
    """Before ``cycle()``: remember every unit's hp and whether its current order is a wait (NONE)."""
    units, glob = s.units, s.glob
    for u in range(glob[G_N]):
        hp[u] = units[u, U_HP] if units[u, U_ALIVE] == 1 else 0
        waiting[u] = 1 if units[u, U_ALIVE] == 1 and units[u, U_A_TYPE] == A_NONE else 0


@leaf_kernel
def _damage_dealt(s: State, p: int, out: np.ndarray) -> int:
    """:func:`tick_rewards`'s first pass: the rows of ``p``'s units zeroed, then each one's local damage (the hp
    its attacks of the tick actually removed from enemies) added up; returns the team's damage."""
    units, glob, events = s.units, s.glob, s.events
    for u in range(glob[G_N]):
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
    return team


@leaf_kernel
def _kills_near(s: State, hp: np.ndarray, p: int, u: int) -> int:
    """The enemies of ``p`` destroyed by the tick (alive when it started) within ``KILL_RADIUS`` of unit ``u``."""
    units = s.units
    kills = 0
    for v in range(s.glob[G_N]):
        if (
            hp[v] > 0
            and units[v, U_ALIVE] == 0
            and units[v, U_PLAYER] >= 0
            and units[v, U_PLAYER] != p
            and manhattan(units, u, v) <= KILL_RADIUS
        ):
            kills += 1
    return kills


@leaf_kernel
def _spaced(s: State, p: int, u: int) -> bool:
    """Whether another living unit of ``p`` stands at Manhattan distance 1 or 2 of unit ``u``."""
    units = s.units
    for v in range(s.glob[G_N]):
        if v != u and units[v, U_ALIVE] == 1 and units[v, U_PLAYER] == p:
            d = manhattan(units, u, v)
            if d >= 1 and d <= 2:
                return True
    return False


@kernel
def formation_share(s: State, p: int) -> float:
    """Table 2's formation condition read for teams: the share of ``p``'s living Rangeds that stand farther than
    their closest living Heavy from the enemy closest to the Ranged (``closest_enemy``, any enemy unit, buildings
    included; Manhattan distances, first in unit-list order on ties), or 0 when ``p`` has no living Heavy or
    Ranged. With one Heavy and one Ranged it is the paper's term: 1 when the Ranged is behind the Heavy, else 0."""
    units = s.units
    rangeds = 0
    covered = 0
    for r in range(s.glob[G_N]):
        if units[r, U_ALIVE] == 0 or units[r, U_PLAYER] != p or units[r, U_TYPE] != RANGED:
            continue
        h = closest_ally_of_type(s, r, HEAVY)
        if h < 0:
            return 0.0
        rangeds += 1
        e = closest_enemy(s, r, 0, False)
        if e >= 0 and manhattan(units, r, e) > manhattan(units, h, e):
            covered += 1
    return covered / rangeds if rangeds > 0 else 0.0


@leaf_kernel
def tick_rewards(s: State, hp: np.ndarray, waiting: np.ndarray, p: int, weights: np.ndarray, out: np.ndarray) -> None:
    """Weighted Table 2 components of the tick that just ran, for every unit of player ``p`` that was alive when
    it started (``hp[u] > 0`` in the :func:`snapshot_tick` taken before ``cycle()``), into ``out[u, RC_*]`` (the
    rows of ``p``'s units are rewritten, zeros for those not alive at the start; other rows are never written).

    Damage terms count hp actually removed (capped at the victim's remaining hp) by this tick's attacks; the kill
    bonus counts enemies destroyed this tick within Manhattan distance 3; spacing, formation and idle are scored
    only for units still alive; the idle penalty applies when the unit's order during the tick was a wait while
    enemy units (buildings included) existed; time pressure counts the enemies alive after the tick; formation:
    the share of ``p``'s living Rangeds in formation (:func:`formation_share`), the same for every living unit of
    ``p``: with one Heavy and one Ranged, 1 when the Ranged is farther than the Heavy from the enemy closest to the
    Ranged, else 0.
    """
    units = s.units
    n = s.glob[G_N]
    team = _damage_dealt(s, p, out)
    # one pass: enemies alive before / after the tick, whether one died
    enemies_before = 0
    enemies_now = 0
    died = False
    for v in range(n):
        pv = units[v, U_PLAYER]
        if pv >= 0 and pv != p:
            if hp[v] > 0:
                enemies_before += 1
                died = died or units[v, U_ALIVE] == 0
            if units[v, U_ALIVE] == 1:
                enemies_now += 1
    formation = formation_share(s, p)
    for u in range(n):
        if units[u, U_PLAYER] != p or hp[u] <= 0:
            continue
        out[u, RC_TEAM_DAMAGE] = team - out[u, RC_LOCAL_DAMAGE]
        out[u, RC_SELF_DAMAGE] = hp[u] - max(units[u, U_HP], 0)  # a dead unit's hp is <= 0
        out[u, RC_KILL] = _kills_near(s, hp, p, u) if died else 0
        out[u, RC_TIME_PRESSURE] = enemies_now
        if units[u, U_ALIVE] == 1:
            if _spaced(s, p, u):
                out[u, RC_SPACING] = 1.0
            out[u, RC_FORMATION] = formation
            out[u, RC_IDLE] = 1.0 if waiting[u] == 1 and enemies_before > 0 else 0.0
        for c in range(N_COMPONENTS):
            out[u, c] *= weights[c]


@leaf_kernel
def still_tick_rewards(
    s: State, hp: np.ndarray, waiting: np.ndarray, p: int, weights: np.ndarray, out: np.ndarray
) -> None:
    """:func:`tick_rewards` of a tick that changed no unit (its cycle executed no move and no attack, or it was
    a skipped quiet tick), given ``out`` as the previous :func:`tick_rewards` or :func:`still_tick_rewards`
    left it on these same positions, hit points and living units. Spacing and formation depend on those alone
    and are kept; damage, kills and self-damage are zero; time pressure and idle are recomputed. The result is
    :func:`tick_rewards`'s, bit for bit (the tests check it); the fused path calls it for most ticks."""
    units, glob = s.units, s.glob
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


@leaf_kernel
def unit_potential(components: np.ndarray, u: int) -> float:
    """Unit ``u``'s share of the tick's potential: its weighted state terms (:data:`POTENTIAL_TERMS`) summed in
    that order."""
    phi = 0.0
    for c in POTENTIAL_TERMS:
        phi += components[u, c]
    return phi


def potential(components: Mapping[str, float]) -> float:
    """:func:`unit_potential` of one unit's components given by name (``infos.reward_terms(info)``)."""
    phi = 0.0
    for name in _POTENTIAL_NAMES:
        phi += components[name]
    return phi


def potential_shaped(total: float, sums: Sequence[float], change: float) -> float:
    """An episode's return ``total`` with the per-tick sums of the state terms (``sums``: the episode's component
    sums in ``COMPONENT_NAMES`` order) replaced by the ``change`` of the potential from its first tick to its last
    (Ng, Harada and Russell 1999)."""
    for c in POTENTIAL_TERMS:
        total -= sums[c]
    return total + change


@leaf_kernel
def f_base(hp_blue: int, hp_red: int, damage_blue: int, damage_red: int) -> int:
    """The paper's Eq. 8, ``F_base = (hp_Blue - hp_Red) + (damage_Blue - damage_Red)``: the teams' hit points on
    the board and the hit points each has actually removed (``info["game"]``'s ``hp`` and ``damage_dealt``)."""
    return (hp_blue - hp_red) + (damage_blue - damage_red)


@leaf_kernel
def state_f_base(s: State) -> int:
    """:func:`f_base` of the game now."""
    hp0, hp1 = team_totals(s, U_HP)
    return f_base(hp0, hp1, s.glob[G_DAMAGE], s.glob[G_DAMAGE + 1])


def game_f_base(game: Mapping) -> float:
    """:func:`f_base` of a game's tallies as the envs report them (the Gymnasium env's ``info["game"]``, a
    PettingZoo agent's ``infos.game_of(info)``)."""
    hp, damage = game["hp"], game["damage_dealt"]
    return float(f_base(hp[0], hp[1], damage[0], damage[1]))
