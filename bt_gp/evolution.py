"""The paper's evolution loop with run-directory logs, atomic JSON checkpoints and exact resume.

Generation 0 is the evaluated initial population; generations 1..G each keep ``elites`` best individuals and fill
the rest with SUS-selected parents varied by subtree crossover (``crossover``) or subtree mutation (``mutation``),
as ``deap.algorithms.varOr`` does. Python's ``random`` (DEAP's source of randomness) is reseeded from
``(seed, generation)`` before each generation's variation, and each evaluation is seeded from ``(seed, generation,
index)``, so a run is a pure function of its config: the backend, the worker count and interruptions change
nothing but ``wall_s``.

Run directory (:mod:`bt_gp.rundir`): ``config.toml`` (resolved), ``generations.jsonl`` and ``generations.csv`` (one
row per generation), ``best.json`` (best individual so far), ``checkpoint.json`` (every ``checkpoint_every``
generations, at the end, and on Ctrl-C or a job that keeps killing its worker). The last two are written by a
background thread while the next generation is played; each is on disk before that generation is logged, and all are
when :func:`run` returns. A run holds its directory's lock (:class:`bt_gp.dirlock.DirLock`) while it writes there.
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
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from deap import algorithms, gp

from . import rundir
from .backends import WorkerCrashError, make_backend
from .config import Config, ConfigError, checked_config
from .deap_tools import sus_shifted
from .deap_tools import toolbox as make_toolbox
from .dirlock import DirLock
from .primitives import ensure_creator_classes
from .rundir import CHECKPOINT_VERSION, write_atomic
from .seeds import derive_seed, derive_seeds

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
    flushed to the operating system as it is written; :meth:`close` when the run ends."""

    def __init__(self, out: Path, keep_until: int | None) -> None:
        jsonl, csv_path = out / rundir.ROWS, out / rundir.ROWS_CSV
        rows: list[dict[str, Any]] = []
        if keep_until is not None and jsonl.exists():
            rows = rundir.read_rows(out, limit=keep_until + 1)
        self.rows = rows
        write_atomic(jsonl, "".join(json.dumps(r) + "\n" for r in rows))
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=LOG_KEYS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        write_atomic(csv_path, buf.getvalue())
        self._jsonl, self._csv = open(jsonl, "a"), open(csv_path, "a")  # noqa: SIM115 - open for the whole run
        self._writer = csv.DictWriter(self._csv, fieldnames=LOG_KEYS, lineterminator="\n")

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


def _checkpoint(
    files: _FileWriter, out: Path, gen: int, pop: list, best: Any, best_gen: int, evaluations: int, wall: float
) -> None:
    data = {
        "version": CHECKPOINT_VERSION,
        "generation": gen,
        "evaluations": evaluations,
        "wall_s": wall,
        "population": [_saved(ind) for ind in pop],
        "best": _saved(best, generation=best_gen),
    }
    files.write(out / rundir.CHECKPOINT, rundir.checkpoint_json(data))


def _write_best(files: _FileWriter, out: Path, best: Any, best_gen: int) -> None:
    from .nodes import to_mermaid, to_text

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
    meanwhile gets :class:`bt_gp.dirlock.DirLockedError` and changes nothing."""
    config, out = checked_config(config), Path(out)
    if resume and not out.is_dir():
        raise rundir.RunDirError(f"nothing to resume: {out} does not exist")
    with DirLock(out, f"run directory {out}"):
        return _run(config, out, resume, progress)


def _run(config: Config, out: Path, resume: bool, progress: Callable[[dict[str, Any], int], None] | None) -> RunResult:
    tb = make_toolbox(config)
    if resume:
        data = rundir.read_checkpoint(out)
        saved = rundir.read_config(out)
        if not saved.same_run(config):
            raise ConfigError(f"{out}/config.toml differs from the given config; resume with the saved one")
        start = data["generation"]
        pop = [_individual(p["tree"], p["evaluation"], tb.pset, p.get("q_table")) for p in data["population"]]
        best = _individual(data["best"]["tree"], data["best"]["evaluation"], tb.pset, data["best"].get("q_table"))
        best_gen, evaluations, wall0 = data["best"]["generation"], data["evaluations"], data["wall_s"]
        logs = _Logs(out, keep_until=start)
    else:
        if rundir.has_checkpoint(out):
            same = (out / rundir.CONFIG).exists() and rundir.read_config(out).same_run(config)
            if not same:
                raise ConfigError(f"{out} already holds a run with another config; use another --out")
            return _run(config, out, True, progress)  # the same run: continue (or just report) it
        rundir.write_config(out, config)
        logs = _Logs(out, keep_until=None)
        start = -1
        best, best_gen, evaluations, wall0 = None, 0, 0, 0.0
        pop = []
    backend = make_backend(config)
    cached = config.deterministic()  # evaluations that the previous generation's can stand for
    fits = [ind.evaluation["fitness"] for ind in pop]
    evaluation_s = 0.0
    t0 = time.perf_counter() - wall0
    done_gen = checkpointed = start
    files = _FileWriter()  # best.json and checkpoints
    stop = DeferredInterrupt()
    try:
        for gen in range(start + 1, config.generations + 1):
            earlier = files.given  # the files of the earlier generations
            random.seed(derive_seed(config.seed, gen, _INIT if gen == 0 else _VARY))
            if gen == 0:
                new = tb.population(config.population)
            else:
                elites = [tb.clone(pop[i]) for i in _ranked(fits)[: config.elites]]
                if config.reevaluate_elites:
                    for ind in elites:
                        del ind.fitness.values
                parents = [pop[i] for i in sus_shifted(fits, config.population - config.elites).tolist()]  # select
                new = elites + algorithms.varOr(
                    parents, tb, config.population - config.elites, config.crossover, config.mutation
                )
            n_new, hits, spent = _evaluate(new, gen, config, backend, pop if cached else None)
            evaluation_s += spent
            n_evals = evaluations + n_new
            fits = [ind.evaluation["fitness"] for ind in new]
            champion = new[_first_best(fits)]
            if best is None or champion.evaluation["fitness"] > best.evaluation["fitness"]:
                best, best_gen = tb.clone(champion), gen
                _write_best(files, out, best, best_gen)
            row = _row(gen, new, fits, n_evals, time.perf_counter() - t0)
            row["cache_hits"] = hits
            pop, evaluations = new, n_evals
            files.wait(earlier)  # on disk before this generation is logged, as if written at once
            logs.append(row)
            if gen % config.checkpoint_every == 0 or gen == config.generations:
                _checkpoint(files, out, gen, pop, best, best_gen, evaluations, time.perf_counter() - t0)
                checkpointed = gen
            done_gen = gen
            if progress:
                progress(row, config.generations)
            if stop.requested:
                raise KeyboardInterrupt
    except (KeyboardInterrupt, WorkerCrashError):
        if done_gen > checkpointed:  # keep every finished generation
            _checkpoint(files, out, done_gen, pop, best, best_gen, evaluations, time.perf_counter() - t0)
        raise
    finally:
        stop.restore()
        logs.close()
        backend.close()
        files.close()
    return RunResult(pop, best, best_gen, logs.rows, evaluation_s)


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
