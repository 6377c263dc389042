"""``bt_gp.toolbox(config)``: everything a DEAP script needs to evolve BTs.

Registered: ``expr`` (ramped half-and-half), ``individual``, ``population``, ``mate`` (subtree crossover),
``expr_mut`` / ``mutate`` (subtree mutation), both under the static height limit (and size limit, if any),
``select`` (stochastic universal sampling on fitness shifted to be positive), ``evaluate``
(``toolbox.evaluate(individual, seed=None) -> (F,)``, which also stores the full scores, and the seed that
replays them, in ``individual.evaluation``, and with ``rl.inherit_q`` starts from and replaces
``individual.q_table``; without a seed every call plays fresh episodes, :func:`fresh_seed`),
``compile`` (the BT string of an individual) and ``clone`` (:meth:`ScoredTree.clone`, a deep copy that shares the
immutable scores).
"""

from __future__ import annotations

import multiprocessing
import operator
import os
import random
from collections.abc import Sequence
from typing import Any

import numpy as np
from deap import base, gp, tools

from .config import Config, checked_config
from .evaluation.fitness import evaluate_tree
from .evaluation.seeds import derive_seed
from .primitives import ensure_creator_classes, make_pset

SHIFT_EPSILON = 1e-6  # the worst individual's shifted fitness


def sel_sus_shifted(individuals: list[Any], k: int) -> list[Any]:
    """SUS (``tools.selStochasticUniversalSampling``) on ``F - min F + 1e-6``, so negative fitness works."""
    return [individuals[i] for i in sus_shifted([ind.fitness.values[0] for ind in individuals], k).tolist()]


def sus_shifted(fits: Sequence[float], k: int) -> np.ndarray:
    """The indices into ``fits`` that ``tools.selStochasticUniversalSampling`` picks (``k`` of them, for the same
    ``random`` state: one ``random.uniform`` call) on the fitness shifted to ``fits - min(fits) + 1e-6``, computed
    over arrays: a stable descending sort, and one cumulative sum searched by every pointer instead of DEAP's scan
    from the first individual for each, with the same float operations in the same order."""
    shifted = np.array(fits, dtype=np.float64) - min(fits) + SHIFT_EPSILON
    order = np.argsort(-shifted, kind="stable")  # as sorted(..., reverse=True): ties keep their order
    distance = sum(shifted.tolist()) / float(k)  # DEAP's sum, in the population's order
    start = random.uniform(0, distance)
    points = start + np.arange(k) * distance
    ends = np.cumsum(shifted[order])  # DEAP's running sums
    # the first individual whose running sum reaches each pointer (DEAP would fail past the last, by rounding)
    picks: np.ndarray = order[np.minimum(np.searchsorted(ends, points, side="left"), len(fits) - 1)]
    return picks


def fresh_seed() -> int:
    """A new episode seed from Python's ``random`` (so a script that calls ``random.seed`` is reproducible, as DEAP
    scripts are); in a worker process of a pool the process id is mixed in, since forked workers start from the
    same ``random`` state and would otherwise draw the same seeds."""
    seed = random.getrandbits(63)
    if multiprocessing.parent_process() is not None:
        seed = derive_seed(seed, os.getpid())
    return seed


def toolbox(config: Config | None = None) -> base.Toolbox:
    """A DEAP toolbox for ``config`` (default: the paper's settings)."""
    config = Config() if config is None else checked_config(config)
    pset = make_pset(config.primitives)
    _, individual_cls = ensure_creator_classes()
    tb = base.Toolbox()
    tb.pset = pset
    tb.register("clone", individual_cls.clone)
    tb.register("expr", gp.genHalfAndHalf, pset=pset, min_=config.init_min, max_=config.init_max)
    tb.register("individual", tools.initIterate, individual_cls, tb.expr)
    tb.register("population", tools.initRepeat, list, tb.individual)
    tb.register("compile", gp.compile, pset=pset)
    tb.register("mate", gp.cxOnePoint)
    tb.register("expr_mut", gp.genFull, min_=0, max_=config.mut_max)
    tb.register("mutate", gp.mutUniform, expr=tb.expr_mut, pset=pset)
    for op in ("mate", "mutate"):
        tb.decorate(op, gp.staticLimit(key=operator.attrgetter("height"), max_value=config.height_limit))
        if config.max_size:
            tb.decorate(op, gp.staticLimit(key=len, max_value=config.max_size))
    tb.register("select", sel_sus_shifted)
    tb.register("evaluate", Evaluate(config))
    return tb


class Evaluate:
    """``toolbox.evaluate(individual, seed=None) -> (F,)`` under ``config``: plays ``individual`` (fresh episodes
    unless given a ``seed``, :func:`fresh_seed`), stores its full scores and the seed that replays them in
    ``individual.evaluation`` and, with ``rl.inherit_q``, starts from and replaces ``individual.q_table``.

    It pickles, so DEAP's parallel pattern works: ``toolbox.register("map", pool.map)`` with a
    ``multiprocessing.Pool`` (or SCOOP's ``futures.map``). A pool's map sends back only the fitness, so the
    individuals in the main process then have no ``evaluation``; and a Lamarckian config (``rl.inherit_q``) is
    refused in another process than the toolbox's, since the Q-table an evaluation ends with could not reach the
    individual that must inherit it (``bt_gp.runs.evolution.run``'s process backend hands it on)."""

    def __init__(self, config: Config) -> None:
        self.config = config
        self.home = os.getpid()  # the process whose individuals a Lamarckian evaluation may update

    def __call__(self, individual: gp.PrimitiveTree, seed: int | None = None) -> tuple[float]:
        config = self.config
        if config.rl.inherit_q and os.getpid() != self.home:
            raise RuntimeError(
                "rl.inherit_q: toolbox.evaluate ran in another process than its toolbox (a pool's map?), where the "
                "Q-table it ends with cannot reach the individual; evaluate in the toolbox's process, or run "
                "bt_gp.runs.evolution.run with backend = 'process'"
            )
        if seed is None:
            seed = fresh_seed()
        scores = evaluate_tree(str(individual), config, seed, getattr(individual, "q_table", None)).to_dict()
        if config.rl.inherit_q:  # Lamarckian: the next evaluation of this individual or its children starts here
            individual.q_table = tuple(scores.pop("q_table"))
        individual.evaluation = scores
        return (scores["fitness"],)
