"""examples/ppo_gridnet_report.py: its tables on hand-made run folders worked by hand, the errors that name bad
input, and the recorded campaign's README against the tables its own files give."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest
from scipy import stats as sps

ROOT = Path(__file__).parents[2]
SPEC = importlib.util.spec_from_file_location("ppo_gridnet_report", ROOT / "examples" / "ppo_gridnet_report.py")
assert SPEC is not None and SPEC.loader is not None
rep = importlib.util.module_from_spec(SPEC)
sys.modules["ppo_gridnet_report"] = rep  # dataclasses look their module up there
SPEC.loader.exec_module(rep)

ARGS = {"seed": 1, "num_envs": 2, "map": "maps/8x8/basesWorkers8x8.xml", "out": "x", "threads": 1, "eval_games": 4}


def make_run(folder: Path, seed: int, log: list[dict], wins: dict[str, tuple[int, int, int]] | None = None) -> Path:
    """A run folder: ``log`` rows (only the fields the report reads) and, with ``wins``, an eval.json whose AI rows
    have (wins, draws, losses)."""
    folder.mkdir(parents=True)
    (folder / "args.json").write_text(json.dumps({**ARGS, "seed": seed, "out": str(folder)}))
    (folder / "log.jsonl").write_text("".join(json.dumps(row) + "\n" for row in log))
    if wins is not None:
        results = {
            ai: {"games": w + d + lo, "wins": w, "draws": d, "losses": lo, "win_rate": w / (w + d + lo)}
            for ai, (w, d, lo) in wins.items()
        }
        (folder / "eval.json").write_text(json.dumps({"global_step": log[-1]["global_step"], "results": results}))
    return folder


def row(step: int, sps_: int, cpu: float, episodes: int, ret: float | None, wins: dict[str, list[int]]) -> dict:
    return {
        "global_step": step,
        "sps": sps_,
        "cpu_s": cpu,
        "episodes": episodes,
        "episodic_return": ret,
        "wins_by_opponent": wins,
    }


@pytest.fixture
def campaign(tmp_path: Path) -> Path:
    # two seeds of two updates of 1,000 env steps; seed 2 not evaluated
    make_run(
        tmp_path / "8x8_seed_1",
        1,
        [
            row(1000, 500, 1.5, 2, 10.0, {"passiveAI": [1, 1], "workerRushAI": [0, 1]}),
            row(2000, 1000, 0.5, 1, 40.0, {"passiveAI": [1, 1], "workerRushAI": [0, 0]}),
        ],
        {"passiveAI": (4, 0, 0), "workerRushAI": (1, 1, 2)},
    )
    make_run(
        tmp_path / "8x8_seed_2",
        2,
        [
            row(1000, 250, 2.0, 0, None, {"passiveAI": [0, 0], "workerRushAI": [0, 0]}),
            row(2000, 250, 2.0, 1, 20.0, {"passiveAI": [0, 0], "workerRushAI": [1, 1]}),
        ],
    )
    return tmp_path


def test_runs_table_sums_the_updates_own_timings(campaign):
    lines = rep.runs_table(rep.find_runs([campaign]))
    # seed 1: 1000/500 + 1000/1000 = 3 s wall, 2 CPU s; seed 2: 8 s wall, 4 CPU s (hours to 2 places: 0.00)
    assert lines[2] == "| 1 | 2 | 2,000 | 0.00 | 0.00 | 750 | 2,000 steps |"
    assert lines[3] == "| 2 | 2 | 2,000 | 0.00 | 0.00 | 250 | no |"


def test_runs_table_hours(tmp_path):
    make_run(tmp_path / "r", 1, [row(3_600_000, 1000, 7200.0, 0, None, {"passiveAI": [0, 0]})])
    assert rep.runs_table(rep.find_runs([tmp_path / "r"]))[2] == "| 1 | 1 | 3,600,000 | 1.00 | 2.00 | 1,000 | no |"


def test_curve_pools_seeds_per_block(campaign):
    runs = rep.find_runs([campaign])
    one = rep.curve_table(runs, block=1000)
    # block 0 (steps 1-1000): seed 1's first update; block 1: both seeds' second updates and seed 2's empty first
    assert one[2] == "| 0-0.001 M | 0.50 (1/2) | 1/1 | 0/1 | 10.0 |"
    assert one[3] == "| 0.001-0.002 M | 1.00 (2/2) | 1/1 | 1/1 | 30.0 |"
    both = rep.curve_table(runs, block=2000)
    # returns weighted by episodes: (2 * 10 + 40 + 20) / 4 = 20
    assert both[2:] == ["| 0-0.002 M | 0.75 (3/4) | 2/2 | 1/2 | 20.0 |"]
    with pytest.raises(ValueError, match="--block must be >= 1"):
        rep.curve_table(runs, block=0)


def test_curve_last_block_ends_at_the_last_step(tmp_path):
    wins = {"passiveAI": [1, 1]}
    make_run(tmp_path / "r", 1, [row(600, 500, 1.0, 1, 5.0, wins), row(1200, 500, 1.0, 1, 5.0, wins)])
    lines = rep.curve_table(rep.find_runs([tmp_path / "r"]), block=1000)
    assert [line.split(" | ")[0] for line in lines[2:]] == ["| 0-0.001 M", "| 0.001-0.0012 M"]


def test_heldout_file_can_be_named(campaign, capsys):
    other = {"workerRushAI": {"games": 4, "wins": 3, "draws": 0, "losses": 1, "win_rate": 0.75}}
    (campaign / "8x8_seed_2" / "eval_3000.json").write_text(json.dumps({"global_step": 2000, "results": other}))
    rep.main([str(campaign), "--heldout", "eval_3000.json"])
    out = capsys.readouterr().out
    assert "### Held-out win rates (eval_3000.json)" in out
    assert "| `workerRushAI` | 0.75 | 0.75 (one seed) | 0.75 (3/4)" in out
    assert "Not evaluated yet (no eval_3000.json): seeds 1." in out
    for bad in ("../eval.json", "sub/eval.json", ".."):
        with pytest.raises(ValueError, match="--heldout takes the name of a file"):
            rep.find_runs([campaign], heldout=bad)
    (campaign / "8x8_seed_1" / "eval_3000.json").write_text("{not json")
    with pytest.raises(ValueError, match=r"eval_3000\.json: not a held-out evaluation"):
        rep.find_runs([campaign], heldout="eval_3000.json")


def test_heldout_table_per_seed_mean_and_pooled(tmp_path):
    log = [row(1000, 500, 1.0, 0, None, {"passiveAI": [0, 0]})]
    make_run(tmp_path / "a", 1, log, {"workerRushAI": (1, 1, 2)})  # 0.25
    make_run(tmp_path / "b", 2, log, {"workerRushAI": (3, 0, 1)})  # 0.75
    lines = rep.heldout_table(rep.find_runs([tmp_path]))
    half = sps.t.ppf(0.975, 1) * 0.5**0.5 * 0.5 / 2**0.5  # t(1) * sd / sqrt(n), sd of (0.25, 0.75)
    assert half > 0.5  # so the interval is clipped to [0, 1]
    low, high = rep.wilson(4, 8)
    assert lines[0].startswith("| scripted AI | seed 1 | seed 2 | mean over seeds")
    pooled = f"0.50 (4/8) [{low:.2f}, {high:.2f}]"
    assert lines[2] == f"| `workerRushAI` | 0.25 | 0.75 | 0.50 [0.00, 1.00] | {pooled} | 1 / 3 |"


def test_heldout_table_names_runs_not_evaluated(campaign):
    lines = rep.heldout_table(rep.find_runs([campaign]))
    assert lines[-1] == "Not evaluated yet (no eval.json): seeds 2."
    assert "| `passiveAI` | 1.00 | 1.00 (one seed) | 1.00 (4/4)" in lines[2]


def test_report_prints_three_tables(campaign, capsys):
    rep.main([str(campaign), "--block", "1000"])
    out = capsys.readouterr().out
    assert [line for line in out.splitlines() if line.startswith("### ")] == [
        "### Runs",
        "### Training curve (finished training episodes per 1,000 env steps, all seeds)",
        "### Held-out win rates",
    ]


def test_bad_input_is_named(tmp_path, capsys):
    with pytest.raises(ValueError, match="no run folders"):
        rep.find_runs([tmp_path])
    with pytest.raises(SystemExit):
        rep.main([str(tmp_path)])
    assert "error: no run folders" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "args.json").write_text(json.dumps(ARGS))
    with pytest.raises(ValueError, match=r"no log\.jsonl"):
        rep.find_runs([tmp_path / "empty"])
    (tmp_path / "empty" / "log.jsonl").write_text("\n")
    with pytest.raises(ValueError, match=r"log\.jsonl is empty"):
        rep.find_runs([tmp_path / "empty"])
    log = [row(1000, 500, 1.0, 0, None, {"passiveAI": [0, 0]})]
    make_run(tmp_path / "c" / "s1", 1, log)
    make_run(tmp_path / "c" / "s1b", 1, log)
    with pytest.raises(ValueError, match="two runs share a seed"):
        rep.find_runs([tmp_path / "c"])
    d = make_run(tmp_path / "d" / "s2", 2, log)
    make_run(tmp_path / "d" / "s3", 3, log)
    (d / "args.json").write_text(json.dumps({**ARGS, "seed": 2, "num_envs": 48}))
    with pytest.raises(ValueError, match="differ in 'num_envs'"):
        rep.find_runs([tmp_path / "d"])


def test_recorded_campaign():
    """docs/results/ppo_gridnet: three seeds of at least 10 M env steps on 8x8, each final model evaluated on 100
    held-out games against every scripted AI to 2,000 steps and to 3,000, and its README holding the tables its files
    give."""
    import torch

    from microrts_env.gridnet.microrts_ai import AI_CLASSES

    folder = ROOT / "docs" / "results" / "ppo_gridnet"
    runs = rep.find_runs([folder])
    assert [r.seed for r in runs] == [1, 2, 3]
    for r in runs:
        assert r.args["map"] == "maps/8x8/basesWorkers8x8.xml" and r.args["total_timesteps"] >= 10_000_000
        batch = r.args["num_envs"] * r.args["num_steps"]
        assert [row["global_step"] for row in r.log] == [batch * (u + 1) for u in range(len(r.log))]
        assert not (r.path / "checkpoint.pt").exists(), "a finished run's checkpoint is not kept"
        saved = torch.load(r.path / "agent.pt", weights_only=True)
        assert saved["global_step"] == r.log[-1]["global_step"] == (r.args["total_timesteps"] // batch) * batch
        assert r.heldout is not None and r.heldout["global_step"] == saved["global_step"]
        assert r.heldout["model"] == "agent.pt" and r.heldout["policy"] == "sampled"
        assert list(r.heldout["results"]) == list(AI_CLASSES)
        for row in r.heldout["results"].values():
            assert row["games"] == 100 and row["wins"] + row["draws"] + row["losses"] == 100
    longer = rep.find_runs([folder], heldout="eval_3000.json")  # the same games played on to 3,000 steps
    for r, r3000 in zip(runs, longer, strict=True):
        assert r3000.heldout["max_steps"] == 3000 and r3000.heldout["global_step"] == r.heldout["global_step"]
        for ai, row in r3000.heldout["results"].items():
            assert row["games"] == 100 and row["wins"] >= r.heldout["results"][ai]["wins"]  # a win stays a win
    readme = (folder / "README.md").read_text()
    tables = rep.report(runs) + "\n".join(rep.heldout_table(longer, "eval_3000.json"))
    missing = [line for line in tables.splitlines() if line.startswith("|") and line not in readme]
    assert not missing, "README.md lacks these lines of the report's tables:\n" + "\n".join(missing)
