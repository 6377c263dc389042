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
from typing import TYPE_CHECKING, Any, TypeVar

from microrts_env import EpisodeSpec, ScenarioError, SpecError

from .gate import GateConfig
from .tables import ConfigError as ConfigError
from .tables import coerce, normalise

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

_D = TypeVar("_D", bound="DataclassInstance")  # a config table's dataclass
GATE_OFF = GateConfig(enabled=False)
"""The gate of GP-only episodes (:meth:`Config.gate`): one object, so evaluators prepare it once per process."""


def _spec_default(name: str) -> Any:
    """The default of ``EpisodeSpec`` field ``name``: the TOML view's defaults are the spec's."""
    return EpisodeSpec.__dataclass_fields__[name].default


@dataclass(frozen=True)
class EnvConfig:
    """The ``[env]`` table: the TOML view of a ``microrts_env.EpisodeSpec`` (:meth:`spec`), whose fields it names,
    with TOML-typed values: ``scenario`` (``default``, a shipped name such as ``walls``, or a path to a scenario JSON
    / XML map / trace), ``opponent`` (``rush``, ``hold``, ``idle``, ``focus``), ``max_cycles`` (the paper's cap,
    3000), ``opponents`` (a list of those: each episode draws one from its seed; empty = ``opponent``), ``utt``
    (0 = the scenario's own table), ``random_start`` / ``start_jitter`` (start positions drawn per
    episode), ``partial_obs`` (Blue sees only within its sight radii), ``reward_weights`` (Table 2 overrides),
    ``rng`` (the engine's generator of v3 damage and CANCEL_RANDOM: ``fast`` or MicroRTS's ``java``). Defaults and
    validation are the spec's."""

    scenario: str = "default"
    opponent: str = _spec_default("opponent")
    opponents: list[str] = field(default_factory=list)
    max_cycles: int = _spec_default("max_cycles")
    utt: int = _spec_default("utt")
    random_start: bool = _spec_default("random_start")
    start_jitter: int = _spec_default("start_jitter")
    partial_obs: bool = _spec_default("partial_obs")
    reward_weights: dict[str, float] = field(default_factory=dict)
    rng: str = _spec_default("rng")

    @functools.cached_property
    def key(self) -> str:
        """``repr(self)``, computed once: what per-process caches of evaluators are keyed by."""
        return repr(self)

    def spec(self) -> EpisodeSpec:
        """The episode these settings define (built and validated once; the scenario is loaded then). Raises
        :class:`ConfigError` naming the ``env.`` key of an invalid setting."""
        return self._spec

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without the built spec (a worker builds its own once, through its evaluator caches)."""
        return {k: v for k, v in self.__dict__.items() if k != "_spec"}

    @functools.cached_property
    def _spec(self) -> EpisodeSpec:
        try:
            return EpisodeSpec(
                scenario=self.scenario,
                opponent=self.opponent,
                opponents=tuple(self.opponents),
                max_cycles=self.max_cycles,
                utt=self.utt,
                random_start=self.random_start,
                start_jitter=self.start_jitter,
                partial_obs=self.partial_obs,
                reward_weights=self.reward_weights,
                rng=self.rng,
            )
        except SpecError as e:
            raise ConfigError(f"env.{e.field}: {e}") from None
        except ScenarioError as e:  # named by its path when the message does not
            where = "env.scenario" if self.scenario in str(e) else f"env.scenario = {self.scenario!r}"
            raise ConfigError(f"{where}: {e}") from None


TOTAL_REWARDS = ("sum", "per_tick", "potential")  # the readings of what lambda multiplies (Config.total_reward)


@dataclass(frozen=True)
class Config:
    """One evolution run. Defaults reproduce the paper (Table 3): N 100, G 2000, pc 0.6, pm 0.4, 10 elites, tree
    height limit 6, lambda 0.3 with the gate on.

    ``total_reward``: what lambda multiplies, ``"sum"`` (the paper: the episode's reward summed over units and ticks),
    ``"per_tick"`` (that sum divided by the episode's length in cycles) or ``"potential"`` (the sum with the state
    terms, spacing and formation, replaced by potential-based shaping after Ng, Harada and Russell 1999: their per-tick
    sums give way to Phi(last tick) - Phi(first tick), Phi being a tick's weighted spacing + formation, so holding a
    formation pays nothing per tick and a BT cannot raise its fitness by prolonging the game; the event terms and the
    per-tick costs, idle and time pressure, stay summed); ``init_min``/``init_max``: heights of ramped half-and-half;
    ``mut_max``: height of the subtrees subtree mutation grows; ``episodes``: episodes per evaluation (their mean is the
    fitness); ``reevaluate_elites``: evaluate elites again each generation (fresh seeds) instead of keeping their
    fitness; ``size_penalty``: F is reduced by this much per node (bloat control); ``max_size``: a static size limit on
    offspring (0 = none); ``checkpoint_every``: generations between checkpoints; ``fused``: evaluate on the compiled
    one-call episode path (same results as the env API, much faster; false = through ``microrts_env.parallel_env``);
    ``backend``: ``serial``, ``process`` or ``ray``; ``workers``: processes for ``process`` (0 = all cores);
    ``ray_address``: cluster for ``ray`` ("" = local); ``worker_retries``: how many times a job is played again after
    its worker died (``process`` and ``ray``; and a campaign's run after its campaign worker died) before the run stops
    with an error naming it.
    """

    population: int = 100
    generations: int = 2000
    lam: float = 0.3
    total_reward: str = "sum"
    seed: int = 0
    crossover: float = 0.6
    mutation: float = 0.4
    elites: int = 10
    height_limit: int = 6
    init_min: int = 1
    init_max: int = 4
    mut_max: int = 2
    episodes: int = 1
    reevaluate_elites: bool = False
    size_penalty: float = 0.0
    max_size: int = 0
    checkpoint_every: int = 10
    fused: bool = True
    backend: str = "process"
    workers: int = 0
    ray_address: str = ""
    worker_retries: int = 3
    env: EnvConfig = field(default_factory=EnvConfig)
    rl: GateConfig = field(default_factory=GateConfig)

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
    if not isinstance(data, Mapping):
        raise ConfigError(f"{prefix.rstrip('.') or 'config'} must be a table, got {data!r}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(
            f"unknown config key(s) {', '.join(prefix + k for k in unknown)}; "
            f"valid keys{' in [' + prefix.rstrip('.') + ']' if prefix else ''}: {', '.join(fields)}"
        )
    kwargs = {}
    for name, value in data.items():
        f = fields[name]
        key = prefix + name
        factory = f.default_factory
        if factory is not dataclasses.MISSING and dataclasses.is_dataclass(factory):
            kwargs[name] = _build(factory, value, key + ".")
            continue
        kwargs[name] = coerce(key, value, f)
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


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise ConfigError(message)


def _validate(c: Config) -> None:
    _check(c.population >= 2, f"population must be >= 2, got {c.population}")
    _check(0 <= c.generations < 10**9, f"generations must be in [0, 10**9), got {c.generations}")
    _check(c.seed >= 0, f"seed must be >= 0, got {c.seed}")
    _check(
        c.total_reward in TOTAL_REWARDS,
        f"total_reward must be one of {', '.join(map(repr, TOTAL_REWARDS))}, got {c.total_reward!r}",
    )
    _check(math.isfinite(c.lam) and c.lam >= 0, f"lam must be a finite number >= 0, got {c.lam}")
    _check(
        0 <= c.crossover <= 1 and 0 <= c.mutation <= 1 and c.crossover + c.mutation <= 1,
        f"crossover and mutation must be probabilities summing to <= 1, got {c.crossover} + {c.mutation}",
    )
    _check(0 <= c.elites < c.population, f"elites must be in [0, population), got {c.elites}")
    _check(c.height_limit >= 1, f"height_limit must be >= 1, got {c.height_limit}")
    _check(
        1 <= c.init_min <= c.init_max <= c.height_limit,
        f"need 1 <= init_min <= init_max <= height_limit, got {c.init_min}, {c.init_max}, {c.height_limit}",
    )
    _check(0 <= c.mut_max <= c.height_limit, f"mut_max must be in [0, height_limit], got {c.mut_max}")
    _check(c.episodes >= 1, f"episodes must be >= 1, got {c.episodes}")
    _check(c.size_penalty >= 0, f"size_penalty must be >= 0, got {c.size_penalty}")
    _check(c.max_size >= 0, f"max_size must be >= 0 (0 = no limit), got {c.max_size}")
    _check(c.checkpoint_every >= 1, f"checkpoint_every must be >= 1, got {c.checkpoint_every}")
    _check(c.backend in ("serial", "process", "ray"), f"backend must be serial, process or ray, got {c.backend!r}")
    _check(c.workers >= 0, f"workers must be >= 0 (0 = all cores), got {c.workers}")
    _check(c.worker_retries >= 0, f"worker_retries must be >= 0, got {c.worker_retries}")
    c.env.spec()  # validates the [env] table (ConfigError naming the key); the [rl] table validates itself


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
