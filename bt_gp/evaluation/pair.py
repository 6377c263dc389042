"""Two BTs against each other: Blue's tree plays Blue's units and Red's tree Red's, each with its own per-episode gate
(the two gates' settings may differ: a tree plays with the gate it evolved with), on the two-team env
(``EpisodeSpec.red = "agents"``), through the env API (:func:`play_pair`, the shim's loop over both teams' agents of
``microrts_env.parallel_env(red="agents")``) or on the fused path (:class:`FusedPairEvaluator`: one compiled call
plays the episodes with the kernels of :mod:`.fused`, the two teams' agents each with their own
:class:`~.fused.Setup`, :class:`~.fused.Scratch` and Q-table). Both give the same numbers (the tests check it on
random tree pairs, GP-only and GP+RL).

Each side is scored from its own perspective: its ``f_base`` is ``(own hp - other hp) + (own damage - other
damage)`` (Red's is Blue's negated), its total reward the sum of its own agents' Table 2 rewards (the env scores
Red's units from Red's side), its winner 0 when it won, 1 when the other side won, -1 a draw. A Red unit's gate
reads its context (the 72 states) from Red's view, which is Blue's turned by 180 degrees; the context uses
distances only, so it is the one the packed state gives. Blue's gate draws from the PRNG stream
``seed_words([seed, 1])`` (as in the one-team episode), Red's from ``seed_words([seed, 2])``.

The fused path plays the table gates (``rl.kind`` ``tabular`` and ``patience``); a learned gate plays through the
env API (``Config.fused = false``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from gymnasium.utils import seeding

import microrts_env
from microrts_env import EpisodeSpec
from microrts_env._jit import kernel, leaf_kernel, record
from microrts_env.engine import layout as L
from microrts_env.engine.loop import changed_units, issue_orders, next_cycle, quiet_end
from microrts_env.engine.prng import N_WORDS, seed_words
from microrts_env.engine.rules import cycle, winner
from microrts_env.engine.state import GameState, State
from microrts_env.envs.core import episode_start, initial_allies, initial_enemies
from microrts_env.envs.infos import REWARD_KEYS, game_of, reward_terms
from microrts_env.envs.rewards import COMPONENT_NAMES, N_COMPONENTS, potential, snapshot_tick, state_f_base

from ..gate import GateConfig, new_learner
from ..gate.learner import reset_table, table_kind
from ..trees.nodes import compile_tree
from .fused import (
    R_COMPONENTS,
    R_F_BASE,
    R_FIELDS,
    R_LENGTH,
    R_POTENTIAL,
    R_TOTAL,
    R_WINNER,
    WORDS,
    Scratch,
    Setup,
    _decide,
    _learn,
    _potential,
    _quiet_stretch,
    _retire,
    _tick_components,
    apply_actions,
    begin_episode,
    episode_words,
    start_game,
)
from .results import EpisodeResult
from .shim import BTController, _Memory, _result

TEAM_PREFIXES = ("blue_", "red_")
"""How the two-team env names each side's agents (``blue_heavy_0``, ``red_light_0``)."""
GATE_STREAMS = (1, 2)
"""The gate's PRNG stream of each side: side ``i``'s draws come from ``seed_words([seed, GATE_STREAMS[i]])``."""
SIDES = ("blue", "red")
"""The sides by index: 0 Blue (player 0), 1 Red (player 1)."""


def pair_spec(spec: EpisodeSpec) -> EpisodeSpec:
    """``spec`` as the two-team episode both trees play: ``red = "agents"``, the scripted opponent settings (which
    have no role there) back at their defaults. A ValueError for partial observability, which the two-team env does
    not offer."""
    if not isinstance(spec, EpisodeSpec):
        raise TypeError(f"pair_spec takes an EpisodeSpec, got {type(spec).__name__}")
    if spec.two_teams:
        return spec
    if spec.partial_obs:
        raise ValueError("two trees play each other on the two-team env, which has no partial observability")
    return dataclasses.replace(spec, red="agents", opponent="rush", opponents=())


