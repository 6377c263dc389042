"""Two BTs against each other (bt_gp.evaluation.pair, pair_fitness) and the coevolution loop (bt_gp.runs.coevolution):
the fused path equals the env path on random tree pairs, a Red tree that always attacks the closest enemy plays
exactly the scripted rush, each side is scored from its own side, and a run is the same on every backend and
after an interruption."""

from __future__ import annotations

import dataclasses
import json
import random

import pytest

import bt_gp
import microrts_env
from bt_gp import Config, GateConfig, evaluate_tree
from bt_gp.evaluation.fused import episode_result
from bt_gp.evaluation.pair import FusedPairEvaluator, make_pair_env, pair_spec, play_pair
from bt_gp.evaluation.pair_fitness import evaluate_against, evaluate_pair
from bt_gp.evaluation.seeds import derive_seed
from bt_gp.evaluation.shim import BTController, _Memory
from bt_gp.runs.coevolution import run
from microrts_env import EpisodeSpec
from tests.helpers import read_jsonl, result_fields

PAIR_ENVS = {
    "default": {"max_cycles": 1200},
    "heavies_near": {"scenario": "heavies_near", "max_cycles": 800},
    "v3-random-start": {"utt": 3, "random_start": True, "max_cycles": 600},
}
GATES = {"gp": GateConfig(enabled=False), "gprl": GateConfig(), "gprl-explore": GateConfig(epsilon=0.3)}


def random_trees(n: int, seed: int) -> list[str]:
    random.seed(seed)
    return [str(ind) for ind in bt_gp.toolbox().population(n)]


@pytest.mark.parametrize("env_name", list(PAIR_ENVS))
@pytest.mark.parametrize("gate", list(GATES))
def test_fused_pair_equals_env_api_on_random_tree_pairs(env_name, gate):
    spec = EpisodeSpec(red="agents", **PAIR_ENVS[env_name])
    env, fused = make_pair_env(spec), FusedPairEvaluator(spec)
    trees = random_trees(9, seed=len(env_name) + len(gate))
    for i in range(8):
        blue, red = trees[i], trees[i + 1]
        want = play_pair(env, BTController(blue, GATES[gate]), BTController(red, GATES[gate]), 500 + i)
        rows = fused.play_many(blue, red, GATES[gate], [500 + i])
        for side in range(2):
            assert result_fields(episode_result(rows[0, side])) == result_fields(want[side]), (side, blue, red)


SIDE_GATES = {
    "blue-on-red-off": (GateConfig(), GateConfig(enabled=False)),
    "blue-off-red-on": (GateConfig(enabled=False), GateConfig(epsilon=0.3)),
    "tabular-patience": (GateConfig(epsilon=0.2), GateConfig(kind="patience")),
}


@pytest.mark.parametrize("gates", list(SIDE_GATES))
def test_fused_pair_equals_env_api_with_a_gate_per_side(gates):
    blue_gate, red_gate = SIDE_GATES[gates]
    spec = EpisodeSpec(red="agents", max_cycles=900)
    env, fused = make_pair_env(spec), FusedPairEvaluator(spec)
    trees = random_trees(7, seed=len(gates))
    for i in range(6):
        blue, red = trees[i], trees[i + 1]
        want = play_pair(env, BTController(blue, blue_gate), BTController(red, red_gate), 40 + i)
        rows = fused.play_many(blue, red, blue_gate, [40 + i], red_gate)
        for side in range(2):
            assert result_fields(episode_result(rows[0, side])) == result_fields(want[side]), (side, blue, red)
        # the side gates are kept apart: swapping them back and forth gives the first numbers again
        fused.play_many(blue, red, red_gate, [40 + i], blue_gate)
        assert (fused.play_many(blue, red, blue_gate, [40 + i], red_gate) == rows).all()


@pytest.mark.parametrize("fused", [True, False], ids=["fused", "env"])
def test_a_gate_off_red_plays_as_with_the_gate_off_against_a_gated_blue(fused):
    """Red's ``ACE`` with its own gate off is the scripted rush (as above), while Blue's tree keeps its gate on:
    Blue's scores are exactly its one-team scores with the gate on against the rush (the gate draws from Blue's
    stream ``[seed, 1]`` in both), and Red's Evaluation uses Red's own lambda."""
    blue_config = Config.from_dict({"lam": 0.3, "fused": fused, "episodes": 2, "env": {"max_cycles": 600}})
    red_config = Config.from_dict({"lam": 0.7, "fused": fused, "rl": {"enabled": False}, "env": {"max_cycles": 600}})
    for tree in random_trees(4, seed=11):
        scripted = evaluate_tree(tree, blue_config, 6)
        blue, red = evaluate_pair(tree, "ACE", blue_config, 6, red_config)
        assert (blue.f_base, blue.total_reward, blue.fitness, blue.wins) == (
            scripted.f_base,
            scripted.total_reward,
            scripted.fitness,
            scripted.wins,
        )
        assert red.f_base == -blue.f_base and red.fitness == pytest.approx(red.f_base + 0.7 * red.total_reward)
        # red_config = config is the default
        assert evaluate_pair(tree, "ACE", blue_config, 6, blue_config) == evaluate_pair(tree, "ACE", blue_config, 6)


