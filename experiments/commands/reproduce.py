"""``python -m experiments reproduce``: the paper's comparison, then the report.

    python -m experiments reproduce [--quick] [--seeds K] [--set key=value ...] [--out DIR] [--backend B] [--jobs J]

GP-only (``paper_gp_only.toml``) and GP+RL lambda 0.3 (``paper.toml``), for seeds 1..K (or the few-second
``quick.toml`` protocol with ``--quick``), then the report; resumable as every campaign (:mod:`experiments.campaigns`).
"""

from __future__ import annotations

from pathlib import Path

from bt_gp.config import Config

from .. import cli
from ..campaigns import CONFIGS, add_campaign_options, finish, overrides
from ..cli import positive_arg
from ..runs import RunSpec


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("reproduce", "GP-only vs GP+RL (lambda 0.3), then the report.")
    ap.add_argument("--quick", action="store_true", help="the few-second quick.toml protocol instead of the paper's")
    ap.add_argument("--seeds", type=positive_arg, default=1, help="number of seeds (1..K), default 1")
    cli.add_set(ap, "config override of every run (dotted for tables: rl.kind=dqn, env.scenario=NAME); repeatable")
    add_campaign_options(ap)
    args = ap.parse_args(argv)
    out = Path(args.out or ("runs/reproduce_quick" if args.quick else "runs/reproduce"))
    if args.quick:
        gp_rl = (CONFIGS / "quick.toml", [])
        gp_only = (CONFIGS / "quick.toml", ["lam=0.0", "rl.enabled=false"])
    else:
        gp_rl = (CONFIGS / "paper.toml", [])
        gp_only = (CONFIGS / "paper_gp_only.toml", [])
    specs = [
        RunSpec(
            f"{name} seed {seed}",
            Config.from_toml(path, sets + [f"seed={seed}"] + overrides(args)),
            out / f"{name}_s{seed}",
        )
        for seed in range(1, args.seeds + 1)
        for name, (path, sets) in (("gp_only", gp_only), ("gp_rl", gp_rl))
    ]
    return finish(specs, out, args)
