"""The paper's evolution loop with run-directory logs, atomic JSON checkpoints and exact resume.

Generation 0 is the evaluated initial population; generations 1..G each keep ``elites`` best individuals and fill
the rest with SUS-selected parents varied by subtree crossover (``crossover``) or subtree mutation (``mutation``),
as ``deap.algorithms.varOr`` does. Python's ``random`` (DEAP's source of randomness) is reseeded from
``(seed, generation)`` before each generation's variation, and each evaluation is seeded from ``(seed, generation,
index)``, so a run is a pure function of its config: the backend, the worker count and interruptions change
nothing but ``wall_s``.

Run directory (:mod:`bt_gp.runs.rundir`): ``config.toml`` (resolved), ``generations.jsonl`` and ``generations.csv`` (one
row per generation), ``best.json`` (best individual so far), ``checkpoint.json`` (every ``checkpoint_every``
generations, at the end, and on Ctrl-C or a job that keeps killing its worker). The last two are written by a
background thread while the next generation is played; each is on disk before that generation is logged, and all are
when :func:`run` returns. A run holds its directory's lock (:class:`bt_gp.runs.dirlock.DirLock`) while it writes there.
"""

from __future__ import annotations

import csv
import io
import json
import math
import queue
import random
import signal
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from deap import algorithms, gp

from ..config import Config, checked_config
from ..deap_tools import sus_shifted
from ..deap_tools import toolbox as make_toolbox
from ..evaluation.seeds import derive_seed, derive_seeds
from ..primitives import ensure_creator_classes
from . import rundir
from .backends import WorkerCrashError, make_backend
from .dirlock import DirLock
from .rundir import CHECKPOINT_VERSION, write_atomic

LOG_KEYS = (
    "gen",
    "best_fitness",
    "mean_fitness",
    "std_fitness",
    "min_fitness",
    "best_f_base",
    "mean_f_base",
    "mean_total_reward",
    "best_total_reward",
    "max_total_reward",
    "mean_size",
    "max_size",
    "mean_height",
    "max_height",
    "mean_length",
    "best_wins",
    "evaluations",
    "cache_hits",
    "wall_s",
    "best_tree",
)
_INIT, _VARY = 0, 1  # stream tags for derive_seed


@dataclass
class RunResult:
    """The outcome of :func:`run`: the final population (individuals carry ``.evaluation``), the best individual
    seen and its generation, the log rows, and the wall seconds this call spent inside the backend's evaluation
    calls (``evaluation_s``; the rest of its time went to variation, selection, statistics and logs)."""

    population: list
    best: Any
    best_gen: int
    rows: list[dict[str, Any]]
    evaluation_s: float


class _FileWriter:
    """:func:`write_atomic` in a background thread, in the order the files are given, so that the run does not
    wait for the disk (a checkpoint's fsync takes about as long as a generation's variation). A failed write is
    raised by the next :meth:`write` or :meth:`wait`, or by :meth:`close`, which waits for every file given."""

    def __init__(self) -> None:
        self.given = 0
        self._written = 0
        self._landed = threading.Condition()
        self._todo: queue.SimpleQueue = queue.SimpleQueue()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._serve, name="bt_gp run files", daemon=True)
        self._thread.start()

    def write(self, path: Path, text: str) -> None:
        self._raise()
        self.given += 1
        self._todo.put((path, text))

    def wait(self, given: int) -> None:
        """Until the first ``given`` files are written."""
        with self._landed:
            self._landed.wait_for(lambda: self._written >= given)
        self._raise()

    def close(self) -> None:
        self._todo.put(None)
        self._thread.join()
        self._raise()

    def _serve(self) -> None:
        while (item := self._todo.get()) is not None:
            if self._error is None:
                try:
                    write_atomic(*item)
                except BaseException as e:  # noqa: BLE001 - raised in the run's thread
                    self._error = e
            with self._landed:
                self._written += 1
                self._landed.notify_all()

    def _raise(self) -> None:
        if self._error is not None:
            error, self._error = self._error, None
            raise error


