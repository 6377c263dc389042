"""The paper's tabular learner: a Q-table over the 72 gate states x 7 keys (17 in the full game), updated by TD(0)
(Eq. 7)."""

from __future__ import annotations

import numpy as np

from microrts_env._jit import leaf_kernel


@leaf_kernel
def td_update_keys(
    q: np.ndarray, s_prev: int, mask: int, reward: float, s_now: int, alpha: float, gamma: float, terminal: bool
) -> None:
    """Eq. 7 for every key (a column of ``q``: the paper's 7, or the full-game gate's) whose bit is set in
    ``mask``, all against the same target ``r + gamma * max_a' Q(s', a')`` (taken before any of them changes);
    ``terminal`` (the unit died, or the game is over): target ``r``, no bootstrap."""
    target = reward
    if not terminal:
        best = q[s_now, 0]
        for k in range(1, q.shape[1]):
            if q[s_now, k] > best:
                best = q[s_now, k]
        target += gamma * best
    for k in range(q.shape[1]):
        if (mask >> k) & 1:
            q[s_prev, k] += alpha * (target - q[s_prev, k])
