"""MicroRTS-faithful tactical combat: the engine, scenarios, traces, and the PettingZoo / Gymnasium envs.

Subpackages: :mod:`microrts_env.engine` (the MicroRTS rules over packed arrays: layout, unit tables, state, rules,
pathfinding, abstraction layer, game loop, PRNG and seeding, scenarios), :mod:`microrts_env.envs` (the tactical
actions, observations and rewards; the PettingZoo and Gymnasium faces; rendering) and :mod:`microrts_env.trace`
(the trace recorder, its CLI and the replay page).

``import microrts_env`` registers the Gymnasium ids ``MicroRTS/Tactical-v0`` (with a vector entry point: the native
batched :func:`vector_env`) and ``MicroRTS/Gridnet-v0`` (the full game, :mod:`microrts_env.gridnet`).
:mod:`microrts_env.vector` holds the vector envs and their adapters to SB3 and PufferLib.
"""

from __future__ import annotations

from typing import Any

import gymnasium
from pettingzoo import AECEnv
from pettingzoo.utils import parallel_to_aec, wrappers

from . import envs
from ._version import __version__
from .engine import Game, GameState, Scenario, ScenarioError, UnitSpec
from .envs import *  # noqa: F403  (the env faces, EpisodeSpec, SpecError and the winner codes: envs.__all__)
from .envs import TacticalParallelEnv, TacticalVectorEnv, TacticalVectorParallelEnv
from .envs.spec import MAX_CYCLES

__all__ = [
    "Game",
    "GameState",
    "Scenario",
    "ScenarioError",
    "UnitSpec",
    "__version__",
    "env",
    "parallel_env",
    "vector_env",
    "vector_parallel_env",
]
__all__ += envs.__all__


def parallel_env(**kwargs: Any) -> TacticalParallelEnv:
    """The tactical scenario as a PettingZoo ``ParallelEnv`` (keywords: see :class:`TacticalParallelEnv`)."""
    return TacticalParallelEnv(**kwargs)


def env(**kwargs: Any) -> AECEnv:
    """The AEC form of :func:`parallel_env` (PettingZoo's ``parallel_to_aec`` plus the order-enforcing wrapper)."""
    return wrappers.OrderEnforcingWrapper(parallel_to_aec(parallel_env(**kwargs)))


def vector_env(num_envs: int, **kwargs: Any) -> TacticalVectorEnv:
    """``num_envs`` games of ``MicroRTS/Tactical-v0`` stepped in one compiled call, a ``gymnasium.vector.VectorEnv``
    (keywords: see :class:`TacticalVectorEnv`)."""
    return TacticalVectorEnv(num_envs, **kwargs)


def vector_parallel_env(num_envs: int, **kwargs: Any) -> TacticalVectorParallelEnv:
    """The per-unit form of :func:`vector_env`: one row per Blue unit of every game, black-death style (keywords:
    see :class:`TacticalVectorParallelEnv`)."""
    return TacticalVectorParallelEnv(num_envs, **kwargs)


if "MicroRTS/Tactical-v0" not in gymnasium.registry:
    # max_episode_steps is EpisodeSpec's default max_cycles: the env truncates there itself (one step = one cycle)
    gymnasium.register(
        id="MicroRTS/Tactical-v0",
        entry_point="microrts_env.envs.gym_env:TacticalEnv",
        vector_entry_point="microrts_env.envs.vector:TacticalVectorEnv",
        max_episode_steps=MAX_CYCLES,
    )

if "MicroRTS/Gridnet-v0" not in gymnasium.registry:
    # no max_episode_steps: the env truncates itself at its max_steps (2000 by default, as gym-microrts)
    gymnasium.register(
        id="MicroRTS/Gridnet-v0",
        entry_point="microrts_env.gridnet.gym_env:GridnetEnv",
        vector_entry_point="microrts_env.gridnet.gym_env:GridnetVectorEnv",
    )
