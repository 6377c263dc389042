"""BT ticking with the paper's Q-learning gate (Algorithm 1) and the TD(0) update, as engine kernels.

A unit's situation at a tick is a small context vector computed from its env observation (the feature vector of
``microrts_env.tactical``), so the env-API shim and the fused fast path tick trees through exactly this code.

Gate state (DESIGN.md): ``b_hp`` (hp ratio < 0.33 -> 0, < 0.66 -> 1, else 2), ``b_enemy`` (an enemy unit within sight
radius), ``b_inRange`` (the closest enemy unit within attack range), ``b_allyDist`` (nearest ally at Manhattan
distance <= 2 -> 0, <= 5 -> 1, farther or none -> 2), ``b_base`` (an enemy building exists): 3*2*2*3*2 = 72 states;
the 7 keys are the terminals in Table 1 order (``nodes.KEYS``).
"""

from __future__ import annotations

import numpy as np

from microrts_env._jit import kernel, leaf_kernel
from microrts_env.prng import uniform

from .nodes import ACB, ACE, ARITY, CFA, CFE, IDLE, KEY_OF_CODE, LEFT, MTCA, NEXT, NODE, SEL2, SEL3

N_STATES = 72
N_KEYS = 7
SUCCESS, FAILURE, RUNNING = 0, 1, 2
THRESHOLD_PAPER, THRESHOLD_RELATIVE = 0, 1
THRESHOLDS = ("paper", "relative")

# context vector fields
CX_STATE, CX_ENEMY, CX_ALLY2, CX_BUILDING, CX_MTCA, CX_DETECTED, CX_IN_RANGE, CX_IDLE = range(8)
N_CONTEXT = 8
MTCA_NO_ALLY, MTCA_ADJACENT, MTCA_GO = 0, 1, 2

# feature indices (microrts_env.tactical.FEATURE_NAMES)
_F_HP, _F_BUSY, _F_ENEMY, _F_IN_RANGE, _F_ALLY, _F_ALLY_DX, _F_ALLY_DY, _F_BUILDING, _F_SIGHT = (
    4, 7, 8, 12, 18, 19, 20, 22, 29)


@kernel
def context_from_features(f: np.ndarray, w: int, h: int, out: np.ndarray) -> None:
    """Fill the context vector ``out`` from a unit's feature vector ``f`` on a ``w`` x ``h`` board."""
    enemy = 1 if f[_F_ENEMY] > 0.5 else 0
    building = 1 if f[_F_BUILDING] > 0.5 else 0
    detected = 1 if f[_F_SIGHT] > 0.5 else 0
    in_range = 1 if f[_F_IN_RANGE] > 0.5 else 0
    ally = f[_F_ALLY] > 0.5
    d = 1 << 20
    if ally:
        d = int(round(abs(f[_F_ALLY_DX] * w))) + int(round(abs(f[_F_ALLY_DY] * h)))
    hp = f[_F_HP]
    b_hp = 0 if hp < 0.33 else (1 if hp < 0.66 else 2)
    b_ally = 0 if d <= 2 else (1 if d <= 5 else 2)
    out[CX_STATE] = (((b_hp * 2 + detected) * 2 + in_range) * 3 + b_ally) * 2 + building
    out[CX_ENEMY] = enemy
    out[CX_ALLY2] = 1 if d <= 2 else 0
    out[CX_BUILDING] = building
    out[CX_MTCA] = MTCA_NO_ALLY if not ally else (MTCA_ADJACENT if d <= 1 else MTCA_GO)
    out[CX_DETECTED] = detected
    out[CX_IN_RANGE] = in_range
    out[CX_IDLE] = 1 if f[_F_BUSY] < 0.5 else 0


@leaf_kernel
def execute_terminal(code: int, ctx: np.ndarray) -> tuple:
    """(status, tactical action or -1) of a terminal: actuators that issue an order return RUNNING, ones that
    cannot apply FAILURE, MTCA next to the ally SUCCESS; conditions SUCCESS or FAILURE."""
    if code == ACE:
        return (RUNNING, ACE) if ctx[CX_ENEMY] == 1 else (FAILURE, -1)
    if code == ACB:
        return (RUNNING, ACB) if ctx[CX_BUILDING] == 1 else (FAILURE, -1)
    if code == MTCA:
        m = ctx[CX_MTCA]
        if m == MTCA_GO:
            return RUNNING, MTCA
        return (SUCCESS, -1) if m == MTCA_ADJACENT else (FAILURE, -1)
    if code == IDLE:
        return RUNNING, IDLE
    if code == CFE:
        flag = ctx[CX_ENEMY]
    elif code == CFA:
        flag = ctx[CX_ALLY2]
    else:
        flag = ctx[CX_BUILDING]
    return (SUCCESS, -1) if flag == 1 else (FAILURE, -1)


