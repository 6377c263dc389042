"""``python -m experiments battle-cost [--scenarios A,B] [--episodes K] [--generations G] [--out FILE]``: what the
large battles cost on one core, before a campaign is scheduled on them.

For every scenario (default :data:`SCENARIOS`, docs/envs.md "Scenarios") and both arms of :data:`ARMS` (GP-only:
``paper_gp_only.toml``; GP+RL: ``paper.toml``, the tabular gate, lambda 0.3), on the fused path, serial backend
(one process, one core):

- ``episode_ms`` and ``episode_cpu_ms``: the wall and CPU milliseconds of one held-out episode
  (``bt_gp.heldout_evaluations`` of ``--episodes`` fresh episodes, one compiled call, divided by the episodes it
  played: one for a deterministic config) of each tree of :data:`TREES`, and the episodes' mean length in cycles
  (``episode_cycles``);
- ``generation_s``: the wall seconds of each of generations 0 .. ``--generations`` of an ``N = 100`` run of the
  arm's protocol (seed 1, in a temporary folder, ``bt_gp.runs.evolution.run``; the differences of its log's
  ``wall_s``: evaluation, variation and logs) and its CPU seconds (``generation_cpu_s``), with the evaluations it
  made, the cache's hits among them (a
  deterministic config does not play again a tree the previous generation or an earlier individual played) and the
  population's mean episode length in cycles.

One JSON object per scenario and arm is printed per line; ``--out`` also writes them to a JSON file (a list). The
first call in a fresh checkout compiles the kernels: it is played once untimed first.

``--runs DIR...`` measures nothing: it prints (and with ``--out`` writes) :func:`run_cost` of every run directory
at or below the folders, the cost per generation a campaign's runs logged (``generations.jsonl`` is not kept in the
repository; this summary is).
"""

from __future__ import annotations

import json
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from bt_gp import Config
from bt_gp.evaluation.fitness import heldout_evaluations
from bt_gp.runs import rundir
from bt_gp.runs.evolution import run

from .. import cli
from ..campaigns import CONFIGS
from ..cli import episodes_arg, positive_arg

SCENARIOS = ("melee12x12", "melee16x16", "melee14x12", "melee24x24")
ARMS = {"gp_only": "paper_gp_only.toml", "gp_rl": "paper.toml"}
TREES = {"rush": "Selector2(Sequence2(CFE, ACE), ACB)", "huddle": "Selector2(Sequence2(CFA, ACE), MTCA)"}
"""The trees timed on held-out episodes: the guarded rush (every unit attacks its closest enemy) and a tree that
attacks only beside an ally and otherwise moves to its closest ally."""


def arm_config(arm: str, scenario: str, population: int = 100, generations: int = 2) -> Config:
    """The arm's protocol (:data:`ARMS`) on ``scenario``, serial backend, fused path."""
    sets = [f"env.scenario={scenario}", f"population={population}", f"generations={generations}", "seed=1"]
    return Config.from_toml(CONFIGS / ARMS[arm], sets + ["backend=serial", "fused=true"])


def episode_cost(tree: str, config: Config, episodes: int) -> dict[str, float]:
    """Per held-out episode of ``tree``: wall and CPU (this process's, ``time.process_time``) milliseconds, and
    the episodes' mean length in cycles."""
    wall, cpu = time.perf_counter(), time.process_time()
    evs = heldout_evaluations(tree, config, config.seed, episodes)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    played = 1 if config.deterministic() else episodes
    return {
        "episode_ms": round(1000 * wall / played, 3),
        "episode_cpu_ms": round(1000 * cpu / played, 3),
        "episode_cycles": sum(e.length for e in evs) / len(evs),
    }


