"""Algorithm 1 of the paper (RL-gated execution of a BT-nominated terminal) and BT ticking, as engine kernels.

The gate reads one value per terminal key (the 7 keys in Table 1 order, ``nodes.KEYS``) for the unit's situation
now: a row of the Q-table for the tabular gate, the outputs of a learned gate's network (``gate.learner``). The
decision rule is the same for every kind: the terminal runs if ``rand() < epsilon`` or its value reaches the
threshold ``theta`` (``theta_factor`` times the best key's value), else the fallback may run.
"""

from __future__ import annotations

import numpy as np

from microrts_env._jit import kernel, leaf_kernel
from microrts_env.engine.prng import uniform
from microrts_env.envs.actions import ACB, ACE, IDLE, MTCA

from ..trees.nodes import ARITY, CFA, CFE, HARVEST, HAS_RES, KEY_OF_CODE, LEFT, LOGROW, NEXT, NODE, SEL2, SEL3
from .context import (
    CX_ALLY2,
    CX_BUILDING,
    CX_DETECTED,
    CX_ENEMY,
    CX_FG_BITS,
    CX_IN_RANGE,
    CX_MTCA,
    MTCA_ADJACENT,
    MTCA_GO,
    N_CONTEXT_FULLGAME,
)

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
P_PATIENCE, P_PROGRESS = 9, 10  # the patience gate's (0 for the other kinds: ``learner.table_row``, ``learn``)
N_PARAMS = 11

# decision log rows (``tick``'s ``log``): node index, status (-1 while a control node runs), gate key (-1 for
# control nodes), outcome, q_sel and theta (0 unless judged): the nominated key's value and the threshold
LG_NODE, LG_STATUS, LG_KEY, LG_OUTCOME, LG_Q_SEL, LG_THETA = range(6)
LOG_FIELDS = 6
OUT_UNGATED, OUT_EXPLORE, OUT_PASS, OUT_BLOCK, OUT_FALLBACK = -1, 0, 1, 2, 3
OUTCOME_NAMES = {
    OUT_UNGATED: "ungated",
    OUT_EXPLORE: "explore",
    OUT_PASS: "pass",
    OUT_BLOCK: "block",
    OUT_FALLBACK: "fallback",
}


@leaf_kernel
def _allowed(ctx: np.ndarray, code: int) -> bool:
    """Whether the unit's type allows tactical actuator ``code``: always in the paper's context (``N_CONTEXT``
    fields); in a full-game context (``bt_gp.fullgame.context``) as its bit ``code`` of ``CX_FG_BITS`` says."""
    return ctx.shape[0] < N_CONTEXT_FULLGAME or (ctx[CX_FG_BITS] >> code) & 1 == 1


@leaf_kernel
def execute_terminal(code: int, ctx: np.ndarray) -> tuple:
    """(status, action or -1) of a terminal: actuators that issue an order return RUNNING and their action (the
    tactical action id, or a full-game actuator's node code), ones that cannot apply FAILURE, MTCA next to the ally
    SUCCESS; conditions SUCCESS or FAILURE. A full-game terminal reads its bit of ``CX_FG_BITS`` (the actuator
    applies, the condition holds) and FAILS in the paper's context, which has no such field."""
    if code >= HARVEST:
        if ctx.shape[0] < N_CONTEXT_FULLGAME or (ctx[CX_FG_BITS] >> code) & 1 == 0:
            return FAILURE, -1
        return (RUNNING, code) if code < HAS_RES else (SUCCESS, -1)
    if code == ACE:
        return (RUNNING, ACE) if ctx[CX_ENEMY] == 1 and _allowed(ctx, ACE) else (FAILURE, -1)
    if code == ACB:
        return (RUNNING, ACB) if ctx[CX_BUILDING] == 1 and _allowed(ctx, ACB) else (FAILURE, -1)
    if code == MTCA:
        if not _allowed(ctx, MTCA):
            return FAILURE, -1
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
def gated_terminal(
    code: int,
    node: int,
    ctx: np.ndarray,
    values: np.ndarray,
    row: int,
    p: np.ndarray,
    rng: np.ndarray,
    log: np.ndarray,
    n_log: int,
) -> tuple:
    """Algorithm 1 for the BT-nominated terminal ``code`` (node ``node`` of the tree): (status, action, deciding
    key, whether the gate judged it, new log count). Without the gate (or for a condition when
    ``gate_conditions`` is off) the terminal simply executes. With it, the terminal runs if ``rand() < epsilon``
    or its key's value ``values[row, a*]`` (``Q(s, a*)``) reaches ``theta`` (:func:`threshold` of the row's
    best value); the fallback ACE (enemy in range) or MTCA runs instead when an enemy is detected and
    the terminal FAILED (``fallback = "failure"``, Algorithm 1 lines 11-14) or the gate cancelled it
    (``"cancel"``, the paper's prose). Each judgement and fallback is a row of ``log`` (``LOG_FIELDS``)."""
    return _gated(code, node, ctx, values, row, row_threshold(values, row, p), p, rng, log, n_log)


