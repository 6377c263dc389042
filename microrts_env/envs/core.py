"""One game of an :class:`EpisodeSpec` stepped through the compiled step kernels: what the single envs share.

:class:`EnvCore` owns the game, the step buffers (:class:`~microrts_env.envs.step.StepBuffers`) and the reset
generator; the PettingZoo and Gymnasium faces turn its buffers into their dicts and arrays. A reset draws the engine
seed and the random start from a ``numpy.random.Generator`` (``gymnasium.utils.seeding.np_random``), the
reference the vector envs' compiled resets are tested against.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding

from .._jit import specialise
from ..engine import layout as L
from ..engine.game import Game, policy_id
from ..engine.scenario import Scenario
from ..engine.seedseq import ENGINE_SEEDS
from ..engine.state import State, unit_capacity
from ..engine.utt import unit_type_table
from ..trace import TraceWriter, trace_header
from .actions import IDLE, N_PRIMITIVE, N_TACTICAL
from .observations import FEATURE_NAMES, GRID_PLANES, N_FEATURES
from .spec import EpisodeSpec, ScriptedPolicy
from .step import (
    OBS_FEATURES,
    OBS_TEAM_GRID,
    P_FIELDS,
    P_FOG,
    P_MAX_CYCLES,
    P_N_ALLY0,
    P_N_ENEMY0,
    P_N_ENEMY1,
    P_NOOP,
    P_OBS,
    P_P0,
    P_P1,
    P_PRIMITIVE,
    P_RED_AGENTS,
    StepBuffers,
    StepSetup,
    apply_actions,
    new_buffers,
    observe,
    observe_reset,
    run_cycle,
    score,
    step,
)

NOOP_ACTIONS = {"tactical": IDLE, "primitive": 0}
"""The action that the mask always offers, per ``action_mode`` (``TacticalParallelEnv.noop_action``): for a busy
unit (and a dead one under ``black_death``) it is the only legal action and it is ignored, so the unit keeps its
current order; for an idle unit it means what it always means (IDLE: MicroRTS Idle; primitive 0: NONE(1))."""


class EpisodeStart(NamedTuple):
    """What a reset draws from the env's generator (:func:`episode_start`)."""

    engine_seed: int
    """The engine's seed, in ``[0, seedseq.ENGINE_SEEDS)``."""
    opponent: str | ScriptedPolicy
    """Red's policy for the episode (``EpisodeSpec.draw_opponent``)."""
    scenario: Scenario | None
    """The jittered start (``Scenario.jittered``) with ``random_start``, else None (the drawn layout as it is)."""
    scenario_index: int = 0
    """The episode's layout, an index in ``EpisodeSpec.game_scenarios`` (``EpisodeSpec.draw_scenario``)."""


def draw_engine_seed(np_random: np.random.Generator) -> int:
    """A reset's first draw from the env's generator: the engine seed, ``np_random.integers(ENGINE_SEEDS)``."""
    return int(np_random.integers(ENGINE_SEEDS))


def episode_start(spec: EpisodeSpec, np_random: np.random.Generator) -> EpisodeStart:
    """The draws of a reset from ``np_random`` (``gymnasium.utils.seeding.np_random(seed)``), in their order: the
    engine seed (:func:`draw_engine_seed`), then the opponent (with ``opponents``), then the layout (with
    ``scenarios``), then the random start of that layout (with ``random_start``). Every path that plays an env's
    episode draws them here (the vector envs' compiled resets, ``batch._reset_game``, draw the same numbers in the
    same order from a copy of the generator)."""
    engine_seed = draw_engine_seed(np_random)
    opponent = spec.draw_opponent(np_random)
    index = spec.draw_scenario(np_random)
    scenario = spec.game_scenarios[index].jittered(np_random, spec.start_jitter) if spec.random_start else None
    return EpisodeStart(engine_seed, opponent, scenario, index)


def n_actions(spec: EpisodeSpec) -> int:
    """The number of actions of one agent: 4 tactical or 54 primitive."""
    return N_TACTICAL if spec.action_mode == "tactical" else N_PRIMITIVE


