"""Evaluation backends: ``serial``, ``process`` (worker processes, all cores by default) and ``ray``.

Each maps :func:`bt_gp.evaluation.fitness.evaluate_job` over jobs ``(tree, config, seed)``; since an evaluation depends
only on its job, every backend returns the same results in the same order.

Both parallel backends survive a dead worker (the OOM killer, a stray signal, a node leaving a Ray cluster): the
jobs it had are played again elsewhere, which changes no result. A job that kills its worker more than
``Config.worker_retries`` times (a real crash in compiled code) raises :class:`WorkerCrashError` naming the tree
and the seed, so that ``bt_gp.evaluate_tree(tree, config, seed)`` replays it.
"""

from __future__ import annotations

import collections
import contextlib
import multiprocessing
import os
import signal
import traceback
from collections.abc import Callable, Sequence
from multiprocessing.connection import wait
from typing import Any

from ..config import Config, ConfigError
from ..evaluation.fitness import evaluate_job
from ..trees.nodes import to_string

BACKENDS = ("serial", "process", "ray")
"""The backends' names, ``Config.backend``'s choices (:func:`make_backend` builds the one named)."""

Job = tuple  # (tree string or node codes, Config, seed[, start Q-table])


class WorkerCrashError(RuntimeError):
    """A task killed its worker process more times than the retry bound allows (the message names the task)."""


class SerialBackend:
    """Evaluate in this process."""

    def map(self, jobs: Sequence[Job]) -> list[dict]:
        return [evaluate_job(j) for j in jobs]

    def close(self) -> None:
        pass


