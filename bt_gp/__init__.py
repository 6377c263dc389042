"""Behaviour trees evolved with DEAP, with the paper's Baldwinian Q-learning gate.

``bt_gp.primitives.make_pset()`` and ``bt_gp.toolbox(config)`` are all a DEAP script needs; ``bt_gp.evolution.run``
is the paper's loop with logs, checkpoints and backends.
"""

from microrts_env import __version__

from .config import Config, ConfigError, EnvConfig
from .deap_tools import toolbox
from .fitness import Evaluation, evaluate_tree, heldout_evaluations
from .nodes import BTSyntaxError
from .shim import BTController, EpisodeResult, GateConfig

__all__ = ["BTController", "BTSyntaxError", "Config", "ConfigError", "EnvConfig", "EpisodeResult", "Evaluation",
           "GateConfig", "__version__", "evaluate_tree", "heldout_evaluations", "toolbox"]
