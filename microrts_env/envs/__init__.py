"""The env faces of the tactical scenario: :mod:`.spec` (the :class:`EpisodeSpec` that defines an episode),
:mod:`.actions` (the paper's actuators and their masks),
:mod:`.observations` (the per-unit feature vector), :mod:`.rewards` (Table 2), :mod:`.parallel` (the PettingZoo
``ParallelEnv``), :mod:`.gym_env` (``MicroRTS/Tactical-v0``), :mod:`.step` (one env step as compiled kernels),
:mod:`.core` (one game stepped by them, under the single envs), :mod:`.infos` (the PettingZoo faces' infos),
:mod:`.batch` (many games in one compiled call), :mod:`.vector` (the batched vector envs over it), :mod:`.sb3` /
:mod:`.puffer` (adapters) and :mod:`.render`."""

from .gym_env import TacticalEnv
from .infos import ACTION_RESULTS
from .parallel import WINNER_BLUE, WINNER_DRAW, WINNER_NONE, WINNER_RED, TacticalParallelEnv
from .spec import EpisodeSpec, SpecError
from .vector import TacticalVectorEnv, TacticalVectorParallelEnv

__all__ = [
    "ACTION_RESULTS",
    "WINNER_BLUE",
    "WINNER_DRAW",
    "WINNER_NONE",
    "WINNER_RED",
    "EpisodeSpec",
    "SpecError",
    "TacticalEnv",
    "TacticalParallelEnv",
    "TacticalVectorEnv",
    "TacticalVectorParallelEnv",
]
