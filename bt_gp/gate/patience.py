"""The patience gate (``rl.kind = "patience"``): a hand-written learning gate for the positive control of
``docs/results/positive_control``. It acts through exactly the gate's interface (Algorithm 1 reads a row of key
values; a vetoed terminal fails, or the gate's fallback runs) and is not told what an episode drew: it learns, within
the episode and from the Table 2 reward alone, which of the tree's actuators gets nowhere.

Its table is two rows of ``N_KEYS``: row 0 the values Algorithm 1 reads in every state (0 passes; -1 vetoes), row 1
the unit-ticks each key's orders have spent since they last made *progress*, a tick reward above ``rl.progress``
(0.2 by default: more than the state terms, spacing and formation, can pay together, so damage dealt or a kill).
Every tick each unit's reward is charged to the key that issued its order (``credit = "decider"``); an actuator key
that reaches ``rl.patience`` unit-ticks without progress is set to -1 for the rest of the episode. Row 0 is shared
by the team and by every state: what it learns is a property of the episode, not of a unit's situation. Every
episode starts from zeros (Baldwinian, as the Q-table).
"""

from __future__ import annotations

import numpy as np

from microrts_env._jit import leaf_kernel

from ..trees.nodes import ACTUATORS, KEYS
from .algorithm import N_KEYS

PATIENCE_ROWS = 2
"""The rows of the patience gate's table: the values, then the unit-ticks spent."""
ACTUATOR_MASK = sum(1 << KEYS.index(name) for name in ACTUATORS)
"""The gate keys of the actuators (``nodes.ACTUATORS``) as a bit mask: the keys the patience gate may veto."""


@leaf_kernel
def patience_update(table: np.ndarray, mask: int, reward: float, patience: float, progress: float) -> None:
    """One unit's tick: for every key of ``mask`` (the key that issued its order), a ``reward`` above ``progress``
    resets its count (``table[1]``), any other adds one unit-tick; an actuator key whose count reaches ``patience``
    is vetoed (``table[0, key] = -1``)."""
    for k in range(N_KEYS):
        if not (mask >> k) & 1:
            continue
        if reward > progress:
            table[1, k] = 0.0
            continue
        table[1, k] += 1.0
        if table[1, k] >= patience and (ACTUATOR_MASK >> k) & 1:
            table[0, k] = -1.0