def side_view(result: EpisodeResult, side: int) -> EpisodeResult:
    """``result`` (Blue's, the engine's winner) from ``side``'s perspective: Red's ``f_base`` negated, the winner 0
    when ``side`` won, 1 when the other did, -1 a draw (only these two change)."""
    own = -1 if result.winner < 0 else (0 if result.winner == side else 1)
    f_base = result.f_base if side == 0 else 0.0 - result.f_base
    return dataclasses.replace(result, f_base=f_base, winner=own)


def play_pair(env: Any, blue: BTController, red: BTController, seed: int) -> tuple[EpisodeResult, EpisodeResult]:
    """One episode of the two-team ``env`` (``microrts_env.parallel_env(red="agents")``) reset with ``seed``:
    ``blue`` ticks Blue's agents and ``red`` Red's, each gate afresh (a zero table; a learned gate's weights drawn
    from its stream, :data:`GATE_STREAMS`); per tick both trees decide (Blue's agents, then Red's), the env steps,
    then each side's TD updates run on its own agents' rewards. Returns each side's :class:`EpisodeResult` from its
    own perspective (:func:`side_view`)."""
    controllers = (blue, red)
    if any(c.gate.oracle_veto for c in controllers):
        raise ValueError("an oracle gate (rl.oracle_veto) plays against a scripted Red only")
    rngs = [c.begin(seed, None, False, stream) for c, stream in zip(controllers, GATE_STREAMS, strict=True)]
    obs, _ = env.reset(seed=seed)
    teams = [[a for a in env.possible_agents if a.startswith(prefix)] for prefix in TEAM_PREFIXES]
    w, h = env.scenario.width, env.scenario.height
    memories = [
        _Memory(c.gate.learned, w, h, dict.fromkeys(team, 0)) for c, team in zip(controllers, teams, strict=True)
    ]
    totals = np.zeros((2, len(COMPONENT_NAMES)))
    phi_first: list[float | None] = [None, None]
    phi = [0.0, 0.0]
    infos: dict[str, Any] = {}
    while env.agents:
        actions: dict[str, int] = {}
        for side, c in enumerate(controllers):
            live = [a for a in env.agents if a in memories[side].prev_keys]
            actions.update(c._tick_agents(env, obs, rngs[side], memories[side], None, live))
        obs, rewards, terminations, _, infos = env.step(actions)
        for side, c in enumerate(controllers):
            mine = {a: r for a, r in rewards.items() if a in memories[side].prev_keys}
            phi[side] = 0.0
            for agent in mine:
                phi[side] += potential(reward_terms(infos[agent]))
            if phi_first[side] is None:
                phi_first[side] = phi[side]
            for agent in mine:
                totals[side] += [infos[agent][key] for key in REWARD_KEYS]
            if c.gate.enabled:
                c._learn_step(env, obs, mine, terminations, rngs[side], memories[side])
    game = game_of(next(iter(infos.values())))
    results = []
    for side in range(2):
        first = phi_first[side]
        results.append(side_view(_result(game, totals[side], 0.0 if first is None else phi[side] - first), side))
    return results[0], results[1]


_ENVS: dict[EpisodeSpec, Any] = {}


def make_pair_env(spec: EpisodeSpec) -> Any:
    """A cached two-team parallel env per episode spec (:func:`pair_spec` of it)."""
    spec = pair_spec(spec)
    env = _ENVS.get(spec)
    if env is None:
        env = _ENVS[spec] = microrts_env.parallel_env(episode_spec=spec)
    return env


