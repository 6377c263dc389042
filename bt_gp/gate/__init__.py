"""The gate between a BT and its units' orders (the paper's Algorithm 1), and the learners behind it.

- ``context``: a unit's situation as the gate and the terminals read it (the paper's 72 states);
- ``algorithm``: BT ticking with Algorithm 1 on a row of key values (``tick``, ``gated_terminal``);
- ``tabular``: the paper's Q-table and its TD(0) update;
- ``mlp``: small networks as engine kernels (forward, backpropagation, SGD / Adam);
- ``learner``: one record per gate for every kind (tabular, dqn, actor_critic): episode start, values, learning;
- ``config``: :class:`GateConfig`, the ``[rl]`` table.

The names below are the package's public surface (``from bt_gp.gate import GateConfig, tick, ...``).
"""

from .algorithm import (CREDIT_DECIDER, CREDIT_LAST, CREDIT_NOMINATED, CREDITS, FAILURE, FALLBACK_CANCEL,
                        FALLBACK_FAILURE, FALLBACKS, LG_KEY, LG_NODE, LG_OUTCOME, LG_Q_SEL, LG_STATUS, LG_THETA,
                        LOG_FIELDS, N_KEYS, N_PARAMS, OUT_BLOCK, OUT_EXPLORE, OUT_FALLBACK, OUT_PASS, OUT_UNGATED,
                        OUTCOME_NAMES, P_ALPHA, P_CREDIT, P_ENABLED, P_EPSILON, P_FACTOR, P_FALLBACK, P_GAMMA,
                        P_GATE_CONDITIONS, P_THRESHOLD, RUNNING, STATUS_NAMES, SUCCESS, THRESHOLD_PAPER,
                        THRESHOLD_RELATIVE, THRESHOLDS, execute_terminal, gated_terminal, threshold, tick)
from .config import INPUTS, K_ACTOR_CRITIC, K_DQN, K_TABULAR, KINDS, GateConfig
from .context import (CX_ALLY2, CX_BUILDING, CX_DETECTED, CX_ENEMY, CX_IDLE, CX_IN_RANGE, CX_MTCA, CX_STATE,
                      MTCA_ADJACENT, MTCA_GO, MTCA_NO_ALLY, N_CONTEXT, N_STATES, context_from_features, unit_context)
from .learner import Learner, final_values, new_learner, set_start
from .mlp import OPTIMIZERS
from .tabular import td_update_keys

__all__ = ["CREDITS", "CREDIT_DECIDER", "CREDIT_LAST", "CREDIT_NOMINATED", "CX_ALLY2", "CX_BUILDING", "CX_DETECTED",
           "CX_ENEMY", "CX_IDLE", "CX_IN_RANGE", "CX_MTCA", "CX_STATE", "FAILURE", "FALLBACKS", "FALLBACK_CANCEL",
           "FALLBACK_FAILURE", "INPUTS", "KINDS", "K_ACTOR_CRITIC", "K_DQN", "K_TABULAR", "LG_KEY", "LG_NODE",
           "LG_OUTCOME", "LG_Q_SEL", "LG_STATUS", "LG_THETA", "LOG_FIELDS", "MTCA_ADJACENT", "MTCA_GO",
           "MTCA_NO_ALLY", "N_CONTEXT", "N_KEYS", "N_PARAMS", "N_STATES", "OPTIMIZERS", "OUTCOME_NAMES", "OUT_BLOCK",
           "OUT_EXPLORE", "OUT_FALLBACK", "OUT_PASS", "OUT_UNGATED", "P_ALPHA", "P_CREDIT", "P_ENABLED", "P_EPSILON",
           "P_FACTOR", "P_FALLBACK", "P_GAMMA", "P_GATE_CONDITIONS", "P_THRESHOLD", "RUNNING", "STATUS_NAMES",
           "SUCCESS", "THRESHOLDS", "THRESHOLD_PAPER", "THRESHOLD_RELATIVE", "GateConfig", "Learner",
           "context_from_features", "execute_terminal", "final_values", "gated_terminal", "new_learner",
           "set_start", "td_update_keys", "threshold", "tick", "unit_context"]