def blue_policy(spec: EpisodeSpec) -> str:
    """The engine policy of Blue (player 0): ``external`` (abstract actions) or ``raw`` (primitive unit actions)."""
    return "external" if spec.action_mode == "tactical" else "raw"


def red_policy(opponent: str | Callable[..., None]) -> str:
    """The engine policy of a Red ``opponent``: the scripted policy's name, or ``external`` for a Python callable."""
    return opponent if isinstance(opponent, str) else "external"


def red_engine_policy(spec: EpisodeSpec, opponent: str | Callable[..., None]) -> str:
    """The engine policy of Red in an episode of ``spec`` against ``opponent``: Blue's (:func:`blue_policy`) when
    Red's units are agents (``red="agents"``), else :func:`red_policy`."""
    return blue_policy(spec) if spec.two_teams else red_policy(opponent)


def initial_allies(scenario: Scenario) -> int:
    """Blue's non-building units at reset: what Red's ``enemies_alive_ratio`` divides by in the two-team env."""
    return sum(1 for u in scenario.units if u.player == 0 and u.type not in ("Base", "Barracks"))


def one_team(spec: EpisodeSpec, face: str) -> EpisodeSpec:
    """``spec``, for a face whose one controller plays Blue (the Gymnasium and vector envs); a ValueError if Red's
    units are agents too (``red="agents"``: the PettingZoo envs, ``parallel_env`` / ``env``)."""
    if spec.two_teams:
        raise ValueError(
            f"{face} plays Blue against a scripted Red; red='agents' (both teams learn) is an option of the "
            "PettingZoo envs, microrts_env.parallel_env / microrts_env.env"
        )
    return spec


def initial_enemies(scenario: Scenario) -> int:
    """Red's non-building units at reset: what the observation's ``enemies_alive_ratio`` divides by."""
    return sum(1 for u in scenario.units if u.player == 1 and u.type not in ("Base", "Barracks"))


def step_setup(spec: EpisodeSpec, obs_kind: int) -> StepSetup:
    """The step kernels' constants of ``spec`` with observations of kind ``obs_kind`` (``step.OBS_*``)."""
    scenario = spec.game_scenario
    params = np.zeros(P_FIELDS, dtype=np.int64)
    params[P_MAX_CYCLES] = spec.max_cycles
    params[P_N_ENEMY0] = initial_enemies(scenario)
    params[P_N_ALLY0] = len(spec.team_agents(0))
    params[P_P0] = policy_id(blue_policy(spec))
    params[P_P1] = policy_id(red_engine_policy(spec, spec.opponent))
    params[P_PRIMITIVE] = spec.action_mode == "primitive"
    params[P_OBS] = obs_kind
    params[P_NOOP] = NOOP_ACTIONS[spec.action_mode]
    params[P_FOG] = spec.partial_obs
    params[P_RED_AGENTS] = len(spec.team_agents(1)) if spec.two_teams else 0
    params[P_N_ENEMY1] = initial_allies(scenario)
    agents = np.array(list(spec.agents().values()), dtype=np.int64)
    return StepSetup(agents, np.array(spec.weights), params)


def obs_rows(spec: EpisodeSpec, obs_kind: int) -> tuple[int, int]:
    """The ``(rows, size)`` of a game's observation buffer."""
    size = (
        N_FEATURES
        if obs_kind == OBS_FEATURES
        else spec.game_scenario.width * spec.game_scenario.height * len(GRID_PLANES)
    )
    return (1 if obs_kind == OBS_TEAM_GRID else len(spec.agents())), size


def grid_space(spec: EpisodeSpec) -> spaces.Box:
    """The ``(H, W, 22)`` float32 Box of the board planes."""
    scenario = spec.game_scenario
    return spaces.Box(0.0, 1.0, (scenario.height, scenario.width, len(GRID_PLANES)), np.float32)


