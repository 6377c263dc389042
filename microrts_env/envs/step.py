"""One env step of the tactical scenario as compiled kernels: the actions of the Blue agents applied, both players'
orders issued, the cycle run, the Table 2 rewards scored and the observations, masks and tallies written into
preallocated buffers (:class:`StepBuffers`). The single envs call :func:`step` once per env step (or its phases
one by one when a Python opponent or the trace recorder needs the game between them); the vector envs call it
for every game of a batch inside one compiled loop (:mod:`microrts_env.envs.batch`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._jit import kernel, leaf_kernel, record
from ..engine.layout import (
    A_ATTACK,
    A_IDLE,
    A_MOVE,
    A_NONE,
    AA_NONE,
    G_DAMAGE,
    G_H,
    G_KILLS,
    G_PA_N,
    G_TIME,
    G_W,
    U_A_TYPE,
    U_AA_TYPE,
    U_ALIVE,
    U_HP,
    U_X,
    U_Y,
)
from ..engine.loop import changed_units, issue_orders, next_cycle, quiet_end
from ..engine.rules import add_unit_action, can_execute, cycle, team_totals, winner
from ..engine.state import State
from .actions import (
    DEAD,
    IGNORED_BUSY,
    ISSUED,
    NO_ACTION,
    PRIMITIVE_WINDOW,
    apply_tactical,
    board_action,
    tactical_mask,
)
from .observations import (
    BUSY_FEATURE,
    N_GRID_PLANES,
    PLANE_SELF,
    TIME_FEATURE,
    board_planes,
    fill,
    view_cell,
    view_features,
)
from .rewards import N_COMPONENTS, snapshot_tick, still_tick_rewards, tick_rewards, unit_reward

# ---- StepSetup.params: the episode's constants ---------------------------------------------------------------
(P_MAX_CYCLES, P_N_ENEMY0, P_N_ALLY0, P_P0, P_P1, P_PRIMITIVE, P_OBS, P_NOOP, P_FOG, P_RED_AGENTS, P_N_ENEMY1) = range(
    11
)
P_FIELDS = 11
OBS_FEATURES, OBS_AGENT_GRIDS, OBS_TEAM_GRID = 0, 1, 2
"""``P_OBS``: a feature vector per agent (``obs[k]``), the board planes seen by each agent (its own cell marked),
or one board of the whole team (``obs[0]``, every living agent's cell marked; all zero once none lives)."""

# ---- StepBuffers.tallies: the game's running tallies and how the step ended -----------------------------------
(TL_CYCLE, TL_HP, TL_DAMAGE, TL_KILLS, TL_WINNER, TL_OVER, TL_TRUNCATED, TL_TERMINATED, TL_SCORED) = (
    0,
    1,
    3,
    5,
    7,
    8,
    9,
    10,
    11,
)
TALLY_FIELDS = 12
"""``TL_CYCLE`` the time; ``TL_HP`` / ``TL_DAMAGE`` / ``TL_KILLS`` pairs [Blue, Red] (team hp on the board, hp
actually removed, kills); ``TL_WINNER`` the ``info["game"]["winner"]`` code; ``TL_OVER`` game over;
``TL_TRUNCATED`` the cycle cap reached without game over; ``TL_TERMINATED`` game over or no agent alive;
``TL_SCORED`` 1 once a tick of the episode was scored (``components`` then hold the last tick's terms)."""

WINNER_NONE, WINNER_BLUE, WINNER_RED, WINNER_DRAW = 0, 1, 2, -1
"""``info["game"]["winner"]``: 0 while the game runs (so gymnasium's zero-filled vector infos read as "no result
yet"), 1 Blue (player 0) won, 2 Red (player 1) won, -1 a draw or a time-out."""


@record
class StepSetup(NamedTuple):
    """The constants of an episode that a step needs.

    * ``agents``  int64 ``[n_agents]``: the unit index of each agent, in ``possible_agents`` order.
    * ``weights`` float64 ``[N_COMPONENTS]``: the reward weights (``EpisodeSpec.weights``).
    * ``params``  int64 ``[P_FIELDS]``: ``P_MAX_CYCLES``, the initial numbers of enemy units and of Blue agents,
      the two policies (``layout.P_*``), primitive action mode (1) or tactical (0), ``P_OBS`` (``OBS_*``), the
      no-op action, partial observability (1), ``P_RED_AGENTS`` the number of Red agents (0 unless
      ``red="agents"``: the last ``P_RED_AGENTS`` agents are Red's, who see the board turned by 180 degrees) and
      ``P_N_ENEMY1`` Blue's non-building units at reset (Red's initial enemies).
    """

    agents: np.ndarray
    weights: np.ndarray
    params: np.ndarray


@record(split={"obs": 1, "masks": 1})
class StepBuffers(NamedTuple):
    """One game's step inputs, outputs and scratch (k is an agent's index in ``possible_agents`` order).

    * ``order``      int64 ``[n_agents]``: the agents in the order their actions apply (the abstraction layer keeps
      insertion order, so it matters).
    * ``actions``    int64 ``[n_agents]``: the action of agent k, -1 for none.
    * ``obs``        float32 ``[rows, size]``: row k the features (30) or board planes (H*W*22, cell-major) of agent
      k; ``OBS_TEAM_GRID`` writes row 0 only.
    * ``masks``      int8 ``[n_agents, n_actions]``: the legal actions of agent k (1 = applies).
    * ``components`` float64 ``[n_units, N_COMPONENTS]``: every Blue unit's weighted Table 2 terms of the last tick
      (``n_units`` is the state's unit rows, ``state.unit_capacity``: a full-game opponent adds the units it
      produces).
    * ``rewards``    float64 ``[n_agents]``: the reward of agent k (its components summed).
    * ``results``    int64 ``[n_agents]``: the ``actions.RESULT_NAMES`` code of agent k's action.
    * ``tallies``    int64 ``[TALLY_FIELDS]``: ``TL_*``.
    * ``alive``      int64 ``[n_agents]``: whether agent k's unit is alive (1) or dead (0).
    * ``hp``, ``waiting`` int64 ``[n_units]``: the snapshot :func:`~microrts_env.envs.rewards.snapshot_tick` takes.
    """

    order: np.ndarray
    actions: np.ndarray
    obs: np.ndarray
    masks: np.ndarray
    components: np.ndarray
    rewards: np.ndarray
    results: np.ndarray
    tallies: np.ndarray
    alive: np.ndarray
    hp: np.ndarray
    waiting: np.ndarray


def new_buffers(n_units: int, n_agents: int, n_actions: int, obs_shape: tuple[int, int]) -> StepBuffers:
    """Zeroed :class:`StepBuffers` for one game (``obs_shape``: ``(rows, size)``), actions in agent order."""
    return StepBuffers(
        np.arange(n_agents, dtype=np.int64),
        np.full(n_agents, -1, dtype=np.int64),
        np.zeros(obs_shape, dtype=np.float32),
        np.zeros((n_agents, n_actions), dtype=np.int8),
        np.zeros((n_units, N_COMPONENTS)),
        np.zeros(n_agents),
        np.zeros(n_agents, dtype=np.int64),
        np.zeros(TALLY_FIELDS, dtype=np.int64),
        np.zeros(n_agents, dtype=np.int64),
        np.zeros(n_units, dtype=np.int64),
        np.zeros(n_units, dtype=np.int64),
    )


# ---- the phases of a step -------------------------------------------------------------------------------------
@leaf_kernel
def agent_player(setup: StepSetup, k: int) -> int:
    """The player of agent ``k``: 1 (Red) for the last ``P_RED_AGENTS`` agents, else 0 (Blue)."""
    return 1 if k >= len(setup.agents) - setup.params[P_RED_AGENTS] else 0


@kernel
def apply_actions(s: State, setup: StepSetup, f: StepBuffers) -> None:
    """Give every living agent its action, in ``f.order``: a tactical action through the abstraction layer
    (:func:`~microrts_env.envs.actions.apply_tactical`; an idle agent given none waits NONE(10)), a primitive one
    (turned into the board's frame for a Red agent: ``actions.board_action``) as an entry of its player's
    PlayerAction (busy units ignore it). Writes ``f.results``."""
    units, glob = s.units, s.glob
    primitive = setup.params[P_PRIMITIVE] == 1
    n_pa0 = 0
    n_pa1 = 0
    for j in range(len(setup.agents)):
        k = f.order[j]
        u = setup.agents[k]
        a = f.actions[k]
        if units[u, U_ALIVE] == 0:
            f.results[k] = DEAD
        elif a < 0:
            f.results[k] = NO_ACTION
            if not primitive and units[u, U_A_TYPE] == A_IDLE:
                units[u, U_AA_TYPE] = AA_NONE
        elif not primitive:
            f.results[k] = apply_tactical(s, u, a)
        elif units[u, U_A_TYPE] != A_IDLE:
            f.results[k] = IGNORED_BUSY
        else:
            f.results[k] = ISSUED
            p = agent_player(setup, k)
            b = board_action(a, p)
            if b == 0:
                atype, param, x, y = A_NONE, 1, 0, 0
            elif b <= 4:
                atype, param, x, y = A_MOVE, b - 1, 0, 0
            else:
                atype, param = A_ATTACK, 0
                x = units[u, U_X] + (b - 5) % 7 - PRIMITIVE_WINDOW
                y = units[u, U_Y] + (b - 5) // 7 - PRIMITIVE_WINDOW
            if p == 0:
                n_pa0 = add_unit_action(s, p, n_pa0, u, atype, param, x, y)
            else:
                n_pa1 = add_unit_action(s, p, n_pa1, u, atype, param, x, y)
    if primitive:
        glob[G_PA_N] = n_pa0
        if setup.params[P_RED_AGENTS] > 0:
            glob[G_PA_N + 1] = n_pa1


@kernel
def run_cycle(s: State, f: StepBuffers) -> bool:
    """Snapshot hp and waits for the rewards, then ``cycle()``; returns game over."""
    snapshot_tick(s, f.hp, f.waiting)
    return cycle(s)


@kernel
def score(s: State, setup: StepSetup, f: StepBuffers) -> None:
    """The Table 2 terms of the tick that just ran (``f.components``: Blue's units', and Red's too when Red's units
    are agents) and every agent's reward (``f.rewards``). A tick whose cycle changed no unit
    (``engine.loop.changed_units``: no move, attack or produced unit) keeps the spacing and formation terms of
    the tick before (:func:`~microrts_env.envs.rewards.still_tick_rewards`, the same numbers)."""
    still = f.tallies[TL_SCORED] == 1 and not changed_units(s)
    for p in range(2 if setup.params[P_RED_AGENTS] > 0 else 1):
        if still:
            still_tick_rewards(s, f.hp, f.waiting, p, setup.weights, f.components)
        else:
            tick_rewards(s, f.hp, f.waiting, p, setup.weights, f.components)
    f.tallies[TL_SCORED] = 1
    for k in range(len(setup.agents)):
        f.rewards[k] = unit_reward(f.components, setup.agents[k])


@kernel
def observe(s: State, setup: StepSetup, f: StepBuffers, over: bool) -> None:
    """The tallies (``over``: the last cycle ended the game), masks and observations of the state now."""
    _tallies(s, setup, f, over)
    _masks(s, setup, f)
    if setup.params[P_OBS] == OBS_FEATURES:
        p = setup.params
        w, h = s.glob[G_W], s.glob[G_H]
        for k in range(len(setup.agents)):
            red = agent_player(setup, k) == 1
            n_enemy0 = p[P_N_ENEMY1] if red else p[P_N_ENEMY0]
            n_ally0 = p[P_RED_AGENTS] if red else p[P_N_ALLY0]
            view_features(s, setup.agents[k], w, h, n_enemy0, n_ally0, p[P_MAX_CYCLES], red, f.obs[k])
    else:
        _grids(s, setup, f)


@leaf_kernel
def _observe_time(s: State, setup: StepSetup, f: StepBuffers, over: bool) -> None:
    """:func:`observe` after a cycle in which nothing happened but time (no order, nothing completed): the
    tallies and each living agent's time feature; the masks and board planes are those of the step before."""
    _tallies(s, setup, f, over)
    if setup.params[P_OBS] == OBS_FEATURES:
        ratio = s.glob[G_TIME] / max(setup.params[P_MAX_CYCLES], 1)
        for k in range(len(setup.agents)):
            if f.alive[k] == 1:
                f.obs[k][TIME_FEATURE] = ratio


@leaf_kernel
def _observe_still(s: State, setup: StepSetup, f: StepBuffers, over: bool) -> None:
    """:func:`observe` after a cycle that changed no unit, for tactical actions and feature observations: positions, hit
    points and living units are those of the step before (``engine.loop.changed_units``), so of a living agent's
    features only its busy flag and the time change, and its mask (which reads positions, living units and its own
    idleness) only when its busy flag did: :func:`_observe_time`, then the busy flags."""
    _observe_time(s, setup, f, over)
    noop = setup.params[P_NOOP]
    for k in range(len(setup.agents)):
        if f.alive[k] == 0:
            continue
        u = setup.agents[k]
        busy = 0.0 if s.units[u, U_A_TYPE] == A_IDLE else 1.0
        if f.obs[k][BUSY_FEATURE] != busy:
            tactical_mask(s, u, f.masks[k])
            f.masks[k][noop] = 1
            f.obs[k][BUSY_FEATURE] = busy


@kernel
def step(s: State, setup: StepSetup, f: StepBuffers) -> bool:
    """One env step: :func:`apply_actions`, both players' orders, :func:`run_cycle`, :func:`score`,
    :func:`observe`; returns game over. The cycle is the engine's (:mod:`microrts_env.engine.loop`): while no unit
    can act, the players' orders change nothing and are skipped; when the cycle then completes nothing either (a
    quiet cycle, which ``engine.game.play`` jumps over), only the time moves, and only the time feature is
    rewritten; when it changes no unit, only what idleness and time change is (:func:`_observe_still`)."""
    t_next = next_cycle(s)
    quiet = quiet_end(s, t_next, setup.params[P_MAX_CYCLES]) >= 0
    apply_actions(s, setup, f)
    issue_orders(s, t_next, setup.params[P_P0], setup.params[P_P1])
    over = run_cycle(s, f)
    score(s, setup, f)
    p = setup.params
    if quiet:
        _observe_time(s, setup, f, over)
    elif not changed_units(s) and p[P_PRIMITIVE] == 0 and p[P_OBS] == OBS_FEATURES:
        _observe_still(s, setup, f, over)
    else:
        observe(s, setup, f, over)
    return over


@kernel
def observe_reset(s: State, setup: StepSetup, f: StepBuffers) -> None:
    """The buffers of a game at its reset: no rewards yet, every result ``no_action``, and :func:`observe`."""
    for u in range(f.components.shape[0]):
        for c in range(N_COMPONENTS):
            f.components[u, c] = 0.0
    for k in range(len(setup.agents)):
        f.rewards[k] = 0.0
        f.results[k] = NO_ACTION
    observe(s, setup, f, False)
    f.tallies[TL_SCORED] = 0


# ---- what observe writes --------------------------------------------------------------------------------------
@leaf_kernel
def _tallies(s: State, setup: StepSetup, f: StepBuffers, over: bool) -> None:
    units, glob, t = s.units, s.glob, f.tallies
    hp0, hp1 = team_totals(s, U_HP)
    alive = False
    for k in range(len(setup.agents)):
        f.alive[k] = units[setup.agents[k], U_ALIVE]
        alive = alive or f.alive[k] == 1
    time = glob[G_TIME]
    capped = time >= setup.params[P_MAX_CYCLES]
    t[TL_CYCLE] = time
    t[TL_HP] = hp0
    t[TL_HP + 1] = hp1
    for side in range(2):
        t[TL_DAMAGE + side] = glob[G_DAMAGE + side]
        t[TL_KILLS + side] = glob[G_KILLS + side]
    t[TL_WINNER] = WINNER_NONE
    if over or capped:
        w = winner(s)
        t[TL_WINNER] = WINNER_DRAW if w < 0 else w + 1
    t[TL_OVER] = 1 if over else 0
    t[TL_TRUNCATED] = 1 if capped and not over else 0
    t[TL_TERMINATED] = 1 if over or not alive else 0


@leaf_kernel
def _masks(s: State, setup: StepSetup, f: StepBuffers) -> None:
    """Each agent's legal actions; the no-op is always legal, and the only legal action of a busy or dead unit."""
    units = s.units
    noop = setup.params[P_NOOP]
    for k in range(len(setup.agents)):
        u = setup.agents[k]
        mask = f.masks[k]
        if setup.params[P_PRIMITIVE] == 0:
            tactical_mask(s, u, mask)  # all zero for a busy or dead unit
        else:
            for a in range(len(mask)):
                mask[a] = 0
            if units[u, U_ALIVE] == 1 and units[u, U_A_TYPE] == A_IDLE:
                p = agent_player(setup, k)
                for a in range(1, len(mask)):  # a in the agent's view, b on the board (actions.board_action)
                    b = board_action(a, p)
                    if b <= 4:
                        mask[a] = 1 if can_execute(s, u, A_MOVE, b - 1, 0, 0) else 0
                    else:
                        x = units[u, U_X] + (b - 5) % 7 - PRIMITIVE_WINDOW
                        y = units[u, U_Y] + (b - 5) // 7 - PRIMITIVE_WINDOW
                        mask[a] = 1 if can_execute(s, u, A_ATTACK, 0, x, y) else 0
        mask[noop] = 1


@leaf_kernel
def _grids(s: State, setup: StepSetup, f: StepBuffers) -> None:
    """The board planes of :data:`OBS_AGENT_GRIDS` (row k: the board with agent k's cell marked, zeros once its
    unit is dead; a Red agent's board turned, :func:`~microrts_env.envs.observations.board_planes`) or
    :data:`OBS_TEAM_GRID` (row 0: the board with every living agent's cell marked, zeros once none lives)."""
    n, n_red = len(setup.agents), setup.params[P_RED_AGENTS]
    _team_grids(s, setup, f, 0, n - n_red)
    if n_red > 0:
        _team_grids(s, setup, f, n - n_red, n)


@leaf_kernel
def _team_grids(s: State, setup: StepSetup, f: StepBuffers, first: int, end: int) -> None:
    """:func:`_grids` of the agents ``first`` to ``end - 1``, all of one team: its board is drawn into row
    ``first`` and copied to the others."""
    units, glob = s.units, s.glob
    w, h = glob[G_W], glob[G_H]
    viewer = agent_player(setup, first)
    board = f.obs[first]
    board_planes(s, setup.params[P_FOG] == 1, viewer, board)
    team = setup.params[P_OBS] == OBS_TEAM_GRID
    alive = 0
    for k in range(end - 1, first - 1, -1):  # row first (the board) last, after the other rows copied it
        u = setup.agents[k]
        row = board if team else f.obs[k]
        if units[u, U_ALIVE] == 0:
            if not team:
                fill(row, 0.0)
            continue
        alive += 1
        if k > first and not team:
            for c in range(len(row)):
                row[c] = board[c]
        row[view_cell(units[u, U_X], units[u, U_Y], w, h, viewer == 1) * N_GRID_PLANES + PLANE_SELF] = 1.0
    if team and alive == 0:
        fill(board, 0.0)