# ---- the fused path ---------------------------------------------------------------------------------------------
@leaf_kernel
def _step_pair(s: State, setups: tuple, scratches: tuple, t_next: int) -> bool:
    """``env.step`` of the two-team env: Blue's agents' actions, then Red's (``fused.apply_actions``; ``setups`` and
    ``scratches`` are each side's, Blue's first), both players' abstraction-layer orders, the hp snapshot of both
    sides, one engine cycle; returns game over."""
    for side in range(2):
        apply_actions(s, setups[side], scratches[side])
    issue_orders(s, t_next, L.P_EXTERNAL, L.P_EXTERNAL)
    for side in range(2):
        snapshot_tick(s, scratches[side].hp, scratches[side].waiting)
    return cycle(s)


@kernel
def play_pair_episode(
    s: State,
    blue: Setup,
    red: Setup,
    tree_b: np.ndarray,
    tree_r: np.ndarray,
    p_b: np.ndarray,
    p_r: np.ndarray,
    table_b: np.ndarray,
    table_r: np.ndarray,
    wb: Scratch,
    wr: Scratch,
) -> tuple:
    """One episode from the state given (time 0) to its end, Blue's agents ticking ``tree_b`` on ``table_b`` with the
    gate parameters ``p_b`` and Red's ``tree_r`` on ``table_r`` with ``p_r`` (table gates); each side's component
    sums and potentials go to its scratch. ``fused.play_episode``'s loop with both teams' agents in it: both decide,
    quiet stretches are jumped over for both, else the step, both sides' reward terms and TD updates, and both sides'
    agents retire. Returns (cycles, winner).

    Each phase loops over the sides (Blue first, as the env API plays them) rather than naming each side's call:
    ``fused``'s steps are inlined into their callers, so one call site per step keeps this kernel the size of
    ``fused.play_episode`` (twice the call sites doubled its compile time, most of it LLVM's)."""
    glob = s.glob
    setups, trees, params, tables, scratches = (blue, red), (tree_b, tree_r), (p_b, p_r), (table_b, table_r), (wb, wr)
    for side in range(2):
        begin_episode(setups[side], scratches[side])
    epoch = 0
    remaining = blue.agents.shape[0] + red.agents.shape[0]
    while remaining > 0:
        for side in range(2):
            _decide(s, setups[side], trees[side], params[side], tables[side], None, scratches[side], epoch)
        t_next = next_cycle(s)
        end = quiet_end(s, t_next, blue.max_cycles)
        if end >= 0:
            t0 = glob[L.G_TIME]
            for side in range(2):
                glob[L.G_TIME] = t0  # each side's stretch from its start
                _quiet_stretch(s, setups[side], params[side], tables[side], None, scratches[side], end, epoch)
            if end >= blue.max_cycles:
                break
            continue
        over = _step_pair(s, setups, scratches, t_next)
        if changed_units(s):
            epoch += 1
        for side in range(2):
            _tick_components(s, setups[side], scratches[side], epoch)
        for side in range(2):
            _learn(s, setups[side], params[side], tables[side], None, scratches[side], epoch, over)
        done = over or glob[L.G_TIME] >= blue.max_cycles
        for side in range(2):
            remaining -= _retire(s, setups[side], scratches[side], done)
    for side in range(2):
        scratches[side].potential[1] = _potential(setups[side], scratches[side])
    return glob[L.G_TIME], winner(s)


@leaf_kernel
def _side_row(w: Scratch, f_base: float, length: int, won: int, out: np.ndarray, k: int, side: int) -> None:
    """``out[k, side]``, one side's result row (``fused.R_*`` columns) from its scratch: ``f_base`` and the winner
    already in its perspective."""
    total = 0.0
    for c in range(N_COMPONENTS):
        total += w.totals[c]
        out[k, side, R_COMPONENTS + c] = w.totals[c]
    out[k, side, R_F_BASE] = f_base
    out[k, side, R_TOTAL] = total
    out[k, side, R_LENGTH] = length
    out[k, side, R_WINNER] = won
    out[k, side, R_POTENTIAL] = 0.0 if np.isnan(w.potential[0]) else w.potential[1] - w.potential[0]


