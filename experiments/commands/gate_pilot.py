"""``python -m experiments gate-pilot [--out DIR] [--episodes 100] [--trees 100] [--tree-episodes 5]``: the pilot
behind the learned gates' default settings (``rl.kind = "dqn"`` / ``"actor_critic"``: inputs, sizes, learning rate,
optimiser, replay and target network).

Every variant (:data:`VARIANTS`: one setting changed at a time from a base per kind, and combinations of the best
single changes, beside the gate off and the tabular gate) plays on held-out episodes (``bt_gp.heldout_evaluations``,
the same episodes for every variant) of the default scenario and ``heavies_near``, with the paper's gate settings
and lambda 0.3:

1. the guarded rush ``Selector2(Sequence2(CFE, ACE), ACB)``, which a gate can only spoil (it wins every episode with
   the gate off), and the plain rush ``Selector2(ACE, ACB)``;
2. random initial trees (ramped half-and-half, as evolution starts), where the gate can repair a bad tree: their
   mean F_base and the shares of trees the variant makes better / worse than the tabular gate does.

Each variant's speed is measured too (game cycles per second of its episodes, in its worker). Writes
``pilot.json`` (every number) and ``pilot.md`` (the tables) to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import random
import time
from pathlib import Path
from typing import Any

import numpy as np

import bt_gp
from bt_gp import Config, EnvConfig, GateConfig
from bt_gp.evaluation.fitness import heldout_evaluations
from bt_gp.runs.dirlock import DirLock
from bt_gp.runs.rundir import write_all_atomic

from .. import cli
from ..analysis.heldout import parallel_map
from ..cli import episodes_arg, positive_arg

GUARDED_RUSH = "Selector2(Sequence2(CFE, ACE), ACB)"
RUSH = "Selector2(ACE, ACB)"
SCENARIOS = ("default", "heavies_near")
_BASE = {"inputs": "local", "hidden": 16, "layers": 1, "lr": 0.01, "optimizer": "adam"}
_CHANGES = [
    {},
    {"inputs": "context"},
    {"inputs": "all"},
    {"layers": 0},
    {"hidden": 8},
    {"hidden": 32},
    {"layers": 2},
    {"lr": 0.001},
    {"lr": 0.003},
    {"lr": 0.03},
    {"lr": 0.1},
    {"optimizer": "sgd"},
    {"optimizer": "sgd", "lr": 0.1},
]
_ONLY = {
    "dqn": [
        {"target_period": 50},
        {"target_period": 500},
        {"replay": 256, "batch": 8},
        {"replay": 1024, "batch": 32},
        {"replay": 1024, "batch": 32, "target_period": 200},
    ],
    "actor_critic": [],
}
_COMBINED = [
    {"inputs": "context", "optimizer": "sgd"},
    {"inputs": "context", "optimizer": "sgd", "lr": 0.03},
    {"inputs": "context", "optimizer": "sgd", "lr": 0.1},
    {"inputs": "context", "hidden": 8},
    {"hidden": 8, "optimizer": "sgd"},
    {"inputs": "context", "hidden": 8, "optimizer": "sgd"},
    {"inputs": "context", "layers": 0},
    {"layers": 0, "optimizer": "sgd", "lr": 0.1},
    {"inputs": "context", "layers": 0, "optimizer": "sgd", "lr": 0.1},
]
VARIANTS: list[tuple[str, dict[str, Any] | None]] = [("gate off", None), ("tabular", {})] + [
    (" ".join([kind] + [f"{k}={v}" for k, v in change.items()]), {"kind": kind, **_BASE, **change})
    for kind in ("dqn", "actor_critic")
    for change in _CHANGES + _ONLY[kind] + _COMBINED
]
"""(name, ``[rl]`` settings; None = the gate off): the base of each kind (``inputs local, hidden 16, layers 1, lr
0.01, adam``, online), one change at a time, and the same combinations of the single changes that did best on
the random trees for both kinds (the single changes' rows beside them show why), so that one default can serve
both."""


def variant_config(settings: dict[str, Any] | None, scenario: str) -> Config:
    """The evaluation config of a variant on a scenario (paper gate settings, lambda 0.3; GP-only for None)."""
    env = EnvConfig(scenario=scenario)
    if settings is None:
        return Config(lam=0.0, rl=GateConfig(enabled=False), env=env)
    return Config(lam=0.3, rl=GateConfig(**settings), env=env)


def score_variant(
    settings: dict[str, Any] | None, scenario: str, trees: list[str], episodes: int, tree_episodes: int
) -> dict[str, Any]:
    """Held-out F_base means of the two rushes and of every random tree under one variant on one scenario, and the
    variant's speed (cycles/s over all its episodes)."""
    cfg = variant_config(settings, scenario)
    heldout_evaluations(RUSH, cfg, 0, 1)  # warm-up: the worker's first call loads the compiled kernels
    cycles = 0.0
    start = time.perf_counter()

    def mean_f_base(tree: str, n: int) -> float:
        nonlocal cycles
        evs = heldout_evaluations(tree, cfg, 0, n)
        cycles += sum(e.length for e in evs)
        return float(np.mean([e.f_base for e in evs]))

    out = {
        "guarded_rush": mean_f_base(GUARDED_RUSH, episodes),
        "rush": mean_f_base(RUSH, episodes),
        "random_trees": [mean_f_base(t, tree_episodes) for t in trees],
    }
    wall = time.perf_counter() - start
    return {**out, "wall_s": wall, "cycles_per_s": cycles / wall}


def _call(args: tuple) -> dict[str, Any]:
    return score_variant(*args)


def _markdown(results: dict[str, dict[str, dict]], args: argparse.Namespace, wall: float) -> str:
    lines = [
        "# The learned gates' pilot, on held-out episodes",
        "",
        f"Command: `python -m experiments gate-pilot --episodes {args.episodes} --trees {args.trees} "
        f"--tree-episodes {args.tree_episodes}` ({wall:.0f} s).",
        "",
        f"Guarded rush and rush: {args.episodes} held-out episodes each; random trees: {args.trees} initial "
        f"trees, {args.tree_episodes} episodes each. Better / worse: the share of random trees whose mean "
        "F_base the variant raises / lowers against the tabular gate. Speed: game cycles per second of the "
        "variant's episodes (one worker; the machine was shared, compare within a column).",
        "",
    ]
    for scenario in SCENARIOS:
        tab = np.array(results["tabular"][scenario]["random_trees"])
        lines += [
            f"## {scenario}",
            "",
            "| variant | guarded rush | rush | random trees (mean F_base) | better | worse | cycles/s |",
            "|---|---|---|---|---|---|---|",
        ]
        for name, _ in VARIANTS:
            r = results[name][scenario]
            v = np.array(r["random_trees"])
            lines.append(
                f"| {name} | {r['guarded_rush']:.2f} | {r['rush']:.2f} | {v.mean():.2f} | "
                f"{np.mean(v > tab + 1e-9):.0%} | {np.mean(v < tab - 1e-9):.0%} | {r['cycles_per_s']:,.0f} |"
            )
        lines.append("")
    return "\n".join(lines)


def _measure(args: argparse.Namespace, out: Path) -> None:
    random.seed(1)
    trees = [str(t) for t in bt_gp.toolbox().population(args.trees)]
    t0 = time.perf_counter()
    tasks = [
        (settings, scenario, trees, args.episodes, args.tree_episodes)
        for _, settings in VARIANTS
        for scenario in SCENARIOS
    ]
    scored = iter(parallel_map(_call, tasks, args.jobs))
    results = {name: {scenario: next(scored) for scenario in SCENARIOS} for name, _ in VARIANTS}
    wall = time.perf_counter() - t0
    data = {
        "trees": trees,
        "variants": [{"name": n, "rl": s} for n, s in VARIANTS],
        "results": results,
        "wall_s": wall,
        "command": vars(args),
    }
    write_all_atomic(out, {"pilot.json": json.dumps(data, indent=2), "pilot.md": _markdown(results, args, wall)})


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("gate-pilot", __doc__)
    cli.add_jobs(ap)
    ap.add_argument("--out", default="runs/gate_pilot", help="output directory")
    ap.add_argument("--episodes", type=episodes_arg, default=100, help="held-out episodes per rush")
    ap.add_argument("--trees", type=positive_arg, default=100, help="random initial trees")
    ap.add_argument("--tree-episodes", type=episodes_arg, default=5, help="held-out episodes per random tree")
    args = ap.parse_args(argv)
    out = Path(args.out)
    with DirLock(out, f"output folder {out}"):
        _measure(args, out)
    print(f"written: {out / 'pilot.md'}")
    return cli.EXIT_OK
