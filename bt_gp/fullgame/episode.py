"""Full-game BT episodes: Blue (player 0) plays one BT for every own unit, buildings included, against a MicroRTS
AI, through the AbstractionLayerAI (docs/evolution.md, "The full game").

Every cycle in which somebody can act, each Blue unit that can take an order (it is on the board and has no unit
action) ticks the tree in its full-game context (:func:`.context.fullgame_context`), gated by Algorithm 1 when the
gate is on; the order it issues goes through :func:`.orders.apply_order`, and a tick that issues none leaves the
unit waiting (NONE(10), as the tactical env); then both players' orders are issued (Blue as the engine's
``external`` policy: its abstract actions translated by ``translate_actions``) and the cycle runs. The cycle loop is
``microrts_env.engine.loop``'s, as ``engine.game.play`` runs it.

The gate (tabular only) keeps one Q-table of ``N_STATES`` x ``len(FULLGAME_KEYS)`` per episode, shared by Blue's
units and zero at every episode start. Its reward is the team's: ``r_t``, the change of F_base over cycle ``t``
(hit points on the board and hit points removed, both teams, buildings included: a unit produced raises it, a unit
lost lowers it). A unit's transition runs from one of its decisions to its next (its keys credited as
``rl.credit`` says, its reward the sum of ``r_t`` since), terminal when it dies or the game ends: the full game's
units are busy for many cycles (a Train, a Harvest trip), so a transition per decision rather than per cycle.

Two drivers play the same episodes: :func:`play_fullgame` (one compiled call, jumping over quiet stretches as
``engine.game.play`` does) and :func:`play_stepwise` (MicroRTS's plain loop through the ``engine.game.Game`` API,
one cycle per Python iteration, deciding on every cycle); the tests check that they agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from gymnasium.utils import seeding

from microrts_env import EpisodeSpec
from microrts_env._jit import kernel, record
from microrts_env.engine import layout as L
from microrts_env.engine.game import Game, policy_id
from microrts_env.engine.loop import issue_orders, jump_to, next_cycle, quiet_end
from microrts_env.engine.prng import seed_words
from microrts_env.engine.rules import cycle, winner
from microrts_env.engine.state import GameState, State
from microrts_env.envs.core import episode_start
from microrts_env.envs.rewards import state_f_base

from ..gate import CX_STATE, LOG_FIELDS, N_STATES, P_ALPHA, P_ENABLED, P_GAMMA, GateConfig, tick
from ..gate.tabular import td_update_keys
from ..trees.nodes import FULLGAME_KEYS
from .context import fullgame_context, new_context
from .orders import apply_order

N_FULLGAME_KEYS = len(FULLGAME_KEYS)
R_F_BASE, R_TOTAL, R_LENGTH, R_WINNER, R_DECISIONS, R_PRODUCED_BLUE, R_PRODUCED_RED = range(7)
R_FIELDS = 7
"""Columns of an episode's result row: F_base at the end, the total reward (``sum_t n_t r_t``, ``n_t`` Blue's
units on the board before cycle ``t``), the length in cycles, the winner (0 Blue, 1 Red, -1 draw or time-out),
Blue's tree ticks, and the units each player produced."""


@record
class Memory(NamedTuple):
    """Per unit row (the state's capacity): what its last decision was, for its next TD update."""

    state: np.ndarray
    """int64: its gate state at its last decision."""
    keys: np.ndarray
    """int64: the keys its last tick credited (0: no transition pending)."""
    reward: np.ndarray
    """float64: the reward summed since its last decision."""

    @classmethod
    def new(cls, capacity: int) -> Memory:
        """Zeroed rows for ``capacity`` units."""
        return cls(np.zeros(capacity, np.int64), np.zeros(capacity, np.int64), np.zeros(capacity, np.float64))