def generation_cost(config: Config) -> list[dict[str, Any]]:
    """:func:`generation_costs` of a run of ``config`` played in a temporary folder, with each generation's CPU
    seconds (``generation_cpu_s``: this process's ``time.process_time`` from the previous generation's log row
    to this one's, the serial backend evaluating in this process), which a loaded machine does not inflate."""
    marks = [time.process_time()]
    with tempfile.TemporaryDirectory() as tmp:
        run(config, Path(tmp) / "run", progress=lambda row, total: marks.append(time.process_time()))
        costs = generation_costs(rundir.read_rows(Path(tmp) / "run"))
    for cost, start, end in zip(costs, marks[:-1], marks[1:], strict=True):
        cost["generation_cpu_s"] = round(end - start, 3)
    return costs


def generation_costs(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per generation of a run's log rows (``generations.jsonl``): its wall seconds (the difference of the
    cumulative ``wall_s``, which a resumed run continues), evaluations, cache hits and the population's mean
    episode length in cycles."""
    out, wall, evaluations = [], 0.0, 0
    for row in rows:
        out.append(
            {
                "gen": row["gen"],
                "generation_s": round(row["wall_s"] - wall, 3),
                "evaluations": row["evaluations"] - evaluations,
                "cache_hits": row["cache_hits"],
                "mean_length": row["mean_length"],
            }
        )
        wall, evaluations = row["wall_s"], row["evaluations"]
    return out


def run_cost(folder: Path) -> dict[str, Any]:
    """The cost of a finished or running run directory: its generations logged, total wall seconds, mean and
    median seconds per generation after generation 0, and the mean over generations of the population's mean
    episode length in cycles."""
    costs = generation_costs(rundir.read_rows(folder))
    later = [c["generation_s"] for c in costs[1:]] or [c["generation_s"] for c in costs]
    return {
        "run": str(folder),
        "generations": costs[-1]["gen"],
        "wall_s": round(sum(c["generation_s"] for c in costs), 1),
        "generation_s_mean": round(statistics.fmean(later), 3),
        "generation_s_median": round(statistics.median(later), 3),
        "mean_length": round(statistics.fmean(c["mean_length"] for c in costs), 1),
    }


def measure(scenario: str, arm: str, episodes: int, generations: int) -> dict[str, Any]:
    """The cost figures of one scenario and arm (the module docstring)."""
    config = arm_config(arm, scenario, generations=generations)
    heldout_evaluations(TREES["rush"], config, 0, 1)  # compiles the kernels for this config, untimed
    return {
        "scenario": scenario,
        "arm": arm,
        "episodes": {name: episode_cost(tree, config, episodes) for name, tree in TREES.items()},
        "generations": generation_cost(config),
    }


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("battle-cost", __doc__)
    ap.add_argument("--scenarios", default=",".join(SCENARIOS), help="comma-separated scenario names")
    ap.add_argument("--arms", default=",".join(ARMS), help=f"comma-separated arms of {', '.join(ARMS)}")
    ap.add_argument("--episodes", type=episodes_arg, default=20, help="held-out episodes per tree (default 20)")
    ap.add_argument("--generations", type=positive_arg, default=2, help="generations after generation 0 (default 2)")
    ap.add_argument("--out", help="JSON file the figures are written to")
    ap.add_argument(
        "--runs",
        nargs="+",
        metavar="DIR",
        help="instead: the cost per generation of the run directories at or below DIR (run_cost), measuring nothing",
    )
    args = ap.parse_args(argv)
    if args.runs:
        return _write([run_cost(folder) for folder in rundir.find(args.runs)], args.out)
    arms = args.arms.split(",")
    unknown = sorted(set(arms) - set(ARMS))
    if unknown:
        ap.error(f"unknown arm(s) {', '.join(unknown)}; arms: {', '.join(ARMS)}")
    figures = []
    for scenario in args.scenarios.split(","):
        for arm in arms:
            figures.append(measure(scenario, arm, args.episodes, args.generations))
            print(json.dumps(figures[-1]), flush=True)
    return _write(figures, args.out, printed=True)


def _write(figures: list[dict[str, Any]], out: str | None, printed: bool = False) -> int:
    if not printed:
        for f in figures:
            print(json.dumps(f))
    if out:
        path = Path(out)
        rundir.write_all_atomic(path.parent, {path.name: json.dumps(figures, indent=1) + "\n"})
    return cli.EXIT_OK