@leaf_kernel
def row_threshold(values: np.ndarray, row: int, p: np.ndarray) -> float:
    """Algorithm 1's theta for the key values ``values[row]`` (one per key: ``N_KEYS``, or the full-game gate's
    ``len(nodes.FULLGAME_KEYS)``): :func:`threshold` of the row's best value, with the gate parameters ``p``."""
    q_max = values[row, 0]
    for k in range(1, values.shape[1]):
        if values[row, k] > q_max:
            q_max = values[row, k]
    return threshold(q_max, p[P_FACTOR], int(p[P_THRESHOLD]))


@leaf_kernel
def _gated(
    code: int,
    node: int,
    ctx: np.ndarray,
    values: np.ndarray,
    row: int,
    theta: float,
    p: np.ndarray,
    rng: np.ndarray,
    log: np.ndarray,
    n_log: int,
) -> tuple:
    """:func:`gated_terminal` with the row's threshold ``theta`` given (:func:`row_threshold`: a tick reads one row
    of values, which nothing changes while it runs, so it computes theta once)."""
    key = KEY_OF_CODE[code]
    if p[P_ENABLED] == 0.0 or (code >= CFE and p[P_GATE_CONDITIONS] == 0.0):
        status, action = execute_terminal(code, ctx)
        n_log = _log(log, n_log, node, status, key, OUT_UNGATED, 0.0, 0.0)
        return status, action, key, False, n_log
    q_sel = values[row, key]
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


@leaf_kernel
def _enter(tree: np.ndarray, sp: int, c: int, log: np.ndarray, n_log: int) -> int:
    """:func:`tick` enters control node ``c``: pushed as stack entry ``sp`` (its first child next, all its
    children left) and logged on entry; returns the log's new row count."""
    tree[NODE, sp] = c
    tree[NEXT, sp] = c + 1
    tree[LEFT, sp] = ARITY[tree[0, c]]
    tree[LOGROW, sp] = n_log
    return _log(log, n_log, c, -1, -1, OUT_UNGATED, 0.0, 0.0)


@leaf_kernel
def _credit_mask(p: np.ndarray, action: int, key: int, nominated: int, last: int) -> int:
    """The keys a tick credits (:func:`tick`, ``p[P_CREDIT]``): ``action`` (-1 for none) issued by ``key``, the
    bit mask of the keys the gate ``nominated``, the ``last`` key it judged (-1 for none)."""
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
    return mask


@leaf_kernel
def tick(
    tree: np.ndarray, ctx: np.ndarray, values: np.ndarray, row: int, p: np.ndarray, rng: np.ndarray, log: np.ndarray
) -> tuple:
    """Tick a compiled tree (``nodes.compile_tree``) once for an idle unit in context ``ctx``, with gate parameters
    ``p`` (``GateConfig.params()``) and the unit's key values ``values[row]`` (the Q-table and the state
    ``ctx[CX_STATE]`` for the tabular gate): (tactical action or -1, credit mask, rows written to ``log``).
    Selector returns its first child that does not fail, Sequence its first child that does not succeed; RUNNING
    (an issued order) ends the tick. The credit mask has bit k set for every gate key k that the next TD updates
    credit (``credit``: ``decider`` = the key that issued the order, none without one; ``nominated`` = every
    terminal the gate judged in this tick, and the decider; ``last`` = the last terminal the gate judged). ``rng``
    holds the gate's PRNG words (``microrts_env.engine.prng``); ``log`` gets one row per node visited (control
    nodes on entry, their status filled in when they return) and per gate judgement (``LOG_FIELDS``), a zero-row
    array logs nothing."""
    # explicit stack in the tree's scratch rows: NODE node index, NEXT next child index, LEFT children left,
    # LOGROW the node's log row
    ret = -1
    action = -1
    key = -1
    nominated = 0
    last = -1
    n_log = 0
    theta = row_threshold(values, row, p) if p[P_ENABLED] != 0.0 else 0.0
    code = tree[0, 0]
    if ARITY[code] == 0:
        ret, action, key, judged, n_log = _gated(code, 0, ctx, values, row, theta, p, rng, log, n_log)
        if judged:
            nominated = 1 << KEY_OF_CODE[code]
            last = KEY_OF_CODE[code]
    else:
        n_log = _enter(tree, 0, 0, log, n_log)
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
                ret, action, key, judged, n_log = _gated(child, c, ctx, values, row, theta, p, rng, log, n_log)
                if judged:
                    nominated |= 1 << KEY_OF_CODE[child]
                    last = KEY_OF_CODE[child]
                if ret == RUNNING:
                    for j in range(sp):  # the order ends the tick: every open control node returns RUNNING
                        if tree[LOGROW, j] < log.shape[0]:
                            log[tree[LOGROW, j], LG_STATUS] = RUNNING
                    break
            else:
                n_log = _enter(tree, sp, c, log, n_log)
                sp += 1
                ret = -1
    if ret != RUNNING:
        action = -1
    return action, _credit_mask(p, action, key, nominated, last), n_log
