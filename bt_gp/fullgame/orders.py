"""The full-game actuators as the AbstractionLayerAI's orders, given as MicroRTS's own AIs give them.

The paper's four go through ``microrts_env.envs.actions.apply_tactical``; ``HARVEST`` is the AIs' Harvest of the
closest Resource, returning to the closest own stockpile (``engine.strategies.harvest_closest``; the abstraction
layer's Harvest walks to the resource, harvests, walks back and returns, one unit action per idle decision);
``TRAIN_*`` is ``AbstractionLayerAI.train`` (a Train abstract action: the engine's ``Train.execute`` picks the free
neighbour cell); ``BUILD_*`` is ``buildIfNotAlreadyBuilding`` at the site ``findBuildingPosition`` picks
(``engine.strategies.build_if_not_already``).
"""

from __future__ import annotations

from microrts_env._jit import kernel
from microrts_env.engine import layout as L
from microrts_env.engine.abstraction import put_abstract_action
from microrts_env.engine.state import State
from microrts_env.engine.strategies import build_if_not_already, harvest_closest
from microrts_env.envs.actions import ISSUED, N_TACTICAL, NOT_APPLICABLE, apply_tactical

from .context import HARVEST_CODE, TRAINS


@kernel
def apply_order(s: State, u: int, action: int, reserved: int) -> tuple:
    """Give unit ``u`` the order of ``action`` (a tactical action id, or a full-game actuator's node code, as
    ``gate.tick`` returns them): (result code of ``envs.actions``, the cell a Build reserved or ``reserved``).
    ``reserved`` is the cell an earlier Build of this cycle reserved (-1 for none), which a later one avoids, as
    the AIs' ``findBuildingPosition`` calls of one ``getAction`` do."""
    if action < N_TACTICAL:
        return apply_tactical(s, u, action), reserved
    p = s.units[u, L.U_PLAYER]
    if action == HARVEST_CODE:
        harvest_closest(s, u, p)
        return ISSUED, reserved
    for code, made in TRAINS:
        if code != action:
            continue
        if made == L.BASE or made == L.BARRACKS:
            pos = build_if_not_already(s, u, made, reserved)
            return ISSUED, pos if pos >= 0 else reserved
        put_abstract_action(s, u, L.AA_TRAIN, -1, -1, made, 0, 0)
        return ISSUED, reserved
    return NOT_APPLICABLE, reserved
