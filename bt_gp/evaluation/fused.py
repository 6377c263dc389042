"""The fused fast path: one compiled call plays a whole BT episode (engine cycle, A*, the scripted opponent, BT
ticking, the Q-gate, TD updates and the reward tally) and returns what the env-API shim returns.

It runs the very kernels the env and the shim use (the ``microrts_env`` engine and env kernels, ``bt_gp.gate``),
in the same order, so for the same tree, config and seed it gives exactly the shim's F_base, totalReward and
components (the tests check this on many random trees, GP-only and GP+RL). Custom Python opponents need the env
path.

The kernels take records (``typing.NamedTuple`` s of arrays and scalars): the game's
:class:`~microrts_env.engine.state.State`, the episode's :class:`Setup`, the :class:`Schedule` of one call and the
:class:`Scratch` arrays an episode overwrites.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
from gymnasium.utils import seeding

from microrts_env import EpisodeSpec
from microrts_env._jit import kernel, leaf_kernel, record, specialise
from microrts_env.engine import layout as L
from microrts_env.engine.game import policy_id
from microrts_env.engine.jrandom import (
    N_AI_STREAMS,
    N_STREAMS,
    ai_stream_states,
    seed_ai_streams,
    seed_streams,
    stream_states,
)
from microrts_env.engine.loop import changed_units, issue_orders, next_cycle, quiet_end
from microrts_env.engine.prng import N_WORDS, seed_words, seed_words_kernel
from microrts_env.engine.rules import cycle, winner
from microrts_env.engine.seedseq import derive_seed_kernel, engine_seed_kernel, kernel_int, new_scratch
from microrts_env.engine.state import GameState, State, restore
from microrts_env.envs.actions import apply_tactical
from microrts_env.envs.core import draw_engine_seed, episode_start, initial_enemies
from microrts_env.envs.observations import BUSY_FEATURE, N_FEATURES, TIME_FEATURE, unit_features
from microrts_env.envs.rewards import (
    COMPONENT_NAMES,
    N_COMPONENTS,
    snapshot_tick,
    state_f_base,
    still_tick_rewards,
    tick_rewards,
    unit_potential,
    unit_reward,
)
from microrts_env.envs.spec import OPPONENT_NAMES

from ..gate import (
    CX_IDLE,
    CX_STATE,
    LOG_FIELDS,
    N_CONTEXT,
    P_ENABLED,
    GateConfig,
    Learner,
    final_values,
    new_learner,
    set_start,
    tick,
    unit_context,
)
from ..gate.learner import (
    gather,
    learn,
    learning_settings,
    network_values,
    reset_table,
    start_episode,
    table_kind,
    table_row,
)
from ..trees.nodes import compile_tree
from .results import EpisodeResult
from .seeds import derive_seed

W_ACTIVE, W_ACTION, W_PREV_STATE, W_PREV_KEYS, W_EPOCH, W_FEATURES_EPOCH = range(6)  # columns of Scratch.work
W_FIELDS = 6


@record
class Setup(NamedTuple):
    """What every episode of one evaluator shares: who plays and how a tick is scored."""

    agents: np.ndarray
    """int64 [n_agents]: the unit indices of the Blue units the tree controls (``EpisodeSpec.agents`` order)."""
    weights: np.ndarray
    """float64 [N_COMPONENTS]: the Table 2 weights in ``COMPONENT_NAMES`` order."""
    opponent: int
    """Red's scripted policy (``layout.P_*``)."""
    max_cycles: int
    """The cycle cap."""
    width: int
    """The board's width (the observation's offsets are divided by it)."""
    height: int
    """The board's height."""
    n_enemy0: int
    """Red's non-building units at the start (the observation's enemies-alive ratio)."""
    n_ally0: int
    """Blue's agents (the observation's allies-alive ratio)."""
    player: int = 0
    """The player whose units ``agents`` are (0 Blue; 1 Red, whose units a Red tree plays in
    :mod:`bt_gp.evaluation.pair`): whose Table 2 terms a tick scores."""


@record
class Schedule(NamedTuple):
    """Which episodes one :func:`play_episodes` call plays, and how their Q-tables chain."""

    words: np.ndarray
    """int64 flat, ``WORDS`` per episode (:func:`episode_words`; derived in the call if ``episodes``)."""
    eval_seeds: np.ndarray
    """int64: with ``episodes > 0``, episode k is episode ``k % episodes`` of evaluation seed ``k // episodes``."""
    episodes: int
    """Episodes per evaluation seed; 0: ``words`` are given."""
    share: int
    """Runs of this many consecutive episodes share a Q-table."""
    carry_q_first: bool
    """Episode 0 continues what the learner holds (the gate's values carry over from the episode before) instead
    of starting afresh."""
    draw: bool
    """A learned gate starts afresh from weights drawn from the episode's gate stream (else from its ``start``)."""


