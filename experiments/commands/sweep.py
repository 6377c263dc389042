"""``python -m experiments sweep``: a lambda sweep over seeds with the gate on (lambda 0 then measures the gate
alone), then the report.

    python -m experiments sweep [--config C] --lambdas 0,0.1,0.2,0.3,0.5 --seeds 1..3 [--set ...] [--out DIR]

Resumable as every campaign (:mod:`experiments.campaigns`).
"""

from __future__ import annotations

from pathlib import Path

from bt_gp.config import Config

from .. import cli
from ..campaigns import CONFIGS, add_campaign_options, finish, overrides
from ..cli import floats_arg, seeds_arg
from ..runs import RunSpec


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("sweep", "A lambda sweep over seeds.")
    ap.add_argument("--config", default=str(CONFIGS / "paper.toml"), help="base TOML config (gate on)")
    ap.add_argument("--lambdas", type=floats_arg, default="0,0.1,0.2,0.3,0.5", help="comma-separated lambda values")
    ap.add_argument(
        "--seeds", type=seeds_arg, default="1..3", help="seeds: A..B, a comma list or one integer (default 1..3)"
    )
    cli.add_set(ap)
    add_campaign_options(ap)
    args = ap.parse_args(argv)
    out = Path(args.out or f"runs/sweep_{Path(args.config).stem}")
    specs = [
        RunSpec(
            f"lambda {lam:g} seed {s}",
            Config.from_toml(args.config, overrides(args, f"lam={lam}", "rl.enabled=true", f"seed={s}")),
            out / f"lam{lam:g}_s{s}",
        )
        for lam in args.lambdas
        for s in args.seeds
    ]
    return finish(specs, out, args)
