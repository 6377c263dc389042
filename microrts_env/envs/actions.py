"""The paper's actuators (ACE, ACB, MTCA, IDLE) as MicroRTS abstract actions, and their masks.

Engine kernels over the packed state (:mod:`microrts_env.engine.layout`), shared by the envs and bt_gp's fused path.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel, leaf_kernel
from ..engine.abstraction import closest_enemy, set_abstract_action
from ..engine.layout import (
    A_IDLE,
    AA_ATTACK,
    AA_IDLE,
    AA_MOVE_NEAR,
    AA_NONE,
    G_N,
    T_CAN_MOVE,
    U_A_TYPE,
    U_AA_TYPE,
    U_ALIVE,
    U_PLAYER,
    U_TYPE,
    U_X,
    U_Y,
)
from ..engine.state import State

# ---- tactical actions (ids fixed by docs/envs.md, "PettingZoo": Actions) ---------------------------------------
ACE, ACB, MTCA, IDLE = 0, 1, 2, 3
TACTICAL_NAMES = ("ACE", "ACB", "MTCA", "IDLE")
N_TACTICAL = 4

# ---- primitive actions (action_mode="primitive"): 0 NONE(1), 1-4 move up/right/down/left, 5 + (dy+3)*7 + (dx+3)
# attack the cell at offset (dx, dy) of the 7x7 window (2 * the largest attack range + 1)
PRIMITIVE_WINDOW = 3
N_PRIMITIVE = 1 + 4 + (2 * PRIMITIVE_WINDOW + 1) ** 2


@leaf_kernel
def board_action(a: int, player: int) -> int:
    """Primitive action ``a`` of ``player``'s view in the board's frame: Blue's (0) as it is; Red's (1), who sees
    the board turned by 180 degrees in the two-team env, turned back: move up / right / down / left become down /
    left / up / right, attacking offset (dx, dy) becomes (-dx, -dy), NONE stays. The map is its own inverse."""
    if player == 0 or a == 0:
        return a
    if a <= 4:
        return 1 + (a + 1) % 4
    return N_PRIMITIVE + 4 - a


# results of applying an action to a unit (the envs' ``action_result``): apply_tactical returns the first four; the
# env step adds NO_ACTION (the agent was given none) and DEAD (its unit is dead)
ISSUED, IGNORED_BUSY, NOT_APPLICABLE, ALREADY_THERE, NO_ACTION, DEAD = 0, 1, 2, 3, 4, 5
RESULT_NAMES = ("issued", "ignored_busy", "not_applicable", "already_there", "no_action", "dead")
"""The names of the ``action_result`` codes (``microrts_env.ACTION_RESULTS``): code i is ``RESULT_NAMES[i]``."""


@leaf_kernel
def manhattan(units: np.ndarray, a: int, b: int) -> int:
    """Manhattan distance between units ``a`` and ``b`` in cells."""
    return abs(units[a, U_X] - units[b, U_X]) + abs(units[a, U_Y] - units[b, U_Y])


@kernel
def closest_ally(s: State, u: int) -> int:
    """The closest other mobile unit of ``u``'s player (Manhattan, first in unit-list order on ties), or -1."""
    return closest_ally_of_type(s, u, -1)


@kernel
def closest_ally_of_type(s: State, u: int, t: int) -> int:
    """The closest other living mobile unit of ``u``'s player of unit type ``t`` (any type for ``t = -1``;
    Manhattan, first in unit-list order on ties), or -1."""
    units, glob, utt = s.units, s.glob, s.utt
    best = -1
    best_d = 1 << 30
    for v in range(glob[G_N]):
        if v == u or units[v, U_ALIVE] == 0 or units[v, U_PLAYER] != units[u, U_PLAYER]:
            continue
        if utt[units[v, U_TYPE], T_CAN_MOVE] == 0 or (t >= 0 and units[v, U_TYPE] != t):
            continue
        d = manhattan(units, u, v)
        if d < best_d:
            best_d = d
            best = v
    return best


@kernel
def apply_tactical(s: State, u: int, action: int) -> int:
    """Give unit ``u`` the abstract action of tactical ``action``; returns a ``RESULT`` code.

    ACE = Attack the closest enemy non-building unit; ACB = Attack the closest enemy building; MTCA = MoveNear the
    closest ally (to a cell within range 1); IDLE = MicroRTS ``Idle``. Busy units ignore orders. An action that
    cannot apply (no target) or MTCA next to the ally removes the unit's abstract action, so it waits NONE(10).
    """
    units = s.units
    if units[u, U_ALIVE] == 0 or units[u, U_A_TYPE] != A_IDLE:
        return IGNORED_BUSY
    target = -1
    if action == ACE:
        target = closest_enemy(s, u, 1, True)
    elif action == ACB:
        target = closest_enemy(s, u, 2, True)
    elif action == MTCA:
        target = closest_ally(s, u)
        if target >= 0 and manhattan(units, u, target) <= 1:
            units[u, U_AA_TYPE] = AA_NONE
            return ALREADY_THERE
    else:
        set_abstract_action(s, u, AA_IDLE, -1, 0)
        return ISSUED
    if target < 0:
        units[u, U_AA_TYPE] = AA_NONE
        return NOT_APPLICABLE
    if action == MTCA:
        set_abstract_action(s, u, AA_MOVE_NEAR, target, 1)
    else:
        set_abstract_action(s, u, AA_ATTACK, target, 0)
    return ISSUED


@kernel
def tactical_mask(s: State, u: int, out: np.ndarray) -> None:
    """``out[a] = 1`` where tactical action ``a`` applies to unit ``u`` now (all zero for a busy or dead unit)."""
    units = s.units
    for a in range(N_TACTICAL):
        out[a] = 0
    if units[u, U_ALIVE] == 0 or units[u, U_A_TYPE] != A_IDLE:
        return
    out[ACE] = 1 if closest_enemy(s, u, 1, True) >= 0 else 0
    out[ACB] = 1 if closest_enemy(s, u, 2, True) >= 0 else 0
    out[MTCA] = 1 if closest_ally(s, u) >= 0 else 0
    out[IDLE] = 1
