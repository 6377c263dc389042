"""``python -m experiments positive-control [--out DIR] [--episodes 100] [--calibration 10] [--config TOML]``: the
positive control of the gate measured before any evolution (docs/results/positive_control).

The setting is ``--config`` (default ``experiments/configs/positive_control.toml``: every episode draws one of the
``pens`` layouts, docs/envs.md). Every arm plays the same fresh episodes, the held-out stream of run seed 0
(``bt_gp.heldout_evaluations``; each episode's layout read from its seed, ``core.episode_start``), with lambda 0.3:

- **fixed trees, gate off**: the hand-written trees (:data:`HAND_TREES`) and every distinct tree of the
  ``heldout.json`` files named by ``--trees-from`` (the final bests of recorded studies; GP-only's final bests on
  this setting once they exist); the best of them on these very episodes is the baseline (a choice that favours
  the baseline);
- **the oracle gate**: the tabular gate with a fixed table told the draw (``rl.oracle_veto = ["ACE", ""]``: ACE
  vetoed where the Workers' pen is sealed, nothing where the Base's is), alpha 0, epsilon 0;
- **the patience gate**: the hand-written learner ``rl.kind = "patience"`` (``bt_gp.gate.patience``), not told
  the draw, epsilon 0;
- **the learning gates of the studies**: the paper's tabular gate (alpha 0.1, gamma 0.9, epsilon 0.1), DQN and
  actor-critic with their defaults.

Every gate plays every hand-written tree; the tree an arm is reported with is its best on ``--calibration``
separate episodes (the held-out stream of run seed 1). A mean weighs the layouts alike (the mean of the layouts'
means: the setting's expected value, whatever share of each layout the seeds drew; the mean over the episodes is
kept too); 95% intervals are percentile bootstraps stratified by layout (episodes resampled within each layout); the
oracle's margin over the best fixed tree and each learner's share of it are paired (the same
resampled episodes in every arm). Writes ``controls.json`` (every number, every episode's F_base and layout) and
``README.md`` (the tables, the command, the wall time) to ``--out``.
"""

from __future__ import annotations

import dataclasses
import glob
import json
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from bt_gp import Config, GateConfig
from bt_gp.evaluation.fitness import heldout_evaluations
from bt_gp.evaluation.fused import evaluation_seeds
from bt_gp.evaluation.seeds import heldout_seed
from bt_gp.runs.dirlock import DirLock
from bt_gp.runs.rundir import write_all_atomic
from microrts_env.envs.core import episode_start

from .. import cli
from ..analysis.heldout import parallel_map
from ..cli import episodes_arg

CONFIG = "experiments/configs/positive_control.toml"
HAND_TREES = (
    "ACE",
    "ACB",
    "IDLE",
    "MTCA",
    "Selector2(ACE, ACB)",
    "Selector2(ACB, ACE)",
    "Selector3(ACE, ACB, IDLE)",
    "Selector3(ACB, ACE, IDLE)",
    "Selector2(Sequence2(CFE, ACE), ACB)",
    "Selector2(Sequence2(CFB, ACB), ACE)",
    "Selector2(Sequence2(CFA, ACB), ACE)",
    "Selector2(Sequence2(CFA, ACE), ACB)",
    "Selector3(ACE, MTCA, ACB)",
    "Selector3(ACB, MTCA, ACE)",
)
"""The hand-written trees: each leaf alone, both orders of the two attack leaves, with and without guards."""
GATES: dict[str, dict[str, Any]] = {
    "oracle": {"alpha": 0.0, "epsilon": 0.0, "oracle_veto": ["ACE", ""]},
    "patience": {"kind": "patience", "epsilon": 0.0, "credit": "decider"},
    "tabular": {},
    "dqn": {"kind": "dqn"},
    "actor_critic": {"kind": "actor_critic"},
}
"""The gates measured on the hand-written trees, as ``[rl]`` overrides of the setting's gate (the paper's)."""
MEASURE_SEED, CALIBRATION_SEED = 0, 1  # the run seeds whose held-out streams the measurement and the choice use
BOOTSTRAP = 4000