@record
class Scratch(NamedTuple):
    """Arrays an episode overwrites, so that the kernels allocate nothing (:meth:`new`)."""

    work: np.ndarray
    """int64 [n_agents, W_FIELDS]: per-agent loop state (``W_*`` columns)."""
    ctxs: np.ndarray
    """int64 [n_agents, N_CONTEXT]: agent i's gate context as of epoch ``work[i, W_EPOCH]``."""
    ctx: np.ndarray
    """int64 [N_CONTEXT]: the context in hand."""
    rewards: np.ndarray
    """float64 [n_agents]: each agent's reward over a quiet stretch."""
    hp: np.ndarray
    """int64 [n_units]: hit points before the tick (``rewards.snapshot_tick``)."""
    waiting: np.ndarray
    """int64 [n_units]: whether a unit's order during the tick is a wait."""
    comps: np.ndarray
    """float64 [n_units, N_COMPONENTS]: the tick's weighted reward terms (``rewards.tick_rewards``)."""
    totals: np.ndarray
    """float64 [N_COMPONENTS]: the episode's component sums."""
    potential: np.ndarray
    """float64 [2]: the potential (:func:`_potential`) of the episode's first scored tick (NaN before it) and of its
    last."""
    rewards_epoch: np.ndarray
    """int64 [1]: the epoch ``comps`` was last computed in from scratch (-1: not yet in this episode;
    :func:`_tick_components`)."""
    gate_rng: np.ndarray
    """int64 [N_WORDS]: the gate's PRNG words."""
    no_log: np.ndarray
    """float64 [0, LOG_FIELDS]: a decision log with no rows (``gate.tick`` logs nothing)."""
    feats: np.ndarray
    """float32 [n_agents, N_FEATURES]: agent i's observation features as of epoch ``work[i, W_FEATURES_EPOCH]``
    (learned gates)."""
    prev_feats: np.ndarray
    """float32 [n_agents, N_FEATURES]: agent i's features at its last decision step (learned gates' TD updates)."""
    feat: np.ndarray
    """float32 [N_FEATURES]: the features in hand."""
    values: np.ndarray
    """int64 [2]: seeding scratch."""
    seed_scratch: np.ndarray
    """``seedseq.new_scratch()``."""

    @classmethod
    def new(cls, n_units: int, n_agents: int) -> Scratch:
        """Zeroed scratch for episodes of ``n_units`` unit rows (the state's, ``state.unit_capacity``: the units a
        full-game opponent produces included), ``n_agents`` of them controlled."""
        return cls(
            np.zeros((n_agents, W_FIELDS), dtype=np.int64),
            np.zeros((n_agents, N_CONTEXT), dtype=np.int64),
            np.zeros(N_CONTEXT, dtype=np.int64),
            np.zeros(n_agents, dtype=np.float64),
            np.zeros(n_units, dtype=np.int64),
            np.zeros(n_units, dtype=np.int64),
            np.zeros((n_units, N_COMPONENTS), dtype=np.float64),
            np.zeros(N_COMPONENTS, dtype=np.float64),
            np.full(2, np.nan),
            np.full(1, -1, dtype=np.int64),
            np.zeros(N_WORDS, dtype=np.int64),
            np.zeros((0, LOG_FIELDS), dtype=np.float64),
            np.zeros((n_agents, N_FEATURES), dtype=np.float32),
            np.zeros((n_agents, N_FEATURES), dtype=np.float32),
            np.zeros(N_FEATURES, dtype=np.float32),
            np.zeros(2, dtype=np.int64),
            new_scratch(),
        )


@leaf_kernel
def _agent_context(s: State, w: Scratch, u: int, i: int, epoch: int) -> None:
    """``w.ctx`` = the context of agent ``i`` (unit ``u``) now. A context depends on positions, hit points and
    living units alone, except ``CX_IDLE``: if ``w.ctxs[i]`` was computed in this ``epoch`` (no move or attack
    since) it is reused with ``CX_IDLE`` refreshed, else ``gate.unit_context`` computes it (and ``w.ctxs[i]`` keeps
    it)."""
    work, ctxs, ctx = w.work, w.ctxs, w.ctx
    if work[i, W_EPOCH] == epoch:
        for f in range(N_CONTEXT):
            ctx[f] = ctxs[i, f]
        ctx[CX_IDLE] = 1 if s.units[u, L.U_A_TYPE] == L.A_IDLE else 0
        return
    unit_context(s, u, ctx)
    for f in range(N_CONTEXT):
        ctxs[i, f] = ctx[f]
    work[i, W_EPOCH] = epoch


@leaf_kernel
def _agent_features(s: State, setup: Setup, w: Scratch, u: int, i: int, epoch: int) -> None:
    """``w.feats[i]`` = agent ``i``'s observation features now (``observations.unit_features``, the env's
    observation). Only the busy flag and the time change without a move or an attack, so features computed in
    this ``epoch`` are kept with those two refreshed."""
    f = w.feats
    if w.work[i, W_FEATURES_EPOCH] == epoch:
        f[i, BUSY_FEATURE] = 0.0 if s.units[u, L.U_A_TYPE] == L.A_IDLE else 1.0
        f[i, TIME_FEATURE] = s.glob[L.G_TIME] / max(setup.max_cycles, 1)
        return
    unit_features(s, u, setup.width, setup.height, setup.n_enemy0, setup.n_ally0, setup.max_cycles, w.feat)
    for k in range(N_FEATURES):
        f[i, k] = w.feat[k]
    w.work[i, W_FEATURES_EPOCH] = epoch


@leaf_kernel
def _tick_components(s: State, setup: Setup, w: Scratch, epoch: int) -> None:
    """The tick's reward terms into ``w.comps``: kept from the last full computation if that was in this
    ``epoch`` (``w.rewards_epoch``; ``rewards.still_tick_rewards``), else computed anew (``rewards.tick_rewards``)."""
    if w.rewards_epoch[0] == epoch:
        still_tick_rewards(s, w.hp, w.waiting, setup.player, setup.weights, w.comps)
    else:
        tick_rewards(s, w.hp, w.waiting, setup.player, setup.weights, w.comps)
        w.rewards_epoch[0] = epoch


@leaf_kernel
def _credited(p: np.ndarray, w: Scratch, i: int) -> bool:
    """Whether a TD update is due for agent ``i``: the gate is on and its last tick credited some key."""
    return p[P_ENABLED] != 0.0 and w.work[i, W_PREV_KEYS] != 0


