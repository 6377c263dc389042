"""Experiments: statistics on synthetic logs with known answers, figures, the campaign commands, replay."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps

from experiments.analysis.groups import find_baseline, group_runs, load_runs
from experiments.analysis.stats import (
    bootstrap_difference,
    bootstrap_relative_improvement,
    mann_whitney,
    mean_ci,
    pearson,
    rolling_std,
    slope,
    table4,
    vargha_delaney_a12,
    wilson,
)
from experiments.cli import parse_seeds
from experiments.commands.report import write_report
from experiments.runs import RunSpec, finished, run_all
from tests.helpers import confirm_heldout, needs_java, page_payload, start_long_campaign

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_slope_of_a_line_and_of_noise_free_quadratic():
    assert slope([1, 3, 5, 7]) == pytest.approx(2.0)
    assert slope([10, 10, 10]) == 0.0
    assert slope([0, 1, 4, 9], xs=[0, 1, 2, 3]) == pytest.approx(3.0)  # least squares: cov(x, x^2) / var(x)


def test_rolling_std_by_hand():
    rs = rolling_std([0, 0, 2, 2], window=2)
    assert rs.tolist() == [0.0, 1.0, 0.0]
    assert len(rolling_std([1, 2], window=20)) == 0


def test_pearson_known_values():
    assert pearson([1, 2, 3], [2, 4, 6]) == pytest.approx(1.0)
    assert pearson([1, 2, 3], [3, 2, 1]) == pytest.approx(-1.0)
    assert pearson([1, 2, 3, 4], [1, 3, 2, 4]) == pytest.approx(0.8)
    assert np.isnan(pearson([1, 1, 1], [1, 2, 3]))


def test_a12_known_values():
    assert vargha_delaney_a12([3, 4], [1, 2]) == 1.0
    assert vargha_delaney_a12([1, 2], [3, 4]) == 0.0
    assert vargha_delaney_a12([1, 2], [1, 2]) == 0.5
    assert vargha_delaney_a12([2, 3], [1, 3]) == pytest.approx((1 + 0 + 1 + 0.5) / 4)  # 2>1, 2<3, 3>1, 3=3


def test_mann_whitney_by_hand():
    u, p = mann_whitney([6, 7, 8, 9, 10], [1, 2, 3, 4, 5])
    assert u == 25.0  # every treated value exceeds every baseline value: U = n1 * n2
    assert p == pytest.approx(2 / 252)  # exact: 2 of the C(10, 5) = 252 rank splits are this extreme
    u, p = mann_whitney([1, 4], [2, 3])
    assert u == 2.0 and p == pytest.approx(1.0)


def test_mean_ci_and_bootstrap():
    m, lo, hi = mean_ci([1.0, 2.0, 3.0])
    half = sps.t.ppf(0.975, 2) * 1.0 / np.sqrt(3)
    assert (m, lo, hi) == pytest.approx((2.0, 2.0 - half, 2.0 + half))
    est, lo, hi = bootstrap_relative_improvement([12, 12, 12], [10, 10, 10])
    assert (est, lo, hi) == pytest.approx((0.2, 0.2, 0.2))
    est, lo, hi = bootstrap_relative_improvement([11, 12, 13], [9, 10, 11])
    assert est == pytest.approx(0.2) and lo < 0.2 < hi


def test_wilson_hand_worked():
    # Wilson (1927): centre (k + z^2/2) / (n + z^2), half-width z sqrt(k (n - k) / n + z^2 / 4) / (n + z^2)
    assert wilson(0, 100) == pytest.approx((0.0, 3.8414588 / 103.8414588), abs=1e-7)
    assert wilson(50, 100) == pytest.approx((0.4038315, 0.5961685), abs=1e-6)
    assert wilson(100, 100) == pytest.approx((1 - 3.8414588 / 103.8414588, 1.0), abs=1e-7)
    with pytest.raises(ValueError, match="n >= 1"):
        wilson(0, 0)
    with pytest.raises(ValueError, match="0 <= k <= n"):
        wilson(5, 4)


def _rows(best, mean_tr=None):
    return [
        {
            "gen": g,
            "best_fitness": b,
            "mean_fitness": b - 5,
            "std_fitness": 2.0,
            "mean_f_base": 10.0 + g,
            "best_f_base": b - 1,
            "mean_total_reward": (mean_tr or best)[g],
        }
        for g, b in enumerate(best)
    ]


def test_table4_on_a_synthetic_log():
    best = [0.5 * g for g in range(60)] + [29.5] * 40  # rises to 29.5 at generation 59, then flat
    t = table4(_rows(best))
    assert (t["peak"], t["final"], t["peak_gen"], t["f_base_at_peak"]) == (29.5, 29.5, 59, 69.0)
    assert t["slope_1_50"] == pytest.approx(0.5)
    assert t["mean"] == pytest.approx(np.mean(best)) and t["std"] == pytest.approx(np.std(best))
    assert t["corr_rl_best"] == pytest.approx(1.0) and t["mean_population_std"] == 2.0
    assert t["rolling_std_20"] == pytest.approx(rolling_std(best, 20).mean())
    assert (t["final_best_f_base"], t["peak_best_f_base"]) == (28.5, 28.5)


def _fake_run(path, lam, rl, seed, best, **settings):
    from bt_gp import Config

    path.mkdir(parents=True)
    cfg = Config.from_dict({"lam": lam, "seed": seed, "generations": len(best) - 1, "rl": {"enabled": rl}, **settings})
    (path / "config.toml").write_text(cfg.to_toml())
    rows = [
        dict(
            r,
            min_fitness=0,
            best_total_reward=0,
            mean_size=3,
            max_size=3,
            mean_height=1,
            evaluations=g,
            wall_s=0,
            best_tree="Selector2(ACE, ACB)",
        )
        for g, r in enumerate(_rows(best))
    ]
    (path / "generations.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    (path / "best.json").write_text(
        json.dumps(
            {
                "tree": "Selector2(ACE, ACB)",
                "fitness": max(best),
                "f_base": 1,
                "total_reward": 2,
                "generation": 1,
                "size": 3,
                "height": 1,
            }
        )
    )


def test_report_groups_seeds_and_compares_with_gp_only(tmp_path):
    for s in (1, 2, 3):
        _fake_run(tmp_path / f"gp_only_s{s}", 0.0, False, s, [10.0 + s] * 30)
        _fake_run(tmp_path / f"gp_rl_s{s}", 0.3, True, s, [12.0 + s] * 30)
    md = write_report([tmp_path], test_episodes=5, curve_points=3).read_text()
    stats = json.loads((tmp_path / "stats.json").read_text())
    assert set(stats["training"]["groups"]) == {"GP-only", "GP+RL (lambda=0.3)"}
    comp = stats["training"]["comparisons"]["GP+RL (lambda=0.3)"]
    assert comp["baseline"] == "GP-only"
    peak = comp["measures"]["peak"]
    assert peak["relative_change"] == pytest.approx(14 / 12 - 1) and peak["difference"] == pytest.approx(2.0)
    # peaks 13, 14, 15 vs 11, 12, 13: 8 of 9 pairs greater, one tie
    assert peak["A12"] == pytest.approx(8.5 / 9) and peak["U"] == 8.5
    # held-out: every run's final best is the rush, which (Java trace s1) wins in 314 cycles with F_base 25
    held = json.loads((tmp_path / "heldout.json").read_text())
    assert len(held) == 6 and {h["run"] for h in held} == {f"gp_{k}_s{s}" for k in ("only", "rl") for s in (1, 2, 3)}
    for h in held:
        assert {
            "run",
            "config",
            "seed",
            "tree",
            "episodes",
            "f_base_mean",
            "f_base_std",
            "fitness_mean",
            "win_rate",
        } <= set(h)
        assert (h["tree"], h["episodes"], h["f_base_mean"], h["f_base_std"], h["win_rate"]) == (
            "Selector2(ACE, ACB)",
            5,
            25.0,
            0.0,
            1.0,
        )
        assert [p["gen"] for p in h["curve"]] == [0, 9, 18, 27, 29]
    only = [h for h in held if h["config"] == "GP-only"]
    assert all(h["length_mean"] == 314 and h["fitness_mean"] == 25.0 for h in only)
    diff = stats["heldout"]["comparisons"]["GP+RL (lambda=0.3)"]["measures"]["f_base_mean"]
    assert (diff["difference"], diff["difference_ci95"]) == (0.0, [0.0, 0.0])
    assert "is not distinguishable from GP-only: held-out F_base 25.00 vs 25.00" in md
    assert "```mermaid" in md and "Selector2(ACE, ACB)" in md
    for name in ("fig2_best.png", "fig3_mean.png", "fig4_rl.png", "fig5_heldout_f_base.png"):
        assert (tmp_path / name).read_bytes()[:8] == PNG_MAGIC
    assert (tmp_path / "table4.md").read_text().count("| GP-only |") == 3
    assert len(load_runs([tmp_path])) == 6


def test_each_group_is_compared_with_the_gp_only_arm_of_its_own_protocol(tmp_path):
    _fake_run(tmp_path / "only_k1", 0.0, False, 1, [10.0] * 3)
    _fake_run(tmp_path / "only_k3", 0.0, False, 1, [11.0] * 3, episodes=3)
    _fake_run(tmp_path / "only_walls", 0.0, False, 1, [9.0] * 3, env={"scenario": "walls"})
    _fake_run(tmp_path / "rl_k3", 0.3, True, 1, [12.0] * 3, episodes=3)
    _fake_run(tmp_path / "rl_walls", 0.3, True, 1, [12.0] * 3, env={"scenario": "walls"})
    _fake_run(tmp_path / "rl_hold", 0.3, True, 1, [12.0] * 3, env={"opponent": "hold"})
    groups = group_runs(load_runs([tmp_path]))
    by_run = {rs[0].path.name: name for name, rs in groups.items()}
    assert find_baseline(by_run["rl_k3"], groups) == by_run["only_k3"]
    assert find_baseline(by_run["rl_walls"], groups) == by_run["only_walls"]
    assert find_baseline(by_run["rl_hold"], groups) is None  # no GP-only arm against hold
    assert find_baseline(by_run["only_k1"], groups) is None


def test_parse_seeds():
    assert parse_seeds("1..4") == [1, 2, 3, 4] and parse_seeds("2,5") == [2, 5] and parse_seeds("7") == [7]
    from bt_gp import ConfigError

    with pytest.raises(ConfigError, match="bad seed list"):
        parse_seeds("5..1")


def test_replicate_skips_finished_seeds(tmp_path, run_command):
    from bt_gp import Config

    cfg = {"population": 6, "generations": 2, "elites": 1, "backend": "serial", "env": {"max_cycles": 300}}
    specs = [RunSpec(f"s{s}", Config.from_dict(dict(cfg, seed=s)), tmp_path / f"r{s}") for s in (1, 2)]
    run_all(specs[:1], progress=False)
    assert finished(specs[0]) and not finished(specs[1])
    before = (tmp_path / "r1" / "generations.jsonl").stat().st_mtime_ns
    run_all(specs, progress=False)
    assert (tmp_path / "r1" / "generations.jsonl").stat().st_mtime_ns == before  # untouched
    assert finished(specs[1])
    replicate = ["replicate", "--config", tmp_path / "r1" / "config.toml", "--seeds", "1..2", "--out", tmp_path / "rep"]
    r = run_command("experiments", *replicate, "--no-progress")
    assert r.returncode == 0, r.stderr
    r2 = run_command("experiments", *replicate)
    assert r2.stderr.count("already finished, skipped") == 2


@pytest.mark.slow
def test_reproduce_quick_end_to_end_and_replay(tmp_path):
    out = tmp_path / "rq"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "experiments",
            "reproduce",
            "--quick",
            "--seeds",
            "2",
            "--out",
            str(out),
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert {p.name for p in out.iterdir()} >= {
        "gp_only_s1",
        "gp_rl_s2",
        "report.md",
        "table4.md",
        "stats.json",
        "heldout.json",
        "fig2_best.png",
        "fig3_mean.png",
        "fig4_rl.png",
        "fig5_heldout_f_base.png",
    }
    report = (out / "report.md").read_text()
    assert "GP-only" in report and "GP+RL (lambda=0.3)" in report and "## What evolution saw: Table 4" in report
    assert "On fresh episodes, GP+RL (lambda=0.3)" in report
    assert confirm_heldout(out / "heldout.json") == 4  # an independent re-play agrees with every held-out mean
    gif = tmp_path / "best.gif"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "experiments",
            "replay",
            str(out / "gp_rl_s1"),
            "--gif",
            str(gif),
            "--trace",
            str(tmp_path / "t.jsonl"),
            "--html",
            str(tmp_path / "r.html"),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert gif.read_bytes()[:6] == b"GIF89a"
    from PIL import Image

    assert Image.open(gif).n_frames > 5
    lines = [json.loads(x) for x in (tmp_path / "t.jsonl").read_text().splitlines()]
    best = json.loads((out / "gp_rl_s1" / "best.json").read_text())
    # the replay is exactly the logged evaluation's episode (quick.toml: one episode per evaluation)
    s = lines[-1]
    assert (s["hp"][0] - s["hp"][1]) + (s["damage_dealt"][0] - s["damage_dealt"][1]) == best["f_base"]
    page = page_payload((tmp_path / "r.html").read_text())  # the page shows that same episode
    assert page["fbase"][-1] == best["f_base"] and page["cycles"] == s["cycles"] and page["bt"]["tree"] == best["tree"]


@pytest.mark.slow
def test_bench_quick_prints_every_documented_figure():
    r = subprocess.run(
        [sys.executable, "-m", "experiments", "bench", "--quick"], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in r.stdout.splitlines()]
    names = {row["name"] for row in rows}
    assert names >= {
        "engine_games_per_s",
        "engine_cycles_per_s",
        "fullgame_engine_cycles_per_s",
        "env_steps_per_s",
        "eval_gp_api_per_s",
        "eval_gprl_api_per_s",
        "eval_gp_fused_per_s",
        "eval_gprl_fused_per_s",
        "generation_wall_s",
        "eval_gprl_evolved_cycles_per_s",
        "eval_gp_evolved_cycles_per_s",
        "engine_reference_games_per_s",
        "eval_dqn_evolved_cycles_per_s",
        "eval_dqn_vs_tabular",
        "eval_ac_evolved_cycles_per_s",
        "eval_ac_vs_tabular",
        "run_eval_share",
        "run_generations_per_s",
        "vec_env_steps_per_s",
        "vec_env_vs_single",
        "gridnet_vec_steps_per_s",
    }
    assert all(row["value"] > 0 and isinstance(row["unit"], str) for row in rows)
    share = next(row["value"] for row in rows if row["name"] == "run_eval_share")
    assert share < 1


@needs_java
def test_java_engine_plays_our_rush_game():
    from experiments.commands.bench import java_engine_rate, rush_game

    java = java_engine_rate(os.environ["MICRORTS_JAR"], 0.2)
    assert (java["cycles"], java["winner"]) == (314, 0) == rush_game()
    assert java["games_per_s"] > 0 and java["cycles_per_s"] > 0


@needs_java
def test_java_engine_plays_our_full_game():
    """The bench's full game (LightRush vs WorkerRush on basesWorkers16x16) ends in Java where it ends in ours:
    WorkerRush wins at cycle 685."""
    from experiments.commands.bench import full_game, java_engine_rate

    java = java_engine_rate(os.environ["MICRORTS_JAR"], 0.2, full=True)
    assert (java["cycles"], java["winner"]) == (685, 1) == full_game()
    assert java["cycles_per_s"] > 0


def test_an_unreadable_microrts_jar_is_a_clear_error(tmp_path):
    from experiments.commands.bench import java_engine_rate

    with pytest.raises(SystemExit, match="is not a readable file"):
        java_engine_rate(tmp_path / "missing.jar", 0.1)


def test_relative_change_needs_a_clearly_positive_baseline():
    for baseline in ([0, 0], [-3, -1], [-1, 5, 6]):  # zero, negative, and a mean > 0 whose resamples can be <= 0
        est, lo, hi = bootstrap_relative_improvement([1, 2], baseline)
        assert np.isnan(est) and np.isnan(lo) and np.isnan(hi)
    est, lo, hi = bootstrap_relative_improvement([3, 3], [1, 2])
    assert est == pytest.approx(1.0) and lo == pytest.approx(0.5) and hi == pytest.approx(2.0)


def test_difference_of_means_by_hand():
    assert bootstrap_difference([12, 12, 12], [10, 10, 10]) == (2.0, 2.0, 2.0)
    est, lo, hi = bootstrap_difference([-4, -2], [1, 3])  # defined for a negative or zero baseline
    # resampled means: treated in {-4, -3, -2}, baseline in {1, 2, 3}: differences span [-7, -3]
    assert est == -5.0 and -7.0 <= lo < -5.0 < hi <= -3.0


def test_sweep_runs_each_lambda_and_reports(tmp_path):
    from bt_gp import Config

    base = tmp_path / "base.toml"
    base.write_text(
        Config.from_dict(
            {"population": 6, "generations": 2, "elites": 1, "backend": "serial", "env": {"max_cycles": 300}}
        ).to_toml()
    )
    out = tmp_path / "sweep"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "experiments",
            "sweep",
            "--config",
            str(base),
            "--lambdas",
            "0,0.5",
            "--seeds",
            "1",
            "--out",
            str(out),
            "--no-progress",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert {p.name for p in out.iterdir() if p.is_dir()} == {"lam0_s1", "lam0.5_s1"}
    groups = json.loads((out / "stats.json").read_text())["heldout"]["groups"]
    assert set(groups) == {"GP+RL (lambda=0)", "GP+RL (lambda=0.5)"}  # the sweep keeps the gate on
    bad = subprocess.run(
        [sys.executable, "-m", "experiments", "sweep", "--lambdas", "0,x"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and "bad number list" in bad.stderr


def test_runs_side_by_side_equal_runs_one_by_one(tmp_path):
    """``run_all`` with two worker processes writes exactly the logs of the sequential, in-process campaign."""
    from bt_gp import Config

    cfg = {"population": 6, "generations": 3, "elites": 1, "env": {"max_cycles": 300}}
    for jobs in (1, 2):
        specs = [
            RunSpec(
                f"s{s}",
                Config.from_dict(dict(cfg, seed=s, backend="process" if jobs == 2 else "serial")),
                tmp_path / f"j{jobs}" / f"r{s}",
            )
            for s in (1, 2, 3)
        ]
        run_all(specs, progress=jobs == 2, jobs=jobs)
    for s in (1, 2, 3):
        logs = [
            [
                {k: v for k, v in json.loads(line).items() if k != "wall_s"}
                for line in (tmp_path / f"j{jobs}" / f"r{s}" / "generations.jsonl").read_text().splitlines()
            ]
            for jobs in (1, 2)
        ]
        assert logs[0] == logs[1] and len(logs[0]) == 4


def test_bad_jobs_is_a_clear_error(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "experiments", "reproduce", "--quick", "--jobs", "-2", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "--jobs: must be a non-negative integer" in r.stderr


@pytest.mark.slow
def test_ctrl_c_stops_a_side_by_side_campaign_keeping_every_logged_generation(tmp_path):
    """SIGINT to the process group (a terminal's Ctrl-C): each running run ends its generation and checkpoints it."""
    import os
    import signal

    p, logs = start_long_campaign(
        tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130 and "re-run the same command to continue" in err
    for log in logs:
        logged = log.read_text().count("\n")
        assert 3 <= logged < 2001
        assert json.loads((log.parent / "checkpoint.json").read_text())["generation"] == logged - 1


RESULTS = [
    p
    for p in sorted((Path(__file__).parents[2] / "docs" / "results").glob("**/heldout.json"))
    if any(e["tree"] for e in json.loads(p.read_text()))
]  # the BTs' (not the PPO baseline's)


@pytest.mark.parametrize("path", RESULTS, ids=[str(p.parent.name) for p in RESULTS])
def test_recorded_heldout_scores_are_confirmed_by_an_independent_replay(path):
    """Every held-out table under docs/results: the public API re-plays each tree on other seeds and agrees."""
    assert confirm_heldout(path, replays=20) >= 1


@pytest.mark.slow
def test_gate_readings_smoke(tmp_path, run_command):
    """Every reading is measured; with the gate off both rushes score the Java trace's F_base 25, and the reading
    in which only the order-deciding key learns (credit ``decider``) breaks the guarded rush (docs/protocol.md)."""
    small = ["--episodes", "2", "--trees", "2", "--tree-episodes", "2", "--jobs", "1"]
    r = run_command(
        "experiments", "gate-readings", "--out", tmp_path, "--seeds", "1", "--generations", "1", *small, timeout=600
    )
    assert r.returncode == 0, r.stderr
    data = json.loads((tmp_path / "readings.json").read_text())
    assert len(data["fixed"]) == 13 and len(data["runs"]) == 13
    off = data["fixed"][0]
    assert off["reading"] is None and (off["guarded_rush"], off["rush"]) == (25.0, 25.0)
    decider = next(
        f
        for f in data["fixed"]
        if f["reading"] == {"credit": "decider", "gate_conditions": True, "fallback": "failure"}
    )
    assert decider["guarded_rush"] < 25.0 and decider["rush"] == 25.0
    assert "| gate off (GP-only) | 25.00 | 25.00 |" in (tmp_path / "readings.md").read_text()


@pytest.mark.slow
def test_gate_pilot_smoke(tmp_path, run_command):
    """Every variant is scored on both scenarios; the gate off leaves both rushes at the Java trace's F_base 25."""
    small = ["--episodes", "2", "--trees", "1", "--tree-episodes", "2", "--jobs", "1"]
    r = run_command("experiments", "gate-pilot", "--out", tmp_path, *small, timeout=900)
    assert r.returncode == 0, r.stderr
    from experiments.commands.gate_pilot import SCENARIOS, VARIANTS

    data = json.loads((tmp_path / "pilot.json").read_text())
    assert [v["name"] for v in data["variants"]] == [name for name, _ in VARIANTS]
    assert all(set(data["results"][name]) == set(SCENARIOS) for name, _ in VARIANTS)
    off = data["results"]["gate off"]["default"]
    assert (off["guarded_rush"], off["rush"]) == (25.0, 25.0) and off["cycles_per_s"] > 0


@pytest.mark.parametrize(
    "name",
    [
        "tabular",
        "dqn",
        "dqn inputs=context layers=0 optimizer=sgd lr=0.1",
        "actor_critic inputs=context layers=0 optimizer=sgd lr=0.1",
    ],
)
def test_recorded_gate_pilot_reproduces(name):
    """docs/results/gate_pilot: a variant's recorded held-out scores of the first random trees come back float for
    float (the same trees, seeds and settings through the public evaluation API)."""
    from bt_gp.evaluation.fitness import heldout_evaluations
    from experiments.commands.gate_pilot import variant_config

    data = json.loads((Path(__file__).parents[2] / "docs" / "results" / "gate_pilot" / "pilot.json").read_text())
    settings = next(v["rl"] for v in data["variants"] if v["name"] == name)
    n = data["command"]["tree_episodes"]
    for scenario in ("default", "heavies_near"):
        config = variant_config(settings, scenario)
        for tree, recorded in list(zip(data["trees"], data["results"][name][scenario]["random_trees"], strict=True))[
            :3
        ]:
            assert float(np.mean([e.f_base for e in heldout_evaluations(tree, config, 0, n)])) == recorded
