"""What defines an episode of the tactical scenario: one frozen :class:`EpisodeSpec`, with its defaults and its
validation in this one place. Every env face (``parallel_env``, ``MicroRTS/Tactical-v0``) and bt_gp's fused
evaluator are built from a spec; their keyword arguments are the spec's fields.

```python
from microrts_env import EpisodeSpec, parallel_env

spec = EpisodeSpec(scenario="walls", opponent="focus", partial_obs=True)
env = parallel_env(episode_spec=spec)  # the same as parallel_env(scenario="walls", opponent="focus", ...)
```
"""

from __future__ import annotations

import dataclasses
import functools
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from ..engine import layout as L
from ..engine.scenario import CONFLICT_POLICIES, Scenario
from ..engine.utt import VERSIONS, type_id, unit_type_table
from ..validation import Problems, as_integer, choice_problem, flag_problem, integer_problem, is_number
from .rewards import COMPONENT_NAMES, DEFAULT_REWARD_WEIGHTS

if TYPE_CHECKING:
    from ..engine.game import Game

ScriptedPolicy = Callable[["Game", int], None]
"""A custom opponent: called once per cycle with the game and its player before orders are translated; it gives
abstract actions to its idle units with ``game.attack(u, target)``, ``game.idle(u)`` or ``game.move_near(u, ally)``
(units without one wait NONE(10)), exactly as a MicroRTS AbstractionLayerAI script does."""

ScenarioSource = Scenario | Mapping[str, Any] | str | os.PathLike[str] | None
"""What ``scenario`` accepts: a :class:`Scenario`, a dict, ``None`` (the paper's default), a shipped scenario's
name, a packaged MicroRTS map's name (``"maps/8x8/basesWorkers8x8.xml"``, :mod:`microrts_env.maps`), or a path to a
scenario JSON, a MicroRTS XML map or a reference trace (``Scenario.load``)."""

ACTION_MODES = ("tactical", "primitive")
RED_MODES = ("scripted", "agents")
"""``EpisodeSpec.red``: Red plays a scripted policy (``opponent``), or Red's units are agents too (the two-team
env)."""
OBS_TYPES = ("vector", "grid")
CANCEL_RANDOM = next(k for k, v in CONFLICT_POLICIES.items() if v == "CANCEL_RANDOM")
OPPONENT_NAMES = L.SCRIPTED_POLICIES + L.FULL_GAME_AIS
"""The opponents by name: the tactical policies, then MicroRTS's AIs by class name (``layout.FULL_GAME_AIS``),
which play the full game as Red (harvest, train, build: docs/envs.md, "Opponents")."""


class SpecError(ValueError):
    """Episode settings are invalid: ``problems`` holds a ``(field, message)`` pair per problem found, in field
    order (every field is checked before one error is raised); ``field`` is the first one's :class:`EpisodeSpec`
    field (or env keyword), and the message joins the messages with ``"; "``."""

    def __init__(self, problems: Sequence[tuple[str, str]]) -> None:
        super().__init__("; ".join(message for _, message in problems))
        self.problems = tuple(problems)
        self.field = self.problems[0][0]


MAX_CYCLES = 3000
"""The paper's cycle cap, :attr:`EpisodeSpec.max_cycles`'s default: the one place it is written (the engine's
``Game``, the trace recorder, the Gymnasium registration and the CLIs read it from here)."""


