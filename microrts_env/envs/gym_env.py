"""``MicroRTS/Tactical-v0``: the tactical scenario as a single-agent Gymnasium env controlling all Blue units."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..engine.game import Game
from ..validation import checked_flag
from . import render as viewer
from .actions import RESULT_NAMES
from .core import NOOP_ACTIONS, EnvCore, n_actions, one_team, team_observation_box, team_observation_space
from .infos import game_info
from .rewards import COMPONENT_NAMES
from .spec import EpisodeSpec, resolve_spec
from .step import OBS_FEATURES, OBS_TEAM_GRID, TL_TERMINATED, TL_TRUNCATED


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
    ``max_episode_steps``, the default :data:`~microrts_env.envs.spec.MAX_CYCLES`; with
    ``gymnasium.make(..., max_cycles=N)`` pass ``max_episode_steps=N`` too).

    ## Arguments
    Every keyword of :class:`~microrts_env.envs.parallel.TacticalParallelEnv` (the fields of
    :class:`~microrts_env.envs.spec.EpisodeSpec`, or ``episode_spec``) except ``black_death`` (dead units always
    keep their zero rows here).

    ## Version History
    * v0: initial version.
    """

    metadata: dict[str, Any] = {"render_modes": ["human", "ansi", "rgb_array"], "render_fps": 10}  # noqa: RUF012
    action_space: spaces.MultiDiscrete

    def __init__(
        self,
        *,
        render_mode: str | None = None,
        flat_obs: bool = False,
        record_trace: bool = False,
        episode_spec: EpisodeSpec | None = None,
        **fields: Any,
    ) -> None:
        if "black_death" in fields:
            raise TypeError(
                "black_death is a parallel_env option; TacticalEnv always keeps a dead unit's row "
                "(zero features, no-op mask)"
            )
        spec = one_team(resolve_spec(episode_spec, fields), type(self).__name__)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.flat_obs = checked_flag("flat_obs", flat_obs)
        grid = spec.obs_type == "grid"
        self._core = EnvCore(spec, OBS_TEAM_GRID if grid else OBS_FEATURES, record_trace)
        self.noop_action = NOOP_ACTIONS[spec.action_mode]
        self.action_space = spaces.MultiDiscrete([n_actions(spec)] * len(self._core.names))
        self.observation_space = team_observation_space(spec, self.flat_obs)
        self._obs_shape = team_observation_box(spec).shape
        self._started = False
        self._done = True

    # ---- what an RL user reaches for through ``env.unwrapped`` ----------------------------------------------------
    @property
    def game(self) -> Game:
        """The running :class:`~microrts_env.engine.game.Game` (its ``state`` holds the packed arrays)."""
        return self._core.game

    @property
    def scenario_index(self) -> int:
        """The layout of the current episode: its index in ``episode_spec.game_scenarios`` (0 without
        ``scenarios``). For analysis: no observation shows it."""
        return self._core.scenario_index

    @property
    def episode_spec(self) -> EpisodeSpec:
        """The :class:`~microrts_env.envs.spec.EpisodeSpec` this env plays (its keywords, defaults applied)."""
        return self._core.spec

    @property
    def max_cycles(self) -> int:
        """The cycle cap: the episode is truncated when the game's time reaches it (one step = one cycle)."""
        return self._core.spec.max_cycles

    @property
    def possible_agents(self) -> list[str]:
        """The Blue units' agent names, in action / observation row order."""
        return self._core.names

    def action_masks(self) -> np.ndarray:
        """The legal actions now, a flat bool array of length ``sum(action_space.nvec)`` (unit after unit)."""
        if not self._started:
            raise RuntimeError("action_masks() called before reset()")
        return self._core.buffers.masks.astype(bool).ravel()

    # ---- API -------------------------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        self._core.reset(seed)
        self._started = True
        self._done = False
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info()

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        if self._done:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        a = np.asarray(action)
        if a.dtype.kind not in "iu":
            raise ValueError(
                f"action {action!r} is not integer-valued (dtype {a.dtype}); expected "
                f"{len(self.possible_agents)} integers, one per unit of {self.possible_agents}"
            )
        if a.shape != self.action_space.shape or not np.all((a >= 0) & (a < self.action_space.nvec)):
            raise ValueError(f"action {action!r} is outside {self.action_space}")
        f = self._core.buffers
        f.actions[:] = a
        self._core.play()
        terminated = bool(f.tallies[TL_TERMINATED])
        truncated = bool(f.tallies[TL_TRUNCATED]) and not terminated
        if terminated or truncated:
            self._done = True
            self._core.end_trace()
        if self.render_mode == "human":
            self.render()
        return self._observation(), float(sum(f.rewards.tolist())), terminated, truncated, self._info()

    def _observation(self) -> Any:
        f = self._core.buffers
        features = f.obs.reshape(self._obs_shape).copy()
        return features if self.flat_obs else {"observation": features, "action_mask": f.masks.copy()}

    def _info(self) -> dict[str, Any]:
        f, names = self._core.buffers, self._core.names
        components = f.components.tolist()
        results = f.results.tolist()
        units = self._core.agent_units
        info: dict[str, Any] = {
            "game": game_info(f.tallies.tolist()),
            "reward_components": {a: dict(zip(COMPONENT_NAMES, components[units[a]], strict=True)) for a in names},
            "action_result": {a: RESULT_NAMES[results[k]] for k, a in enumerate(names)},
        }
        if self.flat_obs:
            info["action_mask"] = f.masks.copy()
        return info

    def render(self) -> str | np.ndarray | None:
        """``ansi``: the board as text; ``rgb_array``: an RGB frame (16 px per cell); ``human``: prints the text
        board (also done at every reset and step) and returns None."""
        return viewer.render(self.game.state, self.render_mode)

    def trace_lines(self) -> list[dict[str, Any]]:
        """As :meth:`TacticalParallelEnv.trace_lines <microrts_env.envs.parallel.TacticalParallelEnv.trace_lines>`."""
        if not self._core.record_trace:
            raise RuntimeError("trace_lines() needs record_trace=True")
        return list(self._core.trace)