def _row(gen: int, pop: list, fits: list[float], evaluations: int, wall: float) -> dict[str, Any]:
    """The log row of generation ``gen``: population ``pop`` with fitness ``fits`` (Python's sums, in population
    order, so that every figure is the same float on every run)."""
    n = len(pop)
    mean = sum(fits) / n
    b = _first_best(fits)
    best = pop[b]
    ev = [ind.evaluation for ind in pop]
    heights = [ind.height for ind in pop]
    return {
        "gen": gen,
        "best_fitness": fits[b],
        "mean_fitness": mean,
        "std_fitness": math.sqrt(sum((f - mean) ** 2 for f in fits) / n),
        "min_fitness": min(fits),
        "best_f_base": best.evaluation["f_base"],
        "mean_f_base": sum(e["f_base"] for e in ev) / n,
        "mean_total_reward": sum(e["total_reward"] for e in ev) / n,
        "best_total_reward": best.evaluation["total_reward"],
        "max_total_reward": max(e["total_reward"] for e in ev),
        "mean_size": sum(len(ind) for ind in pop) / n,
        "max_size": max(len(ind) for ind in pop),
        "mean_height": sum(heights) / n,
        "max_height": max(heights),
        "mean_length": sum(e["length"] for e in ev) / n,
        "best_wins": best.evaluation["wins"],
        "evaluations": evaluations,
        "wall_s": round(wall, 3),
        "best_tree": str(best),
    }


def _first_best(fits: list[float]) -> int:
    """The index of the first highest fitness (``max(pop, key=fitness)``'s individual)."""
    return fits.index(max(fits))


def _ranked(fits: list[float]) -> list[int]:
    """Indices from the highest fitness down, ties in population order (``tools.selBest``'s order)."""
    return np.argsort(-np.array(fits, dtype=np.float64), kind="stable").tolist()


class _Logs:
    """Appends rows to ``generations.jsonl`` / ``generations.csv`` (truncated to a checkpoint on resume), each row
    flushed to the operating system as it is written; :meth:`close` when the run ends. ``keys``: the columns;
    ``rows_per_generation``: how many rows a generation logs (a coevolution's, one per side)."""

    def __init__(
        self, out: Path, keep_until: int | None, keys: tuple[str, ...] = LOG_KEYS, rows_per_generation: int = 1
    ) -> None:
        jsonl, csv_path = out / rundir.ROWS, out / rundir.ROWS_CSV
        rows: list[dict[str, Any]] = []
        if keep_until is not None and jsonl.exists():
            rows = rundir.read_rows(out, limit=(keep_until + 1) * rows_per_generation)
        self.rows = rows
        write_atomic(jsonl, "".join(json.dumps(r) + "\n" for r in rows))
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        write_atomic(csv_path, buf.getvalue())
        self._jsonl, self._csv = open(jsonl, "a"), open(csv_path, "a")  # noqa: SIM115 - open for the whole run
        self._writer = csv.DictWriter(self._csv, fieldnames=keys, lineterminator="\n")

    def append(self, row: dict[str, Any]) -> None:
        self.rows.append(row)
        self._jsonl.write(json.dumps(row) + "\n")
        self._jsonl.flush()
        self._writer.writerow(row)
        self._csv.flush()

    def close(self) -> None:
        self._jsonl.close()
        self._csv.close()


def _individual(tree: str, evaluation: dict, pset: gp.PrimitiveSet, q_table: list | None = None) -> Any:
    _, cls = ensure_creator_classes()
    ind = cls.from_string(tree, pset)
    ind.fitness.values = (evaluation["fitness"],)
    ind.evaluation = evaluation
    if q_table is not None:
        ind.q_table = tuple(q_table)
    return ind


