"""``MicroRTSGridModeVecEnv``: gym-microrts 0.4.3's gridnet vector env (``gym_microrts/envs/new_vec_env.py``) on
the engine, without a JVM; every game steps in one compiled call (:mod:`.kernels`; docs/gridnet.md).
"""

from __future__ import annotations

import functools
import json
import os
from collections.abc import Callable, Sequence
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from .._jit import specialise
from ..engine.game import policy_id
from ..engine.layout import FULL_GAME_AIS, P_RAW
from ..engine.scenario import Scenario
from ..engine.state import GameState, State
from ..envs.render import render as render_state
from ..envs.render import rgb_array
from ..maps import packaged_map, packaged_maps
from ..validation import checked_integer
from .kernels import (
    ACTION_NVEC,
    MASK_FIELDS,
    N_PLANES,
    N_REWARDS,
    GridBuffers,
    GridGames,
    first_bad_action,
    mask_games,
    reset_games,
    step_games,
)

DEFAULT_REWARD_WEIGHT = np.array([0.0, 1.0, 0.0, 0.0, 0.0, 5.0])
"""0.4.3's default ``reward_weight``: resource gathered 1, combat unit produced 5."""

FRAME_SIZE = 640
"""The side, in pixels, of ``render("rgb_array")``'s frame (0.4.3's Java viewer draws 640x640)."""


def resolve_map(map_path: str | os.PathLike[str]) -> Path:
    """The map file of ``map_path`` as gym-microrts resolves it (relative to MicroRTS's root, so
    ``"maps/10x10/basesTwoWorkers10x10.xml"`` is the packaged map of that name; an absolute path or another existing
    file is itself); ``FileNotFoundError`` otherwise."""
    packaged = packaged_map(map_path)
    if packaged is not None:
        return packaged
    path = Path(map_path)
    if path.is_file():
        return path
    raise FileNotFoundError(
        f"map {os.fspath(map_path)!r} not found: neither a packaged map ('maps/...', e.g. {packaged_maps()[0]!r}; "
        "microrts_env.maps.packaged_maps() lists them) nor a file"
    )


def ai_class(ai: Any) -> str:
    """The MicroRTS class name of an ``ai2s`` entry: a function of :mod:`.microrts_ai` (``microrts_ai.workerRushAI``,
    called with no table) or a class name of ``layout.FULL_GAME_AIS``; ``ValueError`` otherwise."""
    name = ai() if callable(ai) else ai
    if not isinstance(name, str) or name not in FULL_GAME_AIS:
        raise ValueError(
            f"unknown AI {ai!r}: expected a function of microrts_env.gridnet.microrts_ai or one of "
            + ", ".join(FULL_GAME_AIS)
        )
    return name


@functools.cache
def unit_type_table_json() -> dict[str, Any]:
    """MicroRTS's original unit-type table as ``UnitTypeTable.toJSON`` writes it (0.4.3's ``env.utt``)."""
    text = resources.files("microrts_env").joinpath("data/utt_v1.json").read_text()
    table: dict[str, Any] = json.loads(text)
    return table


