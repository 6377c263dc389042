"""BT ticking with the paper's Q-learning gate (Algorithm 1) and the TD(0) update, as engine kernels.

A unit's situation at a tick is a small context vector computed from its env observation (the feature vector of
``microrts_env.envs.observations``), so the env-API shim and the fused fast path tick trees through exactly this code.

Gate state (DESIGN.md): ``b_hp`` (hp ratio < 0.33 -> 0, < 0.66 -> 1, else 2), ``b_enemy`` (an enemy unit within sight
radius), ``b_inRange`` (the closest enemy unit within attack range), ``b_allyDist`` (nearest ally at Manhattan
distance <= 2 -> 0, <= 5 -> 1, farther or none -> 2), ``b_base`` (an enemy building exists): 3*2*2*3*2 = 72 states;
the 7 keys are the terminals in Table 1 order (``nodes.KEYS``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from microrts_env._jit import kernel, leaf_kernel
from microrts_env.engine.abstraction import in_sight, is_building, visible_to
from microrts_env.engine.layout import (A_IDLE, G_FOG, G_N, T_CAN_MOVE, T_HP, U_A_TYPE, U_ALIVE, U_HP, U_PLAYER, U_TYPE,
                                        U_X, U_Y)
from microrts_env.engine.prng import uniform
from microrts_env.engine.state import State
from microrts_env.envs.observations import in_range_of

from .nodes import ACB, ACE, ARITY, CFA, CFE, IDLE, KEY_OF_CODE, LEFT, LOGROW, MTCA, NEXT, NODE, SEL2, SEL3

N_STATES = 72
N_KEYS = 7
SUCCESS, FAILURE, RUNNING = 0, 1, 2
STATUS_NAMES = ("success", "failure", "running")
THRESHOLD_PAPER, THRESHOLD_RELATIVE = 0, 1
THRESHOLDS = ("paper", "relative")
CREDIT_DECIDER, CREDIT_NOMINATED, CREDIT_LAST = 0, 1, 2
CREDITS = ("decider", "nominated", "last")
FALLBACK_FAILURE, FALLBACK_CANCEL = 0, 1
FALLBACKS = ("failure", "cancel")

# gate parameter vector (``GateConfig.params()``)
P_ENABLED, P_EPSILON, P_FACTOR, P_THRESHOLD, P_CREDIT, P_GATE_CONDITIONS, P_FALLBACK, P_ALPHA, P_GAMMA = range(9)
N_PARAMS = 9

# decision log rows (``tick``'s ``log``): node index, status (-1 while a control node runs), gate key (-1 for
# control nodes), outcome, q_sel and theta (0 unless judged)
LG_NODE, LG_STATUS, LG_KEY, LG_OUTCOME, LG_Q_SEL, LG_THETA = range(6)
LOG_FIELDS = 6
OUT_UNGATED, OUT_EXPLORE, OUT_PASS, OUT_BLOCK, OUT_FALLBACK = -1, 0, 1, 2, 3
OUTCOME_NAMES = {OUT_UNGATED: "ungated", OUT_EXPLORE: "explore", OUT_PASS: "pass", OUT_BLOCK: "block",
                 OUT_FALLBACK: "fallback"}

# context vector fields
CX_STATE, CX_ENEMY, CX_ALLY2, CX_BUILDING, CX_MTCA, CX_DETECTED, CX_IN_RANGE, CX_IDLE = range(8)
N_CONTEXT = 8
MTCA_NO_ALLY, MTCA_ADJACENT, MTCA_GO = 0, 1, 2

# feature indices (microrts_env.envs.observations.FEATURE_NAMES)
_F_HP, _F_BUSY, _F_ENEMY, _F_IN_RANGE, _F_ALLY, _F_ALLY_DX, _F_ALLY_DY, _F_BUILDING, _F_SIGHT = (
    4, 7, 8, 12, 18, 19, 20, 22, 29)


@leaf_kernel
def _context(b_hp: int, detected: int, in_range: int, ally_d: int, building: int, enemy: int, idle: int,
             out: np.ndarray) -> None:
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
        d = int(round(abs(f[_F_ALLY_DX] * w))) + int(round(abs(f[_F_ALLY_DY] * h)))
    hp = f[_F_HP]
    b_hp = 0 if hp < 0.33 else (1 if hp < 0.66 else 2)
    _context(b_hp, 1 if f[_F_SIGHT] > 0.5 else 0, 1 if f[_F_IN_RANGE] > 0.5 else 0, d,
             1 if f[_F_BUILDING] > 0.5 else 0, 1 if f[_F_ENEMY] > 0.5 else 0, 1 if f[_F_BUSY] < 0.5 else 0, out)


@kernel
def unit_context(s: State, u: int, out: np.ndarray) -> None:
    """The context of unit ``u`` straight from the packed state, in one pass over the units: the same vector as
    ``context_from_features(observations.unit_features(...))`` (the env observation's route; the tests check they
    agree), without building the float feature vector. The fused path uses it for every decision and TD update.

    hp buckets compare integers (``100 * hp < 33 * full hp``), which is the float comparison of the feature's
    ratio for any full hp below 10**6; a dead unit gets the context of the all-zero feature vector."""
    units, glob, utt = s.units, s.glob, s.utt
    if units[u, U_ALIVE] == 0:
        _context(0, 0, 0, 1 << 20, 0, 0, 1, out)
        return
    p = units[u, U_PLAYER]
    fog = glob[G_FOG] == 1 and p == 0
    detected = 0
    building = 0
    e0 = -1
    d0 = 1 << 30
    ally_d = 1 << 20
    for v in range(glob[G_N]):
        if units[v, U_ALIVE] == 0 or units[v, U_PLAYER] < 0:
            continue
        d = abs(units[v, U_X] - units[u, U_X]) + abs(units[v, U_Y] - units[u, U_Y])
        if units[v, U_PLAYER] == p:
            if v != u and utt[units[v, U_TYPE], T_CAN_MOVE] == 1 and d < ally_d:
                ally_d = d
            continue
        if is_building(units[v, U_TYPE]):
            if building == 0 and not (fog and not visible_to(s, p, v)):
                building = 1
            continue
        if detected == 0 and in_sight(s, u, v):
            detected = 1
        if d < d0 and not (fog and not visible_to(s, p, v)):
            e0 = v
            d0 = d
    in_range = 1 if e0 >= 0 and in_range_of(s, u, e0) else 0
    hp100 = 100 * units[u, U_HP]
    full = utt[units[u, U_TYPE], T_HP]
    b_hp = 0 if hp100 < 33 * full else (1 if hp100 < 66 * full else 2)
    _context(b_hp, detected, in_range, ally_d, building, 1 if e0 >= 0 else 0,
             1 if units[u, U_A_TYPE] == A_IDLE else 0, out)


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
    ``relative`` mode ``q_max - (1 - factor) * |q_max|`` (equal for q_max >= 0, and below q_max otherwise). All
    Q-values of a state can be negative only where every key of it is credited (``credit = "nominated"``)."""
    if mode == THRESHOLD_RELATIVE:
        return q_max - (1.0 - factor) * abs(q_max)
    return factor * q_max


