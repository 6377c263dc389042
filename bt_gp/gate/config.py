"""The gate's configuration (the ``[rl]`` table): :class:`GateConfig`, its kinds and the learned gates' input sets."""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from microrts_env.envs.observations import FEATURE_NAMES
from microrts_env.validation import Problems, bounds_problem

from ..config_values import ConfigError, normalise
from ..trees.nodes import ACTUATORS, KEYS
from . import algorithm as alg
from .context import N_STATES
from .mlp import OPTIMIZERS

K_TABULAR, K_DQN, K_ACTOR_CRITIC, K_PATIENCE = 0, 1, 2, 3
KINDS = ("tabular", "dqn", "actor_critic", "patience")
TABLE_KINDS = ("tabular", "patience")
"""The kinds whose values are a table (``Learner.table``), read and updated in compiled code without networks."""

INPUTS = {
    "all": FEATURE_NAMES,
    "local": tuple(n for n in FEATURE_NAMES if n not in ("x", "y", "busy", "time_ratio")),
    "context": (
        "hp_ratio",
        "enemy0_exists",
        "enemy0_in_range",
        "ally_exists",
        "ally_dx",
        "ally_dy",
        "building_exists",
        "enemy_in_sight",
    ),
}
"""The learned gates' input sets (``rl.inputs``), subsets of the unit's observation (``FEATURE_NAMES``): ``all``
30 features; ``local`` the 26 that describe the unit and its surroundings (all but the absolute position, the busy
flag and the time); ``context`` the 8 the tabular gate's 72 states are cut from (hp, nearest enemy and whether it
is in range, nearest ally's offset, an enemy building, an enemy in sight), as continuous values."""