@leaf_kernel
def _decide(
    s: State,
    setup: Setup,
    tree: np.ndarray,
    p: np.ndarray,
    table: np.ndarray,
    net: Learner | None,
    w: Scratch,
    epoch: int,
) -> None:
    """Every live agent whose unit is idle ticks the tree (the shim's loop over ``env.agents``): its action goes
    to ``work[i, W_ACTION]`` (-1 for none), its credited keys to ``W_PREV_KEYS``; every agent a TD update will
    need has its state in ``W_PREV_STATE`` (a learned gate ``net``: its features in ``w.prev_feats[i]``; None: the
    tabular or patience gate reads ``table``, ``gate.learner.table_row``)."""
    work = w.work
    for i in range(setup.agents.shape[0]):
        work[i, W_ACTION] = -1
        u = setup.agents[i]
        if work[i, W_ACTIVE] == 0 or not (s.units[u, L.U_A_TYPE] == L.A_IDLE or _credited(p, w, i)):
            continue  # busy, and no TD update needs its state: the shim computes a context that nothing uses
        _agent_context(s, w, u, i, epoch)
        if net is not None:
            _agent_features(s, setup, w, u, i, epoch)
            for k in range(N_FEATURES):
                w.prev_feats[i, k] = w.feats[i, k]
        if w.ctx[CX_IDLE] == 1:
            if net is None:
                a, mask, _ = tick(tree, w.ctx, table, table_row(p, w.ctx[CX_STATE]), p, w.gate_rng, w.no_log)
            else:
                if p[P_ENABLED] != 0.0:
                    gather(net, w.feats, i, 0)
                    network_values(net)
                a, mask, _ = tick(tree, w.ctx, net.out, 0, p, w.gate_rng, w.no_log)
            work[i, W_PREV_KEYS] = mask
            work[i, W_ACTION] = a
        work[i, W_PREV_STATE] = w.ctx[CX_STATE]


@leaf_kernel
def _potential(setup: Setup, w: Scratch) -> float:
    """The potential of the tick whose terms ``w.comps`` holds: ``rewards.unit_potential`` summed over the agents
    in agent order, as ``BTController.play`` sums them over the agents it rewards (the rows of units not alive
    when the tick started are zeros, so they add nothing)."""
    phi = 0.0
    for i in range(setup.agents.shape[0]):
        phi += unit_potential(w.comps, setup.agents[i])
    return phi


@leaf_kernel
def _quiet_stretch(
    s: State,
    setup: Setup,
    p: np.ndarray,
    table: np.ndarray,
    net: Learner | None,
    w: Scratch,
    end: int,
    epoch: int,
) -> None:
    """Ticks ``time`` .. ``end - 1`` in which nobody decides and nothing completes: every tick has the same reward,
    added (and learned from) tick by tick; time jumps to ``end``. Only the time changes in a learned gate's inputs
    (every unit is busy throughout)."""
    glob, work = s.glob, w.work
    n_agents = setup.agents.shape[0]
    snapshot_tick(s, w.hp, w.waiting)
    glob[L.G_N_EVENTS] = 0
    _tick_components(s, setup, w, epoch)
    for i in range(n_agents):  # each agent's reward, the same every tick of the stretch
        w.rewards[i] = unit_reward(w.comps, setup.agents[i]) if _credited(p, w, i) else 0.0
    if end > glob[L.G_TIME] and np.isnan(w.potential[0]):
        w.potential[0] = _potential(setup, w)
    for t in range(glob[L.G_TIME], end):
        for i in range(n_agents):
            if work[i, W_ACTIVE] == 1:
                u = setup.agents[i]
                for c in range(N_COMPONENTS):
                    w.totals[c] += w.comps[u, c]
                if _credited(p, w, i):
                    s_prev = work[i, W_PREV_STATE]
                    if net is not None:
                        gather(net, w.prev_feats, i, 0)
                        w.prev_feats[i, TIME_FEATURE] = (t + 1) / max(setup.max_cycles, 1)
                        gather(net, w.prev_feats, i, 1)
                    learn(table, net, p, s_prev, work[i, W_PREV_KEYS], w.rewards[i], s_prev, False, w.gate_rng)
    glob[L.G_TIME] = end


@leaf_kernel
def apply_actions(s: State, setup: Setup, w: Scratch) -> None:
    """The agents' actions of the step (``work[i, W_ACTION]``) through the abstraction layer; a live idle agent
    without one gets no order (it waits NONE(10))."""
    work = w.work
    for i in range(setup.agents.shape[0]):
        u = setup.agents[i]
        if work[i, W_ACTIVE] == 1 and work[i, W_ACTION] >= 0:
            apply_tactical(s, u, work[i, W_ACTION])
        elif work[i, W_ACTIVE] == 1 and s.units[u, L.U_A_TYPE] == L.A_IDLE:
            s.units[u, L.U_AA_TYPE] = L.AA_NONE


@leaf_kernel
def _step(s: State, setup: Setup, w: Scratch, t_next: int) -> bool:
    """``env.step``: the agents' actions are applied (idle agents without one get no order), the players' orders
    issued (``engine.loop.issue_orders`` of ``t_next``, ``engine.loop.next_cycle``'s), and the engine runs one
    cycle; returns game over."""
    apply_actions(s, setup, w)
    issue_orders(s, t_next, L.P_EXTERNAL, setup.opponent)
    snapshot_tick(s, w.hp, w.waiting)
    return cycle(s)