def recorded_trees(patterns: Iterable[str]) -> list[str]:
    """Every distinct tree (a ``tree`` or ``best_tree`` string) in the JSON files the glob ``patterns`` match, most
    frequent first (ties in first-seen order)."""
    counts: dict[str, int] = {}

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                if key in ("tree", "best_tree") and isinstance(value, str):
                    counts[value] = counts.get(value, 0) + 1
                else:
                    walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    for pattern in patterns:
        for path in sorted(glob.glob(pattern)):
            walk(json.loads(Path(path).read_text()))
    return sorted(counts, key=lambda t: -counts[t])


def episode_layouts(config: Config, run_seed: int, episodes: int) -> np.ndarray:
    """int64 [episodes]: the layout (an index in ``env.scenarios``) of each held-out episode of ``run_seed``, as
    its reset draws it (held-out episode k is the one-episode evaluation of seed ``heldout_seed(run_seed, k)``)."""
    spec = config.env.spec()
    seeds = evaluation_seeds([heldout_seed(run_seed, k) for k in range(episodes)], 1)
    return np.array([episode_start(spec, seeding.np_random(seed)[0]).scenario_index for seed in seeds])


def f_bases(args: tuple[str, Config, int, int]) -> list[float]:
    """The F_base of each held-out episode of ``run_seed`` of one tree under one config (a parallel job)."""
    tree, config, run_seed, episodes = args
    return [e.f_base for e in heldout_evaluations(tree, config, run_seed, episodes)]


class Strata:
    """Episodes grouped by their layout: a mean weighs every layout alike (the mean of the layouts' means, what the
    setting's draw gives in expectation, whatever share of each layout the seeds drew), and its 95% interval is a
    percentile bootstrap stratified by layout (each layout's episodes drawn with replacement among that layout's,
    as many as it has), with the same resamples for every arm (paired)."""

    def __init__(self, layouts: np.ndarray, n_layouts: int, reps: int = BOOTSTRAP, seed: int = 39) -> None:
        rng = np.random.default_rng(seed)
        self.layouts, self.n_layouts = layouts, n_layouts
        self.groups = [np.flatnonzero(layouts == k) for k in range(n_layouts) if (layouts == k).any()]
        self.idx = [where[rng.integers(0, len(where), (reps, len(where)))] for where in self.groups]

    def mean(self, values: np.ndarray) -> float:
        """The mean over the layouts of ``values``' mean per layout (the layouts drawn at least once)."""
        return float(np.mean([values[where].mean() for where in self.groups]))

    def replicates(self, values: np.ndarray) -> np.ndarray:
        """float64 [reps]: :meth:`mean` of every bootstrap resample of ``values``."""
        return np.mean([values[idx].mean(axis=1) for idx in self.idx], axis=0)

    def interval(self, values: np.ndarray) -> list[float]:
        """The 95% percentile interval of :meth:`mean` over the resamples."""
        lo, hi = np.percentile(self.replicates(values), [2.5, 97.5])
        return [float(lo), float(hi)]

    def summary(self, values: np.ndarray) -> dict[str, Any]:
        """The mean F_base of one arm's episodes, its interval, its mean per layout and over the episodes."""
        return {
            "f_base_mean": self.mean(values),
            "f_base_ci95": self.interval(values),
            "per_layout": [float(values[self.layouts == k].mean()) for k in range(self.n_layouts)],
            "f_base_episode_mean": float(values.mean()),
        }