@record
class PairPlan(NamedTuple):
    """What one :func:`play_pair_episodes` call plays with: the episodes' PRNG words and both sides' tables."""

    words: np.ndarray
    """int64 flat, ``fused.WORDS`` per episode (``fused.episode_words``: the engine's and Blue's gate stream)."""
    red_words: np.ndarray
    """int64 flat, ``N_WORDS`` per episode: Red's gate stream (``seed_words([seed, 2])``)."""
    table_b: np.ndarray
    """Blue's Q-table (or patience rows)."""
    table0_b: np.ndarray
    """What Blue's table starts every episode from."""
    table_r: np.ndarray
    """Red's."""
    table0_r: np.ndarray
    """What Red's starts from."""


@kernel
def play_pair_episodes(
    s0: State,
    s: State,
    blue: Setup,
    red: Setup,
    tree_b: np.ndarray,
    tree_r: np.ndarray,
    p_b: np.ndarray,
    p_r: np.ndarray,
    plan: PairPlan,
    out: np.ndarray,
    wb: Scratch,
    wr: Scratch,
) -> None:
    """``out.shape[0]`` episodes of the pair, each from ``s0`` with the PRNG words ``plan.words[WORDS k : WORDS (k +
    1)]`` and Red's gate words ``plan.red_words[N_WORDS k : N_WORDS (k + 1)]``, each side's table reset to its start,
    Blue's gate playing with the parameters ``p_b`` and Red's with ``p_r``. ``out[k, side]`` gets that side's row
    (``fused.R_*`` columns) in its own perspective."""
    for k in range(out.shape[0]):
        start_game(s0, s, wb, plan.words, k)
        for j in range(N_WORDS):
            wr.gate_rng[j] = plan.red_words[N_WORDS * k + j]
        reset_table(plan.table_b, plan.table0_b)
        reset_table(plan.table_r, plan.table0_r)
        length, won = play_pair_episode(s, blue, red, tree_b, tree_r, p_b, p_r, plan.table_b, plan.table_r, wb, wr)
        f = float(state_f_base(s))
        _side_row(wb, f, length, -1 if won < 0 else (0 if won == 0 else 1), out, k, 0)
        _side_row(wr, 0.0 - f, length, -1 if won < 0 else (0 if won == 1 else 1), out, k, 1)


class _Layout(NamedTuple):
    """One layout's start and state records (``GameState.initial`` / ``.arrays``)."""

    start: State
    state: State