@leaf_kernel
def _log(log: np.ndarray, n: int, node: int, status: int, key: int, outcome: int, q_sel: float, theta: float) -> int:
    """Append one decision row to ``log`` (if it has room; a zero-row log records nothing); the new count."""
    if n < log.shape[0]:
        log[n, LG_NODE] = node
        log[n, LG_STATUS] = status
        log[n, LG_KEY] = key
        log[n, LG_OUTCOME] = outcome
        log[n, LG_Q_SEL] = q_sel
        log[n, LG_THETA] = theta
        return n + 1
    return n


@kernel
def gated_terminal(code: int, node: int, ctx: np.ndarray, q: np.ndarray, p: np.ndarray, rng: np.ndarray,
                   log: np.ndarray, n_log: int) -> tuple:
    """Algorithm 1 for the BT-nominated terminal ``code`` (node ``node`` of the tree): (status, action, deciding
    key, whether the gate judged it, new log count). Without the gate (or for a condition when
    ``gate_conditions`` is off) the terminal simply executes. With it, the terminal runs if ``rand() < epsilon``
    or ``Q(s, a*) >= theta``; the fallback ACE (enemy in range) or MTCA runs instead when an enemy is detected and
    the terminal FAILED (``fallback = "failure"``, Algorithm 1 lines 11-14) or the gate cancelled it
    (``"cancel"``, the paper's prose). Each judgement and fallback is a row of ``log`` (``LOG_FIELDS``)."""
    key = KEY_OF_CODE[code]
    if p[P_ENABLED] == 0.0 or (code >= CFE and p[P_GATE_CONDITIONS] == 0.0):
        status, action = execute_terminal(code, ctx)
        n_log = _log(log, n_log, node, status, key, OUT_UNGATED, 0.0, 0.0)
        return status, action, key, False, n_log
    s = ctx[CX_STATE]
    q_max = q[s, 0]
    for k in range(1, N_KEYS):
        if q[s, k] > q_max:
            q_max = q[s, k]
    theta = threshold(q_max, p[P_FACTOR], int(p[P_THRESHOLD]))
    q_sel = q[s, key]
    explore = uniform(rng, 0) < p[P_EPSILON]
    status = FAILURE
    action = -1
    cancelled = not explore and q_sel < theta
    if cancelled:
        n_log = _log(log, n_log, node, status, key, OUT_BLOCK, q_sel, theta)
    else:
        status, action = execute_terminal(code, ctx)
        n_log = _log(log, n_log, node, status, key, OUT_EXPLORE if explore else OUT_PASS, q_sel, theta)
    fails = cancelled if p[P_FALLBACK] == FALLBACK_CANCEL else status == FAILURE
    if fails and ctx[CX_DETECTED] == 1:
        fb = ACE if ctx[CX_IN_RANGE] == 1 else MTCA
        status, action = execute_terminal(fb, ctx)
        key = KEY_OF_CODE[fb]
        n_log = _log(log, n_log, node, status, key, OUT_FALLBACK, q_sel, theta)
    return status, action, key, True, n_log