@leaf_kernel
def threshold(q_max: float, factor: float, mode: int) -> float:
    """Algorithm 1's theta: ``factor * q_max`` (paper; above q_max when every Q is negative), or with
    ``relative`` mode ``q_max - (1 - factor) * |q_max|`` (equal for q_max >= 0, and below q_max otherwise)."""
    if mode == THRESHOLD_RELATIVE:
        return q_max - (1.0 - factor) * abs(q_max)
    return factor * q_max


@kernel
def gated_terminal(code: int, ctx: np.ndarray, q: np.ndarray, gate: bool, epsilon: float, factor: float,
                   mode: int, rng: np.ndarray) -> tuple:
    """Algorithm 1 for a BT-nominated terminal: (status, action, deciding key). Without the gate the terminal
    simply executes. With it, the terminal runs if ``rand() < epsilon`` or ``Q(s, a*) >= theta``; on FAILURE with an
    enemy detected the fallback ACE (enemy in range) or MTCA runs instead."""
    key = KEY_OF_CODE[code]
    if not gate:
        status, action = execute_terminal(code, ctx)
        return status, action, key
    s = ctx[CX_STATE]
    q_max = q[s, 0]
    for k in range(1, N_KEYS):
        if q[s, k] > q_max:
            q_max = q[s, k]
    explore = uniform(rng, 0) < epsilon
    status = FAILURE
    action = -1
    if explore or q[s, key] >= threshold(q_max, factor, mode):
        status, action = execute_terminal(code, ctx)
    if status == FAILURE and ctx[CX_DETECTED] == 1:
        fb = ACE if ctx[CX_IN_RANGE] == 1 else MTCA
        status, action = execute_terminal(fb, ctx)
        key = KEY_OF_CODE[fb]
    return status, action, key


@kernel
def tick(tree: np.ndarray, ctx: np.ndarray, q: np.ndarray, gate: bool, epsilon: float, factor: float, mode: int,
         rng: np.ndarray) -> tuple:
    """Tick a compiled tree (``nodes.compile_tree``) once for an idle unit: (tactical action or -1, deciding key or
    -1). Selector returns its first child that does not fail, Sequence its first child that does not succeed;
    RUNNING (an issued order) ends the tick. ``rng`` holds the gate's PRNG words (``microrts_env.prng``)."""
    # explicit stack in the tree's scratch rows: NODE node index, NEXT next child index, LEFT children left
    sp = 0
    ret = -1
    action = -1
    key = -1
    code = tree[0, 0]
    if ARITY[code] == 0:
        status, action, key = gated_terminal(code, ctx, q, gate, epsilon, factor, mode, rng)
        return (action, key) if status == RUNNING else (-1, -1)
    tree[NODE, 0] = 0
    tree[NEXT, 0] = 1
    tree[LEFT, 0] = ARITY[code]
    sp = 1
    while sp > 0:
        top = sp - 1
        code = tree[0, tree[NODE, top]]
        if ret >= 0:
            selector = code == SEL2 or code == SEL3
            tree[LEFT, top] -= 1
            if (selector and ret != FAILURE) or (not selector and ret != SUCCESS) or tree[LEFT, top] == 0:
                sp -= 1  # this node returns ret (its last child's status when all were tried)
                continue
        c = tree[NEXT, top]
        tree[NEXT, top] = tree[1, c]
        child = tree[0, c]
        if ARITY[child] == 0:
            ret, action, key = gated_terminal(child, ctx, q, gate, epsilon, factor, mode, rng)
            if ret == RUNNING:
                return action, key
        else:
            tree[NODE, sp] = c
            tree[NEXT, sp] = c + 1
            tree[LEFT, sp] = ARITY[child]
            sp += 1
            ret = -1
    return -1, -1


@leaf_kernel
def td_update(q: np.ndarray, s_prev: int, k_prev: int, reward: float, s_now: int, alpha: float,
              gamma: float) -> None:
    """``Q(s,a) += alpha * (r + gamma * max_a' Q(s',a') - Q(s,a))`` (the paper's Eq. 7)."""
    best = q[s_now, 0]
    for k in range(1, N_KEYS):
        if q[s_now, k] > best:
            best = q[s_now, k]
    q[s_prev, k_prev] += alpha * (reward + gamma * best - q[s_prev, k_prev])
