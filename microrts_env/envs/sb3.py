"""A Stable-Baselines3 ``VecEnv`` over a native vector env (:func:`microrts_env.vector.to_sb3`; needs the ``rl`` extra).

SB3 resets a finished env inside the step that finished it and hands its last observation over in
``infos[i]["terminal_observation"]``: the vector env must be built with ``autoreset_mode="SameStep"``. sb3-contrib's
``MaskablePPO`` finds the masks as it finds them on any VecEnv: ``env_method("action_masks")``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvObs, VecEnvStepReturn

from .infos import GAME_KEYS, game_entries
from .vector import TacticalVectorEnv, TacticalVectorParallelEnv

MASK_METHOD = "action_masks"


class TacticalSB3VecEnv(VecEnv):
    """The games (or, over :class:`TacticalVectorParallelEnv`, the agent rows) of ``envs`` as an SB3 VecEnv.

    ``step_wait`` returns float32 rewards, ``dones = terminated | truncated``, and one info dict per env: empty
    while its episode runs, and at its end ``terminal_observation``, ``TimeLimit.truncated`` (truncated and not
    terminated, what SB3 bootstraps on) and ``game`` (the final tallies, as ``info["game"]`` of the single env).
    ``env_method("action_masks")`` gives every env's flat bool mask; ``get_attr`` / ``set_attr`` reach the
    attributes of ``envs``, which all its games share.
    """

    def __init__(self, envs: TacticalVectorEnv | TacticalVectorParallelEnv) -> None:
        if not isinstance(envs, (TacticalVectorEnv, TacticalVectorParallelEnv)):
            raise TypeError(f"to_sb3 wraps microrts_env.vector_env / vector_parallel_env, got {type(envs).__name__}")
        if envs.autoreset_mode != AutoresetMode.SAME_STEP:
            raise ValueError(
                "SB3 resets a finished env within the step: build the vector env with "
                f"autoreset_mode='SameStep' (it has {envs.autoreset_mode.value})"
            )
        self.envs = envs
        super().__init__(envs.num_envs, envs.single_observation_space, envs.single_action_space)
        self._actions: np.ndarray | None = None

    # ---- the VecEnv API ------------------------------------------------------------------------------------------
    def reset(self) -> VecEnvObs:
        seeds = None if all(s is None for s in self._seeds) else self._seeds
        obs, _ = self.envs.reset(seed=self._game_seeds(seeds))
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        obs, rewards, terminated, truncated, infos = self.envs.step(self._actions.reshape(self.envs.action_space.shape))
        self._actions = None
        dones = terminated | truncated
        info_list: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            game = game_entries(infos["final_info"])
            for i in np.flatnonzero(dones):
                info_list[i] = {
                    "terminal_observation": infos["final_obs"][i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                    "game": {k: game[k][i].tolist() for k in GAME_KEYS},
                }
        return obs, rewards.astype(np.float32), dones, info_list

    def close(self) -> None:
        self.envs.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.envs, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.envs, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        index = list(self._get_indices(indices))
        if method_name == MASK_METHOD:
            masks = self.envs.action_masks().reshape(self.num_envs, -1)
            return list(masks[index])
        result = getattr(self.envs, method_name)(*method_args, **method_kwargs)
        return [result for _ in index]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.envs.render() if self.envs.render_mode == "rgb_array" else None
        return list(frames) if frames is not None else [None] * self.num_envs

    def _game_seeds(self, seeds: list[int | None] | None) -> list[int | None] | None:
        """SB3's seeds are per env; over agent rows, a game takes the seed of its first row."""
        if seeds is None or isinstance(self.envs, TacticalVectorEnv):
            return seeds
        return seeds[:: len(self.envs.possible_agents)]