@dataclass(frozen=True)
class GateConfig:
    """The Q-learning gate: ``enabled`` (GP+RL) or off (GP-only), TD(0) ``alpha``/``gamma``, exploration
    ``epsilon``, ``theta_factor`` (0.78), ``threshold`` (``"paper"`` = factor * q_max, ``"relative"`` =
    q_max - (1 - factor) |q_max|), ``carry_q`` (keep the table across an evaluation's episodes), ``inherit_q``
    (Lamarckian: an offspring's evaluation starts from the Q-table its first parent's evaluation ended with, an
    elite's from its own; the default, false, starts every evaluation from zeros, Baldwinian).

    The readings of what the paper leaves open (``gate.tick``): ``credit``, the keys a unit's TD updates credit
    after a tick (``"decider"``: the key whose terminal issued the order; ``"nominated"``: every terminal the gate
    judged in the tick; ``"last"``: the last one it judged); ``gate_conditions`` (condition terminals go through
    the gate, as the paper's 7-key table implies, or are plain predicates); ``fallback``, when lines 11-14 of
    Algorithm 1 fire with an enemy detected (``"failure"``: on any FAILURE, as the pseudo-code; ``"cancel"``: only
    when the gate cancelled the terminal, as the prose).

    ``kind``: where the values the gate reads come from (``gate.learner``): ``"tabular"`` (the paper's 72 x 7
    Q-table), ``"dqn"`` (a Q-network over the unit's observation) or ``"actor_critic"`` (a policy over the keys
    and a state-value critic; the gate passes a key whose probability reaches ``theta_factor`` times the best
    key's). The learned kinds read the features ``inputs`` (:data:`INPUTS`) through ``layers`` hidden ReLU layers
    of ``hidden`` units, learn with ``optimizer`` (``"adam"`` or ``"sgd"``) at learning rate ``lr`` (``alpha`` is
    the table's), and start every episode from weights drawn from the episode's gate stream (Baldwinian), from
    an inherited vector (``inherit_q``) or, with ``carry_q``, from the previous episode's; the optimiser state
    starts afresh each episode. ``dqn`` only: ``replay`` (a buffer of that many transitions, each update a
    minibatch of ``batch`` drawn from it; 0 = online, one update on each transition) and ``target_period`` (a
    target network copied from the online one every that many updates; 0 = bootstrap from the online network).
    The defaults (a linear gate over the 8 ``context`` features, SGD at 0.1, online) did best over both kinds and
    the two scenarios of the pilot on held-out episodes (``docs/results/gate_pilot``).

    ``"patience"`` (a hand-written learning gate, ``gate.patience``): one row of 7 values shared by every state and
    the team, all 0 (pass) at the start of an episode; an actuator key whose orders have spent ``patience``
    unit-ticks without a tick reward above ``progress`` (damage dealt or a kill; the state terms pay at most 0.1)
    is set to -1, vetoed for the rest of the episode. Each unit-tick is charged to the keys the unit's last tick
    credits: with ``credit = "decider"`` (the rule as designed) the key that issued its order; ``alpha`` and
    ``gamma`` are not used.

    ``oracle_veto`` (an oracle gate, for measuring what a gate could gain): one string per layout of
    ``env.scenarios``, the actuator keys vetoed when that layout is drawn (comma-separated: ``"ACE"``,
    ``"ACE,MTCA"``, ``""`` for none). Each episode starts from the constant table with -1 at those keys and 0
    elsewhere (``oracle_table``), in every state, so Algorithm 1 (theta = 0.78 * 0) passes every other key; it
    needs the tabular kind, ``alpha = 0`` and ``epsilon = 0`` (the table is never changed nor explored) and neither
    ``carry_q`` nor ``inherit_q``. Empty: no oracle."""

    enabled: bool = True
    alpha: float = 0.1
    gamma: float = 0.9
    epsilon: float = 0.1
    theta_factor: float = 0.78
    threshold: str = "paper"
    carry_q: bool = False
    inherit_q: bool = False
    credit: str = "nominated"
    gate_conditions: bool = True
    fallback: str = "failure"
    kind: str = "tabular"
    inputs: str = "context"
    hidden: int = 16
    layers: int = 0
    lr: float = 0.1
    optimizer: str = "sgd"
    replay: int = 0
    batch: int = 16
    target_period: int = 0
    patience: int = 400
    progress: float = 0.2
    oracle_veto: list[str] = field(default_factory=list)

    @property
    def learned(self) -> bool:
        """Whether the gate's values come from a network (``kind`` is not one of :data:`TABLE_KINDS`)."""
        return self.kind not in TABLE_KINDS

    def params(self) -> np.ndarray:
        """The kernels' parameter vector (``gate.P_*`` indices), built once per config: callers must not modify it."""
        return self._params

    @functools.cached_property
    def _params(self) -> np.ndarray:
        p = np.zeros(alg.N_PARAMS, dtype=np.float64)
        p[alg.P_ENABLED] = self.enabled
        p[alg.P_EPSILON] = self.epsilon
        p[alg.P_FACTOR] = self.theta_factor
        p[alg.P_THRESHOLD] = alg.THRESHOLDS.index(self.threshold)
        p[alg.P_CREDIT] = alg.CREDITS.index(self.credit)
        p[alg.P_GATE_CONDITIONS] = self.gate_conditions
        p[alg.P_FALLBACK] = alg.FALLBACKS.index(self.fallback)
        p[alg.P_ALPHA] = self.alpha
        p[alg.P_GAMMA] = self.gamma
        if self.kind == "patience":
            p[alg.P_PATIENCE] = self.patience
            p[alg.P_PROGRESS] = self.progress
        return p

    def oracle_table(self, layout: int) -> np.ndarray:
        """The table an oracle episode of layout ``layout`` (an index in ``env.scenarios``) starts from: float64
        [N_STATES, N_KEYS], -1 at the keys ``oracle_veto[layout]`` names, 0 elsewhere."""
        table = np.zeros((N_STATES, alg.N_KEYS))
        for key in _veto_keys(self.oracle_veto[layout]):
            table[:, KEYS.index(key)] = -1.0
        return table

    def input_features(self) -> tuple[str, ...]:
        """The names of the observation features a learned gate reads (``rl.inputs``), in input order."""
        return INPUTS[self.inputs]

    def sizes(self) -> np.ndarray:
        """int64 [2, layers + 2]: the layer widths of a learned gate's networks (``gate.mlp``), input first: row 0
        the Q-network (``dqn``) or the policy (``actor_critic``, ``N_KEYS`` logits), row 1 the critic (one
        output; zeros for ``dqn``, no network)."""
        n_in = len(self.input_features())
        rows = np.zeros((2, self.layers + 2), dtype=np.int64)
        rows[0] = [n_in] + [self.hidden] * self.layers + [alg.N_KEYS]
        if self.kind == "actor_critic":
            rows[1] = [n_in] + [self.hidden] * self.layers + [1]
        return rows

    def n_weights(self) -> int:
        """How many values a gate's learned state has (what ``rl.inherit_q`` hands on): the table's
        ``N_STATES * N_KEYS`` or the networks' parameter count."""
        if self.kind == "patience":
            return 2 * alg.N_KEYS  # the row of values and the unit-ticks spent per key (``gate.patience``)
        if not self.learned:
            return N_STATES * alg.N_KEYS
        s = self.sizes()
        return int(sum(s[r, k] * s[r, k + 1] + s[r, k + 1] for r in range(2) for k in range(s.shape[1] - 1)))

    def __post_init__(self) -> None:
        normalise(self, "rl.")
        problems = self.validate()
        if problems:
            raise ConfigError("; ".join(problems))

    def validate(self) -> list[str]:
        """Every problem of the settings, as ``rl.KEY`` messages in field order (empty when they are fine): a
        ``GateConfig`` with any raises one :class:`~bt_gp.config_values.ConfigError` naming them all when it is
        made."""
        problems = Problems()
        for f in dataclasses.fields(self):
            key, value = f"rl.{f.name}", getattr(self, f.name)
            if f.name in _BOUNDS:
                problems.add(bounds_problem(key, value, *_BOUNDS[f.name]))
            elif f.name in _CHOICES:
                problems.check(value in _CHOICES[f.name], f"{key} must be one of {_CHOICES[f.name]}, got {value!r}")
        problems.check(0 < self.lr <= 1, f"rl.lr must be in (0, 1], got {self.lr}")
        problems.check(
            self.enabled or not self.inherit_q,
            "rl.inherit_q = true needs the gate on (rl.enabled = true): with the gate off there is no Q-table "
            "to inherit",
        )
        problems.check(
            self.kind == "dqn" or not (self.replay or self.target_period),
            f'rl.replay and rl.target_period apply to rl.kind = "dqn" only, got rl.kind = '
            f"{self.kind!r} with replay {self.replay}, target_period {self.target_period}",
        )
        problems.check(self.patience >= 1, f"rl.patience must be >= 1 unit-tick, got {self.patience}")
        problems.check(math.isfinite(self.progress), f"rl.progress must be a finite number, got {self.progress}")
        for entry in self.oracle_veto:
            wrong = [k for k in _veto_keys(entry) if k not in ACTUATORS]
            problems.check(
                not wrong, f"rl.oracle_veto names actuator keys ({', '.join(ACTUATORS)}), got {', '.join(wrong)}"
            )
        problems.check(
            not self.oracle_veto
            or (
                self.enabled
                and self.kind == "tabular"
                and self.alpha == 0
                and self.epsilon == 0
                and not (self.carry_q or self.inherit_q)
            ),
            'rl.oracle_veto is a fixed table: it needs rl.enabled = true, rl.kind = "tabular", rl.alpha = 0, '
            "rl.epsilon = 0, and neither rl.carry_q nor rl.inherit_q",
        )
        return problems.messages()


def _veto_keys(entry: str) -> list[str]:
    """The keys of one ``rl.oracle_veto`` entry: comma-separated names, spaces ignored (``""``: none)."""
    return [k.strip() for k in entry.split(",") if k.strip()]


_BOUNDS: dict[str, tuple[float, float | None, str]] = {
    "alpha": (0, 1, ""),
    "gamma": (0, 1, ""),
    "epsilon": (0, 1, ""),
    "theta_factor": (0, 1, ""),
    "hidden": (1, 1024, ""),
    "layers": (0, 4, ""),
    "replay": (0, 100_000, " (0 = online updates)"),
    "batch": (1, 1024, ""),
    "target_period": (0, None, " (0 = no target network)"),
}
"""The numeric settings' ranges ``(low, high or None, note)`` (:func:`~microrts_env.validation.bounds_problem`)."""
_CHOICES = {
    "threshold": alg.THRESHOLDS,
    "credit": alg.CREDITS,
    "fallback": alg.FALLBACKS,
    "kind": KINDS,
    "inputs": tuple(INPUTS),
    "optimizer": OPTIMIZERS,
}
"""The settings that name one of a few choices, and those choices."""
