"""Held-out scores of a coevolution run's final bests (``bt_gp.runs.coevolution``): Blue's final best against every
scripted opponent (the tactical policies, ``layout.SCRIPTED_POLICIES``: the one-team env, Red scripted) and the
two final bests against each other (the two-team env), on fresh episodes evolution never saw (the held-out seeds,
``bt_gp.heldout_seed(run seed, k)``). Red's final best has no scripted score: the envs script Red only."""

from __future__ import annotations

import dataclasses
import statistics
from pathlib import Path
from typing import Any

from bt_gp import heldout_evaluations, heldout_seed
from bt_gp.config import Config
from bt_gp.evaluation.pair import SIDES
from bt_gp.evaluation.pair_fitness import evaluate_pair
from bt_gp.runs import rundir
from bt_gp.runs.coevolution import final_bests
from microrts_env.engine.layout import SCRIPTED_POLICIES

HELDOUT_FILE = "coevolution_heldout.json"
"""What :func:`score_run` writes beside the run's logs."""


def _summary(f_base: list[float], wins: list[float]) -> dict[str, Any]:
    return {
        "episodes": len(f_base),
        "f_base_mean": statistics.fmean(f_base),
        "f_base_std": statistics.stdev(f_base) if len(f_base) > 1 else 0.0,
        "win_rate": statistics.fmean(wins),
    }


def scripted_scores(tree: str, config: Config, episodes: int) -> dict[str, dict[str, Any]]:
    """``tree`` playing Blue against each scripted policy on ``episodes`` held-out episodes (``heldout_evaluations``
    with that opponent): per opponent, ``episodes``, ``f_base_mean``, ``f_base_std``, ``win_rate``."""
    out = {}
    for name in SCRIPTED_POLICIES:
        env = dataclasses.replace(config.env, opponent=name, opponents=[])
        evs = heldout_evaluations(tree, config.replace(env=env), config.seed, episodes)
        out[name] = _summary([e.f_base for e in evs], [e.wins for e in evs])
    return out


def pair_scores(blue: str, red: str, config: Config, episodes: int) -> dict[str, dict[str, Any]]:
    """Blue's tree against Red's on ``episodes`` held-out episodes (episode k: ``evaluate_pair`` of one episode with
    seed ``heldout_seed(run seed, k)``), from each side's perspective."""
    one = config.replace(episodes=1)
    pairs = [evaluate_pair(blue, red, one, heldout_seed(config.seed, k)) for k in range(episodes)]
    return {SIDES[s]: _summary([p[s].f_base for p in pairs], [p[s].wins for p in pairs]) for s in range(len(SIDES))}


def score_run(out: str | Path, episodes: int = 100) -> dict[str, Any]:
    """The held-out scores of the coevolution run in ``out`` (its ``config.toml`` and ``best.json``), also written
    to ``out/coevolution_heldout.json``: ``seed``, ``blue_tree``, ``red_tree``, ``scripted`` (Blue's final best per
    scripted opponent) and ``pair`` (the final bests against each other, per side)."""
    out = Path(out)
    config = rundir.read_config(out)
    blue, red = final_bests(out)
    result = {
        "seed": config.seed,
        "blue_tree": blue,
        "red_tree": red,
        "scripted": scripted_scores(blue, config, episodes),
        "pair": pair_scores(blue, red, config, episodes),
    }
    rundir.write_atomic(out / HELDOUT_FILE, rundir.best_json(result))
    return result
