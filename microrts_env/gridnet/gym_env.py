"""``MicroRTS/Gridnet-v0``: the full game, one player against a scripted AI, as a Gymnasium env
(:class:`GridnetEnv`) and its native vector form (:class:`GridnetVectorEnv`, every game in one compiled call), both
on the kernels of :class:`~microrts_env.gridnet.MicroRTSGridModeVecEnv` (docs/gridnet.md).

```python
import gymnasium
import microrts_env  # registers MicroRTS/Gridnet-v0

env = gymnasium.make("MicroRTS/Gridnet-v0", map="maps/8x8/basesWorkers8x8.xml", opponent="workerRushAI")
obs, info = env.reset(seed=0)
mask = env.unwrapped.action_masks()  # bool (8*8*78,), for sb3-contrib's MaskablePPO
envs = gymnasium.make_vec("MicroRTS/Gridnet-v0", num_envs=64, vectorization_mode="vector_entry_point")
```
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..envs import render as viewer
from ..validation import checked_integer
from . import microrts_ai
from .core import GridCore, checked_render_mode
from .kernels import ACTION_NVEC, N_PLANES

DEFAULT_MAP = "maps/10x10/basesTwoWorkers10x10.xml"
"""0.4.3's default ``map_path``."""

DEFAULT_OPPONENT = "workerRushAI"

Opponent = str | Callable[..., str]


def opponent_ai(opponent: Opponent) -> Opponent:
    """``opponent`` as an ``ai2s`` entry: a name of :mod:`.microrts_ai` (``"workerRushAI"``) is its function; a
    function of it or a MicroRTS class name (``"WorkerRush"``) is itself (the vec env checks it)."""
    if isinstance(opponent, str) and opponent in microrts_ai.AI_CLASSES:
        maker: Callable[..., str] = getattr(microrts_ai, opponent)
        return maker
    return opponent


def _spaces(core: GridCore) -> tuple[spaces.Box, spaces.MultiDiscrete]:
    cells = core.height * core.width
    observation = spaces.Box(0, 1, (core.height, core.width, N_PLANES), dtype=np.int32)
    return observation, spaces.MultiDiscrete(np.array(list(ACTION_NVEC) * cells))


class GridnetEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """``MicroRTS/Gridnet-v0``: the full MicroRTS game, player 0 against a scripted AI, one action per cell.

    ## Description
    The game and encoding of gym-microrts 0.4.3's ``MicroRTSGridModeVecEnv`` bot env (docs/gridnet.md): every step
    is one game cycle in which the agent gives an order to each of its idle units and the opponent plays.

    ## Action Space
    ``MultiDiscrete([6, 4, 4, 4, 4, 7, 49] * height * width)``: for each cell in row-major order, the action type
    (NONE, MOVE, HARVEST, RETURN, PRODUCE, ATTACK), the move, harvest, return and produce directions, the produced
    type and the attack target's offset in the 7x7 square centred on the unit. Only the cells of idle units of the
    agent are read. :meth:`action_masks` gives the legal values, bool ``(height * width * 78,)``.

    ## Observation Space
    ``Box(0, 1, (height, width, 27), int32)``: per cell one-hot hit points (5), resources (5), owner (3: none, the
    agent, the opponent), unit type (8) and current action (6), as 0.4.3 encodes them.

    ## Rewards
    The six raw rewards (win/loss, resource gathered, worker produced, building produced, attack, combat unit
    produced; ``info["raw_rewards"]``) weighted by ``reward_weight`` (0.4.3's default ``[0, 1, 0, 0, 0, 5]``).

    ## Starting State
    The map at time 0. ``reset(seed=s)`` seeds the game's generators (a random opponent's draws) with ``s``;
    ``reset()`` lets them go on.

    ## Episode End
    Terminated at game over, truncated after ``max_steps`` steps.

    ## Arguments
    ``map`` (a packaged map such as ``"maps/8x8/basesWorkers8x8.xml"`` or a map file; default 0.4.3's
    ``"maps/10x10/basesTwoWorkers10x10.xml"``), ``opponent`` (a name of :mod:`microrts_env.gridnet.microrts_ai`
    such as ``"workerRushAI"``, its function, or a MicroRTS class name; ``"workerRushAI"``), ``max_steps`` (2000),
    ``reward_weight`` (six floats), ``render_mode`` (``"human"``, ``"ansi"``, ``"rgb_array"``).

    ## Version History
    * v0: initial version.
    """

    metadata: dict[str, Any] = {"render_modes": ["human", "ansi", "rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __init__(
        self,
        map: str = DEFAULT_MAP,
        opponent: Opponent = DEFAULT_OPPONENT,
        max_steps: int = 2000,
        reward_weight: np.ndarray | None = None,
        render_mode: str | None = None,
    ) -> None:
        checked_render_mode(render_mode, self.metadata["render_modes"])
        self._core = GridCore(0, [opponent_ai(opponent)], map, max_steps, reward_weight)
        self.map, self.opponent, self.max_steps, self.render_mode = map, opponent, max_steps, render_mode
        self.reward_weight = self._core.vec.reward_weight
        self.observation_space, self.action_space = _spaces(self._core)
        self._shape = (1, self._core.height * self._core.width, len(ACTION_NVEC))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """The map at time 0 (``seed`` seeds the game's generators; None lets them go on)."""
        super().reset(seed=seed)
        self._core.reset([seed])
        if self.render_mode == "human":
            self.render()
        return self._core.observations()[0], {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One game cycle on ``action`` (``height * width * 7`` integers)."""
        a = np.asarray(action)
        if a.size != np.prod(self._shape) or a.dtype.kind not in "iu":
            raise ValueError(f"action must be {np.prod(self._shape)} integers (MultiDiscrete), got {a.dtype} {a.shape}")
        core = self._core
        core.step(a.reshape(self._shape))
        if self.render_mode == "human":
            self.render()
        info = {"raw_rewards": core.raw_rewards()[0]}
        return (
            core.observations()[0],
            float(core.rewards()[0]),
            bool(core.terminations()[0]),
            bool(core.truncations()[0]),
            info,
        )

    def action_masks(self) -> np.ndarray:
        """bool ``(height * width * 78,)``: each cell's legal action types and parameters now (all False at a cell
        without an idle unit of the agent); sb3-contrib's ``MaskablePPO`` reads it."""
        return self._core.action_masks()[0]

    def render(self) -> str | np.ndarray | None:
        """``ansi``: the board as text; ``rgb_array``: an RGB frame; ``human``: prints the text board."""
        if self.render_mode is None:
            return None
        return viewer.render(self._core.vec.state(0), self.render_mode)


class GridnetVectorEnv(VectorEnv):
    """``MicroRTS/Gridnet-v0`` batched: ``num_envs`` games against the opponent, stepped in one compiled call
    (``gymnasium.make_vec("MicroRTS/Gridnet-v0", num_envs=N, vectorization_mode="vector_entry_point")``).

    The game, spaces, rewards and episode ends of :class:`GridnetEnv`, batched: observations int32 ``(num_envs,
    height, width, 27)``, actions ``(num_envs, height * width * 7)``, :meth:`action_masks` bool ``(num_envs,
    height * width * 78)``, ``infos["raw_rewards"]`` float64 ``(num_envs, 6)`` (with its ``_raw_rewards`` mask).
    ``reset(seed=s)`` seeds game i with ``s + i`` (or ``seed[i]`` from a list; None lets the generators go on).
    Autoreset is Gymnasium's NEXT_STEP: the step after a game ended resets it, ignoring its actions, with reward 0,
    not terminated, not truncated. For the same seeds and actions every number equals that of ``num_envs``
    :class:`GridnetEnv` (the tests check it against 0.4.3's class).

    Arguments: ``num_envs`` (>= 1) and the keywords of :class:`GridnetEnv`.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": ["ansi", "rgb_array"],
        "render_fps": 10,
    }

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        n = checked_integer(num_envs, 1, "num_envs must be an integer >= 1")
        game = inspect.signature(GridnetEnv).bind(**kwargs)  # the single env's keywords, defaults and all
        game.apply_defaults()
        args = game.arguments
        checked_render_mode(args["render_mode"], self.metadata["render_modes"])
        self._core = GridCore(
            0, [opponent_ai(args["opponent"])] * n, args["map"], args["max_steps"], args["reward_weight"]
        )
        self.num_envs, self.render_mode = n, args["render_mode"]
        self.map, self.opponent, self.max_steps = args["map"], args["opponent"], args["max_steps"]
        self.reward_weight = self._core.vec.reward_weight
        self.single_observation_space, self.single_action_space = _spaces(self._core)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self._shape = (n, self._core.height * self._core.width, len(ACTION_NVEC))
        self._present = np.ones(n, dtype=bool)
        self._started = False

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None) -> tuple[Any, dict]:
        """Every game at time 0; ``seed`` an int (game i gets ``seed + i``), a list of ``num_envs`` ints or Nones,
        or None."""
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int, None or a list of {self.num_envs} seeds, got {len(seeds)}")
        super().reset(seed=seed if isinstance(seed, int) else None)
        self._core.reset(seeds)
        self._started = True
        return self._core.observations(), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One cycle of every game (NEXT_STEP autoreset)."""
        if not self._started:
            raise RuntimeError("step() called before reset()")
        a = np.asarray(actions)
        if a.size != np.prod(self._shape) or a.dtype.kind not in "iu":
            raise ValueError(f"actions must have shape {self.action_space.shape} (integers), got {a.dtype} {a.shape}")
        core = self._core
        core.step(a.reshape(self._shape))
        infos = {"raw_rewards": core.raw_rewards(), "_raw_rewards": self._present.copy()}
        return core.observations(), core.rewards(), core.terminations(), core.truncations(), infos

    def action_masks(self) -> np.ndarray:
        """bool ``(num_envs, height * width * 78)``: each game's legal action types and parameters per cell now."""
        if not self._started:
            raise RuntimeError("action_masks() called before reset()")
        return self._core.action_masks()

    def render(self) -> tuple[Any, ...] | None:
        """Each game's ``ansi`` board or ``rgb_array`` frame (a tuple, game order), or None without a render mode."""
        if self.render_mode is None:
            return None
        return tuple(viewer.render(self._core.vec.state(i), self.render_mode) for i in range(self.num_envs))