@dataclass(frozen=True)
class EpisodeSpec:
    """Everything that defines an episode; the defaults are the paper's setting.

    Fields:
        scenario: the layout (:data:`ScenarioSource`; stored as the loaded :class:`Scenario`). Default: the paper
            scenario, 16x16, Blue Heavy (3,3) and Ranged (2,2) against four rushing Red Lights and a Red Base.
        opponent: Red's policy: ``"rush"``, ``"hold"``, ``"idle"``, ``"focus"``, a MicroRTS AI by class name
            (``"PassiveAI"``, ``"WorkerRush"``, ``"LightRush"``, ``"HeavyRush"``, ``"RangedRush"``,
            ``"WorkerDefense"``, ``"LightDefense"``, ``"HeavyDefense"``, ``"RangedDefense"``, ``"RandomBiasedAI"``,
            ``"RandomBiasedSingleUnitAI"``, ``"RandomAI"``: :data:`OPPONENT_NAMES`), or a :data:`ScriptedPolicy`.
            A MicroRTS AI plays the full game (it may harvest, train and build); the Blue agents stay the units
            present at reset.
        opponents: opponent names (:data:`OPPONENT_NAMES`); when given, every episode draws its opponent from
            them (uniformly, from the reset seed: :meth:`draw_opponent`) and ``opponent`` is not used. Empty:
            always ``opponent``.
        scenarios: layouts (each a :data:`ScenarioSource`; stored as loaded :class:`Scenario` s); when given,
            every episode draws its layout from them (uniformly, from the reset seed, after the opponent:
            :meth:`draw_scenario`) and ``scenario`` is not used. They must share their size, unit table,
            resources and units (owner, type and resources of every unit, in order), so that the agents, spaces
            and arrays are one thing; unit positions, hit points and walls may differ. Empty: always ``scenario``.
        red: ``"scripted"`` (Red plays ``opponent``) or ``"agents"`` (the two-team env: Red's mobile units are
            agents too, seeing the board turned by 180 degrees; ``opponent`` and ``opponents`` then have no role
            and must keep their defaults, and ``partial_obs``, Blue's fog, is not available).
        max_cycles: the cycle cap (one env step is one cycle; the episode is truncated at the cap), >= 1.
        utt: the unit-type table (1, 2 or 3); ``0`` keeps the scenario's own.
        random_start: move every unit to a random free cell within Chebyshev distance ``start_jitter`` of its
            position at each reset, drawn from the reset seed.
        start_jitter: the radius of ``random_start`` in cells, >= 0.
        partial_obs: Blue sees, targets and observes only enemies within its units' sight radii (MicroRTS partial
            observability); Red and the reward terms keep the full state.
        reward_weights: the weights of the Table 2 terms (``rewards.COMPONENT_NAMES``); a partial mapping overrides
            ``rewards.DEFAULT_REWARD_WEIGHTS`` (stored as the full read-only mapping).
        action_mode: ``"tactical"`` (the paper's four actuators) or ``"primitive"`` (raw MicroRTS unit actions).
        obs_type: ``"vector"`` (the 30-float feature vector) or ``"grid"`` (board planes).
        pathfinder: ``"astar"`` (MicroRTS ``AStarPathFinding``) or ``"bfs"``.
        rng: the engine's generator of v3 damage and CANCEL_RANDOM: ``"fast"`` (xoshiro128**) or ``"java"``
            (MicroRTS's own ``java.util.Random`` draws, seeded ``new Random(S)`` / ``new Random(S + 1)`` with the
            episode's engine seed ``S``: the Java engine's game for that seed).

    Invalid values raise :class:`SpecError` naming the field; a bad scenario raises ``ScenarioError``.
    """

    scenario: Scenario = field(default_factory=Scenario.default)
    opponent: str | ScriptedPolicy = "rush"
    opponents: tuple[str, ...] = ()
    scenarios: tuple[Scenario, ...] = ()
    red: str = "scripted"
    max_cycles: int = MAX_CYCLES
    utt: int = 0
    random_start: bool = False
    start_jitter: int = 2
    partial_obs: bool = False
    reward_weights: Mapping[str, float] = field(default_factory=lambda: MappingProxyType(dict(DEFAULT_REWARD_WEIGHTS)))
    action_mode: str = "tactical"
    obs_type: str = "vector"
    pathfinder: str = "astar"
    rng: str = "fast"

    if TYPE_CHECKING:  # what the generated constructor accepts (it loads ``scenario``, makes ``opponents`` a tuple),
        # with the settings after ``scenario`` typed keyword-only, as every caller passes them

        def __init__(
            self,
            scenario: ScenarioSource = ...,
            *,
            opponent: str | ScriptedPolicy = ...,
            opponents: Sequence[str] = ...,
            scenarios: Sequence[ScenarioSource] = ...,
            red: str = ...,
            max_cycles: int = ...,
            utt: int = ...,
            random_start: bool = ...,
            start_jitter: int = ...,
            partial_obs: bool = ...,
            reward_weights: Mapping[str, float] = ...,
            action_mode: str = ...,
            obs_type: str = ...,
            pathfinder: str = ...,
            rng: str = ...,
        ) -> None: ...

    def __post_init__(self) -> None:
        set_ = functools.partial(object.__setattr__, self)
        set_("scenario", Scenario.load(self.scenario))
        problems = Problems()
        if not (callable(self.opponent) or self.opponent in OPPONENT_NAMES):
            problems.add(
                f"unknown opponent {self.opponent!r}; expected one of "
                f"{', '.join(OPPONENT_NAMES)} or a callable (game, player) -> None",
                "opponent",
            )
        if isinstance(self.opponents, str) or not all(o in OPPONENT_NAMES for o in self.opponents):
            problems.add(
                f"opponents must be scripted policy names ({', '.join(OPPONENT_NAMES)}), got {self.opponents!r}",
                "opponents",
            )
        else:
            set_("opponents", tuple(self.opponents))
        _scenarios(self, problems)
        for name, low in (("max_cycles", 1), ("utt", 0), ("start_jitter", 0)):
            problems.add(integer_problem(name, getattr(self, name), low), name)
        utt = as_integer(self.utt)
        if utt is not None and utt >= 0:
            table = f"utt must be 0 (the scenario's own table), 1, 2 or 3, got {utt}"
            problems.check(utt in (0, *VERSIONS), table, "utt")
        for name in ("random_start", "partial_obs"):
            problems.add(flag_problem(name, getattr(self, name)), name)
        weights = _weights(self.reward_weights, problems)
        for name, options in (
            ("red", RED_MODES),
            ("action_mode", ACTION_MODES),
            ("obs_type", OBS_TYPES),
            ("pathfinder", L.PF_NAMES),
            ("rng", L.RNG_NAMES),
        ):
            problems.add(choice_problem(name, getattr(self, name), options), name)
        if self.two_teams:
            for name in ("opponent", "opponents", "partial_obs"):
                problems.check(getattr(self, name) == _DEFAULTS[name], _NOT_WITH_RED_AGENTS[name], name)
        if problems:
            raise SpecError(problems.found)
        for name in ("max_cycles", "utt", "start_jitter"):
            set_(name, as_integer(getattr(self, name)))
        for name in ("random_start", "partial_obs"):
            set_(name, bool(getattr(self, name)))
        set_("reward_weights", MappingProxyType(weights))
        for player, team in enumerate(TEAMS[: 2 if self.two_teams else 1]):
            if not self.team_agents(player):
                raise SpecError(
                    [("scenario", f"the scenario gives {team} (player {player}) no mobile unit to control")]
                )

    def __hash__(self) -> int:  # the generated hash fails on the (read-only) reward_weights mapping
        values = (getattr(self, f.name) for f in dataclasses.fields(self))
        return hash(tuple(tuple(v.items()) if isinstance(v, Mapping) else v for v in values))

    def __reduce__(self) -> tuple[Any, ...]:
        # the read-only reward_weights mapping does not pickle: rebuild from the fields
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        fields["reward_weights"] = dict(self.reward_weights)
        return _from_fields, (fields,)

    # ---- derived ----------------------------------------------------------------------------------------------
    @functools.cached_property
    def game_scenario(self) -> Scenario:
        """The scenario the engine plays: ``scenario`` under unit table ``utt`` (unless 0); with ``scenarios``, the
        first of :attr:`game_scenarios` (what sizes the agents, spaces and arrays, which all of them share)."""
        return self.game_scenarios[0]

    @functools.cached_property
    def game_scenarios(self) -> tuple[Scenario, ...]:
        """The layouts an episode may play, under unit table ``utt`` (unless 0): ``scenarios``, or ``scenario``
        alone; :meth:`draw_scenario` gives an episode's index."""
        played = self.scenarios or (self.scenario,)
        return tuple(sc.with_utt(self.utt) if self.utt else sc for sc in played)

    @functools.cached_property
    def weights(self) -> np.ndarray:
        """``reward_weights`` as float64[N_COMPONENTS] in ``COMPONENT_NAMES`` order (read-only)."""
        w = np.array([self.reward_weights[k] for k in COMPONENT_NAMES], dtype=np.float64)
        w.flags.writeable = False
        return w

    @property
    def two_teams(self) -> bool:
        """Whether Red's units are agents too (``red == "agents"``)."""
        return self.red == "agents"

    def team_agents(self, player: int) -> dict[str, int]:
        """One agent per unit of ``player`` whose type can move, named ``<type>_<k>`` (``heavy_0``, ``ranged_0``,
        k counting the player's units of the type in unit-list order), mapped to the unit's index in the unit
        list, in unit-list order."""
        table = unit_type_table(self.game_scenario.utt_version)
        agents: dict[str, int] = {}
        counts: dict[str, int] = {}
        for i, unit in enumerate(self.game_scenario.units):
            if unit.player == player and table[type_id(unit.type), L.T_CAN_MOVE]:
                k = counts.get(unit.type, 0)
                counts[unit.type] = k + 1
                agents[f"{unit.type.lower()}_{k}"] = i
        return agents

    def agents(self) -> dict[str, int]:
        """The agents mapped to their units' indices in the unit list: Blue's (player 0) :meth:`team_agents`
        (``heavy_0``, ...), and with ``red="agents"`` Blue's then Red's, each name prefixed by its team
        (``blue_heavy_0``, ``red_light_0``)."""
        if not self.two_teams:
            return self.team_agents(0)
        return {
            f"{team.lower()}_{name}": unit
            for player, team in enumerate(TEAMS)
            for name, unit in self.team_agents(player).items()
        }

    @property
    def scripted(self) -> bool:
        """Whether Red plays a scripted policy by name (not a Python callable, not agents): what the compiled
        paths need."""
        return not self.two_teams and (bool(self.opponents) or isinstance(self.opponent, str))

    def draw_opponent(self, np_random: np.random.Generator) -> str | ScriptedPolicy:
        """The opponent of an episode: one of ``opponents`` drawn with ``np_random.integers`` (the env's reset
        generator, right after the engine seed), or ``opponent`` without drawing anything when ``opponents`` is
        empty."""
        if not self.opponents:
            return self.opponent
        return self.opponents[int(np_random.integers(len(self.opponents)))]

    def draw_scenario(self, np_random: np.random.Generator) -> int:
        """The index in :attr:`game_scenarios` of an episode's layout: drawn with ``np_random.integers`` (the env's
        reset generator, right after the opponent) when ``scenarios`` is given, else 0 without drawing anything."""
        if not self.scenarios:
            return 0
        return int(np_random.integers(len(self.scenarios)))

    def deterministic(self) -> bool:
        """Whether every episode is the same game whatever its seed, for a controller that draws nothing: no
        random start, one opponent that draws nothing (not a random AI, ``layout.RANDOM_AI_NAMES``), one layout,
        a unit table without random damage (v1/v2) and a move-conflict policy without draws."""
        scenario = self.game_scenario
        opponents = set(self.opponents) if self.opponents else {self.opponent}
        return (
            not self.random_start
            and len(opponents) <= 1
            and not opponents & set(L.RANDOM_AI_NAMES)
            and len(set(self.game_scenarios)) == 1
            and scenario.utt_version != 3
            and scenario.conflict != CANCEL_RANDOM
        )

    def replace(self, **changes: Any) -> EpisodeSpec:
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)


