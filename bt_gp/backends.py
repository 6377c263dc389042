"""Evaluation backends: ``serial``, ``process`` (a process pool, all cores by default) and ``ray``.

Each maps :func:`bt_gp.fitness.evaluate_job` over jobs ``(tree, config, seed)``; since an evaluation depends only
on its job, every backend returns the same results in the same order.
"""

from __future__ import annotations

import os
import signal
from concurrent.futures import ProcessPoolExecutor
from typing import Callable, Sequence

from .config import Config, ConfigError
from .fitness import evaluate_job

Job = tuple  # (tree string, Config, seed)


class SerialBackend:
    """Evaluate in this process."""

    def map(self, jobs: Sequence[Job]) -> list[dict]:
        return [evaluate_job(j) for j in jobs]

    def close(self) -> None:
        pass


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the driver, which stops cleanly after the current generation."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class ProcessBackend:
    """A pool of worker processes (each builds its env once and reuses it)."""

    def __init__(self, workers: int = 0) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.pool = ProcessPoolExecutor(max_workers=self.workers, initializer=_ignore_sigint)

    def map(self, jobs: Sequence[Job]) -> list[dict]:
        chunk = max(1, len(jobs) // (4 * self.workers))
        return list(self.pool.map(evaluate_job, jobs, chunksize=chunk))

    def close(self) -> None:
        self.pool.shutdown()


def evaluate_jobs(jobs: Sequence[Job]) -> list[dict]:
    """:func:`bt_gp.fitness.evaluate_job` over a batch (one remote task per batch, not per evaluation)."""
    return [evaluate_job(j) for j in jobs]


class RayBackend:
    """Ray tasks, on a cluster (``ray_address``) or a local Ray started on demand. Jobs go out in batches, about
    four per CPU of the cluster: one task per evaluation cost more in Ray's per-task overhead than the episode."""

    def __init__(self, address: str = "") -> None:
        try:
            import ray
        except ImportError:
            raise ConfigError("backend 'ray' needs Ray: pip install 'ray>=2'") from None
        self.ray = ray
        if not ray.is_initialized():
            ray.init(address=address or None, include_dashboard=False, log_to_driver=False)
        self.task: Callable = ray.remote(evaluate_jobs)
        self.batches = 4 * max(1, int(ray.cluster_resources().get("CPU", 1)))

    def map(self, jobs: Sequence[Job]) -> list[dict]:
        size = max(1, -(-len(jobs) // self.batches))
        batches = [jobs[i:i + size] for i in range(0, len(jobs), size)]
        return [r for batch in self.ray.get([self.task.remote(b) for b in batches]) for r in batch]

    def close(self) -> None:
        pass


def make_backend(config: Config):
    """The backend named by ``config.backend``."""
    if config.backend == "serial":
        return SerialBackend()
    if config.backend == "process":
        return ProcessBackend(config.workers)
    return RayBackend(config.ray_address)
