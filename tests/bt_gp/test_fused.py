"""The fused compiled path gives exactly what the env-API path gives (same tree, config, seed)."""

from __future__ import annotations

import random

import pytest

import bt_gp
from bt_gp import Config, EnvConfig, GateConfig, evaluate_tree
from bt_gp.evaluation.fused import R_FIELDS, FusedEvaluator
from microrts_env import EpisodeSpec, Game, Scenario
from microrts_env.engine import layout as L
from microrts_env.engine.scenario import read_trace_header
from tests.helpers import TRACES, assert_fused_plays_the_env_apis_episodes, compiled_and_interpreted, read_jsonl

ENVS = {
    "default": {},
    "v3-random-start-hold": {"scenario": Scenario.default().with_utt(3), "opponent": "hold", "random_start": True},
    "walls": {"scenario": Scenario.from_trace(next(p for p in TRACES if p.name.startswith("s10"))), "max_cycles": 600},
    "weights": {"reward_weights": {"idle": -0.5, "kill": 2.0}, "max_cycles": 800},
    "walls-focus-fog": {"scenario": "walls", "opponent": "focus", "partial_obs": True, "max_cycles": 1500},
    "java-v3-random-start": {"utt": 3, "rng": "java", "random_start": True, "max_cycles": 800},
    "java-v3": {"utt": 3, "rng": "java", "max_cycles": 800},
    "mixed-opponents": {"opponents": ("rush", "focus", "hold"), "max_cycles": 800},
    "mixed-opponents-random-start": {"opponents": ("rush", "focus", "hold"), "random_start": True, "max_cycles": 800},
    "layouts-random-start": {
        "scenarios": ("pens_base_open", "pens_units_open"),
        "opponents": ("rush", "hold"),
        "random_start": True,
        "start_jitter": 1,
        "max_cycles": 600,
    },
    "layouts": {"scenarios": ("pens_units_open", "pens_base_open"), "max_cycles": 600},
    # MicroRTS's AIs as Red play the full game: they harvest and produce (docs/envs.md, "Opponents")
    "full-game-LightRush": {"scenario": "maps/16x16/basesWorkers16x16.xml", "opponent": "LightRush", "max_cycles": 800},
    "full-game-java-RandomBiasedAI": {
        "scenario": "maps/8x8/basesWorkers8x8.xml",
        "opponent": "RandomBiasedAI",
        "rng": "java",
        "max_cycles": 500,
    },
    "full-game-mixed-opponents": {
        "scenario": "maps/8x8/basesWorkers8x8.xml",
        "opponents": ("WorkerRush", "RandomAI", "rush"),
        "max_cycles": 500,
    },
}


def random_trees(n: int, seed: int) -> list[str]:
    random.seed(seed)
    return [str(ind) for ind in bt_gp.toolbox().population(n)]


@pytest.mark.parametrize("env_name", list(ENVS))
@pytest.mark.parametrize(
    "gate",
    [
        GateConfig(enabled=False),
        GateConfig(),
        GateConfig(threshold="relative", epsilon=0.3),
        GateConfig(credit="decider"),
        GateConfig(credit="last", gate_conditions=False, fallback="cancel"),
    ],
    ids=["gp", "gprl", "gprl-relative", "gprl-decider", "gprl-last-ungated-cancel"],
)
def test_fused_equals_env_api_on_random_trees(env_name, gate):
    spec = EpisodeSpec(**ENVS[env_name])
    assert_fused_plays_the_env_apis_episodes(spec, gate, random_trees(12, seed=len(env_name)), first_seed=1000)


def test_evaluate_tree_same_on_both_paths():
    for tree in random_trees(6, seed=11):
        for rl in (GateConfig(enabled=False), GateConfig(), GateConfig(carry_q=True)):
            c = Config(lam=0.3, episodes=2, rl=rl, env=EnvConfig(max_cycles=1000))
            assert evaluate_tree(tree, c, 5) == evaluate_tree(tree, c.replace(fused=False), 5)


def test_evaluate_tree_same_on_both_paths_against_a_full_game_ai():
    """A fitness against LightRush on a full-game map is the same through the fused path and the env-API shim, and
    LightRush trains Lights in those episodes."""
    env = EnvConfig(scenario="maps/16x16/basesWorkers16x16.xml", opponent="LightRush", max_cycles=1500)
    for tree in random_trees(4, seed=3):
        for rl in (GateConfig(enabled=False), GateConfig()):
            c = Config(lam=0.3, episodes=2, rl=rl, env=env)
            assert evaluate_tree(tree, c, 5) == evaluate_tree(tree, c.replace(fused=False), 5)
    fused = FusedEvaluator(env.spec())
    fused.play(random_trees(1, seed=3)[0], GateConfig(), seed=1)
    assert fused.state.glob[L.G_PRODUCED + 1] > 0


