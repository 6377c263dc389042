"""``python -m experiments report DIR... [--out DIR] [--test-episodes M]``: held-out scores, the paper's Table 4,
Figures 2-5 and cross-seed statistics.

Training numbers come from the run logs (``config.toml``, ``generations.jsonl``, ``best.json``): they are what
evolution saw, one noisy episode per evaluation, and the logged best is the best of many draws. Every reported
comparison is made on held-out numbers instead: each run's final best tree re-played on M fresh episodes
(``experiments.analysis.heldout``, written to ``heldout.json``), and Figure 2's dashed curves re-score the best of
every K-th generation the same way.

Runs are grouped by configuration (everything but the seed and the backend); a group's curves are the mean over
its seeds with a 95% band. Each group is compared with the GP-only group (lambda 0, gate off) of the same
protocol, scenario, opponent and env settings: Mann-Whitney U, Vargha-Delaney A12, the difference of means and
(only against a clearly positive baseline) the relative change, both with bootstrap 95% CIs; a Lamarckian group
(``rl.inherit_q``) also with its Baldwinian twin. The same statistics are given for the behaviour metrics of the
final bests (``experiments.analysis.behaviour``, ``behaviour.json``) and for their held-out F_base on settings they were
not evolved on (``experiments.analysis.transfer``, ``transfer.json``), and the report says which factor (gate, lambda,
inheritance) moves the held-out F_base and which only moves the training fitness.

The report holds its output folder's lock while it computes (``bt_gp.runs.dirlock``) and writes its files only at the
end, all staged before any is replaced (``bt_gp.runs.rundir.write_all_atomic``): a report stopped before then leaves
the previous report's files as they were. It refuses a run directory that a live process is still writing.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from bt_gp.config import ConfigError
from bt_gp.runs.dirlock import DirLock
from bt_gp.runs.rundir import RunDirError, write_all_atomic

from .. import cli
from ..analysis import sections
from ..analysis.behaviour import behaviour_entry
from ..analysis.figures import figures
from ..analysis.groups import (
    BEHAVIOUR_MEASURES,
    HELDOUT_MEASURES,
    TRAINING_MEASURES,
    Run,
    baldwinian_twin,
    cross_seed,
    group_runs,
    load_runs,
    transfer_families,
    transfer_measures,
)
from ..analysis.heldout import parallel_map, score_runs
from ..analysis.transfer import transfer_scores
from ..cli import episodes_arg, positive_arg


def _score_finals(
    ordered: list[tuple[str, Run]], out: Path, test_episodes: int, curve_points: int, jobs: int
) -> list[dict[str, Any]]:
    """``heldout.json``'s entries of the runs of ``ordered`` (``(group, run)`` pairs), each also kept as its run's
    ``heldout``."""
    entries = score_runs(
        [(r.path, r.config, r.rows) for _, r in ordered],
        out,
        [n for n, _ in ordered],
        test_episodes,
        curve_points,
        jobs,
    )
    for (_, r), entry in zip(ordered, entries, strict=True):
        r.heldout = entry
    return entries


def _measure_finals(
    ordered: list[tuple[str, Run]],
    entries: list[dict[str, Any]],
    behaviour_episodes: int,
    transfer_episodes: int,
    jobs: int,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """``behaviour.json``'s and ``transfer.json``'s objects of the final bests of ``ordered``, each run's also kept
    as its ``behaviour`` and ``transfer``."""
    finals = [(r.heldout["tree"], r.config) for _, r in ordered]
    behaviour = parallel_map(behaviour_entry, [(t, c, behaviour_episodes) for t, c in finals], jobs)
    transfer = parallel_map(transfer_scores, [(t, c, transfer_episodes) for t, c in finals], jobs)
    behaviour_json, transfer_json = [], []
    for (name, r), entry, b, t in zip(ordered, entries, behaviour, transfer, strict=True):
        r.behaviour, r.transfer = b, t
        who = {"run": entry["run"], "config": name, "seed": r.config.seed}
        behaviour_json.append({**who, **b})
        transfer_json += [{**who, "setting": s, **v} for s, v in t.items()]
    return behaviour_json, transfer_json


def _statistics(groups: dict[str, list[Run]]) -> tuple[dict[str, Any], dict[tuple[str, ...], Any]]:
    """``stats.json``'s content, and its transfer statistics by their settings."""
    transfer_stats = {
        settings: cross_seed(family, transfer_measures(settings))
        for settings, family in transfer_families(groups).items()
    }
    stats = {
        "heldout": cross_seed(groups, HELDOUT_MEASURES),
        "training": cross_seed(groups, TRAINING_MEASURES),
        "lamarckian_vs_baldwinian": cross_seed(groups, HELDOUT_MEASURES, against=baldwinian_twin),
        "behaviour": cross_seed(groups, BEHAVIOUR_MEASURES),
        "transfer": {", ".join(settings): st for settings, st in transfer_stats.items()},
        "table4": {
            name: [dict(r.metrics, seed=r.config.seed, run=str(r.path)) for r in rs] for name, rs in groups.items()
        },
    }
    return stats, transfer_stats


