"""The Baldwinian shim, fitness, the evolution loop, backends, checkpoints and resume, and config errors."""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
import re
import signal
import subprocess
import tomllib

import numpy as np
import pytest

import bt_gp
import microrts_env
from bt_gp import BTController, Config, ConfigError, EnvConfig, GateConfig, evaluate_tree, heldout_evaluations
from bt_gp.runs.evolution import run
from tests.helpers import DATA, read_jsonl, start_command, wait_for_lines

SMALL = {
    "population": 8,
    "generations": 4,
    "elites": 2,
    "seed": 3,
    "checkpoint_every": 2,
    "backend": "serial",
    "env": {"max_cycles": 400},
}


def small(**over) -> Config:
    d = json.loads(json.dumps(SMALL))
    for k, v in over.items():
        d[k] = v
    return Config.from_dict(d)


def rows(path):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_jsonl(path / "generations.jsonl")]


def test_rush_equivalent_tree_scores_the_reference_f_base():
    """Selector2(ACE, ACB) with the gate off plays exactly the reference rush (trace s0): F_base = (2-0)+(26-3)."""
    s = read_jsonl(DATA / "s0_paper_default_utt1.jsonl")[-1]
    ev = evaluate_tree("Selector2(ACE, ACB)", Config(lam=0.0, rl=GateConfig(enabled=False)), seed=1)
    assert ev.f_base == (s["hp"][0] - s["hp"][1]) + (s["damage_dealt"][0] - s["damage_dealt"][1]) == 25
    assert ev.length == s["cycles"] and ev.wins == 1.0 and ev.fitness == 25


def test_fitness_is_f_base_plus_lambda_total_reward_from_env_infos():
    tree = "Selector2(Sequence2(CFE, ACE), Selector2(ACB, MTCA))"
    ev = evaluate_tree(tree, Config(lam=0.3), seed=5)
    assert ev.fitness == pytest.approx(ev.f_base + 0.3 * ev.total_reward)
    assert ev.total_reward == pytest.approx(sum(ev.components.values()))
    # recompute totalReward and F_base from the env API alone, replaying the same gated controller
    env = microrts_env.parallel_env()
    controller = BTController(tree, GateConfig())
    from bt_gp.evaluation.seeds import derive_seed

    r = controller.play(env, derive_seed(5, 0))
    assert (r.f_base, r.total_reward) == (ev.f_base, ev.total_reward)


def test_q_table_is_zero_at_each_episode_start():
    env = microrts_env.parallel_env()
    c = BTController("Selector2(Sequence2(CFE, ACE), Selector2(ACB, MTCA))", GateConfig())
    first = c.play(env, seed=9)
    assert np.abs(c.q).sum() > 0  # something was learned during the episode
    again = c.play(env, seed=9)  # starts from zero again: the same episode
    assert (again.f_base, again.total_reward) == (first.f_base, first.total_reward)
    carried = BTController(c.tree, GateConfig(carry_q=True))
    carried.play(env, seed=9)
    learned = carried.q.copy()
    kept = carried.play(env, seed=9)  # carry_q: the second episode continues the table
    started = c.play(env, seed=9, q0=learned)
    assert (kept.f_base, kept.total_reward, kept.length) == (started.f_base, started.total_reward, started.length)
    assert (carried.q == c.q).all()
    fresh = carried.play(env, seed=9, carry_q=False)
    assert (fresh.f_base, fresh.total_reward) == (first.f_base, first.total_reward)


def test_gp_only_and_gp_rl_differ_only_through_the_gate():
    tree = "Selector2(Sequence2(CFE, ACE), Selector2(ACB, MTCA))"
    gp_only = evaluate_tree(tree, Config(lam=0.0, rl=GateConfig(enabled=False)), seed=2)
    assert gp_only.fitness == gp_only.f_base
    other = evaluate_tree(tree, Config(lam=0.0, rl=GateConfig(enabled=False)), seed=99)
    assert dataclasses.replace(other, seed=2) == gp_only  # nothing random without the gate (v1, CANCEL_BOTH)


