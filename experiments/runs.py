"""Running many evolution runs (seeds, configurations) resumably, with one progress bar over all of them."""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import shlex
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bt_gp.config import Config
from bt_gp.runs import rundir
from bt_gp.runs.backends import WorkerPool
from bt_gp.runs.evolution import DeferredInterrupt, run

from .cli import CampaignProgress


@dataclass(frozen=True)
class RunSpec:
    """One run: its configuration and run directory."""

    name: str
    config: Config
    out: Path


def finished(spec: RunSpec) -> bool:
    """Whether ``spec.out`` already holds this run, complete (its checkpoint is at the last generation)."""
    try:
        saved = rundir.read_config(spec.out)
        gen = rundir.read_checkpoint(spec.out)["generation"]
    except (rundir.RunDirError, KeyError):
        return False
    return saved.same_run(spec.config) and gen == spec.config.generations


def default_jobs(specs: list[RunSpec]) -> int:
    """How many runs to play at once: one per core when every run uses the default ``process`` backend (runs are
    independent, so whole runs side by side use the cores better than one run's generations split across them:
    variation, logging and dispatch run in parallel too), else 1 (the runs' own backend spreads the work)."""
    if all(s.config.backend == "process" for s in specs):
        return max(1, min(len(specs), os.cpu_count() or 1))
    return 1


class RunsFailed(RuntimeError):
    """Some runs of a campaign stopped with an error (the others finished): ``failures`` holds ``(spec, message)``
    pairs; the message lists them with the command that resumes each (re-running the campaign resumes them all)."""

    def __init__(self, failures: list[tuple[RunSpec, str]]) -> None:
        self.failures = failures
        lines = [f"{len(failures)} run(s) failed:"]
        for spec, message in failures:
            resume = (
                f"resume it alone: python -m experiments evolve --resume {shlex.quote(str(spec.out))}"
                if rundir.has_checkpoint(spec.out)
                else "no checkpoint yet: the campaign starts it again"
            )
            lines += [f"  {spec.name} ({spec.out}): {message}", f"    {resume}"]
        super().__init__("\n".join(lines))


def _one_line(e: BaseException) -> str:
    text = str(e).splitlines()
    return f"{type(e).__name__}: {text[0] if text else ''}"


_EVENTS: Any = None  # in a campaign worker: the queue its progress rows go to
_SENDING = False  # in a campaign worker: whether its main thread is putting a row on the queue
PROGRESS_INTERVAL_S = 0.1
"""A campaign worker sends a run's progress at most this often (and its last generation always), with the number
of generations the row stands for: the driver reads the queue about every 0.2 s, so the queue seldom fills."""
WATCH_INTERVAL_S = 0.5
"""How often a campaign worker's watchdog thread checks that the campaign's driver is alive."""


def _init_worker(events: Any) -> None:
    """A campaign worker sends its runs' progress rows to ``events`` (Ctrl-C is deferred by ``run`` during a run,
    ignored between runs), and a watchdog thread stops a send that blocks after the driver died
    (:func:`_watch_driver`)."""
    global _EVENTS
    _EVENTS = events
    if hasattr(signal, "pthread_kill"):  # POSIX; elsewhere a worker relies on its check at each generation
        signal.signal(signal.SIGUSR1, _interrupt_send)
        threading.Thread(target=_watch_driver, args=(os.getppid(),), name="driver-watchdog", daemon=True).start()


def _interrupt_send(signum: int, frame: Any) -> None:
    """SIGUSR1 in a campaign worker: a progress row being sent is abandoned with KeyboardInterrupt (the run then
    stops as when it finds its driver gone, at its last generation, checkpointed)."""
    if _SENDING:
        raise KeyboardInterrupt


def _watch_driver(driver: int) -> None:
    """Once the worker's parent ``driver`` is gone, signal the main thread every ``WATCH_INTERVAL_S`` until the
    worker ends. A worker blocked on a full queue (the driver stalled before it died) never reaches its own check,
    and gets no end of file: it and its siblings hold the queue's read end."""
    while os.getppid() == driver:
        time.sleep(WATCH_INTERVAL_S)
    main = threading.main_thread().ident
    assert main is not None  # the main thread has started: it started this one
    while True:
        signal.pthread_kill(main, signal.SIGUSR1)
        time.sleep(WATCH_INTERVAL_S)