class MicroRTSGridModeVecEnv:
    """gym-microrts 0.4.3's ``MicroRTSGridModeVecEnv``, the same constructor, methods, arrays and semantics, run by
    the engine (docs/gridnet.md lists the correspondence and the 0.4.3 behaviour kept).

    Envs ``0 .. num_selfplay_envs - 1`` are self-play games, two envs each (env ``2i`` player 0, ``2i + 1`` player
    1, each seeing the board with its own units as owner 1); the next ``num_bot_envs`` are games of player 0
    against ``ai2s[j]``. Each step is one game cycle; an episode ends at game over or after ``max_steps`` steps, and
    its game restarts at once (the step returns the new episode's observation with the finished one's reward and
    ``done``).

    Args:
        num_selfplay_envs: envs of self-play games (even: two per game).
        num_bot_envs: envs against a bot, one per entry of ``ai2s``.
        partial_obs: 0.4.3's partially observable mode; not supported (``NotImplementedError``).
        max_steps: the steps after which an episode ends (counted per env from its last episode end; 0.4.3's
            ``reset()`` does not restart the count).
        render_theme: kept, unused (0.4.3 passes it to no viewer either).
        frame_skip: kept, unused, as in 0.4.3 (its client never receives it).
        ai2s: the bots, functions of :mod:`microrts_env.gridnet.microrts_ai` (or their class names).
        map_path: a packaged map (``"maps/16x16/basesWorkers16x16.xml"``) or a map file.
        reward_weight: the weights of the six raw rewards in the step's reward.
    """

    metadata: ClassVar[dict[str, Any]] = {"render.modes": ["human", "rgb_array"], "video.frames_per_second": 150}

    def __init__(
        self,
        num_selfplay_envs: int,
        num_bot_envs: int,
        partial_obs: bool = False,
        max_steps: int = 2000,
        render_theme: int = 2,
        frame_skip: int = 0,
        ai2s: Sequence[Callable[..., str] | str] = (),
        map_path: str = "maps/10x10/basesTwoWorkers10x10.xml",
        reward_weight: np.ndarray = DEFAULT_REWARD_WEIGHT,
    ) -> None:
        self.num_selfplay_envs = checked_integer(num_selfplay_envs, 0, "num_selfplay_envs must be an integer >= 0")
        self.num_bot_envs = checked_integer(num_bot_envs, 0, "num_bot_envs must be an integer >= 0")
        self.num_envs = self.num_selfplay_envs + self.num_bot_envs
        if self.num_envs == 0:
            raise ValueError("num_selfplay_envs + num_bot_envs must be at least 1")
        if self.num_selfplay_envs % 2 != 0:
            raise ValueError(
                f"num_selfplay_envs counts players, two per game: it must be even, got {num_selfplay_envs}"
            )
        if self.num_bot_envs != len(ai2s):
            raise ValueError(
                f"for each environment, a microrts ai should be provided: {num_bot_envs} bot envs, {len(ai2s)} ai2s"
            )
        if partial_obs:
            raise NotImplementedError("partial_obs=True (0.4.3's fog of war) is not supported by this env yet")
        self.partial_obs = bool(partial_obs)
        self.max_steps = checked_integer(max_steps, 1, "max_steps must be a positive integer")
        self.render_theme = render_theme
        self.frame_skip = frame_skip
        self.ai2s = list(ai2s)
        self.map_path = map_path
        self.reward_weight = reward_weight
        self.scenario = Scenario.from_xml(resolve_map(map_path))
        self.height, self.width = self.scenario.height, self.scenario.width
        self.utt = unit_type_table_json()
        self.num_planes = [5, 5, 3, len(self.utt["unitTypes"]) + 1, 6]
        cells = self.height * self.width
        self.observation_space = spaces.Box(0, 1, (self.height, self.width, sum(self.num_planes)), dtype=np.int32)
        self.action_space = spaces.MultiDiscrete(np.array([ACTION_NVEC] * cells).flatten())
        self.action_plane_space = spaces.MultiDiscrete(list(ACTION_NVEC))
        self.source_unit_idxs = np.tile(np.arange(cells), (self.num_envs, 1))[:, :, None]
        self._n_selfplay_games = self.num_selfplay_envs // 2
        policies = [P_RAW] * self._n_selfplay_games + [policy_id(ai_class(ai)) for ai in self.ai2s]
        self.games = _games(self.scenario, policies, self.num_envs)
        self._buffers = GridBuffers(
            np.zeros((self.num_envs, cells, len(ACTION_NVEC)), dtype=np.int64),
            np.zeros((self.num_envs, cells), dtype=np.int32),
            np.zeros((self.num_envs, cells, N_PLANES), dtype=np.int32),
            np.zeros((self.num_envs, cells, MASK_FIELDS), dtype=np.int32),
            np.zeros((self.num_envs, N_REWARDS)),
            np.zeros(self.num_envs, dtype=bool),
        )
        self._started = False
        self._pending = False

    # ---- the compiled entry points -------------------------------------------------------------------------------
    @functools.cached_property
    def _reset(self) -> Callable[[GridGames, GridBuffers, int], None]:
        return specialise(reset_games, self.games, self._buffers, self._n_selfplay_games)

    @functools.cached_property
    def _mask(self) -> Callable[[GridGames, GridBuffers, int], None]:
        return specialise(mask_games, self.games, self._buffers, self._n_selfplay_games)

    @functools.cached_property
    def _check(self) -> Callable[[GridBuffers], int]:
        return specialise(first_bad_action, self._buffers)

    @functools.cached_property
    def _step(self) -> Callable[[GridGames, GridBuffers, int, int, bool], None]:
        return specialise(step_games, self.games, self._buffers, self._n_selfplay_games, self.max_steps, False)

    def _fresh(self, **fields: np.ndarray) -> GridBuffers:
        """The buffers with new output arrays (each call returns arrays of its own, as 0.4.3 does)."""
        self._buffers = self._buffers._replace(**fields)
        return self._buffers

    def seed_games(self, seeds: Sequence[int | None]) -> None:
        """Seed game i's generators (a random AI's draws) with ``seeds[i]``, as ``GameState.from_scenario(...,
        seed, rng="java")`` seeds them, games counted as :meth:`state` counts them (self-play games first); None
        leaves a game's generators going on. Call it before :meth:`reset`, which starts the games from those
        generators. Not in 0.4.3, whose random AIs share the JVM's one stream; the constructor seeds game i with i."""
        if len(seeds) != len(self.games.policies):
            n = len(self.games.policies)
            raise ValueError(f"seed_games needs one seed (or None) per game, {n}, got {len(seeds)}")
        for i, seed in enumerate(seeds):
            if seed is not None:
                self.games.glob[i][:] = GameState.from_scenario(self.scenario, seed=seed, rng="java").arrays.glob

    # ---- the VecEnv ----------------------------------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        """Every game at time 0; the observations, int32 ``(num_envs, height, width, 27)``."""
        b = self._fresh(obs=np.empty_like(self._buffers.obs))
        self._reset(self.games, b, self._n_selfplay_games)
        self._started = True
        return b.obs.reshape(self.num_envs, self.height, self.width, -1)

    def get_action_mask(self) -> np.ndarray:
        """The legal action types and parameters of each cell's unit, int32 ``(num_envs, height*width, 78)``; sets
        :attr:`source_unit_mask` (int32 ``(num_envs, height*width)``: 1 at the cells of the player's idle units),
        the cells :meth:`step` sends actions for."""
        self._require_reset()
        b = self._fresh(masks=np.empty_like(self._buffers.masks))
        self._mask(self.games, b, self._n_selfplay_games)
        self.source_unit_mask = b.masks[:, :, 0]
        return b.masks[:, :, 1:]

    def step_async(self, actions: np.ndarray) -> None:
        """Take one action array per cell (``(num_envs, height*width*7)`` or any shape of that size, the cells in
        row-major order); only those of the cells :attr:`source_unit_mask` flags are used."""
        self._require_reset()
        if not hasattr(self, "source_unit_mask"):
            raise RuntimeError("call get_action_mask() before step(): it sets source_unit_mask, the cells acted on")
        a = np.asarray(actions)
        cells, fields = self.height * self.width, len(ACTION_NVEC)
        if a.size != self.num_envs * cells * fields or not np.issubdtype(a.dtype, np.integer):
            raise ValueError(
                f"actions must be {self.num_envs * cells * fields} integers ({self.num_envs} envs x {cells} cells x "
                f"{list(ACTION_NVEC)}), got {a.dtype} {a.shape}"
            )
        b = self._fresh(
            # C-contiguous, aligned, writeable: the compiled entry points' types are fixed at their first call
            actions=np.require(a.reshape(self.num_envs, cells, fields), np.int64, ("C", "A", "W")),
            source=np.require(self.source_unit_mask, np.int32, ("C", "A", "W")),
        )
        self.check_actions(b)
        self._pending = True

    def check_actions(self, b: GridBuffers) -> None:
        """``ValueError`` naming the first action component of ``b.actions`` outside its range among the cells
        ``b.source`` sends."""
        bad = int(self._check(b))
        if bad >= 0:
            e, c, k = np.unravel_index(bad, b.actions.shape)
            raise ValueError(
                f"env {e}, cell {c}: action component {k} is {b.actions[e, c, k]}, outside 0..{ACTION_NVEC[k] - 1}"
            )

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, np.ndarray]]]:
        """One cycle of every game on the actions of :meth:`step_async`: ``(obs, raw_rewards @ reward_weight, done,
        infos)``, ``infos[e]["raw_rewards"]`` env e's six raw rewards (win/loss, resource gathered, worker produced,
        building produced, attack, combat unit produced)."""
        if not self._pending:
            raise RuntimeError("step_wait() needs the actions of a step_async() first")
        b = self._fresh(
            obs=np.empty_like(self._buffers.obs),
            raw=np.empty_like(self._buffers.raw),
            done=np.empty_like(self._buffers.done),
        )
        self._step(self.games, b, self._n_selfplay_games, self.max_steps, False)
        self._pending = False
        obs = b.obs.reshape(self.num_envs, self.height, self.width, -1)
        return obs, b.raw @ self.reward_weight, b.done, [{"raw_rewards": row} for row in b.raw]

    def step(self, ac: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, np.ndarray]]]:
        """:meth:`step_async` then :meth:`step_wait`."""
        self.step_async(ac)
        return self.step_wait()

    def getattr_depth_check(self, name: str, already_found: bool) -> str | None:
        """What Stable-Baselines3's ``VecEnvWrapper`` asks its env (0.4.3 has it): this class's path if it has
        attribute ``name`` and a wrapper already found one (the wrapper's would be hidden), else None."""
        if hasattr(self, name) and already_found:
            return f"{type(self).__module__}.{type(self).__name__}"
        return None

    def state(self, i: int) -> GameState:
        """Game ``i`` (self-play games first) as a :class:`GameState` over its rows (shared, not copied)."""
        g = self.games
        return GameState(self.scenario, State(g.units[i], g.grid[i], g.glob[i], g.utt, g.pa[i], g.events[i]))

    def render(self, mode: str = "human") -> np.ndarray | None:
        """The first game: ``"human"`` prints the text board, ``"rgb_array"`` returns a 640x640x3 uint8 frame."""
        self._require_reset()
        if mode == "rgb_array":
            return rgb_array(self.state(0), cell=FRAME_SIZE // max(self.height, self.width))
        if mode != "human":
            raise ValueError(f"render mode must be 'human' or 'rgb_array', got {mode!r}")
        render_state(self.state(0), "human")
        return None

    def close(self) -> None:
        """Nothing to release (no JVM)."""

    def _require_reset(self) -> None:
        if not self._started:
            raise RuntimeError("call reset() first: the games start there, as 0.4.3's clients do")


def _games(scenario: Scenario, policies: list[int], num_envs: int) -> GridGames:
    """The games of ``policies`` (``P_RAW`` for a self-play game) at time 0; game i's generators seeded with i."""
    states = [GameState.from_scenario(scenario, seed=i, rng="java").arrays for i in range(len(policies))]
    start = states[0]
    return GridGames(
        np.stack([s.units for s in states]),
        np.stack([s.grid for s in states]),
        np.stack([s.glob for s in states]),
        np.stack([s.pa for s in states]),
        np.stack([s.events for s in states]),
        np.zeros((len(policies), 1, 2 * scenario.width + 1), dtype=np.int32),
        start.utt,
        start.units.copy(),
        start.grid.copy(),
        start.glob.copy(),
        np.array(policies, dtype=np.int64),
        np.zeros(num_envs, dtype=np.int64),
    )
