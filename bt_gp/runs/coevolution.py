"""Coevolution: Blue's and Red's BTs evolved side by side, two DEAP populations over the same primitive set (gate
and all), each individual scored against opponents from the other side, with the logs, checkpoints, resume,
backends and directory lock of :mod:`bt_gp.runs.evolution` (whose variation step each side runs).

Per generation, each side (0 Blue, 1 Red) varies its population as ``evolution`` does (Python's ``random`` reseeded
from ``(seed, gen, side)``), then every individual of both sides is evaluated (all of them, elites too: the
opponents change every generation, so last generation's fitness is stale) in one backend call. Individual ``i`` of
side ``s`` in generation ``g`` plays k = ``coevolution.opponents`` opponents of the other side, on the two-team
episode of ``[env]`` (each side its own units, each tree its own per-episode gate,
:mod:`bt_gp.evaluation.pair`):

- generation 0: k individuals of the other side's initial population, drawn uniformly with replacement;
- later: the other side's best of generation ``g - 1``, then k - 1 drawn uniformly with replacement from its hall
  of fame (its bests of the last ``coevolution.hall_of_fame`` generations, ``g - 1`` included).

The draws come from ``numpy.random.default_rng(derive_seed(seed, g, s, i, 2))`` and the evaluation is
``evaluate_against(tree, s, opponents, config, derive_seed(seed, g, s, i))`` (opponent j's episodes seeded from
``derive_seed(that, j)``), so a run is a pure function of its config on every backend. Its fitness is from its own
side: ``F_base`` of its side plus ``lam`` times its own units' total reward, the mean over the k opponents' episodes.

Run directory: ``config.toml``, ``generations.jsonl`` / ``.csv`` (two rows per generation, Blue's then Red's, with
a ``side`` key, ``"blue"`` or ``"red"``, and ``episodes``, that side's evaluated episodes so far), ``best.json``
(Blue's best of the last generation, with ``red``: Red's; the runs' final bests), ``checkpoint.json`` (both
populations, bests and halls of fame).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..config import Config
from ..deap_tools import toolbox as make_toolbox
from ..evaluation.pair import SIDES
from ..evaluation.pair_fitness import PairJob, checked_pair_config
from ..evaluation.seeds import derive_seed
from . import rundir
from .backends import make_backend
from .dirlock import DirLock
from .evolution import (
    LOG_KEYS,
    DeferredInterrupt,
    _FileWriter,
    _first_best,
    _individual,
    _Logs,
    _offspring,
    _row,
    play_generations,
)
from .rundir import CHECKPOINT_VERSION

COEVOLUTION_LOG_KEYS = ("gen", "side", *LOG_KEYS[1:], "episodes")
"""The columns of a coevolution's ``generations.jsonl`` / ``.csv``: ``evolution.LOG_KEYS`` with ``side`` and
``episodes`` (``evaluations`` and ``episodes`` count that side's)."""
_DRAW = 2  # the stream tag of the opponents' draws


@dataclass
class Side:
    """Where one side stands after its last finished generation: its population ``pop`` (individuals carry
    ``.evaluation``) and fitnesses ``fits``, and its hall of fame (its latest generation bests, oldest first, as
    tree strings)."""

    pop: list = field(default_factory=list)
    fits: list[float] = field(default_factory=list)
    hall_of_fame: list[str] = field(default_factory=list)

    @property
    def best(self) -> Any:
        """The best individual of the last generation (the first of the highest fitness)."""
        return self.pop[_first_best(self.fits)]


@dataclass
class CoevolutionResult:
    """The outcome of :func:`run`: both sides (0 Blue, 1 Red) as they stand after the last generation, the log
    rows, and the wall seconds spent inside the backend's evaluation calls."""

    sides: list[Side]
    rows: list[dict[str, Any]]
    evaluation_s: float


@dataclass
class _Standing:
    generation: int = -1
    sides: list[Side] = field(default_factory=lambda: [Side(), Side()])
    evaluations: int = 0  # per side
    wall0: float = 0.0


def episodes_per_evaluation(config: Config) -> int:
    """The pair episodes one individual's evaluation plays: k opponents times ``episodes``."""
    return config.coevolution.opponents * config.episodes


def opponents(config: Config, gen: int, side: int, index: int, other: Side, initial: list) -> list[str]:
    """The trees individual ``index`` of ``side`` plays in generation ``gen`` (see the module docstring): from
    ``initial``, the other side's initial population, in generation 0, else the other side's last best and draws
    from its hall of fame."""
    k = config.coevolution.opponents
    rng = np.random.default_rng(derive_seed(config.seed, gen, side, index, _DRAW))
    if gen == 0:
        return [str(initial[j]) for j in rng.integers(len(initial), size=k).tolist()]
    hof = other.hall_of_fame
    return [hof[-1]] + [hof[j] for j in rng.integers(len(hof), size=k - 1).tolist()]


def run(
    config: Config, out: str | Path, resume: bool = False, progress: Callable[[dict[str, Any], int], None] | None = None
) -> CoevolutionResult:
    """Coevolve under ``config`` into run directory ``out``, as :func:`bt_gp.runs.evolution.run` evolves (resume,
    Ctrl-C, worker crashes and the directory lock alike); ``progress(row, total_generations)`` gets Blue's row of
    every generation."""
    config, out = checked_pair_config(config), Path(out)
    if resume and not out.is_dir():
        raise rundir.RunDirError(f"nothing to resume: {out} does not exist")
    with DirLock(out, f"run directory {out}"):
        return _run(config, out, resume, progress)


def _saved(ind: Any) -> dict[str, Any]:
    return {"tree": str(ind), "evaluation": ind.evaluation}


def _checkpoint(files: _FileWriter, out: Path, standing: _Standing, wall: float) -> None:
    data = {
        "version": CHECKPOINT_VERSION,
        "kind": "coevolution",
        "generation": standing.generation,
        "evaluations": standing.evaluations,
        "wall_s": wall,
        "sides": [
            {"side": SIDES[s], "population": [_saved(ind) for ind in side.pop], "hall_of_fame": side.hall_of_fame}
            for s, side in enumerate(standing.sides)
        ],
    }
    files.write(out / rundir.CHECKPOINT, rundir.checkpoint_json(data))


def _resumed(data: dict[str, Any], out: Path, pset: Any) -> _Standing:
    """The standing a coevolution checkpoint's ``data`` (read from ``out``) holds."""
    if data.get("kind") != "coevolution":
        raise rundir.RunDirError(f"{out}/{rundir.CHECKPOINT} is not a coevolution's checkpoint (resume it with evolve)")
    sides = []
    for saved in data["sides"]:
        pop = [_individual(p["tree"], p["evaluation"], pset) for p in saved["population"]]
        sides.append(Side(pop, [ind.evaluation["fitness"] for ind in pop], list(saved["hall_of_fame"])))
    return _Standing(data["generation"], sides, data["evaluations"], data["wall_s"])


def _write_best(files: _FileWriter, out: Path, standing: _Standing) -> None:
    from ..trees.nodes import to_text

    def entry(side: Side) -> dict[str, Any]:
        best = side.best
        return {"tree": str(best), "generation": standing.generation, **best.evaluation, "size": len(best),
                "height": best.height, "text": to_text(str(best))}  # fmt: skip

    blue, red = standing.sides
    files.write(out / rundir.BEST, rundir.best_json({**entry(blue), "red": entry(red)}))


def _run(
    config: Config, out: Path, resume: bool, progress: Callable[[dict[str, Any], int], None] | None
) -> CoevolutionResult:
    saved = rundir.begin(out, config, resume)
    tb = make_toolbox(config)
    standing = _Standing() if saved is None else _resumed(saved, out, tb.pset)
    logs = _Logs(out, None if saved is None else standing.generation, COEVOLUTION_LOG_KEYS, rows_per_generation=2)
    backend, files, stop = make_backend(config), _FileWriter(), DeferredInterrupt()
    t0 = time.perf_counter() - standing.wall0
    evaluation_s = 0.0  # the seconds in the backend so far

    def generation(gen: int) -> dict[str, Any]:
        nonlocal evaluation_s
        earlier = files.given
        rows, seconds = _generation(tb, config, backend, gen, standing, lambda: time.perf_counter() - t0)
        evaluation_s += seconds
        _write_best(files, out, standing)
        files.wait(earlier)  # on disk before this generation is logged, as if written at once
        for row in rows:
            logs.append(row)
        return rows[0]

    play_generations(
        config,
        generation,
        lambda: _checkpoint(files, out, standing, time.perf_counter() - t0),
        lambda: standing.generation,
        progress,
        stop,
        (logs, backend, files),
    )
    return CoevolutionResult(standing.sides, logs.rows, evaluation_s)


def _generation(
    tb: Any, config: Config, backend: Any, gen: int, standing: _Standing, wall: Callable[[], float]
) -> tuple[list[dict[str, Any]], float]:
    """Vary and evaluate both sides' generation ``gen``, move ``standing`` on to it; (its two log rows, the
    seconds inside the backend)."""
    new = [_offspring(tb, config, gen, standing.sides[s], side=s) for s in range(2)]
    jobs = []
    for s in range(2):
        other = standing.sides[1 - s]
        for i, ind in enumerate(new[s]):
            opp = opponents(config, gen, s, i, other, new[1 - s])
            jobs.append(PairJob(ind.codes(), config, derive_seed(config.seed, gen, s, i), tuple(opp), s))
    start = time.perf_counter()
    results = backend.map(jobs)
    spent = time.perf_counter() - start
    n = config.population
    evaluations = standing.evaluations + n
    rows = []
    for s in range(2):
        for ind, ev in zip(new[s], results[s * n : (s + 1) * n], strict=True):
            ind.fitness.values = (ev["fitness"],)
            ind.evaluation = ev
        fits = [ind.evaluation["fitness"] for ind in new[s]]
        side = standing.sides[s]
        side.pop, side.fits = new[s], fits
        side.hall_of_fame = [*side.hall_of_fame, str(side.best)][-config.coevolution.hall_of_fame :]
        row = {"gen": gen, "side": SIDES[s], **_row(gen, new[s], fits, evaluations, wall())}
        row["cache_hits"] = 0
        row["episodes"] = evaluations * episodes_per_evaluation(config)
        rows.append(row)
    standing.generation, standing.evaluations = gen, evaluations
    return rows, spent


def final_bests(out: str | Path) -> tuple[str, str]:
    """(Blue's, Red's) best tree of the last generation of the coevolution run in ``out`` (its ``best.json``)."""
    best = rundir.read_best(Path(out))
    red = best.get("red")
    if not isinstance(red, dict) or not isinstance(red.get("tree"), str):
        raise rundir.RunDirError(f"{out}/{rundir.BEST} has no Red tree: not a coevolution's run directory")
    return best["tree"], red["tree"]
