"""The factorial campaign, transfer settings and the study outputs of the report (behaviour.json, transfer.json,
the factor words)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bt_gp import Config, ConfigError, evaluate_tree
from bt_gp.evaluation.seeds import heldout_seed
from experiments.analysis.heldout import final_table
from experiments.analysis.sections import factor
from experiments.analysis.transfer import SETTINGS, transfer_configs
from experiments.campaigns import CONFIGS
from experiments.commands.factorial import ARMS, DEFAULT_ARMS, factorial_specs
from microrts_env import Scenario


def test_factorial_arms_are_the_paper_configs_and_their_crossings(tmp_path):
    specs = {s.out.name: s.config for s in factorial_specs([1, 2], list(ARMS), True, [], tmp_path)}
    assert set(specs) == {f"{a}_s{s}" for a in (*ARMS, "lam0.1", "lam0.2", "lam0.5") for s in (1, 2)}
    assert specs["gp_only_s2"].same_run(Config.from_toml(CONFIGS / "paper_gp_only.toml", ["seed=2"]))
    assert specs["gp_rl_s1"].same_run(Config.from_toml(CONFIGS / "paper.toml", ["seed=1"]))
    grid = {(c.rl.enabled, c.lam, c.rl.inherit_q) for name, c in specs.items() if name.split("_s")[0] in ARMS}
    assert grid == {(False, 0.0, False), (False, 0.3, False), (True, 0.0, False), (True, 0.3, False), (True, 0.3, True)}
    assert {(specs[f"lam{x}_s1"].lam, specs[f"lam{x}_s1"].rl.enabled) for x in ("0.1", "0.2", "0.5")} == {
        (0.1, True),
        (0.2, True),
        (0.5, True),
    }
    learned = {
        name.split("_s")[0]: (c.rl.kind, c.lam, c.rl.inherit_q)
        for name, c in specs.items()
        if c.rl.enabled and c.rl.learned
    }
    assert learned == {
        "dqn": ("dqn", 0.3, False),
        "dqn_gate": ("dqn", 0.0, False),
        "actor_critic": ("actor_critic", 0.3, False),
        "actor_critic_gate": ("actor_critic", 0.0, False),
        "dqn_lamarck": ("dqn", 0.3, True),
    }
    assert specs["dqn_s1"].same_run(Config.from_toml(CONFIGS / "paper.toml", ["seed=1", "rl.kind=dqn"]))
    assert set(DEFAULT_ARMS) == {"gp_only", "shaped", "gate", "gp_rl", "lamarck"}  # the tabular factorial
    moved = factorial_specs([1], ["gp_only"], False, ["env.scenario=walls12"], tmp_path)
    assert [s.config.env.scenario for s in moved] == ["walls12"]
    with pytest.raises(ConfigError, match="unknown arm"):
        factorial_specs([1], ["gp_only", "hybrid"], False, [], tmp_path)


def test_transfer_skips_the_runs_own_setting():
    assert set(transfer_configs(Config())) == set(SETTINGS)
    walls = transfer_configs(Config.from_dict({"env": {"scenario": "walls", "random_start": True}}))
    assert set(walls) == set(SETTINGS) - {"walls", "random_start"}
    assert walls["hold"].env.scenario == "walls" and walls["hold"].env.opponent == "hold"
    # a run evolved on an opponents list meets the transfer opponent in every episode
    varied = transfer_configs(Config.from_toml(CONFIGS / "varied.toml"))
    assert set(varied) == set(SETTINGS) - {"random_start"}
    assert (varied["focus"].env.opponent, varied["focus"].env.opponents) == ("focus", [])
    assert varied["focus"].env.spec().opponents == () and varied["walls"].env.opponents == ["rush", "focus", "hold"]


def test_factor_words():
    base = Config.from_toml(CONFIGS / "paper_gp_only.toml")
    rl = Config.from_toml(CONFIGS / "paper.toml")
    assert factor(rl, base) == "the gate on + lambda 0.3"
    assert factor(rl.replace(lam=0.0), base) == "the gate on"
    lamarck = Config.from_toml(CONFIGS / "paper.toml", ["rl.inherit_q=true"])
    assert factor(lamarck, rl) == "Lamarckian inheritance"


# two generations of eight trees on 300-cycle episodes, 3 held-out and 2 behaviour episodes, one campaign worker
SMALL_FACTORIAL = ["--set", "generations=2", "--set", "population=8", "--set", "elites=2"]
SMALL_FACTORIAL += ["--set", "env.max_cycles=300", "--no-progress", "--test-episodes", "3"]
SMALL_FACTORIAL += ["--behaviour-episodes", "2", "--jobs", "1"]


@pytest.mark.slow
def test_factorial_end_to_end_is_resumable_and_writes_the_study_outputs(tmp_path, run_command):
    out = tmp_path / "f"
    cmd = ["factorial", "--seeds", "1..2", "--arms", "gp_only,gp_rl,lamarck", *SMALL_FACTORIAL, "--out", out]
    r = run_command("experiments", *cmd)
    assert r.returncode == 0, r.stderr
    runs = {f"{a}_s{s}" for a in ("gp_only", "gp_rl", "lamarck") for s in (1, 2)}
    behaviour = json.loads((out / "behaviour.json").read_text())
    assert {b["run"] for b in behaviour} == runs
    for b in behaviour:
        assert set(b) == {
            "run",
            "config",
            "seed",
            "episodes",
            "heavy_front_fraction",
            "ranged_behind_distance",
            "idle_fraction",
            "order_switch_rate",
            "front_line_fraction",
            "focus_fire_fraction",
            "spread_cells",
        }
    transfer = json.loads((out / "transfer.json").read_text())
    assert {(t["run"], t["setting"]) for t in transfer} == {(r, s) for r in runs for s in SETTINGS}
    assert all({"run", "config", "seed", "setting", "f_base_mean", "win_rate"} <= set(t) for t in transfer)
    stats = json.loads((out / "stats.json").read_text())
    twin = stats["lamarckian_vs_baldwinian"]["comparisons"]
    assert [c["baseline"] for c in twin.values()] == ["GP+RL (lambda=0.3) [elites re-scored]"]
    md = (out / "report.md").read_text()
    assert "### Which factor moves what" in md and "Lamarckian inheritance (" in md
    assert "## Behaviour of the final bests" in md and "## Transfer" in md
    best = json.loads((out / "lamarck_s1" / "best.json").read_text())
    assert len(best["q_table"]) == 504
    held = {h["run"]: h for h in json.loads((out / "heldout.json").read_text())}
    assert "inherited" not in held["gp_rl_s1"]
    lam = held["lamarck_s2"]
    cfg = Config.from_toml(out / "lamarck_s2" / "config.toml")
    table = final_table(out / "lamarck_s2", lam["tree"], lam["train_fitness"])
    assert len(table) == 504
    replays = [evaluate_tree(lam["tree"], cfg, heldout_seed(2, k), q0=table).fitness for k in range(3)]
    assert lam["inherited"]["fitness_mean"] == pytest.approx(sum(replays) / 3)
    logs = {r: (out / r / "generations.jsonl").stat().st_mtime_ns for r in runs}
    again = run_command("experiments", *cmd)
    assert again.returncode == 0, again.stderr
    assert {r: (out / r / "generations.jsonl").stat().st_mtime_ns for r in runs} == logs  # finished: not re-run


def test_scenario_search_family_and_selection(tmp_path):
    from experiments.commands.scenario_search import COMPOSITIONS, LAYOUTS, candidates, judge, main, max_f_base

    family = candidates()
    assert len(family) == len(COMPOSITIONS) * 2 * len(LAYOUTS) * 2  # every candidate is a valid Scenario
    default = family["L4-base-corner-v1"]
    assert default == Scenario.default()  # the family contains the paper's scenario
    assert max_f_base(default) == 5 + 2 * 26  # Blue 4 + 1 hp kept, Red 4 x 4 + 10 hp removed (hp and damage)
    assert family["L4-base-walls-v1"].walls == Scenario.named("walls").walls
    assert judge({"rush": 20, "initial": 15, "early": 19, "late": 22}, 2.0) == {"kept": True, "distance": 0.0}
    assert not judge({"rush": 25, "initial": 25, "early": 25, "late": 25}, 2.0)["kept"]  # the rush is optimal
    assert not judge({"rush": 10, "initial": 21, "early": 21, "late": 22}, 2.0)["kept"]  # no room to learn
    names = "L4-base-corner-v1,L2-nobase-spread-v2"
    assert (
        main(
            [
                "--out",
                str(tmp_path),
                "--generations",
                "2",
                "--population",
                "8",
                "--episodes",
                "2",
                "--only",
                names,
                "--set",
                "env.max_cycles=400",
                "--set",
                "elites=2",
                "--jobs",
                "1",
            ]
        )
        == 0
    )
    data = json.loads((tmp_path / "search.json").read_text())
    by_name = {e["name"]: e for e in data["candidates"]}
    assert set(by_name) == set(names.split(","))
    assert by_name["L4-base-corner-v1"]["rush"] == 25.0  # the rush wins the default scenario in 314 cycles
    for e in by_name.values():
        assert (tmp_path / e["scenario"]).exists() and e["kept"] == judge(e, 2.0)["kept"]
    assert "| L4-base-corner-v1 | 57 | 25.00 |" in (tmp_path / "search.md").read_text()
    with pytest.raises(SystemExit):
        main(["--only", "nonsense"])


def test_the_shipped_scenario_is_the_recorded_searchs_choice():
    from experiments.commands.scenario_search import candidate

    results = Path(__file__).parents[2] / "docs/results/scenario_search"
    record = json.loads((results / "search.json").read_text())
    assert record["chosen"] == "H2-base-near-v1" and len(record["candidates"]) == 128
    assert Scenario.named("heavies_near") == candidate("H2", True, "near", 1)
    # the small-scale run's pick, shipped before the full search
    assert json.loads((results / "small_g30" / "search.json").read_text())["chosen"] == "L2-base-walls-v2"
    assert Scenario.named("walls_l2") == candidate("L2", True, "walls", 2)
    assert Config.from_dict({"env": {"scenario": "walls_l2"}}).env.spec().game_scenario.utt_version == 2


def test_the_report_says_which_factor_moves_only_the_training_fitness(tmp_path):
    """Fake runs whose final best is the rush in every arm: held-out F_base 25 everywhere, while the logged final
    best fitness of the lambda-0.3 arm is 4 higher in each seed."""
    from experiments.commands.report import write_report
    from tests.experiments.test_experiments import _fake_run

    for s in (1, 2, 3):
        _fake_run(tmp_path / f"gp_only_s{s}", 0.0, False, s, [10.0] * 4)
        _fake_run(tmp_path / f"shaped_s{s}", 0.3, False, s, [14.0] * 4)
    md = write_report(
        [tmp_path], test_episodes=2, curve_points=1, behaviour_episodes=1, transfer_episodes=2
    ).read_text()
    assert (
        "- lambda 0.3 (lambda=0.3, gate off vs GP-only) does not move the held-out F_base (+0.00, 95% CI "
        "[+0.00, +0.00]); it raises the logged final best fitness (+4.00, 95% CI [+4.00, +4.00]): it moves only "
        "the training fitness."
    ) in md
    assert "In short, what each change moves: only the training fitness: lambda 0.3." in md


@pytest.mark.slow
def test_factorial_learned_arms_end_to_end(tmp_path, run_command):
    """The learned gates' arms evolve, re-play and report through the same command; a Lamarckian DQN run's final
    weights (``best.json``) re-play its inherited held-out numbers."""
    out = tmp_path / "f"
    cmd = ["factorial", "--seeds", "1", "--arms", "dqn,actor_critic_gate,dqn_lamarck", *SMALL_FACTORIAL, "--out", out]
    r = run_command("experiments", *cmd)
    assert r.returncode == 0, r.stderr
    md = (out / "report.md").read_text()
    assert "the dqn gate over the context features (linear, sgd at lr 0.1, online)" in md
    assert "the actor_critic gate over" in md and "final weights; held-out" in md
    held = {h["run"]: h for h in json.loads((out / "heldout.json").read_text())}
    assert set(held) == {"dqn_s1", "actor_critic_gate_s1", "dqn_lamarck_s1"} and "inherited" not in held["dqn_s1"]
    lam = held["dqn_lamarck_s1"]
    cfg = Config.from_toml(out / "dqn_lamarck_s1" / "config.toml")
    weights = final_table(out / "dqn_lamarck_s1", lam["tree"], lam["train_fitness"])
    assert len(weights) == cfg.rl.n_weights() == 8 * 7 + 7
    replays = [evaluate_tree(lam["tree"], cfg, heldout_seed(1, k), q0=weights).fitness for k in range(3)]
    assert lam["inherited"]["fitness_mean"] == pytest.approx(sum(replays) / 3)
