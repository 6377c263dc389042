"""Where the gate's values come from, and how they learn: one :class:`Learner` record per gate configuration, for
every kind (``GateConfig.kind``), with the kernels that start an episode, give the gate its values and learn from a
tick's transition. The env-API shim and the fused path call exactly these kernels.

- ``tabular``: the paper's Q-table (``table``), read at the unit's 72-state index and updated by TD(0) (Eq. 7) on
  every key the tick credited.
- ``dqn``: a Q-network over the unit's observation features (``inputs``), one output per key, trained by
  semi-gradient Q-learning on the same per-tick TD(0) targets: the loss ``1/2 sum_k (Q(x, k) - y)^2`` over the
  credited keys ``k``, ``y = r + gamma max_a Q'(x', a)`` (``r`` alone when the unit died or the game ended), ``Q'``
  the target network (``target_period`` > 0) or the online one; online (one optimiser step per transition) or from a
  replay buffer (``replay`` > 0: each transition is stored, and once ``batch`` are held each tick's step averages
  the gradients of ``batch`` transitions drawn uniformly, with replacement, from the gate's PRNG stream).
- ``actor_critic``: a policy ``pi(k | x)`` (softmax over 7 logits) and a state-value critic ``V(x)``, separate
  networks of the same shape, trained every tick on the TD error ``delta = r + gamma V(x') - V(x)``: the critic on
  ``1/2 delta^2`` (semi-gradient), the policy on ``-delta sum_k log pi(k | x)`` over the credited keys (one-step
  actor-critic). The gate reads ``pi``: a key passes when its probability reaches ``theta_factor`` times the best
  key's (Algorithm 1's rule on the policy's preferences), epsilon exploration and the fallback unchanged.
- ``patience``: a hand-written learning gate (``gate.patience``): ``table`` holds one row of key values, read in
  every state, and the unit-ticks each key's orders have spent without progress; a key out of patience is vetoed.

A learned gate's transition is handed over in ``xs``: its row 0 the unit's previous input, row 1 its input now
(:func:`gather` fills them from float32 feature rows, the env observation's values). Every array is allocated once,
by :func:`new_learner`; the kernels allocate nothing.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from microrts_env._jit import kernel, leaf_kernel, record
from microrts_env.engine.prng import integers
from microrts_env.envs.observations import FEATURE_NAMES

from .algorithm import N_KEYS, P_ALPHA, P_GAMMA, P_PATIENCE, P_PROGRESS
from .config import K_ACTOR_CRITIC, K_DQN, K_PATIENCE, K_TABULAR, KINDS, GateConfig
from .context import N_STATES
from .mlp import OPTIMIZERS, backward, forward, init_params, n_params, optimizer_step
from .patience import PATIENCE_ROWS, patience_update
from .tabular import td_update_keys

C_UPDATES, C_FILLED, C_NEXT = range(3)  # Learner.counts: optimiser steps this episode, replay transitions held,
N_COUNTS = 3  # the replay slot written next


@record
class Learner(NamedTuple):
    """The values behind a gate and what it learns with (:func:`new_learner` builds it for a ``GateConfig``)."""

    kind: int
    """``config.K_*``: tabular, dqn, actor_critic or patience."""
    table: np.ndarray
    """float64 [N_STATES, N_KEYS]: the Q-table (tabular; patience: [2, N_KEYS], ``gate.patience``; [0, N_KEYS]
    otherwise)."""
    table0: np.ndarray
    """float64, the shape of ``table``: the table an episode starts from (tabular, patience)."""
    inputs: np.ndarray
    """int64 [n_in]: the feature indices (``FEATURE_NAMES``) a network reads, in input order."""
    sizes: np.ndarray
    """int64 [2, depth]: layer widths (``GateConfig.sizes``): the Q-network or policy, then the critic."""
    weights: np.ndarray
    """float64 [n_weights]: the networks' parameters (policy then critic), ``mlp`` layout."""
    start: np.ndarray
    """float64 [n_weights]: the weights an episode starts from when they are not drawn."""
    target: np.ndarray
    """float64 [n_weights]: the dqn target network."""
    grad: np.ndarray
    """float64 [n_weights]: the step's gradient."""
    m: np.ndarray
    """float64 [n_weights]: Adam's first moments."""
    v: np.ndarray
    """float64 [n_weights]: Adam's second moments."""
    acts: np.ndarray
    """float64 [depth, width]: a forward pass's activations."""
    delta: np.ndarray
    """float64 [2, width]: backpropagation scratch."""
    xs: np.ndarray
    """float64 [2, n_in]: the transition's inputs: previous (row 0) and now (row 1)."""
    out: np.ndarray
    """float64 [1, N_KEYS]: the gate's values of the input in ``xs[0]`` (:func:`network_values`)."""
    replay_x: np.ndarray
    """float64 [replay, n_in]: stored previous inputs."""
    replay_x2: np.ndarray
    """float64 [replay, n_in]: stored next inputs."""
    replay_r: np.ndarray
    """float64 [replay]: stored rewards."""
    replay_keys: np.ndarray
    """int64 [replay]: stored credit masks."""
    replay_end: np.ndarray
    """int64 [replay]: stored terminal flags."""
    counts: np.ndarray
    """int64 [N_COUNTS]: ``C_*`` counters."""
    powers: np.ndarray
    """float64 [2]: Adam's beta1^t and beta2^t after ``t`` steps (``mlp.optimizer_step``)."""
    lr: float
    """The networks' learning rate."""
    optimizer: int
    """``mlp.OPT_*``."""
    batch: int
    """Replay minibatch size."""
    target_period: int
    """Optimiser steps between target-network copies (0: no target network)."""


