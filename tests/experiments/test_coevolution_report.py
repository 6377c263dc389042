"""``python -m experiments coevolution-report``: coevolved Blue bests against rush-trained ones on fresh episodes,
on small real runs (a few generations at N 6), with the final-best rule, the cross-play and the statistics checked
by hand."""

from __future__ import annotations

import json
import shutil
import statistics

import pytest

from bt_gp import Config, evaluate_tree
from bt_gp.evaluation.pair_fitness import evaluate_pair
from bt_gp.evaluation.seeds import heldout_seed
from bt_gp.runs import coevolution, evolution, rundir
from experiments.analysis import stats
from experiments.analysis.crossplay import FinalBest, final_bests, score_blue, sentence
from tests.helpers import command, read_jsonl

SMALL = ["population=6", "generations=2", "elites=1", "env.max_cycles=300"]
GP_ONLY = ["rl.enabled=false", "lam=0.0"]
EPISODES = 3


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Coevolved GP-only and GP+RL, and rush-trained GP-only, seeds 1 and 2 each."""
    root = tmp_path_factory.mktemp("study")
    for seed in (1, 2):
        s = [*SMALL, f"seed={seed}"]
        coevolution.run(
            Config.from_toml("experiments/configs/coevolve.toml", s + GP_ONLY), root / f"coev/gp_only_s{seed}"
        )
        coevolution.run(Config.from_toml("experiments/configs/coevolve.toml", s), root / f"coev/gp_rl_s{seed}")
        evolution.run(Config.from_toml("experiments/configs/paper_gp_only.toml", s), root / f"rush/gp_only_s{seed}")
    return root


@pytest.fixture(scope="module")
def report(runs):
    out = runs / "out"
    r = command(
        "experiments", "coevolution-report", runs / "coev", "--rush", runs / "rush", "--out", out,
        "--episodes", str(EPISODES), "--jobs", "1",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    entries = json.loads((out / "crossplay.json").read_text())
    return out, {e["run"]: e for e in entries}, json.loads((out / "crossplay_stats.json").read_text())


def test_final_bests_are_the_bests_of_the_last_generation_on_both_sides(runs, report):
    _, entries, _ = report
    assert len(entries) == 6
    for seed in (1, 2):
        log = read_jsonl(runs / f"coev/gp_rl_s{seed}/generations.jsonl")
        coev = entries[f"../coev/gp_rl_s{seed}"]
        assert (coev["blue_tree"], coev["red_tree"]) == (log[-2]["best_tree"], log[-1]["best_tree"])
        assert (log[-2]["side"], log[-1]["side"], coev["generation"]) == ("blue", "red", 2)
        rush = entries[f"../rush/gp_only_s{seed}"]
        assert rush["blue_tree"] == read_jsonl(runs / f"rush/gp_only_s{seed}/generations.jsonl")[-1]["best_tree"]
        assert rush["red_tree"] is None and rush["kind"] == "rush-trained"


def test_scores_are_the_held_out_episodes_of_each_blue_best(runs, report):
    _, entries, _ = report
    rush = entries["../rush/gp_only_s1"]
    config = rundir.read_config(runs / "rush/gp_only_s1")
    want = statistics.fmean(evaluate_tree(rush["blue_tree"], config, heldout_seed(1, k)).f_base for k in range(3))
    assert rush["measures"]["scripted:rush"] == pytest.approx(want)
    assert {"scripted:hold", "scripted:focus", "transfer:walls", "transfer:random_start"} <= set(rush["measures"])
    assert "transfer:focus" not in rush["measures"] and rush["transfer"]["focus"] == {
        k: rush["scripted"]["focus"][k] for k in rush["transfer"]["focus"]
    }  # the same episodes
    # cross-play: every Red of a coevolved arm, each with its own gate; a coevolved Blue meets no Red of its own run
    cross = rush["crossplay"]["coevolved GP+RL (lambda=0.3)"]
    assert [o["run"] for o in cross["opponents"]] == ["../coev/gp_rl_s1", "../coev/gp_rl_s2"]
    red_run = runs / "coev/gp_rl_s2"
    red_config, red = rundir.read_config(red_run), coevolution.final_bests(red_run)[1]
    one = config.replace(episodes=1)
    by_hand = [evaluate_pair(rush["blue_tree"], red, one, heldout_seed(1, k), red_config)[0].f_base for k in range(3)]
    assert cross["opponents"][1]["f_base_mean"] == pytest.approx(statistics.fmean(by_hand))
    assert cross["f_base_mean"] == pytest.approx(statistics.fmean(o["f_base_mean"] for o in cross["opponents"]))
    own = entries["../coev/gp_only_s1"]["crossplay"]["coevolved GP-only"]["opponents"]
    assert [o["run"] for o in own] == ["../coev/gp_only_s2"]


def test_comparisons_pair_each_coevolved_arm_with_its_rush_trained_arm(report):
    out, entries, study = report
    vs_rush = study["coevolved_vs_rush"]["comparisons"]
    assert set(vs_rush) == {"coevolved GP-only"}  # the rush-trained GP+RL arm is not among these runs
    rush_arm = vs_rush["coevolved GP-only"]["baseline"]
    assert rush_arm.startswith("rush-trained GP-only")
    c = vs_rush["coevolved GP-only"]["measures"]["scripted:rush"]
    coev = [e["measures"]["scripted:rush"] for e in entries.values() if e["arm"] == "coevolved GP-only"]
    rush = [e["measures"]["scripted:rush"] for e in entries.values() if e["arm"] == rush_arm]
    assert c["difference"] == pytest.approx(statistics.fmean(coev) - statistics.fmean(rush)) and c["n"] == [2, 2]
    assert c["A12"] == stats.vargha_delaney_a12(coev, rush)
    # the gate under coevolution: GP+RL against coevolved GP-only
    assert study["within_coevolved"]["comparisons"]["coevolved GP+RL (lambda=0.3)"]["baseline"] == "coevolved GP-only"
    first = (out / "report.md").read_text().splitlines()[0]
    assert (
        first.startswith("On fresh episodes, coevolved GP-only Blue") and f" {rush_arm} against the rush by " in first
    )


def test_a_red_that_always_attacks_the_closest_enemy_scores_as_the_scripted_rush(runs, tmp_path):
    """A coevolved arm whose Red final best is ``ACE`` with the gate off plays the scripted rush (the tests of
    ``bt_gp.evaluation.pair``): a Blue best's cross-play score against it is its ``scripted:rush`` score."""
    red_run = tmp_path / "ace_s1"
    red_run.mkdir()
    shutil.copy(runs / "coev/gp_only_s1/config.toml", red_run)
    rundir.write_atomic(red_run / "best.json", json.dumps({"tree": "ACE", "generation": 2, "red": {"tree": "ACE"}}))
    red = final_bests(red_run)
    assert (red.blue, red.red) == ("ACE", "ACE")
    blue = final_bests(runs / "rush/gp_only_s2")
    scores = score_blue((blue, EPISODES, {"ace": [red]}))
    assert scores["crossplay"]["ace"]["f_base_mean"] == scores["scripted"]["rush"]["f_base_mean"]
    assert scores["crossplay"]["ace"]["win_rate"] == scores["scripted"]["rush"]["win_rate"]


