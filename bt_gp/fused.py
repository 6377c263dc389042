"""The fused fast path: one compiled call plays a whole BT episode (engine cycle, A*, the scripted opponent, BT
ticking, the Q-gate, TD updates and the reward tally) and returns what the env-API shim returns.

It runs the very kernels the env and the shim use (``microrts_env`` engine / env kernels, ``bt_gp.gate``),
in the same order, so for the same tree, config and seed it gives exactly the shim's F_base, totalReward and
components (the tests check this on many random trees, GP-only and GP+RL). Custom Python opponents need the env
path.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium.utils import seeding

from microrts_env._jit import kernel, leaf_kernel
from microrts_env.engine import layout as L
from microrts_env.engine.game import give_orders, policy_id
from microrts_env.engine.prng import N_WORDS, seed_words, seed_words_kernel
from microrts_env.engine.rules import cycle, next_event_time, winner
from microrts_env.engine.scenario import Scenario
from microrts_env.engine.seedseq import derive_seed_kernel, engine_seed_kernel, kernel_int, new_scratch
from microrts_env.engine.state import GameState
from microrts_env.envs.actions import apply_tactical
from microrts_env.envs.rewards import (COMPONENT_NAMES, DEFAULT_REWARD_WEIGHTS, N_COMPONENTS, snapshot_tick,
                                       still_tick_rewards, tick_rewards, unit_reward)

from .gate import (CX_IDLE, CX_STATE, LOG_FIELDS, N_CONTEXT, N_KEYS, N_STATES, P_ALPHA, P_ENABLED, P_GAMMA,
                   td_update_keys, tick, unit_context)
from .nodes import compile_tree
from .seeds import derive_seed
from .shim import EpisodeResult, GateConfig

W_ACTIVE, W_ACTION, W_PREV_STATE, W_PREV_KEYS, W_EPOCH = range(5)  # columns of play_episode's ``work``
W_FIELDS = 5


@leaf_kernel
def _agent_context(units: np.ndarray, glob: np.ndarray, utt: np.ndarray, u: int, i: int, epoch: int,
                   work: np.ndarray, ctxs: np.ndarray, ctx: np.ndarray) -> None:
    """``ctx`` = the context of agent ``i`` (unit ``u``) now. A context depends on positions, hit points and
    living units alone, except ``CX_IDLE``: if ``ctxs[i]`` was computed in this ``epoch`` (no move or attack since)
    it is reused with ``CX_IDLE`` refreshed, else ``gate.unit_context`` computes it (and ``ctxs[i]`` keeps it)."""
    if work[i, W_EPOCH] == epoch:
        for f in range(N_CONTEXT):
            ctx[f] = ctxs[i, f]
        ctx[CX_IDLE] = 1 if units[u, L.U_A_TYPE] == L.A_IDLE else 0
        return
    unit_context(units, glob, utt, u, ctx)
    for f in range(N_CONTEXT):
        ctxs[i, f] = ctx[f]
    work[i, W_EPOCH] = epoch


@kernel
def play_episode(units: np.ndarray, grid: np.ndarray, glob: np.ndarray, utt: np.ndarray, pa: np.ndarray,
                 events: np.ndarray, opponent: int, max_cycles: int, agents: np.ndarray, weights: np.ndarray,
                 tree: np.ndarray, p: np.ndarray, gate_rng: np.ndarray, q: np.ndarray, totals: np.ndarray,
                 work: np.ndarray, ctxs: np.ndarray, ctx: np.ndarray, rewards: np.ndarray, hp: np.ndarray,
                 waiting: np.ndarray, comps: np.ndarray, no_log: np.ndarray) -> tuple:
    """Play one episode from the state given (time 0) to its end with gate parameters ``p``
    (``GateConfig.params()``); component sums go to ``totals``. Returns (f_base, total_reward, cycles, winner).

    The shim's loop (every live agent's idle unit ticks the tree; the env steps; every agent is rewarded and its
    credited keys updated), with the work the shim does for nothing left out: contexts and rewards of ticks that
    moved and hit nobody are reused (an *epoch* counts the cycles that changed a unit), a unit's reward is summed
    only when a TD update needs it, and stretches in which nobody can act are jumped over with their (constant)
    reward added tick by tick.

    Scratch (overwritten, so the kernel allocates nothing): ``work`` int64[n_agents, W_FIELDS] per-agent loop
    state, ``ctxs`` int64[n_agents, N_CONTEXT] (agent i's context as of epoch ``work[i, W_EPOCH]``), ``ctx``
    int64[N_CONTEXT] (the context in hand), ``rewards`` float64[n_agents], ``hp`` / ``waiting``
    int64[n_units] (``snapshot_tick``), ``comps`` float64[n_units, N_COMPONENTS]
    (``tick_rewards``), ``no_log`` a zero-row decision log (``gate.tick``)."""
    gate = p[P_ENABLED] != 0.0
    alpha = p[P_ALPHA]
    gamma = p[P_GAMMA]
    n = glob[L.G_N]
    n_agents = agents.shape[0]
    for i in range(n_agents):
        work[i, W_ACTIVE] = 1
        work[i, W_ACTION] = -1
        work[i, W_PREV_STATE] = 0
        work[i, W_PREV_KEYS] = 0
        work[i, W_EPOCH] = -1
    for c in range(N_COMPONENTS):
        totals[c] = 0.0
    over = False
    epoch = 0  # cycles so far that moved a unit or executed an attack
    rewards_epoch = -1  # the epoch comps was last computed from scratch in
    remaining = n_agents
    while remaining > 0:
        for i in range(n_agents):  # every live agent's unit decides (the shim's loop over env.agents)
            work[i, W_ACTION] = -1
            u = agents[i]
            tracked = gate and work[i, W_PREV_KEYS] != 0
            if work[i, W_ACTIVE] == 0 or not (units[u, L.U_A_TYPE] == L.A_IDLE or tracked):
                continue  # busy, and no TD update needs its state: the shim computes a context that nothing uses
            _agent_context(units, glob, utt, u, i, epoch, work, ctxs, ctx)
            if ctx[CX_IDLE] == 1:
                a, mask, _ = tick(tree, ctx, q, p, gate_rng, no_log)
                work[i, W_PREV_KEYS] = mask
                work[i, W_ACTION] = a
            work[i, W_PREV_STATE] = ctx[CX_STATE]
        t = glob[L.G_TIME]
        t_next = next_event_time(units, glob, utt)
        if t_next >= 0:  # nobody can act: getAction gives both players empty PlayerActions, issueSafe changes nothing
            glob[L.G_PA_N] = 0
            glob[L.G_PA_N + 1] = 0
        if t_next > t + 1:  # quiet ticks t .. t_next-2: no decisions, no completions, the same reward each tick
            end = min(t_next - 1, max_cycles)
            snapshot_tick(units, glob, hp, waiting)
            glob[L.G_N_EVENTS] = 0
            if rewards_epoch == epoch:
                still_tick_rewards(units, glob, hp, waiting, 0, weights, comps)
            else:
                tick_rewards(units, glob, utt, events, hp, waiting, 0, weights, comps)
                rewards_epoch = epoch
            for i in range(n_agents):  # each agent's reward, the same every tick of the stretch
                rewards[i] = unit_reward(comps, agents[i]) if gate and work[i, W_PREV_KEYS] != 0 else 0.0
            for _ in range(end - t):
                for i in range(n_agents):
                    if work[i, W_ACTIVE] == 1:
                        u = agents[i]
                        for c in range(N_COMPONENTS):
                            totals[c] += comps[u, c]
                        if gate and work[i, W_PREV_KEYS] != 0:
                            s_prev = work[i, W_PREV_STATE]
                            td_update_keys(q, s_prev, work[i, W_PREV_KEYS], rewards[i], s_prev, alpha, gamma, False)
            glob[L.G_TIME] = end
            if end >= max_cycles:
                break
            continue
        for i in range(n_agents):  # env.step: apply the actions ...
            if work[i, W_ACTIVE] == 1 and work[i, W_ACTION] >= 0:
                apply_tactical(units, glob, utt, agents[i], work[i, W_ACTION])
        for i in range(n_agents):  # ... and idle agents without one get no order
            u = agents[i]
            if work[i, W_ACTIVE] == 1 and work[i, W_ACTION] < 0 and units[u, L.U_A_TYPE] == L.A_IDLE:
                units[u, L.U_AA_TYPE] = L.AA_NONE
        if t_next < 0:
            give_orders(units, grid, glob, utt, pa, L.P_EXTERNAL, opponent)
        snapshot_tick(units, glob, hp, waiting)
        over = cycle(units, grid, glob, utt, events)
        if glob[L.G_N_MOVES] > 0 or glob[L.G_N_EVENTS] > 0:
            epoch += 1
        if rewards_epoch == epoch:
            still_tick_rewards(units, glob, hp, waiting, 0, weights, comps)
        else:
            tick_rewards(units, glob, utt, events, hp, waiting, 0, weights, comps)
            rewards_epoch = epoch
        truncated = (not over) and glob[L.G_TIME] >= max_cycles
        for i in range(n_agents):
            if work[i, W_ACTIVE] == 0:
                continue
            u = agents[i]
            for c in range(N_COMPONENTS):
                totals[c] += comps[u, c]
            if not (gate and work[i, W_PREV_KEYS] != 0):  # no TD update is due
                continue
            r = unit_reward(comps, u)
            if units[u, L.U_ALIVE] == 1 and not over:
                _agent_context(units, glob, utt, u, i, epoch, work, ctxs, ctx)
                td_update_keys(q, work[i, W_PREV_STATE], work[i, W_PREV_KEYS], r, ctx[CX_STATE], alpha, gamma,
                               False)
            else:  # the unit died or the game is over: a terminal update, no bootstrap
                td_update_keys(q, work[i, W_PREV_STATE], work[i, W_PREV_KEYS], r, 0, alpha, gamma, True)
        for i in range(n_agents):
            if work[i, W_ACTIVE] == 1 and (over or truncated or units[agents[i], L.U_ALIVE] == 0):
                work[i, W_ACTIVE] = 0
                remaining -= 1
    hp0 = 0
    hp1 = 0
    for u in range(n):
        if units[u, L.U_ALIVE] == 1:
            if units[u, L.U_PLAYER] == 0:
                hp0 += units[u, L.U_HP]
            elif units[u, L.U_PLAYER] == 1:
                hp1 += units[u, L.U_HP]
    f_base = (hp0 - hp1) + (glob[L.G_DAMAGE] - glob[L.G_DAMAGE + 1])
    total = 0.0
    for c in range(N_COMPONENTS):
        total += totals[c]
    return float(f_base), total, glob[L.G_TIME], winner(units, glob)


R_F_BASE, R_TOTAL, R_LENGTH, R_WINNER, R_COMPONENTS = range(5)  # columns of play_episodes' results: the
R_FIELDS = R_COMPONENTS + N_COMPONENTS  # components from R_COMPONENTS on, in COMPONENT_NAMES order
WORDS = 2 * N_WORDS  # an episode's PRNG words: the engine's, then the gate's


@kernel
def _copy_rows(src: np.ndarray, dst: np.ndarray) -> None:
    """``dst[:] = src`` for two int32 arrays of the same 2-D shape, element by element (no allocation)."""
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, j] = src[i, j]


@leaf_kernel
def _episode_words(seed: int, words: np.ndarray, o: int, values: np.ndarray, scratch: np.ndarray) -> None:
    """:func:`episode_words` of ``seed`` (in [0, 2**63)) into ``words[o:o+8]`` (``values`` int64[2])."""
    values[0] = engine_seed_kernel(seed, scratch)
    seed_words_kernel(values, 1, words, o, scratch)
    values[0] = seed
    values[1] = 1
    seed_words_kernel(values, 2, words, o + N_WORDS, scratch)


@kernel
def episode_words_kernel(seeds: np.ndarray, words: np.ndarray, values: np.ndarray, scratch: np.ndarray) -> None:
    """``words[8 k : 8 k + 8]`` = :func:`episode_words` of ``seeds[k]`` (each in [0, 2**63)) and its engine seed
    (``words`` flat int64, ``values`` int64[2], ``scratch`` ``seedseq.new_scratch()``)."""
    for k in range(seeds.shape[0]):
        _episode_words(seeds[k], words, WORDS * k, values, scratch)


@kernel
def evaluation_words_kernel(eval_seeds: np.ndarray, episodes: int, words: np.ndarray, values: np.ndarray,
                            scratch: np.ndarray) -> None:
    """:func:`episode_words_kernel` of the episodes of evaluations: episode i of evaluation seed ``eval_seeds[j]``
    (each in [0, 2**63)) is reset with ``derive_seed(eval_seeds[j], i)``; its words go to row ``j * episodes + i``
    of the flat ``words``."""
    for j in range(eval_seeds.shape[0]):
        for i in range(episodes):
            values[0] = eval_seeds[j]
            values[1] = i
            _episode_words(derive_seed_kernel(values, 2, scratch), words, WORDS * (j * episodes + i), values, scratch)


@kernel
def play_episodes(units0: np.ndarray, grid0: np.ndarray, glob0: np.ndarray, units: np.ndarray, grid: np.ndarray,
                  glob: np.ndarray, utt: np.ndarray, pa: np.ndarray, events: np.ndarray, opponent: int,
                  max_cycles: int, agents: np.ndarray, weights: np.ndarray, tree: np.ndarray, p: np.ndarray,
                  words: np.ndarray, eval_seeds: np.ndarray, episodes: int, share: int, keep_first: bool,
                  q0: np.ndarray, q: np.ndarray, out: np.ndarray, values: np.ndarray, seed_scratch: np.ndarray,
                  gate_rng: np.ndarray, totals: np.ndarray, work: np.ndarray, ctxs: np.ndarray, ctx: np.ndarray,
                  rewards: np.ndarray, hp: np.ndarray, waiting: np.ndarray, comps: np.ndarray,
                  no_log: np.ndarray) -> None:
    """Play ``out.shape[0]`` episodes of one tree in one call. Episode k starts from the state ``units0`` /
    ``grid0`` / ``glob0`` (copied into ``units`` / ``grid`` / ``glob``; they may be the same arrays) with the
    engine's PRNG words ``words[8 k : 8 k + 4]`` and the gate's ``words[8 k + 4 : 8 k + 8]`` (flat int64). With
    ``episodes > 0`` the words are derived here first: episode k is episode ``k % episodes`` of the evaluation
    seeded ``eval_seeds[k // episodes]`` (:func:`evaluation_words_kernel`; ``values`` int64[2], ``seed_scratch``
    ``seedseq.new_scratch()``); else ``words`` holds them. Runs of ``share`` consecutive
    episodes share a Q-table: the first of each run starts from ``q0`` (episode 0 from whatever ``q`` holds if
    ``keep_first``), the others continue the table the one before ended with. Row k of ``out`` gets (f_base,
    total reward, length in cycles, winner, the component sums in ``COMPONENT_NAMES`` order). Scratch as
    :func:`play_episode`'s (``gate_rng`` int64[4])."""
    if episodes > 0:
        evaluation_words_kernel(eval_seeds, episodes, words, values, seed_scratch)
    for k in range(out.shape[0]):
        _copy_rows(units0, units)
        _copy_rows(grid0, grid)
        for f in range(glob0.shape[0]):
            glob[f] = glob0[f]
        for j in range(N_WORDS):
            glob[L.G_RNG + j] = words[WORDS * k + j]
            gate_rng[j] = words[WORDS * k + N_WORDS + j]
        if k % share == 0 and not (k == 0 and keep_first):
            for s in range(q.shape[0]):
                for a in range(q.shape[1]):
                    q[s, a] = q0[s, a]
        f_base, total, length, won = play_episode(units, grid, glob, utt, pa, events, opponent, max_cycles, agents,
                                                  weights, tree, p, gate_rng, q, totals, work, ctxs, ctx, rewards,
                                                  hp, waiting, comps, no_log)
        out[k, R_F_BASE] = f_base
        out[k, R_TOTAL] = total
        out[k, R_LENGTH] = length
        out[k, R_WINNER] = won
        for c in range(N_COMPONENTS):
            out[k, R_COMPONENTS + c] = totals[c]


def episode_rng(seed: int) -> tuple[np.random.Generator, int]:
    """(the env's ``gymnasium.utils.seeding.np_random(seed)`` generator, the engine seed it draws first with
    ``integers(2**63 - 1)``); a random start is drawn from the generator after that (``Scenario.jittered``)."""
    np_random, _ = seeding.np_random(seed)
    return np_random, int(np_random.integers(2**63 - 1))


def episode_words(engine_seed: int, seed: int) -> np.ndarray:
    """int64[8], the PRNG words of the episode an env reset with ``seed`` plays: ``seed_words(engine_seed)``
    (:func:`episode_rng`'s engine seed), then the gate's ``seed_words([seed, 1])`` (``BTController.play``'s)."""
    return np.concatenate([seed_words(engine_seed), seed_words([seed, 1])])


def _compiled_seeds(seeds: Sequence[int]) -> bool:
    """Whether the seeding kernels take every seed (``seedseq.kernel_int``: the seeds ``derive_seed`` gives)."""
    return all(kernel_int(s) for s in seeds)


def episodes_words(seeds: Sequence[int]) -> np.ndarray:
    """int64[8 len(seeds)], flat: the :func:`episode_words` of episodes without a random start, one after the
    other, in one compiled call when every seed is an int in [0, 2**63) (the seeds ``derive_seed`` gives), else
    one by one through numpy (the same words, numpy's errors)."""
    words = np.empty(len(seeds) * WORDS, dtype=np.int64)
    if _compiled_seeds(seeds):
        episode_words_kernel(np.array(seeds, dtype=np.int64), words, np.empty(2, dtype=np.int64), new_scratch())
    else:
        for k, seed in enumerate(seeds):
            words[WORDS * k:WORDS * (k + 1)] = episode_words(episode_rng(seed)[1], seed)
    return words


def evaluation_seeds(eval_seeds: Sequence[int], episodes: int) -> list[int]:
    """The reset seeds of ``episodes`` episodes of each evaluation seed: ``derive_seed(s, i)``, evaluation by
    evaluation (``bt_gp.evaluate_tree``'s episodes)."""
    return [derive_seed(s, i) for s in eval_seeds for i in range(episodes)]


class FusedEvaluator:
    """Plays BT episodes with :func:`play_episodes` for one env configuration (the keywords of
    ``microrts_env.parallel_env``: scenario, opponent (a scripted name), max_cycles, reward_weights,
    random_start, start_jitter, partial_obs)."""

    def __init__(self, env_kwargs: dict[str, Any]) -> None:
        kw = dict(env_kwargs)
        self.scenario = Scenario.load(kw.pop("scenario", None))
        self.opponent = policy_id(kw.pop("opponent", "rush"))
        if L.POLICY_NAMES[self.opponent] not in L.SCRIPTED_POLICIES:
            raise ValueError(f"the fused path needs a scripted opponent ({', '.join(L.SCRIPTED_POLICIES)})")
        self.max_cycles = int(kw.pop("max_cycles", 3000))
        self.random_start = bool(kw.pop("random_start", False))
        self.start_jitter = int(kw.pop("start_jitter", 2))
        self.fog = bool(kw.pop("partial_obs", False))
        weights = dict(DEFAULT_REWARD_WEIGHTS)
        weights.update(kw.pop("reward_weights", None) or {})
        if kw:
            raise ValueError(f"the fused path does not support {sorted(kw)}")
        self.weights = np.array([weights[k] for k in COMPONENT_NAMES], dtype=np.float64)
        self.state = GameState.from_scenario(self.scenario, fog=self.fog)
        units = self.state.units
        self.agents = np.array([i for i, u in enumerate(self.scenario.units)
                                if u.player == 0 and self.state.utt[units[i, L.U_TYPE], L.T_CAN_MOVE]],
                               dtype=np.int64)
        self.q = np.zeros((N_STATES, N_KEYS), dtype=np.float64)
        self._zeros = np.zeros((N_STATES, N_KEYS), dtype=np.float64)
        self._no_seeds = np.zeros(0, dtype=np.int64)
        self._values = np.zeros(2, dtype=np.int64)
        self._seed_scratch = new_scratch()
        n_units, n_agents = len(self.scenario.units), len(self.agents)
        self._scratch = (np.zeros(N_WORDS, dtype=np.int64),
                         np.zeros(N_COMPONENTS, dtype=np.float64),
                         np.zeros((n_agents, W_FIELDS), dtype=np.int64),
                         np.zeros((n_agents, N_CONTEXT), dtype=np.int64),
                         np.zeros(N_CONTEXT, dtype=np.int64),
                         np.zeros(n_agents, dtype=np.float64),
                         np.zeros(n_units, dtype=np.int64),
                         np.zeros(n_units, dtype=np.int64),
                         np.zeros((n_units, N_COMPONENTS), dtype=np.float64),
                         np.zeros((0, LOG_FIELDS), dtype=np.float64))

    def play_many(self, tree: str | Sequence[int] | np.ndarray, gate: GateConfig, seeds: Sequence[int],
                  q0: np.ndarray | None = None, carry_q: bool = False, continue_q: bool = False) -> np.ndarray:
        """Episodes of ``tree`` (a BT string, its node codes, or ``nodes.compile_tree``'s array), episode k seeded
        as ``BTController.play(env, seeds[k])`` seeds it (so the results are the same), in one compiled call
        (one per episode with ``random_start``, whose start is drawn in Python). Each episode starts from the
        Q-table ``q0`` ([N_STATES, N_KEYS]; zeros if None), except that with ``carry_q`` episodes after the first
        continue the table the one before ended with, and with ``continue_q`` the first continues ``self.q``;
        ``self.q`` holds the table the last one ended with. Returns float64[len(seeds), R_FIELDS]: f_base, total
        reward, length (cycles), winner (-1 draw), then the reward components in ``COMPONENT_NAMES`` order."""
        words = None if self.random_start else episodes_words(seeds)
        return self._run(tree, gate, seeds, words, max(len(seeds), 1) if carry_q else 1, continue_q, q0)

    def play_evaluations(self, tree: str | Sequence[int] | np.ndarray, gate: GateConfig,
                         eval_seeds: Sequence[int], episodes: int, q0: np.ndarray | None = None,
                         carry_q: bool = False) -> np.ndarray:
        """The ``episodes`` episodes of each evaluation seed ``s`` (reset with ``derive_seed(s, i)``, as
        ``bt_gp.evaluate_tree(tree, config, s)`` plays them), seeds derived in the compiled call that plays them:
        :meth:`play_many`'s rows, evaluation by evaluation. Each evaluation starts from ``q0`` (zeros if None); with
        ``carry_q`` its later episodes continue its table."""
        share = episodes if carry_q else 1
        if self.random_start or not _compiled_seeds(eval_seeds):
            seeds = evaluation_seeds(eval_seeds, episodes)
            return self._run(tree, gate, seeds, None if self.random_start else episodes_words(seeds), share, False,
                             q0)
        n = len(eval_seeds) * episodes
        return self._run(tree, gate, range(n), np.empty(n * WORDS, dtype=np.int64), share, False, q0,
                         np.array(eval_seeds, dtype=np.int64), episodes)

    def _run(self, tree: str | Sequence[int] | np.ndarray, gate: GateConfig, seeds: Sequence[int],
             words: np.ndarray | None, share: int, keep_first: bool, q0: np.ndarray | None,
             eval_seeds: np.ndarray | None = None, episodes: int = 0) -> np.ndarray:
        """The episodes of ``seeds`` (their flat ``words``, or with ``episodes`` the evaluation seeds to derive them
        from, :func:`play_episodes`; None: random starts, drawn here per seed), Q-tables shared by runs of
        ``share`` episodes."""
        compiled = tree if isinstance(tree, np.ndarray) else compile_tree(tree)
        start = self._zeros if q0 is None else q0
        params = gate.params()
        out = np.empty((len(seeds), R_FIELDS), dtype=np.float64)
        if words is not None:
            units0, grid0, glob0 = self.state.initial
            self._play(units0, grid0, glob0, self.state, compiled, params, words, share, keep_first, start, out,
                       self._no_seeds if eval_seeds is None else eval_seeds, episodes)
            return out
        for k, seed in enumerate(seeds):
            np_random, engine_seed = episode_rng(seed)
            state = GameState.from_scenario(self.scenario.jittered(np_random, self.start_jitter), seed=engine_seed,
                                            fog=self.fog)
            self._play(state.units, state.grid, state.glob, state, compiled, params, episode_words(engine_seed, seed),
                       1, keep_first or k % share != 0, start, out[k:k + 1], self._no_seeds, 0)
        return out

    def _play(self, units0: np.ndarray, grid0: np.ndarray, glob0: np.ndarray, state: GameState,
              compiled: np.ndarray, params: np.ndarray, words: np.ndarray, share: int, keep_first: bool,
              q0: np.ndarray, out: np.ndarray, eval_seeds: np.ndarray, episodes: int) -> None:
        s = state
        play_episodes(units0, grid0, glob0, s.units, s.grid, s.glob, s.utt, s.pa, s.events, self.opponent,
                      self.max_cycles, self.agents, self.weights, compiled, params, words, eval_seeds, episodes, share,
                      keep_first, q0, self.q, out, self._values, self._seed_scratch, *self._scratch)

    def play(self, tree: str | Sequence[int] | np.ndarray, gate: GateConfig, seed: int,
             reset_q: bool = True, q0: np.ndarray | None = None) -> EpisodeResult:
        """One episode of ``tree``, seeded as ``BTController.play(env, seed)`` seeds it (so the results are the
        same). With ``reset_q`` the episode starts from the Q-table ``q0`` ([N_STATES, N_KEYS]; zeros if None),
        else from the table the previous episode ended with; ``self.q`` holds the table this one ended with."""
        return episode_result(self.play_many(tree, gate, [seed], q0, continue_q=not reset_q)[0])


def episode_result(row: np.ndarray) -> EpisodeResult:
    """The :class:`EpisodeResult` of one row of :meth:`FusedEvaluator.play_many`."""
    f_base, total, length, won, *components = row.tolist()
    return EpisodeResult(f_base, total, dict(zip(COMPONENT_NAMES, components)), int(length), int(won))