def new_learner(gate: GateConfig) -> Learner:
    """A zeroed :class:`Learner` for ``gate`` (its arrays sized by the kind, inputs, layers and replay buffer)."""
    learned = gate.learned
    sizes = gate.sizes() if learned else np.zeros((2, 2), dtype=np.int64)
    n_in = int(sizes[0, 0])
    n = gate.n_weights() if learned else 0
    rows = 0 if learned else PATIENCE_ROWS if gate.kind == "patience" else N_STATES
    cap = gate.replay if learned else 0
    width = int(sizes.max())
    inputs = np.array([FEATURE_NAMES.index(f) for f in gate.input_features()] if learned else [], dtype=np.int64)
    f64 = np.float64
    return Learner(
        KINDS.index(gate.kind),
        np.zeros((rows, N_KEYS), f64),
        np.zeros((rows, N_KEYS), f64),
        inputs,
        sizes,
        np.zeros(n, f64),
        np.zeros(n, f64),
        np.zeros(n, f64),
        np.zeros(n, f64),
        np.zeros(n, f64),
        np.zeros(n, f64),
        np.zeros((sizes.shape[1], width), f64),
        np.zeros((2, width), f64),
        np.zeros((2, n_in), f64),
        np.zeros((1, N_KEYS), f64),
        np.zeros((cap, n_in), f64),
        np.zeros((cap, n_in), f64),
        np.zeros(cap, f64),
        np.zeros(cap, np.int64),
        np.zeros(cap, np.int64),
        np.zeros(N_COUNTS, np.int64),
        np.ones(2, f64),
        **learning_settings(gate),
    )


def learning_settings(gate: GateConfig) -> dict:
    """A learner's scalar fields for ``gate`` (``Learner._replace(**learning_settings(gate))`` re-uses the arrays of
    a learner of the same shape with another gate's learning rate, optimiser, batch and target period)."""
    return {
        "lr": float(gate.lr),
        "optimizer": OPTIMIZERS.index(gate.optimizer),
        "batch": int(gate.batch),
        "target_period": int(gate.target_period),
    }


