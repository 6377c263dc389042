"""Packed-array layout of the game state.

The whole MicroRTS state lives in a handful of integer numpy arrays so that the engine functions can run either
interpreted (the readable reference) or compiled by numba (the fast path) from one source. This module names
every row and column of those arrays; nothing here allocates.

Arrays (see :class:`microrts_env.engine.state.GameState`):

* ``units``   int32 ``[capacity, U_FIELDS]``: one row per unit in MicroRTS unit-list order (map-file order, then
  the produced units in creation order); ``glob[G_N]`` rows are in use, and ``capacity`` is the map's units plus
  every unit the game's resources could ever pay for (``state.unit_capacity``).
* ``grid``    int32 ``[GRID_ROWS, max(width*height + width + height, capacity) + 1]``: per-cell planes, cell index
  ``x + y*width`` (the columns past the board hold stamps and A*'s per-f stacks).
* ``glob``    int64 ``[G_FIELDS]``: scalars (time, counters, per-player tallies).
* ``utt``     int32 ``[N_TYPES, T_FIELDS]``: the unit-type table.
* ``pa``      int32 ``[2, capacity, PA_FIELDS]``: the two players' PlayerActions of the current cycle.
* ``events``  int32 ``[max_events, E_FIELDS]``: attack executions of the last ``cycle()`` in engine order.
"""

# ---- unit types (ids in MicroRTS creation order, UnitTypeTable.java:292-295) ----------------------------------
RESOURCE, BASE, BARRACKS, WORKER, LIGHT, HEAVY, RANGED = 0, 1, 2, 3, 4, 5, 6
N_TYPES = 7
TYPE_NAMES = ("Resource", "Base", "Barracks", "Worker", "Light", "Heavy", "Ranged")

# ---- unit-type table columns ---------------------------------------------------------------------------------
(
    T_HP,
    T_MIN_DMG,
    T_MAX_DMG,
    T_RANGE,
    T_MOVE_TIME,
    T_ATTACK_TIME,
    T_SIGHT,
    T_CAN_MOVE,
    T_CAN_ATTACK,
    T_CAN_HARVEST,
    T_IS_RESOURCE,
    T_IS_STOCKPILE,
    T_COST,
    T_PRODUCE_TIME,
    T_HARVEST_TIME,
    T_RETURN_TIME,
    T_HARVEST_AMOUNT,
    T_PRODUCES,
) = range(18)
T_FIELDS = 18
# T_PRODUCES is a bit set over type ids (bit t: the type produces type t); UnitType.produces lists the types in
# increasing id order in every table, so the bits give that list's order too (utt.py checks it).

# ---- unit action types (UnitAction.java:30-60) and directions (:69-101) --------------------------------------
A_IDLE = -1  # no assignment (the unit is idle and may take an order)
A_NONE, A_MOVE, A_HARVEST, A_RETURN, A_PRODUCE, A_ATTACK = 0, 1, 2, 3, 4, 5
ACTION_NAMES = ("wait", "move", "harvest", "return", "produce", "attack_location")
UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3
DIRECTION_NAMES = ("up", "right", "down", "left")
DX = (0, 1, 0, -1)
DY = (-1, 0, 1, 0)

# ---- abstract actions of the AbstractionLayerAI ---------------------------------------------------------------
AA_NONE, AA_ATTACK, AA_IDLE, AA_MOVE_NEAR, AA_HARVEST, AA_TRAIN, AA_BUILD = 0, 1, 2, 3, 4, 5, 6
AA_NAMES = (None, "Attack", "Idle", "MoveNear", "Harvest", "Train", "Build")

# ---- why an order was replaced by the engine -------------------------------------------------------------------
R_NONE, R_CONFLICT, R_ILLEGAL = 0, 1, 2
REPLACED_NAMES = (None, "conflict", "illegal")

