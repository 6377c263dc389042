"""The Baldwin-effect measures of finished runs (after Fontanari and Santos 2017, who measure the effect
by how fast and how often a population reaches the target rather than by its final score alone).

For every run, the best tree of every ``every``-th generation (``generations.jsonl``'s ``best_tree``; the last
generation always included) is re-played on held-out episodes under the run's own config
(``experiments.analysis.heldout.score_tree``: the gate as the run evolved with it, started afresh). Per run:

- ``curve``: ``gen`` and the held-out ``f_base_mean`` of that generation's best (``final_heldout`` the last's);
- ``generations_to_threshold``: the first re-played generation whose held-out mean reaches ``threshold`` (None
  for a run that never does);
- ``gate_off_heldout``: the final best's held-out mean F_base with the gate off (what the tree alone is worth).

Per arm (a group of runs, ``experiments.analysis.groups.group_runs``): ``generations_to_threshold`` the median
over its runs (a run that never reaches it counts as later than any that does; None when the median run never
does), ``reached_fraction`` the share of runs that reach it, ``gate_off_heldout`` the mean over its runs (and
each run's). ``baldwin.json`` (``python -m experiments baldwin``) holds ``threshold`` (given, or a share of an arm's
mean final held-out F_base: ``threshold_arm``), ``every``, ``episodes`` and ``arms``: per arm those measures and its
``runs``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from bt_gp.config import GATE_OFF, Config

from .heldout import parallel_map, score_tree


def run_curve(args: tuple[Config, Sequence[dict[str, Any]], int, int]) -> dict[str, Any]:
    """One run's re-plays (its config and log rows): every ``every``-th generation's best on ``episodes``
    held-out episodes, and its final best with the gate off (a parallel job)."""
    config, rows, every, episodes = args
    by_gen = {r["gen"]: r for r in rows}
    last = rows[-1]
    gens = [g for g in range(0, last["gen"] + 1, every) if g in by_gen]
    if not gens or gens[-1] != last["gen"]:
        gens.append(last["gen"])
    curve = [
        {"gen": g, "f_base_mean": score_tree(by_gen[g]["best_tree"], config, config.seed, episodes)["f_base_mean"]}
        for g in gens
    ]
    return {
        "seed": config.seed,
        "final_tree": last["best_tree"],
        "curve": curve,
        "final_heldout": curve[-1]["f_base_mean"],
        "gate_off_heldout": score_tree(last["best_tree"], config.replace(rl=GATE_OFF), config.seed, episodes)[
            "f_base_mean"
        ],
    }


def arm_measures(runs: Sequence[dict[str, Any]], threshold: float) -> dict[str, Any]:
    """An arm's measures from its runs' :func:`run_curve` for ``threshold`` (each run given its
    ``generations_to_threshold``)."""
    runs = [
        {**r, "generations_to_threshold": next((p["gen"] for p in r["curve"] if p["f_base_mean"] >= threshold), None)}
        for r in runs
    ]
    reached = [r["generations_to_threshold"] for r in runs]
    median = float(np.median([math.inf if g is None else g for g in reached]))
    return {
        "generations_to_threshold": None if math.isinf(median) else median,
        "reached_fraction": sum(g is not None for g in reached) / len(runs),
        "gate_off_heldout": float(np.mean([r["gate_off_heldout"] for r in runs])),
        "final_heldout": float(np.mean([r["final_heldout"] for r in runs])),
        "runs": runs,
    }


def baldwin(
    groups: dict[str, list[tuple[Config, Sequence[dict[str, Any]]]]],
    threshold: float | None = None,
    threshold_arm: str | None = None,
    fraction: float = 0.9,
    every: int = 50,
    episodes: int = 100,
    jobs: int = 0,
) -> dict[str, Any]:
    """``baldwin.json``'s content for the arms ``groups`` (name -> each run's config and log rows): the threshold
    is ``threshold``, or ``fraction`` times the mean final held-out F_base of arm ``threshold_arm``'s runs."""
    order = [(config, list(rows), every, episodes) for runs in groups.values() for config, rows in runs]
    measured = iter(parallel_map(run_curve, order, jobs))
    curves = {name: [next(measured) for _ in runs] for name, runs in groups.items()}
    if threshold is None:
        if threshold_arm not in curves:
            raise ValueError(f"no arm {threshold_arm!r} to set the threshold; the arms are: {', '.join(curves)}")
        threshold = fraction * float(np.mean([r["final_heldout"] for r in curves[threshold_arm]]))
    arms = {name: arm_measures(runs, threshold) for name, runs in curves.items()}
    return {"threshold": threshold, "threshold_arm": threshold_arm, "every": every, "episodes": episodes, "arms": arms}
