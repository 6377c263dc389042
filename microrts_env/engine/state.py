"""The game state: a :class:`Scenario` laid out in the packed arrays of :mod:`microrts_env.engine.layout`."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._jit import leaf_kernel, record
from . import layout as L
from .jrandom import N_AI_STREAMS, N_STREAMS, ai_stream_states, java_seed, stream_states
from .prng import N_WORDS, seed_words
from .scenario import Scenario
from .utt import type_id, unit_type_table


@record
class State(NamedTuple):
    """The packed arrays of one game: the record every engine kernel takes (``layout`` names their rows and
    columns). Kernels read and write the arrays in place; the record itself is never rebuilt during a game.

    * ``units``  int32 ``[capacity, U_FIELDS]``: one row per unit, in MicroRTS unit-list order (``glob[G_N]`` rows in
      use: the map's units, then the produced ones; :func:`unit_capacity`).
    * ``grid``   int32 ``[GRID_ROWS, max(w*h + w + h, capacity) + 1]``: per-cell planes (cell ``x + y*w``) and scratch.
    * ``glob``   int64 ``[G_FIELDS]``: the scalars (time, counters, per-player tallies, the generator of v3 damage
      and CANCEL_RANDOM: ``glob[G_RNG_KIND]`` says which, ``glob[G_RNG:G_RNG+4]`` the fast one's words,
      ``glob[G_JAVA_RNG:G_JAVA_RNG+2]`` the java one's states, ``glob[G_JAVA_AI_RNG:G_JAVA_AI_RNG+3]`` those of the
      random AIs' java streams).
    * ``utt``    int32 ``[N_TYPES, T_FIELDS]``: the unit-type table.
    * ``pa``     int32 ``[2, capacity, PA_FIELDS]``: both players' PlayerActions of the current cycle.
    * ``events`` int32 ``[capacity, E_FIELDS]``: the attacks the last ``cycle()`` executed, in engine order.
    """

    units: np.ndarray
    grid: np.ndarray
    glob: np.ndarray
    utt: np.ndarray
    pa: np.ndarray
    events: np.ndarray


def unit_capacity(scenario: Scenario) -> int:
    """The rows a game of ``scenario`` can ever need: its units plus one per resource in the game (the players'
    and the units'), since every producible type costs at least 1 and resources are never created."""
    table = unit_type_table(scenario.utt_version)
    costs = [int(table[t, L.T_COST]) for t in range(L.N_TYPES) if any(table[:, L.T_PRODUCES] & (1 << t))]
    if min(costs) < 1:
        raise ValueError(f"unit-type table v{scenario.utt_version} has a producible type that costs nothing")
    stock = sum(scenario.resources) + sum(u.resources for u in scenario.units)
    return len(scenario.units) + stock


@leaf_kernel
def copy_1d(src: np.ndarray, dst: np.ndarray) -> None:
    """``dst[:] = src`` for two 1-D arrays of the same length, element by element (kernels allocate nothing)."""
    for c in range(len(src)):
        dst[c] = src[c]


@leaf_kernel
def copy_2d(src: np.ndarray, dst: np.ndarray) -> None:
    """``dst[:, :] = src`` for two 2-D arrays of the same shape, element by element."""
    for r in range(src.shape[0]):
        for c in range(src.shape[1]):
            dst[r, c] = src[r, c]


@leaf_kernel
def restore(start: State, s: State) -> None:
    """The game ``s`` back at ``start`` (a state of the same scenario, e.g. its time 0): its units, grid and glob
    copied (``pa`` and ``events`` are rewritten every cycle, ``utt`` never)."""
    copy_2d(start.units, s.units)
    copy_2d(start.grid, s.grid)
    copy_1d(start.glob, s.glob)


class GameState:
    """All mutable state of one game (MicroRTS ``GameState`` + ``PhysicalGameState``): the :class:`State` record
    the kernels take (:attr:`arrays`) and the scenario it was laid out from (:meth:`from_scenario`).

    ``units``, ``grid``, ``glob``, ``utt``, ``pa`` and ``events`` are the record's arrays (the same objects):
    ``units[i]`` is the i-th unit of the unit list (scenario order); ``grid[GR_*]`` are per-cell planes;
    ``glob[G_*]`` the scalars (the seeded generator of v3 damage and CANCEL_RANDOM: see :meth:`seed`); ``utt`` the
    unit-type table; ``pa`` the current PlayerActions; ``events`` the attacks executed by the last cycle.
    """

    def __init__(self, scenario: Scenario, arrays: State) -> None:
        self.scenario = scenario
        self.arrays = arrays
        self.units, self.grid, self.glob, self.utt, self.pa, self.events = arrays
        self._initial = arrays._replace(units=self.units.copy(), grid=self.grid.copy(), glob=self.glob.copy())

    @property
    def initial(self) -> State:
        """The state at time 0, what :meth:`reset` restores: copies of ``units``, ``grid`` and ``glob`` (shared:
        do not modify them) with this state's ``utt``, ``pa`` and ``events``."""
        return self._initial

    def reset(self, seed: int | None = None) -> None:
        """Return to the initial state of the scenario (time 0) and reseed the engine's generator."""
        np.copyto(self.units, self._initial.units)
        np.copyto(self.grid, self._initial.grid)
        np.copyto(self.glob, self._initial.glob)
        self.seed(seed)

    def seed(self, seed: int | None) -> None:
        """Seed the engine's generator (``None``: fresh OS entropy): the fast one with
        ``microrts_env.engine.prng.seed_words(seed)``, the java one as MicroRTS's ``UnitAction.r = new Random(seed)``
        and ``GameState.r = new Random(seed + 1)``, the random AIs' ``util.Sampler.generator = new Random(seed + 2)``
        and player ``p``'s AI's own ``r = new Random(seed + 3 + p)`` (``seed`` a Java long)."""
        if self.glob[L.G_RNG_KIND] == L.RNG_JAVA:
            seed = java_seed(seed)
            self.glob[L.G_JAVA_RNG : L.G_JAVA_RNG + N_STREAMS] = stream_states(seed)
            self.glob[L.G_JAVA_AI_RNG : L.G_JAVA_AI_RNG + N_AI_STREAMS] = ai_stream_states(seed)
        else:
            self.glob[L.G_RNG : L.G_RNG + N_WORDS] = seed_words(seed)

    @property
    def rng(self) -> str:
        """The engine's generator: ``"fast"`` or ``"java"``."""
        return L.RNG_NAMES[int(self.glob[L.G_RNG_KIND])]

    @classmethod
    def from_scenario(
        cls,
        scenario: Scenario,
        seed: int | None = None,
        pathfinder: str = "astar",
        fog: bool = False,
        rng: str = "fast",
    ) -> GameState:
        """A fresh state at time 0. ``seed`` seeds the engine's generator ``rng``: ``"fast"`` (xoshiro128**, the
        default) or ``"java"`` (MicroRTS's ``java.util.Random`` draws, see :meth:`seed`); ``fog`` limits player
        0's targeting and features to the enemies its units can see (partial observability)."""
        if pathfinder not in L.PF_NAMES:
            raise ValueError(f"unknown pathfinder {pathfinder!r}; expected one of {L.PF_NAMES}")
        if rng not in L.RNG_NAMES:
            raise ValueError(f"unknown generator rng={rng!r}; expected one of {L.RNG_NAMES}")
        w, h, n = scenario.width, scenario.height, len(scenario.units)
        capacity = unit_capacity(scenario)
        units = np.zeros((capacity, L.U_FIELDS), dtype=np.int32)
        # columns: the cells, then each stamp plane's current stamp (at index w*h); room for A*'s f up to w*h+w+h
        grid = np.zeros((L.GRID_ROWS, max(w * h + w + h, capacity) + 1), dtype=np.int32)
        grid[L.GR_OCC, :] = -1
        for x, y in scenario.walls:
            grid[L.GR_TERRAIN, x + y * w] = 1
        for i, (spec, uid, hp) in enumerate(zip(scenario.units, scenario.unit_ids(), scenario.unit_hp())):
            units[i, L.U_ID] = uid
            units[i, L.U_PLAYER] = spec.player
            units[i, L.U_TYPE] = type_id(spec.type)
            units[i, L.U_X] = spec.x
            units[i, L.U_Y] = spec.y
            units[i, L.U_HP] = hp
            units[i, L.U_HP0] = hp
            units[i, L.U_ALIVE] = 1
            units[i, L.U_RES] = spec.resources
            grid[L.GR_OCC, spec.x + spec.y * w] = i
        units[:, L.U_A_TYPE] = L.A_IDLE
        units[:, L.U_AA_TARGET] = -1
        units[:, L.U_I_TIME] = -1
        units[:, L.U_BY] = -1
        glob = np.zeros(L.G_FIELDS, dtype=np.int64)
        glob[L.G_RES], glob[L.G_RES + 1] = scenario.resources
        glob[L.G_NEXT_ID] = max(scenario.unit_ids()) + 1  # Unit.next_ID after the map's units are loaded
        glob[L.G_W], glob[L.G_H], glob[L.G_N] = w, h, n
        glob[L.G_CONFLICT] = scenario.conflict
        glob[L.G_PF] = L.PF_NAMES.index(pathfinder)
        glob[L.G_FOG] = 1 if fog else 0
        glob[L.G_RNG_KIND] = L.RNG_NAMES.index(rng)
        utt = np.array(unit_type_table(scenario.utt_version))
        pa = np.zeros((2, capacity, L.PA_FIELDS), dtype=np.int32)
        # at most one attack per unit completes in a cycle
        events = np.zeros((capacity, L.E_FIELDS), dtype=np.int32)
        state = cls(scenario, State(units, grid, glob, utt, pa, events))
        state.seed(seed)
        return state

    # ---- read-only views used by the trace writer, the envs and tests -------------------------------------------
    @property
    def time(self) -> int:
        """The current game cycle."""
        return int(self.glob[L.G_TIME])

    def alive(self) -> np.ndarray:
        """Indices of the units on the board, in unit-list order."""
        return np.flatnonzero(self.units[:, L.U_ALIVE] == 1)

    def team_hp(self, player: int) -> int:
        """Total hit points of ``player``'s units on the board."""
        u = self.units
        return int(u[(u[:, L.U_ALIVE] == 1) & (u[:, L.U_PLAYER] == player), L.U_HP].sum())

    def tally(self, base: int) -> list[int]:
        """A per-player tally ``[player 0, player 1]`` from ``glob`` (``base`` is a ``G_*`` pair offset)."""
        return [int(self.glob[base]), int(self.glob[base + 1])]