# ---- unit columns -----------------------------------------------------------------------------------------------
(
    U_ID,
    U_PLAYER,
    U_TYPE,
    U_X,
    U_Y,
    U_HP,
    U_ALIVE,
    U_HP0,
    U_A_TYPE,
    U_A_PARAM,
    U_A_X,
    U_A_Y,
    U_A_START,
    U_A_SEQ,
    U_AA_TYPE,
    U_AA_TARGET,
    U_AA_RANGE,
    U_AA_SEQ,
    U_I_TYPE,
    U_I_PARAM,
    U_I_X,
    U_I_Y,
    U_I_REASON,
    U_I_TIME,
    U_MARK,
    U_RES,
    U_BY,
    U_AA_BASE,
    U_AA_UTYPE,
    U_AA_X,
    U_AA_Y,
    U_AA_DONE,
) = range(32)
U_FIELDS = 32
# U_RES: the resources the unit carries (a Worker), holds (a Resource) or 0. U_BY: the index of the unit that
# produced it (-1 for a unit of the map). A PRODUCE assignment keeps the produced type in U_A_X (U_I_X, PA_X).
# The abstract action's fields: U_AA_TARGET the attacked / moved-to unit or a Harvest's Resource, U_AA_BASE a
# Harvest's stockpile, U_AA_UTYPE the type a Train or a Build makes, U_AA_X / U_AA_Y a Build's site (x = -1, y = 0
# when findBuildingPosition found none), U_AA_DONE a Train's ``completed`` flag (set by its first execute).

# ---- grid planes ------------------------------------------------------------------------------------------------
# Scratch planes marked with stamps: a cell is marked iff ``grid[row, c] == grid[row, width*height]`` (the current
# stamp, kept just past the board); starting a new marking round is one increment, not a clear of every cell.
GR_TERRAIN = 0  # 0 free, 1 wall
GR_OCC = 1  # index of the unit in the cell, -1 if empty
GR_RU = 3  # stamp plane: cells claimed by earlier desires of the deciding player (AbstractionLayerAI ru)
GR_RESERVED = 4  # stamp plane: in-progress move reservations plus accepted desires (PlayerAction resource usage)
# pathfinder work arrays: GR_OPEN / GR_PARENT the opened entries (cell, parent), GR_BELOW the next entry down in
# A*'s per-f stack, GR_CLOSED each closed cell's parent, GR_COST each opened cell's path cost, GR_BUCKET the top
# entry of the stack of each f (indexed by f, up to cells + width + height)
GR_BUCKET, GR_OPEN, GR_BELOW, GR_PARENT, GR_CLOSED, GR_COST = 2, 5, 6, 7, 8, 9
GR_SEEN = 10  # stamp plane: cells the current search has opened
GR_ORDER = 11  # scratch: unit indices sorted by abstract-action insertion order / ready-to-execute order
GRID_ROWS = 12

# ---- scalars ---------------------------------------------------------------------------------------------------
G_TIME = 0
G_SEQ = 1  # next GameState.unitActions insertion stamp
G_AA_SEQ = 2  # next AbstractionLayerAI.actions insertion stamp
G_W, G_H, G_N = 3, 4, 5
G_CONFLICT = 6  # 1 CANCEL_BOTH, 2 CANCEL_RANDOM, 3 CANCEL_ALTERNATING
G_CANCEL_COUNTER = 7
G_PF = 8  # pathfinder: 0 A*, 1 BFS
G_N_EVENTS = 9
G_PA_N = 10  # [10, 11]: number of entries in each player's PlayerAction
# per-player tallies, each a pair [player 0, player 1]
G_DAMAGE = 12  # hp actually removed from enemies (capped at the victim's remaining hp)
G_DAMAGE_RAW = 14  # damage including overkill
G_ATTACKS = 16  # attacks completed (hits and misses)
G_HITS = 18
G_DEAD_ATTACKS = 20  # attacks that landed although the attacker died earlier in the same cycle
G_KILLS = 22
G_FRIENDLY = 24
G_CANCELLED = 26  # orders cancelled by a same-cycle conflict
G_ILLEGAL = 28  # orders replaced by issueSafe because they were not executable
G_FOG = 30  # 1: player 0's queries (targets, features) see only enemies within its units' sight radii
G_RNG = 31  # [31, 35): the engine's xoshiro128** words (microrts_env.engine.prng): v3 damage, CANCEL_RANDOM
G_N_MOVES = 35  # moves executed by the last cycle (with G_N_EVENTS, its attacks: 0 and 0 = it changed no unit)
G_RNG_KIND = 36  # the engine's generator: RNG_FAST (the G_RNG words) or RNG_JAVA (the G_JAVA_RNG states)
G_JAVA_RNG = 37  # [37, 39): java.util.Random states of UnitAction.r and GameState.r (microrts_env.engine.jrandom)
G_RES = 39  # [39, 41): each player's resources (Player.resources)
G_PRODUCED = 41  # [41, 43): units each player produced
G_NEXT_ID = 43  # Unit.next_ID: the id the next produced unit takes
G_N_PRODUCED = 44  # units the last cycle produced (the rows G_N - G_N_PRODUCED .. G_N - 1)
G_AA_CHANGES = 45  # changes made to the abstract actions so far (entries put with new contents, deleted, executed)
G_UNSETTLED = 46  # 1: the next getAction of a full-game AI may change its abstract actions (no quiet-stretch skip)
G_RESERVED_RES = 47  # [47, 49): resources reserved by PRODUCEs in progress (+ accepted desires), per player
# -- the random AIs' generators (microrts_env.engine.random_ai) --
G_JAVA_AI_RNG = 49  # [49, 52): java.util.Random states of util.Sampler.generator and each player's AI's own r
G_FIELDS = 52