@leaf_kernel
def _learn(
    s: State, setup: Setup, p: np.ndarray, table: np.ndarray, net: Learner | None, w: Scratch, epoch: int, over: bool
) -> None:
    """After a cycle: every live agent's reward is tallied and its credited keys are learned from it (TD(0);
    terminal, without bootstrap, when its unit died or the game is over)."""
    work = w.work
    if np.isnan(w.potential[0]):
        w.potential[0] = _potential(setup, w)
    for i in range(setup.agents.shape[0]):
        if work[i, W_ACTIVE] == 0:
            continue
        u = setup.agents[i]
        for c in range(N_COMPONENTS):
            w.totals[c] += w.comps[u, c]
        if not _credited(p, w, i):
            continue
        r = unit_reward(w.comps, u)
        if net is not None:
            gather(net, w.prev_feats, i, 0)
        if s.units[u, L.U_ALIVE] == 1 and not over:
            if net is not None:
                _agent_features(s, setup, w, u, i, epoch)
                gather(net, w.feats, i, 1)
                s_now = 0
            else:
                _agent_context(s, w, u, i, epoch)
                s_now = w.ctx[CX_STATE]
            learn(table, net, p, work[i, W_PREV_STATE], work[i, W_PREV_KEYS], r, s_now, False, w.gate_rng)
        else:
            learn(table, net, p, work[i, W_PREV_STATE], work[i, W_PREV_KEYS], r, 0, True, w.gate_rng)


@leaf_kernel
def _retire(s: State, setup: Setup, w: Scratch, done: bool) -> int:
    """Agents whose unit died, or all of them when the episode is ``done``, leave; returns how many left."""
    left = 0
    for i in range(setup.agents.shape[0]):
        if w.work[i, W_ACTIVE] == 1 and (done or s.units[setup.agents[i], L.U_ALIVE] == 0):
            w.work[i, W_ACTIVE] = 0
            left += 1
    return left


@leaf_kernel
def begin_episode(setup: Setup, w: Scratch) -> None:
    """An episode's start in ``w``: every agent active, with no action, state, keys or cached context; the
    component sums zero, the potentials not yet known."""
    for i in range(setup.agents.shape[0]):
        w.work[i, W_ACTIVE] = 1
        w.work[i, W_ACTION] = -1
        w.work[i, W_PREV_STATE] = 0
        w.work[i, W_PREV_KEYS] = 0
        w.work[i, W_EPOCH] = -1
        w.work[i, W_FEATURES_EPOCH] = -1
    for c in range(N_COMPONENTS):
        w.totals[c] = 0.0
    w.potential[0] = np.nan
    w.potential[1] = np.nan
    w.rewards_epoch[0] = -1


@kernel
def play_episode(
    s: State, setup: Setup, tree: np.ndarray, p: np.ndarray, table: np.ndarray, net: Learner | None, w: Scratch
) -> tuple:
    """Play one episode from the state given (time 0) to its end with gate parameters ``p``
    (``GateConfig.params()``) and the gate's values as they stand (:func:`play_episodes` starts them): the
    learned gate ``net``'s, or with ``net`` None the tabular gate's Q-table ``table``; component sums go to
    ``w.totals``. Returns (f_base, total reward, cycles, winner). Compiled, the two are separate
    specialisations: a tabular episode carries none of the networks' code.

    The shim's loop (every live agent's idle unit ticks the tree; the env steps; every agent is rewarded and its
    credited keys updated), with the work the shim does for nothing left out: contexts and rewards of ticks that changed
    no unit are reused (an *epoch* counts the cycles that changed one: ``engine.loop.changed_units``), a unit's reward
    is summed only when a TD update needs it, and stretches in which nobody can act are jumped over with their
    (constant) reward added tick by tick. ``w.potential`` gets the state terms' potential of the first and the last
    tick."""
    glob = s.glob
    n_agents = setup.agents.shape[0]
    begin_episode(setup, w)
    epoch = 0  # cycles so far that moved a unit or executed an attack
    remaining = n_agents
    while remaining > 0:
        _decide(s, setup, tree, p, table, net, w, epoch)
        t_next = next_cycle(s)
        end = quiet_end(s, t_next, setup.max_cycles)
        if end >= 0:  # quiet ticks: no decisions, no completions, the same reward each tick
            _quiet_stretch(s, setup, p, table, net, w, end, epoch)
            if end >= setup.max_cycles:
                break
            continue
        over = _step(s, setup, w, t_next)
        if changed_units(s):
            epoch += 1
        _tick_components(s, setup, w, epoch)
        _learn(s, setup, p, table, net, w, epoch, over)
        remaining -= _retire(s, setup, w, over or glob[L.G_TIME] >= setup.max_cycles)
    w.potential[1] = _potential(setup, w)  # w.comps holds the last tick's terms
    total = 0.0
    for c in range(N_COMPONENTS):
        total += w.totals[c]
    return float(state_f_base(s)), total, glob[L.G_TIME], winner(s)


R_F_BASE, R_TOTAL, R_LENGTH, R_WINNER, R_COMPONENTS = range(5)  # columns of play_episodes' results: the
R_POTENTIAL = R_COMPONENTS + N_COMPONENTS  # components from R_COMPONENTS on, in COMPONENT_NAMES order, then the
R_FIELDS = R_POTENTIAL + 1  # change of the state terms' potential (EpisodeResult.potential)
J_WORDS = 2 * N_WORDS  # offset of the java generator's states in an episode's words
A_WORDS = J_WORDS + N_STREAMS  # offset of the random AIs' java streams in an episode's words
WORDS = A_WORDS + N_AI_STREAMS  # an episode's PRNG words: the engine's (fast), the gate's, the engine's (java), the
# random AIs' (java)


