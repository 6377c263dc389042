"""The native batched vector envs: ``num_envs`` tactical games stepped in one compiled call.

:class:`TacticalVectorEnv` is ``MicroRTS/Tactical-v0`` batched (``microrts_env.vector_env``, or
``gymnasium.make_vec("MicroRTS/Tactical-v0", num_envs=N, vectorization_mode="vector_entry_point")``);
:class:`TacticalVectorParallelEnv` is the per-unit form (``microrts_env.vector_parallel_env``): one row per Blue unit
of every game, as PufferLib flattens multi-agent envs. Both are ``gymnasium.vector.VectorEnv``.

```python
import microrts_env

envs = microrts_env.vector_env(1024, opponent="rush", flat_obs=True)
obs, infos = envs.reset(seed=0)  # game i is seeded with 0 + i
masks = envs.action_masks()  # bool (1024, 8)
obs, rewards, terminations, truncations, infos = envs.step(envs.action_space.sample())
```
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..engine.layout import U_ID
from ..validation import checked_flag, checked_integer
from . import render as viewer
from .actions import RESULT_NAMES
from .batch import BatchCore, Outputs
from .core import (
    agent_observation_box,
    agent_observation_space,
    n_actions,
    one_team,
    team_observation_box,
    team_observation_space,
)
from .infos import REWARD_KEYS, checked_info_format, flat_game
from .rewards import COMPONENT_NAMES
from .spec import EpisodeSpec, resolve_spec
from .step import OBS_AGENT_GRIDS, OBS_FEATURES, OBS_TEAM_GRID, TL_CYCLE, TL_DAMAGE, TL_HP, TL_KILLS, TL_WINNER

AUTORESET_MODES = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)
_RESULTS = np.array(RESULT_NAMES, dtype=object)


def _autoreset(value: Any) -> AutoresetMode:
    try:
        mode = AutoresetMode(value)
    except ValueError:
        mode = None
    if mode not in AUTORESET_MODES:
        raise ValueError(
            f"autoreset_mode must be one of {', '.join(m.value for m in AUTORESET_MODES)} "
            f"(gymnasium.vector.AutoresetMode), got {value!r}"
        )
    return mode


def _present(n: int) -> np.ndarray:
    """The read-only all-True ``_key`` mask of infos every game has."""
    mask = np.ones(n, dtype=bool)
    mask.flags.writeable = False
    return mask


def _with_masks(values: dict[str, Any], present: np.ndarray) -> dict[str, Any]:
    """``values`` with Gymnasium's ``_key`` mask beside every key."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        out[key] = value
        out[f"_{key}"] = present
    return out


