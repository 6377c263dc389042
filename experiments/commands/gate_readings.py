"""``python -m experiments gate-readings [--out DIR] [--seeds 1..3] [--generations 200]``: the evidence behind the
default reading of the Q-learning gate (``GateConfig.credit``, ``gate_conditions``, ``fallback``).

For every combination of the three readings (3 x 2 x 2), all on held-out episodes (``bt_gp.heldout_evaluations``):

1. the guarded rush ``Selector2(Sequence2(CFE, ACE), ACB)`` and the plain rush ``Selector2(ACE, ACB)`` (both score
   F_base 25 with the gate off);
2. a random initial population (ramped half-and-half, as evolution starts): the mean F_base with the gate on,
   against the same trees with the gate off, and the share of trees the gate makes better or worse;
3. short GP+RL runs (paper settings but ``--generations``), and GP-only for reference: the held-out F_base, F and
   win rate of each run's final best, beside what evolution logged for it.

Writes ``readings.json`` (every number) and ``readings.md`` (the tables) to ``--out``, holding its lock
(``bt_gp.runs.dirlock``) meanwhile.
"""

from __future__ import annotations

import argparse
import itertools
import json
import random
import time
from pathlib import Path
from typing import Any

import numpy as np

import bt_gp
from bt_gp import Config, GateConfig
from bt_gp.gate import CREDITS, FALLBACKS
from bt_gp.runs.dirlock import DirLock
from bt_gp.runs.evolution import run
from bt_gp.runs.rundir import write_all_atomic

from .. import cli
from ..analysis.heldout import parallel_map, score_tree
from ..cli import episodes_arg, positive_arg

GUARDED_RUSH = "Selector2(Sequence2(CFE, ACE), ACB)"
RUSH = "Selector2(ACE, ACB)"
READINGS = [
    {"credit": c, "gate_conditions": g, "fallback": f}
    for c, g, f in itertools.product(CREDITS, (True, False), FALLBACKS)
]


def reading_name(reading: dict[str, Any] | None) -> str:
    if reading is None:
        return "gate off (GP-only)"
    conditions = "gated" if reading["gate_conditions"] else "ungated"
    return f"credit {reading['credit']}, conditions {conditions}, fallback on {reading['fallback']}"


def _config(reading: dict[str, Any] | None, **top: Any) -> Config:
    if reading is None:
        return Config(lam=0.0, rl=GateConfig(enabled=False), **top)
    return Config(lam=0.3, rl=GateConfig(**reading), **top)


def score_fixed_trees(
    reading: dict[str, Any] | None, trees: list[str], episodes: int, tree_episodes: int
) -> dict[str, Any]:
    """Held-out F_base of the two rushes and of every tree of ``trees`` under ``reading``."""
    cfg = _config(reading)
    return {
        "guarded_rush": score_tree(GUARDED_RUSH, cfg, 0, episodes)["f_base_mean"],
        "rush": score_tree(RUSH, cfg, 0, episodes)["f_base_mean"],
        "random_trees": [score_tree(t, cfg, 0, tree_episodes)["f_base_mean"] for t in trees],
    }


def short_run(reading: dict[str, Any] | None, seed: int, generations: int, out: Path, episodes: int) -> dict[str, Any]:
    """One short evolution run under ``reading`` and the held-out scores of its final best."""
    cfg = _config(reading, generations=generations, seed=seed, backend="serial")
    t0 = time.perf_counter()
    rows = run(cfg, out).rows
    last = rows[-1]
    held = score_tree(last["best_tree"], cfg, seed, episodes)
    return {
        "reading": reading,
        "seed": seed,
        "tree": last["best_tree"],
        "train_f_base": last["best_f_base"],
        "train_fitness": last["best_fitness"],
        "heldout_f_base": held["f_base_mean"],
        "heldout_f_base_ci95": held["f_base_ci95"],
        "heldout_fitness": held["fitness_mean"],
        "win_rate": held["win_rate"],
        "length_mean": held["length_mean"],
        "wall_s": time.perf_counter() - t0,
    }


def _call(args: tuple) -> Any:
    fn, *rest = args
    return fn(*rest)


