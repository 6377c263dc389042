"""A native PufferLib env of the batched tactical games (:func:`microrts_env.vector.puffer_env`; needs the
``puffer`` extra, ``pufferlib-core``).

One row per Blue unit of every game, as PufferLib's multi-agent Ocean envs: the compiled step writes the
observations straight into PufferLib's observation buffer, finished games are reset inside the same step, and the
env plugs into ``pufferlib.vector.make`` with the native backend (one process, all games) or Serial /
Multiprocessing (several such envs).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pufferlib
from gymnasium import spaces

from .actions import DEAD
from .batch import BatchCore, check_num_envs
from .core import feature_space, grid_space, n_actions, one_team
from .rewards import f_base
from .spec import resolve_spec
from .step import OBS_AGENT_GRIDS, OBS_FEATURES, TL_CYCLE, TL_DAMAGE, TL_HP, TL_WINNER, WINNER_BLUE


class TacticalPufferEnv(pufferlib.PufferEnv):
    """``num_envs`` tactical games as one native PufferLib env with ``num_envs * n_units`` agents (row
    ``i * n_units + k`` is agent k of game i).

    Buffers (PufferLib's, given as ``buf`` or allocated by ``PufferEnv``): ``observations`` float32 (the agent's 30
    features, or its board planes with ``obs_type="grid"``), ``actions`` (one ``Discrete(n_actions)`` action per row),
    ``rewards`` float32, ``terminals`` / ``truncations`` (a game's rows together, black death: a dead unit keeps its
    row), ``masks`` (the agent was alive when the step began, so its reward counts). :meth:`action_masks` gives the
    legal actions, bool ``(rows, n_actions)``. ``infos`` is a list with one dict per game that ended in the step:
    ``episode_return`` (its agents' summed rewards), ``episode_length`` (cycles), ``f_base``, ``win`` (1.0 Blue won).

    Arguments: ``num_envs`` games (>= 1), ``buf`` and ``seed`` (PufferLib's; game i of a reset with seed s is seeded
    with ``s + i``), and the :class:`~microrts_env.envs.spec.EpisodeSpec` fields or ``episode_spec``.
    """

    def __init__(
        self,
        num_envs: int = 1,
        buf: dict | None = None,
        seed: int | None = 0,
        *,
        episode_spec: Any = None,
        render_mode: str | None = None,
        **fields: Any,
    ) -> None:
        spec = one_team(resolve_spec(episode_spec, fields), type(self).__name__)
        n_games, n_agents = check_num_envs(num_envs), len(spec.agents())
        self.single_observation_space = grid_space(spec) if spec.obs_type == "grid" else feature_space(spec)
        self.single_action_space = spaces.Discrete(n_actions(spec))
        self.num_agents = n_games * n_agents
        self.render_mode = render_mode
        self.episode_spec = spec
        kind = OBS_AGENT_GRIDS if spec.obs_type == "grid" else OBS_FEATURES
        super().__init__(buf)
        self._core = BatchCore(spec, n_games, kind, team=False, same_step=True, time_limit=None, obs=self.observations)
        self._n_agents = n_agents
        self._seed = seed
        self._returns = np.zeros(self._core.num_envs)

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, list[dict[str, Any]]]:
        self._core.reset(self._seed if seed is None else seed)
        self._seed = None  # later resets go on with each game's generator
        self.rewards[:] = 0.0
        self.terminals[:] = False
        self.truncations[:] = False
        self.masks[:] = True
        self._returns[:] = 0.0
        return self.observations, []

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[dict]]:
        a = np.asarray(actions).reshape(self._core.num_envs, self._n_agents)
        if a.dtype.kind not in "iu" or a.min() < 0 or a.max() >= self.single_action_space.n:
            raise ValueError(f"actions must be integers in 0..{self.single_action_space.n - 1}")
        self._core.step(a)
        o, final = self._core.out, self._core.final
        np.copyto(self.rewards, o.rewards.reshape(-1))
        np.copyto(self.terminals, np.repeat(o.terminations, self._n_agents))
        np.copyto(self.truncations, np.repeat(o.truncations, self._n_agents))
        ended = o.terminations | o.truncations
        # an agent's reward counts while its unit was alive when the step began (for games that just ended and
        # were reset, the results of their last step are in final)
        results = np.where(ended[:, None], final.results, o.results)
        np.copyto(self.masks, (results != DEAD).reshape(-1))
        self._returns += o.team_rewards
        infos = []
        for i in np.flatnonzero(ended):
            t = final.tallies[i]
            infos.append(
                {
                    "episode_return": float(self._returns[i]),
                    "episode_length": int(t[TL_CYCLE]),
                    "f_base": float(f_base(t[TL_HP], t[TL_HP + 1], t[TL_DAMAGE], t[TL_DAMAGE + 1])),
                    "win": float(t[TL_WINNER] == WINNER_BLUE),
                }
            )
            self._returns[i] = 0.0
        return self.observations, self.rewards, self.terminals, self.truncations, infos

    def action_masks(self) -> np.ndarray:
        """The legal actions of every row now, bool ``(rows, n_actions)``."""
        return self._core.out.masks.reshape(self.num_agents, -1).astype(bool)

    def close(self) -> None:
        self._core = None  # type: ignore[assignment]