def _evaluate(pop: list, gen: int, config: Config, backend: Any, previous: list | None) -> tuple[int, int, float]:
    """Evaluate the individuals of ``pop`` without a valid fitness, individual i seeded from ``(seed, gen, i)``;
    (evaluations, how many of them the cache served, wall seconds inside the backend's evaluation call).

    ``previous`` is the previous generation when the evaluation is deterministic (:meth:`Config.deterministic`),
    else None: then a tree identical to one of ``previous`` or to an earlier one of this generation is not played
    again: it gets that evaluation with its own seed, which is exactly what playing it would give. The cache spans
    two generations so that a resumed run (whose checkpoint holds the previous generation) serves the same hits.

    With ``rl.inherit_q`` (Lamarckian) an individual's episodes start from its ``q_table`` (None = zeros): a
    child's is its first parent's (DEAP children are modified clones of it), an elite's its own; the evaluation
    then replaces it with the table its last episode ended with."""
    todo = [i for i, ind in enumerate(pop) if not ind.fitness.valid]
    seeds = dict(zip(todo, derive_seeds((config.seed, gen), todo), strict=True))
    codes = {i: pop[i].codes() for i in todo}
    first: dict[bytes, int] = {}  # tree -> the individual of this generation that plays it
    known: dict[bytes, dict] = {}
    play = todo
    if previous is not None:
        known = {ind.codes(): ind.evaluation for ind in previous}
        play = []
        for i in todo:
            key = codes[i]
            if key not in known and key not in first:
                first[key] = i
                play.append(i)
    inherit = config.rl.inherit_q
    jobs = [(codes[i], config, seeds[i]) + ((pop[i].q_table,) if inherit else ()) for i in play]
    start = time.perf_counter()
    results = dict(zip(play, backend.map(jobs), strict=True))
    spent = time.perf_counter() - start
    for i in todo:
        ev = results.get(i)
        if ev is None:
            key = codes[i]
            ev = dict(known[key] if key in known else results[first[key]], seed=seeds[i])
        if inherit:
            ev = dict(ev)
            pop[i].q_table = tuple(ev.pop("q_table"))
        pop[i].fitness.values = (ev["fitness"],)
        pop[i].evaluation = ev
    return len(todo), len(todo) - len(play), spent


def _table(ind: Any) -> dict[str, Any]:
    """``{"q_table": [...]}`` for an individual of a Lamarckian run, else ``{}`` (what checkpoints and best.json
    add to an individual)."""
    return {} if ind.q_table is None else {"q_table": list(ind.q_table)}


def _saved(ind: Any, **extra: Any) -> dict[str, Any]:
    """An individual in a checkpoint: its tree, ``extra`` keys, its evaluation and (Lamarckian runs) its Q-table or
    learned gate's weights."""
    return {"tree": str(ind), **extra, "evaluation": ind.evaluation, **_table(ind)}


def _checkpoint(files: _FileWriter, out: Path, standing: _Standing, wall: float) -> None:
    """Write the checkpoint of ``standing`` (``wall``: the run's wall seconds so far)."""
    data = {
        "version": CHECKPOINT_VERSION,
        "generation": standing.generation,
        "evaluations": standing.evaluations,
        "wall_s": wall,
        "population": [_saved(ind) for ind in standing.pop],
        "best": _saved(standing.best, generation=standing.best_gen),
    }
    files.write(out / rundir.CHECKPOINT, rundir.checkpoint_json(data))


def _write_best(files: _FileWriter, out: Path, best: Any, best_gen: int) -> None:
    from ..trees.nodes import to_mermaid, to_text

    tree = str(best)
    files.write(
        out / rundir.BEST,
        rundir.best_json(
            {
                "tree": tree,
                "generation": best_gen,
                **best.evaluation,
                "size": len(best),
                "height": best.height,
                "text": to_text(tree),
                "mermaid": to_mermaid(tree),
                **_table(best),
            }
        ),
    )


