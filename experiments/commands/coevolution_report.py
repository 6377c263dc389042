"""``python -m experiments coevolution-report DIR... --rush DIR... --out OUT [--episodes 100] [--jobs J]``: do
coevolved Blue trees beat rush-trained ones, on fresh episodes?

``DIR...`` hold coevolution run directories (``python -m experiments coevolve``), ``--rush DIR...`` one-population
runs trained against the scripted Red (``evolve``, ``reproduce``, ``factorial``, or their recorded folders of
``config.toml`` and ``best.json`` beside the report's ``heldout.json``); every run must play the same two-team episode
(one scenario per report). Runs are grouped into arms by configuration; each run's final Blue best (the best of its
last generation) is re-played on ``--episodes`` held-out episodes against every scripted opponent, on every transfer
setting, and against every coevolved arm's final Red bests (its own run's Red left out), each tree with the gate it
evolved with (:mod:`experiments.analysis.crossplay` has the rules). Each coevolved arm is compared with the
rush-trained arm of the same setting, and every arm with the GP-only arm of its kind, over seeds.

Written to ``OUT`` under its lock, all files at the end: ``crossplay.json`` (one object per run: ``run``, ``arm``,
``kind``, ``seed``, ``generation``, ``blue_tree``, ``red_tree``, ``scripted``, ``transfer``, ``crossplay``,
``measures``), ``crossplay_stats.json`` (``measures``, ``coevolved_vs_rush``, ``within_coevolved``,
``within_rush``: each ``{groups, comparisons}`` as ``report``'s ``stats.json``) and ``report.md``, whose first
lines are one plain sentence per comparison.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from bt_gp.config import ConfigError
from bt_gp.runs.dirlock import DirLock
from bt_gp.runs.rundir import write_all_atomic

from .. import cli
from ..analysis.crossplay import COEVOLVED, Arm, arms, comparisons, score_arms, sentences
from ..analysis.sections import cross_seed_tables

TITLES = {
    "coevolved_vs_rush": "Coevolved against rush-trained (the same setting)",
    "within_coevolved": "Under coevolution: each arm against coevolved GP-only",
    "within_rush": "Under rush training: each arm against rush-trained GP-only",
}


def report_md(all_arms: list[Arm], study: dict[str, Any], episodes: int) -> str:
    """``report.md``: the sentences, how the numbers were made, the runs, and the cross-seed tables."""
    lines = [*sentences(study), "", "## How these numbers were made", ""]
    lines.append(
        f"Each run's final Blue best (the best of its last generation) re-played on {episodes} held-out episodes "
        "(`bt_gp.heldout_seed(run seed, k)`: runs of one seed meet the same episodes) against every scripted "
        "opponent (`scripted:`), on every transfer setting (`transfer:`), and against the final Red best of every "
        "run of each coevolved arm, its own run's Red left out (`crossplay:`, the mean over those Reds), each tree "
        "with the gate it evolved with. Values are held-out F_base; intervals over seeds are 95% t-intervals, "
        "differences of means bootstrap 95% CIs, with Mann-Whitney p and Vargha-Delaney A12."
    )
    lines += ["", "| arm | kind | seeds | runs |", "|---|---|---|---|"]
    for a in all_arms:
        seeds = ", ".join(str(r.config.seed) for r in a.runs)
        where = ", ".join(sorted({str(r.path.parent) for r in a.runs}))
        lines.append(f"| {a.name} | {a.kind} | {seeds} | {where} |")
    measures = {m: m for m in study["measures"]}
    for key, title in TITLES.items():
        if study[key]["comparisons"] or key == "coevolved_vs_rush":
            lines += ["", f"## {title}", "", cross_seed_tables(study[key], measures)]
    return "\n".join(lines) + "\n"


def write_report(
    coevolved: list[str | Path], rush: list[str | Path], out: str | Path, episodes: int = 100, jobs: int = 0
) -> Path:
    """Score the runs under ``coevolved`` and ``rush`` and write ``crossplay.json``, ``crossplay_stats.json`` and
    ``report.md`` to ``out`` (the module docstring); returns the report's path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with DirLock(out, f"report folder {out}"):
        all_arms = arms(coevolved, rush)
        if not any(a.kind == COEVOLVED for a in all_arms):
            raise ConfigError("no coevolution run among the DIRs (rush-trained runs go after --rush)")
        entries = score_arms(all_arms, out, episodes, jobs)
        study = comparisons(all_arms, entries)
        write_all_atomic(
            out,
            {
                "crossplay.json": json.dumps(entries, indent=2),
                "crossplay_stats.json": json.dumps(study, indent=2),
                "report.md": report_md(all_arms, study, episodes),
            },
        )
    return out / "report.md"


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("coevolution-report", __doc__)
    ap.add_argument("dirs", nargs="+", help="coevolution run directories, or folders holding them")
    ap.add_argument("--rush", nargs="+", default=[], metavar="DIR", help="rush-trained run directories or folders")
    ap.add_argument("--out", required=True, help="where to write the report")
    ap.add_argument(
        "--episodes",
        type=cli.episodes_arg,
        default=100,
        metavar="M",
        help="held-out episodes per opponent, setting and Red (default 100)",
    )
    cli.add_jobs(ap)
    args = ap.parse_args(argv)
    path = write_report(args.dirs, args.rush, args.out, args.episodes, args.jobs)
    print(f"report written: {path}")
    return cli.EXIT_OK