@leaf_kernel
def _episode_words(seed: int, words: np.ndarray, o: int, values: np.ndarray, scratch: np.ndarray) -> None:
    """:func:`episode_words` of ``seed`` (in [0, 2**63)) into ``words[o:o+WORDS]`` (``values`` int64[2])."""
    engine_seed = engine_seed_kernel(seed, scratch)  # in [0, 2**63 - 1): engine_seed + 1 is a Java long too
    seed_streams(engine_seed, words, o + J_WORDS)  # jrandom.stream_states(engine_seed)
    seed_ai_streams(engine_seed, words, o + A_WORDS)  # jrandom.ai_stream_states(engine_seed)
    values[0] = engine_seed
    seed_words_kernel(values, 1, words, o, scratch)
    values[0] = seed
    values[1] = 1
    seed_words_kernel(values, 2, words, o + N_WORDS, scratch)


@kernel
def episode_words_kernel(seeds: np.ndarray, words: np.ndarray, values: np.ndarray, scratch: np.ndarray) -> None:
    """``words[WORDS k : WORDS (k + 1)]`` = :func:`episode_words` of ``seeds[k]`` (each in [0, 2**63)) and its engine
    seed (``words`` flat int64, ``values`` int64[2], ``scratch`` ``seedseq.new_scratch()``)."""
    for k in range(seeds.shape[0]):
        _episode_words(seeds[k], words, WORDS * k, values, scratch)


@kernel
def evaluation_words_kernel(
    eval_seeds: np.ndarray, episodes: int, words: np.ndarray, values: np.ndarray, scratch: np.ndarray
) -> None:
    """:func:`episode_words_kernel` of the episodes of evaluations: episode i of evaluation seed ``eval_seeds[j]``
    (each in [0, 2**63)) is reset with ``derive_seed(eval_seeds[j], i)``; its words go to row ``j * episodes + i``
    of the flat ``words``."""
    for j in range(eval_seeds.shape[0]):
        for i in range(episodes):
            values[0] = eval_seeds[j]
            values[1] = i
            _episode_words(derive_seed_kernel(values, 2, scratch), words, WORDS * (j * episodes + i), values, scratch)


@leaf_kernel
def start_game(s0: State, s: State, w: Scratch, words: np.ndarray, k: int) -> None:
    """``s`` = the start ``s0`` with the PRNG words of episode ``k`` of the flat ``words`` (:func:`episode_words`):
    the engine's generators into ``s``, the gate's into ``w.gate_rng``."""
    restore(s0, s)
    for j in range(N_WORDS):
        s.glob[L.G_RNG + j] = words[WORDS * k + j]
        w.gate_rng[j] = words[WORDS * k + N_WORDS + j]
    if s.glob[L.G_RNG_KIND] == L.RNG_JAVA:
        for j in range(N_STREAMS):
            s.glob[L.G_JAVA_RNG + j] = words[WORDS * k + J_WORDS + j]
        for j in range(N_AI_STREAMS):
            s.glob[L.G_JAVA_AI_RNG + j] = words[WORDS * k + A_WORDS + j]


@kernel
def play_episodes(
    s0: State,
    s: State,
    setup: Setup,
    tree: np.ndarray,
    p: np.ndarray,
    plan: Schedule,
    table: np.ndarray,
    table0: np.ndarray,
    net: Learner | None,
    out: np.ndarray,
    w: Scratch,
) -> None:
    """Play ``out.shape[0]`` episodes of one tree in one call, with the tabular gate's Q-table ``table`` (and its
    start ``table0``) or, given ``net``, that learned gate (``table`` is then a placeholder). Episode k starts from
    ``s0``'s units, grid and glob (copied into ``s``'s; they may be the same arrays) with the PRNG words
    ``plan.words[WORDS k : WORDS (k + 1)]`` (:func:`episode_words`: the engine's fast generator, the gate's, the
    engine's java generator), derived here first when ``plan.episodes > 0`` (:func:`evaluation_words_kernel`).
    Runs of ``plan.share`` consecutive episodes share what the gate learns: the first of each run starts afresh
    (``table0``; a learned gate ``learner.start_episode``: weights drawn from its gate stream if ``plan.draw``,
    else its start weights; episode 0 continues what the gate holds if ``plan.carry_q_first``), the others continue
    what the one before ended with. Compiled, a None ``net`` is a specialisation without the networks' code. Row k
    of ``out`` gets (f_base, total reward, length in cycles, winner, the component sums in ``COMPONENT_NAMES``
    order, the change of the state terms' potential: ``EpisodeResult.potential``)."""
    if plan.episodes > 0:
        evaluation_words_kernel(plan.eval_seeds, plan.episodes, plan.words, w.values, w.seed_scratch)
    for k in range(out.shape[0]):
        start_game(s0, s, w, plan.words, k)
        reset = k % plan.share == 0 and not (k == 0 and plan.carry_q_first)
        if net is None:
            if reset:
                reset_table(table, table0)
            f, total, length, won = play_episode(s, setup, tree, p, table, None, w)
        else:
            start_episode(net, w.gate_rng, reset, plan.draw)
            f, total, length, won = play_episode(s, setup, tree, p, table, net, w)
        out[k, R_F_BASE] = f
        out[k, R_TOTAL] = total
        out[k, R_LENGTH] = length
        out[k, R_WINNER] = won
        for c in range(N_COMPONENTS):
            out[k, R_COMPONENTS + c] = w.totals[c]
        out[k, R_POTENTIAL] = 0.0 if np.isnan(w.potential[0]) else w.potential[1] - w.potential[0]