@kernel
def tick(tree: np.ndarray, ctx: np.ndarray, q: np.ndarray, p: np.ndarray, rng: np.ndarray, log: np.ndarray) -> tuple:
    """Tick a compiled tree (``nodes.compile_tree``) once for an idle unit with gate parameters ``p``
    (``GateConfig.params()``): (tactical action or -1, credit mask, rows written to ``log``). Selector returns its
    first child that does not fail, Sequence its first child that does not succeed; RUNNING (an issued order) ends
    the tick. The credit mask has bit k set for every gate key k that the next TD updates credit (``credit``:
    ``decider`` = the key that issued the order, none without one; ``nominated`` = every terminal the gate judged
    in this tick, and the decider; ``last`` = the last terminal the gate judged). ``rng`` holds the gate's PRNG
    words (``microrts_env.engine.prng``); ``log`` gets one row per node visited (control nodes on entry, their status
    filled in when they return) and per gate judgement (``LOG_FIELDS``), a zero-row array logs nothing."""
    # explicit stack in the tree's scratch rows: NODE node index, NEXT next child index, LEFT children left,
    # LOGROW the node's log row
    ret = -1
    action = -1
    key = -1
    nominated = 0
    last = -1
    n_log = 0
    code = tree[0, 0]
    if ARITY[code] == 0:
        ret, action, key, judged, n_log = gated_terminal(code, 0, ctx, q, p, rng, log, n_log)
        if judged:
            nominated = 1 << KEY_OF_CODE[code]
            last = KEY_OF_CODE[code]
    else:
        tree[NODE, 0] = 0
        tree[NEXT, 0] = 1
        tree[LEFT, 0] = ARITY[code]
        tree[LOGROW, 0] = n_log
        n_log = _log(log, n_log, 0, -1, -1, OUT_UNGATED, 0.0, 0.0)
        sp = 1
        while sp > 0:
            top = sp - 1
            code = tree[0, tree[NODE, top]]
            if ret >= 0:
                selector = code == SEL2 or code == SEL3
                tree[LEFT, top] -= 1
                if (selector and ret != FAILURE) or (not selector and ret != SUCCESS) or tree[LEFT, top] == 0:
                    if tree[LOGROW, top] < log.shape[0]:
                        log[tree[LOGROW, top], LG_STATUS] = ret
                    sp -= 1  # this node returns ret (its last child's status when all were tried)
                    continue
            c = tree[NEXT, top]
            tree[NEXT, top] = tree[1, c]
            child = tree[0, c]
            if ARITY[child] == 0:
                ret, action, key, judged, n_log = gated_terminal(child, c, ctx, q, p, rng, log, n_log)
                if judged:
                    nominated |= 1 << KEY_OF_CODE[child]
                    last = KEY_OF_CODE[child]
                if ret == RUNNING:
                    for j in range(sp):  # the order ends the tick: every open control node returns RUNNING
                        if tree[LOGROW, j] < log.shape[0]:
                            log[tree[LOGROW, j], LG_STATUS] = RUNNING
                    break
            else:
                tree[NODE, sp] = c
                tree[NEXT, sp] = c + 1
                tree[LEFT, sp] = ARITY[child]
                tree[LOGROW, sp] = n_log
                n_log = _log(log, n_log, c, -1, -1, OUT_UNGATED, 0.0, 0.0)
                sp += 1
                ret = -1
    if ret != RUNNING:
        action = -1
    credit = int(p[P_CREDIT])
    mask = 0
    if credit == CREDIT_LAST:
        if last >= 0:
            mask = 1 << last
    elif action >= 0:
        mask = 1 << key
        if credit == CREDIT_NOMINATED:
            mask |= nominated
    elif credit == CREDIT_NOMINATED:
        mask = nominated
    return action, mask, n_log


