"""The tactical scenario as a PettingZoo ``ParallelEnv`` with one agent per Blue (player 0) mobile unit."""

from __future__ import annotations

import operator
from typing import Any, Mapping, Sequence, Union

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from ..engine import layout as L
from ..engine.abstraction import visible_to
from ..engine.game import Game, policy_id
from ..engine.rules import can_execute
from ..trace import TraceWriter, trace_header
from . import render as viewer
from .actions import IDLE, N_TACTICAL, RESULT_NAMES, apply_tactical, tactical_mask
from .observations import FEATURE_NAMES, N_FEATURES, unit_features
from .rewards import COMPONENT_NAMES, N_COMPONENTS, snapshot_tick, tick_rewards, unit_reward
from .spec import EpisodeSpec, ScenarioSource, ScriptedPolicy

N_PRIMITIVE = 1 + 4 + 49  # no-op, move up/right/down/left, attack a cell of the 7x7 window
_WINDOW = 3  # attack window half-width (2 * maxAttackRange + 1 = 7)
GRID_PLANES = ("hp_0", "hp_1", "hp_2", "hp_3", "hp_4plus", "owner_none", "owner_self", "owner_enemy",
               "type_none", "type_resource", "type_base", "type_barracks", "type_worker", "type_light",
               "type_heavy", "type_ranged", "action_idle", "action_move", "action_wait", "action_attack",
               "wall", "this_unit")

WINNER_NONE, WINNER_BLUE, WINNER_RED, WINNER_DRAW = 0, 1, 2, -1
"""``info["game"]["winner"]``: 0 while the game runs (so gymnasium's zero-filled vector infos read as "no result
yet"), 1 Blue (player 0) won, 2 Red (player 1) won, -1 a draw or a time-out."""

NOOP_ACTIONS = {"tactical": IDLE, "primitive": 0}
"""The action that the mask always offers, per ``action_mode`` (``TacticalParallelEnv.noop_action``): for a busy
unit (and a dead one under ``black_death``) it is the only legal action and it is ignored, so the unit keeps its
current order; for an idle unit it means what it always means (IDLE: MicroRTS Idle; primitive 0: NONE(1))."""


def winner_code(winner: int, done: bool) -> int:
    """The ``info["game"]["winner"]`` code of a MicroRTS winner (0, 1, or -1 for a draw / time-out)."""
    if not done:
        return WINNER_NONE
    return WINNER_DRAW if winner < 0 else winner + 1