@kernel
def play_episodes_entry(
    s0: tuple,
    s: tuple,
    setup: tuple,
    tree: np.ndarray,
    p: np.ndarray,
    plan: tuple,
    table: np.ndarray,
    table0: np.ndarray,
    learner: tuple | None,
    out: np.ndarray,
    w: tuple,
) -> None:
    """:func:`play_episodes` as Python calls it: each record (``State``, ``Setup``, ``Schedule``, ``Learner``,
    ``Scratch``) given as the plain tuple of its fields, named again here; ``learner`` None for the tabular gate, which
    then passes only its two tables. Numba types a plain tuple of arrays in its C fast path and a named tuple in
    Python (about 1 us per record of a few arrays), and unboxes every array of every call (the learner's 21 arrays
    about 2 us), which is most of the cost of calling a kernel with records from Python."""
    start, state, shared, schedule, scratch = State(*s0), State(*s), Setup(*setup), Schedule(*plan), Scratch(*w)
    if learner is None:
        play_episodes(start, state, shared, tree, p, schedule, table, table0, None, out, scratch)
    else:
        play_episodes(start, state, shared, tree, p, schedule, table, table0, Learner(*learner), out, scratch)


def episode_words(engine_seed: int, seed: int) -> np.ndarray:
    """int64[WORDS], the PRNG words of the episode an env reset with ``seed`` plays: ``seed_words(engine_seed)``
    (``core.draw_engine_seed``'s engine seed; the fast generator), the gate's ``seed_words([seed, 1])``
    (``BTController.play``'s), then ``jrandom.stream_states(engine_seed)`` (the java generator's) and
    ``jrandom.ai_stream_states(engine_seed)`` (the random AIs' java streams)."""
    return np.concatenate(
        [seed_words(engine_seed), seed_words([seed, 1]), stream_states(engine_seed), ai_stream_states(engine_seed)]
    )


def _compiled_seeds(seeds: Sequence[int]) -> bool:
    """Whether the seeding kernels take every seed (``seedseq.kernel_int``: the seeds ``derive_seed`` gives)."""
    return all(kernel_int(s) for s in seeds)


def episodes_words(seeds: Sequence[int]) -> np.ndarray:
    """int64[WORDS len(seeds)], flat: the :func:`episode_words` of episodes without a random start, one after the
    other, in one compiled call when every seed is an int in [0, 2**63) (the seeds ``derive_seed`` gives), else
    one by one through numpy (the same words, numpy's errors)."""
    words = np.empty(len(seeds) * WORDS, dtype=np.int64)
    if _compiled_seeds(seeds):
        episode_words_kernel(np.array(seeds, dtype=np.int64), words, np.empty(2, dtype=np.int64), new_scratch())
    else:
        for k, seed in enumerate(seeds):
            words[WORDS * k : WORDS * (k + 1)] = episode_words(draw_engine_seed(seeding.np_random(seed)[0]), seed)
    return words


def evaluation_seeds(eval_seeds: Sequence[int], episodes: int) -> list[int]:
    """The reset seeds of ``episodes`` episodes of each evaluation seed: ``derive_seed(s, i)``, evaluation by
    evaluation (``bt_gp.evaluate_tree``'s episodes)."""
    return [derive_seed(s, i) for s in eval_seeds for i in range(episodes)]