def test_a_red_config_of_another_episode_is_refused():
    blue_config = Config.from_dict({"env": {"max_cycles": 600}})
    red_config = Config.from_dict({"env": {"scenario": "heavies_near", "max_cycles": 600}})
    with pytest.raises(ValueError, match=r"another two-team episode than Blue.s .*scenario"):
        evaluate_pair("ACE", "ACE", blue_config, 1, red_config)
    # the scripted opponent has no role in the two-team episode: a rush-trained config plays a coevolved one
    evaluate_pair(
        "ACE", "ACE", blue_config, 1, blue_config.replace(env=dataclasses.replace(blue_config.env, opponent="hold"))
    )


def test_several_fused_pair_episodes_in_one_call_equal_one_by_one():
    spec = EpisodeSpec(red="agents", max_cycles=600)
    fused = FusedPairEvaluator(spec)
    blue, red = random_trees(2, seed=8)
    many = fused.play_many(blue, red, GateConfig(), [1, 2, 3])
    for k, seed in enumerate([1, 2, 3]):
        assert (fused.play_many(blue, red, GateConfig(), [seed])[0] == many[k]).all()


@pytest.mark.parametrize("fused", [True, False], ids=["fused", "env"])
@pytest.mark.parametrize("scenario", ["default", "heavies_near"])
def test_a_red_tree_that_always_attacks_the_closest_enemy_plays_the_scripted_rush(fused, scenario):
    """ACE with the gate off is the rush policy when the enemy has no building (Blue has none here): Blue's scores
    against Red's tree ``ACE`` are exactly its scores against the scripted ``rush`` of the one-team env."""
    config = Config.from_dict(
        {"lam": 0.3, "fused": fused, "rl": {"enabled": False}, "env": {"scenario": scenario, "max_cycles": 600}}
    )
    for tree in random_trees(6, seed=4):
        scripted = evaluate_tree(tree, config, 5)
        blue, red = evaluate_pair(tree, "ACE", config, 5)
        assert (blue.f_base, blue.total_reward, blue.length, blue.wins) == (
            scripted.f_base,
            scripted.total_reward,
            scripted.length,
            scripted.wins,
        )
        assert red.f_base == -blue.f_base


def test_each_side_is_scored_from_its_own_side_from_the_env_infos():
    """Red's F_base is Blue's negated, each side's total reward is the sum of its own agents' rewards as the
    two-team env reports them, and the fitness is F_base + lam * that."""
    config = Config.from_dict({"lam": 0.5, "env": {"max_cycles": 500}})
    blue_tree, red_tree = "Selector2(Sequence2(CFE, ACE), MTCA)", "Selector2(ACE, IDLE)"
    blue, red = evaluate_pair(blue_tree, red_tree, config, 9)
    assert red.f_base == -blue.f_base and blue.length == red.length
    assert blue.fitness == pytest.approx(blue.f_base + 0.5 * blue.total_reward)
    assert red.fitness == pytest.approx(red.f_base + 0.5 * red.total_reward)
    # the same episode through the env API, each team's rewards summed by hand from env.step
    env = microrts_env.parallel_env(red="agents", max_cycles=500)
    seed = derive_seed(9, 0)
    totals = {"blue": 0.0, "red": 0.0}
    controllers = {"blue": BTController(blue_tree, config.rl), "red": BTController(red_tree, config.rl)}
    rngs = {"blue": controllers["blue"].begin(seed, stream=1), "red": controllers["red"].begin(seed, stream=2)}
    obs, _ = env.reset(seed=seed)
    memories = {
        side: _Memory(False, 16, 16, dict.fromkeys([a for a in env.possible_agents if a.startswith(side)], 0))
        for side in totals
    }
    infos = {}
    while env.agents:
        actions = {}
        for side in ("blue", "red"):
            live = [x for x in env.agents if x.startswith(side)]
            actions.update(controllers[side]._tick_agents(env, obs, rngs[side], memories[side], None, live))
        obs, rewards, terminations, _, infos = env.step(actions)
        for agent, r in rewards.items():
            totals[agent.split("_")[0]] += r
        for side in ("blue", "red"):
            mine = {x: r for x, r in rewards.items() if x.startswith(side)}
            controllers[side]._learn_step(env, obs, mine, terminations, rngs[side], memories[side])
    hp, damage = next(iter(infos.values()))["game_hp"], next(iter(infos.values()))["game_damage_dealt"]
    assert blue.f_base == (hp[0] - hp[1]) + (damage[0] - damage[1])
    assert blue.total_reward == pytest.approx(totals["blue"]) and red.total_reward == pytest.approx(totals["red"])