def run(
    config: Config, out: str | Path, resume: bool = False, progress: Callable[[dict[str, Any], int], None] | None = None
) -> RunResult:
    """Evolve under ``config`` into run directory ``out``; with ``resume`` continue from its checkpoint (the
    directory's ``config.toml`` must match ``config``; a directory that already holds this very run is resumed without
    asking, so repeating a command finishes or just reports it). ``progress(row, total_generations)`` is called per
    generation. Ctrl-C lets the generation in hand finish, writes its checkpoint and raises KeyboardInterrupt. A
    job that kills its worker too often (``worker_retries``) raises the backend's :class:`WorkerCrashError` with
    the checkpoint at the last finished generation. While it runs it holds the directory's lock: a second writer
    meanwhile gets :class:`bt_gp.runs.dirlock.DirLockedError` and changes nothing."""
    config, out = checked_config(config), Path(out)
    if resume and not out.is_dir():
        raise rundir.RunDirError(f"nothing to resume: {out} does not exist")
    with DirLock(out, f"run directory {out}"):
        return _run(config, out, resume, progress)


@dataclass
class _Standing:
    """Where a run stands after its last finished generation (what a checkpoint holds): ``generation`` (-1 before
    generation 0), the population ``pop`` (individuals carry ``.evaluation``) and its fitnesses ``fits``, the best
    individual so far and its generation, the evaluations so far, and the wall seconds of the calls before this one
    (``wall0``, a resumed run's)."""

    generation: int = -1
    pop: list = field(default_factory=list)
    fits: list[float] = field(default_factory=list)
    best: Any = None
    best_gen: int = 0
    evaluations: int = 0
    wall0: float = 0.0


def _resumed(data: dict[str, Any], pset: gp.PrimitiveSet) -> _Standing:
    """The standing a checkpoint's ``data`` holds."""
    pop = [_individual(p["tree"], p["evaluation"], pset, p.get("q_table")) for p in data["population"]]
    best = data["best"]
    return _Standing(
        generation=data["generation"],
        pop=pop,
        fits=[ind.evaluation["fitness"] for ind in pop],
        best=_individual(best["tree"], best["evaluation"], pset, best.get("q_table")),
        best_gen=best["generation"],
        evaluations=data["evaluations"],
        wall0=data["wall_s"],
    )


def _offspring(tb: Any, config: Config, gen: int, standing: Any, side: int | None = None) -> list:
    """Generation ``gen``'s individuals before evaluation: the initial population for 0, else the ``elites`` best of
    ``standing`` (its ``pop`` and ``fits``; elites cleared for re-evaluation with ``reevaluate_elites``) and
    ``varOr`` offspring of SUS-selected parents; Python's ``random`` is reseeded from ``(seed, gen)`` first
    (a coevolution's ``side``: from ``(seed, gen, side)``)."""
    parts = (config.seed, gen, _INIT if gen == 0 else _VARY) + (() if side is None else (side,))
    random.seed(derive_seed(*parts))
    if gen == 0:
        return tb.population(config.population)
    pop, fits = standing.pop, standing.fits
    elites = [tb.clone(pop[i]) for i in _ranked(fits)[: config.elites]]
    if config.reevaluate_elites:
        for ind in elites:
            del ind.fitness.values
    parents = [pop[i] for i in sus_shifted(fits, config.population - config.elites).tolist()]  # select
    return elites + algorithms.varOr(parents, tb, config.population - config.elites, config.crossover, config.mutation)


@dataclass
class _Loop:
    """What every generation of one :func:`run` call uses: the toolbox, the config, the backend, the file writer
    and logs of the run directory ``out``, the clock's origin ``t0`` (``time.perf_counter()`` at the run's wall
    second 0), whether evaluations may be served from the previous generation's (``cached``), and the seconds spent
    in the backend so far (``evaluation_s``)."""

    tb: Any
    config: Config
    backend: Any
    files: _FileWriter
    logs: _Logs
    out: Path
    t0: float
    cached: bool
    evaluation_s: float = 0.0

    def wall(self) -> float:
        """The run's wall seconds so far."""
        return time.perf_counter() - self.t0