def final_values(learner: Learner) -> np.ndarray:
    """What the last episode ended with, flat (row-major table, or the weights): ``rl.inherit_q``'s hand-on."""
    return learner.table.ravel() if table_kind(learner.kind) else learner.weights


def set_start(learner: Learner, values: np.ndarray | None) -> None:
    """What an episode that starts afresh starts from: ``values`` (``GateConfig.n_weights()`` floats, any shape),
    or for None a zero table (a learned gate then draws its weights: ``start_episode``)."""
    if table_kind(learner.kind):
        learner.table0[:] = 0.0 if values is None else np.reshape(values, learner.table0.shape)
    elif values is not None:
        learner.start[:] = np.ravel(values)


@leaf_kernel
def table_kind(kind: int) -> bool:
    """Whether a learner of kind ``kind`` (``config.K_*``) keeps its values in ``table``: tabular, patience."""
    return kind == K_TABULAR or kind == K_PATIENCE


@leaf_kernel
def table_row(p: np.ndarray, state: int) -> int:
    """The row of a table-kind learner's ``table`` the gate reads for a unit in gate state ``state``: that state's
    (tabular), or 0 in every state (patience: ``p[P_PATIENCE] > 0``)."""
    return 0 if p[P_PATIENCE] > 0.0 else state


@leaf_kernel
def reset_table(table: np.ndarray, table0: np.ndarray) -> None:
    """``table[:] = table0`` (two [N_STATES, N_KEYS] float64 arrays): a tabular episode that starts afresh."""
    for s in range(table.shape[0]):
        for k in range(N_KEYS):
            table[s, k] = table0[s, k]


@kernel
def start_episode(learner: Learner, rng: np.ndarray, reset: bool, draw: bool) -> None:
    """An episode starts: with ``reset`` the table is set to ``table0``, or the weights are drawn from the PRNG
    words ``rng`` (``draw``: the episode's gate stream, before its first exploration draw) or set to ``start``;
    without it they continue. A learned gate's optimiser state, replay buffer and counters start empty and its
    target network equals its weights."""
    if table_kind(learner.kind):
        if reset:
            reset_table(learner.table, learner.table0)
        return
    n = learner.weights.shape[0]
    if reset and draw:
        init_params(learner.weights, 0, learner.sizes, 0, rng)
        if learner.kind == K_ACTOR_CRITIC:
            init_params(learner.weights, n_params(learner.sizes, 0), learner.sizes, 1, rng)
    elif reset:
        for k in range(n):
            learner.weights[k] = learner.start[k]
    for k in range(n):
        learner.target[k] = learner.weights[k]
        learner.m[k] = 0.0
        learner.v[k] = 0.0
    for c in range(N_COUNTS):
        learner.counts[c] = 0
    learner.powers[0] = 1.0
    learner.powers[1] = 1.0


@leaf_kernel
def gather(learner: Learner, f: np.ndarray, row: int, which: int) -> None:
    """``xs[which]`` = the network inputs of feature row ``f[row]`` (float32 observation features)."""
    for j in range(learner.inputs.shape[0]):
        learner.xs[which, j] = f[row, learner.inputs[j]]


@leaf_kernel
def _run(learner: Learner, w: np.ndarray, which: int, net: int) -> int:
    """Network ``net`` (0: Q-network / policy, 1: critic) with parameters ``w`` on ``xs[which]``; the row of
    ``acts`` holding its output."""
    for j in range(learner.xs.shape[1]):
        learner.acts[0, j] = learner.xs[which, j]
    off = 0 if net == 0 else n_params(learner.sizes, 0)
    return forward(w, off, learner.sizes, net, learner.acts)


