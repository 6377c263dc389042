"""The games under the Gymnasium and PettingZoo faces of the gridnet env (docs/gridnet.md): a
:class:`~microrts_env.gridnet.vec_env.MicroRTSGridModeVecEnv`'s games and compiled kernels, stepped with
Gymnasium's NEXT_STEP autoreset, seeded resets and the masks kept current after every call."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .kernels import ACTION_NVEC, R_WIN_LOSS
from .vec_env import DEFAULT_REWARD_WEIGHT, MicroRTSGridModeVecEnv

N_MASK = sum(ACTION_NVEC)
"""One cell's mask: 78 booleans (action type 6, move / harvest / return / produce direction 4 each, produce type 7,
attack offset 49)."""


def checked_render_mode(render_mode: str | None, modes: Sequence[str]) -> None:
    """``ValueError`` unless ``render_mode`` is None or one of ``modes``."""
    if render_mode is not None and render_mode not in modes:
        raise ValueError(f"unknown render_mode {render_mode!r}; expected one of {list(modes)}")


class GridCore:
    """The games of a :class:`MicroRTSGridModeVecEnv` (``num_selfplay_envs`` self-play envs, then one bot env per
    ``ai2s`` entry) and their arrays, each call's outputs written into the same buffers.

    Unlike 0.4.3's class, an episode's last step shows its final observation (the next :meth:`step` resets the
    game, ignoring its actions: Gymnasium's NEXT_STEP autoreset), :meth:`reset` restarts every episode's step count
    and may seed the games, and the action masks are computed after every call (so ``step`` needs no
    ``get_action_mask()`` first)."""

    def __init__(
        self,
        num_selfplay_envs: int,
        ai2s: Sequence[Callable[..., str] | str],
        map_path: str,
        max_steps: int,
        reward_weight: np.ndarray | None,
    ) -> None:
        weight = DEFAULT_REWARD_WEIGHT if reward_weight is None else np.asarray(reward_weight, dtype=np.float64)
        if weight.shape != DEFAULT_REWARD_WEIGHT.shape:
            raise ValueError(f"reward_weight must hold 6 weights (one per raw reward), got shape {weight.shape}")
        self.vec = MicroRTSGridModeVecEnv(
            num_selfplay_envs,
            len(ai2s),
            max_steps=max_steps,
            ai2s=ai2s,
            map_path=map_path,
            reward_weight=weight,
        )
        self.num_envs, self.height, self.width = self.vec.num_envs, self.vec.height, self.vec.width
        self.buffers = self.vec._buffers  # written in place by every call (the vec env's own calls replace them)
        self._selfplay_games = self.num_selfplay_envs // 2

    @property
    def num_selfplay_envs(self) -> int:
        """The self-play envs (two per game, first)."""
        return self.vec.num_selfplay_envs

    def reset(self, seeds: Sequence[int | None]) -> None:
        """Every game at time 0, its step count at 0; game i's generators seeded with ``seeds[i]`` (as
        ``GameState.from_scenario(..., seed, rng="java")`` seeds them) or, for None, going on."""
        vec, g, b = self.vec, self.vec.games, self.buffers
        vec.seed_games(seeds)
        g.env_steps[:] = 0
        b.done[:] = False
        b.raw[:] = 0.0
        vec._reset(g, b, self._selfplay_games)
        vec._mask(g, b, self._selfplay_games)

    def step(self, actions: np.ndarray) -> None:
        """One step of every game on ``actions`` (int ``(num_envs, height*width, 7)``: each cell's action, read at
        the cells of the player's idle units), then the new masks; ``ValueError`` for a component out of range."""
        vec, g, b = self.vec, self.vec.games, self.buffers
        b.actions[:] = actions
        b.source[:] = b.masks[:, :, 0]
        vec.check_actions(b)
        vec._step(g, b, self._selfplay_games, vec.max_steps, True)
        vec._mask(g, b, self._selfplay_games)

    def observations(self) -> np.ndarray:
        """int32 ``(num_envs, height, width, 27)``, a copy."""
        return self.buffers.obs.reshape(self.num_envs, self.height, self.width, -1).copy()

    def action_masks(self) -> np.ndarray:
        """bool ``(num_envs, height*width*78)``: each cell's legal action types and parameters (all False at a cell
        without an idle unit of the env's player), the layout of sb3-contrib's ``MaskablePPO``."""
        return (self.buffers.masks[:, :, 1:] != 0).reshape(self.num_envs, -1)  # one pass, contiguous

    def raw_rewards(self) -> np.ndarray:
        """float64 ``(num_envs, 6)``, a copy: the six raw rewards of the last step."""
        return self.buffers.raw.copy()

    def rewards(self) -> np.ndarray:
        """float64 ``(num_envs,)``: the raw rewards weighted by ``reward_weight``."""
        rewards: np.ndarray = self.buffers.raw @ self.vec.reward_weight
        return rewards

    def terminations(self) -> np.ndarray:
        """bool ``(num_envs,)``: the episode ended at game over in the last step (its win/loss reward is +-1)."""
        return self.buffers.done & (self.buffers.raw[:, R_WIN_LOSS] != 0.0)

    def truncations(self) -> np.ndarray:
        """bool ``(num_envs,)``: the episode reached ``max_steps`` in the last step without a game over."""
        return self.buffers.done & (self.buffers.raw[:, R_WIN_LOSS] == 0.0)
