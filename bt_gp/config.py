"""Evolution configuration: defaults = the paper's Table 3, read from TOML, overridden with dotted ``--set`` keys,
validated with messages that name the key.

```toml
population = 100        # N
generations = 2000      # G
lam = 0.3               # lambda in F = F_base + lambda * totalReward
[rl]
enabled = true          # the Q-learning gate (false + lam 0 = GP-only)
kind = "tabular"        # or "dqn", "actor_critic": a learned gate over the unit's observation
```
"""

from __future__ import annotations

import dataclasses
import functools
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

from microrts_env import EpisodeSpec, ScenarioError, SpecError
from microrts_env.validation import Problems, bounds_problem

from .config_values import ConfigError as ConfigError
from .config_values import coerce, normalise
from .gate import GateConfig

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

_D = TypeVar("_D", bound="DataclassInstance")  # a config table's dataclass
GATE_OFF = GateConfig(enabled=False)
"""The gate of GP-only episodes (:meth:`Config.gate`): one object, so evaluators prepare it once per process."""

SPEC_ONLY = ("action_mode", "obs_type", "pathfinder", "red")
"""The :class:`~microrts_env.EpisodeSpec` fields the ``[env]`` table leaves out: a BT's episodes are played with
the tactical actuators, the feature vector and A*, against a scripted Red, the spec's defaults."""
TOML_DEFAULTS: dict[str, Any] = {"scenario": "default", "opponents": list, "scenarios": list, "reward_weights": dict}
"""The ``[env]`` defaults written as TOML values where the spec's default is not one (a loaded ``Scenario``, a
tuple, a read-only mapping); a type (``list``, ``dict``) means a fresh empty one. Every other default is the
spec's own."""


def _env_fields() -> list[tuple[str, type, Any]]:
    """The ``[env]`` table's fields, ``(name, type, dataclasses.field)``: the spec's fields in their order (but
    :data:`SPEC_ONLY`), typed and defaulted as TOML values."""
    fields = []
    for f in dataclasses.fields(EpisodeSpec):
        if f.name in SPEC_ONLY:
            continue
        default = TOML_DEFAULTS.get(f.name, f.default)
        if isinstance(default, type):
            fields.append((f.name, default, field(default_factory=default)))
        else:
            fields.append((f.name, type(default), field(default=default)))
    return fields


if TYPE_CHECKING:

    class _EnvFields:
        """What the type checker sees of the fields, which are built from ``EpisodeSpec`` at run time."""

        __dataclass_fields__: ClassVar[dict[str, dataclasses.Field[Any]]]

        def __init__(self, **fields: Any) -> None: ...
        def __getattr__(self, name: str) -> Any: ...

else:
    _EnvFields = dataclasses.make_dataclass(
        "_EnvFields", _env_fields(), frozen=True, namespace={"__module__": __name__}
    )


class EnvConfig(_EnvFields):
    """The ``[env]`` table: the TOML view of a ``microrts_env.EpisodeSpec`` (:meth:`spec`), whose fields (but
    :data:`SPEC_ONLY`) it has, in their order, with TOML-typed values: ``scenario`` a string (``default``, a shipped
    name such as ``walls``, or a path to a scenario JSON / XML map / trace), ``opponent`` an opponent's name
    (``envs.spec.OPPONENT_NAMES``), ``opponents`` a list of them, ``scenarios`` a list of layouts (as ``scenario``
    names them) every episode draws one of, ``reward_weights`` a table of Table 2 overrides.
    Meanings, defaults and validation are the spec's (``EpisodeSpec``'s docstring)."""

    @functools.cached_property
    def key(self) -> str:
        """``repr(self)``, computed once: what per-process caches of evaluators are keyed by."""
        return repr(self)

    def spec(self) -> EpisodeSpec:
        """The episode these settings define (built and validated once; the scenario is loaded then). Raises
        :class:`ConfigError` naming the ``env.`` key of every invalid setting."""
        return self._spec

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without the built spec (a worker builds its own once, through its evaluator caches)."""
        return {k: v for k, v in self.__dict__.items() if k != "_spec"}

    @functools.cached_property
    def _spec(self) -> EpisodeSpec:
        try:
            return EpisodeSpec(**{f.name: getattr(self, f.name) for f in dataclasses.fields(self)})
        except SpecError as e:
            raise ConfigError("; ".join(f"env.{name}: {message}" for name, message in e.problems)) from None
        except ScenarioError as e:  # named by its path when the message does not
            where = "env.scenario" if self.scenario in str(e) else f"env.scenario = {self.scenario!r}"
            raise ConfigError(f"{where}: {e}") from None


@dataclass(frozen=True)
class CoevolutionConfig:
    """The ``[coevolution]`` table: how ``python -m experiments coevolve`` (``bt_gp.runs.coevolution.run``) picks
    each individual's opponents. Plain ``evolve`` runs do not read it."""

    opponents: int = 3
    """k, the opponents each individual plays (>= 1): the other side's best of the previous generation and k - 1
    drawn from its hall of fame (at generation 0: k drawn from the other side's initial population)."""
    hall_of_fame: int = 10
    """How many of a side's latest generation bests its hall of fame keeps (>= 1)."""


