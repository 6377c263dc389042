"""The sensitivity campaign's runs, its sensitivity.json rows and figures (experiments.commands.sensitivity)."""

from __future__ import annotations

from pathlib import Path

import pytest

from bt_gp.config import Config, ConfigError
from experiments.__main__ import main
from experiments.commands.sensitivity import (
    BASE,
    VALUES,
    run_name,
    seeds_per_value,
    sensitivity_figure,
    sensitivity_markdown,
    sensitivity_rows,
    sensitivity_specs,
)

PAPER = Path("experiments/configs/paper.toml")


def test_every_value_is_one_arm_and_the_paper_values_one_shared_arm(tmp_path):
    specs = sensitivity_specs(list(VALUES), [1, 2], PAPER, [], tmp_path)
    names = sorted({s.out.name.rsplit("_s", 1)[0] for s in specs})
    # 15 values, of which the paper's alpha 0.1, gamma 0.9, epsilon 0.1 and factor 0.78 are one arm: 12 arms
    assert names == sorted(
        [
            BASE,
            "alpha0.01",
            "alpha0.05",
            "alpha0.3",
            "gamma0.5",
            "gamma0.99",
            "epsilon0",
            "epsilon0.05",
            "epsilon0.2",
            "theta_factor0.5",
            "theta_factor0.9",
            "theta_factor1",
        ]
    )
    assert len(specs) == 12 * 2
    by_name = {s.out.name: s.config for s in specs}
    assert by_name["alpha0.01_s2"].rl.alpha == 0.01 and by_name["alpha0.01_s2"].seed == 2
    assert by_name["alpha0.01_s2"].rl.gamma == 0.9 and by_name["alpha0.01_s2"].lam == 0.3
    assert by_name["epsilon0_s1"].rl.epsilon == 0.0
    assert by_name[f"{BASE}_s1"] == Config.from_toml(PAPER, ["seed=1"])


def test_overrides_reach_every_run_and_move_the_base(tmp_path):
    specs = sensitivity_specs(["alpha"], [3], PAPER, ["env.scenario=heavies_near", "rl.alpha=0.3"], tmp_path)
    assert {s.config.env.scenario for s in specs} == {"heavies_near"}
    # with alpha 0.3 in the base, 0.3 is the base arm and the paper's 0.1 a moved one
    assert sorted(s.out.name for s in specs) == ["alpha0.01_s3", "alpha0.05_s3", "alpha0.1_s3", "base_s3"]


def test_bad_parameters_name_the_problem(tmp_path):
    with pytest.raises(ConfigError, match="unknown parameter\\(s\\) lr; parameters: alpha, gamma"):
        sensitivity_specs(["lr"], [1], PAPER, [], tmp_path)
    with pytest.raises(ConfigError, match="needs the gate on"):
        sensitivity_specs(["alpha"], [1], PAPER, ["rl.enabled=false"], tmp_path)


def test_cli_bad_input_is_one_line(capsys, tmp_path):
    assert main(["sensitivity", "--params", "alpha,nope", "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["error: unknown parameter(s) nope; parameters: alpha, gamma, epsilon, theta_factor"]
    assert not (tmp_path / "s").exists()


def test_rows_come_from_the_heldout_entries_with_the_base_arm_in_every_curve():
    base = Config.from_toml(PAPER)
    heldout = [
        {"run": f"{arm}_s{s}", "f_base_mean": 10.0 * i + s, "win_rate": s / 10}
        for i, arm in enumerate([BASE, "gamma0.5", "gamma0.99", "alpha0.01", "alpha0.05", "alpha0.3"])
        for s in (1, 2)
    ]
    rows = sensitivity_rows(["gamma", "alpha"], [1, 2], base, heldout)
    assert [(r["param"], r["value"], r["run"]) for r in rows[:6]] == [
        ("gamma", 0.5, "gamma0.5_s1"),
        ("gamma", 0.5, "gamma0.5_s2"),
        ("gamma", 0.9, "base_s1"),
        ("gamma", 0.9, "base_s2"),
        ("gamma", 0.99, "gamma0.99_s1"),
        ("gamma", 0.99, "gamma0.99_s2"),
    ]
    assert rows[2] == {"param": "gamma", "value": 0.9, "run": "base_s1", "seed": 1, "f_base_mean": 1.0, "win_rate": 0.1}
    assert [r["run"] for r in rows if r["param"] == "alpha" and r["value"] == 0.1] == ["base_s1", "base_s2"]
    assert len(rows) == 2 * (3 + 4)
    assert seeds_per_value("alpha", rows) == seeds_per_value("gamma", rows) == "2 seeds"  # not 14 rows / 4 values
    assert seeds_per_value("alpha", rows[:-1]) == "1-2 seeds" and seeds_per_value("alpha", rows[:8]) == "2 seeds"
    png = sensitivity_figure("alpha", rows, 0.1)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    text = sensitivity_markdown(["gamma", "alpha"], rows, base)
    # gamma 0.5: 11 and 12 against the base's 1 and 2: +10.00, resampled means 9 to 11, every pair above (A12 1)
    assert "| 0.5 | 2 | 11.50 [" in text and "+10.00 [+9.00, +11.00] | " in text and "| 1.00 |" in text
    assert "| 0.9 | 2 | 1.50 [" in text and "(base)" in text
    assert text.count("## rl.") == 2


def test_run_names():
    base = Config.from_toml(PAPER)
    assert run_name("epsilon", 0.1, base) == BASE
    assert run_name("epsilon", 0.0, base) == "epsilon0"
    assert run_name("theta_factor", 1.0, base) == "theta_factor1"


def test_a_moved_gate_parameter_names_its_report_group():
    """The report's groups of a sensitivity campaign differ only in one ``rl`` parameter: the label names it."""
    from experiments.analysis.groups import label

    assert label(Config.from_toml(PAPER, ["lam=0"])) == "GP+RL (lambda=0) [elites re-scored]"
    assert label(Config.from_toml(PAPER, ["lam=0", "rl.epsilon=0.2"])).endswith("[elites re-scored, epsilon 0.2]")
    assert label(Config.from_toml(PAPER, ["rl.theta_factor=1.0"])).endswith("theta_factor 1]")
    assert "alpha 0.01" in label(Config.from_toml(PAPER, ["rl.alpha=0.01"]))
    assert "gamma 0.5" in label(Config.from_toml(PAPER, ["rl.gamma=0.5"]))