@record
class Controller(NamedTuple):
    """Blue's BT and its gate in one episode."""

    tree: np.ndarray
    """int64[6, n]: the compiled tree (``nodes.compile_tree``)."""
    ctx: np.ndarray
    """int64: the context a tick reads (``context.new_context``), refilled for each unit."""
    table: np.ndarray
    """float64: the gate's Q-table, ``N_STATES`` x ``N_FULLGAME_KEYS``."""
    p: np.ndarray
    """float64: the gate's parameters (``GateConfig.params``)."""
    rng: np.ndarray
    """int64[4]: the gate's generator words (``prng.seed_words``)."""
    log: np.ndarray
    """float64: the gate's decision log (``LOG_FIELDS`` columns; zero rows: no log)."""


@kernel
def blue_decisions(s: State, c: Controller, m: Memory) -> int:
    """Every Blue unit that can take an order ticks ``c.tree`` and gets its order (the module's docstring); with the
    gate on, its pending transition learns first, bootstrapping from its state now. Returns the ticks."""
    units, glob = s.units, s.glob
    table, p, m_state, m_keys, m_reward = c.table, c.p, m.state, m.keys, m.reward
    learning = p[P_ENABLED] != 0.0
    reserved = -1
    n = 0
    for u in range(glob[L.G_N]):
        if units[u, L.U_ALIVE] == 0 or units[u, L.U_PLAYER] != 0 or units[u, L.U_A_TYPE] != L.A_IDLE:
            continue
        fullgame_context(s, u, c.ctx)
        state = c.ctx[CX_STATE]
        if learning and m_keys[u] != 0:
            td_update_keys(table, m_state[u], m_keys[u], m_reward[u], state, p[P_ALPHA], p[P_GAMMA], False)
        action, mask, _ = tick(c.tree, c.ctx, table, state, p, c.rng, c.log)
        m_state[u] = state
        m_keys[u] = mask
        m_reward[u] = 0.0
        if action >= 0:
            _, reserved = apply_order(s, u, action, reserved)
        else:
            units[u, L.U_AA_TYPE] = L.AA_NONE
        n += 1
    return n


@kernel
def blue_on_board(s: State) -> int:
    """Blue's units on the board."""
    units = s.units
    n = 0
    for u in range(s.glob[L.G_N]):
        if units[u, L.U_ALIVE] == 1 and units[u, L.U_PLAYER] == 0:
            n += 1
    return n


@kernel
def credit_cycle(s: State, r: float, c: Controller, m: Memory, end: bool) -> None:
    """After a cycle whose team reward was ``r``: every pending transition adds it; those of units that died, or
    all of them at the episode's ``end``, learn without bootstrap (gate on) and close."""
    units, glob = s.units, s.glob
    table, p, m_state, m_keys, m_reward = c.table, c.p, m.state, m.keys, m.reward
    learning = p[P_ENABLED] != 0.0
    for u in range(glob[L.G_N]):
        if m_keys[u] == 0:
            continue
        m_reward[u] += r
        if end or units[u, L.U_ALIVE] == 0:
            if learning:
                td_update_keys(table, m_state[u], m_keys[u], m_reward[u], 0, p[P_ALPHA], p[P_GAMMA], True)
            m_keys[u] = 0


@kernel
def _result(s: State, out: np.ndarray, total: float, decisions: int) -> None:
    """Fill the result row ``out`` (``R_*``) at the end of an episode."""
    glob = s.glob
    out[R_F_BASE] = state_f_base(s)
    out[R_TOTAL] = total
    out[R_LENGTH] = glob[L.G_TIME]
    out[R_WINNER] = winner(s)
    out[R_DECISIONS] = decisions
    out[R_PRODUCED_BLUE] = glob[L.G_PRODUCED]
    out[R_PRODUCED_RED] = glob[L.G_PRODUCED + 1]