@pytest.mark.parametrize("path", TRACES, ids=[p.stem for p in TRACES])
def test_reference_traces_through_the_fused_engine(path):
    """``Game.run`` (one compiled call, skipping idle stretches) ends where the Java game ended."""
    h = read_trace_header(path)
    summary = read_jsonl(path)[-1]
    seeded = h["seed"] >= 0  # MicroRTS's seeded java.util.Random draws (docs/trace-format.md)
    g = Game(
        Scenario.from_trace(path),
        h["p0"],
        h["p1"],
        h["max_cycles"],
        h["seed"] if seeded else None,
        rng="java" if seeded else "fast",
    ).run()
    s = g.state
    assert (s.time, g.over, g.winner()) == (summary["cycles"], summary["gameover"], summary["winner"])
    assert [s.team_hp(0), s.team_hp(1)] == summary["hp"]
    assert s.tally(L.G_DAMAGE) == summary["damage_dealt"] and s.tally(L.G_KILLS) == summary["kills"]


_INTERPRETED_EPISODES = """
import json, sys
from bt_gp import GateConfig
from bt_gp.evaluation.fused import FusedEvaluator
from microrts_env import EpisodeSpec, Scenario
trees = json.loads(sys.argv[1])
out = []
for env in ({}, {"scenario": Scenario.default().with_utt(3), "opponent": "focus", "partial_obs": True}):
    fused = FusedEvaluator(EpisodeSpec(**env, max_cycles=400))
    for i, tree in enumerate(trees):
        r = fused.play(tree, GateConfig(epsilon=0.3), seed=i)
        out.append([r.f_base, r.total_reward, r.components, r.length, r.winner])
print(json.dumps(out))
"""


def test_fused_episodes_are_the_same_compiled_and_interpreted():
    """The whole fused episode (engine, v3 damage, fog, features, gate draws, TD updates, rewards) run by the
    pure-Python reference interpreter gives exactly the compiled numbers."""
    import json

    runs = compiled_and_interpreted(_INTERPRETED_EPISODES, json.dumps(random_trees(4, seed=5)))
    assert json.loads(runs[0]) == json.loads(runs[1]) and len(json.loads(runs[0])) == 8


def test_a_start_table_does_not_outlive_its_call():
    """The evaluator keeps what a gate plays with between calls; a call's start table must not reach the next
    call that starts from zeros, with the same gate object or an equal one."""
    import numpy as np

    from bt_gp.gate import N_KEYS, N_STATES

    tree, gate = "Selector2(Sequence2(CFE, ACE), ACB)", GateConfig()
    fresh = FusedEvaluator(EpisodeSpec()).play_many(tree, gate, [3, 4])
    fused = FusedEvaluator(EpisodeSpec())
    blocked = fused.play_many(tree, gate, [3, 4], np.full((N_STATES, N_KEYS), -5.0))
    assert not np.array_equal(blocked, fresh)  # every key below theta: the gate blocks, another game
    assert np.array_equal(fused.play_many(tree, gate, [3, 4]), fresh)
    fused.play_many(tree, gate, [3, 4], np.full((N_STATES, N_KEYS), -5.0))
    assert np.array_equal(fused.play_many(tree, GateConfig(), [3, 4]), fresh)


def test_every_form_of_a_tree_scores_the_same():
    """A tree given as its string, its codes as a list, a tuple or ``bytes`` (what evolution sends), or compiled,
    is the same evaluation (each form is its own cache key)."""
    from bt_gp.trees.nodes import compile_tree, parse

    config = Config(lam=0.3, env=EnvConfig(max_cycles=800))
    for tree in random_trees(4, seed=21):
        codes = parse(tree)
        forms = [tree, codes, tuple(codes), bytes(codes)]
        first = evaluate_tree(tree, config, 9)
        assert all(evaluate_tree(form, config, 9) == first for form in forms[1:]), tree
        fused = FusedEvaluator(config.env.spec())
        rows = [fused.play_many(form, config.gate(), [4, 5]).tolist() for form in [*forms, compile_tree(tree)]]
        assert all(r == rows[0] for r in rows[1:]), tree


def test_a_malformed_compiled_tree_is_refused():
    import numpy as np

    from bt_gp.trees.nodes import compile_tree

    fused = FusedEvaluator(EpisodeSpec(max_cycles=200))
    good = compile_tree("Selector2(ACE, MTCA)")
    readonly = good.copy()
    readonly.flags.writeable = False
    for bad, message in [
        (good.astype(np.int32), "int64 array of shape"),
        (good[:5], "int64 array of shape"),
        (np.zeros((6, 0), dtype=np.int64), "int64 array of shape"),
        (np.asfortranarray(good), "C-contiguous"),
        (readonly, "writable"),
    ]:
        with pytest.raises(ValueError, match=message):
            fused.play_many(bad, GateConfig(), [1])
    assert fused.play_many(good, GateConfig(), [1]).shape == (1, R_FIELDS)


def test_one_evaluator_switching_gates_plays_each_gate_as_a_fresh_one():
    """An evaluator compiles its kernel's entry point for the argument types of each gate it is given; switching
    between tabular and learned gates (whose arguments differ) must give each gate's own numbers."""
    import numpy as np

    tree = "Selector3(Sequence2(CFE, ACE), MTCA, ACB)"
    spec = EpisodeSpec(max_cycles=600)
    gates = [GateConfig(), GateConfig(kind="dqn"), GateConfig(enabled=False), GateConfig(kind="actor_critic")]
    shared = FusedEvaluator(spec)
    for gate in gates + gates[::-1]:
        alone = FusedEvaluator(spec).play_many(tree, gate, [7, 8, 9])
        assert np.array_equal(shared.play_many(tree, gate, [7, 8, 9]), alone), gate.kind
