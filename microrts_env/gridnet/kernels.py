"""The compiled kernels of the gridnet vector env: gym-microrts 0.4.3's JNI clients (``tests/JNIGridnetClient``,
``JNIGridnetClientSelfPlay``, ``JNIGridnetVecClient``) over the engine's packed arrays, every game of the env in
one call (docs/gridnet.md).

* :func:`observe` is ``GameState.getMatrixObservation(player)`` one-hot encoded as 0.4.3's
  ``MicroRTSGridModeVecEnv._encode_obs`` does (values clipped to each feature's planes);
* :func:`mask` is ``JNIGridnetClient.getMasks`` (``UnitAction.getValidActionArray`` over ``Unit.getUnitActions``,
  the engine's ``unit_actions``);
* :func:`agent_action` is ``JNIAI.getAction``: ``PlayerAction.fromActionArrays`` then ``fillWithNones(gs, p, 1)``;
* :func:`issued_rewards` and :func:`win_loss` are 0.4.3's six ``ai/rewardfunction`` terms;
* :func:`reset_games` and :func:`step_games` are ``JNIGridnetVecClient.reset`` / ``gameStep`` (the latter also
  with Gymnasium's NEXT_STEP autoreset, for the Gymnasium and PettingZoo faces).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._jit import kernel, leaf_kernel, record
from ..engine.abstraction import fill_with_nones
from ..engine.jrandom import N_AI_STREAMS, N_STREAMS
from ..engine.layout import (
    A_ATTACK,
    A_HARVEST,
    A_IDLE,
    A_MOVE,
    A_NONE,
    A_PRODUCE,
    A_RETURN,
    BARRACKS,
    BASE,
    G_H,
    G_JAVA_AI_RNG,
    G_JAVA_RNG,
    G_N,
    G_PA_N,
    G_RESERVED_RES,
    G_RNG,
    G_W,
    GR_OCC,
    GR_RESERVED,
    HEAVY,
    LIGHT,
    P_RAW,
    PA_PARAM,
    PA_TYPE,
    PA_UNIT,
    PA_X,
    PA_Y,
    RANGED,
    T_COST,
    U_A_TYPE,
    U_ALIVE,
    U_HP,
    U_PLAYER,
    U_RES,
    U_TYPE,
    U_X,
    U_Y,
    WORKER,
)
from ..engine.loop import give_orders
from ..engine.prng import N_WORDS
from ..engine.reservations import begin_decision, in_progress_resources_allow
from ..engine.rules import add_unit_action, can_execute, cycle, issue_safe, mark, marked, new_round, winner
from ..engine.state import State, copy_2d
from ..engine.unit_actions import action_at, unit_actions

# ---- the observation's planes (0.4.3's num_planes: hit points, resources, owner, unit type + 1, action) --------
HP_PLANES, RES_PLANES, OWNER_PLANES, TYPE_PLANES, ACTION_PLANES = 5, 5, 3, 8, 6
HP_AT = 0
RES_AT = HP_AT + HP_PLANES
OWNER_AT = RES_AT + RES_PLANES
TYPE_AT = OWNER_AT + OWNER_PLANES
ACTION_AT = TYPE_AT + TYPE_PLANES
N_PLANES = ACTION_AT + ACTION_PLANES  # 27

# ---- one cell's action (0.4.3's action_plane_space) and its mask (getMasks' layout, the source unit first) -----
ACTION_NVEC = (6, 4, 4, 4, 4, 7, 49)
ATTACK_WIDTH = 7  # utt.getMaxAttackRange() * 2 + 1 for the v1 table (Ranged's range 3)
MASK_MOVE, MASK_HARVEST, MASK_RETURN, MASK_PRODUCE_DIR, MASK_PRODUCE_TYPE, MASK_ATTACK = 7, 11, 15, 19, 23, 30
MASK_FIELDS = 1 + sum(ACTION_NVEC)  # 79: the source unit, then the 78 of action type and parameters
NONE_FILL = 1  # JNIAI.getAction: p.m_a.fillWithNones(gs, player, 1)
DIRECTION_NONE = -1  # UnitAction.parameter's default: the parameter of an action array's NONE

# ---- the six raw rewards (0.4.3's reward-function order) --------------------------------------------------------
R_WIN_LOSS, R_RESOURCE, R_WORKER, R_BUILDING, R_ATTACK, R_COMBAT = range(6)
N_REWARDS = 6


@record(split={name: 1 for name in ("units", "grid", "glob", "pa", "events", "off_board")})
class GridGames(NamedTuple):
    """Every game of a gridnet vector env, game g in row g (self-play games first, then bot games).

    * ``units``, ``grid``, ``glob``, ``pa``, ``events``: each game's :class:`~microrts_env.engine.state.State`
      arrays; ``utt`` the unit-type table; ``units0``, ``grid0``, ``glob0`` the map's state at time 0.
    * ``off_board`` int32 ``[games, 1, 2 * width + 1]``: a stamp plane (its stamp last) of the positions off the board
      that an action array's MOVE or PRODUCE reserves (``UnitAction.resourceUsage`` computes ``x + y * width``
      plus -width, +1, +width or -1 without checking the board: above row 0 the positions ``-width .. -1``, below
      the last row ``width * height .. width * height + width - 1``).
    * ``policies`` int64 ``[games]``: the bot's policy (``layout.P_*``) of a bot game, ``P_RAW`` for a self-play one.
    * ``env_steps`` int64 ``[envs]``: ``JNIGridnetVecClient.envSteps`` (reset to 0 only when an episode ends).
    """

    units: np.ndarray
    grid: np.ndarray
    glob: np.ndarray
    pa: np.ndarray
    events: np.ndarray
    off_board: np.ndarray
    utt: np.ndarray
    units0: np.ndarray
    grid0: np.ndarray
    glob0: np.ndarray
    policies: np.ndarray
    env_steps: np.ndarray


@leaf_kernel
def _game(g: GridGames, i: int) -> State:
    return State(g.units[i], g.grid[i], g.glob[i], g.utt, g.pa[i], g.events[i])


@kernel
def observe(s: State, player: int, obs: np.ndarray) -> None:
    """``gs.getMatrixObservation(player)`` one-hot encoded into ``obs`` (int32 ``[width*height, N_PLANES]``, cell
    ``x + y*width``): each unit's hit points and resources clipped to 0..4, its owner ``(owner + player) % 2 + 1``
    with Java's ``%`` (so a Resource, owner -1, is 0 for player 0 and 1 for player 1), its type id + 1 and its
    assignment's action type (NONE when idle); an empty cell is hit points 0, resources 0, owner 0, type 0,
    action NONE."""
    units, glob = s.units, s.glob
    w = glob[G_W]
    cells = w * glob[G_H]
    for c in range(cells):
        for k in range(N_PLANES):
            obs[c, k] = 0
        obs[c, HP_AT] = 1
        obs[c, RES_AT] = 1
        obs[c, OWNER_AT] = 1
        obs[c, TYPE_AT] = 1
        obs[c, ACTION_AT] = 1
    for u in range(glob[G_N]):
        if units[u, U_ALIVE] == 0:
            continue
        c = units[u, U_X] + units[u, U_Y] * w
        obs[c, HP_AT] = 0
        obs[c, RES_AT] = 0
        obs[c, OWNER_AT] = 0
        obs[c, TYPE_AT] = 0
        obs[c, ACTION_AT] = 0
        owner = units[u, U_PLAYER]
        relative = player if owner < 0 else (owner + player) % 2 + 1
        action = units[u, U_A_TYPE]
        obs[c, HP_AT + min(max(units[u, U_HP], 0), HP_PLANES - 1)] = 1
        obs[c, RES_AT + min(max(units[u, U_RES], 0), RES_PLANES - 1)] = 1
        obs[c, OWNER_AT + relative] = 1
        obs[c, TYPE_AT + units[u, U_TYPE] + 1] = 1
        obs[c, ACTION_AT + (A_NONE if action == A_IDLE else action)] = 1


@kernel
def mask(s: State, player: int, out: np.ndarray) -> None:
    """``getMasks(player)`` into ``out`` (int32 ``[width*height, MASK_FIELDS]``): for each idle unit of ``player``
    (no assignment), a 1 at its cell's source-unit field and at every action type and parameter value of its legal
    actions (``Unit.getUnitActions``; a PRODUCE marks its direction and its type separately, an ATTACK its target's
    offset in the 7x7 square centred on the unit); 0 elsewhere."""
    units, glob = s.units, s.glob
    w = glob[G_W]
    cells = w * glob[G_H]
    for c in range(cells):
        for k in range(MASK_FIELDS):
            out[c, k] = 0
    centre = ATTACK_WIDTH // 2
    for u in range(glob[G_N]):
        if units[u, U_ALIVE] == 0 or units[u, U_PLAYER] != player or units[u, U_A_TYPE] != A_IDLE:
            continue
        c = units[u, U_X] + units[u, U_Y] * w
        out[c, 0] = 1
        for k in range(unit_actions(s, u, NONE_FILL)):
            atype, param, x, y = action_at(s, k)
            out[c, 1 + atype] = 1
            if atype == A_MOVE:
                out[c, MASK_MOVE + param] = 1
            elif atype == A_HARVEST:
                out[c, MASK_HARVEST + param] = 1
            elif atype == A_RETURN:
                out[c, MASK_RETURN + param] = 1
            elif atype == A_PRODUCE:
                out[c, MASK_PRODUCE_DIR + param] = 1
                out[c, MASK_PRODUCE_TYPE + x] = 1
            elif atype == A_ATTACK:
                dx = x - units[u, U_X]
                dy = y - units[u, U_Y]
                out[c, MASK_ATTACK + (centre + dy) * ATTACK_WIDTH + centre + dx] = 1


@leaf_kernel
def _position_taken(s: State, off: np.ndarray, pos: int, claim: bool) -> bool:
    """Whether position ``pos`` (``UnitAction.resourceUsage``'s unchecked arithmetic, :class:`GridGames`) is among
    the reserved ones: on the board ``GR_RESERVED``, off it ``off``. With ``claim``, reserve it instead."""
    grid, glob = s.grid, s.glob
    w = glob[G_W]
    cells = w * glob[G_H]
    if 0 <= pos < cells:
        if claim:
            mark(grid, GR_RESERVED, cells, pos)
        return marked(grid, GR_RESERVED, cells, pos)
    k = pos + w if pos < 0 else pos - cells + w
    if claim:
        mark(off, 0, 2 * w, k)
    return marked(off, 0, 2 * w, k)


@kernel
def agent_action(s: State, off: np.ndarray, player: int, actions: np.ndarray, source: np.ndarray) -> None:
    """``JNIAI.getAction(player, gs, action)`` into ``pa[player]``: ``PlayerAction.fromActionArrays`` over the
    cells whose ``source`` flag is 1 (the cells 0.4.3's ``step_async`` sends, in cell order), then
    ``fillWithNones(gs, player, 1)``.

    ``actions`` int ``[width*height, 7]`` holds each cell's ``[type, move, harvest, return, produce direction,
    produce type, attack offset]``. A cell whose unit is missing, not the player's or busy is skipped. The unit's
    action keeps its own type's parameter (a NONE keeps ``DIRECTION_NONE``, so NONE(-1)); it joins the PlayerAction
    only if its ``resourceUsage`` (a MOVE's or a PRODUCE's position, unchecked, and a PRODUCE's cost) is consistent
    with the usage of every assignment in progress plus the actions accepted before it (``ResourceUsage.
    consistentWith``: no shared position, and for each player whose usage is not 0, that usage plus the new cost
    within its resources); otherwise it is dropped and the unit gets NONE(1) like every idle unit left without an
    action. Illegal actions that pass are left to ``issueSafe``."""
    units, grid, glob, utt = s.units, s.grid, s.glob, s.utt
    w = glob[G_W]
    cells = w * glob[G_H]
    begin_decision(s)  # GR_RESERVED and G_RESERVED_RES: the usage of the assignments in progress
    new_round(off, 0, 2 * w)
    step = (-w, 1, w, -1)
    centre = ATTACK_WIDTH // 2
    n = 0
    for c in range(cells):
        if source[c] != 1:
            continue
        u = grid[GR_OCC, c]
        if u < 0 or units[u, U_PLAYER] != player or units[u, U_A_TYPE] != A_IDLE:
            continue
        atype = actions[c, 0]
        param, x, y = DIRECTION_NONE, 0, 0
        if atype == A_MOVE or atype == A_HARVEST or atype == A_RETURN:
            param = actions[c, atype]
        elif atype == A_PRODUCE:
            param = actions[c, 4]
            x = actions[c, 5]
        elif atype == A_ATTACK:
            x = units[u, U_X] + actions[c, 6] % ATTACK_WIDTH - centre
            y = units[u, U_Y] + actions[c, 6] // ATTACK_WIDTH - centre
        cost = utt[x, T_COST] if atype == A_PRODUCE else 0
        pos = c + step[param] if atype == A_MOVE or atype == A_PRODUCE else -1
        reserves = atype == A_MOVE or atype == A_PRODUCE
        if reserves and _position_taken(s, off, pos, False):
            continue
        if not in_progress_resources_allow(s, player, cost):
            continue
        if reserves:
            _position_taken(s, off, pos, True)
        glob[G_RESERVED_RES + player] += cost
        n = add_unit_action(s, player, n, u, atype, param, x, y)
    glob[G_PA_N + player] = n
    fill_with_nones(s, player, NONE_FILL)


@kernel
def issued_rewards(s: State, player: int, raw: np.ndarray) -> None:
    """The five reward terms that count ``player``'s orders of this cycle (0.4.3's ``ResourceGather``,
    ``ProduceWorker``, ``ProduceBuilding``, ``Attack`` and ``ProduceCombatUnit`` reward functions read the
    PlayerAction after ``issueSafe``, which made every order its unit cannot execute a NONE): each legal HARVEST or
    RETURN, PRODUCE of a Worker, of a Base or Barracks, ATTACK (of a cell holding a unit), PRODUCE of a Light,
    Heavy or Ranged adds 1 to its term, whether it executes later or not. Called before ``issueSafe``: issuing
    orders changes nothing ``can_execute`` reads."""
    pa = s.pa
    for k in range(R_RESOURCE, N_REWARDS):
        raw[k] = 0.0
    for k in range(s.glob[G_PA_N + player]):
        atype, x = pa[player, k, PA_TYPE], pa[player, k, PA_X]
        if not can_execute(s, pa[player, k, PA_UNIT], atype, pa[player, k, PA_PARAM], x, pa[player, k, PA_Y]):
            continue
        if atype == A_HARVEST or atype == A_RETURN:
            raw[R_RESOURCE] += 1.0
        elif atype == A_ATTACK:
            raw[R_ATTACK] += 1.0
        elif atype == A_PRODUCE:
            if x == WORKER:
                raw[R_WORKER] += 1.0
            elif x == BASE or x == BARRACKS:
                raw[R_BUILDING] += 1.0
            elif x == LIGHT or x == HEAVY or x == RANGED:
                raw[R_COMBAT] += 1.0


@leaf_kernel
def win_loss(s: State, player: int, over: bool, raw: np.ndarray) -> None:
    """``WinLossRewardFunction``: at game over +1 if ``player`` won, else -1 (a draw too); 0 before."""
    raw[R_WIN_LOSS] = 0.0
    if over:
        raw[R_WIN_LOSS] = 1.0 if winner(s) == player else -1.0


@leaf_kernel
def _generator_slot(f: int) -> bool:
    """Whether ``glob[f]`` holds a word of one of the engine's generators (the fast one's, the java ones')."""
    return (
        G_RNG <= f < G_RNG + N_WORDS
        or G_JAVA_RNG <= f < G_JAVA_RNG + N_STREAMS
        or G_JAVA_AI_RNG <= f < G_JAVA_AI_RNG + N_AI_STREAMS
    )


@kernel
def reset_game(g: GridGames, i: int) -> None:
    """Game ``i`` back at the map's time 0 (``PhysicalGameState.load`` + ``new GameState``), its generators going on
    (a random AI's draws continue from one episode to the next, as the JVM's do)."""
    copy_2d(g.units0, g.units[i])
    copy_2d(g.grid0, g.grid[i])
    glob = g.glob[i]
    for f in range(len(glob)):
        if not _generator_slot(f):
            glob[f] = g.glob0[f]


@record(split={name: 1 for name in ("actions", "source", "obs", "masks", "raw")})
class GridBuffers(NamedTuple):
    """A call's inputs and outputs, env e in row e: ``actions`` int64 ``[envs, width*height, 7]`` and ``source``
    int32 ``[envs, width*height]`` (the step's action arrays and the source-unit mask they are sent for), ``obs``
    int32 ``[envs, width*height, N_PLANES]``, ``masks`` int32 ``[envs, width*height, MASK_FIELDS]``, ``raw``
    float64 ``[envs, N_REWARDS]`` and ``done`` bool ``[envs]``."""

    actions: np.ndarray
    source: np.ndarray
    obs: np.ndarray
    masks: np.ndarray
    raw: np.ndarray
    done: np.ndarray


@leaf_kernel
def _env_of(g: GridGames, n_selfplay: int, i: int) -> int:
    """The first env of game ``i``: env ``2i`` (and ``2i + 1``) of a self-play game, ``n_selfplay + i`` of a bot
    game (``n_selfplay`` the self-play games)."""
    return 2 * i if i < n_selfplay else i + n_selfplay


@kernel
def reset_games(g: GridGames, b: GridBuffers, n_selfplay: int) -> None:
    """``JNIGridnetVecClient.reset``: every game at time 0 and its players' observations (``envSteps`` kept)."""
    for i in range(len(g.policies)):
        reset_game(g, i)
        e = _env_of(g, n_selfplay, i)
        observe(_game(g, i), 0, b.obs[e])
        if i < n_selfplay:
            observe(_game(g, i), 1, b.obs[e + 1])


@kernel
def mask_games(g: GridGames, b: GridBuffers, n_selfplay: int) -> None:
    """``JNIGridnetVecClient.getMasks(0)``: each env's mask, player 1's for the odd env of a self-play game."""
    for i in range(len(g.policies)):
        e = _env_of(g, n_selfplay, i)
        mask(_game(g, i), 0, b.masks[e])
        if i < n_selfplay:
            mask(_game(g, i), 1, b.masks[e + 1])


@kernel
def _agent_turn(g: GridGames, b: GridBuffers, i: int, player: int, e: int) -> None:
    """Env ``e``'s agent (``player`` of game ``i``) decides: its PlayerAction and the reward terms it earns."""
    s = _game(g, i)
    agent_action(s, g.off_board[i], player, b.actions[e], b.source[e])
    issued_rewards(s, player, b.raw[e])


@kernel
def step_games(g: GridGames, b: GridBuffers, n_selfplay: int, max_steps: int, next_step: bool) -> None:
    """``JNIGridnetVecClient.gameStep``: one cycle of every game. A self-play game issues player 0's orders before
    player 1 decides (``JNIGridnetClientSelfPlay.gameStep``); a bot game lets the agent (player 0) and the bot
    (player 1) decide on the same state, then issues both (``JNIGridnetClient.gameStep``). A game's episode ends at
    game over, or ``max_steps`` steps since the last episode end.

    Without ``next_step`` (0.4.3's autoreset) a game whose episode ends is reset at once: its envs get the new
    episode's observation with the last step's rewards and ``done``. With ``next_step`` (Gymnasium's NEXT_STEP
    autoreset, the faces of docs/gridnet.md) its envs get the final observation, and the next call, reading
    ``b.done`` as the previous call left it, resets the game instead of stepping it: the new episode's observation,
    zero rewards, ``done`` False."""
    for i in range(len(g.policies)):
        s = _game(g, i)
        e = _env_of(g, n_selfplay, i)
        selfplay = i < n_selfplay
        last = e + 1 if selfplay else e
        if next_step and b.done[e]:
            reset_game(g, i)
            for f in range(e, last + 1):
                g.env_steps[f] = 0
                b.done[f] = False
                raw = b.raw[f]
                for k in range(N_REWARDS):
                    raw[k] = 0.0
                observe(s, f - e, b.obs[f])
            continue
        _agent_turn(g, b, i, 0, e)
        if selfplay:
            issue_safe(s, 0)
            _agent_turn(g, b, i, 1, e + 1)
            issue_safe(s, 1)
        else:
            give_orders(s, P_RAW, g.policies[i])
        over = cycle(s)
        for f in range(e, last + 1):
            win_loss(s, f - e, over, b.raw[f])
            g.env_steps[f] += 1
        done = over or g.env_steps[e] >= max_steps
        if done and not next_step:
            reset_game(g, i)
        for f in range(e, last + 1):
            b.done[f] = done
            if done:
                g.env_steps[f] = 0
            observe(s, f - e, b.obs[f])


@kernel
def first_bad_action(b: GridBuffers) -> int:
    """The flat index into ``b.actions`` of the first component outside ``0 .. ACTION_NVEC[k] - 1`` among the cells
    ``b.source`` sends (the only ones 0.4.3 reads), or -1."""
    cells = len(b.source[0]) if len(b.source) > 0 else 0
    fields = len(ACTION_NVEC)
    for e in range(len(b.source)):
        source, actions = b.source[e], b.actions[e]
        for c in range(cells):
            if source[c] != 1:
                continue
            for k in range(fields):
                if actions[c, k] < 0 or actions[c, k] >= ACTION_NVEC[k]:
                    return (e * cells + c) * fields + k
    return -1
