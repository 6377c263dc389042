"""gym-microrts' gridnet interface on the engine, without a JVM (docs/gridnet.md): :class:`MicroRTSGridModeVecEnv`,
the drop-in for gym-microrts 0.4.3's class of that name, and :mod:`.microrts_ai`, its AI names.

Example::

    import numpy as np
    from microrts_env.gridnet import MicroRTSGridModeVecEnv, microrts_ai

    envs = MicroRTSGridModeVecEnv(0, 2, ai2s=[microrts_ai.workerRushAI] * 2, map_path="maps/8x8/basesWorkers8x8.xml")
    obs = envs.reset()
    mask = envs.get_action_mask()
    obs, reward, done, infos = envs.step(np.zeros((2, 8 * 8 * 7), dtype=np.int64))
"""

from . import microrts_ai
from .vec_env import MicroRTSGridModeVecEnv

__all__ = ["MicroRTSGridModeVecEnv", "microrts_ai"]
