"""The full game in self-play as a PettingZoo ``ParallelEnv``: ``player_0`` and ``player_1`` of one game, each
with the observation, action space and mask 0.4.3's self-play envs give (docs/gridnet.md), on the kernels of
:class:`~microrts_env.gridnet.MicroRTSGridModeVecEnv`.

```python
from microrts_env.gridnet import parallel_env

env = parallel_env(map="maps/8x8/basesWorkers8x8.xml")
observations, infos = env.reset(seed=0)
flat = env.action_mask("player_0")  # bool (8*8*78,); infos["player_0"]["action_mask"] is it split per component
```
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from ..envs import render as viewer
from .core import GridCore, checked_render_mode
from .gym_env import DEFAULT_MAP, _spaces
from .kernels import ACTION_NVEC

AGENTS = ("player_0", "player_1")


class GridnetParallelEnv(ParallelEnv[str, np.ndarray, np.ndarray]):
    """MicroRTS's full game between two learning players, ``player_0`` (MicroRTS's player 0) and ``player_1``.

    Each agent has the spaces of ``MicroRTS/Gridnet-v0`` (:class:`~microrts_env.gridnet.gym_env.GridnetEnv`): the
    observation ``Box(0, 1, (height, width, 27), int32)`` with its own units as owner 1 (player 1's board is not
    rotated, as in 0.4.3's self-play), one ``MultiDiscrete([6, 4, 4, 4, 4, 7, 49] * height * width)`` action,
    its mask in ``infos[agent]["action_mask"]`` as ``MultiDiscrete.sample(mask=...)`` takes it (a tuple of int8
    arrays, one per action component: PettingZoo's convention, which its API tests sample with) and flat, bool
    ``(height * width * 78,)`` for MaskablePPO-style policies, from :meth:`action_mask`; its raw rewards in
    ``infos[agent]["raw_rewards"]`` and its reward ``raw_rewards @ reward_weight``. A step is one cycle: player 0's
    orders are issued before player 1 decides, as 0.4.3's ``JNIGridnetClientSelfPlay`` does. Both agents are
    terminated at game over and truncated after ``max_steps`` steps; a missing agent's action is no order.
    ``reset(seed=s)`` seeds the game's generators.

    Arguments: ``map`` (a packaged map or a map file, default 0.4.3's), ``max_steps`` (2000), ``reward_weight``
    (six floats), ``render_mode`` (``"human"``, ``"ansi"``, ``"rgb_array"``).
    """

    metadata: dict[str, Any] = {  # noqa: RUF012 - a plain class dict, as PettingZoo types it
        "render_modes": ["human", "ansi", "rgb_array"],
        "name": "microrts_gridnet_v0",
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        map: str = DEFAULT_MAP,
        max_steps: int = 2000,
        reward_weight: np.ndarray | None = None,
        render_mode: str | None = None,
    ) -> None:
        checked_render_mode(render_mode, self.metadata["render_modes"])
        self._core = GridCore(2, [], map, max_steps, reward_weight)
        self.map, self.max_steps, self.render_mode = map, max_steps, render_mode
        self.reward_weight = self._core.vec.reward_weight
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        observation, action = _spaces(self._core)
        self._observation_spaces = dict.fromkeys(self.possible_agents, observation)
        self._action_spaces = {a: spaces.MultiDiscrete(action.nvec) for a in self.possible_agents}
        self._cells = self._core.height * self._core.width
        self._splits = np.cumsum(action.nvec)[:-1]  # the mask's components, as MultiDiscrete.sample(mask=) takes it

    def observation_space(self, agent: str) -> spaces.Box:
        """The (cached) observation space of ``agent``."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.MultiDiscrete:
        """The (cached) action space of ``agent``."""
        return self._action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """The map at time 0 (``seed`` seeds the game's generators; None lets them go on)."""
        self._core.reset([seed])
        self.agents = list(self.possible_agents)
        if self.render_mode == "human":
            self.render()
        return self._observations(), self._infos(with_rewards=False)

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool], dict[str, dict[str, Any]]]:
        """One game cycle on the agents' actions (``height * width * 7`` integers each)."""
        if not self.agents:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions must be a dict of agent name -> action, got {type(actions).__name__}")
        per_agent = np.zeros((len(AGENTS), self._cells, len(ACTION_NVEC)), dtype=np.int64)
        for agent, action in actions.items():
            if agent not in self.possible_agents:
                raise ValueError(f"unknown agent {agent!r}; agents are {self.possible_agents}")
            a = np.asarray(action)
            if a.size != per_agent[0].size or a.dtype.kind not in "iu":
                raise ValueError(
                    f"action of {agent!r} must be {per_agent[0].size} integers (MultiDiscrete), got {a.dtype} {a.shape}"
                )
            per_agent[AGENTS.index(agent)] = a.reshape(per_agent[0].shape)
        core = self._core
        core.step(per_agent)
        rewards = core.rewards().tolist()
        terminated, truncated = core.terminations().tolist(), core.truncations().tolist()
        observations, infos = self._observations(), self._infos(with_rewards=True)
        done = dict(zip(AGENTS, (t or u for t, u in zip(terminated, truncated, strict=True)), strict=True))
        result = (
            observations,
            dict(zip(AGENTS, rewards, strict=True)),
            dict(zip(AGENTS, terminated, strict=True)),
            dict(zip(AGENTS, truncated, strict=True)),
            infos,
        )
        self.agents = [a for a in self.agents if not done[a]]
        if self.render_mode == "human":
            self.render()
        return result

    def action_mask(self, agent: str) -> np.ndarray:
        """bool ``(height * width * 78,)``: ``agent``'s legal action types and parameters per cell now (its info's
        ``action_mask`` concatenated)."""
        if agent not in self.possible_agents:
            raise ValueError(f"unknown agent {agent!r}; agents are {self.possible_agents}")
        return self._core.action_masks()[AGENTS.index(agent)]

    def _observations(self) -> dict[str, np.ndarray]:
        obs = self._core.observations()
        return {a: obs[k] for k, a in enumerate(AGENTS)}

    def _infos(self, with_rewards: bool) -> dict[str, dict[str, Any]]:
        masks, raw = self._core.action_masks().astype(np.int8), self._core.raw_rewards()
        infos: dict[str, dict[str, Any]] = {}
        for k, a in enumerate(AGENTS):
            infos[a] = {
                "action_mask": tuple(np.split(masks[k], self._splits)),
                "raw_rewards": raw[k] if with_rewards else np.zeros_like(raw[k]),
            }
        return infos

    def render(self) -> str | np.ndarray | None:
        """``ansi``: the board as text; ``rgb_array``: an RGB frame; ``human``: prints the text board."""
        if self.render_mode is None:
            return None
        return viewer.render(self._core.vec.state(0), self.render_mode)

    def state(self) -> np.ndarray:
        """A global view: player 0's observation planes."""
        return self._core.observations()[0]

    def close(self) -> None:
        """Nothing to release."""
