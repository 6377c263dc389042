"""The Baldwinian shim: plays one BT per Blue agent through ``microrts_env.parallel_env`` with a per-episode
gate, and returns the episode's fitness ingredients.

Per tick, in this order: every idle unit ticks the BT (gated by Algorithm 1 when the gate is on, on the values its
learner gives for the unit's observation), the order it issues (if any) is sent as the agent's tactical action, and
the keys the tick credits (``GateConfig.credit``) become the unit's keys; the env advances one cycle; then every
Blue unit's learner update runs on the reward it just received, from its previous observation and keys (TD(0);
terminal, without bootstrap, when it died or the game ended). The learner (``bt_gp.gate.learner``: the Q-table,
or a learned gate's networks) is shared by the team and starts afresh at every episode (Baldwinian: a zero table,
or weights drawn from the episode's gate stream) unless ``carry_q`` keeps it across the episodes of one
evaluation, or an episode is given start values ``q0`` (``inherit_q``, the Lamarckian arm: the evolution loop
passes an offspring its first parent's final table or weights).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import microrts_env
from microrts_env import EpisodeSpec, TacticalParallelEnv
from microrts_env.engine.prng import seed_words
from microrts_env.envs.infos import REWARD_KEYS, game_of, reward_terms
from microrts_env.envs.rewards import COMPONENT_NAMES, game_f_base, potential

from ..gate import (
    CX_IDLE,
    CX_STATE,
    LOG_FIELDS,
    N_CONTEXT,
    GateConfig,
    context_from_features,
    final_values,
    new_learner,
    set_start,
    tick,
)
from ..gate.learner import gather, learn, network_values, start_episode, table_kind, table_row
from ..trees.nodes import HARVEST, compile_tree
from .results import EpisodeResult


@dataclass
class BTController:
    """Ticks one compiled BT for every Blue agent of a parallel env, with the gate's learner (``self.q`` is the
    tabular gate's Q-table, :attr:`weights` what the last episode ended with, for any kind)."""

    tree: str
    gate: GateConfig = field(default_factory=GateConfig)

    def __post_init__(self) -> None:
        self.compiled = compile_tree(self.tree)
        if self.compiled[0].max() >= HARVEST:
            raise ValueError(
                f"{self.tree!r} has full-game terminals, which the tactical env cannot play (bt_gp.fullgame)"
            )
        self.learner = new_learner(self.gate)
        self.q = self.learner.table
        self._params = self.gate.params()
        self._ctx = np.zeros(N_CONTEXT, dtype=np.int64)
        self._log = np.zeros((2 * self.compiled.shape[1], LOG_FIELDS), dtype=np.float64)
        self._played = False

    @property
    def weights(self) -> np.ndarray:
        """What the gate ended its last episode with, flat (``gate.final_values``)."""
        return final_values(self.learner)

    def play(
        self,
        env: Any,
        seed: int,
        observer: Callable[[Any], None] | None = None,
        decisions: Callable[[str, np.ndarray], None] | None = None,
        q0: np.ndarray | None = None,
        carry_q: bool | None = None,
    ) -> EpisodeResult:
        """One episode on ``env`` (a ``microrts_env`` parallel env) reset with ``seed``; the gate's draws come
        from a PRNG seeded with ``[seed, 1]`` (``microrts_env.engine.prng.seed_words``), a learned gate's start
        weights first. ``observer(env)`` is called after the reset and every step; ``decisions(agent, rows)``
        after every tick of the tree, with the tick's decision log (``gate.tick``: one row per node visited and
        per gate judgement, ``gate.LOG_FIELDS`` columns). With ``carry_q`` the episode continues what the gate
        ended the last one with (default: with ``carry_q``, after the first episode); else it starts from ``q0``
        (``gate.n_weights()`` values) if given, or afresh (a zero table; weights drawn from the gate stream). An
        oracle gate (``rl.oracle_veto``) starts from ``gate.oracle_table`` of the layout the env drew
        (``env.scenario_index``)."""
        carry_q = self.gate.carry_q and self._played if carry_q is None else carry_q
        rng = self.begin(seed, q0, carry_q)
        obs, _ = env.reset(seed=seed)
        if self.gate.oracle_veto:  # the tabular gate's episode start draws nothing: it can be made again
            set_start(self.learner, self.gate.oracle_table(env.scenario_index))
            start_episode(self.learner, rng, True, False)
        if observer:
            observer(env)
        learned = not table_kind(self.learner.kind)
        memory = _Memory(learned, env.scenario.width, env.scenario.height, dict.fromkeys(env.possible_agents, 0))
        totals = np.zeros(len(COMPONENT_NAMES))
        phi_first, phi = None, 0.0  # the state terms' potential of the first scored tick and of the latest
        infos: dict[str, Any] = {}
        while env.agents:
            actions = self._tick_agents(env, obs, rng, memory, decisions)
            obs, rewards, terminations, _, infos = env.step(actions)
            if observer:
                observer(env)
            phi = 0.0
            for agent in rewards:
                phi += potential(reward_terms(infos[agent]))
            if phi_first is None:
                phi_first = phi
            for agent in rewards:
                totals += [infos[agent][key] for key in REWARD_KEYS]
            if self.gate.enabled:
                self._learn_step(env, obs, rewards, terminations, rng, memory)
        return _result(game_of(next(iter(infos.values()))), totals, 0.0 if phi_first is None else phi - phi_first)

    def begin(self, seed: int, q0: np.ndarray | None = None, carry_q: bool = False, stream: int = 1) -> np.ndarray:
        """Start the gate's episode reset with ``seed``: its PRNG words ``seed_words([seed, stream])`` (returned),
        and its values continued (``carry_q``) or started from ``q0`` or afresh, as :meth:`play` says."""
        self._played = True
        rng = seed_words([seed, stream])
        if not carry_q:
            set_start(self.learner, q0)
        start_episode(self.learner, rng, not carry_q, q0 is None)
        return rng

    def _tick_agents(
        self,
        env: Any,
        obs: dict[str, Any],
        rng: np.ndarray,
        memory: _Memory,
        decisions: Callable[[str, np.ndarray], None] | None,
        agents: list[str] | None = None,
    ) -> dict[str, int]:
        """Every live agent (of ``agents``, default all) whose unit is idle ticks the tree; returns their actions.
        ``memory`` gets every agent's state (and a learned gate's inputs) and the keys its tick credits, for the TD
        updates after the step."""
        learner, ctx = self.learner, self._ctx
        learned, w, h = memory.learned, memory.width, memory.height
        actions = {}
        for agent in env.agents if agents is None else agents:
            features = obs[agent]["observation"]
            context_from_features(features, w, h, ctx)
            memory.prev_obs[agent] = features.reshape(1, -1)
            if ctx[CX_IDLE] == 1:
                if learned and self.gate.enabled:
                    gather(learner, memory.prev_obs[agent], 0, 0)
                    network_values(learner)
                values, row = (learner.out, 0) if learned else (learner.table, table_row(self._params, ctx[CX_STATE]))
                action, mask, n_log = tick(self.compiled, ctx, values, row, self._params, rng, self._log)
                memory.prev_keys[agent] = int(mask)
                if action >= 0:
                    actions[agent] = int(action)
                if decisions:
                    decisions(agent, self._log[:n_log].copy())
            memory.prev_state[agent] = int(ctx[CX_STATE])
        return actions

    def _learn_step(
        self,
        env: Any,
        obs: dict[str, Any],
        rewards: dict[str, float],
        terminations: dict[str, bool],
        rng: np.ndarray,
        memory: _Memory,
    ) -> None:
        """The TD updates after a step: every rewarded agent whose last tick credited some key learns from its
        reward (terminal, without bootstrap, when its unit died or the game is over)."""
        learner, ctx = self.learner, self._ctx
        learned, w, h = memory.learned, memory.width, memory.height
        net = learner if learned else None  # learn's tabular update for None
        for agent, r in rewards.items():
            if not memory.prev_keys[agent]:
                continue
            terminal = bool(terminations[agent])  # died, or the game is over: nothing to bootstrap from
            s_now = 0
            if learned:
                gather(learner, memory.prev_obs[agent], 0, 0)
            if not terminal:
                features = obs[agent]["observation"]
                if learned:
                    gather(learner, features.reshape(1, -1), 0, 1)
                else:
                    context_from_features(features, w, h, ctx)
                    s_now = int(ctx[CX_STATE])
            keys = memory.prev_keys[agent]
            learn(learner.table, net, self._params, memory.prev_state[agent], keys, r, s_now, terminal, rng)