def feature_space(spec: EpisodeSpec) -> spaces.Box:
    """The Box of one agent's feature vector: offsets in [-1, 1], the rest in [0, 1], except hp ratios, which reach
    the largest scenario hp over the type's full hp (the MicroRTS maps give some units more), and the enemies'
    alive ratio, which reaches every enemy the game's resources could pay for over the enemies at reset (a
    full-game opponent produces units; ``state.unit_capacity``; in the two-team env over the smaller team at
    reset, one Box for both teams' agents)."""
    scenario = spec.game_scenario
    n_enemy0 = min(initial_enemies(scenario), initial_allies(scenario)) if spec.two_teams else initial_enemies(scenario)
    enemies = max(1.0, (n_enemy0 + unit_capacity(scenario) - len(scenario.units)) / max(n_enemy0, 1))
    table = unit_type_table(scenario.utt_version)
    ratio = max(
        [1.0]
        + [
            h / table[L.TYPE_NAMES.index(u.type), L.T_HP]
            for u, h in zip(scenario.units, scenario.unit_hp(), strict=True)
        ]
    )
    low = np.full(N_FEATURES, -1.0, dtype=np.float32)
    high = np.ones(N_FEATURES, dtype=np.float32)
    for i, name in enumerate(FEATURE_NAMES):
        if name.endswith("hp_ratio"):
            high[i] = ratio
        if name == "enemies_alive_ratio":
            high[i] = enemies
        if not name.endswith(("_dx", "_dy")):
            low[i] = 0.0
    return spaces.Box(low, high, dtype=np.float32)


def agent_observation_box(spec: EpisodeSpec) -> spaces.Box:
    """One agent's observation without its mask (the parallel envs): its features or the board planes."""
    return grid_space(spec) if spec.obs_type == "grid" else feature_space(spec)


def agent_observation_space(spec: EpisodeSpec, flat_obs: bool) -> spaces.Box | spaces.Dict:
    """One agent's observation space: :func:`agent_observation_box`, in a Dict with its ``action_mask`` unless
    ``flat_obs``."""
    obs = agent_observation_box(spec)
    if flat_obs:
        return obs
    return spaces.Dict({"observation": obs, "action_mask": spaces.Box(0, 1, (n_actions(spec),), np.int8)})


def team_observation_box(spec: EpisodeSpec) -> spaces.Box:
    """The observation of all Blue units seen by one controller (the Gymnasium envs) without the masks: the agents'
    feature rows ``(n_agents, 30)`` or the board planes with every agent's cell marked."""
    if spec.obs_type == "grid":
        return grid_space(spec)
    n = len(spec.agents())
    first = feature_space(spec)
    return spaces.Box(np.tile(first.low, (n, 1)), np.tile(first.high, (n, 1)), dtype=np.float32)


def team_observation_space(spec: EpisodeSpec, flat_obs: bool) -> spaces.Box | spaces.Dict:
    """The observation space of one controller: :func:`team_observation_box`, in a Dict with the masks
    ``(n_agents, n_actions)`` unless ``flat_obs``."""
    obs = team_observation_box(spec)
    if flat_obs:
        return obs
    masks = spaces.Box(0, 1, (len(spec.agents()), n_actions(spec)), np.int8)
    return spaces.Dict({"observation": obs, "action_mask": masks})


