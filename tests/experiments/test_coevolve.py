"""``python -m experiments coevolve``: a run end to end, its resume, its lock, and the held-out scores of its final
bests (``--score``)."""

from __future__ import annotations

import json

from bt_gp import evaluate_tree
from bt_gp.evaluation.pair_fitness import evaluate_pair
from bt_gp.evaluation.seeds import heldout_seed
from bt_gp.runs import rundir
from microrts_env.engine.layout import SCRIPTED_POLICIES
from tests.bt_gp.test_locks import held_by_another_process
from tests.helpers import read_jsonl

CONFIG = "experiments/configs/coevolve.toml"
SMALL = ["--set", "population=6", "--set", "generations=2", "--set", "elites=1", "--set", "env.max_cycles=300"]
SMALL += ["--set", "rl.enabled=false", "--set", "lam=0.0", "--backend", "serial", "--no-progress"]


def test_coevolve_runs_resumes_and_scores_its_final_bests(tmp_path, run_command):
    out = tmp_path / "run"
    r = run_command("experiments", "coevolve", "--config", CONFIG, *SMALL, "--out", out)
    assert r.returncode == 0, r.stderr
    assert "Blue's last best" in r.stdout and "Red's last best" in r.stdout
    log = read_jsonl(out / "generations.jsonl")
    assert [(row["gen"], row["side"]) for row in log] == [(g, s) for g in range(3) for s in ("blue", "red")]
    assert (out / "generations.csv").read_text().splitlines()[0].startswith("gen,side,best_fitness")
    # resuming a finished run changes nothing and says what it holds
    before = (out / "generations.jsonl").read_text()
    r = run_command("experiments", "coevolve", "--resume", out, "--no-progress")
    assert r.returncode == 0, r.stderr
    assert [{k: v for k, v in row.items() if k != "wall_s"} for row in read_jsonl(out / "generations.jsonl")] == [
        {k: v for k, v in json.loads(line).items() if k != "wall_s"} for line in before.splitlines()
    ]
    r = run_command("experiments", "coevolve", "--score", out, "--episodes", "3")
    assert r.returncode == 0, r.stderr
    scores = json.loads((out / "coevolution_heldout.json").read_text())
    assert set(scores["scripted"]) == set(SCRIPTED_POLICIES)
    assert all(s["episodes"] == 3 and 0.0 <= s["win_rate"] <= 1.0 for s in scores["scripted"].values())
    assert {"walls", "walls12", "melee8x8", "focus", "hold", "random_start"} == set(scores["transfer"])
    # against the rush, Blue's score is the one-team env's held-out score of the tree
    rush = [evaluate_tree(scores["blue_tree"], rundir.read_config(out), heldout_seed(0, k)).f_base for k in range(3)]
    assert scores["scripted"]["rush"]["f_base_mean"] == sum(rush) / 3
    # the pair score is the final bests' held-out episodes, each replayable with evaluate_pair
    config = rundir.read_config(out).replace(episodes=1)
    blue, red = scores["blue_tree"], scores["red_tree"]
    first = [evaluate_pair(blue, red, config, heldout_seed(config.seed, k))[0].f_base for k in range(3)]
    assert scores["pair"]["blue"]["f_base_mean"] == sum(first) / 3 == -scores["pair"]["red"]["f_base_mean"]


def test_coevolve_refuses_a_folder_another_process_writes(tmp_path, run_command):
    out = tmp_path / "run"
    out.mkdir()
    with held_by_another_process(out) as pid:
        r = run_command("experiments", "coevolve", "--config", CONFIG, *SMALL, "--out", out)
    assert r.returncode == 2 and f"is being written by pid {pid}" in r.stderr


def test_coevolve_reports_bad_arguments_in_one_line(tmp_path, run_command):
    r = run_command("experiments", "coevolve", "--config", CONFIG, "--set", "coevolution.opponents=0")
    assert r.returncode == 2 and "coevolution.opponents must be >= 1" in r.stderr and "Traceback" not in r.stderr
    r = run_command("experiments", "coevolve", "--config", CONFIG, "--set", "rl.inherit_q=true")
    assert r.returncode == 2 and "rl.inherit_q is not available" in r.stderr
    r = run_command("experiments", "coevolve", "--score", tmp_path)
    assert r.returncode == 2 and "not a run directory" in r.stderr
