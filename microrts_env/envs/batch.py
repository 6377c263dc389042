"""Many games of one :class:`EpisodeSpec` stepped in one compiled call: the engine under the vector envs.

Every array of every game is a row of one preallocated array (:class:`Games`, :class:`Outputs`), as PufferLib's
native envs hold their buffers. :func:`step_games` runs :func:`~microrts_env.envs.step.step` for each game and
resets finished ones inside the same loop, drawing each reset's engine seed and random start from the game's own
copy of a ``numpy.random.Generator`` (:mod:`microrts_env.engine.seedseq`): game i reset with seed ``s`` plays what
``MicroRTS/Tactical-v0`` reset with ``s`` plays, episode after episode. :class:`BatchCore` allocates the arrays and
drives the kernels.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from gymnasium.utils import seeding

from .._jit import kernel, leaf_kernel, record, specialise
from ..engine.game import policy_id
from ..engine.jrandom import seed_ai_streams, seed_streams
from ..engine.layout import (
    G_H,
    G_JAVA_AI_RNG,
    G_JAVA_RNG,
    G_N,
    G_RNG,
    G_RNG_KIND,
    G_W,
    GR_OCC,
    GR_TERRAIN,
    RNG_JAVA,
    U_X,
    U_Y,
)
from ..engine.prng import seed_words_kernel
from ..engine.seedseq import ENGINE_SEEDS, GENERATOR_WORDS, SCRATCH_WORDS, generator_integers, load_generator
from ..engine.state import GameState, State, copy_1d, copy_2d, restore, unit_capacity
from ..validation import checked_integer
from .core import n_actions, obs_rows, red_policy, step_setup
from .spec import OPPONENT_NAMES, EpisodeSpec
from .step import (
    P_P1,
    TALLY_FIELDS,
    TL_CYCLE,
    TL_OVER,
    TL_TERMINATED,
    TL_TRUNCATED,
    StepBuffers,
    StepSetup,
    observe_reset,
    step,
)

# ---- BatchSetup.params -----------------------------------------------------------------------------------------
B_JITTER, B_TIME_LIMIT, B_TEAM, B_SAME_STEP = range(4)
B_FIELDS = 4
"""``B_JITTER`` the random start's radius (-1: none); ``B_TIME_LIMIT`` a step count that truncates an episode as
Gymnasium's ``TimeLimit`` does (0: none); ``B_TEAM`` 1 when an episode ends with its last agent (the Gymnasium env's
rule), 0 at game over only (the parallel env's, black death); ``B_SAME_STEP`` 1 to reset a finished game in the
step that finished it (its last outputs kept in the ``final`` outputs), 0 to reset it at the next step."""


@record(split={"units": 1, "grid": 1, "glob": 1})
class BatchSetup(NamedTuple):
    """What every game of a batch starts from and how it is reset.

    * ``units``, ``grid``, ``glob``: the state at time 0 (``GameState.initial``) of each layout of
      ``EpisodeSpec.game_scenarios`` (leading axis: the layout; one drawn for each episode when there are several);
      ``utt`` their unit table.
    * ``params`` int64 ``[B_FIELDS]``: ``B_*``.
    * ``opponents`` int64 ``[n]``: the policies (``layout.P_*``) of ``EpisodeSpec.opponents``, one drawn for each
      episode; empty: every episode plays ``EpisodeSpec.opponent``.
    * ``values`` int64 ``[1]`` and ``scratch`` int64 ``[seedseq.SCRATCH_WORDS]``: the seeding kernels' scratch.
    """

    units: np.ndarray
    grid: np.ndarray
    glob: np.ndarray
    utt: np.ndarray
    params: np.ndarray
    opponents: np.ndarray
    values: np.ndarray
    scratch: np.ndarray


@record(
    split={
        name: 1 for name in ("units", "grid", "glob", "pa", "events", "order", "actions", "hp", "waiting", "generators")
    }
)
class Games(NamedTuple):
    """The games' state and inputs, game i in row i: the :class:`~microrts_env.engine.state.State` arrays
    (``units``, ``grid``, ``glob``, ``pa``, ``events``), the :class:`~microrts_env.envs.step.StepBuffers` inputs and
    scratch (``order``, ``actions``, ``hp``, ``waiting``), each game's reset generator (int64
    ``[seedseq.GENERATOR_WORDS]``), the policy Red plays in its episode (``red``, ``layout.P_*``), whether it
    resets at the next step (``needs_reset``, bool) and the layout its episode plays (``layout``, an index in
    ``EpisodeSpec.game_scenarios``)."""

    units: np.ndarray
    grid: np.ndarray
    glob: np.ndarray
    pa: np.ndarray
    events: np.ndarray
    order: np.ndarray
    actions: np.ndarray
    hp: np.ndarray
    waiting: np.ndarray
    generators: np.ndarray
    red: np.ndarray
    needs_reset: np.ndarray
    layout: np.ndarray


@record(split={"obs": 2, "masks": 2, "components": 1, "rewards": 1, "results": 1, "tallies": 1, "alive": 1})
class Outputs(NamedTuple):
    """What a step leaves, game i in row i: the outputs of game i's
    :class:`~microrts_env.envs.step.StepBuffers` (the fields of the same names), its team reward and its end flags."""

    obs: np.ndarray
    """float32 ``[num_envs, rows, size]``: the agents' observations."""
    masks: np.ndarray
    """int8 ``[num_envs, n_agents, n_actions]``: the agents' legal actions."""
    components: np.ndarray
    """float64 ``[num_envs, n_units, N_COMPONENTS]``: every Blue unit's weighted Table 2 terms of the last tick."""
    rewards: np.ndarray
    """float64 ``[num_envs, n_agents]``: the agents' rewards."""
    results: np.ndarray
    """int64 ``[num_envs, n_agents]``: the ``actions.RESULT_NAMES`` codes of the agents' actions."""
    tallies: np.ndarray
    """int64 ``[num_envs, TALLY_FIELDS]``: the games' ``TL_*`` tallies."""
    alive: np.ndarray
    """int64 ``[num_envs, n_agents]``: whether each agent's unit is alive."""
    team_rewards: np.ndarray
    """float64 ``[num_envs]``: the sum of the agents' rewards."""
    terminations: np.ndarray
    """bool ``[num_envs]``: the episode terminated at this step."""
    truncations: np.ndarray
    """bool ``[num_envs]``: the episode was truncated at this step."""