class _BatchedEnv(VectorEnv):
    """What both vector faces share: the keywords, the :class:`~microrts_env.envs.batch.BatchCore`, the action
    check, reset / step plumbing, masks, rendering and close. A face sets ``_team`` and ``_obs_kind`` and turns
    the outputs into observations and infos."""

    _team: bool
    _rows_per_game: int
    _shape_meaning: str  # the axes of the action array, for its shape error
    _mask_shape: tuple[int, ...]  # the shape of action_masks()
    _present: np.ndarray  # every row present: the ``_key`` masks of the infos

    _grid_kind: int  # the observation kind of obs_type "grid" (features otherwise)
    _black_death: str  # why the face refuses the parallel env's black_death option

    def __init__(
        self,
        num_envs: int = 1,
        *,
        flat_obs: bool = False,
        autoreset_mode: Any = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        episode_spec: EpisodeSpec | None = None,
        **fields: Any,
    ) -> None:
        if "black_death" in fields:
            raise TypeError(self._black_death)
        spec = one_team(resolve_spec(episode_spec, fields), type(self).__name__)
        obs_kind = self._grid_kind if spec.obs_type == "grid" else OBS_FEATURES
        mode = _autoreset(autoreset_mode)
        if max_episode_steps is not None:
            max_episode_steps = checked_integer(
                max_episode_steps, 1, "max_episode_steps must be a positive integer or None"
            )
        if render_mode is not None and render_mode not in self.render_modes:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {self.render_modes}")
        self._core = BatchCore(
            spec,
            num_envs,
            obs_kind,
            team=self._team,
            same_step=mode == AutoresetMode.SAME_STEP,
            time_limit=max_episode_steps,
        )
        self.episode_spec, self.flat_obs, self.render_mode = spec, checked_flag("flat_obs", flat_obs), render_mode
        self.max_episode_steps = max_episode_steps
        self.metadata = {"autoreset_mode": mode, "render_modes": list(self.render_modes), "render_fps": 10}
        self.possible_agents = list(spec.agents())
        self.n_actions = n_actions(spec)
        self._started = False
        self._agent_units = np.array(self._core.setup.agents)
        self._make_spaces(spec)

    def _make_spaces(self, spec: EpisodeSpec) -> None:
        """Set the face's ``num_envs``, spaces, observation and mask shapes and ``_present``."""
        raise NotImplementedError

    render_modes = ("ansi", "rgb_array")

    @property
    def autoreset_mode(self) -> AutoresetMode:
        """``metadata["autoreset_mode"]``: when a finished game is reset (see the class docstring)."""
        return self.metadata["autoreset_mode"]

    @property
    def scenario_indices(self) -> np.ndarray:
        """int64, one per game (the parallel face's games hold ``len(possible_agents)`` rows each): the layout each
        game's current episode plays, its index in ``episode_spec.game_scenarios`` (zeros without ``scenarios``).
        For analysis: no observation shows it."""
        return self._core.games.layout.copy()

    # ---- API -------------------------------------------------------------------------------------------------------
    def reset(self, *, seed: Any = None, options: dict | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset every game. ``seed``: an int (game i gets ``seed + i``), a list of ``num_envs`` ints or Nones, or
        None (every game's generator goes on; fresh entropy at the first reset)."""
        self._check_open()
        self._core.reset(seed)
        self._started = True
        return self._observation(self._core.out), self._infos(self._core.out, self._present)

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One step of every game (autoresetting finished ones as ``metadata["autoreset_mode"]`` says)."""
        self._check_open()
        if not self._started:
            raise RuntimeError("step() called before reset()")
        self._core.step(self._check_actions(actions))
        o = self._core.out
        infos = self._infos(o, self._present)
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            self._add_final(infos, o)
        return (
            self._observation(o),
            self._rewards(o),
            self._per_row(o.terminations),
            self._per_row(o.truncations),
            infos,
        )

    def _check_actions(self, actions: Any) -> np.ndarray:
        a = np.asarray(actions)
        if a.dtype.kind not in "iu":
            raise ValueError(f"actions must be integers, got dtype {a.dtype}")
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"actions must have shape {self.action_space.shape} ({self._shape_meaning}), got {a.shape}"
            )
        low, high = int(a.min()), int(a.max())
        if low < 0 or high >= self.n_actions:
            raise ValueError(f"every action must be in 0..{self.n_actions - 1}, got values from {low} to {high}")
        return a.reshape(self._core.num_envs, -1)

    def _check_open(self) -> None:
        if self.closed:
            raise RuntimeError("the vector env is closed")

    def action_masks(self) -> np.ndarray:
        """The legal actions now as bool, one row per game (:class:`TacticalVectorEnv`, ``sum(nvec)`` long) or per
        agent row (:class:`TacticalVectorParallelEnv`, ``n_actions`` long)."""
        self._check_open()
        if not self._started:
            raise RuntimeError("action_masks() called before reset()")
        return self._core.out.masks.reshape(self._mask_shape).astype(bool)

    def render(self) -> tuple[Any, ...] | None:
        """Each game's ``ansi`` board or ``rgb_array`` frame (a tuple, game order), or None without a render mode."""
        self._check_open()
        if self.render_mode is None:
            return None
        return tuple(viewer.render(self._core.state(i), self.render_mode) for i in range(self._core.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        """Release the games' arrays."""
        self._core = None  # type: ignore[assignment]

    # ---- outputs -----------------------------------------------------------------------------------------------------
    def _add_final(self, infos: dict[str, Any], o: Outputs) -> None:
        """SAME_STEP: the finished games' last observations and infos (``final_obs``, ``final_info``), Gymnasium's
        way (``final_obs`` an object array, None for the others)."""
        done = o.terminations | o.truncations
        if not done.any():
            return
        final = self._core.final
        last = self._observation(final)
        flags = self._per_row(done)
        final_obs = np.full(self.num_envs, None, dtype=object)
        for i in np.flatnonzero(flags).tolist():
            final_obs[i] = self._single(last, i)
        infos["final_obs"], infos["_final_obs"] = final_obs, flags
        infos["final_info"], infos["_final_info"] = self._infos(final, flags), flags

    def _observation(self, o: Outputs) -> Any:
        """The face's observation of outputs ``o``."""
        raise NotImplementedError

    def _rewards(self, o: Outputs) -> np.ndarray:
        """The face's rewards in outputs ``o``."""
        raise NotImplementedError

    def _infos(self, o: Outputs, present: np.ndarray) -> dict[str, Any]:
        """The face's infos of outputs ``o``, rows ``present`` marked present."""
        raise NotImplementedError

    def _per_row(self, per_game: np.ndarray) -> np.ndarray:
        return np.repeat(per_game, self._rows_per_game) if self._rows_per_game > 1 else per_game.copy()

    @staticmethod
    def _single(batch: Any, i: int) -> Any:
        if isinstance(batch, dict):
            return {k: v[i] for k, v in batch.items()}
        return batch[i]


class TacticalVectorEnv(_BatchedEnv):
    """``MicroRTS/Tactical-v0`` batched: ``num_envs`` games, all Blue units of each driven by one agent, stepped in
    one compiled call.

    ## Description
    The game of :class:`~microrts_env.envs.gym_env.TacticalEnv` (see it and
    :class:`~microrts_env.envs.parallel.TacticalParallelEnv` for the dynamics, actions, features and rewards), many
    at once. The observations, masks, rewards, terminations and truncations of all games are written by one compiled
    loop into arrays allocated once; finished games are reset inside that loop. For the same seeds and actions every
    number equals that of ``num_envs`` independent ``MicroRTS/Tactical-v0`` envs in Gymnasium's ``SyncVectorEnv``
    (the tests check it).

    ## Action Space
    ``MultiDiscrete`` of shape ``(num_envs, n_units)`` (``single_action_space`` is the single env's
    ``MultiDiscrete([n_actions] * n_units)``); integer arrays (numpy, torch, lists) only. :meth:`action_masks` gives
    the legal actions as bool ``(num_envs, n_units * n_actions)`` (sb3-contrib's layout).

    ## Observation Space
    The single env's space batched (``gymnasium.vector.utils.batch_space``): ``Dict(observation=(num_envs, n_units,
    30) float32, action_mask=(num_envs, n_units, n_actions) int8)``, the board planes ``(num_envs, H, W, 22)`` with
    ``obs_type="grid"``, the Box alone with ``flat_obs=True`` (the mask then in ``infos["action_mask"]``).

    ## Rewards
    float64 ``(num_envs,)``: each game's team reward. ``infos`` is laid out as ``SyncVectorEnv`` lays out the single
    envs' infos, every key with its ``_key`` mask: ``infos["game"]`` (``cycle``, ``winner`` int64 ``(num_envs,)``;
    ``hp``, ``damage_dealt``, ``kills`` int64 ``(num_envs, 2)`` [Blue, Red]), ``infos["reward_components"][agent]
    [term]`` float64, ``infos["action_result"][agent]`` str (object arrays) and, with ``flat_obs``,
    ``infos["action_mask"]`` int8 ``(num_envs, n_units, n_actions)``.

    ## Starting State
    ``reset(seed=s)`` seeds game i with ``s + i``: its engine seed and random start are drawn as
    ``MicroRTS/Tactical-v0`` reset with ``s + i`` draws them, and every later episode of the game continues that
    generator as the single env's ``reset()`` does.

    ## Episode End
    As the single env (terminated at game over or when every Blue unit is dead, truncated at ``max_cycles``), and
    also truncated after ``max_episode_steps`` steps when given (what Gymnasium's ``TimeLimit`` does;
    ``gymnasium.make_vec`` passes the registered default, :data:`~microrts_env.envs.spec.MAX_CYCLES`).
    ``metadata["autoreset_mode"]``: ``NEXT_STEP`` (default,
    Gymnasium's): the step after a game ended resets it, ignoring its actions, with reward 0, not terminated, not
    truncated; ``SAME_STEP``: a game is reset in the step that ends it, its last observation and infos in
    ``infos["final_obs"]`` / ``infos["final_info"]``.

    ## Arguments
    ``num_envs`` (>= 1), the fields of :class:`~microrts_env.envs.spec.EpisodeSpec` as keywords or
    ``episode_spec`` (the opponent a scripted policy by name), ``flat_obs`` (False), ``autoreset_mode``
    (``gymnasium.vector.AutoresetMode`` or its value, ``NEXT_STEP``), ``max_episode_steps`` (None),
    ``render_mode`` (``ansi`` / ``rgb_array``: :meth:`render` gives a tuple, one board per game).

    ## Version History
    * v0: initial version.
    """

    _team = True
    _rows_per_game = 1
    _shape_meaning = "games, units"
    _grid_kind = OBS_TEAM_GRID
    _black_death = (
        "black_death is a parallel_env option; the vector env keeps a dead unit's row (zero features, no-op mask), "
        "as MicroRTS/Tactical-v0 does"
    )

    def _make_spaces(self, spec: EpisodeSpec) -> None:
        n = self._core.num_envs
        self.num_envs = n
        self.single_action_space = spaces.MultiDiscrete([self.n_actions] * len(self.possible_agents))
        self.single_observation_space = team_observation_space(spec, self.flat_obs)
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        self._obs_shape = (n, *team_observation_box(spec).shape)
        self._mask_shape = (n, len(self.possible_agents) * self.n_actions)
        self._present = _present(n)

    def _observation(self, o: Outputs) -> Any:
        obs = o.obs.reshape(self._obs_shape).copy()
        return obs if self.flat_obs else {"observation": obs, "action_mask": o.masks.copy()}

    def _rewards(self, o: Outputs) -> np.ndarray:
        return o.team_rewards.copy()

    def _infos(self, o: Outputs, present: np.ndarray) -> dict[str, Any]:
        t = o.tallies
        game = _with_masks(
            {
                "cycle": t[:, TL_CYCLE].copy(),
                "hp": t[:, TL_HP : TL_HP + 2].copy(),
                "damage_dealt": t[:, TL_DAMAGE : TL_DAMAGE + 2].copy(),
                "kills": t[:, TL_KILLS : TL_KILLS + 2].copy(),
                "winner": t[:, TL_WINNER].copy(),
            },
            present,
        )
        terms = o.components[:, self._agent_units].transpose(1, 2, 0).copy()  # [agent, term, game]
        components = _with_masks(
            {
                a: _with_masks(dict(zip(COMPONENT_NAMES, terms[k], strict=True)), present)
                for k, a in enumerate(self.possible_agents)
            },
            present,
        )
        results = _with_masks({a: _RESULTS[o.results[:, k]] for k, a in enumerate(self.possible_agents)}, present)
        infos: dict[str, Any] = {"game": game, "reward_components": components, "action_result": results}
        if self.flat_obs:
            infos["action_mask"] = o.masks.copy()
        return _with_masks(infos, present)


class TacticalVectorParallelEnv(_BatchedEnv):
    """The per-unit form of the batched tactical games: one row per Blue unit of every game (row ``i * n_units + k``
    is agent k of game i, ``possible_agents[k]``), as PufferLib flattens multi-agent envs.

    ## Description
    ``num_envs`` games of :class:`~microrts_env.envs.parallel.TacticalParallelEnv` with ``black_death=True``, stepped
    in one compiled call: a dead unit keeps its row until its game ends (zero observation, zero reward, a no-op-only
    mask, ``infos["alive"]`` False). For the same seeds and actions every row equals that agent of ``num_envs``
    independent parallel envs (the tests check it).

    ## Action Space
    ``MultiDiscrete([n_actions] * (num_envs * n_units))``, one action per row (``single_action_space`` is
    ``Discrete(n_actions)``). :meth:`action_masks`: bool ``(num_envs * n_units, n_actions)``.

    ## Observation Space
    The parallel env's agent space batched over rows: ``Dict(observation=(rows, 30) float32, action_mask=(rows,
    n_actions) int8)``, the agent's board planes ``(rows, H, W, 22)`` (its own cell marked) with
    ``obs_type="grid"``, the Box alone with ``flat_obs=True`` (the mask in ``infos["action_mask"]``).

    ## Rewards
    float64 ``(rows,)``: each agent's reward. ``infos`` holds the parallel env's info keys
    (:mod:`~microrts_env.envs.infos`), each batched over rows with its ``_key`` mask: ``alive`` (bool),
    ``unit_id`` (int64), ``reward_<term>`` (float64), ``action_result`` (int64 codes, ``ACTION_RESULTS``), the
    game's tallies repeated on its rows (``game_cycle``, ``game_winner`` ``(rows,)``, ``game_hp``,
    ``game_damage_dealt``, ``game_kills`` ``(rows, 2)``) and, with ``flat_obs``, ``action_mask``. With
    ``info_format="nested"``: ``alive``, ``unit_id``, ``game`` (``cycle``, ``winner``, ``hp``, ...),
    ``reward_components[term]`` and ``action_result`` (str).

    ## Starting State
    As :class:`TacticalVectorEnv` (game i seeded with ``seed + i``).

    ## Episode End
    A game's rows are terminated together at game over and truncated together at ``max_cycles`` (or after
    ``max_episode_steps``); autoreset as :class:`TacticalVectorEnv`, a game's rows together.

    ## Arguments
    As :class:`TacticalVectorEnv`, and ``info_format`` (``"flat"``, the default, or ``"nested"``).

    ## Version History
    * v0: initial version.
    """

    _team = False
    _shape_meaning = "games * units"
    _grid_kind = OBS_AGENT_GRIDS
    _black_death = "black_death is always on in the per-unit vector env (a dead unit keeps its row)"

    def _make_spaces(self, spec: EpisodeSpec) -> None:
        n_agents = len(self.possible_agents)
        self._rows_per_game = n_agents
        rows = self._core.num_envs * n_agents
        self.num_games = self._core.num_envs
        self.num_envs = rows
        self.single_action_space = spaces.Discrete(self.n_actions)
        self.single_observation_space = agent_observation_space(spec, self.flat_obs)
        self.action_space = batch_space(self.single_action_space, rows)
        self.observation_space = batch_space(self.single_observation_space, rows)
        self._obs_shape = (rows, *agent_observation_box(spec).shape)
        self._mask_shape = (rows, self.n_actions)
        self._present = _present(rows)
        unit_ids = self._core.games.units[0, self._agent_units, U_ID]
        self._unit_ids = np.tile(unit_ids.astype(np.int64), self.num_games)

    def __init__(self, num_envs: int = 1, *, info_format: str = "flat", **kwargs: Any) -> None:
        self.info_format = checked_info_format(info_format)
        super().__init__(num_envs, **kwargs)

    def _observation(self, o: Outputs) -> Any:
        obs = o.obs.reshape(self._obs_shape).copy()
        return obs if self.flat_obs else {"observation": obs, "action_mask": o.masks.reshape(self._mask_shape).copy()}

    def _rewards(self, o: Outputs) -> np.ndarray:
        return o.rewards.reshape(-1).copy()

    def _infos(self, o: Outputs, present: np.ndarray) -> dict[str, Any]:
        n_agents = self._rows_per_game
        t = np.repeat(o.tallies, n_agents, axis=0)
        game = {
            "cycle": t[:, TL_CYCLE],
            "hp": t[:, TL_HP : TL_HP + 2],
            "damage_dealt": t[:, TL_DAMAGE : TL_DAMAGE + 2],
            "kills": t[:, TL_KILLS : TL_KILLS + 2],
            "winner": t[:, TL_WINNER],
        }
        terms = o.components[:, self._agent_units].reshape(-1, len(COMPONENT_NAMES)).T.copy()  # [term, row]
        infos: dict[str, Any] = {"alive": o.alive.reshape(-1) == 1, "unit_id": self._unit_ids.copy()}
        if self.info_format == "nested":
            infos["game"] = _with_masks(game, present)
            infos["reward_components"] = _with_masks(dict(zip(COMPONENT_NAMES, terms, strict=True)), present)
            infos["action_result"] = _RESULTS[o.results.reshape(-1)]
        else:
            infos.update(zip(REWARD_KEYS, terms, strict=True))
            infos["action_result"] = o.results.reshape(-1).copy()
            infos.update(flat_game(game))
        if self.flat_obs:
            infos["action_mask"] = o.masks.reshape(self._mask_shape).copy()
        return _with_masks(infos, present)
