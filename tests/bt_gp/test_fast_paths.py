"""The compiled fast paths give the recorded numbers: recorded evaluations (``tests/data/golden_evaluations.json``)
float for float, the one-pass gate context against the observation's feature route, and k episodes in one compiled
call against one env-API episode each."""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bt_gp
from bt_gp import Config, EnvConfig, GateConfig, evaluate_tree, heldout_evaluations
from bt_gp.evaluation.fused import FusedEvaluator, episode_result
from bt_gp.evaluation.seeds import derive_seed, heldout_seed
from bt_gp.evaluation.shim import BTController, make_env
from bt_gp.gate import N_CONTEXT, context_from_features, unit_context
from microrts_env import EpisodeSpec, Game, Scenario, UnitSpec
from microrts_env.engine import layout as L
from microrts_env.envs import observations, rewards
from tests.helpers import result_fields
from tests.microrts_env.test_properties import scenarios

GOLDEN = Path(__file__).parents[1] / "data" / "golden_evaluations.json"
# the configurations the recorded evaluations were made with (by name, as the file records them)
GOLDEN_CONFIGS = {
    "gp_only": Config(lam=0.0, rl=GateConfig(enabled=False)),
    "gp_rl": Config(lam=0.3),
    "gp_rl_decider_k3_carry": Config(lam=0.3, episodes=3, rl=GateConfig(credit="decider", carry_q=True)),
    "gp_rl_per_tick_k2": Config(lam=0.3, episodes=2, total_reward="per_tick"),
    "v3_random_start_hold": Config(
        lam=0.3, episodes=2, env=EnvConfig(utt=3, random_start=True, opponent="hold", max_cycles=800)
    ),
    "walls_focus_fog": Config(
        lam=0.3, env=EnvConfig(scenario="walls", opponent="focus", partial_obs=True, max_cycles=1500)
    ),
    "heavies_near_gp": Config(
        lam=0.0, episodes=3, rl=GateConfig(enabled=False), env=EnvConfig(scenario="heavies_near")
    ),
}


def _plain(x: object) -> object:
    return json.loads(json.dumps(x))


def test_evaluations_equal_the_recorded_ones_float_for_float():
    """84 evaluations and 14 four-episode held-out re-plays (random and evolved trees; GP-only, GP+RL, other credit
    readings, k episodes with a carried table, per-tick totals, v3 damage with random starts, fog on walls against
    focus fire, heavies_near) recorded in ``tests/data/golden_evaluations.json``: every field is equal, float for
    float."""
    golden = json.loads(GOLDEN.read_text())
    trees = golden["trees"]
    for e in golden["evaluations"]:
        e = dict(e)
        config, tree = GOLDEN_CONFIGS[e.pop("config")], trees[e.pop("tree")]
        assert _plain(evaluate_tree(tree, config, e["seed"]).to_dict()) == e
    for h in golden["heldout"]:
        got = heldout_evaluations(trees[h["tree"]], GOLDEN_CONFIGS[h["config"]], h["run_seed"], episodes=4)
        assert _plain([x.to_dict() for x in got]) == h["episodes"]
    assert len(golden["evaluations"]) == 84 and len(golden["heldout"]) == 14


@settings(max_examples=80, deadline=None)
@given(scenarios(), st.sampled_from(L.SCRIPTED_POLICIES), st.integers(0, 60), st.booleans(), st.integers(0, 2**31 - 1))
def test_unit_context_equals_the_feature_route(scenario, p1, cycles, fog, seed):
    """After a random stretch of a random game (walls, buildings, busy, damaged and dead units; fog on or off),
    every unit's one-pass context equals ``context_from_features`` of its observation's feature vector."""
    game = Game(scenario, "rush", p1, max_cycles=cycles, seed=seed, fog=fog)
    s = game.state
    while not game.done:
        game.give_orders()
        game.cycle()
    feat = np.zeros(observations.N_FEATURES, dtype=np.float32)
    expected = np.zeros(N_CONTEXT, dtype=np.int64)
    got = np.zeros(N_CONTEXT, dtype=np.int64)
    w, h = scenario.width, scenario.height
    for u in range(len(scenario.units)):
        observations.unit_features(s.arrays, u, w, h, 4, 2, 3000, feat)
        context_from_features(feat, w, h, expected)
        unit_context(s.arrays, u, got)
        assert got.tolist() == expected.tolist(), (u, s.units[u].tolist())


def test_hp_buckets_at_the_thresholds():
    """Hand-worked: a Heavy (full hp 8 in the v2 table) at 2 hp is below 0.33 (0.25), 3 hp is not (0.375, bucket
    1), 5 hp is below 0.66 (0.625, bucket 1), 6 hp is bucket 2 (0.75); the bucket is the state's top digit."""

    for hp, bucket in ((2, 0), (3, 1), (5, 1), (6, 2)):
        scenario = Scenario(8, 8, (UnitSpec(0, "Heavy", 0, 0, hp=hp), UnitSpec(1, "Light", 7, 7)), (), 2, 1)
        s = Game(scenario, "idle", "idle").state
        ctx = np.zeros(N_CONTEXT, dtype=np.int64)
        unit_context(s.arrays, 0, ctx)
        assert ctx[0] // 24 == bucket, hp  # state = (((b_hp * 2 + detected) * 2 + in_range) * 3 + b_ally) * 2 + b