# ---- kernels -----------------------------------------------------------------------------------------------------
@leaf_kernel
def _game(g: Games, b: BatchSetup, i: int) -> State:
    return State(g.units[i], g.grid[i], g.glob[i], b.utt, g.pa[i], g.events[i])


@leaf_kernel
def _buffers(g: Games, o: Outputs, i: int) -> StepBuffers:
    return StepBuffers(
        g.order[i],
        g.actions[i],
        o.obs[i],
        o.masks[i],
        o.components[i],
        o.rewards[i],
        o.results[i],
        o.tallies[i],
        o.alive[i],
        g.hp[i],
        g.waiting[i],
    )


@leaf_kernel
def _copy_rows(src: np.ndarray, dst: np.ndarray) -> None:
    """``dst[:, :] = src`` for two 2-D arrays of the same shape that kernels index row by row (split fields)."""
    for r in range(len(src)):
        copy_1d(src[r], dst[r])


@leaf_kernel
def _jitter(s: State, gen: np.ndarray, radius: int) -> None:
    """``Scenario.jittered``: every unit, in unit-list order, moves to a random free cell within Chebyshev distance
    ``radius`` (its own cell included; free = no wall, no unit, units already moved counted where they went), the
    cell drawn as ``options[rng.integers(len(options))]`` with the options row by row."""
    units, grid, glob = s.units, s.grid, s.glob
    w, h = glob[G_W], glob[G_H]
    for u in range(glob[G_N]):
        x0, y0 = units[u, U_X], units[u, U_Y]
        grid[GR_OCC, x0 + y0 * w] = -1
        y_lo, y_hi = max(0, y0 - radius), min(h, y0 + radius + 1)
        x_lo, x_hi = max(0, x0 - radius), min(w, x0 + radius + 1)
        count = 0
        for y in range(y_lo, y_hi):
            for x in range(x_lo, x_hi):
                if grid[GR_TERRAIN, x + y * w] == 0 and grid[GR_OCC, x + y * w] < 0:
                    count += 1
        pick = generator_integers(gen, count)
        for y in range(y_lo, y_hi):
            for x in range(x_lo, x_hi):
                if grid[GR_TERRAIN, x + y * w] == 0 and grid[GR_OCC, x + y * w] < 0:
                    if pick == 0:
                        units[u, U_X] = x
                        units[u, U_Y] = y
                        grid[GR_OCC, x + y * w] = u
                    pick -= 1


