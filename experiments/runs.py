"""Running many evolution runs (seeds, configurations) resumably, with one progress bar over all of them."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bt_gp.config import Config, ConfigError
from bt_gp.evolution import run


@dataclass(frozen=True)
class RunSpec:
    """One run: its configuration and run directory."""

    name: str
    config: Config
    out: Path


def parse_seeds(text: str) -> list[int]:
    """``"1..10"`` (inclusive range), ``"1,4,7"``, or one integer; a clear error otherwise."""
    try:
        if ".." in text:
            lo, hi = (int(x) for x in text.split("..", 1))
            if hi < lo:
                raise ValueError
            return list(range(lo, hi + 1))
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ConfigError(f"bad seed list {text!r}: use A..B, a comma list, or one integer") from None


def parse_floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ConfigError(f"bad number list {text!r}: use comma-separated numbers like 0,0.1,0.3") from None


def finished(spec: RunSpec) -> bool:
    """Whether ``spec.out`` already holds this run, complete (its checkpoint is at the last generation)."""
    ckpt, cfg = spec.out / "checkpoint.json", spec.out / "config.toml"
    if not (ckpt.exists() and cfg.exists()):
        return False
    try:
        saved = Config.from_toml(cfg)
        gen = json.loads(ckpt.read_text())["generation"]
    except (ConfigError, ValueError, KeyError):
        return False
    same = saved.same_run(spec.config)
    return same and gen == spec.config.generations


class _Progress:
    """One line over all runs: run i/n, its name, generation, best and mean fitness, overall ETA."""

    def __init__(self, specs: list[RunSpec], stream: Any = sys.stderr) -> None:
        self.total = sum(s.config.generations + 1 for s in specs)
        self.done = 0
        self.start = time.perf_counter()
        self.stream = stream
        self.n = len(specs)

    def begin(self, i: int, spec: RunSpec, skipped: bool) -> None:
        self.i, self.spec = i, spec
        if skipped:
            self.done += spec.config.generations + 1
            self.stream.write(f"run {i}/{self.n} {spec.name}: already finished, skipped\n")

    def __call__(self, row: dict[str, Any], total: int) -> None:
        self.done += 1
        elapsed = time.perf_counter() - self.start
        eta = elapsed / max(self.done, 1) * (self.total - self.done)
        width = 24
        filled = int(width * self.done / self.total)
        self.stream.write(f"\r[{'#' * filled}{'-' * (width - filled)}] run {self.i}/{self.n} {self.spec.name} "
                          f"gen {row['gen']}/{total} best {row['best_fitness']:.2f} mean {row['mean_fitness']:.2f} "
                          f"ETA {int(eta // 60)}m{int(eta % 60):02d}s   ")
        if row["gen"] == total:
            self.stream.write("\n")
        self.stream.flush()


def run_all(specs: list[RunSpec], progress: bool = True) -> list[Path]:
    """Run every spec in order; finished runs are skipped, interrupted ones resumed from their checkpoints."""
    bar = _Progress(specs) if progress else None
    for i, spec in enumerate(specs, 1):
        done = finished(spec)
        if bar:
            bar.begin(i, spec, done)
        if done:
            continue
        resume = (spec.out / "checkpoint.json").exists()
        run(spec.config, spec.out, resume=resume, progress=bar)
    return [s.out for s in specs]