class FusedPairEvaluator:
    """Plays pair episodes of one two-team spec (:func:`pair_spec`) with :func:`play_pair_episodes`, episode by
    episode as :func:`play_pair` plays them on ``microrts_env.parallel_env(episode_spec=spec)``."""

    def __init__(self, spec: EpisodeSpec) -> None:
        spec = pair_spec(spec)
        if spec.action_mode != "tactical":
            raise ValueError("the fused path plays the tactical actions a BT issues (action_mode='tactical')")
        self.spec = spec
        sc = spec.game_scenario
        layouts = [
            GameState.from_scenario(layout, pathfinder=spec.pathfinder, fog=False, rng=spec.rng)
            for layout in spec.game_scenarios
        ]
        self._layouts = [_Layout(g.initial, g.arrays) for g in layouts]
        weights = np.array(spec.weights)
        blue = np.array(list(spec.team_agents(0).values()), dtype=np.int64)
        red = np.array(list(spec.team_agents(1).values()), dtype=np.int64)
        n_enemy0 = (initial_enemies(sc), initial_allies(sc))  # each side's enemies at the start
        self.setups = tuple(
            Setup(
                agents, weights, L.P_EXTERNAL, spec.max_cycles, sc.width, sc.height, n_enemy0[side], len(agents), side
            )
            for side, agents in enumerate((blue, red))
        )
        n_units = layouts[0].units.shape[0]
        self.scratches = (Scratch.new(n_units, len(blue)), Scratch.new(n_units, len(red)))
        self._per_episode = spec.random_start or bool(spec.scenarios)
        # per side: the gate of its last call, and what it plays with (parameters, table, the table's start)
        self._gates: list[GateConfig | None] = [None, None]
        self._sides: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = [
            (np.zeros(0), np.zeros((0, 0)), np.zeros((0, 0)))
        ] * 2

    def _prepare(self, side: int, gate: GateConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Side ``side``'s gate parameters, table and table start, made for ``gate`` when it is not the gate of the
        side's last call; a ValueError for a gate the fused pair path does not play."""
        if not isinstance(gate, GateConfig):
            raise TypeError(f"a side's gate is a GateConfig, got {type(gate).__name__}")
        if gate is not self._gates[side]:
            if gate.learned:
                raise ValueError(
                    f"the fused path plays two trees with a table gate (rl.kind tabular or patience), not {gate.kind}; "
                    "a learned gate plays through the env API (Config.fused = false)"
                )
            if gate.oracle_veto:
                raise ValueError("an oracle gate (rl.oracle_veto) plays against a scripted Red only")
            learner = new_learner(gate)
            assert table_kind(learner.kind)
            self._sides[side] = (gate.params(), np.zeros(learner.table.shape), np.zeros(learner.table0.shape))
            self._gates[side] = gate
        return self._sides[side]

    def play_many(
        self,
        blue_tree: str | Sequence[int] | np.ndarray,
        red_tree: str | Sequence[int] | np.ndarray,
        gate: GateConfig,
        seeds: Sequence[int],
        red_gate: GateConfig | None = None,
    ) -> np.ndarray:
        """The episodes reset with ``seeds`` (as :func:`play_pair` seeds them, so the results are the same), each
        gate afresh, Blue's tree with ``gate`` and Red's with ``red_gate`` (None: ``gate`` too):
        float64[len(seeds), 2, R_FIELDS], ``[k, side]`` side's row of episode k in its own perspective (``fused.R_*``
        columns: f_base, total reward, length, winner, components, potential)."""
        tree_b, tree_r = (t if isinstance(t, np.ndarray) else compile_tree(t) for t in (blue_tree, red_tree))
        (p_b, table_b, table0_b), (p_r, table_r, table0_r) = (
            self._prepare(side, g) for side, g in enumerate((gate, gate if red_gate is None else red_gate))
        )
        tables = (table_b, table0_b, table_r, table0_r)
        out = np.empty((len(seeds), 2, R_FIELDS), dtype=np.float64)
        layout = self._layouts[0]
        starts = [episode_start(self.spec, seeding.np_random(seed)[0]) for seed in seeds]
        words = np.concatenate([episode_words(st.engine_seed, seed) for st, seed in zip(starts, seeds, strict=True)])
        red_words = np.concatenate([seed_words([seed, GATE_STREAMS[1]]) for seed in seeds])
        blue, red = self.setups
        wb, wr = self.scratches
        played = (tree_b, tree_r, p_b, p_r)  # the trees and their gates' parameters
        if not self._per_episode:
            plan = PairPlan(words, red_words, *tables)
            play_pair_episodes(layout.start, layout.state, blue, red, *played, plan, out, wb, wr)
            return out
        for k, st in enumerate(starts):
            start, state = self._layouts[st.scenario_index]
            if st.scenario is not None:
                game = GameState.from_scenario(
                    st.scenario, seed=st.engine_seed, pathfinder=self.spec.pathfinder, fog=False, rng=self.spec.rng
                )
                start = state = game.arrays
            one = PairPlan(words[WORDS * k : WORDS * (k + 1)], red_words[N_WORDS * k : N_WORDS * (k + 1)], *tables)
            play_pair_episodes(start, state, blue, red, *played, one, out[k : k + 1], wb, wr)
        return out