@leaf_kernel
def _seed_engine(s: State, b: BatchSetup, seed: int) -> None:
    """``GameState.seed(seed)`` for a seed in ``[0, ENGINE_SEEDS)``: the fast generator's words (which the random
    AIs draw from too), or the java generator's ``new Random(seed)`` / ``new Random(seed + 1)`` states and the
    random AIs' streams (``jrandom.seed_ai_streams``)."""
    if s.glob[G_RNG_KIND] == RNG_JAVA:
        seed_streams(seed, s.glob, G_JAVA_RNG)
        seed_ai_streams(seed, s.glob, G_JAVA_AI_RNG)
    else:
        b.values[0] = seed
        seed_words_kernel(b.values, 1, s.glob, G_RNG, b.scratch)


@leaf_kernel
def _reset_game(g: Games, o: Outputs, b: BatchSetup, setup: StepSetup, i: int) -> None:
    """Game i back to time 0 as ``EnvCore.reset`` does with the game's generator: the draws of
    ``core.episode_start`` in its order (the engine seed, then the opponent with ``b.opponents``, then the layout
    when ``b.units`` holds several, then the random start), then the engine's generator seeded; its buffers as at a
    reset. The team reward and the episode-end flags are left to the caller."""
    s = _game(g, b, i)
    gen = g.generators[i]
    engine_seed = generator_integers(gen, ENGINE_SEEDS)
    if len(b.opponents) > 0:
        g.red[i] = b.opponents[generator_integers(gen, len(b.opponents))]
    k = generator_integers(gen, len(b.units))  # one layout: no draw
    g.layout[i] = k
    restore(State(b.units[k], b.grid[k], b.glob[k], b.utt, s.pa, s.events), s)
    if b.params[B_JITTER] >= 0:
        _jitter(s, gen, b.params[B_JITTER])
    _seed_engine(s, b, engine_seed)
    observe_reset(s, setup, _buffers(g, o, i))
    g.needs_reset[i] = False


@kernel
def reset_games(g: Games, o: Outputs, b: BatchSetup, setup: StepSetup) -> None:
    """Reset every game (:func:`_reset_game`): no reward, not terminated, not truncated."""
    for i in range(len(g.needs_reset)):
        _reset_game(g, o, b, setup, i)
        o.team_rewards[i] = 0.0
        o.terminations[i] = False
        o.truncations[i] = False


@kernel
def step_games(g: Games, o: Outputs, final: Outputs, b: BatchSetup, setup: StepSetup) -> None:
    """One env step of every game on ``g.actions``. A game that ended at the previous step is reset instead
    (Gymnasium's next-step autoreset: no reward, not terminated, not truncated); with ``B_SAME_STEP`` a game that
    ends now has its outputs copied to ``final`` and is reset at once (its reward and end flags kept)."""
    limit = b.params[B_TIME_LIMIT]
    for i in range(len(g.needs_reset)):
        if g.needs_reset[i]:
            _reset_game(g, o, b, setup, i)
            o.team_rewards[i] = 0.0
            o.terminations[i] = False
            o.truncations[i] = False
            continue
        f = _buffers(g, o, i)
        setup.params[P_P1] = g.red[i]  # the policy of this game's episode (the step setup is shared)
        step(_game(g, b, i), setup, f)
        team = 0.0
        for k in range(len(f.rewards)):
            team += f.rewards[k]
        o.team_rewards[i] = team
        t = f.tallies
        ended = t[TL_TERMINATED] == 1 if b.params[B_TEAM] == 1 else t[TL_OVER] == 1
        o.terminations[i] = ended
        o.truncations[i] = (t[TL_TRUNCATED] == 1 and not ended) or (limit > 0 and t[TL_CYCLE] >= limit)
        if not (o.terminations[i] or o.truncations[i]):
            continue
        if b.params[B_SAME_STEP] == 0:
            g.needs_reset[i] = True
            continue
        _copy_rows(o.obs[i], final.obs[i])
        _copy_rows(o.masks[i], final.masks[i])
        copy_2d(o.components[i], final.components[i])
        copy_1d(o.rewards[i], final.rewards[i])
        copy_1d(o.results[i], final.results[i])
        copy_1d(o.tallies[i], final.tallies[i])
        copy_1d(o.alive[i], final.alive[i])
        _reset_game(g, o, b, setup, i)
        copy_1d(final.rewards[i], o.rewards[i])  # the step's rewards are the finished episode's last