@kernel
def play_fullgame(s: State, opponent: int, max_cycles: int, c: Controller, m: Memory, out: np.ndarray) -> None:
    """One episode from the state ``s`` (reset and seeded by the caller) against the AI ``opponent``
    (``layout.P_*``), to game over or ``max_cycles``; its result row into ``out``. Quiet stretches (nobody can act,
    nothing completes) are jumped over as ``engine.game.play`` does: they change nothing, so their rewards are 0."""
    glob = s.glob
    for u in range(m.keys.shape[0]):
        m.keys[u] = 0
        m.reward[u] = 0.0
    total = 0.0
    decisions = 0
    f_prev = state_f_base(s)
    over = False
    while not over and glob[L.G_TIME] < max_cycles:
        t_next = next_cycle(s)
        end = quiet_end(s, t_next, max_cycles)
        if end >= 0:
            jump_to(s, end)
            continue
        if t_next < 0:
            decisions += blue_decisions(s, c, m)
        n_blue = blue_on_board(s)
        issue_orders(s, t_next, L.P_EXTERNAL, opponent)
        over = cycle(s)
        f_now = state_f_base(s)
        r = float(f_now - f_prev)
        f_prev = f_now
        total += n_blue * r
        credit_cycle(s, r, c, m, False)
    credit_cycle(s, 0.0, c, m, True)
    _result(s, out, total, decisions)


@kernel
def play_fullgame_entry(s: tuple, opponent: int, max_cycles: int, c: tuple, m: tuple, out: np.ndarray) -> None:
    """:func:`play_fullgame` as Python calls it (the records as plain tuples of their arrays)."""
    play_fullgame(State(*s), opponent, max_cycles, Controller(*c), Memory(*m), out)


@kernel
def _decisions_entry(s: tuple, c: tuple, m: tuple) -> int:
    """:func:`blue_decisions` as Python calls it."""
    return blue_decisions(State(*s), Controller(*c), Memory(*m))


@kernel
def _credit_entry(s: tuple, r: float, c: tuple, m: tuple, end: bool) -> None:
    """:func:`credit_cycle` as Python calls it."""
    credit_cycle(State(*s), r, Controller(*c), Memory(*m), end)


@kernel
def _reading_entry(s: tuple) -> tuple:
    """(F_base now, Blue's units on the board) of the state ``s`` (a plain tuple)."""
    st = State(*s)
    return state_f_base(st), blue_on_board(st)


@kernel
def _result_entry(s: tuple, out: np.ndarray, total: float, decisions: int) -> None:
    """:func:`_result` as Python calls it."""
    _result(State(*s), out, total, decisions)


def new_table() -> np.ndarray:
    """The full-game gate's Q-table at an episode start: zeros, ``N_STATES`` x ``N_FULLGAME_KEYS``."""
    return np.zeros((N_STATES, N_FULLGAME_KEYS), dtype=np.float64)


def check_spec(spec: EpisodeSpec) -> None:
    """A ValueError unless ``spec`` is an episode the full-game BT plays: Red a scripted policy by name (or
    ``opponents``), one layout without random start, tactical action mode."""
    problems = []
    if spec.two_teams:
        problems.append("red must be 'scripted'")
    if not isinstance(spec.opponent, str):
        problems.append("the opponent must be a scripted policy by name")
    if spec.scenarios:
        problems.append("scenarios (several layouts) are not supported")
    if spec.random_start:
        problems.append("random_start is not supported")
    if spec.action_mode != "tactical":
        problems.append("action_mode must be 'tactical'")
    if problems:
        raise ValueError("a full-game BT episode: " + "; ".join(problems))


