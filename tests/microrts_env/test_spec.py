"""``EpisodeSpec``: the one place an episode is defined (defaults, validation, agents), and the faces built on it."""

from __future__ import annotations

import dataclasses
import inspect
import pickle

import gymnasium
import numpy as np
import pytest

import microrts_env
from bt_gp import Config, ConfigError, EnvConfig
from bt_gp.evaluation.fused import FusedEvaluator
from microrts_env import (
    EpisodeSpec,
    Game,
    Scenario,
    ScenarioError,
    SpecError,
    TacticalEnv,
    TacticalParallelEnv,
    TacticalVectorEnv,
    TacticalVectorParallelEnv,
    UnitSpec,
)
from microrts_env.envs.rewards import DEFAULT_REWARD_WEIGHTS
from microrts_env.envs.spec import SPEC_FIELDS
from microrts_env.validation import as_integer, checked_integer


def test_the_defaults_are_the_papers_setting():
    spec = EpisodeSpec()
    assert spec.scenario == Scenario.default() and spec.opponent == "rush" and spec.max_cycles == 3000
    assert (spec.utt, spec.random_start, spec.start_jitter, spec.partial_obs) == (0, False, 2, False)
    assert dict(spec.reward_weights) == DEFAULT_REWARD_WEIGHTS
    assert (spec.action_mode, spec.obs_type, spec.pathfinder) == ("tactical", "vector", "astar")
    assert spec.agents() == {"heavy_0": 0, "ranged_0": 1}  # Scenario.default() lists the Heavy, then the Ranged


FACES = [TacticalParallelEnv, TacticalEnv, TacticalVectorEnv, TacticalVectorParallelEnv]


@pytest.mark.parametrize("face", FACES, ids=lambda face: face.__name__)
def test_every_face_takes_the_spec_fields_without_restating_them(face):
    """An env constructor names none of the spec's fields (but ``scenario``, which may come first): it takes them
    as ``**fields``, checked by ``EpisodeSpec``, and an unknown keyword is a TypeError naming it and listing the
    fields."""
    params = inspect.signature(face.__init__).parameters
    assert set(params) & set(SPEC_FIELDS) <= {"scenario"}
    assert any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
    args = (2,) if "Vector" in face.__name__ else ()
    assert face(*args, max_cycles=10).episode_spec == EpisodeSpec(max_cycles=10)
    with pytest.raises(
        TypeError, match=r"unknown keyword argument\(s\) max_cycle; the episode's keywords are scenario, "
    ):
        face(*args, max_cycle=10)


def test_the_toml_view_has_the_spec_fields_and_defaults():
    """``EnvConfig``'s fields are the spec's (but those a BT's episodes fix), in the spec's order, defaulting to the
    spec's defaults (as TOML values); a default config builds the default episode."""
    spec_fields = {f.name: f for f in dataclasses.fields(EpisodeSpec)}
    names = [f.name for f in dataclasses.fields(EnvConfig)]
    assert names == [n for n in SPEC_FIELDS if n not in ("action_mode", "obs_type", "pathfinder", "red")]
    for f in dataclasses.fields(EnvConfig):
        if f.default is not dataclasses.MISSING and f.name != "scenario":
            assert f.default == spec_fields[f.name].default, f.name
    assert EnvConfig().spec() == EpisodeSpec()
    env = microrts_env.parallel_env()
    assert env.episode_spec == EpisodeSpec() and env.max_cycles == EpisodeSpec().max_cycles
    assert gymnasium.make("MicroRTS/Tactical-v0").unwrapped.episode_spec == EpisodeSpec()


def test_one_error_names_every_bad_field():
    with pytest.raises(SpecError) as e:
        EpisodeSpec(max_cycles=0, utt=7, random_start=1, rng="mersenne")
    assert [f for f, _ in e.value.problems] == ["max_cycles", "utt", "random_start", "rng"]
    assert e.value.field == "max_cycles" and str(e.value) == "; ".join(m for _, m in e.value.problems)
    with pytest.raises(ConfigError) as c:
        Config.from_dict({"population": 1, "elites": 0, "seed": -1, "env": {"max_cycles": 0, "opponent": "kite"}})
    assert str(c.value) == (
        "population must be >= 2, got 1; seed must be >= 0, got -1; env.opponent: unknown opponent 'kite'; expected "
        "one of rush, hold, idle, focus, PassiveAI, WorkerRush, LightRush, HeavyRush, RangedRush, WorkerDefense, "
        "LightDefense, HeavyDefense, RangedDefense, RandomBiasedAI, RandomBiasedSingleUnitAI, RandomAI or a callable "
        "(game, player) -> None; env.max_cycles: max_cycles must be a "
        "positive integer, got 0"
    )
    with pytest.raises(ConfigError, match=r"^population must be int, got '2'; rl\.alpha must be float, got 'x'$"):
        Config.from_dict({"population": "2", "rl": {"alpha": "x"}})