def test_evolution_improves_on_the_initial_best(tmp_path):
    result = run(small(generations=8, population=12), tmp_path / "r")
    log = rows(tmp_path / "r")
    assert len(log) == 9 and log[0]["gen"] == 0
    assert max(r["best_fitness"] for r in log) > log[0]["best_fitness"]
    best = json.loads((tmp_path / "r" / "best.json").read_text())
    assert best["tree"] == str(result.best) and best["fitness"] == max(r["best_fitness"] for r in log)
    assert (tmp_path / "r" / "generations.csv").read_text().count("\n") == 10
    assert Config.from_toml(tmp_path / "r" / "config.toml") == small(generations=8, population=12)


def test_log_rows_have_the_documented_keys(tmp_path):
    run(small(generations=1), tmp_path / "r")
    keys = {
        "gen",
        "best_fitness",
        "mean_fitness",
        "std_fitness",
        "min_fitness",
        "best_f_base",
        "mean_f_base",
        "mean_total_reward",
        "best_total_reward",
        "mean_size",
        "max_size",
        "mean_height",
        "evaluations",
        "wall_s",
        "best_tree",
    }
    for r in read_jsonl(tmp_path / "r" / "generations.jsonl"):
        assert keys <= set(r)


def _backends():
    out = ["serial", "process"]
    try:
        import ray  # noqa: F401

        out.append("ray")
    except ImportError:
        pass
    return out


def test_backends_give_identical_logs(tmp_path):
    logs = {}
    for b in _backends():
        run(small(backend=b, workers=2), tmp_path / b)
        logs[b] = rows(tmp_path / b)
    first = logs["serial"]
    for b, log in logs.items():
        assert log == first, f"backend {b} differs from serial"


def test_interrupt_and_resume_equals_uninterrupted(tmp_path):
    cfg = small(generations=5)
    run(cfg, tmp_path / "full")

    def stop_at_3(row, total):
        if row["gen"] == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(cfg, tmp_path / "cut", progress=stop_at_3)
    assert json.loads((tmp_path / "cut" / "checkpoint.json").read_text())["generation"] == 3
    run(cfg, tmp_path / "cut", resume=True)
    assert rows(tmp_path / "cut") == rows(tmp_path / "full")
    a = json.loads((tmp_path / "cut" / "best.json").read_text())
    b = json.loads((tmp_path / "full" / "best.json").read_text())
    assert a == b


