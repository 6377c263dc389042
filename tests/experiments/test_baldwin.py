"""The Baldwin-effect measures (``experiments.analysis.baldwin``, ``python -m experiments baldwin``) on tiny fake runs
of the positive control, whose trees' held-out scores are known per layout: the ACE-first tree scores 6 or 4 under the
patience gate and -14 or 4 with the gate off, the ACB-only tree 6 or -14 under any gate."""

from __future__ import annotations

import json

from bt_gp import Config
from experiments.analysis.groups import label
from experiments.commands.baldwin import main
from tests.experiments.test_experiments import _rows

CONTROL = "experiments/configs/positive_control.toml"
ARMS = {
    "patience": ["rl.kind=patience", "rl.epsilon=0", "rl.credit=decider"],
    "gp_only": ["lam=0", "rl.enabled=false"],
}


def _run(path, arm: str, seed: int, trees: list[str]) -> None:
    """A run directory whose generation g logged ``trees[g]`` as its best."""
    path.mkdir(parents=True)
    config = Config.from_toml(CONTROL, [*ARMS[arm], f"seed={seed}", f"generations={len(trees) - 1}"])
    (path / "config.toml").write_text(config.to_toml())
    rows = [
        dict(r, min_fitness=0, best_total_reward=0, mean_size=3, max_size=3, mean_height=1, evaluations=g, wall_s=0)
        | {"best_tree": trees[g]}
        for g, r in enumerate(_rows([1.0] * len(trees)))
    ]
    (path / "generations.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))


def test_generations_to_threshold_reached_fraction_and_gate_off_per_arm(tmp_path):
    ace_first, acb = "Selector2(ACE, ACB)", "ACB"
    _run(tmp_path / "patience_s1", "patience", 1, [acb, acb, ace_first, ace_first])
    _run(tmp_path / "patience_s2", "patience", 2, [acb, ace_first, ace_first, ace_first])
    _run(tmp_path / "patience_s3", "patience", 3, [acb, acb, acb, acb])
    _run(tmp_path / "gp_only_s1", "gp_only", 1, [acb, acb, acb, acb])
    assert main([str(tmp_path), "--threshold", "4", "--every", "1", "--episodes", "12", "--jobs", "1"]) == 0
    result = json.loads((tmp_path / "baldwin.json").read_text())
    assert (result["threshold"], result["every"], result["episodes"]) == (4.0, 1, 12)
    arms = {name.split(" [")[0]: arm for name, arm in result["arms"].items()}  # the report's arm names
    assert set(arms) == {"GP-only", "GP+RL (lambda=0.3)"} and "patience gate" in " ".join(result["arms"])
    patience = arms["GP+RL (lambda=0.3)"]
    by_seed = {r["seed"]: r for r in patience["runs"]}
    assert [p["gen"] for p in by_seed[1]["curve"]] == [0, 1, 2, 3]
    assert [by_seed[s]["generations_to_threshold"] for s in (1, 2, 3)] == [2, 1, None]
    assert patience["generations_to_threshold"] == 2 and patience["reached_fraction"] == 2 / 3
    assert all(4.0 <= by_seed[s]["final_heldout"] <= 6.0 for s in (1, 2))  # 6 or 4 in each layout
    assert by_seed[1]["gate_off_heldout"] < 0  # the ACE-first tree alone is stuck on the sealed Workers
    gp_only = arms["GP-only"]
    assert gp_only["reached_fraction"] == 0 and gp_only["generations_to_threshold"] is None
    assert gp_only["gate_off_heldout"] == gp_only["final_heldout"]


def test_the_threshold_can_be_a_share_of_an_arms_final_held_out_mean(tmp_path):
    _run(tmp_path / "gp_only_s1", "gp_only", 1, ["ACB", "Selector2(ACE, ACB)"])
    name = label(Config.from_toml(CONTROL, ARMS["gp_only"]))
    args = [str(tmp_path), "--threshold-arm", name, "--fraction", "0.5", "--every", "5", "--episodes", "6"]
    assert main([*args, "--jobs", "1"]) == 0
    result = json.loads((tmp_path / "baldwin.json").read_text())
    run = result["arms"][name]["runs"][0]
    assert [p["gen"] for p in run["curve"]] == [0, 1]  # generation 0, then the last
    assert result["threshold"] == 0.5 * run["final_heldout"] and result["threshold_arm"] == name
    assert main([str(tmp_path), "--threshold-arm", "nobody", "--jobs", "1"]) == 2


def test_the_threshold_arm_may_be_named_by_a_beginning_only_its_name_has(tmp_path, capsys):
    _run(tmp_path / "gp_only_s1", "gp_only", 1, ["ACB", "ACB"])
    _run(tmp_path / "patience_s1", "patience", 1, ["ACB", "ACB"])
    args = ["--fraction", "0.5", "--every", "5", "--episodes", "4", "--jobs", "1"]
    assert main([str(tmp_path), "--threshold-arm", "GP-only", *args]) == 0
    result = json.loads((tmp_path / "baldwin.json").read_text())
    assert result["threshold_arm"] == label(Config.from_toml(CONTROL, ARMS["gp_only"]))
    assert main([str(tmp_path), "--threshold-arm", "GP", *args]) == 2  # GP-only and GP+RL
    assert "more than one arm begins with 'GP'" in capsys.readouterr().err
