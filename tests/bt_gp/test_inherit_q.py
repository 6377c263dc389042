"""``rl.inherit_q`` (the Lamarckian arm): an evaluation returns the Q-table its last episode ended with, a child
starts from its first parent's, an elite from its own, checkpoints keep the tables, both evaluation paths agree."""

from __future__ import annotations

import copy
import json
import random
from typing import ClassVar

import numpy as np
import pytest

import bt_gp
import bt_gp.runs.evolution as evolution
from bt_gp import Config, ConfigError, EnvConfig, GateConfig, evaluate_tree
from bt_gp.evaluation.fitness import evaluate_job, start_table
from bt_gp.evaluation.fused import FusedEvaluator
from bt_gp.evaluation.seeds import derive_seed
from bt_gp.evaluation.shim import BTController, make_env
from bt_gp.gate import N_KEYS, N_STATES
from bt_gp.runs.backends import SerialBackend
from microrts_env import EpisodeSpec
from tests.bt_gp.test_evolution import rows, small
from tests.bt_gp.test_fused import random_trees

LAMARCK = GateConfig(inherit_q=True)
ENV_SETTINGS = {"max_cycles": 400}
ENV = EpisodeSpec(**ENV_SETTINGS)


def lamarck(**over) -> Config:
    return Config(lam=0.3, rl=LAMARCK, env=EnvConfig(**ENV_SETTINGS), **over)


def test_inherit_q_is_validated():
    with pytest.raises(ConfigError, match=r"rl\.inherit_q = true needs the gate on"):
        Config.from_dict({"rl": {"enabled": False, "inherit_q": True}})
    with pytest.raises(ConfigError, match=r"rl\.inherit_q must be bool"):
        Config.from_dict({"rl": {"inherit_q": 1}})
    assert Config.from_toml("experiments/configs/paper.toml", ["rl.inherit_q=true"]).rl.inherit_q