# ---- PlayerAction entries ---------------------------------------------------------------------------------------
PA_UNIT, PA_TYPE, PA_PARAM, PA_X, PA_Y = range(5)  # PA_PARAM: direction or wait; PA_X, PA_Y: attacked cell,
PA_FIELDS = 5  # PA_X of a PRODUCE: the produced type

# ---- attack events ------------------------------------------------------------------------------------------------
(E_BY, E_X, E_Y, E_ATTACKER_ALIVE, E_VICTIM, E_HP_BEFORE, E_HP_AFTER, E_DMG) = range(8)
E_FIELDS = 8

# ---- policies -------------------------------------------------------------------------------------------------------
P_RUSH, P_HOLD, P_IDLE, P_EXTERNAL, P_RAW, P_FOCUS = 0, 1, 2, 3, 4, 5
# MicroRTS's AbstractionLayerAI strategies (src/ai/abstraction/*.java): the full game's scripted AIs
P_WORKER_RUSH, P_LIGHT_RUSH, P_HEAVY_RUSH, P_RANGED_RUSH = 6, 7, 8, 9
P_WORKER_DEFENSE, P_LIGHT_DEFENSE, P_HEAVY_DEFENSE, P_RANGED_DEFENSE = 10, 11, 12, 13
POLICY_NAMES: tuple[str, ...] = (
    "rush",
    "hold",
    "idle",
    "external",
    "raw",
    "focus",
    "WorkerRush",
    "LightRush",
    "HeavyRush",
    "RangedRush",
    "WorkerDefense",
    "LightDefense",
    "HeavyDefense",
    "RangedDefense",
)
POLICY_ALIASES = {"PassiveAI": "idle"}  # MicroRTS's PassiveAI is the idle policy (PassiveAI.java: fillWithNones(10))
SCRIPTED_POLICIES = ("rush", "hold", "idle", "focus")
# -- MicroRTS's random AIs (microrts_env.engine.random_ai), by their Java class names; codes after every name above --
RANDOM_AI_NAMES = ("RandomBiasedAI", "RandomBiasedSingleUnitAI", "RandomAI")
P_RANDOM_BIASED = len(POLICY_NAMES)
P_RANDOM_BIASED_SINGLE_UNIT = P_RANDOM_BIASED + 1
P_RANDOM = P_RANDOM_BIASED + 2
POLICY_NAMES = POLICY_NAMES + RANDOM_AI_NAMES
FULL_GAME_AIS = ("PassiveAI",) + POLICY_NAMES[P_WORKER_RUSH : P_RANGED_DEFENSE + 1] + RANDOM_AI_NAMES
"""The MicroRTS AIs, by class name: they play the full game, and their traces carry its fields."""
PF_ASTAR, PF_BFS = 0, 1
PF_NAMES = ("astar", "bfs")
RNG_FAST, RNG_JAVA = 0, 1  # the engine's generator (G_RNG_KIND): xoshiro128** or MicroRTS's java.util.Random
RNG_NAMES = ("fast", "java")
NONE_DURATION = 10  # AbstractionLayerAI / PassiveAI fillWithNones duration
