"""``python -m experiments fullgame``: the full-game BT campaign (GP-only and GP+RL over seeds) and its held-out
win rates against each MicroRTS AI.

    python -m experiments fullgame [--config experiments/configs/fullgame.toml] [--seeds 1..10]
        [--arms gp_only,gp_rl] [--set key=value ...] [--games 100] [--opponents WorkerRush,LightRush,...]
        [--backend serial] [--jobs 1] [--report-only] --out DIR

Arm ``gp_rl`` is the config as it is (its gate on), arm ``gp_only`` the same with ``rl.enabled = false``; run
``ARM_sSEED`` of the campaign lives in ``DIR/ARM_sSEED``. Runs not yet finished are played (one at a time by
default; an interrupted one resumes exactly, as every campaign), then every finished run's final best tree
(``best.json``) is re-played on ``--games`` fresh held-out episodes against each opponent of ``--opponents``
(episode k seeded ``heldout_seed(run seed, k)``, which evolution never used), kept in the run's folder.
``--report-only`` plays no run and scores the finished ones. Written to ``DIR``: ``fullgame_heldout.json`` (one
object per run and opponent: ``run``, ``arm``, ``seed``, ``opponent``, ``tree``, ``games``, ``win_rate``,
``draw_rate``, ``loss_rate``, ``f_base_mean``) and ``fullgame_report.md`` (per arm and opponent: the mean win
rate over seeds with its 95% t-interval, and the gate's difference from GP-only).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

from bt_gp.config import Config, ConfigError
from bt_gp.evaluation.fitness import heldout_evaluations
from bt_gp.runs import rundir
from bt_gp.runs.dirlock import DirLock
from bt_gp.runs.rundir import write_all_atomic

from .. import cli
from ..analysis.stats import mean_ci
from ..cli import episodes_arg, seeds_arg
from ..runs import RunSpec, finished, run_all

ARMS = ("gp_only", "gp_rl")
DEFAULT_OPPONENTS = (
    "WorkerRush",
    "LightRush",
    "HeavyRush",
    "RangedRush",
    "WorkerDefense",
    "LightDefense",
    "HeavyDefense",
    "RangedDefense",
    "PassiveAI",
    "RandomBiasedAI",
)
HELDOUT = "fullgame_heldout.json"
REPORT = "fullgame_report.md"


def arm_config(config: Config, arm: str) -> Config:
    """The config of ``arm``: ``gp_rl`` as it is, ``gp_only`` with the gate off."""
    if arm not in ARMS:
        raise ConfigError(f"unknown arm {arm!r}; expected one of {', '.join(ARMS)}")
    if arm == "gp_only":
        return config.replace(rl=dataclasses.replace(config.rl, enabled=False))
    return config


def campaign_specs(
    config_path: str, overrides: list[str], arms: list[str], seeds: list[int], out: Path
) -> list[RunSpec]:
    """The runs of the campaign: every arm for every seed, seeds outermost (a partial campaign has whole seeds)."""
    specs = []
    for s in seeds:
        for arm in arms:
            config = arm_config(Config.from_toml(config_path, [*overrides, f"seed={s}"]), arm)
            specs.append(RunSpec(f"{arm} seed {s}", config, out / f"{arm}_s{s}"))
    return specs


def score_against(tree: str, config: Config, opponent: str, games: int) -> dict[str, Any]:
    """Held-out outcome rates and mean F_base of ``tree`` against ``opponent`` over ``games`` fresh episodes."""
    env = dataclasses.replace(config.env, opponent=opponent, opponents=[])
    evs = heldout_evaluations(tree, config.replace(env=env), config.seed, games)
    results = [int(e.components["outcome"]) for e in evs]  # each a one-episode evaluation
    return {
        "games": games,
        "win_rate": results.count(1) / games,
        "draw_rate": results.count(0) / games,
        "loss_rate": results.count(-1) / games,
        "f_base_mean": sum(e.f_base for e in evs) / games,
    }


def score_runs(specs: list[RunSpec], opponents: list[str], games: int) -> list[dict[str, Any]]:
    """One held-out entry per finished run and opponent. Each run's entries are kept in its folder
    (``ARM_sSEED/fullgame_heldout.json``, written once per opponent list and game count): a run folder of a
    checkout, which has no checkpoint (it is not committed), is scored from that file."""
    entries = []
    for spec in specs:
        path = spec.out / HELDOUT
        kept = json.loads(path.read_text()) if path.is_file() else None
        if kept is not None and [e["opponent"] for e in kept] == opponents and all(e["games"] == games for e in kept):
            entries += kept
            continue
        if not finished(spec):
            continue
        tree = rundir.read_best(spec.out)["tree"]
        arm = spec.out.name.rsplit("_s", 1)[0]
        scored = []
        for opponent in opponents:
            entry = {"run": spec.out.name, "arm": arm, "seed": spec.config.seed, "opponent": opponent, "tree": tree}
            entry.update(score_against(tree, spec.config, opponent, games))
            scored.append(entry)
        rundir.write_atomic(path, json.dumps(scored, indent=1) + "\n")
        entries += scored
    return entries


def report(entries: list[dict[str, Any]], arms: list[str], opponents: list[str], games: int) -> str:
    """``fullgame_report.md``: per arm and opponent the mean held-out win rate over seeds (95% t-interval)."""
    lines = [
        "# Full-game BTs: held-out win rates",
        "",
        f"Each run's final best tree re-played on {games} fresh episodes per opponent (8x8 map); the mean over the",
        "runs' seeds, with its 95% t-interval.",
        "",
        "| opponent | " + " | ".join(f"{a} (runs)" for a in arms) + " | gp_rl - gp_only |",
        "|---|" + "---|" * (len(arms) + 1),
    ]
    for opponent in opponents:
        cells, means = [], {}
        for arm in arms:
            rates = {e["seed"]: e["win_rate"] for e in entries if e["arm"] == arm and e["opponent"] == opponent}
            if not rates:
                cells.append("-")
                continue
            m, lo, hi = mean_ci(list(rates.values()))
            means[arm] = rates
            cells.append(f"{m:.2f} [{lo:.2f}, {hi:.2f}] ({len(rates)})")
        diff = "-"
        if "gp_rl" in means and "gp_only" in means:
            seeds = sorted(set(means["gp_rl"]) & set(means["gp_only"]))
            if seeds:
                m, lo, hi = mean_ci([means["gp_rl"][s] - means["gp_only"][s] for s in seeds])
                diff = f"{m:+.2f} [{lo:+.2f}, {hi:+.2f}] ({len(seeds)} paired)"
        lines.append(f"| {opponent} | " + " | ".join(cells) + f" | {diff} |")
    return "\n".join(lines) + "\n"


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("fullgame", __doc__)
    ap.add_argument("--config", default="experiments/configs/fullgame.toml", help="TOML config (the GP+RL arm)")
    ap.add_argument("--seeds", type=seeds_arg, default="1..10", help="seeds: A..B, a comma list or one integer")
    ap.add_argument("--arms", default=",".join(ARMS), help=f"comma list of arms among {', '.join(ARMS)}")
    ap.add_argument("--games", type=episodes_arg, default=100, help="held-out games per opponent (default 100)")
    ap.add_argument("--opponents", default=",".join(DEFAULT_OPPONENTS), help="comma list of MicroRTS AIs")
    ap.add_argument("--report-only", action="store_true", help="play no run; score the finished ones")
    ap.add_argument("--out", required=True, help="campaign directory")
    cli.add_set(ap)
    cli.add_backend(ap)
    cli.add_jobs(ap, "runs played at once (default 1)")
    cli.add_no_progress(ap)
    args = ap.parse_args(argv)
    out = Path(args.out)
    arms = [a.strip() for a in args.arms.split(",") if a.strip()]
    opponents = [o.strip() for o in args.opponents.split(",") if o.strip()]
    overrides = cli.overrides(getattr(args, "set", []), backend=args.backend)
    specs = campaign_specs(args.config, overrides, arms, args.seeds, out)
    for opponent in opponents:  # a bad name fails here, before any run
        dataclasses.replace(specs[0].config.env, opponent=opponent, opponents=[]).spec()
    out.mkdir(parents=True, exist_ok=True)
    with DirLock(out, f"campaign folder {out}"):
        if not args.report_only:
            try:
                run_all(specs, progress=not args.no_progress, jobs=args.jobs or 1)
            except KeyboardInterrupt:
                print(f"\ninterrupted: re-run the same command to continue ({out})")
                return cli.EXIT_INTERRUPTED
        entries = score_runs(specs, opponents, args.games)
        write_all_atomic(
            out,
            {HELDOUT: json.dumps(entries, indent=1) + "\n", REPORT: report(entries, arms, opponents, args.games)},
        )
    print(f"report: {out / REPORT}")
    return cli.EXIT_OK