def measure(config: Config, trees: Sequence[str], episodes: int, calibration: int, jobs: int) -> dict[str, Any]:
    """Every arm of the module docstring on the setting ``config``."""
    gp_only = config.replace(rl=GateConfig(enabled=False))
    gates = {name: config.replace(rl=dataclasses.replace(config.rl, **rl)) for name, rl in GATES.items()}
    jobs_list: list[tuple[str, Config, int, int]] = [(t, gp_only, MEASURE_SEED, episodes) for t in trees]
    for gated in gates.values():  # each hand-written tree on the measured episodes, then on the calibration ones
        for t in HAND_TREES:
            jobs_list += [(t, gated, MEASURE_SEED, episodes), (t, gated, CALIBRATION_SEED, calibration)]
    scores = iter(np.array(x) for x in parallel_map(f_bases, jobs_list, jobs))
    fixed = {t: next(scores) for t in trees}
    played = {name: [(next(scores), next(scores)) for _ in HAND_TREES] for name in gates}
    n_layouts = len(config.env.scenarios)
    layouts = episode_layouts(config, MEASURE_SEED, episodes)
    strata = Strata(layouts, n_layouts)
    chooser = Strata(episode_layouts(config, CALIBRATION_SEED, calibration), n_layouts, reps=1)
    best_fixed = max(fixed, key=lambda t: strata.mean(fixed[t]))
    baseline = fixed[best_fixed]
    out: dict[str, Any] = {
        "layouts": list(config.env.scenarios),
        "episodes": episodes,
        "calibration_episodes": calibration,
        "episode_layouts": layouts.tolist(),
        "best_fixed": {"tree": best_fixed, **strata.summary(baseline)},
        "fixed": {t: strata.summary(v) for t, v in fixed.items()},
        "gates": {},
    }
    margin = None
    for name, rows in played.items():
        chosen = max(range(len(HAND_TREES)), key=lambda i: chooser.mean(rows[i][1]))
        values = rows[chosen][0]
        gain = values - baseline
        entry = {
            "rl": GATES[name],
            "tree": HAND_TREES[chosen],
            **strata.summary(values),
            "gain_over_best_fixed": strata.mean(gain),
            "gain_ci95": strata.interval(gain),
            "trees": {t: strata.summary(r[0]) for t, r in zip(HAND_TREES, rows, strict=True)},
            "episodes_f_base": values.tolist(),
        }
        if name == "oracle":
            margin = gain
        elif margin is not None and (strata.replicates(margin) > 0).all():  # a share of a positive margin only
            shares = strata.replicates(gain) / strata.replicates(margin)
            lo, hi = np.percentile(shares, [2.5, 97.5])
            entry["share_of_oracle_margin"] = strata.mean(gain) / strata.mean(margin)
            entry["share_ci95"] = [float(lo), float(hi)]
        out["gates"][name] = entry
    return out


def _f(x: float) -> str:
    return f"{x:.2f}"