class FullGameEpisodes:
    """Plays full-game BT episodes of one :class:`~microrts_env.EpisodeSpec` (its map, opponent(s), cycle cap,
    pathfinder and generator), reusing one game state; each episode seeded as an env reset with the same seed
    draws it (engine seed, then the opponent: ``envs.core.episode_start``)."""

    def __init__(self, spec: EpisodeSpec) -> None:
        check_spec(spec)
        self.spec = spec
        self.state = GameState.from_scenario(
            spec.game_scenario, seed=0, pathfinder=spec.pathfinder, fog=spec.partial_obs, rng=spec.rng
        )
        self.ctx = new_context()
        self.memory = Memory.new(self.state.units.shape[0])
        self.log = np.zeros((0, LOG_FIELDS), dtype=np.float64)
        self.table = new_table()

    def start(self, seed: int) -> tuple[int, str]:
        """(engine seed, opponent name) of the episode reset with ``seed``."""
        engine_seed, opponent, _, _ = episode_start(self.spec, seeding.np_random(seed)[0])
        assert isinstance(opponent, str)  # check_spec: scripted opponents by name
        return engine_seed, opponent

    def controller(self, tree: np.ndarray, gate: GateConfig, rng: np.ndarray) -> tuple:
        """The :class:`Controller` of an episode of ``tree`` with ``gate`` (its draws from ``rng``), as the plain
        tuple the kernels' entries take, on this object's context, Q-table and log."""
        return tuple(Controller(tree, self.ctx, self.table, gate.params(), rng, self.log))

    def play(self, tree: np.ndarray, gate: GateConfig, seed: int, stepwise: bool = False) -> np.ndarray:
        """The result row (``R_*``) of one episode of the compiled ``tree`` (``nodes.compile_tree``) with ``gate``
        (its Q-table zero at the start; the gate's draws from ``seed_words([seed, 1])``), in one compiled call, or
        with ``stepwise`` through :func:`play_stepwise`. :attr:`table` holds the Q-table it ended with."""
        engine_seed, opponent = self.start(seed)
        self.table[:] = 0.0
        c = self.controller(tree, gate, seed_words([seed, 1]))
        if stepwise:
            return play_stepwise(self, c, engine_seed, opponent)
        self.state.reset(engine_seed)
        out = np.zeros(R_FIELDS, dtype=np.float64)
        s, m = tuple(self.state.arrays), tuple(self.memory)
        play_fullgame_entry(s, policy_id(opponent), self.spec.max_cycles, c, m, out)
        return out


def play_stepwise(episodes: FullGameEpisodes, c: tuple, engine_seed: int, opponent: str) -> np.ndarray:
    """One episode through the ``engine.game.Game`` API, MicroRTS's plain loop (every cycle: Blue's decisions, both
    players' ``getAction`` and ``issueSafe``, ``cycle()``), no quiet stretch jumped over; its result row (``c``: the
    episode's :meth:`FullGameEpisodes.controller`)."""
    spec = episodes.spec
    game = Game(
        spec.game_scenario,
        p0="external",
        p1=opponent,
        max_cycles=spec.max_cycles,
        seed=engine_seed,
        pathfinder=spec.pathfinder,
        fog=spec.partial_obs,
        rng=spec.rng,
    )
    s = tuple(game.state.arrays)
    episodes.memory.keys[:] = 0
    episodes.memory.reward[:] = 0.0
    m = tuple(episodes.memory)
    total, decisions = 0.0, 0
    f_prev = _reading_entry(s)[0]
    while not game.done:
        decisions += _decisions_entry(s, c, m)
        n_blue = _reading_entry(s)[1]
        game.give_orders()
        game.cycle()
        f_now = _reading_entry(s)[0]
        r = float(f_now - f_prev)
        f_prev = f_now
        total += n_blue * r
        _credit_entry(s, r, c, m, False)
    _credit_entry(s, 0.0, c, m, True)
    out = np.zeros(R_FIELDS, dtype=np.float64)
    _result_entry(s, out, total, decisions)
    return out


def winners(rows: Sequence[np.ndarray]) -> list[int]:
    """The winner of each result row (0 Blue, 1 Red, -1 draw or time-out)."""
    return [int(row[R_WINNER]) for row in rows]