class EnvCore:
    """One game of ``spec`` and its step buffers (``buffers``; agent k is ``names[k]``).

    :meth:`reset` starts an episode, :meth:`play` runs one env step on the actions the caller wrote into
    ``buffers.actions`` (in the order ``buffers.order``); both leave the observations, masks, rewards, results and
    tallies in ``buffers``. With a Python opponent or ``record_trace`` a step runs as its phases, the opponent called
    and the trace line taken between them; otherwise it is one compiled call.
    """

    def __init__(self, spec: EpisodeSpec, obs_kind: int, record_trace: bool = False) -> None:
        self.spec = spec
        self.obs_kind = obs_kind
        self.record_trace = bool(record_trace)
        self.game = Game(
            spec.game_scenario,
            blue_policy(spec),
            red_engine_policy(spec, spec.opponent),
            spec.max_cycles,
            None,
            spec.pathfinder,
            spec.partial_obs,
            spec.rng,
        )
        self.agent_units = spec.agents()
        self.names = list(self.agent_units)
        self.unit_ids = [int(self.game.state.units[u, L.U_ID]) for u in self.agent_units.values()]
        self.setup = step_setup(spec, obs_kind)
        self.buffers = new_buffers(
            self.game.state.units.shape[0], len(self.names), n_actions(spec), obs_rows(spec, obs_kind)
        )
        self.np_random, _ = seeding.np_random(None)
        self.trace: list[dict[str, Any]] = []
        self._writer: TraceWriter | None = None
        self._opponent_fn: Callable[..., None] | None = None
        self._layouts = {0: self.game}  # a game per layout drawn so far (EpisodeSpec.game_scenarios' index)
        self.scenario_index = 0
        """The layout of the current episode, an index in ``EpisodeSpec.game_scenarios``."""

    def reset(self, seed: int | None = None) -> None:
        """Start a new episode: ``seed`` (else the generator's next draws) gives, in this order, the engine seed,
        the episode's opponent (with ``opponents``), its layout (with ``scenarios``) and, with ``random_start``, the
        start positions."""
        spec = self.spec
        if seed is not None:
            self.np_random, _ = seeding.np_random(seed)
        engine_seed, opponent, scenario, self.scenario_index = episode_start(spec, self.np_random)
        red = red_engine_policy(spec, opponent)
        self._opponent_fn = None if isinstance(opponent, str) else opponent
        self.setup.params[P_P1] = policy_id(red)
        if scenario is not None:
            self.game = Game(
                scenario,
                blue_policy(spec),
                red,
                spec.max_cycles,
                engine_seed,
                spec.pathfinder,
                spec.partial_obs,
                spec.rng,
            )
        else:
            self.game = self._layout_game(self.scenario_index)
            self.game.reset(engine_seed)
            self.game.policies = (self.game.policies[0], policy_id(red))
        if self.record_trace:
            header = trace_header(
                self.game.state.scenario,
                blue_policy(spec),
                red,
                spec.pathfinder,
                spec.max_cycles,
                engine_seed,
                spec.rng,
            )
            self._writer = TraceWriter(self.game, header)
            self.trace = [header]
        observe_reset(self.game.state.arrays, self.setup, self.buffers)

    def _layout_game(self, index: int) -> Game:
        """The game of layout ``index`` (``EpisodeSpec.game_scenarios``), built the first time it is drawn."""
        game = self._layouts.get(index)
        if game is None:
            spec = self.spec
            game = self._layouts[index] = Game(
                spec.game_scenarios[index],
                blue_policy(spec),
                red_policy(spec.opponent),
                spec.max_cycles,
                None,
                spec.pathfinder,
                spec.partial_obs,
                spec.rng,
            )
        return game

    @functools.cached_property
    def _step(self) -> Callable[[State, StepSetup, StepBuffers], bool]:
        """:func:`~microrts_env.envs.step.step` for this game's record types (no per-call type dispatch)."""
        return specialise(step, self.game.state.arrays, self.setup, self.buffers)

    def __getstate__(self) -> dict[str, Any]:
        """What pickles (a copy for another process, a checkpoint): all but the compiled entry point ``_step``, which
        does not pickle and is made again at the next step."""
        return {k: v for k, v in self.__dict__.items() if k != "_step"}

    def play(self) -> None:
        """One env step on ``buffers.actions`` (``game.over`` is updated)."""
        s, setup, f = self.game.state.arrays, self.setup, self.buffers
        if self._opponent_fn is None and self._writer is None:
            self.game.over = bool(self._step(s, setup, f))
            return
        apply_actions(s, setup, f)
        if self._opponent_fn is not None:
            self._opponent_fn(self.game, 1)
        self.game.give_orders()
        if self._writer is not None:
            self.trace.append(self._writer.cycle_line())
        self.game.over = bool(run_cycle(s, f))
        if self._writer is not None:
            self._writer.after_cycle()
        score(s, setup, f)
        observe(s, setup, f, self.game.over)

    def end_trace(self) -> None:
        """Close the recorded trace of an episode that just ended: its final line and summary."""
        if self._writer is not None:
            self.trace += [self._writer.cycle_line(final=True), self._writer.summary()]
            self._writer = None