TOTAL_REWARDS = ("sum", "per_tick", "potential")  # the readings of what lambda multiplies (Config.total_reward)
PRIMITIVE_SETS = ("paper", "fullgame")  # Config.primitives


@dataclass(frozen=True)
class Config:
    """One evolution run. Defaults reproduce the paper (Table 3): N 100, G 2000, pc 0.6, pm 0.4, 10 elites, tree
    height limit 6, lambda 0.3 with the gate on. Each field's docstring says what it sets."""

    population: int = 100
    """N, the population size (>= 2)."""
    generations: int = 2000
    """G: generations after generation 0, the evaluated initial population."""
    lam: float = 0.3
    """lambda in F = F_base + lambda * totalReward (>= 0)."""
    total_reward: str = "sum"
    """What lambda multiplies: ``"sum"`` (the paper: the episode's reward summed over units and ticks),
    ``"per_tick"`` (that sum divided by the episode's length in cycles) or ``"potential"`` (the sum with the state
    terms, spacing and formation, replaced by potential-based shaping after Ng, Harada and Russell 1999: their
    per-tick sums give way to Phi(last tick) - Phi(first tick), Phi being a tick's weighted spacing + formation, so
    holding a formation pays nothing per tick and a BT cannot raise its fitness by prolonging the game; the event
    terms and the per-tick costs, idle and time pressure, stay summed)."""
    seed: int = 0
    """The run seed every episode's and every generation's seed derives from (>= 0)."""
    crossover: float = 0.6
    """pc, the probability of subtree crossover (``crossover + mutation <= 1``)."""
    mutation: float = 0.4
    """pm, the probability of subtree mutation."""
    elites: int = 10
    """The best individuals kept unchanged each generation (< population)."""
    height_limit: int = 6
    """The tree height limit of offspring."""
    init_min: int = 1
    """The smallest height of ramped half-and-half's initial trees."""
    init_max: int = 4
    """The largest height of ramped half-and-half's initial trees (<= height_limit)."""
    mut_max: int = 2
    """The height of the subtrees subtree mutation grows."""
    episodes: int = 1
    """Episodes per evaluation (their mean is the fitness)."""
    reevaluate_elites: bool = False
    """Evaluate elites again each generation (fresh seeds) instead of keeping their fitness."""
    size_penalty: float = 0.0
    """F is reduced by this much per node (bloat control)."""
    max_size: int = 0
    """A static size limit on offspring (0 = none)."""
    checkpoint_every: int = 10
    """Generations between checkpoints."""
    fused: bool = True
    """Evaluate on the compiled one-call episode path (same results as the env API, much faster; false = through
    ``microrts_env.parallel_env``)."""
    primitives: str = "paper"
    """The primitive set (``PRIMITIVE_SETS``): ``"paper"`` (ACE, ACB, MTCA, IDLE, CFE, CFA, CFB; Blue's units at reset
    are the env's agents) or ``"fullgame"`` (those and the economy's HARVEST, TRAIN_WORKER, TRAIN_LIGHT, TRAIN_HEAVY,
    TRAIN_RANGED, BUILD_BARRACKS, BUILD_BASE, HAS_RES, HAS_BARRACKS, ENEMY_STRONGER; every Blue unit, buildings and
    produced units included, ticks the tree against a MicroRTS AI: ``bt_gp.fullgame``, whose fitness is
    ``F_base + 100 * (win - loss) + lam * totalReward``; the tabular gate only; ``fused = false`` plays through
    the ``engine.game.Game`` API instead of one compiled call, with the same results)."""
    backend: str = "process"
    """Where evaluations run: one of ``bt_gp.runs.backends.BACKENDS`` (``serial``, ``process``, ``ray``)."""
    workers: int = 0
    """Processes of the ``process`` backend (0 = all cores)."""
    ray_address: str = ""
    """The cluster of the ``ray`` backend ("" = local)."""
    worker_retries: int = 3
    """How many times a job is played again after its worker died (``process`` and ``ray``; and a campaign's run
    after its campaign worker died) before the run stops with an error naming it."""
    env: EnvConfig = field(default_factory=EnvConfig)
    """The ``[env]`` table: the episode."""
    rl: GateConfig = field(default_factory=GateConfig)
    """The ``[rl]`` table: the gate."""
    coevolution: CoevolutionConfig = field(default_factory=CoevolutionConfig)
    """The ``[coevolution]`` table: the opponents of a coevolution's individuals."""

    def __post_init__(self) -> None:
        normalise(self, "")
        _validate(self)

    # ---- I/O ---------------------------------------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path: str | Path, overrides: list[str] | None = None) -> Config:
        """Read a TOML file, then apply ``key=value`` overrides (dotted keys for tables: ``rl.epsilon=0.05``)."""
        try:
            data = tomllib.loads(Path(path).read_text())
        except FileNotFoundError:
            raise ConfigError(f"config file not found: {path}") from None
        except tomllib.TOMLDecodeError as e:
            raise ConfigError(f"{path}: invalid TOML ({e})") from None
        for item in overrides or []:
            _set_dotted(data, item)
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Config:
        """Build from nested dicts; unknown keys and wrong types raise :class:`ConfigError`."""
        return _build(cls, data, "")

    def to_dict(self) -> dict[str, Any]:
        """Nested plain dicts (the resolved configuration)."""
        return dataclasses.asdict(self)

    def to_toml(self) -> str:
        """The resolved configuration as TOML (top-level keys, then ``[env]``, ``[env.reward_weights]``, ``[rl]``)."""
        return _to_toml(self.to_dict())

    def replace(self, **changes: Any) -> Config:
        """A copy with top-level fields changed (validated)."""
        return dataclasses.replace(self, **changes)

    def run_identity(self) -> Config:
        """This config with the settings that only say *where* and *how robustly* it is evaluated (``backend``,
        ``workers``, ``ray_address``, ``worker_retries``) reset: they never change a run's results."""
        return dataclasses.replace(self, backend="serial", workers=0, ray_address="", worker_retries=3)

    def gate(self) -> GateConfig:
        """The gate an episode plays with: ``rl``, or a plain disabled gate for GP-only (``rl.enabled`` false)."""
        return self.rl if self.rl.enabled else GATE_OFF

    def deterministic(self) -> bool:
        """Whether an evaluation depends on nothing but the tree: the gate is off (no exploration draws) and
        every episode is the same game (``EpisodeSpec.deterministic``). Then one episode stands for any number
        of them, and an identical tree need not be played again."""
        return not self.rl.enabled and self.env.spec().deterministic()

    def same_run(self, other: Config) -> bool:
        """Whether ``other`` describes the same run (it may be evaluated elsewhere)."""
        return self.run_identity() == other.run_identity()