def markdown(results: dict[str, Any], command: str, wall: float) -> str:
    """The README of the measurement: the arms' table, then the best fixed trees."""
    layouts = results["layouts"]
    per = " | ".join(layouts)
    best = results["best_fixed"]
    drawn = ", ".join(f"{n}: {results['episode_layouts'].count(k)}" for k, n in enumerate(layouts))
    lines = [
        "# The positive control, measured before evolution",
        "",
        f"Command: `{command}` ({wall:.0f} s wall on the shared machine).",
        "",
        (
            f"{results['episodes']} fresh episodes (the held-out stream of run seed {MEASURE_SEED}), every arm on "
            f"the same ones; the layouts as the seeds drew them ({drawn}); F_base is the mean of the layouts' "
            f"means. Each gate's tree is its best hand-written tree on {results['calibration_episodes']} separate "
            "episodes. Intervals: 95% percentile bootstrap, stratified by layout, paired across arms. The module "
            "docstring of `experiments/commands/positive_control.py` says what each arm is."
        ),
        "",
        f"| arm | tree | F_base | 95% CI | {per} | gain over best fixed | 95% CI | share of oracle margin | 95% CI |",
        ("|---|---|---|---|" + "---|" * len(layouts) + "---|---|---|---|"),
        f"| best fixed tree, gate off ({len(results['fixed'])} trees) | `{best['tree']}` | {_f(best['f_base_mean'])} | "
        f"[{_f(best['f_base_ci95'][0])}, {_f(best['f_base_ci95'][1])}] | "
        + " | ".join(_f(v) for v in best["per_layout"])
        + " | | | | |",
    ]
    for name, g in results["gates"].items():
        share = g.get("share_of_oracle_margin")
        share_text = "" if share is None else _f(share)
        share_ci = "" if share is None else f"[{_f(g['share_ci95'][0])}, {_f(g['share_ci95'][1])}]"
        lines.append(
            f"| {name} gate | `{g['tree']}` | {_f(g['f_base_mean'])} | [{_f(g['f_base_ci95'][0])}, "
            f"{_f(g['f_base_ci95'][1])}] | "
            + " | ".join(_f(v) for v in g["per_layout"])
            + f" | {_f(g['gain_over_best_fixed'])} | [{_f(g['gain_ci95'][0])}, {_f(g['gain_ci95'][1])}] | "
            f"{share_text} | {share_ci} |"
        )
    lines += [
        "",
        "## Every gate on every hand-written tree (mean F_base)",
        "",
        "| tree | gate off | " + " | ".join(results["gates"]) + " |",
        "|---|---|" + "---|" * len(results["gates"]) + "",
    ]
    for tree in HAND_TREES:
        off = results["fixed"][tree]["f_base_mean"]
        cells = [_f(g["trees"][tree]["f_base_mean"]) for g in results["gates"].values()]
        lines.append(f"| `{tree}` | {_f(off)} | " + " | ".join(cells) + " |")
    ranked = sorted(results["fixed"].items(), key=lambda kv: -kv[1]["f_base_mean"])
    lines += ["", "## The best fixed trees, gate off", "", f"| tree | F_base | {per} |"]
    lines.append("|---|---|" + "---|" * len(layouts))
    for tree, s in ranked[:10]:
        lines.append(f"| `{tree}` | {_f(s['f_base_mean'])} | " + " | ".join(_f(v) for v in s["per_layout"]) + " |")
    return "\n".join(lines) + "\n"


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("positive-control", __doc__)
    cli.add_jobs(ap)
    ap.add_argument("--out", default="runs/positive_control", help="output directory")
    ap.add_argument("--config", default=CONFIG, help="the setting (a config TOML with env.scenarios)")
    cli.add_set(ap, "config override (dotted for tables: env.max_cycles=3000); repeatable")
    ap.add_argument("--episodes", type=episodes_arg, default=100, help="fresh episodes per arm and tree")
    ap.add_argument("--calibration", type=episodes_arg, default=10, help="episodes that choose each gate's tree")
    ap.add_argument(
        "--trees-from",
        nargs="*",
        default=["docs/results/*/heldout.json"],
        help="globs of JSON files whose tree / best_tree strings join the fixed trees",
    )
    args = ap.parse_args(argv)
    config = Config.from_toml(args.config, args.set)
    if len(config.env.scenarios) < 2:
        return cli.fail(f"{args.config}: the positive control needs env.scenarios (two layouts or more)")
    trees = list(HAND_TREES) + [t for t in recorded_trees(args.trees_from) if t not in HAND_TREES]
    out = Path(args.out)
    command = "python -m experiments positive-control " + " ".join(argv)
    with DirLock(out, f"output folder {out}"):
        t0 = time.perf_counter()
        results = measure(config, trees, args.episodes, args.calibration, args.jobs)
        wall = time.perf_counter() - t0
        results["command"], results["wall_s"] = command, wall
        write_all_atomic(
            out, {"controls.json": json.dumps(results, indent=1), "README.md": markdown(results, command, wall)}
        )
    print(f"written: {out / 'README.md'}")
    return cli.EXIT_OK
