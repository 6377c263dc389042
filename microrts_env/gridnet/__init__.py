"""gym-microrts' gridnet interface on the engine, without a JVM (docs/gridnet.md): :class:`MicroRTSGridModeVecEnv`,
the drop-in for gym-microrts 0.4.3's class of that name, and :mod:`.microrts_ai`, its AI names; the Gymnasium and
PettingZoo faces of the same games: :class:`GridnetEnv` (``gymnasium.make("MicroRTS/Gridnet-v0", ...)``), its
native vector form :class:`GridnetVectorEnv` and :func:`parallel_env` (self-play, ``player_0`` and ``player_1``).

Example::

    import numpy as np
    from microrts_env.gridnet import MicroRTSGridModeVecEnv, microrts_ai

    envs = MicroRTSGridModeVecEnv(0, 2, ai2s=[microrts_ai.workerRushAI] * 2, map_path="maps/8x8/basesWorkers8x8.xml")
    obs = envs.reset()
    mask = envs.get_action_mask()
    obs, reward, done, infos = envs.step(np.zeros((2, 8 * 8 * 7), dtype=np.int64))
"""

from typing import Any

from . import microrts_ai
from .gym_env import GridnetEnv, GridnetVectorEnv
from .parallel import GridnetParallelEnv
from .vec_env import MicroRTSGridModeVecEnv

__all__ = [
    "GridnetEnv",
    "GridnetParallelEnv",
    "GridnetVectorEnv",
    "MicroRTSGridModeVecEnv",
    "microrts_ai",
    "parallel_env",
    "vector_env",
]


def parallel_env(**kwargs: Any) -> GridnetParallelEnv:
    """The full game in self-play as a PettingZoo ``ParallelEnv`` (keywords: see :class:`GridnetParallelEnv`)."""
    return GridnetParallelEnv(**kwargs)


def vector_env(num_envs: int, **kwargs: Any) -> GridnetVectorEnv:
    """``num_envs`` games of ``MicroRTS/Gridnet-v0`` stepped in one compiled call, a ``gymnasium.vector.VectorEnv``
    (keywords: see :class:`GridnetEnv`)."""
    return GridnetVectorEnv(num_envs, **kwargs)