@leaf_kernel
def _softmax(acts: np.ndarray, top: int, out: np.ndarray) -> None:
    """``out[0]`` = the softmax of the logits ``acts[top, :N_KEYS]``."""
    high = acts[top, 0]
    for k in range(1, N_KEYS):
        if acts[top, k] > high:
            high = acts[top, k]
    total = 0.0
    for k in range(N_KEYS):
        e = math.exp(acts[top, k] - high)
        out[0, k] = e
        total += e
    for k in range(N_KEYS):
        out[0, k] /= total


@kernel
def network_values(learner: Learner) -> None:
    """``out[0]`` = the gate's values of the input in ``xs[0]``: the Q-values (dqn) or the policy's
    probabilities (actor_critic)."""
    top = _run(learner, learner.weights, 0, 0)
    if learner.kind == K_DQN:
        for k in range(N_KEYS):
            learner.out[0, k] = learner.acts[top, k]
    else:
        _softmax(learner.acts, top, learner.out)


@leaf_kernel
def _q_gradient(learner: Learner, gamma: float, mask: int, reward: float, terminal: bool, scale: float) -> None:
    """Add ``scale`` times the gradient of ``1/2 sum_{k in mask} (Q(xs[0], k) - y)^2`` to ``grad``, ``y = reward +
    gamma max_a Q'(xs[1], a)`` (``reward`` if ``terminal``) taken as a constant."""
    y = reward
    if not terminal:
        top = _run(learner, learner.target if learner.target_period > 0 else learner.weights, 1, 0)
        best = learner.acts[top, 0]
        for k in range(1, N_KEYS):
            if learner.acts[top, k] > best:
                best = learner.acts[top, k]
        y += gamma * best
    top = _run(learner, learner.weights, 0, 0)
    for k in range(N_KEYS):
        learner.delta[0, k] = learner.acts[top, k] - y if (mask >> k) & 1 else 0.0
    backward(learner.weights, 0, learner.sizes, 0, learner.acts, learner.delta, learner.grad, scale)


@leaf_kernel
def _store(learner: Learner, mask: int, reward: float, terminal: bool) -> int:
    """Keep the transition in ``xs`` in the replay buffer (the oldest one makes room); how many it holds."""
    slot = learner.counts[C_NEXT]
    for c in range(learner.xs.shape[1]):
        learner.replay_x[slot, c] = learner.xs[0, c]
        learner.replay_x2[slot, c] = learner.xs[1, c]
    learner.replay_r[slot] = reward
    learner.replay_keys[slot] = mask
    learner.replay_end[slot] = 1 if terminal else 0
    learner.counts[C_NEXT] = (slot + 1) % learner.replay_r.shape[0]
    if learner.counts[C_FILLED] < learner.replay_r.shape[0]:
        learner.counts[C_FILLED] += 1
    return learner.counts[C_FILLED]


@leaf_kernel
def _dqn_gradient(learner: Learner, gamma: float, mask: int, reward: float, terminal: bool, rng: np.ndarray) -> bool:
    """The dqn gate's gradient from the transition in ``xs``: online, or stored and a replay minibatch drawn
    from ``rng``; whether there is one (a buffer holding fewer than ``batch`` transitions gives none)."""
    if learner.replay_r.shape[0] == 0:
        _q_gradient(learner, gamma, mask, reward, terminal, 1.0)
        return True
    held = _store(learner, mask, reward, terminal)
    if held < learner.batch:
        return False
    for _ in range(learner.batch):
        j = integers(rng, 0, held)
        for c in range(learner.xs.shape[1]):
            learner.xs[0, c] = learner.replay_x[j, c]
            learner.xs[1, c] = learner.replay_x2[j, c]
        _q_gradient(
            learner, gamma, learner.replay_keys[j], learner.replay_r[j], learner.replay_end[j] == 1, 1.0 / learner.batch
        )
    return True