SPEC_FIELDS = tuple(f.name for f in dataclasses.fields(EpisodeSpec))
"""The names of the episode's settings, in field order: the keywords every env face takes for them."""
TEAMS = ("Blue", "Red")
"""The teams by player index (player 0 is Blue)."""
_DEFAULTS = {f.name: f.default for f in dataclasses.fields(EpisodeSpec)}
_NOT_WITH_RED_AGENTS = {
    "opponent": "opponent has no role with red='agents' (Red's units are agents); leave it unset",
    "opponents": "opponents has no role with red='agents' (Red's units are agents); leave it unset",
    "partial_obs": "partial_obs (Blue's fog) is not available with red='agents'",
}


def resolve_spec(episode_spec: EpisodeSpec | None, fields: Mapping[str, Any]) -> EpisodeSpec:
    """The spec an env face is given: ``episode_spec``, or one built from the keyword ``fields`` (:class:`EpisodeSpec`
    fields, checked there). A TypeError names an unknown keyword and lists the valid ones, or names the fields given
    beside ``episode_spec``."""
    unknown = sorted(set(fields) - set(SPEC_FIELDS))
    if unknown:
        raise TypeError(
            f"unknown keyword argument(s) {', '.join(unknown)}; the episode's keywords are {', '.join(SPEC_FIELDS)}"
        )
    if episode_spec is None:
        return EpisodeSpec(**fields)
    if not isinstance(episode_spec, EpisodeSpec):
        raise TypeError(f"episode_spec must be an EpisodeSpec, got {type(episode_spec).__name__}")
    if fields:
        raise TypeError(f"give the episode either as episode_spec or as keywords, not both: {', '.join(fields)}")
    return episode_spec