def test_start_table_rejects_bad_tables():
    with pytest.raises(ValueError, match="72 x 7 = 504 values, got 3"):
        start_table([0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="finite"):
        start_table([float("nan")] * (N_STATES * N_KEYS))
    assert start_table([0.5] * (N_STATES * N_KEYS)).shape == (N_STATES, N_KEYS)
    with pytest.raises(ValueError, match=r"\(tree, config, seed\[, q0\]\)"):
        evaluate_job(("ACE", lamarck()))


def test_the_table_is_returned_only_with_inherit_q():
    tree = "Selector2(Sequence2(CFE, ACE), ACB)"
    assert evaluate_tree(tree, lamarck(), 1).q_table is not None
    plain = evaluate_tree(tree, Config(lam=0.3, env=EnvConfig(**ENV_SETTINGS)), 1)
    assert plain.q_table is None and "q_table" not in plain.to_dict()


def test_an_inherited_table_continues_the_parents_episode():
    """Hand-checkable: starting an evaluation from the table episode 1 ended with is exactly the fused path's
    second episode without a reset (``carry_q=True``), and the returned table is the one that episode ended
    with. Starting from zeros is a different game for at least one of these trees."""
    fused = FusedEvaluator(ENV)
    differs = 0
    for tree in random_trees(8, seed=21) + ["Selector2(Sequence2(CFE, ACE), ACB)"]:
        parent = evaluate_tree(tree, lamarck(), 7)
        fused.play(tree, LAMARCK, derive_seed(7, 0))
        assert tuple(fused.q.ravel().tolist()) == parent.q_table
        child = evaluate_tree(tree, lamarck(), 8, q0=parent.q_table)
        continued = fused.play(tree, LAMARCK, derive_seed(8, 0), carry_q=True)
        assert (child.f_base, child.total_reward, child.length) == (
            continued.f_base,
            continued.total_reward,
            continued.length,
        )
        assert child.q_table == tuple(fused.q.ravel().tolist())
        fresh = evaluate_tree(tree, lamarck(), 8)
        differs += (fresh.total_reward, fresh.q_table) != (child.total_reward, child.q_table)
    assert differs > 0


@pytest.mark.parametrize("carry", [False, True])
def test_both_paths_agree_from_an_inherited_table(carry):
    gate = GateConfig(inherit_q=True, carry_q=carry)
    q0 = tuple(np.random.default_rng(0).normal(0, 0.5, N_STATES * N_KEYS).tolist())
    for tree in random_trees(5, seed=4):
        c = Config(lam=0.3, episodes=2, rl=gate, env=EnvConfig(max_cycles=600))
        a, b = evaluate_tree(tree, c, 5, q0), evaluate_tree(tree, c.replace(fused=False), 5, q0)
        assert a == b, tree


def test_env_api_controller_starts_from_q0():
    tree = "Selector2(Sequence2(CFE, ACE), MTCA)"
    q0 = np.full((N_STATES, N_KEYS), 0.25)
    env = make_env(ENV)
    ctl = BTController(tree, LAMARCK)
    a = ctl.play(env, 3, q0=q0)
    b = FusedEvaluator(ENV).play(tree, LAMARCK, 3, q0=q0)
    assert (a.f_base, a.total_reward, a.length) == (b.f_base, b.total_reward, b.length)
    assert q0[0, 0] == 0.25  # the caller's table is copied, not updated


def test_children_carry_the_first_parents_table():
    """DEAP's operators change clones in place: subtree crossover returns (changed clone of the first parent, ...)
    and ``varOr`` keeps the first; mutation changes its clone; ``staticLimit`` falls back to a copy of a parent,
    whose table it carries with its tree."""
    tb = bt_gp.toolbox(Config(height_limit=6))
    random.seed(2)
    a, b = tb.population(2)
    a.q_table, b.q_table = (1.0,) * 504, (2.0,) * 504
    for _ in range(20):
        child, other = tb.mate(tb.clone(a), tb.clone(b))
        assert child.q_table is a.q_table and other.q_table is b.q_table
        (mutant,) = tb.mutate(tb.clone(b))
        assert mutant.q_table is b.q_table
    assert copy.deepcopy(a).q_table is a.q_table  # shared, not copied (it is never mutated)


class Recorder(SerialBackend):
    """The serial backend, remembering every call's jobs and results."""

    calls: ClassVar[list] = []

    def map(self, jobs):
        results = super().map(jobs)
        Recorder.calls.append((list(jobs), results))
        return results


def test_offspring_start_from_a_parents_table_and_elites_from_their_own(monkeypatch, tmp_path):
    Recorder.calls = []
    monkeypatch.setattr(evolution, "make_backend", lambda config: Recorder())
    cfg = small(lam=0.3, reevaluate_elites=True, rl={"inherit_q": True})
    evolution.run(cfg, tmp_path / "r")
    assert len(Recorder.calls) == cfg.generations + 1
    assert all(job[3] is None for job in Recorder.calls[0][0])  # generation 0 starts from zeros
    for (jobs, _), (prev_jobs, prev_results) in zip(Recorder.calls[1:], Recorder.calls[:-1], strict=True):
        ended = {}  # tree -> the tables its evaluations of the previous generation ended with
        for job, result in zip(prev_jobs, prev_results, strict=True):
            ended.setdefault(tuple(job[0]), []).append(tuple(result["q_table"]))
        tables = {t for ts in ended.values() for t in ts}
        for i, job in enumerate(jobs):
            assert job[3] in tables  # every start table is one a parent ended with
            if i < cfg.elites:
                assert job[3] in ended[tuple(job[0])]  # an elite starts from its own


@pytest.mark.parametrize("gate", [{}, {"kind": "dqn", "hidden": 4}], ids=["tabular", "dqn"])
def test_lamarckian_resume_equals_uninterrupted(tmp_path, gate):
    """The tables (a learned gate's weights) are kept in checkpoints as JSON: a resumed run is the uninterrupted
    one; generation 0 starts afresh in both arms, later generations differ from the Baldwinian arm."""
    cfg = small(generations=5, lam=0.3, rl={"inherit_q": True, **gate})
    evolution.run(cfg, tmp_path / "full")

    def stop_at_3(row, total):
        if row["gen"] == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        evolution.run(cfg, tmp_path / "cut", progress=stop_at_3)
    saved = json.loads((tmp_path / "cut" / "checkpoint.json").read_text())
    n = cfg.rl.n_weights()
    assert saved["generation"] == 3 and all(len(p["q_table"]) == n for p in saved["population"] + [saved["best"]])
    evolution.run(cfg, tmp_path / "cut", resume=True)
    assert rows(tmp_path / "cut") == rows(tmp_path / "full")
    full = json.loads((tmp_path / "full" / "checkpoint.json").read_text())
    cut = json.loads((tmp_path / "cut" / "checkpoint.json").read_text())
    assert cut["population"] == full["population"] and cut["best"] == full["best"]
    baldwin = tmp_path / "baldwin"
    evolution.run(small(generations=5, lam=0.3, rl=gate), baldwin)
    assert rows(baldwin)[0] == rows(tmp_path / "full")[0]  # generation 0: everyone starts afresh
    assert rows(baldwin) != rows(tmp_path / "full")
    assert "q_table" not in json.loads((baldwin / "checkpoint.json").read_text())["population"][0]