class TacticalParallelEnv(ParallelEnv):
    """MicroRTS tactical combat: Blue units (agents) against a scripted Red team.

    ## Description
    The scenario of *Hybrid GP and Q-Learning for Behavior Tree Evolution in MicroRTS Tactical Scenarios*: by
    default a 16x16 plain map, Blue Heavy (3,3) and Ranged (2,2) against four Red Lights that rush them and a Red
    Base. The simulator follows MicroRTS exactly (durative actions, CANCEL_BOTH move conflicts, cell-targeted attacks,
    A* pathfinding), and one ``step`` is one game cycle.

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
    style: hp, owner relative to Blue, unit type, current action, walls, and the agent's own cell; with
    ``partial_obs`` enemies out of the Blue team's sight are left off). With ``flat_obs=True`` the observation is
    the Box alone and the mask is ``info["action_mask"]`` (also :meth:`action_mask`). ``state()`` is the grid of
    the whole board (everything visible, no own cell), ``state_space`` its Box.

    ## Rewards
    Per agent per cycle, the paper's Table 2 terms (``rewards.COMPONENT_NAMES``) with ``DEFAULT_REWARD_WEIGHTS``
    (local damage +1.0 per hp removed by this unit, team damage +0.25 per hp removed by its allies, self damage -1.0
    per hp lost, spacing +0.05 with an ally at Manhattan distance 1-2, formation +0.05 when the Ranged is farther
    than the Heavy from the enemy closest to the Ranged, idle -0.05 while waiting with enemies alive, kill +0.5 per
    enemy destroyed within distance 3, time pressure -0.0005 per enemy alive), overridable with ``reward_weights``.
    Every agent's info holds, with the same keys and types on every step: ``unit_id`` (int), ``alive`` (bool),
    ``reward_components`` (the weighted terms, they sum to the reward), ``action_result`` (str: ``issued``,
    ``ignored_busy``, ``not_applicable``, ``already_there``, ``no_action``, ``dead``), ``game`` (the running
    tallies: ``cycle`` int, ``hp`` [Blue, Red], ``damage_dealt`` [Blue, Red] (hp actually removed), ``kills``
    [Blue, Red], ``winner`` int: :data:`WINNER_NONE` 0 while running, 1 Blue won, 2 Red won, -1 draw or time-out)
    and, with ``flat_obs``, ``action_mask``. ``F_base = (hp[0] - hp[1]) + (damage_dealt[0] - damage_dealt[1])``.
    ``info["episode"]`` is left to the RL tools (RecordEpisodeStatistics, SB3's Monitor).

    ## Starting State
    The scenario's layout; with ``random_start=True`` each unit is moved to a random free cell within Chebyshev
    distance ``start_jitter`` of its position, drawn from the reset seed.

    ## Episode End
    An agent is terminated in the step its unit dies and then leaves ``agents``. All are terminated at game over
    (at most one player owns units) and truncated when the cycle reaches ``max_cycles``. With ``black_death=True``
    dead agents stay in ``agents`` until the game ends (zero observation, zero reward, a no-op-only mask,
    ``alive`` False, not terminated before the others), as SuperSuit's vector conversion needs.

    ## Arguments
    The episode's settings are the fields of :class:`~microrts_env.envs.spec.EpisodeSpec` (their defaults and
    validation live there): ``scenario`` (a :class:`Scenario`, a dict, a path to a scenario JSON / MicroRTS XML map
    / trace, or a shipped scenario's name: ``default`` (the paper scenario), ``walls``, ``walls12``, ``melee8x8``,
    ``heavies_near``, ``walls_l2``), ``opponent`` (``"rush"``, ``"hold"``, ``"idle"``, ``"focus"`` (focus fire on
    the weakest Blue unit) or a :data:`~microrts_env.envs.spec.ScriptedPolicy` callable), ``opponents`` (scripted
    names: each episode draws its opponent from them), ``max_cycles`` (3000),
    ``utt`` (0: the scenario's own unit table; 1, 2, 3), ``random_start`` (False), ``start_jitter`` (2),
    ``partial_obs`` (False: Blue sees, targets and observes only enemies within its units' sight radii, as MicroRTS
    partial observability; the scripted Red team and the reward terms keep the full state), ``reward_weights`` (a
    partial dict of component weights), ``action_mode`` (``"tactical"`` / ``"primitive"``), ``obs_type``
    (``"vector"`` / ``"grid"``), ``pathfinder`` (``"astar"`` / ``"bfs"``), ``rng`` (``"fast"`` / ``"java"``: the
    engine's generator, ``"java"`` for MicroRTS's own seeded draws); or all of them at once as
    ``episode_spec`` (an ``EpisodeSpec``, instead of those keywords). How the episode is
    presented: ``render_mode`` (``"human"`` prints the ``ansi`` board at every reset and step, ``"ansi"``,
    ``"rgb_array"``), ``flat_obs`` (False), ``black_death`` (False), ``record_trace`` (keep a TRACE_FORMAT.md trace
    of the current episode, see :meth:`trace_lines`).

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "ansi", "rgb_array"], "name": "microrts_tactical_v0", "render_fps": 10,
                "is_parallelizable": True}

    def __init__(self, scenario: ScenarioSource = None, *,
                 opponent: Union[str, ScriptedPolicy] = EpisodeSpec.opponent,
                 opponents: Sequence[str] = EpisodeSpec.opponents, max_cycles: int = EpisodeSpec.max_cycles,
                 action_mode: str = EpisodeSpec.action_mode, reward_weights: Mapping[str, float] | None = None,
                 render_mode: str | None = None, obs_type: str = EpisodeSpec.obs_type,
                 random_start: bool = EpisodeSpec.random_start, start_jitter: int = EpisodeSpec.start_jitter,
                 pathfinder: str = EpisodeSpec.pathfinder, record_trace: bool = False,
                 partial_obs: bool = EpisodeSpec.partial_obs, flat_obs: bool = False, black_death: bool = False,
                 utt: int = EpisodeSpec.utt, rng: str = EpisodeSpec.rng,
                 episode_spec: EpisodeSpec | None = None) -> None:
        episode = {"scenario": scenario, "opponent": opponent, "opponents": opponents, "max_cycles": max_cycles,
                   "utt": utt, "random_start": random_start, "start_jitter": start_jitter,
                   "partial_obs": partial_obs, "reward_weights": reward_weights, "action_mode": action_mode,
                   "obs_type": obs_type, "pathfinder": pathfinder, "rng": rng}
        if episode_spec is None:
            episode_spec = EpisodeSpec(**episode)
        elif not isinstance(episode_spec, EpisodeSpec):
            raise TypeError(f"episode_spec must be an EpisodeSpec, got {type(episode_spec).__name__}")
        else:
            unset = {"scenario": None, "reward_weights": None}
            clash = [k for k, v in episode.items() if v != unset.get(k, getattr(EpisodeSpec, k, None))]
            if clash:
                raise TypeError(f"give the episode either as episode_spec or as keywords, not both: {', '.join(clash)}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {self.metadata['render_modes']}")
        self.episode_spec = spec = episode_spec
        self.scenario, self.max_cycles = spec.game_scenario, spec.max_cycles
        self.action_mode, self.obs_type, self.render_mode = spec.action_mode, spec.obs_type, render_mode
        self.random_start, self.start_jitter, self.pathfinder = spec.random_start, spec.start_jitter, spec.pathfinder
        self.partial_obs, self.reward_weights = spec.partial_obs, dict(spec.reward_weights)
        self.record_trace, self.flat_obs, self.black_death = bool(record_trace), bool(flat_obs), bool(black_death)
        self.noop_action = NOOP_ACTIONS[spec.action_mode]
        self._opponent_fn: ScriptedPolicy | None = None if spec.scripted else spec.opponent  # type: ignore[assignment]
        self._opponent = spec.opponent if isinstance(spec.opponent, str) else "external"  # opponents: drawn at reset
        self._weights = spec.weights
        self.game = Game(self.scenario, "external" if spec.action_mode == "tactical" else "raw", self._opponent,
                         self.max_cycles, None, spec.pathfinder, spec.partial_obs, spec.rng)
        units = self.game.state.units
        self._agent_unit = spec.agents()
        self.possible_agents = list(self._agent_unit)
        self.agents: list[str] = []
        n_actions = N_TACTICAL if spec.action_mode == "tactical" else N_PRIMITIVE
        self._action_spaces = {a: spaces.Discrete(n_actions) for a in self.possible_agents}
        self._observation_spaces = {a: self._make_observation_space(n_actions) for a in self.possible_agents}
        self.state_space = self._grid_space()
        self._n_enemy0 = sum(1 for u in self.scenario.units if u.player == 1 and u.type not in ("Base", "Barracks"))
        self._n_ally0 = len(self.possible_agents)
        self._hp = np.zeros(len(units), dtype=np.int64)
        self._waiting = np.zeros(len(units), dtype=np.int64)
        self._components = np.zeros((len(units), N_COMPONENTS), dtype=np.float64)
        self._np_random, _ = seeding.np_random(None)
        self._writer: TraceWriter | None = None
        self._trace: list[dict[str, Any]] = []

    # ---- spaces --------------------------------------------------------------------------------------------------
    def _grid_space(self) -> spaces.Box:
        return spaces.Box(0.0, 1.0, (self.scenario.height, self.scenario.width, len(GRID_PLANES)), np.float32)

    def _make_observation_space(self, n_actions: int) -> spaces.Space:
        if self.obs_type == "grid":
            obs = self._grid_space()
        else:
            table = self.game.state.utt
            ratio = max([1.0] + [h / table[L.TYPE_NAMES.index(u.type), L.T_HP]
                                 for u, h in zip(self.scenario.units, self.scenario.unit_hp())])
            low = np.full(N_FEATURES, -1.0, dtype=np.float32)
            high = np.ones(N_FEATURES, dtype=np.float32)
            for i, name in enumerate(FEATURE_NAMES):
                if name.endswith("hp_ratio"):
                    high[i] = ratio
                if not name.endswith(("_dx", "_dy")):
                    low[i] = 0.0
            obs = spaces.Box(low, high, dtype=np.float32)
        if self.flat_obs:
            return obs
        return spaces.Dict({"observation": obs, "action_mask": spaces.Box(0, 1, (n_actions,), np.int8)})

    def observation_space(self, agent: str) -> spaces.Space:
        """The (cached) observation space of ``agent``."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        """The (cached) action space of ``agent``."""
        return self._action_spaces[agent]

    # ---- API -------------------------------------------------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        """Start a new episode; ``seed`` seeds, in this order, the engine's PRNG, the episode's opponent (with
        ``opponents``) and the start positions (``random_start``)."""
        if seed is not None:
            self._np_random, _ = seeding.np_random(seed)
        engine_seed = int(self._np_random.integers(2**63 - 1))
        if self.episode_spec.opponents:
            self._opponent = self.episode_spec.draw_opponent(self._np_random)
        if self.random_start:
            scenario = self.scenario.jittered(self._np_random, self.start_jitter)
            self.game = Game(scenario, L.POLICY_NAMES[self.game.policies[0]], self._opponent, self.max_cycles,
                             engine_seed, self.pathfinder, self.partial_obs, self.episode_spec.rng)
        else:
            self.game.reset(engine_seed)
            self.game.policies = (self.game.policies[0], policy_id(self._opponent))
        self.agents = list(self.possible_agents)
        self._components[:] = 0.0
        self._results = {a: "no_action" for a in self.agents}
        if self.record_trace:
            s = self.game.state.scenario
            header = trace_header(s, L.POLICY_NAMES[self.game.policies[0]], self._opponent, self.pathfinder,
                                  self.max_cycles, engine_seed, self.episode_spec.rng)
            self._writer = TraceWriter(self.game, header)
            self._trace = [header]
        if self.render_mode == "human":
            self.render()
        return self._observations(self.agents), self._infos(self.agents)

    def step(self, actions: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """Advance one game cycle with the given actions of (some of) the live agents (actions of agents that left
        the episode are ignored)."""
        if not self.agents:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        s = self.game.state
        raw: list[tuple[int, int, int, int, int]] = []
        self._results = results = {a: "no_action" if s.units[self._agent_unit[a], L.U_ALIVE] else "dead"
                                   for a in self.agents}
        for agent, action in actions.items():
            if agent not in self._agent_unit:
                raise ValueError(f"unknown agent {agent!r}; agents are {self.possible_agents}")
            if agent in results:
                index = self._action_index(agent, action)
                if results[agent] == "no_action":
                    results[agent] = self._apply(self._agent_unit[agent], index, raw)
        if self.action_mode == "primitive":
            self.game.set_actions(0, raw)
        else:
            for agent, result in results.items():  # an idle agent without an action gets no order: it waits NONE(10)
                u = self._agent_unit[agent]
                if result == "no_action" and s.units[u, L.U_A_TYPE] == L.A_IDLE:
                    s.units[u, L.U_AA_TYPE] = L.AA_NONE
        if self._opponent_fn is not None:
            self._opponent_fn(self.game, 1)
        self.game.give_orders()
        if self._writer is not None:
            self._trace.append(self._writer.cycle_line())
        snapshot_tick(s.arrays, self._hp, self._waiting)
        over = self.game.cycle()
        if self._writer is not None:
            self._writer.after_cycle()
        tick_rewards(s.arrays, self._hp, self._waiting, 0, self._weights, self._components)
        truncated = not over and s.time >= self.max_cycles
        agents = self.agents
        rewards = {a: float(unit_reward(self._components, self._agent_unit[a])) for a in agents}
        if self.black_death:
            terminations = {a: over for a in agents}
        else:
            terminations = {a: bool(over or s.units[self._agent_unit[a], L.U_ALIVE] == 0) for a in agents}
        truncations = {a: truncated for a in agents}
        observations = self._observations(agents)
        infos = self._infos(agents)
        self.agents = [a for a in agents if not (terminations[a] or truncations[a])]
        if self._writer is not None and not self.agents:
            self._trace += [self._writer.cycle_line(final=True), self._writer.summary()]
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def _action_index(self, agent: str, action: Any) -> int:
        """``action`` as an int in the agent's space: Python / numpy / torch integer scalars are accepted."""
        n = self._action_spaces[agent].n
        try:
            if isinstance(action, (bool, np.bool_)):
                raise TypeError
            index = operator.index(action)
        except TypeError:
            raise ValueError(f"action {action!r} of agent {agent!r} is not an integer ({type(action).__name__}); "
                             f"expected an int in 0..{n - 1}") from None
        if not 0 <= index < n:
            raise ValueError(f"action {action!r} of agent {agent!r} is outside Discrete({n})")
        return index

    def _apply(self, u: int, action: int, raw: list) -> str:
        s = self.game.state
        if self.action_mode == "tactical":
            return RESULT_NAMES[apply_tactical(s.arrays, u, action)]
        if s.units[u, L.U_A_TYPE] != L.A_IDLE:
            return "ignored_busy"
        if action == 0:
            raw.append((u, L.A_NONE, 1, 0, 0))
        elif action <= 4:
            raw.append((u, L.A_MOVE, action - 1, 0, 0))
        else:
            k = action - 5
            dx, dy = k % 7 - _WINDOW, k // 7 - _WINDOW
            raw.append((u, L.A_ATTACK, 0, int(s.units[u, L.U_X]) + dx, int(s.units[u, L.U_Y]) + dy))
        return "issued"

    # ---- observations and infos ------------------------------------------------------------------------------------
    def action_mask(self, agent: str) -> np.ndarray:
        """The int8 mask of ``agent``'s actions now (1 = applies), as in its observation or info; the no-op
        ``noop_action`` is always 1, and the only 1 while the unit is busy (or dead)."""
        if agent not in self._agent_unit:
            raise ValueError(f"unknown agent {agent!r}; agents are {self.possible_agents}")
        return self._mask(self._agent_unit[agent])

    def _mask(self, u: int) -> np.ndarray:
        s = self.game.state
        if self.action_mode == "tactical":
            mask = np.zeros(N_TACTICAL, dtype=np.int8)
            tactical_mask(s.arrays, u, mask)  # all zero for a busy or dead unit
        else:
            mask = np.zeros(N_PRIMITIVE, dtype=np.int8)
            if s.units[u, L.U_ALIVE] == 1 and s.units[u, L.U_A_TYPE] == L.A_IDLE:
                for d in range(4):
                    mask[1 + d] = can_execute(s.arrays, u, L.A_MOVE, d, 0, 0)
                ux, uy = int(s.units[u, L.U_X]), int(s.units[u, L.U_Y])
                for k in range(49):
                    dx, dy = k % 7 - _WINDOW, k // 7 - _WINDOW
                    mask[5 + k] = can_execute(s.arrays, u, L.A_ATTACK, 0, ux + dx, uy + dy)
        mask[self.noop_action] = 1  # always legal; the only legal action of a busy or dead unit
        return mask

    def _features(self, u: int) -> np.ndarray:
        s = self.game.state
        if self.obs_type == "grid":
            return self._grid(u) if s.units[u, L.U_ALIVE] else np.zeros(self.state_space.shape, dtype=np.float32)
        out = np.zeros(N_FEATURES, dtype=np.float32)
        unit_features(s.arrays, u, self.scenario.width, self.scenario.height, self._n_enemy0,
                        self._n_ally0, self.max_cycles, out)
        return out

    def _grid(self, u: int | None) -> np.ndarray:
        """The board planes seen by agent unit ``u`` (enemies out of Blue's sight left off under partial
        observability), or the whole board for ``u=None`` (the state)."""
        s = self.game.state
        fog = self.partial_obs and u is not None
        w, h = self.scenario.width, self.scenario.height
        planes = np.zeros((h, w, len(GRID_PLANES)), dtype=np.float32)
        planes[..., 5] = 1.0
        planes[..., 8] = 1.0
        planes[..., 20] = s.grid[L.GR_TERRAIN, : w * h].reshape(h, w)
        for i in s.alive():
            x, y, p = s.units[i, L.U_X], s.units[i, L.U_Y], s.units[i, L.U_PLAYER]
            if fog and p == 1 and not visible_to(s.arrays, 0, i):
                continue
            cellp = planes[y, x]
            cellp[min(max(int(s.units[i, L.U_HP]), 0), 4)] = 1.0
            cellp[5] = 0.0
            cellp[5 + (0 if p < 0 else 1 if p == 0 else 2)] = 1.0
            cellp[8] = 0.0
            cellp[9 + int(s.units[i, L.U_TYPE])] = 1.0
            a = int(s.units[i, L.U_A_TYPE])
            cellp[16 + {L.A_IDLE: 0, L.A_MOVE: 1, L.A_NONE: 2, L.A_ATTACK: 3}.get(a, 2)] = 1.0
        if u is not None and s.units[u, L.U_ALIVE]:
            planes[s.units[u, L.U_Y], s.units[u, L.U_X], 21] = 1.0
        return planes

    def _observations(self, agents: list[str]) -> dict[str, Any]:
        if self.flat_obs:
            return {a: self._features(self._agent_unit[a]) for a in agents}
        return {a: {"observation": self._features(self._agent_unit[a]), "action_mask": self._mask(self._agent_unit[a])}
                for a in agents}

    def game_tallies(self) -> dict[str, Any]:
        """The game's running tallies (``info["game"]``): ``cycle``, ``hp`` / ``damage_dealt`` / ``kills`` per
        team [Blue, Red] (lists of two ints), ``winner`` (a ``WINNER_*`` code, 0 while the game runs)."""
        s = self.game.state
        done = self.game.over or s.time >= self.max_cycles
        return {"cycle": int(s.time), "hp": [s.team_hp(0), s.team_hp(1)], "damage_dealt": s.tally(L.G_DAMAGE),
                "kills": s.tally(L.G_KILLS), "winner": winner_code(self.game.winner(), done)}

    def _infos(self, agents: list[str]) -> dict[str, dict[str, Any]]:
        game = self.game_tallies()
        units = self.game.state.units
        infos = {}
        for a in agents:
            u = self._agent_unit[a]
            infos[a] = {"unit_id": int(units[u, L.U_ID]), "alive": bool(units[u, L.U_ALIVE]),
                        "reward_components": dict(zip(COMPONENT_NAMES, self._components[u].tolist())),
                        "action_result": self._results[a], "game": dict(game)}
            if self.flat_obs:
                infos[a]["action_mask"] = self._mask(u)
        return infos

    # ---- rendering, traces, state ---------------------------------------------------------------------------------
    def render(self) -> str | np.ndarray | None:
        """``ansi``: the board as text; ``rgb_array``: an RGB frame (16 px per cell); ``human``: prints the text
        board (also done at every reset and step) and returns None."""
        if self.render_mode == "human":
            print(viewer.ansi(self.game.state))
            return None
        if self.render_mode == "ansi":
            return viewer.ansi(self.game.state)
        if self.render_mode == "rgb_array":
            return viewer.rgb_array(self.game.state)
        return None

    def state(self) -> np.ndarray:
        """A global view: the grid observation planes of the whole board (no agent cell marked)."""
        return self._grid(None)

    def trace_lines(self) -> list[dict[str, Any]]:
        """The current episode in TRACE_FORMAT.md (``record_trace=True``): header, a line per cycle, and once the
        episode ended the final line and the summary. Write them with :func:`microrts_env.trace.write_trace`."""
        if not self.record_trace:
            raise RuntimeError("trace_lines() needs record_trace=True")
        return list(self._trace)

    def close(self) -> None:
        """Nothing to release."""