def _from_fields(fields: dict[str, Any]) -> EpisodeSpec:
    """Unpickle an :class:`EpisodeSpec` (its ``__reduce__``)."""
    return EpisodeSpec(**fields)


def _scenarios(spec: EpisodeSpec, problems: Problems) -> None:
    """Load ``spec.scenarios`` (stored as a tuple of :class:`Scenario` s); what is wrong with them goes to
    ``problems``: not a sequence, or layouts that differ in their size, unit table, resources or units (owner, type
    and resources, in order). A layout that does not load raises its ``ScenarioError``."""
    if isinstance(spec.scenarios, (str, Mapping, Scenario)) or not isinstance(spec.scenarios, Sequence):
        problems.add(
            f"scenarios must be a list of scenarios (names, paths or dicts), got {spec.scenarios!r}", "scenarios"
        )
        return
    loaded = tuple(Scenario.load(sc) for sc in spec.scenarios)
    object.__setattr__(spec, "scenarios", loaded)

    def shape(sc: Scenario) -> tuple[Any, ...]:
        units = tuple((u.player, u.type, u.resources) for u in sc.units)
        return sc.width, sc.height, sc.utt_version, sc.resources, units

    for k, sc in enumerate(loaded[1:], 1):
        problems.check(
            shape(sc) == shape(loaded[0]),
            "scenarios must share their size, unit table, resources and units (owner, type and resources, in "
            f"order): scenario {k} differs from scenario 0",
            "scenarios",
        )


def _weights(overrides: Mapping[str, Any] | None, problems: Problems) -> dict[str, float]:
    """The full reward weights: the defaults with ``overrides`` (component name -> finite number) applied; what is
    wrong with them goes to ``problems``."""
    weights = dict(DEFAULT_REWARD_WEIGHTS)
    if overrides is None:
        return weights
    if not isinstance(overrides, Mapping):
        problems.add(f"reward_weights must map component names to numbers, got {overrides!r}", "reward_weights")
        return weights
    for name, value in overrides.items():
        if name not in weights:
            problems.add(
                f"unknown reward component {name!r}; expected some of {', '.join(COMPONENT_NAMES)}", "reward_weights"
            )
        elif not (is_number(value) and np.isfinite(value)):
            problems.add(f"the reward weight of {name!r} must be a finite number, got {value!r}", "reward_weights")
        else:
            weights[name] = float(value)
    return weights