class FusedEvaluator:
    """Plays BT episodes of one :class:`~microrts_env.EpisodeSpec` with :func:`play_episodes` (tactical actions
    against a scripted opponent; the spec's ``obs_type`` does not matter here: the gate reads the state, a learned
    gate the vector observation's features)."""

    def __init__(self, spec: EpisodeSpec) -> None:
        if not isinstance(spec, EpisodeSpec):
            raise TypeError(f"a FusedEvaluator is built from an EpisodeSpec, got {type(spec).__name__}")
        if not spec.scripted:
            raise ValueError(
                f"the fused path needs a scripted opponent by name ({', '.join(OPPONENT_NAMES)}); "
                "a Python opponent plays through the env API (Config.fused = false)"
            )
        if spec.action_mode != "tactical":
            raise ValueError("the fused path plays the tactical actions a BT issues (action_mode='tactical')")
        self.spec = spec
        self.scenario = sc = spec.game_scenario
        self.state = GameState.from_scenario(sc, pathfinder=spec.pathfinder, fog=spec.partial_obs, rng=spec.rng)
        agents = np.array(list(spec.agents().values()), dtype=np.int64)
        n_enemy0 = initial_enemies(sc)
        # with spec.opponents the opponent is a placeholder: every episode draws its own
        opponent = policy_id(spec.opponent) if isinstance(spec.opponent, str) else L.P_EXTERNAL
        self.setup = Setup(
            agents, np.array(spec.weights), opponent, spec.max_cycles, sc.width, sc.height, n_enemy0, len(agents)
        )
        self.scratch = Scratch.new(self.state.units.shape[0], len(agents))
        self._plain = (tuple(self.state.initial), tuple(self.state.arrays), tuple(self.setup), tuple(self.scratch))
        layouts = [self.state] + [
            GameState.from_scenario(layout, pathfinder=spec.pathfinder, fog=spec.partial_obs, rng=spec.rng)
            for layout in spec.game_scenarios[1:]
        ]
        # each layout's start and state arrays (``spec.scenarios``: the Setup is shared, the layouts' units alike)
        self._layouts = [(tuple(state.initial), tuple(state.arrays)) for state in layouts]
        self._learners: dict[object, Learner] = {}
        # play_episodes_entry compiled for the argument types of each shape of learner (:meth:`_play`)
        self._entries: dict[object, Callable[..., None]] = {}
        self._shape: object = None  # the shape of the current learner
        self._gate: GateConfig | None = None  # the gate of the last call, and what it plays with:
        self._params = np.zeros(0)  # its parameter vector
        self._start_zero = False  # whether that learner is a table whose start table is known to be all zeros
        self.learner = self._learner(GateConfig())
        # its learner as the entry kernel takes it: the table, the start table, the record (None for a table)
        self._learner_args: tuple[np.ndarray, np.ndarray, tuple | None] = (
            self.learner.table,
            self.learner.table0,
            None,
        )
        self.q = self.learner.table
        self._no_seeds = np.zeros(0, dtype=np.int64)
        # the PRNG words and seed of one evaluation of one episode (the evolution's call), reused call after call
        self._one_words = np.empty(WORDS, dtype=np.int64)
        self._one_seed = np.empty(1, dtype=np.int64)
        # drawn in Python from each episode's seed
        self._per_episode = spec.random_start or bool(spec.opponents) or bool(spec.scenarios)

    def _prepare(self, gate: GateConfig, q0: np.ndarray | None) -> None:
        """Make ``gate``'s learner the current one, starting episodes from ``q0`` (:func:`set_start`). What a gate
        plays with is kept from the last call with the same gate object, and a start table already all zeros is
        not cleared again: an evolution run calls this with one gate and no ``q0`` for every evaluation."""
        if gate is not self._gate:
            self._shape = _learner_shape(gate)
            self.learner = self._learner(gate)
            record = None if table_kind(self.learner.kind) else tuple(self.learner)
            self._learner_args = (self.learner.table, self.learner.table0, record)
            self._params = gate.params()
            self._gate = gate
            self._start_zero = False
        if q0 is not None or not self._start_zero:
            set_start(self.learner, q0)
            self._start_zero = q0 is None and table_kind(self.learner.kind)  # a learned gate draws its start

    def _learner(self, gate: GateConfig) -> Learner:
        """The learner of ``gate``: one per shape of learned state, reused (every tabular gate plays on the table
        ``self.q``), with ``gate``'s learning settings."""
        shape = _learner_shape(gate)
        learner = self._learners.get(shape)
        if learner is None:
            learner = self._learners[shape] = new_learner(gate)
        return learner._replace(**learning_settings(gate))

    @property
    def weights(self) -> np.ndarray:
        """What the gate of the last call ended with, flat (``gate.final_values``: its Q-table row-major, or its
        networks' weights)."""
        return final_values(self.learner)

    def play_many(
        self,
        tree: str | Sequence[int] | np.ndarray,
        gate: GateConfig,
        seeds: Sequence[int],
        q0: np.ndarray | None = None,
        carry_q: bool = False,
        carry_q_first: bool = False,
    ) -> np.ndarray:
        """Episodes of ``tree`` (a BT string, its node codes, or ``nodes.compile_tree``'s array: any other array is a
        ValueError), episode k seeded as ``BTController.play(env, seeds[k])`` seeds it (so the results are the
        same), in one compiled call (one per episode with ``random_start``, ``opponents`` or ``scenarios``, whose
        start, opponent and layout are drawn in Python). Each episode starts from ``q0`` (``gate.n_weights()``
        values: a [N_STATES, N_KEYS] Q-table, or a learned gate's weights; None: zeros, or weights drawn from the
        episode's gate stream; an oracle gate, ``rl.oracle_veto``, from ``gate.oracle_table`` of the layout the
        episode drew, whatever ``q0``), except that with ``carry_q`` episodes after the first continue what the
        one before ended with, and with ``carry_q_first`` the first continues what the last call with this gate ended
        with; :attr:`weights` (and ``self.q`` for a tabular gate) hold what the last one ended with. Returns
        float64[len(seeds), R_FIELDS]: f_base, total reward, length (cycles), winner (-1 draw), the reward components in
        ``COMPONENT_NAMES`` order, then the change of the state terms' potential (``EpisodeResult.potential``)."""
        words = None if self._per_episode else episodes_words(seeds)
        share = max(len(seeds), 1) if carry_q else 1
        return self._run(tree, gate, seeds, words, self._schedule(share, carry_q_first), q0)

    def _schedule(self, share: int, carry_q_first: bool) -> Schedule:
        """A schedule of given PRNG words (filled in by :meth:`_run`)."""
        return Schedule(self._no_seeds, self._no_seeds, 0, share, bool(carry_q_first), True)

    def play_evaluations(
        self,
        tree: str | Sequence[int] | np.ndarray,
        gate: GateConfig,
        eval_seeds: Sequence[int],
        episodes: int,
        q0: np.ndarray | None = None,
        carry_q: bool = False,
    ) -> np.ndarray:
        """The ``episodes`` episodes of each evaluation seed ``s`` (reset with ``derive_seed(s, i)``, as
        ``bt_gp.evaluate_tree(tree, config, s)`` plays them), seeds derived in the compiled call that plays them:
        :meth:`play_many`'s rows, evaluation by evaluation. Each evaluation starts from ``q0`` (as in
        :meth:`play_many`); with ``carry_q`` its later episodes continue what the one before ended with."""
        share = episodes if carry_q else 1
        if self._per_episode or not _compiled_seeds(eval_seeds):
            seeds = evaluation_seeds(eval_seeds, episodes)
            words = None if self._per_episode else episodes_words(seeds)
            return self._run(tree, gate, seeds, words, self._schedule(share, False), q0)
        n = len(eval_seeds) * episodes
        if n == 1:
            self._one_seed[0] = eval_seeds[0]
            plan = Schedule(self._one_words, self._one_seed, 1, 1, False, True)
        else:
            plan = Schedule(
                np.empty(n * WORDS, dtype=np.int64), np.array(eval_seeds, dtype=np.int64), episodes, share, False, True
            )
        return self._run(tree, gate, range(n), plan.words, plan, q0)

    def _run(
        self,
        tree: str | Sequence[int] | np.ndarray,
        gate: GateConfig,
        seeds: Sequence[int],
        words: np.ndarray | None,
        plan: Schedule,
        q0: np.ndarray | None,
    ) -> np.ndarray:
        """The episodes of ``seeds`` as ``plan`` schedules them, their flat PRNG ``words`` given (or derived in the
        call, ``plan.episodes``), or None: each episode's opponent, layout and random start drawn here from its
        seed, as the env's reset draws them (engine seed, opponent, layout, start), and played in its own call."""
        compiled = _checked_tree(tree) if isinstance(tree, np.ndarray) else compile_tree(tree)
        if gate.oracle_veto and len(gate.oracle_veto) != len(self.spec.scenarios):
            raise ValueError(
                f"rl.oracle_veto has {len(gate.oracle_veto)} entries for the {len(self.spec.scenarios)} layouts of "
                "env.scenarios: it needs one per layout"
            )
        self._prepare(gate, q0)
        params, learner_args = self._params, self._learner_args
        out = np.empty((len(seeds), R_FIELDS), dtype=np.float64)
        s0, s, setup, scratch = self._plain
        if words is not None:
            plain_plan = (words, plan.eval_seeds, plan.episodes, plan.share, plan.carry_q_first, q0 is None)
            self._play(s0, s, setup, compiled, params, plain_plan, *learner_args, out, scratch)
            return out
        plan = plan._replace(draw=q0 is None)
        for k, seed in enumerate(seeds):
            engine_seed, opponent, scenario, layout = episode_start(self.spec, seeding.np_random(seed)[0])
            if self.spec.scenarios:
                s0, s = self._layouts[layout]
            if gate.oracle_veto:
                set_start(self.learner, gate.oracle_table(layout))
                self._start_zero = False
            if self.spec.opponents:
                assert isinstance(opponent, str)  # EpisodeSpec.opponents holds opponent names only
                setup = tuple(self.setup._replace(opponent=policy_id(opponent)))
            if scenario is not None:
                state = GameState.from_scenario(
                    scenario,
                    seed=engine_seed,
                    pathfinder=self.spec.pathfinder,
                    fog=self.spec.partial_obs,
                    rng=self.spec.rng,
                )
                s0 = s = tuple(state.arrays)
            one = plan._replace(
                words=episode_words(engine_seed, seed),
                eval_seeds=self._no_seeds,
                episodes=0,
                share=1,
                carry_q_first=plan.carry_q_first or k % plan.share != 0,
            )
            self._play(s0, s, setup, compiled, params, tuple(one), *learner_args, out[k : k + 1], scratch)
        return out

    def _play(self, *args: Any) -> None:
        """``play_episodes_entry(*args)`` through its entry point for the argument types of the current learner's
        shape, compiled (or loaded) on the first call with that shape: numba's dispatch would type all the
        records' arrays on every call (about 1 us). Every argument but the tree is built here, its types fixed by
        the learner's shape, and the tree is checked (:func:`_checked_tree`)."""
        entry = self._entries.get(self._shape)
        if entry is None:
            entry = self._entries[self._shape] = specialise(play_episodes_entry, *args)
        entry(*args)

    def play(
        self,
        tree: str | Sequence[int] | np.ndarray,
        gate: GateConfig,
        seed: int,
        carry_q: bool = False,
        q0: np.ndarray | None = None,
    ) -> EpisodeResult:
        """One episode of ``tree``, seeded as ``BTController.play(env, seed)`` seeds it (so the results are the
        same). With ``carry_q`` the episode continues what the previous episode with this gate ended with, else it
        starts from ``q0`` (as in :meth:`play_many`); :attr:`weights` holds what this one ended with."""
        return episode_result(self.play_many(tree, gate, [seed], q0, carry_q_first=carry_q)[0])