def test_hard_kill_and_cli_resume_equals_uninterrupted(tmp_path, run_command):
    """SIGKILL the CLI mid-run (no handler runs), resume from the last periodic checkpoint."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(small(generations=6, checkpoint_every=1).to_toml())
    evolve = ["evolve", "--config", cfg, "--no-progress"]
    run_command("experiments", *evolve, "--out", tmp_path / "full", check=True)
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    proc = start_command("experiments", *evolve, "--out", tmp_path / "cut", **quiet)
    wait_for_lines(tmp_path / "cut" / "generations.jsonl", lines=3)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    r = run_command("experiments", "evolve", "--resume", tmp_path / "cut", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert rows(tmp_path / "cut") == rows(tmp_path / "full")


def test_sigint_on_the_cli_checkpoints(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text(small(generations=40, checkpoint_every=100).to_toml())
    evolve = ["evolve", "--config", cfg, "--out", tmp_path / "r", "--no-progress"]
    proc = start_command("experiments", *evolve, stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    log = tmp_path / "r" / "generations.jsonl"
    wait_for_lines(log, lines=2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "--resume" in err
    done = read_jsonl(log)[-1]["gen"]
    assert json.loads((tmp_path / "r" / "checkpoint.json").read_text())["generation"] == done


@pytest.mark.parametrize(
    "over,message",
    [
        ({"populaton": 10}, "unknown config key(s) populaton"),
        ({"population": -5}, "population must be >= 2"),
        ({"rl": {"epsilon": 1.5}}, "rl.epsilon must be in [0, 1]"),
        ({"rl": {"threshold": "median"}}, "rl.threshold must be one of"),
        ({"rl": {"eps": 0.1}}, "unknown config key(s) rl.eps"),
        ({"lam": "big"}, "lam must be float"),
        ({"crossover": 0.8, "mutation": 0.4}, "summing to <= 1"),
        ({"env": {"opponent": "kite"}}, "env.opponent: unknown opponent 'kite'"),
        ({"env": {"reward_weights": {"greed": 1}}}, "env.reward_weights: unknown reward component 'greed'"),
        ({"backend": "gpu"}, "backend must be serial, process or ray"),
    ],
)
def test_bad_configs_are_rejected(over, message):
    with pytest.raises(ConfigError) as e:
        Config.from_dict(over)
    assert message in str(e.value)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"lam": "x"}, "lam must be float, got 'x'"),
        ({"population": "10"}, "population must be int, got '10'"),
        ({"population": 10.0}, "population must be int, got 10.0"),
        ({"seed": True}, "seed must be int, got True"),
        ({"rl": {"alpha": 0.1}}, "rl must be GateConfig, got {'alpha': 0.1}"),
        ({"env": None}, "env must be EnvConfig, got None"),
        ({"lam": float("nan")}, "lam must be a finite number >= 0, got nan"),
    ],
)
def test_configs_built_in_python_are_type_checked(kwargs, message):
    with pytest.raises(ConfigError) as e:
        Config(**kwargs)
    assert str(e.value) == message


def test_a_gate_config_checks_itself_where_it_is_made():
    """``BTController(tree, gate)`` and ``FusedEvaluator`` take a ``GateConfig`` without a ``Config`` around it."""
    with pytest.raises(ConfigError, match=r"^rl\.alpha must be float, got '0\.1'$"):
        GateConfig(alpha="0.1")
    with pytest.raises(ConfigError, match=r"^rl.alpha must be in \[0, 1\], got 2.0; rl.credit must be one of"):
        GateConfig(alpha=2.0, credit="all")
    with pytest.raises(ConfigError, match=r"^rl\.kind must be one of"):
        GateConfig(kind="sarsa")
    with pytest.raises(ConfigError, match=r"^rl\.inherit_q = true needs the gate on"):
        dataclasses.replace(GateConfig(enabled=False), inherit_q=True)


def test_numpy_numbers_in_a_config_are_held_as_python_numbers_and_write_back_as_toml():
    """A lambda from ``np.linspace`` or a seed from ``np.arange`` is the plain number it stands for: the run's
    ``config.toml`` must read back (``repr(np.float64(0.3))`` is ``np.float64(0.3)``, not TOML)."""
    gate = GateConfig(alpha=np.float32(0.25), hidden=np.int64(8))
    config = Config(lam=np.float64(0.3), seed=np.int64(7), rl=gate)
    types = (type(config.lam), type(config.seed), type(config.rl.alpha), type(config.rl.hidden))
    assert types == (float, int, float, int)
    assert (config.lam, config.seed, config.rl.alpha, config.rl.hidden) == (0.3, 7, 0.25, 8)
    assert Config.from_dict(tomllib.loads(config.to_toml())) == config
    assert type(Config(lam=0).lam) is float  # an int for a float field, as from TOML


def test_evaluations_refuse_bad_seeds_and_episode_counts():
    for seed in (-1, "a", 1.5, True):
        with pytest.raises(ValueError, match=f"seed must be a non-negative integer, got {re.escape(repr(seed))}"):
            evaluate_tree("ACE", Config(), seed)
    assert evaluate_tree("ACE", Config(), np.int64(3)) == evaluate_tree("ACE", Config(), 3)
    with pytest.raises(ValueError, match="run_seed must be a non-negative integer, got -2"):
        heldout_evaluations("ACE", Config(), run_seed=-2, episodes=2)
    for episodes in (0, -1, 2.0):
        with pytest.raises(ValueError, match=f"episodes must be a positive integer, got {episodes!r}"):
            heldout_evaluations("ACE", Config(), run_seed=0, episodes=episodes)


def test_the_entry_points_refuse_a_config_that_is_not_one(tmp_path):
    message = r"^config must be a bt_gp.Config, got dict \(make one with Config\(...\), Config.from_dict"
    for call in (
        lambda: evaluate_tree("ACE", {"lam": 0.3}, 0),
        lambda: heldout_evaluations("ACE", {"lam": 0.3}, run_seed=0),
        lambda: bt_gp.toolbox({"lam": 0.3}),
        lambda: run({"lam": 0.3}, tmp_path / "run"),
    ):
        with pytest.raises(TypeError, match=message):
            call()
    assert not (tmp_path / "run").exists()


def test_cli_reports_bad_config_without_traceback(tmp_path, run_command):
    evolve = ["evolve", "--config", "experiments/configs/quick.toml", "--out", tmp_path / "x"]
    r = run_command("experiments", *evolve, "--set", "population=-1")
    assert r.returncode == 2 and "population must be >= 2" in r.stderr and "Traceback" not in r.stderr
    r = run_command("experiments", *evolve, "--set", "rl.alhpa=0.2")
    assert r.returncode == 2 and "rl.alhpa" in r.stderr


def test_toolbox_supports_a_plain_deap_loop():
    import random

    from deap import algorithms

    tb = bt_gp.toolbox(small())
    random.seed(0)
    pop = tb.population(6)
    for ind in pop:
        ind.fitness.values = tb.evaluate(ind)
    offspring = algorithms.varOr(pop, tb, 6, 0.6, 0.4)
    assert all(ind.height <= 6 for ind in offspring)
    assert len(tb.select(pop, 4)) == 4


def test_deap_example_script_runs(run_command):
    r = run_command("experiments.deap_example", "2", "8")
    assert r.returncode == 0, r.stderr
    assert "best F =" in r.stdout and "gen" in r.stdout


def test_per_tick_total_reward_option():
    tree = "Selector2(Sequence2(CFE, ACE), Selector2(ACB, MTCA))"
    summed = evaluate_tree(tree, Config(lam=0.3), seed=4)
    per_tick = evaluate_tree(tree, Config(lam=0.3, total_reward="per_tick"), seed=4)
    assert per_tick.total_reward == summed.total_reward  # the logged sum is the same episode's
    assert per_tick.fitness == pytest.approx(summed.f_base + 0.3 * summed.total_reward / summed.length)
    with pytest.raises(ConfigError, match="total_reward must be one of 'sum', 'per_tick', 'potential', got 'mean'"):
        Config(total_reward="mean")


@pytest.mark.parametrize("fused", [True, False])
def test_potential_total_reward_reading_by_hand(fused):
    """Default scenario, a tree that only moves towards the closest attacker (MTCA): after the first cycle the Heavy and
    the Ranged still stand on their start cells (3, 3) and (2, 2), 2 apart (spacing, 0.05 each) with the Ranged farther
    from the nearest Light than the Heavy (formation, 0.05 each), so Phi(first tick) = 0.2; Blue loses both units, and a
    dead unit scores neither term, so Phi(last tick) = 0. The potential reading replaces the spacing and formation sums
    by 0 - 0.2; every other term stays summed."""
    units = EnvConfig().spec().game_scenario.units
    heavy, ranged = units[0], units[1]
    assert [(u.type, u.x, u.y) for u in (heavy, ranged)] == [("Heavy", 3, 3), ("Ranged", 2, 2)]
    summed = evaluate_tree("MTCA", Config(lam=0.3, fused=fused), seed=3)
    potential = evaluate_tree("MTCA", Config(lam=0.3, total_reward="potential", fused=fused), seed=3)
    assert summed.wins == 0 and summed.f_base == -23.0 and summed.length == 213
    assert potential.total_reward == summed.total_reward and potential.components == summed.components
    state_sums = summed.components["spacing"] + summed.components["formation"]
    assert state_sums > 20  # what the summed reading pays for holding the pair together
    phi_first = 0.05 + 0.05 + 0.05 + 0.05
    assert potential.fitness == pytest.approx(summed.f_base + 0.3 * (summed.total_reward - state_sums - phi_first))


def test_deterministic_evaluations_are_cached_with_identical_results(tmp_path, monkeypatch):
    """GP-only on v1 without a random start: identical trees are not played again, one episode stands for all of
    an evaluation's, and the logs, best.json and checkpoint equal those of a run that plays everything."""
    cfg = small(generations=6, population=16, episodes=2, lam=0.0, rl={"enabled": False})
    assert cfg.deterministic() and not small().deterministic()  # small() has the gate on
    run(cfg, tmp_path / "cached")
    monkeypatch.setattr(microrts_env.EpisodeSpec, "deterministic", lambda self: False)
    monkeypatch.setattr(bt_gp.evaluation.fitness, "_DETERMINISTIC", {})
    assert not cfg.deterministic()
    run(cfg, tmp_path / "played")

    def results(path):
        return [{k: v for k, v in r.items() if k != "cache_hits"} for r in rows(path)]

    assert results(tmp_path / "cached") == results(tmp_path / "played")
    hits = [r["cache_hits"] for r in rows(tmp_path / "cached")]
    assert hits[0] >= 0 and sum(hits) > 0 and all(r["cache_hits"] == 0 for r in rows(tmp_path / "played"))
    assert all(h <= r["evaluations"] for h, r in zip(hits, rows(tmp_path / "cached"), strict=True))
    for name in ("best.json", "checkpoint.json"):
        a, b = (json.loads((tmp_path / d / name).read_text()) for d in ("cached", "played"))
        a.pop("wall_s", None), b.pop("wall_s", None)
        assert a == b, name