def _run(config: Config, out: Path, resume: bool, progress: Callable[[dict[str, Any], int], None] | None) -> RunResult:
    """:func:`run` in the locked directory ``out``: a new run (its ``config.toml`` written first), or the run of the
    checkpoint there (``resume``, or a directory that already holds this very run)."""
    saved = rundir.begin(out, config, resume)
    tb = make_toolbox(config)
    standing = _Standing() if saved is None else _resumed(saved, tb.pset)
    logs = _Logs(out, keep_until=None if saved is None else standing.generation)
    backend, files, stop = make_backend(config), _FileWriter(), DeferredInterrupt()
    loop = _Loop(tb, config, backend, files, logs, out, time.perf_counter() - standing.wall0, config.deterministic())
    play_generations(
        config,
        lambda gen: _generation(loop, gen, standing),
        lambda: _checkpoint(files, out, standing, loop.wall()),
        lambda: standing.generation,
        progress,
        stop,
        (logs, backend, files),
    )
    return RunResult(standing.pop, standing.best, standing.best_gen, logs.rows, loop.evaluation_s)


def play_generations(
    config: Config,
    generation: Callable[[int], dict[str, Any]],
    checkpoint: Callable[[], None],
    standing: Callable[[], int],
    progress: Callable[[dict[str, Any], int], None] | None,
    stop: DeferredInterrupt,
    closing: Sequence[Any],
) -> None:
    """The generation loop of a run (``evolve`` and ``coevolve`` alike): ``generation(gen)`` plays and logs each
    generation after the one the run is at (``standing()``) up to ``config.generations`` and returns its (first) log
    row for ``progress``; ``checkpoint()`` is written every ``config.checkpoint_every`` generations and at the last.
    A Ctrl-C (``stop``, seen after the generation in hand is logged) or a crashed worker first checkpoints every
    finished generation, then propagates. At the end, however it comes, ``stop`` is restored and every one of
    ``closing`` closed, in order."""
    checkpointed = standing()
    try:
        for gen in range(checkpointed + 1, config.generations + 1):
            row = generation(gen)
            if gen % config.checkpoint_every == 0 or gen == config.generations:
                checkpoint()
                checkpointed = gen
            if progress:
                progress(row, config.generations)
            if stop.requested:
                raise KeyboardInterrupt
    except (KeyboardInterrupt, WorkerCrashError):
        if standing() > checkpointed:  # keep every finished generation
            checkpoint()
        raise
    finally:
        stop.restore()
        for resource in closing:
            resource.close()


def _generation(loop: _Loop, gen: int, standing: _Standing) -> dict[str, Any]:
    """Play generation ``gen`` and return its log row: vary, evaluate (through the cache of identical trees when
    ``loop.cached``), write ``best.json`` when the champion beats the best so far, log the row once the earlier
    generations' files are on disk, and move ``standing`` on to ``gen``."""
    earlier = loop.files.given  # the files of the earlier generations
    new = _offspring(loop.tb, loop.config, gen, standing)
    n_new, hits, spent = _evaluate(new, gen, loop.config, loop.backend, standing.pop if loop.cached else None)
    loop.evaluation_s += spent
    fits = [ind.evaluation["fitness"] for ind in new]
    champion = new[_first_best(fits)]
    if standing.best is None or champion.evaluation["fitness"] > standing.best.evaluation["fitness"]:
        standing.best, standing.best_gen = loop.tb.clone(champion), gen
        _write_best(loop.files, loop.out, standing.best, standing.best_gen)
    evaluations = standing.evaluations + n_new
    row = _row(gen, new, fits, evaluations, loop.wall())
    row["cache_hits"] = hits
    loop.files.wait(earlier)  # on disk before this generation is logged, as if written at once
    loop.logs.append(row)
    standing.generation, standing.pop, standing.fits, standing.evaluations = gen, new, fits, evaluations
    return row


class DeferredInterrupt:
    """While a run is in the main thread, Ctrl-C (SIGINT) only sets a flag; the loop then stops after the
    generation in hand is logged, so the checkpoint always matches the last logged generation."""

    def __init__(self) -> None:
        self.requested = False
        self._old = None
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)

    def _handler(self, signum: int, frame: Any) -> None:
        self.requested = True

    def restore(self) -> None:
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            self._old = None