def test_evaluate_against_is_the_mean_over_its_opponents():
    config = Config.from_dict({"lam": 0.3, "episodes": 2, "env": {"max_cycles": 400}})
    tree, opponents = "Selector2(ACE, MTCA)", random_trees(3, seed=2)
    ev = evaluate_against(tree, 1, opponents, config, 77)
    scores = [evaluate_pair(o, tree, config, derive_seed(77, j))[1] for j, o in enumerate(opponents)]
    assert ev.fitness == pytest.approx(sum(s.fitness for s in scores) / 3)
    assert ev.f_base == pytest.approx(sum(s.f_base for s in scores) / 3) and ev.seed == 77


@pytest.mark.parametrize(
    "over, message",
    [
        ({"rl": {"inherit_q": True}}, "rl.inherit_q is not available"),
        ({"rl": {"carry_q": True}}, "rl.carry_q is not available"),
        ({"env": {"partial_obs": True}}, "no partial observability"),
        ({"primitives": "fullgame"}, "tactical two-team env only"),
        ({"rl": {"kind": "dqn"}}, "fused = false"),
    ],
)
def test_pairs_refuse_settings_they_cannot_play(over, message):
    with pytest.raises(ValueError, match=message):
        evaluate_pair("ACE", "ACE", Config.from_dict(over), 1)


def test_the_coevolution_keys_are_checked():
    with pytest.raises(bt_gp.ConfigError, match=r"coevolution\.opponents must be >= 1"):
        Config.from_dict({"coevolution": {"opponents": 0}})
    with pytest.raises(bt_gp.ConfigError, match="unknown config key"):
        Config.from_dict({"coevolution": {"k": 2}})
    assert pair_spec(Config().env.spec()).two_teams


SMALL = {
    "population": 6,
    "generations": 4,
    "elites": 1,
    "seed": 2,
    "checkpoint_every": 2,
    "backend": "serial",
    "env": {"max_cycles": 300},
    "coevolution": {"opponents": 3, "hall_of_fame": 2},
}


def small(**over) -> Config:
    return Config.from_dict({**json.loads(json.dumps(SMALL)), **over})


def rows(path):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_jsonl(path / "generations.jsonl")]


def test_a_run_logs_one_row_per_generation_and_side_and_its_halls_of_fame(tmp_path):
    cfg = small()
    result = run(cfg, tmp_path / "r")
    log = rows(tmp_path / "r")
    assert [(r["gen"], r["side"]) for r in log] == [(g, s) for g in range(5) for s in ("blue", "red")]
    assert all(r["evaluations"] == 6 * (r["gen"] + 1) and r["episodes"] == 3 * r["evaluations"] for r in log)
    checkpoint = json.loads((tmp_path / "r" / "checkpoint.json").read_text())
    for s, side in enumerate(checkpoint["sides"]):
        bests = [r["best_tree"] for r in log if r["side"] == side["side"]]
        assert side["hall_of_fame"] == bests[-2:] == result.sides[s].hall_of_fame
    best = json.loads((tmp_path / "r" / "best.json").read_text())
    assert best["tree"] == log[-2]["best_tree"] and best["red"]["tree"] == log[-1]["best_tree"]
    # the logged best fitness is what evaluate_against gives for the documented opponents and seed
    fits = result.sides[0].fits
    assert result.sides[0].best.evaluation["seed"] == derive_seed(cfg.seed, 4, 0, fits.index(max(fits)))


def _backends() -> list[str]:
    try:
        import ray  # noqa: F401
    except ImportError:
        return ["process"]
    return ["process", "ray"]


def test_backends_and_resume_give_the_same_run(tmp_path):
    cfg = small()
    run(cfg, tmp_path / "serial")
    for backend in _backends():
        run(small(backend=backend, workers=2), tmp_path / backend)
        assert rows(tmp_path / backend) == rows(tmp_path / "serial"), backend

    def stop_at_1(row, total):
        if row["gen"] == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(cfg, tmp_path / "cut", progress=stop_at_1)
    assert json.loads((tmp_path / "cut" / "checkpoint.json").read_text())["generation"] == 1
    run(cfg, tmp_path / "cut", resume=True)
    assert rows(tmp_path / "cut") == rows(tmp_path / "serial")
    for name in ("best.json",):
        assert (tmp_path / "cut" / name).read_text() == (tmp_path / "serial" / name).read_text()
