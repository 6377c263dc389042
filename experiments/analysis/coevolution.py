"""Held-out scores of a coevolution run's final bests (``bt_gp.runs.coevolution``): Blue's final best against every
scripted opponent (the tactical policies, ``layout.SCRIPTED_POLICIES``: the one-team env, Red scripted) and the
two final bests against each other (the two-team env), on fresh episodes evolution never saw (the held-out seeds,
``bt_gp.heldout_seed(run seed, k)``), and Blue's final best on the transfer settings (``experiments.analysis.transfer``,
against the run's ``env.opponent``, the scripted Red of the one-team env). Red's final best has no scripted score:
the envs script Red only."""

from __future__ import annotations

import dataclasses
import statistics
from pathlib import Path
from typing import Any

from bt_gp import heldout_seed
from bt_gp.config import Config
from bt_gp.evaluation.pair import SIDES
from bt_gp.evaluation.pair_fitness import evaluate_pair
from bt_gp.runs import rundir
from bt_gp.runs.coevolution import final_bests
from microrts_env.engine.layout import SCRIPTED_POLICIES

from .heldout import score_tree
from .stats import mean_ci
from .transfer import transfer_scores

HELDOUT_FILE = "coevolution_heldout.json"
"""What :func:`score_run` writes beside the run's logs."""


def _summary(f_base: list[float], wins: list[float]) -> dict[str, Any]:
    """``episodes``, ``f_base_mean``, ``f_base_std``, ``f_base_ci95`` (a 95% t-interval) and ``win_rate``."""
    mean, lo, hi = mean_ci(f_base)
    return {
        "episodes": len(f_base),
        "f_base_mean": mean,
        "f_base_std": statistics.stdev(f_base) if len(f_base) > 1 else 0.0,
        "f_base_ci95": [lo, hi],
        "win_rate": statistics.fmean(wins),
    }


def scripted_scores(tree: str, config: Config, episodes: int) -> dict[str, dict[str, Any]]:
    """``tree`` playing Blue against each scripted policy on ``episodes`` held-out episodes (``heldout.score_tree``
    with that opponent in every episode): per opponent, ``heldout.score_tree``'s summary."""
    out = {}
    for name in SCRIPTED_POLICIES:
        env = dataclasses.replace(config.env, opponent=name, opponents=[])
        out[name] = score_tree(tree, config.replace(env=env), config.seed, episodes)
    return out


def pair_scores(
    blue: str, red: str, config: Config, episodes: int, red_config: Config | None = None
) -> dict[str, dict[str, Any]]:
    """Blue's tree against Red's on ``episodes`` held-out episodes (episode k: ``evaluate_pair`` of one episode with
    seed ``heldout_seed(config.seed, k)``, Red with its own ``red_config``, None: ``config``), from each side's
    perspective."""
    one = config.replace(episodes=1)
    pairs = [evaluate_pair(blue, red, one, heldout_seed(config.seed, k), red_config) for k in range(episodes)]
    return {SIDES[s]: _summary([p[s].f_base for p in pairs], [p[s].wins for p in pairs]) for s in range(len(SIDES))}


def score_run(out: str | Path, episodes: int = 100) -> dict[str, Any]:
    """The held-out scores of the coevolution run in ``out`` (its ``config.toml`` and ``best.json``), also written
    to ``out/coevolution_heldout.json``: ``seed``, ``blue_tree``, ``red_tree``, ``scripted`` (Blue's final best per
    scripted opponent), ``pair`` (the final bests against each other, per side) and ``transfer`` (Blue's final best
    on the transfer settings of ``experiments.analysis.transfer`` against ``env.opponent``)."""
    out = Path(out)
    config = rundir.read_config(out)
    blue, red = final_bests(out)
    result = {
        "seed": config.seed,
        "blue_tree": blue,
        "red_tree": red,
        "scripted": scripted_scores(blue, config, episodes),
        "pair": pair_scores(blue, red, config, episodes),
        "transfer": transfer_scores((blue, config, episodes)),
    }
    rundir.write_atomic(out / HELDOUT_FILE, rundir.best_json(result))
    return result