def _random_trees(n: int, seed: int) -> list[str]:
    random.seed(seed)
    return [str(ind) for ind in bt_gp.toolbox().population(n)]


@pytest.mark.parametrize(
    "env",
    [
        {},
        {"scenario": "walls", "opponent": "focus", "partial_obs": True, "max_cycles": 1200},
        {"utt": 3, "random_start": True, "max_cycles": 800},
    ],
    ids=["default", "walls-focus-fog", "v3-random-start"],
)
@pytest.mark.parametrize("carry_q", [False, True])
def test_k_episodes_in_one_call_equal_env_api_episodes(env, carry_q):
    """``play_many`` over five seeds equals five env-API episodes of ``BTController`` (the Q-table zeroed before
    each, or carried from one to the next), and leaves the table the last one ended with."""
    spec = EnvConfig(**env).spec()
    fused = FusedEvaluator(spec)
    gate = GateConfig(epsilon=0.2, carry_q=carry_q)
    seeds = [derive_seed(3, k) for k in range(5)]
    for tree in _random_trees(4, seed=len(env)):
        rows = fused.play_many(tree, gate, seeds, carry_q=carry_q)
        controller, api_env = BTController(tree, gate), make_env(spec)
        for k, seed in enumerate(seeds):
            a = controller.play(api_env, seed)  # a new controller starts from zeros; carry_q keeps its table
            b = episode_result(rows[k])
            assert result_fields(b) == result_fields(a)
        assert (fused.q == controller.q).all()


def test_heldout_episodes_in_one_call_equal_one_evaluation_each():
    """``heldout_evaluations`` plays all its episodes in one call; episode k is exactly the public one-episode
    ``evaluate_tree(tree, config, heldout_seed(run_seed, k))``."""
    config = Config(lam=0.3, env=EnvConfig(max_cycles=1000))
    for tree in _random_trees(3, seed=4):
        got = heldout_evaluations(tree, config, 11, episodes=6)
        assert got == [evaluate_tree(tree, config, heldout_seed(11, k)) for k in range(6)]


def test_both_paths_write_the_same_log_text():
    """An evaluation's logged form (``to_dict`` as JSON, what generations.jsonl holds) is the same text on the fused
    path and through the env API, one episode or several (lengths are floats on both)."""
    for tree in _random_trees(3, seed=9):
        for episodes in (1, 2):
            c = Config(lam=0.3, episodes=episodes, env=EnvConfig(max_cycles=600))
            fused, api = (json.dumps(evaluate_tree(tree, c.replace(fused=f), 4).to_dict()) for f in (True, False))
            assert fused == api


def test_play_many_of_no_seeds_is_empty():
    fused = FusedEvaluator(EpisodeSpec())
    assert fused.play_many("ACE", GateConfig(), []).shape == (0, 4 + rewards.N_COMPONENTS + 1)


@settings(max_examples=60, deadline=None)
@given(scenarios(), st.sampled_from(L.SCRIPTED_POLICIES), st.integers(0, 2**31 - 1))
def test_still_ticks_are_tick_rewards_and_moves_are_counted(scenario, p1, seed):
    """In random games: a cycle counts a move (``G_N_MOVES``) exactly when some unit's cell changed; and after every
    cycle that moved and hit nobody, ``still_tick_rewards`` on the previous tick's components gives exactly what
    ``tick_rewards`` computes from scratch."""
    game = Game(scenario, "rush", p1, max_cycles=150, seed=seed)
    s = game.state
    n = len(scenario.units)
    weights = np.array([rewards.DEFAULT_REWARD_WEIGHTS[k] for k in rewards.COMPONENT_NAMES])
    hp, waiting = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    comps = np.zeros((n, rewards.N_COMPONENTS))
    still = 0
    fresh = False  # comps holds a tick of the current positions (none before the first)
    while not game.done:
        game.give_orders()
        cells = s.units[:, [L.U_X, L.U_Y]].copy()
        rewards.snapshot_tick(s.arrays, hp, waiting)
        game.cycle()
        moved = bool((s.units[:, [L.U_X, L.U_Y]] != cells).any())
        assert moved == (s.glob[L.G_N_MOVES] > 0)
        if fresh and not moved and s.glob[L.G_N_EVENTS] == 0:
            kept = comps.copy()
            rewards.still_tick_rewards(s.arrays, hp, waiting, 0, weights, kept)
            rewards.tick_rewards(s.arrays, hp, waiting, 0, weights, comps)
            assert kept.tobytes() == comps.tobytes()  # bit for bit, signed zeros included
            still += 1
        else:
            rewards.tick_rewards(s.arrays, hp, waiting, 0, weights, comps)
        fresh = True
    assert still > 0 or s.time < 150