def write_report(
    paths: list[str | Path],
    out: str | Path | None = None,
    test_episodes: int = 100,
    curve_points: int = 20,
    jobs: int = 0,
    behaviour_episodes: int = 20,
    transfer_episodes: int = 100,
) -> Path:
    """Compute everything from the runs under ``paths`` and write it to ``out`` (default: the first path):
    ``heldout.json`` (each run's final best on ``test_episodes`` fresh episodes, and the best of every K-th
    generation, ``curve_points`` of them), ``behaviour.json`` (the behaviour metrics of each final best on its
    first ``behaviour_episodes`` held-out episodes, through the env API), ``transfer.json`` (each final best on
    ``transfer_episodes`` held-out episodes of every transfer setting), ``table4.md``, ``stats.json``, the
    figures and ``report.md``, whose path is returned."""
    runs = load_runs(paths)
    if not runs:
        raise RunDirError(f"no run directories (with generations.jsonl) under {', '.join(map(str, paths))}")
    if test_episodes < 2:
        raise ConfigError(f"--test-episodes must be >= 2 (a mean and its interval), got {test_episodes}")
    out = Path(out or paths[0])
    with DirLock(out, f"report folder {out}"):
        groups = group_runs(runs)
        ordered = [(name, r) for name, rs in groups.items() for r in rs]
        entries = _score_finals(ordered, out, test_episodes, curve_points, jobs)
        behaviour_json, transfer_json = _measure_finals(ordered, entries, behaviour_episodes, transfer_episodes, jobs)
        stats, transfer_stats = _statistics(groups)
        pngs = figures(groups)
        md = sections.report(
            groups, stats, transfer_stats, list(pngs), test_episodes, behaviour_episodes, transfer_episodes
        )
        write_all_atomic(
            out,
            {
                "heldout.json": json.dumps(entries, indent=2),
                "behaviour.json": json.dumps(behaviour_json, indent=2),
                "transfer.json": json.dumps(transfer_json, indent=2),
                "table4.md": sections.table4(groups),
                "stats.json": json.dumps(stats, indent=2),
                **pngs,
                "report.md": md,
            },
        )
    return out / "report.md"


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("report", __doc__)
    ap.add_argument("dirs", nargs="+", help="run directories, or directories holding run directories")
    ap.add_argument("--out", help="where to write the report (default: the first DIR)")
    ap.add_argument(
        "--test-episodes",
        type=episodes_arg,
        default=100,
        metavar="M",
        help="fresh episodes each final best is re-played on (default 100)",
    )
    ap.add_argument(
        "--curve-points",
        type=positive_arg,
        default=20,
        metavar="P",
        help="generations re-scored for the held-out curves (every G/P-th; default 20)",
    )
    ap.add_argument(
        "--behaviour-episodes",
        type=positive_arg,
        default=20,
        metavar="B",
        help="held-out episodes the behaviour metrics are measured on (env API; default 20)",
    )
    ap.add_argument(
        "--transfer-episodes",
        type=episodes_arg,
        default=100,
        metavar="T",
        help="held-out episodes per transfer setting (default 100)",
    )
    args = ap.parse_args(argv)
    path = write_report(
        args.dirs,
        args.out,
        args.test_episodes,
        args.curve_points,
        behaviour_episodes=args.behaviour_episodes,
        transfer_episodes=args.transfer_episodes,
    )
    print(f"report written: {path}")
    return cli.EXIT_OK
