"""Held-out scores of evolution runs: every run's final best tree, and the best of every K-th generation (for the
curves), re-played on fresh episodes from the held-out stream (``bt_gp.evaluation.fitness.heldout_seed``), which
evolution never draws from. Training fitness is one noisy episode, and the logged best is the best of many such draws;
these are the numbers a result is reported with.

``heldout.json`` (written by ``python -m experiments report``) holds one object per run: ``run`` (the run folder,
relative to the file's folder), ``config`` (the group label), ``seed``, ``tree``, ``episodes``, ``f_base_mean``,
``f_base_std``, ``f_base_ci95``, ``fitness_mean``, ``fitness_ci95``, ``win_rate``, ``length_mean``,
``total_reward_mean``, what evolution logged for the same tree (``train_f_base``, ``train_fitness``), and
``curve`` (per re-scored generation: ``gen``, ``f_base_mean``, ``fitness_mean``, ``win_rate``). Every re-play
starts afresh (a zero Q-table, or a learned gate's weights drawn from the episode's seed: the tree alone); a
Lamarckian run's entry (``rl.inherit_q``) also has ``inherited``: the same summary with every episode started from
the final best's own table or weights (from the run's final checkpoint; None if the checkpoint does not hold it).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from bt_gp.config import Config
from bt_gp.evaluation.fitness import heldout_evaluations
from bt_gp.runs import rundir

from .stats import mean_ci


def curve_generations(last_gen: int, points: int = 20) -> list[int]:
    """Generations 0, K, 2K, ..., ``last_gen`` with K = ``max(1, last_gen // points)`` (the last always included)."""
    step = max(1, last_gen // max(points, 1))
    gens = list(range(0, last_gen + 1, step))
    return gens if gens[-1] == last_gen else gens + [last_gen]


def score_tree(
    tree: str, config: Config, run_seed: int, episodes: int, q0: Sequence[float] | None = None
) -> dict[str, Any]:
    """Held-out summary of ``tree`` over ``episodes`` fresh episodes (each started from the Q-table ``q0``,
    zeros if None): means, standard deviations and 95% t-intervals of F_base and F, the win rate (Blue won) and
    the mean length in cycles."""
    evs = heldout_evaluations(tree, config, run_seed, episodes, q0)
    f_base = [e.f_base for e in evs]
    fitness = [e.fitness for e in evs]
    m, lo, hi = mean_ci(f_base)
    fm, flo, fhi = mean_ci(fitness)
    return {
        "episodes": episodes,
        "f_base_mean": m,
        "f_base_std": float(np.std(f_base, ddof=1)) if episodes > 1 else 0.0,
        "f_base_ci95": [lo, hi],
        "fitness_mean": fm,
        "fitness_ci95": [flo, fhi],
        "win_rate": float(np.mean([e.wins for e in evs])),
        "length_mean": float(np.mean([e.length for e in evs])),
        "total_reward_mean": float(np.mean([e.total_reward for e in evs])),
    }


def score_run(path: str, config: Config, rows: Sequence[dict], episodes: int, curve_points: int) -> dict[str, Any]:
    """The held-out entry of one run (without ``run`` and ``config``, which the caller names): its final best
    (the best tree of the last logged generation) and the curve of every K-th generation's best."""
    last = rows[-1]
    final = score_tree(last["best_tree"], config, config.seed, episodes)
    entry = {
        "seed": config.seed,
        "tree": last["best_tree"],
        "generation": last["gen"],
        **final,
        "train_f_base": last["best_f_base"],
        "train_fitness": last["best_fitness"],
    }
    by_gen = {r["gen"]: r for r in rows}
    curve = []
    for g in curve_generations(last["gen"], curve_points):
        if g in by_gen:  # the last generation's best is the final best, scored above
            s = final if g == last["gen"] else score_tree(by_gen[g]["best_tree"], config, config.seed, episodes)
            curve.append(
                {
                    "gen": g,
                    "f_base_mean": s["f_base_mean"],
                    "fitness_mean": s["fitness_mean"],
                    "win_rate": s["win_rate"],
                    "train_fitness": by_gen[g]["best_fitness"],
                }
            )
    entry["curve"] = curve
    if config.rl.inherit_q:
        table = final_table(Path(path), last["best_tree"], last["best_fitness"])
        entry["inherited"] = (
            None if table is None else score_tree(last["best_tree"], config, config.seed, episodes, table)
        )
    return entry


def final_table(run: Path, tree: str, fitness: float) -> list[float] | None:
    """The Q-table of the final best of a Lamarckian run (the individual of the final checkpoint with this tree
    and fitness), or None when the checkpoint does not hold it."""
    try:
        population = rundir.read_checkpoint(run)["population"]
    except (rundir.RunDirError, KeyError):
        return None
    return next(
        (
            p["q_table"]
            for p in population
            if p["tree"] == tree and p["evaluation"]["fitness"] == fitness and "q_table" in p
        ),
        None,
    )


def parallel_map(fn: Callable[[Any], Any], args: Sequence[Any], jobs: int = 0) -> list[Any]:
    """``[fn(a) for a in args]``, in ``jobs`` processes (0: one per core, at most one per item; 1: here)."""
    jobs = jobs or min(len(args), os.cpu_count() or 1)
    if jobs <= 1:
        return [fn(a) for a in args]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(fn, args))


def _score(args: tuple) -> dict[str, Any]:
    return score_run(*args)


def score_runs(
    runs: Sequence[tuple[Path, Config, Sequence[dict]]],
    out: Path,
    labels: Sequence[str],
    episodes: int = 100,
    curve_points: int = 20,
    jobs: int = 0,
) -> list[dict[str, Any]]:
    """Held-out entries of ``runs`` (run folder, config, log rows), in order, named relative to ``out`` and by
    ``labels``; the runs are scored side by side in ``jobs`` processes (0: one per core)."""
    args = [(str(p), c, list(rows), episodes, curve_points) for p, c, rows in runs]
    scored = parallel_map(_score, args, jobs)
    return [
        {"run": os.path.relpath(p, out), "config": name, **entry}
        for (p, _, _), name, entry in zip(runs, labels, scored, strict=True)
    ]