@leaf_kernel
def _actor_critic_gradient(learner: Learner, gamma: float, mask: int, reward: float, terminal: bool) -> None:
    """Add the one-step actor-critic gradient of the transition in ``xs`` to ``grad``: the critic's of ``1/2
    delta^2`` and the policy's of ``-delta sum_{k in mask} log pi(k | xs[0])``, ``delta = reward + gamma V(xs[1]) -
    V(xs[0])`` (no bootstrap if ``terminal``) taken as a constant in both."""
    critic = n_params(learner.sizes, 0)
    v_next = 0.0
    if not terminal:
        top = _run(learner, learner.weights, 1, 1)
        v_next = learner.acts[top, 0]
    top = _run(learner, learner.weights, 0, 1)
    td = reward + gamma * v_next - learner.acts[top, 0]
    learner.delta[0, 0] = -td
    backward(learner.weights, critic, learner.sizes, 1, learner.acts, learner.delta, learner.grad, 1.0)
    top = _run(learner, learner.weights, 0, 0)
    _softmax(learner.acts, top, learner.out)
    credited = 0
    for k in range(N_KEYS):
        credited += (mask >> k) & 1
    for k in range(N_KEYS):
        learner.delta[0, k] = -td * (((mask >> k) & 1) - credited * learner.out[0, k])
    backward(learner.weights, 0, learner.sizes, 0, learner.acts, learner.delta, learner.grad, 1.0)


@leaf_kernel
def learn(
    table: np.ndarray,
    net: Learner | None,
    p: np.ndarray,
    s_prev: int,
    mask: int,
    reward: float,
    s_now: int,
    terminal: bool,
    rng: np.ndarray,
) -> None:
    """Learn from one unit's tick: it was in state ``s_prev`` (tabular; a learned gate's inputs are in ``xs``),
    its tick credited the keys of ``mask``, it received ``reward`` and is now in ``s_now`` (``terminal``: it died
    or the game is over). With ``net`` None the TD(0) update of ``table`` with ``alpha`` (the tabular gate) or the
    patience gate's count (``p[P_PATIENCE] > 0``: :func:`~bt_gp.gate.patience.patience_update`), else one optimiser
    step of the learned gate ``net``'s networks (:func:`network_learn`). Compiled, a None ``net`` prunes the
    networks' code from the caller (numba drops branches on ``is None`` of a None argument). Callers pass
    ``terminal`` as the constant ``True`` or ``False``; ``bool(terminal)`` hands :func:`network_learn` a plain
    boolean, so that numba compiles it once, not once per literal and once more for calls from Python (three
    compiles of 28-55 s each on the loaded 2-core machine)."""
    if net is None:
        if p[P_PATIENCE] > 0.0:
            patience_update(table, mask, reward, p[P_PATIENCE], p[P_PROGRESS])
        else:
            td_update_keys(table, s_prev, mask, reward, s_now, p[P_ALPHA], p[P_GAMMA], terminal)
    else:
        network_learn(net, p, mask, reward, bool(terminal), rng)


@kernel
def network_learn(learner: Learner, p: np.ndarray, mask: int, reward: float, terminal: bool, rng: np.ndarray) -> None:
    """One optimiser step of a learned gate on the transition in ``xs`` (its keys ``mask``, ``reward``,
    ``terminal``): the dqn or actor-critic gradient, SGD or Adam, then the target network's refresh."""
    for k in range(learner.grad.shape[0]):
        learner.grad[k] = 0.0
    if learner.kind == K_DQN:
        if not _dqn_gradient(learner, p[P_GAMMA], mask, reward, terminal, rng):
            return
    else:
        _actor_critic_gradient(learner, p[P_GAMMA], mask, reward, terminal)
    learner.counts[C_UPDATES] += 1
    optimizer_step(learner.weights, learner.grad, learner.m, learner.v, learner.powers, learner.lr, learner.optimizer)
    if learner.target_period > 0 and learner.counts[C_UPDATES] % learner.target_period == 0:
        for k in range(learner.weights.shape[0]):
            learner.target[k] = learner.weights[k]