# ---- the Python side ---------------------------------------------------------------------------------------------
SeedArg = Any
"""What ``reset(seed=...)`` takes: None, an int >= 0 (game i gets ``seed + i``) or a sequence of ``num_envs`` ints
>= 0 or None (None: the game's generator goes on, or fresh OS entropy at the first reset)."""


def _batch(n: int, a: np.ndarray) -> np.ndarray:
    """``n`` copies of ``a`` stacked in one new C-contiguous array."""
    return np.repeat(a[None], n, axis=0)


def outputs(num_envs: int, spec: EpisodeSpec, obs_kind: int) -> Outputs:
    """Zeroed :class:`Outputs` of ``num_envs`` games of ``spec`` (``num_envs`` may be 0: an unused ``final``)."""
    n_agents, n_units = len(spec.agents()), unit_capacity(spec.game_scenario)
    return Outputs(
        np.zeros((num_envs, *obs_rows(spec, obs_kind)), dtype=np.float32),
        np.zeros((num_envs, n_agents, n_actions(spec)), dtype=np.int8),
        np.zeros((num_envs, n_units, 8)),
        np.zeros((num_envs, n_agents)),
        np.zeros((num_envs, n_agents), dtype=np.int64),
        np.zeros((num_envs, TALLY_FIELDS), dtype=np.int64),
        np.zeros((num_envs, n_agents), dtype=np.int64),
        np.zeros(num_envs),
        np.zeros(num_envs, dtype=bool),
        np.zeros(num_envs, dtype=bool),
    )


def check_num_envs(num_envs: Any) -> int:
    """``num_envs`` as an int >= 1, else a ValueError saying why."""
    return checked_integer(num_envs, 1, "num_envs must be a positive integer")


def _games(n: int, start: State, n_agents: int, red: int) -> Games:
    """``n`` games at ``start`` (a game's initial ``State``), each with ``n_agents`` agents and Red's policy
    ``red`` (``layout.P_*``); their step counters, seeds and flags zero."""
    return Games(
        _batch(n, start.units),
        _batch(n, start.grid),
        _batch(n, start.glob),
        _batch(n, start.pa),
        _batch(n, start.events),
        _batch(n, np.arange(n_agents, dtype=np.int64)),
        np.zeros((n, n_agents), dtype=np.int64),
        np.zeros((n, len(start.units)), dtype=np.int64),
        np.zeros((n, len(start.units)), dtype=np.int64),
        np.zeros((n, GENERATOR_WORDS), dtype=np.int64),
        np.full(n, red, dtype=np.int64),
        np.zeros(n, dtype=bool),
        np.zeros(n, dtype=np.int64),
    )