def _serve(conn: Any, current: Any, fn: Callable[[Any], Any], initializer: Callable | None, initargs: tuple) -> None:
    """A worker's loop: receive ``(start, items)``, send ``(start, [fn(item) or the exception it raised, ...])``.
    ``current`` holds the index of the item in hand (-1 between items), which tells the pool whom a death is due
    to. Ctrl-C is the driver's business. A worker whose driver is gone ends (it cannot count on an end of file:
    its forked siblings hold copies of the driver's ends of the pipes)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    driver = os.getppid()
    if initializer is not None:
        initializer(*initargs)
    while True:
        try:
            while not conn.poll(1.0):
                if os.getppid() != driver:
                    return
            task = conn.recv()
        except EOFError:  # the driver is gone
            return
        if task is None:
            return
        start, items = task
        out = []
        for k, item in enumerate(items):
            current.value = start + k
            try:
                out.append(fn(item))
            except BaseException as e:  # noqa: BLE001 - every failure goes back to the driver as a value
                e.add_note("".join(traceback.format_exception(e)).rstrip())
                out.append(e)
            current.value = -1
        conn.send((start, out))


def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        return f"signal {signal.Signals(-exitcode).name}"
    return f"exit code {exitcode}"


class _Worker:
    """One worker process, its end of the pipe, its ``current`` item and the ``(start, stop)`` tasks it was sent."""

    def __init__(self, ctx: Any, fn: Callable, initializer: Callable | None, initargs: tuple) -> None:
        self.conn, child = ctx.Pipe()
        self.current = ctx.RawValue("q", -1)
        self.proc = ctx.Process(target=_serve, args=(child, self.current, fn, initializer, initargs), daemon=True)
        self.proc.start()
        child.close()
        self.tasks: collections.deque[tuple[int, int]] = collections.deque()


class WorkerPool:
    """``workers`` processes applying ``fn`` to items, survivors of their own deaths.

    :meth:`map` sends the items in tasks of ``chunk`` consecutive items, up to ``ahead`` tasks to a worker at once
    while more tasks than workers are left (more than one hides the round trip between tasks; one keeps a task free
    until a worker can start it). When
    a worker dies, a new one takes its place and its unfinished tasks go out again; the item it had in hand is
    charged with the death, and an item charged more than ``retries`` times is given up: its slot in the result
    holds a :class:`WorkerCrashError`. ``fn`` must be deterministic for this to change nothing. Workers ignore
    Ctrl-C; they are daemonic, so they cannot start processes of their own.
    """

    def __init__(
        self,
        fn: Callable[[Any], Any],
        workers: int,
        retries: int,
        initializer: Callable | None = None,
        initargs: tuple = (),
    ) -> None:
        self.retries = retries
        self._ctx = multiprocessing.get_context()
        self._spawn = lambda: _Worker(self._ctx, fn, initializer, initargs)
        self._workers = [self._spawn() for _ in range(max(1, workers))]

    def map(
        self, items: Sequence[Any], chunk: int = 1, ahead: int = 1, poll: Callable[[], bool] | None = None
    ) -> list[Any]:
        """``[fn(item) for item in items]`` across the workers; an item whose ``fn`` raised holds the exception
        (with the worker's traceback as a note), one given up holds a :class:`WorkerCrashError`. ``poll()`` is
        called about every 0.2 s while waiting; once it returns true no task starts, the tasks in hand finish,
        and KeyboardInterrupt is raised."""
        results: list[Any] = [None] * len(items)
        todo = collections.deque((s, min(s + chunk, len(items))) for s in range(0, len(items), chunk))
        deaths: collections.Counter[int] = collections.Counter()
        stopping = False
        while todo or any(w.tasks for w in self._workers):
            for w in self._workers:  # the last tasks wait for whichever worker is free first
                while (
                    todo
                    and not stopping
                    and len(w.tasks) < (ahead if len(todo) > len(self._workers) else 1)
                    and w.proc.is_alive()
                ):
                    start, stop = todo.popleft()
                    w.tasks.append((start, stop))
                    try:
                        w.conn.send((start, items[start:stop]))
                    except OSError:  # it died: its sentinel says so below
                        break
            busy = [w for w in self._workers if w.tasks]
            ready = set(wait([w.conn for w in busy] + [w.proc.sentinel for w in busy], timeout=0.2) if busy else ())
            for k, w in enumerate(self._workers):
                dead = not w.proc.is_alive()
                if dead or w.conn in ready:
                    self._receive(w, results)
                if dead:
                    todo.extendleft(reversed(self._lost(w, results, deaths, stopping)))
                    self._workers[k] = self._spawn()
            if poll is not None and poll():
                stopping = True
        if stopping:
            raise KeyboardInterrupt
        return results

    @staticmethod
    def _receive(w: _Worker, results: list[Any]) -> None:
        """Take every finished task out of ``w``'s pipe (a dead worker's last sends are still good)."""
        while w.tasks:
            try:
                if not w.conn.poll():
                    return
                start, out = w.conn.recv()
            except (EOFError, OSError):
                return
            results[start : start + len(out)] = out
            w.tasks.popleft()

    def _lost(
        self, w: _Worker, results: list[Any], deaths: collections.Counter, stopping: bool
    ) -> list[tuple[int, int]]:
        """The tasks of dead worker ``w`` to send again; the item it had in hand is charged (or given up)."""
        w.conn.close()
        tasks, current = list(w.tasks), w.current.value
        if stopping:
            tasks = []
        if tasks and tasks[0][0] <= current < tasks[0][1]:
            deaths[current] += 1
            if deaths[current] > self.retries:
                results[current] = WorkerCrashError(
                    f"killed its worker {deaths[current]} times (last: {_death(w.proc.exitcode)})"
                )
                tasks[:1] = [(tasks[0][0], current), (current + 1, tasks[0][1])]
        return [t for t in tasks if t[0] < t[1]]

    def close(self) -> None:
        """Stop the workers (a worker busy with a task is terminated)."""
        for w in self._workers:
            with contextlib.suppress(OSError):
                w.conn.send(None)
        for w in self._workers:
            w.proc.join(timeout=1.0 if not w.tasks else 0)
            if w.proc.is_alive():
                w.proc.terminate()
                w.proc.join()
            w.conn.close()
        self._workers = []


def _job_text(job: Job) -> str:
    tree, config, seed = job[:3]  # a Lamarckian job also carries its start Q-table
    return f"{tree if isinstance(tree, str) else to_string(list(tree))} with seed {seed} (run seed {config.seed})"


class ProcessBackend:
    """A :class:`WorkerPool` of ``workers`` processes (0 = all cores; each builds its env once and reuses it),
    jobs sent in chunks of about a quarter of a worker's share. A job that kills its worker more than ``retries``
    times raises :class:`WorkerCrashError`."""

    def __init__(self, workers: int = 0, retries: int = 3) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.pool = WorkerPool(evaluate_job, self.workers, retries)

    def map(self, jobs: Sequence[Job]) -> list[dict]:
        results = self.pool.map(jobs, chunk=max(1, len(jobs) // (4 * self.workers)), ahead=2)
        for job, r in zip(jobs, results, strict=True):
            if isinstance(r, WorkerCrashError):
                raise WorkerCrashError(f"evaluating {_job_text(job)} {r}")
            if isinstance(r, BaseException):
                raise r
        return results

    def close(self) -> None:
        self.pool.close()


def evaluate_jobs(jobs: Sequence[Job]) -> list[dict]:
    """:func:`bt_gp.evaluation.fitness.evaluate_job` over a batch (one remote task per batch, not per evaluation)."""
    return [evaluate_job(j) for j in jobs]


class RayBackend:
    """Ray tasks, on a cluster (``ray_address``) or a local Ray started on demand. Jobs go out in batches, about
    four per CPU of the cluster: one task per evaluation cost more in Ray's per-task overhead than the episode.

    A task whose worker dies (or whose node leaves the cluster) is retried by Ray, up to ``retries`` times; a batch
    that still fails is played again one job per task, untried, to name the job that kills its worker in a
    :class:`WorkerCrashError`."""

    def __init__(self, address: str = "", retries: int = 3) -> None:
        try:
            import ray
        except ImportError:
            raise ConfigError("backend 'ray' needs Ray: pip install 'ray>=2'") from None
        self.ray = ray
        if not ray.is_initialized():
            ray.init(address=address or None, include_dashboard=False, log_to_driver=False)
        self.retries = retries
        self.task: Any = ray.remote(max_retries=retries)(evaluate_jobs)
        self.batches = 4 * max(1, int(ray.cluster_resources().get("CPU", 1)))

    def map(self, jobs: Sequence[Job]) -> list[dict]:
        size = max(1, -(-len(jobs) // self.batches))
        batches = [jobs[i : i + size] for i in range(0, len(jobs), size)]
        refs = [self.task.remote(b) for b in batches]
        return [r for batch, ref in zip(batches, refs, strict=True) for r in self._get(ref, batch)]

    def _get(self, ref: Any, batch: Sequence[Job]) -> list[dict]:
        lost = (self.ray.exceptions.WorkerCrashedError, self.ray.exceptions.NodeDiedError)
        try:
            return self.ray.get(ref)
        except lost:
            pass
        once = self.task.options(max_retries=0)
        refs = [once.remote([job]) for job in batch]
        out = []
        for job, one in zip(batch, refs, strict=True):
            try:
                out += self.ray.get(one)
            except lost as e:
                raise WorkerCrashError(
                    f"evaluating {_job_text(job)} killed its Ray worker {self.retries + 2} times ({type(e).__name__})"
                ) from None
        return out

    def close(self) -> None:
        pass


def make_backend(config: Config) -> SerialBackend | ProcessBackend | RayBackend:
    """The backend named by ``config.backend``, retrying jobs whose worker died ``config.worker_retries`` times."""
    if config.backend == "serial":
        return SerialBackend()
    if config.backend == "process":
        return ProcessBackend(config.workers, config.worker_retries)
    return RayBackend(config.ray_address, config.worker_retries)
