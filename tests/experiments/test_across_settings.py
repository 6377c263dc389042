"""``python -m experiments aggregate``: arms compared across settings from campaign folders' ``heldout.json``,
checked on folders built by hand (scores, hit-point ranges and probabilities worked out below) and against the
recorded aggregate in ``docs/results/aggregate``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import experiments.__main__ as experiments_main
from bt_gp import Config
from experiments.commands.aggregate import aggregate, hp_range, read_setting

ROOT = Path(__file__).resolve().parents[2]
RECORDED = ROOT / "docs" / "results" / "aggregate"


def _campaign(folder: Path, scenario: str, f_base: dict[str, list[float]]) -> Path:
    """A campaign folder as a report leaves it: run folders with their config, and ``heldout.json``."""
    entries = []
    for arm, values in f_base.items():
        for seed, value in enumerate(values, start=1):
            run = folder / f"{arm}_s{seed}"
            run.mkdir(parents=True)
            cfg = Config.from_dict({"seed": seed, "env": {"scenario": scenario}})
            (run / "config.toml").write_text(cfg.to_toml())
            entries.append({"run": run.name, "seed": seed, "f_base_mean": value, "win_rate": 0.0})
    (folder / "heldout.json").write_text(json.dumps(entries))
    return folder


def test_the_hit_point_range_is_both_teams_starting_hp(tmp_path):
    # the paper scenario under the original unit table: Blue Heavy (4 hp) and Ranged (1); Red four Lights (4 each)
    # and a Base (10): H = 4 + 1 + 16 + 10 = 31
    folder = _campaign(tmp_path / "c", "default", {"gp_only": [0.0]})
    assert hp_range(folder / "gp_only_s1") == 31


def test_scores_and_probabilities_worked_by_hand(tmp_path):
    a = read_setting("a", [_campaign(tmp_path / "a", "default", {"gp_only": [1.0, 1.0], "gate": [2.0, 1.0]})])
    b = read_setting("b", [_campaign(tmp_path / "b", "default", {"gp_only": [0.0, 4.0], "gate": [-31.0, 31.0]})])
    assert a["f_base"] == {"gp_only": [1.0, 1.0], "gate": [2.0, 1.0]} and a["hp_range"] == 31
    out = aggregate({"a": a, "b": b}, ["gate"], "gp_only", reps=200, seed=0)
    gate = out["arms"]["gate"]
    # a: gate (2, 1) against gp_only (1, 1): pairs 1, 1, 0.5, 0.5 -> 0.75
    # b: gate (-31, 31) against (0, 4): pairs 0, 0, 1, 1 -> 0.5; overall the mean over settings
    assert gate["p_improvement_per_setting"] == {"a": 0.75, "b": 0.5}
    assert gate["p_improvement"][0] == pytest.approx(0.625)
    # normalised (F + 31) / 62: gate's runs 33/62, 32/62, 0, 1 -> IQM of four cuts one each end: (32 + 33) / 124
    assert gate["iqm"][0] == pytest.approx(65 / 124)
    low, high = gate["p_improvement"][1:]
    assert 0 <= low <= 0.625 <= high <= 1
    assert "p_improvement" not in out["arms"]["gp_only"]


def test_folders_of_one_setting_pool_their_arms(tmp_path):
    first = _campaign(tmp_path / "first", "heavies_near", {"gp_only": [1.0, 2.0]})
    second = _campaign(tmp_path / "second", "heavies_near", {"dqn": [3.0, 4.0], "gate": [0.0, 5.0]})
    setting = read_setting("h", [first, second])
    assert setting["f_base"] == {"gp_only": [1.0, 2.0], "dqn": [3.0, 4.0], "gate": [0.0, 5.0]}
    assert setting["hp_range"] == 23 and setting["dir"] == f"{first},{second}"


def test_the_command_writes_json_and_markdown_and_names_a_missing_arm(tmp_path, capsys):
    _campaign(tmp_path / "a", "default", {"gp_only": [1.0, 2.0], "gate": [5.0, 6.0]})
    _campaign(tmp_path / "b", "heavies_near", {"gp_only": [1.0, 2.0], "gate": [5.0, 6.0], "dqn": [0.0, 0.0]})
    out = tmp_path / "agg"
    argv = ["aggregate", "--setting", f"a={tmp_path / 'a'}", "--setting", f"b={tmp_path / 'b'}", "--out", str(out)]
    assert experiments_main.main(argv) == 0
    result = json.loads((out / "aggregate.json").read_text())
    assert list(result["arms"]) == ["gate", "gp_only"]  # dqn is not in every setting, so it is left out
    assert result["arms"]["gate"]["p_improvement"] == [1.0, 1.0, 1.0]
    text = (out / "aggregate.md").read_text()
    assert "gate beats gp_only: a run of gate scores above a run of gp_only with probability 1.00" in text
    capsys.readouterr()
    assert experiments_main.main([*argv, "--arms", "dqn"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: setting a: no runs of arm(s) dqn") and "its arms: gate, gp_only" in err


@pytest.mark.parametrize(
    "extra,fragment",
    [
        (["--setting", "no_equals_sign"], "expected NAME=DIR"),
        (["--setting", "a={empty}"], "heldout.json does not exist; write the report first"),
        (["--setting", "a={broken}"], "is not a report's heldout.json"),
        (["--setting", "a={good}", "--setting", "a={good}"], "a setting is named twice"),
        (["--setting", "a={good}", "--reps", "0"], "must be at least 1"),
        (["--setting", "a={good},{good}"], "arm gate is in both"),
        (["--setting", "a={good},{heavies}"], "the runs start with different hit points [23, 31]"),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(extra, fragment, tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "heldout.json").write_text('[{"run": "gate_s1"}]')
    _campaign(tmp_path / "good", "default", {"gp_only": [1.0], "gate": [2.0]})
    _campaign(tmp_path / "heavies", "heavies_near", {"dqn": [1.0]})
    names = {k: str(tmp_path / k) for k in ("empty", "broken", "good", "heavies")}
    argv = ["aggregate", *(a.format(**names) for a in extra), "--out", str(tmp_path / "never")]
    try:
        code = experiments_main.main(argv)
    except SystemExit as e:
        code = e.code
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert code == 2 and len(err) == 1 and fragment in err[0], err
    assert not (tmp_path / "never").exists()


@pytest.mark.parametrize("folder", ["aggregate", "aggregate_learned"])
def test_the_recorded_aggregate_recomputes_from_the_recorded_reports(monkeypatch, folder):
    recorded = json.loads((RECORDED.parent / folder / "aggregate.json").read_text())
    monkeypatch.chdir(ROOT)  # the recorded folders are relative to the checkout
    settings = {
        name: read_setting(name, [Path(d) for d in s["dir"].split(",")]) for name, s in recorded["settings"].items()
    }
    arms = [a for a in recorded["arms"] if a != recorded["baseline"]]
    boot = recorded["bootstrap"]
    again = aggregate(settings, arms, recorded["baseline"], boot["reps"], boot["seed"])
    assert json.loads(json.dumps(again)) == recorded
