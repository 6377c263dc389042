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
from microrts_env.envs.rewards import COMPONENT_NAMES

from .gate import (
    CX_IDLE,
    CX_STATE,
    K_TABULAR,
    LOG_FIELDS,
    N_CONTEXT,
    GateConfig,
    context_from_features,
    final_values,
    new_learner,
    set_start,
    tick,
)
from .gate.learner import gather, learn, network_values, start_episode
from .nodes import compile_tree
from .results import EpisodeResult


@dataclass
class BTController:
    """Ticks one compiled BT for every Blue agent of a parallel env, with the gate's learner (``self.q`` is the
    tabular gate's Q-table, :attr:`weights` what the last episode ended with, for any kind)."""

    tree: str
    gate: GateConfig = field(default_factory=GateConfig)

    def __post_init__(self) -> None:
        self.compiled = compile_tree(self.tree)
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
        keep: bool | None = None,
    ) -> EpisodeResult:
        """One episode on ``env`` (a ``microrts_env`` parallel env) reset with ``seed``; the gate's draws come
        from a PRNG seeded with ``[seed, 1]`` (``microrts_env.engine.prng.seed_words``), a learned gate's start
        weights first. ``observer(env)`` is called after the reset and every step; ``decisions(agent, rows)``
        after every tick of the tree, with the tick's decision log (``gate.tick``: one row per node visited and
        per gate judgement, ``gate.LOG_FIELDS`` columns). With ``keep`` the episode continues what the gate
        ended the last one with (default: with ``carry_q``, after the first episode); else it starts from ``q0``
        (``gate.n_weights()`` values) if given, or afresh (a zero table; weights drawn from the gate stream)."""
        keep = self.gate.carry_q and self._played if keep is None else keep
        self._played = True
        rng = seed_words([seed, 1])
        lr = self.learner
        if not keep:
            set_start(lr, q0)
        start_episode(lr, rng, not keep, q0 is None)
        learned = lr.kind != K_TABULAR
        net = lr if learned else None  # learn's tabular update for None
        w, h = env.scenario.width, env.scenario.height
        g = self.gate
        ctx = self._ctx
        obs, _ = env.reset(seed=seed)
        if observer:
            observer(env)
        prev_state: dict[str, int] = {}
        prev_obs: dict[str, np.ndarray] = {}  # a learned gate's inputs: each agent's observation as [1, N_FEATURES]
        prev_keys: dict[str, int] = dict.fromkeys(env.possible_agents, 0)  # credit masks (gate.tick)
        totals = np.zeros(len(COMPONENT_NAMES))
        phi_first, phi = None, 0.0  # the state terms' potential of the first scored tick and of the latest
        infos: dict[str, Any] = {}
        while env.agents:
            actions = {}
            for agent in env.agents:
                features = obs[agent]["observation"]
                context_from_features(features, w, h, ctx)
                prev_obs[agent] = features.reshape(1, -1)
                if ctx[CX_IDLE] == 1:
                    if learned and g.enabled:
                        gather(lr, prev_obs[agent], 0, 0)
                        network_values(lr)
                    values, row = (lr.out, 0) if learned else (lr.table, ctx[CX_STATE])
                    action, mask, n_log = tick(self.compiled, ctx, values, row, self._params, rng, self._log)
                    prev_keys[agent] = int(mask)
                    if action >= 0:
                        actions[agent] = int(action)
                    if decisions:
                        decisions(agent, self._log[:n_log].copy())
                prev_state[agent] = int(ctx[CX_STATE])
            obs, rewards, terminations, _, infos = env.step(actions)
            if observer:
                observer(env)
            phi = 0.0
            for agent in rewards:
                phi += infos[agent]["reward_components"]["spacing"] + infos[agent]["reward_components"]["formation"]
            if phi_first is None:
                phi_first = phi
            for agent, r in rewards.items():
                totals += [infos[agent]["reward_components"][c] for c in COMPONENT_NAMES]
                if g.enabled and prev_keys[agent]:
                    terminal = bool(terminations[agent])  # died, or the game is over: nothing to bootstrap from
                    s_now = 0
                    if learned:
                        gather(lr, prev_obs[agent], 0, 0)
                    if not terminal:
                        features = obs[agent]["observation"]
                        if learned:
                            gather(lr, features.reshape(1, -1), 0, 1)
                        else:
                            context_from_features(features, w, h, ctx)
                            s_now = int(ctx[CX_STATE])
                    learn(lr.table, net, self._params, prev_state[agent], prev_keys[agent], r, s_now, terminal, rng)
        ep = next(iter(infos.values()))["game"]
        f_base = (ep["hp"][0] - ep["hp"][1]) + (ep["damage_dealt"][0] - ep["damage_dealt"][1])
        # info["game"] codes the winner as its player + WINNER_BLUE (WINNER_DRAW a draw); EpisodeResult as the engine
        winner = -1 if ep["winner"] == microrts_env.WINNER_DRAW else ep["winner"] - microrts_env.WINNER_BLUE
        sums = totals.tolist()
        return EpisodeResult(
            float(f_base),
            float(sum(sums)),
            dict(zip(COMPONENT_NAMES, sums, strict=True)),
            int(ep["cycle"]),
            winner,
            0.0 if phi_first is None else phi - phi_first,
        )


_ENVS: dict[EpisodeSpec, TacticalParallelEnv] = {}


def make_env(spec: EpisodeSpec) -> TacticalParallelEnv:
    """A cached parallel env per episode spec (built once per process, reset per episode)."""
    env = _ENVS.get(spec)
    if env is None:
        env = _ENVS[spec] = microrts_env.parallel_env(episode_spec=spec)
    return env
