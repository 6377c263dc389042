"""Behaviour trees evolved with DEAP, with the paper's Baldwinian Q-learning gate (or a learned DQN / actor-critic
gate over the unit's observation, ``rl.kind``).

``bt_gp.primitives.make_pset()`` and ``bt_gp.toolbox(config)`` are all a DEAP script needs; ``bt_gp.runs.evolution.run``
is the paper's loop with logs, checkpoints and backends; ``bt_gp.runs.coevolution.run`` evolves Red's trees
alongside Blue's, and ``bt_gp.evaluate_pair`` plays two trees against each other.
"""

from microrts_env import __version__

from .config import Config, ConfigError, EnvConfig
from .deap_tools import toolbox
from .evaluation.fitness import evaluate_tree, heldout_evaluations
from .evaluation.pair_fitness import evaluate_pair
from .evaluation.results import EpisodeResult, Evaluation
from .evaluation.seeds import derive_seed, heldout_seed
from .evaluation.shim import BTController
from .gate import GateConfig
from .trees.nodes import BTSyntaxError

__all__ = [
    "BTController",
    "BTSyntaxError",
    "Config",
    "ConfigError",
    "EnvConfig",
    "EpisodeResult",
    "Evaluation",
    "GateConfig",
    "__version__",
    "derive_seed",
    "evaluate_pair",
    "evaluate_tree",
    "heldout_evaluations",
    "heldout_seed",
    "toolbox",
]
