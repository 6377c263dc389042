"""The native batched vector envs and their adapters to the RL clients researchers bring.

* :class:`TacticalVectorEnv` (``microrts_env.vector_env(num_envs, ...)``): ``MicroRTS/Tactical-v0`` batched, a
  ``gymnasium.vector.VectorEnv`` stepping every game in one compiled call.
* :class:`TacticalVectorParallelEnv` (``microrts_env.vector_parallel_env(num_envs, ...)``): one row per Blue unit of
  every game (black death), for multi-agent training.
* :func:`to_sb3` (``rl`` extra): a Stable-Baselines3 ``VecEnv`` over either (``MaskablePPO`` reads its masks).
* :func:`puffer_env` (``puffer`` extra): a native PufferLib env.

```python
from sb3_contrib import MaskablePPO
from microrts_env import vector_env
from microrts_env.vector import to_sb3

envs = to_sb3(vector_env(64, flat_obs=True, autoreset_mode="SameStep"))
MaskablePPO("MlpPolicy", envs).learn(100_000)
```
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .envs.vector import TacticalVectorEnv, TacticalVectorParallelEnv

if TYPE_CHECKING:
    from .envs.puffer import TacticalPufferEnv
    from .envs.sb3 import TacticalSB3VecEnv

__all__ = ["TacticalVectorEnv", "TacticalVectorParallelEnv", "puffer_env", "to_sb3"]


def to_sb3(envs: TacticalVectorEnv | TacticalVectorParallelEnv) -> TacticalSB3VecEnv:
    """``envs`` (built with ``autoreset_mode="SameStep"``) as a Stable-Baselines3 ``VecEnv``: one SB3 env per game
    (per agent row over :class:`TacticalVectorParallelEnv`), ``env_method("action_masks")`` for sb3-contrib's
    ``MaskablePPO`` (see :class:`~microrts_env.envs.sb3.TacticalSB3VecEnv`)."""
    try:
        from .envs.sb3 import TacticalSB3VecEnv
    except ImportError as e:
        raise ImportError(f"to_sb3 needs stable-baselines3 (pip install 'microrts-bt-gp[rl]'): {e}") from None
    return TacticalSB3VecEnv(envs)


def puffer_env(num_envs: int = 1, **kwargs: Any) -> TacticalPufferEnv:
    """``num_envs`` games as a native PufferLib env (``pufferlib.PufferEnv``, one agent row per Blue unit; see
    :class:`~microrts_env.envs.puffer.TacticalPufferEnv`); ``pufferlib.vector.make(puffer_env, ...)`` takes it as
    it is."""
    try:
        from .envs.puffer import TacticalPufferEnv
    except ImportError as e:
        raise ImportError(f"puffer_env needs pufferlib-core (pip install 'microrts-bt-gp[puffer]'): {e}") from None
    return TacticalPufferEnv(num_envs, **kwargs)