@pytest.mark.parametrize("change,random", [({}, False), ({"random_start": True}, True), ({"utt": 3}, True)])
def test_which_env_settings_are_deterministic(change, random):
    assert bt_gp.EnvConfig(**change).spec().deterministic() is not random


def test_toolbox_evaluate_plays_fresh_episodes_unless_given_a_seed():
    import random as pyrandom

    tb = bt_gp.toolbox(Config(lam=0.3, env=bt_gp.EnvConfig(max_cycles=300)))
    ind = tb.individual()
    pyrandom.seed(5)
    tb.evaluate(ind)
    first = ind.evaluation["seed"]
    tb.evaluate(ind)
    assert ind.evaluation["seed"] != first  # a fresh episode per call
    pyrandom.seed(5)
    tb.evaluate(ind)
    assert ind.evaluation["seed"] == first  # random.seed makes a script reproducible
    a = tb.evaluate(ind, seed=11)
    assert tb.evaluate(ind, seed=11) == a and ind.evaluation["seed"] == 11


@pytest.mark.parametrize("start", ["fork", "spawn"])
def test_toolbox_evaluate_runs_in_a_multiprocessing_pool(start):
    """DEAP's parallel pattern, ``toolbox.register("map", pool.map)``: the evaluator and the individuals pickle
    (under "spawn" the workers import bt_gp afresh and find the creator classes), a seeded evaluation scores the
    same as in the main process, and fresh ones differ between workers."""
    import random as pyrandom

    pyrandom.seed(3)
    tb = bt_gp.toolbox(Config(lam=0.3, env=bt_gp.EnvConfig(max_cycles=300, random_start=True)))
    pop = tb.population(6)
    here = [tb.evaluate(tb.clone(ind), seed=k) for k, ind in enumerate(pop)]
    with multiprocessing.get_context(start).Pool(2) as pool:
        there = pool.starmap(tb.evaluate, [(ind, k) for k, ind in enumerate(pop)])
        tb.register("map", pool.map)
        fresh = tb.map(tb.evaluate, [pop[0]] * 6)
    assert there == here
    assert len(set(fresh)) > 1  # fresh random starts, not one seed in every worker


def test_a_lamarckian_toolbox_refuses_to_evaluate_in_another_process():
    tb = bt_gp.toolbox(Config(rl=GateConfig(inherit_q=True), env=bt_gp.EnvConfig(max_cycles=100)))
    pop = tb.population(2)
    refused = r"^rl\.inherit_q: toolbox\.evaluate ran in another process than its toolbox"
    with multiprocessing.get_context("fork").Pool(1) as pool, pytest.raises(RuntimeError, match=refused):
        pool.map(tb.evaluate, pop)
    tb.evaluate(pop[0], seed=1)  # in the toolbox's own process it hands the table on
    assert len(pop[0].q_table) == bt_gp.GateConfig().n_weights()
