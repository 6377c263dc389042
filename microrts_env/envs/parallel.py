"""The tactical scenario as a PettingZoo ``ParallelEnv`` with one agent per Blue (player 0) mobile unit."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from ..engine.game import Game
from ..validation import as_integer, checked_flag
from . import render as viewer
from .actions import N_PRIMITIVE, RESULT_NAMES
from .core import NOOP_ACTIONS, EnvCore, agent_observation_box, agent_observation_space, grid_space, n_actions
from .infos import REWARD_KEYS, checked_info_format, flat_game, game_info
from .observations import GRID_PLANES, board_planes
from .rewards import COMPONENT_NAMES
from .spec import EpisodeSpec, ScenarioSource, resolve_spec
from .step import (
    OBS_AGENT_GRIDS,
    OBS_FEATURES,
    TL_OVER,
    TL_TRUNCATED,
    WINNER_BLUE,
    WINNER_DRAW,
    WINNER_NONE,
    WINNER_RED,
)

__all__ = [
    "GRID_PLANES",
    "NOOP_ACTIONS",
    "N_PRIMITIVE",
    "WINNER_BLUE",
    "WINNER_DRAW",
    "WINNER_NONE",
    "WINNER_RED",
    "TacticalParallelEnv",
    "game_info",
]


class TacticalParallelEnv(ParallelEnv):  # type: ignore[misc]  # PettingZoo ships no type information
    """MicroRTS tactical combat: Blue units (agents) against a scripted Red team, or against Red units that are
    agents too (``red="agents"``).

    ## Description
    The scenario of *Hybrid GP and Q-Learning for Behavior Tree Evolution in MicroRTS Tactical Scenarios*: by
    default a 16x16 plain map, Blue Heavy (3,3) and Ranged (2,2) against four Red Lights that rush them and a Red
    Base. The simulator follows MicroRTS exactly (durative actions, CANCEL_BOTH move conflicts, cell-targeted attacks,
    A* pathfinding), and one ``step`` is one game cycle. The agents are Blue's mobile units (``heavy_0``,
    ``ranged_0``); with ``red="agents"`` (the two-team env) Red's mobile units are agents too, the names saying the
    team (``blue_heavy_0``, ``red_light_0``), each Red agent seeing the board turned by 180 degrees (its features'
    position and offsets, its grid planes, its primitive directions and their masks): what its unit would see as
    Blue in the game turned by a half turn with the colours swapped, so one policy plays either side.

    ## Action Space
    ``action_mode="tactical"`` (default): ``Discrete(4)`` per agent, the paper's actuators, executed through the
    MicroRTS abstraction layer (A* steps, attack when in range, NONE(10) when nothing applies):

    | id | name | meaning |
    |----|------|---------|
    | 0  | ACE  | attack the closest enemy non-building unit |
    | 1  | ACB  | attack the closest enemy building |
    | 2  | MTCA | move toward the closest ally (to a cell within range 1 of it) |
    | 3  | IDLE | MicroRTS Idle: attack an enemy in range, else wait |

    ``action_mode="primitive"``: ``Discrete(54)``: 0 no-op (NONE(1)), 1-4 move up/right/down/left, ``5 + (dy+3)*7 +
    (dx+3)`` attack the cell at offset (dx, dy) of the 7x7 window. A unit takes an order only when it is idle; actions
    for busy units are ignored, and an idle agent left out of the action dict gets no order (it waits NONE(10), as a
    MicroRTS unit without an order does). Every action of the space is accepted: one that cannot apply leaves the unit
    waiting (the info's ``action_result`` says so; a primitive action MicroRTS finds illegal becomes a wait of the same
    length). An action is a Python, numpy or torch integer scalar; anything else (a float, a bool) raises
    ``ValueError``. Actions for agents that already left the episode are ignored (PettingZoo's converters send them),
    unknown agent names raise.

    ``action_mask`` marks what applies now and always offers at least one action: the no-op
    :data:`NOOP_ACTIONS` (``env.noop_action``: IDLE (3) in tactical mode, 0 in primitive mode) is always legal, and
    for a busy unit (which ignores every order until its current action completes) it is the only legal one, so
    masked sampling keeps the unit busy. The BT semantics are unchanged: only idle units take orders.

    ## Observation Space
    ``Dict(observation=..., action_mask=Box(0, 1, (n_actions,), int8))``. ``obs_type="vector"`` (default):
    ``Box((30,), float32)`` with the features ``observations.FEATURE_NAMES`` (own type one-hot, hp ratio, position /
    board size, busy flag; the two nearest enemy units, the nearest ally and the nearest enemy building as exists, dx/W,
    dy/H, hp ratio (+ in range for enemies); enemies and allies alive / initial; time / max_cycles; an enemy within
    sight radius). ``obs_type="grid"``: ``Box((H, W, 22), float32)`` one-hot planes ``GRID_PLANES`` (gym-microrts
    style: hp, owner relative to Blue (to Red for a Red agent), unit type, current action, walls, and the agent's
    own cell; with ``partial_obs`` enemies out of the Blue team's sight are left off). With ``flat_obs=True`` the
    observation is the Box alone and the mask is ``info["action_mask"]`` (also :meth:`action_mask`). ``state()`` is
    the grid of the whole board (everything visible, no own cell, Blue's side), ``state_space`` its Box.

    ## Rewards
    Per agent per cycle, the paper's Table 2 terms (``rewards.COMPONENT_NAMES``) with ``DEFAULT_REWARD_WEIGHTS``
    (local damage +1.0 per hp removed by this unit, team damage +0.25 per hp removed by its allies, self damage -1.0
    per hp lost, spacing +0.05 with an ally at Manhattan distance 1-2, formation +0.05 when the Ranged is farther
    than the Heavy from the enemy closest to the Ranged (with several Rangeds and Heavies, 0.05 times the share of
    Rangeds farther than their closest Heavy: ``rewards.formation_share``), idle -0.05 while waiting with enemies
    alive, kill +0.5 per enemy destroyed within distance 3, time pressure -0.0005 per enemy alive), overridable with
    ``reward_weights``.
    A Red agent's terms are scored from Red's side by the same rules. Every agent's info holds numbers and
    fixed-shape arrays only, with the same keys and types on every step (:mod:`~microrts_env.envs.infos`):
    ``unit_id`` (int), ``alive`` (bool), ``reward_<term>`` (float, one per term; they sum to the reward),
    ``action_result`` (an int code named by ``microrts_env.ACTION_RESULTS``: ``issued``, ``ignored_busy``,
    ``not_applicable``, ``already_there``, ``no_action``, ``dead``), the running tallies ``game_cycle`` (int),
    ``game_hp``, ``game_damage_dealt`` (hp actually removed), ``game_kills`` (int64 [Blue, Red]), ``game_winner``
    (int: :data:`WINNER_NONE` 0 while running, 1 Blue won, 2 Red won, -1 draw or time-out) and, with ``flat_obs``,
    ``action_mask``. ``info_format="nested"`` gives instead ``reward_components`` (term -> float), ``action_result``
    as its name and ``game`` (``cycle``, ``hp``, ``damage_dealt``, ``kills``, ``winner``).
    ``F_base = (hp[0] - hp[1]) + (damage_dealt[0] - damage_dealt[1])``. ``info["episode"]`` is left to the RL tools
    (RecordEpisodeStatistics, SB3's Monitor).

    ## Starting State
    The scenario's layout; with ``random_start=True`` each unit is moved to a random free cell within Chebyshev
    distance ``start_jitter`` of its position, drawn from the reset seed.

    ## Episode End
    An agent is terminated in the step its unit dies and then leaves ``agents``. All are terminated at game over
    (at most one player owns units) and truncated when the cycle reaches ``max_cycles``. With ``black_death=True``
    dead agents stay in ``agents`` until the game ends (zero observation, zero reward, a no-op-only mask,
    ``alive`` False, not terminated before the others), as SuperSuit's vector conversion needs.

    ## Arguments
    The episode's settings are keyword arguments named as the fields of
    :class:`~microrts_env.envs.spec.EpisodeSpec`, whose docstring gives each one's meaning, default and check
    (``scenario`` may also come first, positionally: a :class:`Scenario`, a dict, a path to a scenario JSON /
    MicroRTS XML map / trace, or a shipped scenario's name such as ``walls``); an invalid value raises
    :class:`~microrts_env.envs.spec.SpecError` naming every field at fault, an unknown keyword a ``TypeError`` that
    lists the valid ones. Or all of them at once as ``episode_spec`` (an ``EpisodeSpec``, instead of those
    keywords). How the episode is presented: ``render_mode`` (``"human"`` prints the ``ansi`` board at every reset
    and step, ``"ansi"``, ``"rgb_array"``), ``flat_obs`` (False), ``black_death`` (False), ``record_trace`` (keep a
    docs/trace-format.md trace of the current episode, see :meth:`trace_lines`), ``info_format`` (``"flat"``, the
    default, or ``"nested"``).

    ## Version History
    * v0: initial version.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012 - a plain class dict, as PettingZoo types it
        "render_modes": ["human", "ansi", "rgb_array"],
        "name": "microrts_tactical_v0",
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        scenario: ScenarioSource = None,
        *,
        render_mode: str | None = None,
        flat_obs: bool = False,
        black_death: bool = False,
        record_trace: bool = False,
        info_format: str = "flat",
        episode_spec: EpisodeSpec | None = None,
        **fields: Any,
    ) -> None:
        spec = resolve_spec(episode_spec, fields if scenario is None else {"scenario": scenario, **fields})
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {self.metadata['render_modes']}")
        self.episode_spec = spec
        self.scenario, self.max_cycles = spec.game_scenario, spec.max_cycles
        self.action_mode, self.obs_type, self.render_mode = spec.action_mode, spec.obs_type, render_mode
        self.random_start, self.start_jitter, self.pathfinder = spec.random_start, spec.start_jitter, spec.pathfinder
        self.partial_obs, self.reward_weights = spec.partial_obs, dict(spec.reward_weights)
        self.record_trace, self.flat_obs, self.black_death = (
            checked_flag("record_trace", record_trace),
            checked_flag("flat_obs", flat_obs),
            checked_flag("black_death", black_death),
        )
        self.info_format = checked_info_format(info_format)
        self.noop_action = NOOP_ACTIONS[spec.action_mode]
        self._core = EnvCore(spec, OBS_FEATURES if spec.obs_type == "vector" else OBS_AGENT_GRIDS, record_trace)
        self._agent_unit = self._core.agent_units
        self._index = {a: k for k, a in enumerate(self._core.names)}
        self.possible_agents = list(self._core.names)
        self.agents: list[str] = []
        n, n_agents = n_actions(spec), len(self.possible_agents)
        self._action_spaces = {a: spaces.Discrete(n) for a in self.possible_agents}
        self.state_space = grid_space(spec)
        space = agent_observation_space(spec, self.flat_obs)
        self._observation_spaces = dict.fromkeys(self.possible_agents, space)
        self._obs_shape = agent_observation_box(spec).shape
        self._last_components: list[tuple[list[float] | None, dict[str, float]]] = [(None, {})] * n_agents

    @property
    def game(self) -> Game:
        """The running :class:`~microrts_env.engine.game.Game` (its ``state`` holds the packed arrays)."""
        return self._core.game

    @property
    def scenario_index(self) -> int:
        """The layout of the current episode: its index in ``episode_spec.game_scenarios`` (0 without
        ``scenarios``). For analysis: no observation shows it."""
        return self._core.scenario_index

    def observation_space(self, agent: str) -> spaces.Box | spaces.Dict:
        """The (cached) observation space of ``agent``."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        """The (cached) action space of ``agent``."""
        return self._action_spaces[agent]

    # ---- API -------------------------------------------------------------------------------------------------------
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        """Start a new episode; ``seed`` seeds, in this order, the engine's PRNG, the episode's opponent (with
        ``opponents``) and the start positions (``random_start``)."""
        self._core.reset(seed)
        self.agents = list(self.possible_agents)
        if self.render_mode == "human":
            self.render()
        return self._observations(self.agents), self._infos(self.agents)

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[dict[str, Any], dict[str, float], dict[str, bool], dict[str, bool], dict[str, dict[str, Any]]]:
        """Advance one game cycle with the given actions of (some of) the live agents (actions of agents that left
        the episode are ignored)."""
        live = self.agents
        if not live:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions must be a dict of agent name -> action, got {type(actions).__name__}")
        index, n = self._index, len(self.possible_agents)
        given = [-1] * n
        order = []
        for agent, action in actions.items():
            k = index.get(agent)
            if k is None:
                raise ValueError(f"unknown agent {agent!r}; agents are {self.possible_agents}")
            if agent in live:
                given[k] = self._action_index(agent, action)
                order.append(k)
        if len(order) < n:  # the agents given no action, after the others
            order += [k for k in range(n) if given[k] < 0]
        f = self._core.buffers
        f.actions[:] = given
        f.order[:] = order
        self._core.play()
        tallies = f.tallies.tolist()
        over, truncated = bool(tallies[TL_OVER]), bool(tallies[TL_TRUNCATED])
        rewards_k = f.rewards.tolist()
        rewards = {a: rewards_k[index[a]] for a in live}
        if self.black_death:
            terminations = dict.fromkeys(live, over)
        else:
            alive = f.alive.tolist()
            terminations = {a: over or not alive[index[a]] for a in live}
        truncations = dict.fromkeys(live, truncated)
        observations = self._observations(live)
        infos = self._infos(live, tallies)
        self.agents = [a for a in live if not (terminations[a] or truncated)]
        if not self.agents:
            self._core.end_trace()
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def _action_index(self, agent: str, action: Any) -> int:
        """``action`` as an int in the agent's space: Python / numpy / torch integer scalars are accepted."""
        n = self._action_spaces[agent].n
        index = as_integer(action)
        if index is None:
            raise ValueError(
                f"action {action!r} of agent {agent!r} is not an integer ({type(action).__name__}); "
                f"expected an int in 0..{n - 1}"
            )
        if not 0 <= index < n:
            raise ValueError(f"action {action!r} of agent {agent!r} is outside Discrete({n})")
        return index

    # ---- observations and infos ------------------------------------------------------------------------------------
    def action_mask(self, agent: str) -> np.ndarray:
        """The int8 mask of ``agent``'s actions now (1 = applies), as in its observation or info; the no-op
        ``noop_action`` is always 1, and the only 1 while the unit is busy (or dead)."""
        if agent not in self._index:
            raise ValueError(f"unknown agent {agent!r}; agents are {self.possible_agents}")
        mask: np.ndarray = self._core.buffers.masks[self._index[agent]].copy()
        return mask

    def _observations(self, agents: list[str]) -> dict[str, Any]:
        f, index = self._core.buffers, self._index
        obs = f.obs.reshape(-1, *self._obs_shape).copy()  # one copy; each agent's row is a view of it
        if self.flat_obs:
            return {a: obs[index[a]] for a in agents}
        masks = f.masks.copy()
        return {a: {"observation": obs[index[a]], "action_mask": masks[index[a]]} for a in agents}

    def game_tallies(self) -> dict[str, Any]:
        """The game's running tallies (``info["game"]``): ``cycle``, ``hp`` / ``damage_dealt`` / ``kills`` per
        team [Blue, Red] (lists of two ints), ``winner`` (a ``WINNER_*`` code, 0 while the game runs)."""
        return game_info(self._core.buffers.tallies.tolist())

    def _infos(self, agents: list[str], tallies: list[int] | None = None) -> dict[str, dict[str, Any]]:
        f, index, unit_of = self._core.buffers, self._index, self._agent_unit
        game = game_info(f.tallies.tolist() if tallies is None else tallies)
        alive, results, components = f.alive.tolist(), f.results.tolist(), f.components.tolist()
        masks = f.masks.copy() if self.flat_obs else None
        unit_ids, last = self._core.unit_ids, self._last_components
        nested = self.info_format == "nested"
        flat = {} if nested else flat_game(game)  # the step's game_* entries, shared by its agents' infos
        infos = {}
        for a in agents:
            k = index[a]
            row = components[unit_of[a]]
            info: dict[str, Any] = {"unit_id": unit_ids[k], "alive": alive[k] == 1}
            if nested:
                if last[k][0] != row:  # the same terms as the step before keep their dict
                    last[k] = (row, dict(zip(COMPONENT_NAMES, row, strict=True)))
                info.update(reward_components=last[k][1], action_result=RESULT_NAMES[results[k]], game=dict(game))
            else:
                info.update(zip(REWARD_KEYS, row, strict=True))
                info["action_result"] = results[k]
                info.update(flat)
            if masks is not None:
                info["action_mask"] = masks[k]
            infos[a] = info
        return infos

    # ---- rendering, traces, state ---------------------------------------------------------------------------------
    def render(self) -> str | np.ndarray | None:
        """``ansi``: the board as text; ``rgb_array``: an RGB frame (16 px per cell); ``human``: prints the text
        board (also done at every reset and step) and returns None."""
        return viewer.render(self.game.state, self.render_mode)

    def state(self) -> np.ndarray:
        """A global view: the grid observation planes of the whole board (no agent cell marked)."""
        planes = np.zeros(self.state_space.shape, dtype=np.float32)
        board_planes(self.game.state.arrays, False, 0, planes.reshape(-1))
        return planes

    def trace_lines(self) -> list[dict[str, Any]]:
        """The current episode in docs/trace-format.md (``record_trace=True``): header, a line per cycle, and once the
        episode ended the final line and the summary. Write them with :func:`microrts_env.trace.write_trace`."""
        if not self.record_trace:
            raise RuntimeError("trace_lines() needs record_trace=True")
        return list(self._core.trace)

    def close(self) -> None:
        """Nothing to release."""
