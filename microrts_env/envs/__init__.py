"""The env faces of the tactical scenario: :mod:`.spec` (the :class:`EpisodeSpec` that defines an episode),
:mod:`.actions` (the paper's actuators and their masks),
:mod:`.observations` (the per-unit feature vector), :mod:`.rewards` (Table 2), :mod:`.parallel` (the PettingZoo
``ParallelEnv``), :mod:`.gym_env` (``MicroRTS/Tactical-v0``) and :mod:`.render`."""

from .gym_env import TacticalEnv
from .parallel import WINNER_BLUE, WINNER_DRAW, WINNER_NONE, WINNER_RED, TacticalParallelEnv
from .spec import EpisodeSpec, SpecError

__all__ = ["EpisodeSpec", "SpecError", "TacticalEnv", "TacticalParallelEnv", "WINNER_BLUE", "WINNER_DRAW",
           "WINNER_NONE", "WINNER_RED"]