@pytest.mark.parametrize("flag", [True, False, np.bool_(True)])
def test_a_bool_is_never_an_integer(flag):
    """``True`` is an ``int`` to Python; no integer setting takes it."""
    assert as_integer(flag) is None
    with pytest.raises(ValueError, match="must be a non-negative integer"):
        checked_integer(flag, 0, "n must be a non-negative integer")
    with pytest.raises(ValueError, match="max_cycles must be a non-negative integer"):
        Game(Scenario.default(), max_cycles=flag)
    with pytest.raises(SpecError, match="must be an integer"):
        EpisodeSpec(start_jitter=flag)
    with pytest.raises(ConfigError, match="must be int"):
        Config(population=flag)


@pytest.mark.parametrize(
    "changes,field,message",
    [
        ({"opponent": "turtle"}, "opponent", "unknown opponent 'turtle'"),
        ({"max_cycles": 0}, "max_cycles", "max_cycles must be a positive integer, got 0"),
        ({"max_cycles": 2.5}, "max_cycles", "max_cycles must be an integer, got 2.5"),
        ({"max_cycles": True}, "max_cycles", "max_cycles must be an integer, got True"),
        ({"utt": 4}, "utt", "utt must be 0 (the scenario's own table), 1, 2 or 3, got 4"),
        ({"start_jitter": -1}, "start_jitter", "start_jitter must be a non-negative integer, got -1"),
        ({"random_start": "yes"}, "random_start", "random_start must be a bool, got 'yes'"),
        ({"reward_weights": {"greed": 1.0}}, "reward_weights", "unknown reward component 'greed'"),
        ({"reward_weights": {"idle": float("nan")}}, "reward_weights", "the reward weight of 'idle' must be a finite"),
        ({"reward_weights": [("idle", 1.0)]}, "reward_weights", "reward_weights must map component names to numbers"),
        ({"action_mode": "macro"}, "action_mode", "unknown action_mode 'macro'"),
        ({"opponents": ("rush", "kite")}, "opponents", "opponents must be scripted policy names"),
        ({"opponents": "rush"}, "opponents", "opponents must be scripted policy names"),
        ({"obs_type": "pixels"}, "obs_type", "unknown obs_type 'pixels'"),
        ({"pathfinder": "dijkstra"}, "pathfinder", "unknown pathfinder 'dijkstra'"),
        ({"scenarios": "walls"}, "scenarios", "scenarios must be a list of scenarios"),
        (
            {"scenarios": ("pens_base_open", "walls")},
            "scenarios",
            (
                "scenarios must share their size, unit table, resources and units (owner, type and resources, in "
                "order): scenario 1 differs from scenario 0"
            ),
        ),
        (
            {"scenario": Scenario(4, 4, (UnitSpec(0, "Base", 0, 0), UnitSpec(1, "Light", 3, 3)))},
            "scenario",
            "no mobile unit",
        ),
    ],
)
def test_bad_settings_name_their_field(changes, field, message):
    with pytest.raises(SpecError, match=message.replace("(", r"\(").replace(")", r"\)")) as e:
        EpisodeSpec(**changes)
    assert e.value.field == field
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        microrts_env.parallel_env(**changes)


def test_a_bad_scenario_is_a_scenario_error_and_a_config_error_naming_the_key():
    with pytest.raises(ScenarioError, match=r"scenario file not found: nope \(not a file, nor a shipped scenario"):
        EpisodeSpec(scenario="nope")
    with pytest.raises(ConfigError, match=r"env\.scenario: scenario file not found: nope"):
        Config.from_dict({"env": {"scenario": "nope"}})
    with pytest.raises(ConfigError, match=r"env\.max_cycles: max_cycles must be a positive integer, got -3"):
        Config.from_dict({"env": {"max_cycles": -3}})


