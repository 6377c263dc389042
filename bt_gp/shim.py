"""The Baldwinian shim: plays one BT per Blue agent through ``microrts_env.parallel_env`` with a per-episode
Q-table gate, and returns the episode's fitness ingredients.

Per tick, in this order: every idle unit ticks the BT (gated by Algorithm 1 when the gate is on), the order it
issues (if any) is sent as the agent's tactical action, and the keys the tick credits (``GateConfig.credit``)
become the unit's keys; the env advances one cycle; then every Blue unit's Q-values of its previous state and
keys are updated with the reward it just received (TD(0); terminal, without bootstrap, when it died or the game
ended). The Q-table is shared by the team and zeroed at every episode start (Baldwinian)
unless ``carry_q`` keeps it across the episodes of one evaluation, or an episode is given a start table ``q0``
(``inherit_q``, the Lamarckian arm: the evolution loop passes an offspring its first parent's final table).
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

from .gate import (CX_IDLE, CX_STATE, LOG_FIELDS, N_CONTEXT, N_KEYS, N_STATES, GateConfig, context_from_features,
                   td_update_keys, tick)
from .nodes import compile_tree
from .results import EpisodeResult


@dataclass
class BTController:
    """Ticks one compiled BT for every Blue agent of a parallel env, with the gate's Q-table."""

    tree: str
    gate: GateConfig = field(default_factory=GateConfig)

    def __post_init__(self) -> None:
        self.compiled = compile_tree(self.tree)
        self.q = np.zeros((N_STATES, N_KEYS), dtype=np.float64)
        self._params = self.gate.params()
        self._ctx = np.zeros(N_CONTEXT, dtype=np.int64)
        self._log = np.zeros((2 * self.compiled.shape[1], LOG_FIELDS), dtype=np.float64)

    def reset(self, q0: np.ndarray | None = None) -> None:
        """Set the Q-table to ``q0`` (a [N_STATES, N_KEYS] table) if given, else zero it (Baldwinian: nothing
        learned is kept) unless ``carry_q``."""
        if q0 is not None:
            self.q[:] = q0
        elif not self.gate.carry_q:
            self.q[:] = 0.0

    def play(self, env: Any, seed: int, observer: Callable[[Any], None] | None = None,
             decisions: Callable[[str, np.ndarray], None] | None = None,
             q0: np.ndarray | None = None) -> EpisodeResult:
        """One episode on ``env`` (a ``microrts_env`` parallel env) reset with ``seed``; the gate's draws come
        from a PRNG seeded with ``[seed, 1]`` (``microrts_env.engine.prng.seed_words``). ``observer(env)`` is called
        after the reset and every step; ``decisions(agent, rows)`` after every tick of the tree, with the tick's
        decision log (``gate.tick``: one row per node visited and per gate judgement, ``gate.LOG_FIELDS`` columns).
        The episode starts from the Q-table ``q0`` if given (:meth:`reset`); ``self.q`` holds the table it ended
        with."""
        self.reset(q0)
        rng = seed_words([seed, 1])
        w, h = env.scenario.width, env.scenario.height
        g = self.gate
        ctx = self._ctx
        obs, _ = env.reset(seed=seed)
        if observer:
            observer(env)
        prev_state: dict[str, int] = {}
        prev_keys: dict[str, int] = dict.fromkeys(env.possible_agents, 0)  # credit masks (gate.tick)
        totals = np.zeros(len(COMPONENT_NAMES))
        phi_first, phi = None, 0.0  # the state terms' potential of the first scored tick and of the latest
        infos: dict[str, Any] = {}
        while env.agents:
            actions = {}
            for agent in env.agents:
                context_from_features(obs[agent]["observation"], w, h, ctx)
                if ctx[CX_IDLE] == 1:
                    action, mask, n_log = tick(self.compiled, ctx, self.q, self._params, rng, self._log)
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
                    if not terminal:
                        context_from_features(obs[agent]["observation"], w, h, ctx)
                        s_now = int(ctx[CX_STATE])
                    td_update_keys(self.q, prev_state[agent], prev_keys[agent], r, s_now, g.alpha, g.gamma,
                                   terminal)
        ep = next(iter(infos.values()))["game"]
        f_base = (ep["hp"][0] - ep["hp"][1]) + (ep["damage_dealt"][0] - ep["damage_dealt"][1])
        # info["game"] codes the winner as its player + WINNER_BLUE (WINNER_DRAW a draw); EpisodeResult as the engine
        winner = -1 if ep["winner"] == microrts_env.WINNER_DRAW else ep["winner"] - microrts_env.WINNER_BLUE
        sums = totals.tolist()
        return EpisodeResult(float(f_base), float(sum(sums)), dict(zip(COMPONENT_NAMES, sums, strict=True)),
                             int(ep["cycle"]), winner, 0.0 if phi_first is None else phi - phi_first)


_ENVS: dict[EpisodeSpec, TacticalParallelEnv] = {}


def make_env(spec: EpisodeSpec) -> TacticalParallelEnv:
    """A cached parallel env per episode spec (built once per process, reset per episode)."""
    env = _ENVS.get(spec)
    if env is None:
        env = _ENVS[spec] = microrts_env.parallel_env(episode_spec=spec)
    return env