def _observation_buffer(obs: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """A caller's observation buffer viewed as ``shape``; a ValueError unless it is a writeable C-contiguous float32
    array of that many elements."""
    size = int(np.prod(shape))
    if obs.dtype != np.float32 or not obs.flags.c_contiguous or not obs.flags.writeable or obs.size != size:
        raise ValueError(
            f"the observation buffer must be a writeable C-contiguous float32 array of {size} "
            f"elements, got {obs.dtype} {obs.shape}"
        )
    return obs.reshape(shape)


class BatchCore:
    """``num_envs`` games of ``spec``: the arrays (``games``, ``out``, ``final``) and the compiled reset and step.

    Args:
        spec: the episode; its opponent must be a scripted policy by name (a Python callable cannot run in the
            compiled loop).
        num_envs: the number of games, >= 1.
        obs_kind: ``step.OBS_*``.
        team: end an episode when its last agent dies (the Gymnasium env) rather than at game over only.
        same_step: reset a finished game in the step that finished it (``final`` keeps its last outputs).
        time_limit: truncate an episode after this many steps (Gymnasium's ``TimeLimit``; None: no limit).
        obs: the array the kernels write the observations into (float32, C-contiguous, ``num_envs * rows * size``
            elements, e.g. a PufferLib buffer); None: one of its own.
    """

    def __init__(
        self,
        spec: EpisodeSpec,
        num_envs: int,
        obs_kind: int,
        *,
        team: bool,
        same_step: bool,
        time_limit: int | None,
        obs: np.ndarray | None = None,
    ) -> None:
        if not spec.scripted:
            raise ValueError(
                "the vector envs step every game in compiled code, so Red must be a scripted policy by "
                f"name ({', '.join(OPPONENT_NAMES)}) or a list of them (opponents), not a Python "
                "callable"
            )
        self.spec, self.num_envs = spec, check_num_envs(num_envs)
        starts = [
            GameState.from_scenario(sc, pathfinder=spec.pathfinder, fog=spec.partial_obs, rng=spec.rng).initial
            for sc in spec.game_scenarios
        ]
        start = starts[0]
        n = self.num_envs
        self.games = _games(n, start, len(spec.agents()), policy_id(red_policy(spec.opponent)))
        self.out = outputs(n, spec, obs_kind)
        if obs is not None:
            self.out = self.out._replace(obs=_observation_buffer(obs, self.out.obs.shape))
        self.final = outputs(n if same_step else 0, spec, obs_kind)
        params = np.zeros(B_FIELDS, dtype=np.int64)
        params[B_JITTER] = spec.start_jitter if spec.random_start else -1
        params[B_TIME_LIMIT] = time_limit or 0
        params[B_TEAM], params[B_SAME_STEP] = team, same_step
        opponents = np.array([policy_id(name) for name in spec.opponents], dtype=np.int64)
        self.batch = BatchSetup(
            np.stack([st.units for st in starts]),
            np.stack([st.grid for st in starts]),
            np.stack([st.glob for st in starts]),
            start.utt,
            params,
            opponents,
            np.zeros(1, dtype=np.int64),
            np.zeros(SCRATCH_WORDS, dtype=np.int64),
        )
        self.setup = step_setup(spec, obs_kind)
        self._seeded = False

    @functools.cached_property
    def _reset(self) -> Callable[[Games, Outputs, BatchSetup, StepSetup], None]:
        """:func:`reset_games` compiled for this batch's record types (no per-call type dispatch)."""
        return specialise(reset_games, self.games, self.out, self.batch, self.setup)

    @functools.cached_property
    def _step(self) -> Callable[[Games, Outputs, Outputs, BatchSetup, StepSetup], None]:
        """:func:`step_games` compiled for this batch's record types."""
        return specialise(step_games, self.games, self.out, self.final, self.batch, self.setup)

    def __getstate__(self) -> dict[str, Any]:
        """What pickles: all but the compiled entry points, which do not pickle and are made again when next used."""
        return {k: v for k, v in self.__dict__.items() if k not in ("_reset", "_step")}

    def reset(self, seed: SeedArg = None) -> None:
        """Reset every game; ``seed`` (:data:`SeedArg`) reseeds the generators of the games it names."""
        for i, s in enumerate(self.seeds(seed)):
            if s is not None or not self._seeded:
                rng, _ = seeding.np_random(s)
                load_generator(rng, self.games.generators[i])
        self._seeded = True
        self._reset(self.games, self.out, self.batch, self.setup)

    def step(self, actions: np.ndarray) -> None:
        """One step of every game on ``actions`` (int ``[num_envs, n_agents]``, already checked)."""
        np.copyto(self.games.actions, actions, casting="unsafe")
        self._step(self.games, self.out, self.final, self.batch, self.setup)

    def seeds(self, seed: SeedArg) -> list[int | None]:
        """The seed of each game for ``reset(seed=seed)``; a ValueError names a bad one."""
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (list, tuple)):
            if len(seed) != self.num_envs:
                raise ValueError(f"reset(seed=...) got {len(seed)} seeds for {self.num_envs} games")
            return [None if s is None else _seed_int(s) for s in seed]
        first = _seed_int(seed)
        return [first + i for i in range(self.num_envs)]

    def state(self, i: int) -> GameState:
        """Game i as a :class:`GameState` over its rows (for rendering; the arrays are shared, not copied)."""
        g = self.games
        state = State(g.units[i], g.grid[i], g.glob[i], self.batch.utt, g.pa[i], g.events[i])
        return GameState(self.spec.game_scenarios[g.layout[i]], state)


def _seed_int(seed: Any) -> int:
    return checked_integer(seed, 0, "a seed must be a non-negative integer or None")