def test_the_spec_is_frozen_hashable_comparable_and_picklable():
    a = EpisodeSpec(scenario="walls", reward_weights={"idle": -0.5}, opponent="focus")
    b = EpisodeSpec(scenario="walls", reward_weights={"idle": -0.5}, opponent="focus")
    assert a == b and hash(a) == hash(b) and a != a.replace(opponent="hold")
    assert a.reward_weights["idle"] == -0.5 and a.reward_weights["kill"] == DEFAULT_REWARD_WEIGHTS["kill"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.max_cycles = 10  # type: ignore[misc]
    with pytest.raises(TypeError):
        a.reward_weights["idle"] = 0.0  # type: ignore[index]
    assert pickle.loads(pickle.dumps(a)) == a
    config = Config.from_dict({"env": {"scenario": "walls"}})
    assert config.env.spec().scenario == a.scenario  # built once; a pickled config carries the TOML fields only
    assert pickle.loads(pickle.dumps(config)) == config


def test_utt_applies_to_the_game_and_agents_follow_unit_list_order():
    spec = EpisodeSpec(scenario="melee8x8", utt=2)
    assert spec.game_scenario.utt_version == 2 and spec.scenario.utt_version == 1
    names = list(spec.agents())
    assert names == sorted(names, key=lambda n: spec.agents()[n]) and all(n.rsplit("_", 1)[1].isdigit() for n in names)
    env = microrts_env.parallel_env(episode_spec=spec)
    assert env.possible_agents == names and env.scenario.utt_version == 2


def test_deterministic_means_no_random_start_no_random_damage_no_random_conflicts():
    assert EpisodeSpec().deterministic()
    assert not EpisodeSpec(random_start=True).deterministic()
    assert not EpisodeSpec(utt=3).deterministic()
    assert not EpisodeSpec(
        scenario=Scenario.default().__class__(**{**Scenario.default().__dict__, "conflict": 2})
    ).deterministic()


def test_spec_and_keywords_do_not_mix_and_the_fused_path_needs_what_it_plays():
    with pytest.raises(TypeError, match="not both: max_cycles"):
        microrts_env.parallel_env(episode_spec=EpisodeSpec(), max_cycles=10)
    with pytest.raises(TypeError, match="episode_spec must be an EpisodeSpec"):
        microrts_env.parallel_env(episode_spec={"max_cycles": 10})
    with pytest.raises(ValueError, match="scripted opponent"):
        FusedEvaluator(EpisodeSpec(opponent=lambda game, player: None))
    with pytest.raises(ValueError, match="tactical"):
        FusedEvaluator(EpisodeSpec(action_mode="primitive"))
    with pytest.raises(TypeError, match="built from an EpisodeSpec"):
        FusedEvaluator({"max_cycles": 10})  # type: ignore[arg-type]


def test_an_opponent_list_draws_each_episodes_opponent_from_its_seed():
    """Each reset draws one of ``opponents`` right after the engine seed (so the engine seed of an episode is the
    same with or without the list), the same for the same seed, and every one of them turns up."""
    spec = EpisodeSpec(opponents=["rush", "focus", "hold"])
    assert spec.opponents == ("rush", "focus", "hold") and not spec.deterministic()
    assert EpisodeSpec(opponents=("focus", "focus")).deterministic()
    env, plain = microrts_env.parallel_env(episode_spec=spec), microrts_env.parallel_env()
    seen = []
    for seed in range(30):
        env.reset(seed=seed)
        plain.reset(seed=seed)
        seen.append(env.game.policies[1])
        assert (env.game.state.glob == plain.game.state.glob).all()  # the engine seed did not move
        env.reset(seed=seed)
        assert env.game.policies[1] == seen[-1]
    assert {microrts_env.engine.layout.POLICY_NAMES[p] for p in seen} == {"rush", "focus", "hold"}
    config = Config.from_dict({"env": {"opponents": ["rush", "hold"]}})
    assert config.env.spec().opponents == ("rush", "hold") and 'opponents = ["rush", "hold"]' in config.to_toml()
    assert Config.from_dict(__import__("tomllib").loads(config.to_toml())) == config
    with pytest.raises(ConfigError, match=r"env\.opponents must be a list of strings"):
        Config.from_dict({"env": {"opponents": "rush"}})


def test_a_scenario_list_draws_each_episodes_layout_after_its_opponent():
    """Each reset draws one of ``scenarios`` right after the opponent (so the engine seed and the opponent of an
    episode are those of the same spec without the list), then jitters that layout; the env says which it drew,
    the same for the same seed, and both turn up. A list of one layout is deterministic and draws nothing."""
    from gymnasium.utils import seeding

    from microrts_env.envs.core import episode_start

    layouts = ("pens_base_open", "pens_units_open")
    spec = EpisodeSpec(scenarios=layouts, opponents=("rush", "hold"), random_start=True, start_jitter=1)
    plain = spec.replace(scenarios=())
    assert not spec.deterministic() and EpisodeSpec(scenarios=layouts[:1]).deterministic()
    assert spec.game_scenario == Scenario.named(layouts[0]) and spec.agents() == plain.agents()
    env = microrts_env.parallel_env(episode_spec=spec)
    seen = []
    for seed in range(20):
        drawn = episode_start(spec, seeding.np_random(seed)[0])
        before = episode_start(plain, seeding.np_random(seed)[0])
        assert drawn[:2] == before[:2]  # the engine seed and the opponent did not move
        env.reset(seed=seed)
        seen.append(env.scenario_index)
        assert env.scenario_index == drawn.scenario_index
        assert env.game.state.scenario == drawn.scenario  # the drawn layout, jittered
        assert set(drawn.scenario.walls) == set(spec.game_scenarios[env.scenario_index].walls)
    assert set(seen) == {0, 1}
    still = microrts_env.parallel_env(scenarios=layouts)
    for seed in range(6):  # without a random start the drawn layout's own game is reset
        still.reset(seed=seed)
        assert still.game.state.scenario == still.episode_spec.game_scenarios[still.scenario_index]
    config = Config.from_dict({"env": {"scenarios": list(layouts)}})
    assert config.env.spec().scenarios == tuple(Scenario.named(n) for n in layouts)
    assert Config.from_dict(__import__("tomllib").loads(config.to_toml())) == config