@dataclass
class _Memory:
    """What :meth:`BTController.play` keeps through an episode: the gate's kind and the board's size, and each
    agent's last decision for the TD update after the step."""

    learned: bool
    """The gate is a learned one (not the tabular gate)."""
    width: int
    """The board's width."""
    height: int
    """The board's height."""
    prev_keys: dict[str, int]
    """The keys its last tick credited (``gate.tick``'s mask)."""
    prev_state: dict[str, int] = field(default_factory=dict)
    """Its gate state at the decision."""
    prev_obs: dict[str, np.ndarray] = field(default_factory=dict)
    """A learned gate's inputs: its observation as ``[1, N_FEATURES]``."""


def _result(game: dict[str, Any], totals: np.ndarray, potential_change: float) -> EpisodeResult:
    """The :class:`EpisodeResult` of an episode that ended with the game tallies ``game`` (``infos.game_of``) and
    component sums ``totals``."""
    # the infos code the winner as its player + WINNER_BLUE (WINNER_DRAW a draw); EpisodeResult as the engine
    winner = -1 if game["winner"] == microrts_env.WINNER_DRAW else game["winner"] - microrts_env.WINNER_BLUE
    sums = totals.tolist()
    return EpisodeResult(
        game_f_base(game),
        float(sum(sums)),
        dict(zip(COMPONENT_NAMES, sums, strict=True)),
        int(game["cycle"]),
        winner,
        potential_change,
    )


_ENVS: dict[EpisodeSpec, TacticalParallelEnv] = {}


def make_env(spec: EpisodeSpec) -> TacticalParallelEnv:
    """A cached parallel env per episode spec (built once per process, reset per episode)."""
    env = _ENVS.get(spec)
    if env is None:
        env = _ENVS[spec] = microrts_env.parallel_env(episode_spec=spec)
    return env