def test_a_recorded_run_takes_its_final_best_from_its_reports_heldout_json(runs, tmp_path):
    run = tmp_path / "gp_only_s1"
    run.mkdir()
    for name in ("config.toml", "best.json"):
        shutil.copy(runs / f"rush/gp_only_s1/{name}", run)
    with pytest.raises(rundir.RunDirError, match=r"no generation log and no report's heldout\.json names it"):
        final_bests(run)
    (tmp_path / "heldout.json").write_text(
        json.dumps([{"run": "gp_only_s1", "tree": "Selector2(ACE, MTCA)", "generation": 7}])
    )
    assert final_bests(run) == FinalBest(run, rundir.read_config(run), "Selector2(ACE, MTCA)", None, 7)


def test_the_sentence_of_a_hand_worked_comparison():
    values = {"coev": {"scripted:rush": [3.0, 4.0, 5.0]}, "rush": {"scripted:rush": [1.0, 1.0, 1.0]}}
    study = stats.cross_seed(values, {"coev": [1, 2, 3], "rush": [1, 2, 3]}, {"coev": "rush"})
    text = sentence("coev", "rush", study["comparisons"]["coev"], study["groups"])
    # every bootstrap mean of coev lies in [3, 5] and rush's is 1: the interval is [+2, +4] at most
    assert text.startswith("On fresh episodes, coev Blue (held-out F_base, 3 vs 3 seeds")
    assert "beats rush against the rush by +3.00 [" in text and "(4.00 vs 1.00," in text and "A12 1.00)" in text


def test_bad_inputs_are_one_line_errors(runs, run_command, tmp_path):
    r = run_command("experiments", "coevolution-report", runs / "rush", "--out", tmp_path / "o", "--episodes", "2")
    assert r.returncode == 2 and "is not a coevolution run" in r.stderr and "Traceback" not in r.stderr
    other = tmp_path / "near"
    coevolution.run(
        Config.from_toml(
            "experiments/configs/coevolve.toml", [*SMALL, *GP_ONLY, "generations=0", "env.scenario=heavies_near"]
        ),
        other,
    )
    r = run_command("experiments", "coevolution-report", other, "--rush", runs / "rush", "--out", tmp_path / "o")
    assert r.returncode == 2 and "different two-team episodes" in r.stderr
