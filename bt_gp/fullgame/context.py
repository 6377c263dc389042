"""A unit's situation in the full game, as the gate and the full-game terminals read it: the paper's context vector
(``bt_gp.gate.context.unit_context``: its 72-state index, the flags of the paper's terminals) with one more field,
``CX_FG_BITS``, bit ``c`` set where terminal code ``c`` (``bt_gp.trees.nodes``) applies to the unit or holds.

What each bit says (docs/evolution.md, "The full game"), for unit ``u`` of player ``p`` with ``R`` resources:

- ``ACE``, ``ACB``: the unit's type can attack (a Base or Barracks cannot; the paper's enemy flags still decide);
- ``MTCA``: the unit's type can move;
- ``IDLE``: always (a building can wait);
- ``HARVEST``: the type can harvest, and a Resource and an own stockpile exist (the AIs' ``Harvest`` needs both);
- ``TRAIN_<T>``: the type produces ``T`` (a Base Workers; a Barracks Light, Heavy, Ranged) and ``R >= cost(T)``;
- ``BUILD_<T>``: the type produces ``T`` (a Worker: Base, Barracks) and ``R >= cost(T)``;
- ``HAS_RES``: ``R`` reaches the cost of the cheapest mobile unit type;
- ``HAS_BARRACKS``: player ``p`` owns a Barracks;
- ``ENEMY_STRONGER``: the hit points of the other player's mobile units (its army, Workers included) exceed
  player ``p``'s.

Resources are the player's (``Player.resources``), as MicroRTS's AIs compare them; what a PRODUCE may spend is then
the engine's ``isUnitActionAllowed``. The conditions read the whole board (the full game is played without fog).
"""

from __future__ import annotations

import numpy as np

from microrts_env._jit import kernel
from microrts_env.engine import layout as L
from microrts_env.engine.state import State
from microrts_env.engine.strategies import closest_of, count_units
from microrts_env.envs.actions import ACB, ACE, IDLE, MTCA

from ..gate.context import CX_FG_BITS, N_CONTEXT_FULLGAME, unit_context
from ..trees.nodes import CODE_OF

TRAINS = (
    (CODE_OF["TRAIN_WORKER"], L.WORKER),
    (CODE_OF["TRAIN_LIGHT"], L.LIGHT),
    (CODE_OF["TRAIN_HEAVY"], L.HEAVY),
    (CODE_OF["TRAIN_RANGED"], L.RANGED),
    (CODE_OF["BUILD_BARRACKS"], L.BARRACKS),
    (CODE_OF["BUILD_BASE"], L.BASE),
)
"""(node code, produced unit type) of the TRAIN and BUILD actuators."""
HARVEST_CODE = CODE_OF["HARVEST"]
HAS_RES_CODE = CODE_OF["HAS_RES"]
HAS_BARRACKS_CODE = CODE_OF["HAS_BARRACKS"]
ENEMY_STRONGER_CODE = CODE_OF["ENEMY_STRONGER"]


def new_context() -> np.ndarray:
    """A zeroed full-game context vector (``N_CONTEXT_FULLGAME`` int64)."""
    return np.zeros(N_CONTEXT_FULLGAME, dtype=np.int64)


@kernel
def army_hp(s: State, p: int) -> int:
    """The hit points of player ``p``'s mobile units on the board (Workers, Light, Heavy, Ranged)."""
    units, glob, utt = s.units, s.glob, s.utt
    hp = 0
    for v in range(glob[L.G_N]):
        if units[v, L.U_ALIVE] == 1 and units[v, L.U_PLAYER] == p and utt[units[v, L.U_TYPE], L.T_CAN_MOVE] == 1:
            hp += units[v, L.U_HP]
    return hp


@kernel
def cheapest_unit(s: State) -> int:
    """The cost of the cheapest mobile unit type of the unit-type table."""
    utt = s.utt
    best = -1
    for t in range(L.N_TYPES):
        if utt[t, L.T_CAN_MOVE] == 1 and (best < 0 or utt[t, L.T_COST] < best):
            best = utt[t, L.T_COST]
    return best


@kernel
def fullgame_context(s: State, u: int, out: np.ndarray) -> None:
    """Fill ``out`` (``N_CONTEXT_FULLGAME`` int64) for unit ``u``: ``unit_context`` and the ``CX_FG_BITS`` field
    (this module's docstring)."""
    unit_context(s, u, out)
    units, utt, glob = s.units, s.utt, s.glob
    p = units[u, L.U_PLAYER]
    t = units[u, L.U_TYPE]
    res = glob[L.G_RES + p]
    bits = 1 << IDLE
    if utt[t, L.T_CAN_ATTACK] == 1:
        bits |= (1 << ACE) | (1 << ACB)
    if utt[t, L.T_CAN_MOVE] == 1:
        bits |= 1 << MTCA
    if utt[t, L.T_CAN_HARVEST] == 1 and closest_of(s, u, p, False) >= 0 and closest_of(s, u, p, True) >= 0:
        bits |= 1 << HARVEST_CODE
    for code, made in TRAINS:
        if (utt[t, L.T_PRODUCES] >> made) & 1 == 1 and res >= utt[made, L.T_COST]:
            bits |= 1 << code
    if res >= cheapest_unit(s):
        bits |= 1 << HAS_RES_CODE
    if count_units(s, p, L.BARRACKS) > 0:
        bits |= 1 << HAS_BARRACKS_CODE
    if army_hp(s, 1 - p) > army_hp(s, p):
        bits |= 1 << ENEMY_STRONGER_CODE
    out[CX_FG_BITS] = bits
