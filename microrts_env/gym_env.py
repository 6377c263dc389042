"""``MicroRTS/Tactical-v0``: the tactical scenario as a single-agent Gymnasium env controlling all Blue units."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .parallel import TacticalParallelEnv


class TacticalEnv(gym.Env):
    """All Blue units of the tactical scenario driven by one agent.

    ## Description
    The same game as :class:`~microrts_env.parallel.TacticalParallelEnv` (see its docstring for the dynamics,
    actions, features and reward terms), seen by one controller.

    ## Action Space
    ``MultiDiscrete([n_actions] * n_units)``: one action per Blue unit in ``possible_agents`` order (for the default
    scenario ``[heavy_0, ranged_0]``); actions for dead or busy units are ignored.

    ## Observation Space
    ``Dict(observation=Box((n_units, 30), float32), action_mask=Box(0, 1, (n_units, n_actions), int8))`` (with
    ``obs_type="grid"`` the observation is the ``(H, W, 22)`` board planes, own cells of all units marked); rows
    of dead units are zero.

    ## Rewards
    The team reward: the sum over Blue units of their Table 2 rewards. ``info["reward_components"]`` maps each
    agent to its weighted terms; ``info["episode"]`` holds the tallies (cycle, hp, damage_dealt, kills, winner).

    ## Starting State
    As the parallel env (optionally jittered start positions drawn from the reset seed).

    ## Episode End
    Terminated at game over or when every Blue unit is dead; truncated at ``max_cycles``.

    ## Arguments
    Every keyword of :class:`~microrts_env.parallel.TacticalParallelEnv`.

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 10}

    def __init__(self, **kwargs: Any) -> None:
        self.par = TacticalParallelEnv(**kwargs)
        self.render_mode = self.par.render_mode
        self.agents = list(self.par.possible_agents)
        first = self.par.observation_space(self.agents[0])
        n, n_actions = len(self.agents), int(self.par.action_space(self.agents[0]).n)
        self.action_space = spaces.MultiDiscrete([n_actions] * n)
        if self.par.obs_type == "grid":
            obs_space = first["observation"]
        else:
            box = first["observation"]
            obs_space = spaces.Box(np.tile(box.low, (n, 1)), np.tile(box.high, (n, 1)), dtype=np.float32)
        self.observation_space = spaces.Dict({"observation": obs_space,
                                              "action_mask": spaces.Box(0, 1, (n, n_actions), np.int8)})

    def _pack(self, obs: dict[str, dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
        """Stack the agents' observations in ``possible_agents`` order (grid planes are merged)."""
        space = self.observation_space
        masks = np.zeros(space["action_mask"].shape, dtype=np.int8)
        features = np.zeros(space["observation"].shape, dtype=np.float32)
        for i, a in enumerate(self.agents):
            if a not in obs:
                continue
            masks[i] = obs[a]["action_mask"]
            if self.par.obs_type == "grid":
                np.maximum(features, obs[a]["observation"], out=features)
            else:
                features[i] = obs[a]["observation"]
        return {"observation": features, "action_mask": masks}

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        super().reset(seed=seed)
        obs, infos = self.par.reset(seed=seed, options=options)
        return self._pack(obs), self._info(infos)

    def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict]:
        if not self.action_space.contains(np.asarray(action, dtype=np.int64)):
            raise ValueError(f"action {action!r} is outside {self.action_space}")
        live = set(self.par.agents)
        actions = {a: int(action[i]) for i, a in enumerate(self.agents) if a in live}
        obs, rewards, terms, truncs, infos = self.par.step(actions)
        reward = float(sum(rewards.values()))
        terminated = bool(self.par.game.over) or (not self.par.agents and not any(truncs.values()))
        truncated = bool(any(truncs.values())) and not terminated
        return self._pack(obs), reward, terminated, truncated, self._info(infos)

    def _info(self, infos: dict[str, dict[str, Any]]) -> dict[str, Any]:
        return {"episode": self.par.episode_tallies(),
                "reward_components": {a: i["reward_components"] for a, i in infos.items()},
                "action_result": {a: i["action_result"] for a, i in infos.items()}}

    def render(self) -> str | np.ndarray | None:
        return self.par.render()