def _learner_shape(gate: GateConfig) -> object:
    """What a learner's arrays depend on: ``"tabular"`` or ``"patience"``, or a learned gate's kind, inputs, width,
    depth and replay."""
    return (gate.kind, gate.inputs, gate.hidden, gate.layers, gate.replay) if gate.learned else gate.kind


def _checked_tree(tree: np.ndarray) -> np.ndarray:
    """``tree`` if it is a compiled tree as ``nodes.compile_tree`` makes it (a writable C-contiguous int64 array
    of 6 rows), else a ValueError that says what it is."""
    if tree.dtype != np.int64 or tree.ndim != 2 or tree.shape[0] != 6 or tree.shape[1] == 0:
        raise ValueError(
            f"a compiled tree is nodes.compile_tree's int64 array of shape (6, n), got {tree.dtype} {tree.shape}"
        )
    if not (tree.flags.c_contiguous and tree.flags.writeable):
        raise ValueError("a compiled tree must be a writable C-contiguous array (ticking uses its scratch rows)")
    return tree


def episode_result(row: np.ndarray) -> EpisodeResult:
    """The :class:`~bt_gp.evaluation.results.EpisodeResult` of one row of :meth:`FusedEvaluator.play_many`."""
    values = row.tolist()
    components = values[R_COMPONENTS:R_POTENTIAL]
    return EpisodeResult(
        values[R_F_BASE],
        values[R_TOTAL],
        dict(zip(COMPONENT_NAMES, components)),
        int(values[R_LENGTH]),
        int(values[R_WINNER]),
        values[R_POTENTIAL],
    )


def result_row(result: EpisodeResult) -> list[float]:
    """The row (``R_*`` columns) of an :class:`~bt_gp.evaluation.results.EpisodeResult`: :func:`episode_result`
    inverted."""
    r = result
    return [r.f_base, r.total_reward, float(r.length), float(r.winner), *r.components.values(), r.potential]