def _run_in_worker(task: tuple[int, RunSpec]) -> None:
    """One whole run in a campaign worker process, evaluated serially there (same results on every backend); it
    resumes from its checkpoint if it has one (after a worker that died, too). If the campaign's driver is gone
    (killed), the run stops at its next generation, checkpointed, instead of running on unseen; a worker blocked
    sending progress to a driver that died stops within ``WATCH_INTERVAL_S``."""
    i, spec = task
    config = dataclasses.replace(spec.config, backend="serial")
    driver = os.getppid()
    unsent = 0
    last = time.perf_counter()

    def progress(row: dict[str, Any], total: int) -> None:
        global _SENDING
        nonlocal unsent, last
        if os.getppid() != driver:
            raise KeyboardInterrupt
        unsent += 1
        now = time.perf_counter()
        if row["gen"] == total or now - last >= PROGRESS_INTERVAL_S:
            _SENDING = True
            try:
                _EVENTS.put((i, row, total, unsent))
            finally:
                _SENDING = False
            unsent, last = 0, now

    run(config, spec.out, resume=rundir.has_checkpoint(spec.out), progress=progress)


def run_all(specs: list[RunSpec], progress: bool = True, jobs: int = 0) -> list[Path]:
    """Run every spec; finished runs are skipped, interrupted ones resumed from their checkpoints. ``jobs`` runs are
    played at once in worker processes (0: :func:`default_jobs`; 1: one after the other in this process, each on
    its own backend). A run that fails does not stop the others: when all have ended, :class:`RunsFailed` lists the
    failed ones. A campaign worker that dies (OOM killer, a stray signal) is replaced and its run resumed from its
    checkpoint, up to the largest ``worker_retries`` of the runs; then that run has failed. Ctrl-C lets every
    running run finish its generation and checkpoint, then raises KeyboardInterrupt; the same call continues the
    campaign."""
    bar = CampaignProgress(specs) if progress else None
    todo = []
    for spec in specs:
        if finished(spec):
            if bar:
                bar.skipped(spec)
        else:
            todo.append(spec)
    jobs = jobs or default_jobs(todo)
    failures = []
    if jobs <= 1 or len(todo) <= 1:
        for spec in todo:
            show = (lambda row, total, spec=spec: bar.update(spec, row, total)) if bar else None
            try:
                run(spec.config, spec.out, resume=rundir.has_checkpoint(spec.out), progress=show)
            except Exception as e:  # noqa: BLE001 - listed at the end; Ctrl-C still stops the campaign
                failures.append((spec, _one_line(e)))
    else:
        outcomes = _side_by_side(todo, jobs, bar)
        failures = [
            (spec, _one_line(r)) for spec, r in zip(todo, outcomes, strict=True) if isinstance(r, BaseException)
        ]
    if bar:
        for spec, message in failures:
            bar.fail(spec, message)
    if failures:
        raise RunsFailed(failures)
    return [s.out for s in specs]


def _side_by_side(todo: list[RunSpec], jobs: int, bar: CampaignProgress | None) -> list[Any]:
    """Play ``todo`` in a :class:`bt_gp.runs.backends.WorkerPool` of ``jobs`` campaign workers, passing their progress
    rows on (at most one per run every ``PROGRESS_INTERVAL_S``); each run's outcome (None or its exception)."""
    events = multiprocessing.SimpleQueue()  # put() writes at once, so a run's rows arrive before its task ends
    stop = DeferredInterrupt()
    pool = WorkerPool(_run_in_worker, jobs, max(s.config.worker_retries for s in todo), _init_worker, (events,))
    try:
        return pool.map(list(enumerate(todo)), poll=lambda: _drain(events, todo, bar) or stop.requested)
    finally:
        stop.restore()
        pool.close()
        _drain(events, todo, bar)


def _drain(events: Any, todo: list[RunSpec], bar: CampaignProgress | None) -> None:
    while not events.empty():
        i, row, total, generations = events.get()
        if bar:
            bar.update(todo[i], row, total, generations)