def checked_config(config: Any) -> Config:
    """``config`` itself if it is a :class:`Config`, else a TypeError that says how to make one."""
    if not isinstance(config, Config):
        raise TypeError(
            f"config must be a bt_gp.Config, got {type(config).__name__} "
            "(make one with Config(...), Config.from_dict or Config.from_toml)"
        )
    return config


def _build(cls: type[_D], data: Mapping[str, Any], prefix: str) -> _D:
    """The table ``cls`` from the mapping ``data`` (its keys named ``prefix`` + key in messages): one
    :class:`ConfigError` lists every unknown key and every value of the wrong type, in this table and below."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{prefix.rstrip('.') or 'config'} must be a table, got {data!r}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    problems = Problems()
    unknown = sorted(set(data) - set(fields))
    if unknown:
        problems.add(
            f"unknown config key(s) {', '.join(prefix + k for k in unknown)}; "
            f"valid keys{' in [' + prefix.rstrip('.') + ']' if prefix else ''}: {', '.join(fields)}"
        )
    kwargs = {}
    for name, value in data.items():
        if name not in fields:
            continue
        f, key = fields[name], prefix + name
        factory = f.default_factory
        try:
            if factory is not dataclasses.MISSING and dataclasses.is_dataclass(factory):
                kwargs[name] = _build(factory, value, key + ".")
            else:
                kwargs[name] = coerce(key, value, f)
        except ConfigError as e:
            problems.add(str(e), key)
    problems.raise_if_any(ConfigError)
    try:
        return cls(**kwargs)
    except TypeError as e:
        raise ConfigError(str(e)) from None


def _set_dotted(data: dict[str, Any], item: str) -> None:
    if "=" not in item:
        raise ConfigError(f"--set expects key=value, got {item!r}")
    key, raw = item.split("=", 1)
    parts = key.strip().split(".")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word is a string
    node = data
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ConfigError(f"--set {key}: {p} is not a table")
    node[parts[-1]] = value


def _validate(c: Config) -> None:
    """Raise one :class:`ConfigError` naming every top-level setting out of its range, and every ``[env]`` one (the
    ``[rl]`` table validates itself when it is made)."""
    problems = Problems()
    problems.add(bounds_problem("population", c.population, 2))
    problems.check(0 <= c.generations < 10**9, f"generations must be in [0, 10**9), got {c.generations}")
    problems.add(bounds_problem("seed", c.seed, 0))
    problems.check(
        c.total_reward in TOTAL_REWARDS,
        f"total_reward must be one of {', '.join(map(repr, TOTAL_REWARDS))}, got {c.total_reward!r}",
    )
    problems.check(math.isfinite(c.lam) and c.lam >= 0, f"lam must be a finite number >= 0, got {c.lam}")
    problems.check(
        0 <= c.crossover <= 1 and 0 <= c.mutation <= 1 and c.crossover + c.mutation <= 1,
        f"crossover and mutation must be probabilities summing to <= 1, got {c.crossover} + {c.mutation}",
    )
    problems.check(0 <= c.elites < c.population, f"elites must be in [0, population), got {c.elites}")
    problems.add(bounds_problem("height_limit", c.height_limit, 1))
    problems.check(
        1 <= c.init_min <= c.init_max <= c.height_limit,
        f"need 1 <= init_min <= init_max <= height_limit, got {c.init_min}, {c.init_max}, {c.height_limit}",
    )
    problems.check(0 <= c.mut_max <= c.height_limit, f"mut_max must be in [0, height_limit], got {c.mut_max}")
    problems.add(bounds_problem("episodes", c.episodes, 1))
    problems.add(bounds_problem("size_penalty", c.size_penalty, 0))
    problems.add(bounds_problem("max_size", c.max_size, 0, note=" (0 = no limit)"))
    problems.add(bounds_problem("checkpoint_every", c.checkpoint_every, 1))
    from .runs.backends import BACKENDS  # imported here: the backends import this module

    names = f"{', '.join(BACKENDS[:-1])} or {BACKENDS[-1]}"
    problems.check(c.backend in BACKENDS, f"backend must be {names}, got {c.backend!r}")
    problems.check(
        c.primitives in PRIMITIVE_SETS,
        f"primitives must be one of {', '.join(map(repr, PRIMITIVE_SETS))}, got {c.primitives!r}",
    )
    if c.primitives == "fullgame":
        _fullgame_problems(c, problems)
    problems.add(bounds_problem("workers", c.workers, 0, note=" (0 = all cores)"))
    problems.add(bounds_problem("worker_retries", c.worker_retries, 0))
    problems.add(bounds_problem("coevolution.opponents", c.coevolution.opponents, 1))
    problems.add(bounds_problem("coevolution.hall_of_fame", c.coevolution.hall_of_fame, 1))
    try:
        c.env.spec()
    except ConfigError as e:
        problems.add(str(e), "env")
    problems.check(
        not c.rl.oracle_veto or len(c.rl.oracle_veto) == len(c.env.scenarios),
        f"rl.oracle_veto needs one entry per layout of env.scenarios ({len(c.env.scenarios)}), "
        f"got {len(c.rl.oracle_veto)}",
    )
    problems.raise_if_any(ConfigError)


def _fullgame_problems(c: Config, problems: Problems) -> None:
    """What ``primitives = "fullgame"`` does not support (``bt_gp.fullgame``)."""
    rl = c.rl
    problems.check(rl.kind == "tabular", f"primitives = 'fullgame' needs rl.kind = 'tabular', got {rl.kind!r}")
    problems.check(not rl.inherit_q, "primitives = 'fullgame' does not support rl.inherit_q")
    problems.check(not rl.carry_q, "primitives = 'fullgame' does not support rl.carry_q")
    problems.check(not rl.oracle_veto, "primitives = 'fullgame' does not support rl.oracle_veto")
    problems.check(
        c.total_reward == "sum", f"primitives = 'fullgame' needs total_reward = 'sum', got {c.total_reward!r}"
    )
    env = c.env
    problems.check(not env.scenarios, "primitives = 'fullgame' does not support env.scenarios")
    problems.check(not env.random_start, "primitives = 'fullgame' does not support env.random_start")


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(item) for item in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


def _to_toml(d: Mapping[str, Any], prefix: str = "") -> str:
    lines = [f"{k} = {_toml_value(v)}" for k, v in d.items() if not isinstance(v, Mapping)]
    out = "\n".join(lines) + ("\n" if lines else "")
    for k, v in d.items():
        if isinstance(v, Mapping):
            out += f"\n[{prefix}{k}]\n" + _to_toml(v, f"{prefix}{k}.")
    return out