def _markdown(fixed: list[dict], runs: list[dict], off: dict, args: argparse.Namespace) -> str:
    base = np.array(off["random_trees"])
    lines = [
        "# The gate's readings, measured on held-out episodes",
        "",
        (
            f"Command: `python -m experiments gate-readings --seeds {args.seeds} --generations {args.generations} "
            f"--episodes {args.episodes} --trees {args.trees}`."
        ),
        "",
        (
            f"## Fixed trees ({args.episodes} held-out episodes each) and {args.trees} random initial trees "
            f"({args.tree_episodes} episodes each)"
        ),
        "",
        (
            "| reading | guarded rush F_base | rush F_base | random trees: mean F_base (gate off: "
            f"{base.mean():.2f}) | better than gate off | worse |"
        ),
        "|---|---|---|---|---|---|",
        f"| {reading_name(None)} | {off['guarded_rush']:.2f} | {off['rush']:.2f} | {base.mean():.2f} | - | - |",
    ]
    for f in fixed:
        v = np.array(f["random_trees"])
        lines.append(
            f"| {reading_name(f['reading'])} | {f['guarded_rush']:.2f} | {f['rush']:.2f} | {v.mean():.2f} | "
            f"{np.mean(v > base + 1e-9):.0%} | {np.mean(v < base - 1e-9):.0%} |"
        )
    lines += [
        "",
        (
            f"## Short runs (N 100, G {args.generations}, paper settings otherwise; final best on "
            f"{args.episodes} held-out episodes)"
        ),
        "",
        (
            "| reading | seeds | logged F (mean) | logged F_base | held-out F_base (mean, min..max) | held-out F | "
            "win rate |"
        ),
        "|---|---|---|---|---|---|---|",
    ]
    for key in [None] + READINGS:
        rs = [r for r in runs if r["reading"] == key]
        hb = [r["heldout_f_base"] for r in rs]
        lines.append(
            f"| {reading_name(key)} | {len(rs)} | {np.mean([r['train_fitness'] for r in rs]):.2f} | "
            f"{np.mean([r['train_f_base'] for r in rs]):.2f} | "
            f"{np.mean(hb):.2f} ({min(hb):.2f}..{max(hb):.2f}) | "
            f"{np.mean([r['heldout_fitness'] for r in rs]):.2f} | "
            f"{np.mean([r['win_rate'] for r in rs]):.2f} |"
        )
    return "\n".join(lines) + "\n"


def _measure(args: argparse.Namespace, seeds: list[int], out: Path) -> None:
    random.seed(1)
    trees = [str(t) for t in bt_gp.toolbox().population(args.trees)]
    t0 = time.perf_counter()
    tasks = [(score_fixed_trees, r, trees, args.episodes, args.tree_episodes) for r in [None] + READINGS]
    tasks += [
        (short_run, r, s, args.generations, out / "runs" / f"{i}_s{s}", args.episodes)
        for i, r in enumerate([None] + READINGS)
        for s in seeds
    ]
    results = parallel_map(_call, tasks, args.jobs)
    n_fixed = len(READINGS) + 1
    off, fixed, runs = results[0], results[1:n_fixed], results[n_fixed:]
    for f, r in zip(fixed, READINGS, strict=True):
        f["reading"] = r
    off["reading"] = None
    data = {
        "trees": trees,
        "fixed": [off] + fixed,
        "runs": runs,
        "wall_s": time.perf_counter() - t0,
        "command": vars(args),
    }
    md = _markdown(fixed, runs, off, args) + f"\nWall time: {data['wall_s']:.0f} s.\n"
    write_all_atomic(out, {"readings.json": json.dumps(data, indent=2), "readings.md": md})


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("gate-readings", __doc__)
    cli.add_jobs(ap)
    ap.add_argument("--out", default="runs/gate_readings", help="output directory")
    ap.add_argument("--seeds", default="1..3", help="seeds of the short runs (A..B or a comma list)")
    ap.add_argument("--generations", type=positive_arg, default=200, help="generations of each short run")
    ap.add_argument(
        "--episodes", type=episodes_arg, default=100, help="held-out episodes per fixed tree and final best"
    )
    ap.add_argument("--trees", type=positive_arg, default=100, help="random initial trees")
    ap.add_argument("--tree-episodes", type=episodes_arg, default=10, help="held-out episodes per random tree")
    args = ap.parse_args(argv)
    seeds = cli.parse_seeds(args.seeds)  # the command line keeps its text (readings.json records it)
    out = Path(args.out)
    with DirLock(out, f"output folder {out}"):
        _measure(args, seeds, out)
    print(f"written: {out / 'readings.md'}")
    return cli.EXIT_OK
