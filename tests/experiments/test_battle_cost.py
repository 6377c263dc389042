"""``python -m experiments battle-cost``: per-generation cost from a run's log, on hand-made rows and on a real
run of a large battle, and its errors."""

from __future__ import annotations

import json

import pytest

from bt_gp import Config, EnvConfig, GateConfig
from bt_gp.runs.evolution import run
from experiments.commands import battle_cost
from experiments.commands.battle_cost import generation_costs, run_cost


def test_generation_costs_are_the_differences_of_the_cumulative_log():
    rows = [
        {"gen": 0, "wall_s": 2.0, "evaluations": 100, "cache_hits": 0, "mean_length": 300.0},
        {"gen": 1, "wall_s": 3.5, "evaluations": 200, "cache_hits": 7, "mean_length": 250.0},
        {"gen": 2, "wall_s": 6.0, "evaluations": 300, "cache_hits": 3, "mean_length": 200.0},
    ]
    assert generation_costs(rows) == [
        {"gen": 0, "generation_s": 2.0, "evaluations": 100, "cache_hits": 0, "mean_length": 300.0},
        {"gen": 1, "generation_s": 1.5, "evaluations": 100, "cache_hits": 7, "mean_length": 250.0},
        {"gen": 2, "generation_s": 2.5, "evaluations": 100, "cache_hits": 3, "mean_length": 200.0},
    ]


def test_run_cost_of_a_large_battle_run(tmp_path, capsys):
    cfg = Config(
        population=6,
        generations=2,
        elites=1,
        lam=0.0,
        rl=GateConfig(enabled=False),
        env=EnvConfig(scenario="melee12x12", max_cycles=200),
        backend="serial",
    )
    run(cfg, tmp_path / "r")
    cost = run_cost(tmp_path / "r")
    logged = [json.loads(line) for line in (tmp_path / "r" / "generations.jsonl").read_text().splitlines()]
    assert cost["generations"] == 2 and cost["wall_s"] == pytest.approx(logged[-1]["wall_s"], abs=0.11)
    assert 0 < cost["mean_length"] <= 200 and cost["generation_s_mean"] >= 0
    assert battle_cost.main(["--runs", str(tmp_path), "--out", str(tmp_path / "cost.json")]) == 0
    assert json.loads((tmp_path / "cost.json").read_text()) == [cost]
    assert json.loads(capsys.readouterr().out) == cost


def test_bad_arm_is_named():
    with pytest.raises(SystemExit) as e:
        battle_cost.main(["--arms", "gp_only,dqn"])
    assert e.value.code == 2
