"""``MicroRTS/Tactical-v0``: the tactical scenario as a single-agent Gymnasium env controlling all Blue units."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..engine.game import Game
from .parallel import TacticalParallelEnv
from .spec import EpisodeSpec


class TacticalEnv(gym.Env):
    """All Blue units of the tactical scenario driven by one agent.

    ## Description
    The same game as :class:`~microrts_env.envs.parallel.TacticalParallelEnv` (see its docstring for the dynamics,
    actions, features and reward terms), seen by one controller; one step is one game cycle.

    ## Action Space
    ``MultiDiscrete([n_actions] * n_units)``: one action per Blue unit in ``possible_agents`` order (for the default
    scenario ``[heavy_0, ranged_0]``); actions for dead or busy units are ignored. An action is an integer array-like
    (numpy, list, torch); a non-integer one (floats, bools) raises ``ValueError``. :meth:`action_masks` gives the
    legal actions as one flat bool array of length ``n_units * n_actions`` (sb3-contrib's ``MaskablePPO`` reads it);
    every unit always has one: the no-op (``noop_action``, IDLE (3) in tactical mode) is the only legal action of a
    busy or dead unit.

    ## Observation Space
    ``Dict(observation=Box((n_units, 30), float32), action_mask=Box(0, 1, (n_units, n_actions), int8))`` (with
    ``obs_type="grid"`` the observation is the ``(H, W, 22)`` board planes, own cells of all units marked); rows
    of dead units are zero. With ``flat_obs=True`` the observation is the Box alone and the mask is
    ``info["action_mask"]`` (and :meth:`action_masks`).

    ## Rewards
    The team reward: the sum over Blue units of their Table 2 rewards. The info holds, on every step with the same
    keys and shapes: ``game`` (the tallies ``cycle``, ``hp``, ``damage_dealt``, ``kills`` [Blue, Red] and
    ``winner``: 0 while the game runs, 1 Blue won, 2 Red won, -1 draw or time-out), ``reward_components`` and
    ``action_result`` per agent of ``possible_agents`` (zeros and ``"dead"`` for a dead unit) and, with
    ``flat_obs``, ``action_mask``. ``info["episode"]`` is never set (RecordEpisodeStatistics and SB3's Monitor
    own it).

    ## Starting State
    As the parallel env (optionally jittered start positions drawn from the reset seed).

    ## Episode End
    Terminated at game over or when every Blue unit is dead; truncated at ``max_cycles`` (registered as the spec's
    ``max_episode_steps``, 3000; with ``gymnasium.make(..., max_cycles=N)`` pass ``max_episode_steps=N`` too).

    ## Arguments
    Every keyword of :class:`~microrts_env.envs.parallel.TacticalParallelEnv` (the fields of
    :class:`~microrts_env.envs.spec.EpisodeSpec`, or ``episode_spec``) except ``black_death`` (dead units always
    keep their zero rows here).

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "ansi", "rgb_array"], "render_fps": 10}

    def __init__(self, **kwargs: Any) -> None:
        if "black_death" in kwargs:
            raise TypeError("black_death is a parallel_env option; TacticalEnv always keeps a dead unit's row "
                            "(zero features, no-op mask)")
        self.flat_obs = bool(kwargs.pop("flat_obs", False))
        self.par = TacticalParallelEnv(**kwargs, flat_obs=True, black_death=True)
        self.render_mode = self.par.render_mode
        self.noop_action = self.par.noop_action
        first = self.par.observation_space(self.possible_agents[0])
        n, n_actions = len(self.possible_agents), int(self.par.action_space(self.possible_agents[0]).n)
        self.action_space = spaces.MultiDiscrete([n_actions] * n)
        if self.par.obs_type == "grid":
            obs_space = first
        else:
            obs_space = spaces.Box(np.tile(first.low, (n, 1)), np.tile(first.high, (n, 1)), dtype=np.float32)
        mask_space = spaces.Box(0, 1, (n, n_actions), np.int8)
        self.observation_space = obs_space if self.flat_obs else spaces.Dict(
            {"observation": obs_space, "action_mask": mask_space})
        self._masks = np.zeros(mask_space.shape, dtype=np.int8)
        self._started = False
        self._obs_shape = obs_space.shape

    # ---- what an RL user reaches for through ``env.unwrapped`` ----------------------------------------------------
    @property
    def game(self) -> Game:
        """The running :class:`~microrts_env.engine.game.Game` (its ``state`` holds the packed arrays)."""
        return self.par.game

    @property
    def episode_spec(self) -> EpisodeSpec:
        """The :class:`~microrts_env.envs.spec.EpisodeSpec` this env plays (its keywords, defaults applied)."""
        return self.par.episode_spec

    @property
    def max_cycles(self) -> int:
        """The cycle cap: the episode is truncated when the game's time reaches it (one step = one cycle)."""
        return self.par.max_cycles

    @property
    def possible_agents(self) -> list[str]:
        """The Blue units' agent names, in action / observation row order."""
        return self.par.possible_agents

    def action_masks(self) -> np.ndarray:
        """The legal actions now, a flat bool array of length ``sum(action_space.nvec)`` (unit after unit)."""
        if not self._started:
            raise RuntimeError("action_masks() called before reset()")
        return self._masks.astype(bool).ravel()

    # ---- API -------------------------------------------------------------------------------------------------------
    def _pack(self, obs: dict[str, np.ndarray], infos: dict[str, dict[str, Any]]) -> Any:
        """Stack the agents' observations in ``possible_agents`` order (grid planes are merged) and their masks."""
        grid = self.par.obs_type == "grid"
        features = np.zeros(self._obs_shape, dtype=np.float32)
        for i, a in enumerate(self.possible_agents):
            self._masks[i] = infos[a]["action_mask"]
            if grid:
                np.maximum(features, obs[a], out=features)
            else:
                features[i] = obs[a]
        return features if self.flat_obs else {"observation": features, "action_mask": self._masks.copy()}

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        super().reset(seed=seed)
        obs, infos = self.par.reset(seed=seed, options=options)
        self._started = True
        return self._pack(obs, infos), self._info(infos)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        a = np.asarray(action)
        if a.dtype.kind not in "iu":
            raise ValueError(f"action {action!r} is not integer-valued (dtype {a.dtype}); expected "
                             f"{len(self.possible_agents)} integers, one per unit of {self.possible_agents}")
        if a.shape != self.action_space.shape or not np.all((a >= 0) & (a < self.action_space.nvec)):
            raise ValueError(f"action {action!r} is outside {self.action_space}")
        obs, rewards, terms, truncs, infos = self.par.step(dict(zip(self.possible_agents, a.tolist())))
        terminated = bool(self.par.game.over) or not any(i["alive"] for i in infos.values())
        truncated = bool(any(truncs.values())) and not terminated
        return self._pack(obs, infos), float(sum(rewards.values())), terminated, truncated, self._info(infos)

    def _info(self, infos: dict[str, dict[str, Any]]) -> dict[str, Any]:
        info = {"game": infos[self.possible_agents[0]]["game"],
                "reward_components": {a: i["reward_components"] for a, i in infos.items()},
                "action_result": {a: i["action_result"] for a, i in infos.items()}}
        if self.flat_obs:
            info["action_mask"] = self._masks.copy()
        return info

    def render(self) -> str | np.ndarray | None:
        """As :meth:`TacticalParallelEnv.render <microrts_env.envs.parallel.TacticalParallelEnv.render>`."""
        return self.par.render()
