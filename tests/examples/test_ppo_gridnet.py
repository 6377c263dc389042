"""examples/ppo_gridnet.py: the masked per-cell heads against torch's own categoricals, a few-update run and its
files, a stopped-and-resumed run equal to an uninterrupted one, the held-out evaluation's output and seeds, the
agent on maps of other sizes, and bad arguments."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from torch.distributions import Categorical

from microrts_env.gridnet import MicroRTSGridModeVecEnv, microrts_ai

SPEC = importlib.util.spec_from_file_location("ppo_gridnet", Path(__file__).parents[2] / "examples" / "ppo_gridnet.py")
assert SPEC is not None and SPEC.loader is not None
ppo = importlib.util.module_from_spec(SPEC)
sys.modules["ppo_gridnet"] = ppo  # dataclasses look their module up there
SPEC.loader.exec_module(ppo)

MAP = "maps/8x8/basesWorkers8x8.xml"
TIMING = {"sps", "env_s", "policy_s", "update_s", "cpu_s"}  # the only fields two equal runs may differ in
TINY = ["--num-envs", "3", "--num-steps", "32", "--max-steps", "40", "--num-minibatches", "2", "--update-epochs", "2"]


def run(tmp: Path, *extra: str) -> None:
    ppo.main([*TINY, "--out", str(tmp), *extra])


def rows(path: Path) -> list[dict]:
    return [{k: v for k, v in json.loads(line).items() if k not in TIMING} for line in path.read_text().splitlines()]


def test_heads_sample_legal_values_with_torchs_log_probabilities():
    envs = MicroRTSGridModeVecEnv(0, 2, ai2s=[microrts_ai.workerRushAI] * 2, map_path=MAP)
    envs.reset()
    mask = torch.from_numpy(envs.get_action_mask()).bool()
    source = envs.source_unit_mask.astype(bool)
    torch.manual_seed(0)
    logits = torch.randn(2, 64, 78)
    action, logprob, entropy = ppo.act(logits, mask)
    offsets = np.cumsum([0, *ppo.SPLITS])
    expected_lp, expected_ent = torch.zeros(2), torch.zeros(2)
    for e, c in zip(*np.nonzero(source), strict=True):
        for k, n in enumerate(ppo.SPLITS):
            legal = mask[e, c, offsets[k] : offsets[k] + n]
            if legal.any():
                assert legal[action[e, c, k]], (e, c, k)  # a sampled value is a legal one
                d = Categorical(logits=logits[e, c, offsets[k] : offsets[k] + n][legal])
                expected_lp[e] += d.log_prob(legal[: action[e, c, k]].sum())
                expected_ent[e] += d.entropy()
    assert source.sum() == 4  # in each env player 0's base and worker, both idle at time 0
    torch.testing.assert_close(logprob, expected_lp)
    torch.testing.assert_close(entropy, expected_ent)
    _, lp_again, _ = ppo.act(logits, mask, action)
    torch.testing.assert_close(lp_again, logprob)


def test_few_updates_run_writes_its_files(tmp_path):
    run(tmp_path, "--total-timesteps", "288", "--checkpoint-every", "2")
    log = [json.loads(line) for line in (tmp_path / "log.jsonl").read_text().splitlines()]
    assert [r["update"] for r in log] == [1, 2, 3]
    assert [r["global_step"] for r in log] == [96, 192, 288]
    assert sum(r["episodes"] for r in log) >= 3  # every game reaches max_steps 40 within 96 steps
    assert {"sps", "episodic_return", "win_rate", "pg_loss", "v_loss", "entropy", "approx_kl"} <= set(log[-1])
    ck = torch.load(tmp_path / "checkpoint.pt", weights_only=True)
    assert ck["update"] == 3 and ck["global_step"] == 288
    assert {"model", "optimizer", "torch_rng", "games"} <= set(ck)
    assert torch.load(tmp_path / "agent.pt", weights_only=True)["model"].keys() == ck["model"].keys()
    assert not list(tmp_path.glob("*.tmp"))


def test_resumed_run_equals_an_uninterrupted_one(tmp_path):
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    run(whole, "--total-timesteps", "384", "--checkpoint-every", "2")
    run(parts, "--total-timesteps", "384", "--checkpoint-every", "2", "--stop-after", "1")  # mid-episode
    assert len(rows(parts / "log.jsonl")) == 1 and not (parts / "agent.pt").exists()
    ppo.main(["--resume", str(parts)])
    assert rows(parts / "log.jsonl") == rows(whole / "log.jsonl")
    assert sum(r["episodes"] for r in rows(whole / "log.jsonl")) > 0
    a = torch.load(whole / "agent.pt", weights_only=True)["model"]
    b = torch.load(parts / "agent.pt", weights_only=True)["model"]
    for name in a:
        assert torch.equal(a[name], b[name]), name


def test_eval_writes_rates_and_intervals(tmp_path):
    run(tmp_path, "--total-timesteps", "96")
    ppo.main(["--eval", str(tmp_path), "--eval-games", "3", "--eval-ais", "passiveAI,workerRushAI"])
    report = json.loads((tmp_path / "eval.json").read_text())
    assert report["policy"] == "sampled" and report["games_per_ai"] == 3
    assert list(report["results"]) == ["passiveAI", "workerRushAI"]
    for r in report["results"].values():
        assert r["wins"] + r["draws"] + r["losses"] == 3
        for label in ("win", "draw", "loss"):
            lo, hi = r[f"{label}_ci95"]
            assert lo <= r[f"{label}_rate"] <= hi
    assert report["results"]["workerRushAI"]["losses"] >= 1  # an untrained policy does not stop the rush
    one = tmp_path / "eval_1_step.json"
    ppo.main(
        ["--eval", str(tmp_path), "--eval-games", "2", "--eval-ais", "passiveAI", "--eval-max-steps", "1"]
        + ["--eval-out", str(one)]
    )
    assert json.loads(one.read_text())["results"]["passiveAI"]["draws"] == 2  # no game ends in its first cycle
    assert json.loads((tmp_path / "eval.json").read_text()) == report  # the first evaluation is kept


def test_bad_arguments_are_named(tmp_path):
    with pytest.raises(ValueError, match="coacAI"):
        ppo.parse_args(["--opponents", "workerRushAI,coacAI"])
    with pytest.raises(ValueError, match="reward-weight"):
        ppo.parse_args(["--reward-weight", "1,2"])
    with pytest.raises(ValueError, match="--total-timesteps"):
        ppo.parse_args(["--resume", str(tmp_path), "--total-timesteps", "5"])
    with pytest.raises(ValueError, match="--map"):
        ppo.parse_args(["--eval", str(tmp_path), "--eval-games", "5", "--map", "maps/16x16/basesWorkers16x16.xml"])
    with pytest.raises(ValueError, match="give --eval DIR too"):
        ppo.parse_args(["--eval-out", str(tmp_path / "e.json")])
    with pytest.raises(FileNotFoundError, match="no folder"):
        ppo.main(["--eval", str(tmp_path), "--eval-out", str(tmp_path / "missing" / "e.json")])
    (tmp_path / "args.json").write_text(json.dumps({"out": str(tmp_path)}))
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        ppo.main(["--resume", str(tmp_path)])


@pytest.mark.parametrize("height, width", [(8, 8), (10, 10), (9, 8), (16, 12)])
def test_the_agent_fits_any_map_size(height, width):
    logits, value = ppo.Agent(height, width)(torch.zeros((2, height, width, 27), dtype=torch.uint8))
    assert logits.shape == (2, height * width, 78) and value.shape == (2,)


def test_evaluation_games_are_not_training_games():
    training = {ppo.derive_seed(seed, 0, i) for seed in (1, 2, 3) for i in range(64)}
    held_out = {ppo.heldout_seed(seed, k) for seed in (1, 2, 3) for k in range(11 * 100 + 1)}
    assert not training & held_out