@leaf_kernel
def td_update_keys(q: np.ndarray, s_prev: int, mask: int, reward: float, s_now: int, alpha: float, gamma: float,
                   terminal: bool) -> None:
    """Eq. 7 for every key whose bit is set in ``mask``, all against the same target ``r + gamma * max_a'
    Q(s', a')`` (taken before any of them changes); ``terminal`` (the unit died, or the game is over): target
    ``r``, no bootstrap."""
    target = reward
    if not terminal:
        best = q[s_now, 0]
        for k in range(1, N_KEYS):
            if q[s_now, k] > best:
                best = q[s_now, k]
        target += gamma * best
    for k in range(N_KEYS):
        if (mask >> k) & 1:
            q[s_prev, k] += alpha * (target - q[s_prev, k])


@dataclass(frozen=True)
class GateConfig:
    """The Q-learning gate: ``enabled`` (GP+RL) or off (GP-only), TD(0) ``alpha``/``gamma``, exploration
    ``epsilon``, ``theta_factor`` (0.78), ``threshold`` (``"paper"`` = factor * q_max, ``"relative"`` =
    q_max - (1 - factor) |q_max|), ``carry_q`` (keep the table across an evaluation's episodes), ``inherit_q``
    (Lamarckian: an offspring's evaluation starts from the Q-table its first parent's evaluation ended with, an
    elite's from its own; the default, false, starts every evaluation from zeros, Baldwinian).

    The readings of what the paper leaves open (``gate.tick``): ``credit``, the keys a unit's TD updates credit
    after a tick (``"decider"``: the key whose terminal issued the order; ``"nominated"``: every terminal the gate
    judged in the tick; ``"last"``: the last one it judged); ``gate_conditions`` (condition terminals go through
    the gate, as the paper's 7-key table implies, or are plain predicates); ``fallback``, when lines 11-14 of
    Algorithm 1 fire with an enemy detected (``"failure"``: on any FAILURE, as the pseudo-code; ``"cancel"``: only
    when the gate cancelled the terminal, as the prose)."""

    enabled: bool = True
    alpha: float = 0.1
    gamma: float = 0.9
    epsilon: float = 0.1
    theta_factor: float = 0.78
    threshold: str = "paper"
    carry_q: bool = False
    inherit_q: bool = False
    credit: str = "nominated"
    gate_conditions: bool = True
    fallback: str = "failure"

    def params(self) -> np.ndarray:
        """The kernels' parameter vector (``gate.P_*`` indices), built once per config: callers must not modify it."""
        return self._params

    @functools.cached_property
    def _params(self) -> np.ndarray:
        p = np.zeros(N_PARAMS, dtype=np.float64)
        p[P_ENABLED] = self.enabled
        p[P_EPSILON] = self.epsilon
        p[P_FACTOR] = self.theta_factor
        p[P_THRESHOLD] = THRESHOLDS.index(self.threshold)
        p[P_CREDIT] = CREDITS.index(self.credit)
        p[P_GATE_CONDITIONS] = self.gate_conditions
        p[P_FALLBACK] = FALLBACKS.index(self.fallback)
        p[P_ALPHA] = self.alpha
        p[P_GAMMA] = self.gamma
        return p
