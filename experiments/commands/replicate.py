"""``python -m experiments replicate``: one config over many seeds, then the report.

    python -m experiments replicate --config C --seeds 1..10 [--set key=value ...] [--out DIR] [--backend B]

Resumable as every campaign (:mod:`experiments.campaigns`).
"""

from __future__ import annotations

from pathlib import Path

from bt_gp.config import Config

from .. import cli
from ..campaigns import add_campaign_options, finish, overrides
from ..cli import seeds_arg
from ..runs import RunSpec


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("replicate", "One config over many seeds.")
    ap.add_argument("--config", required=True, help="TOML config")
    ap.add_argument(
        "--seeds", type=seeds_arg, default="1..10", help="seeds: A..B, a comma list or one integer (default 1..10)"
    )
    cli.add_set(ap)
    add_campaign_options(ap)
    args = ap.parse_args(argv)
    stem = Path(args.config).stem
    out = Path(args.out or f"runs/replicate_{stem}")
    specs = [
        RunSpec(f"{stem} seed {s}", Config.from_toml(args.config, overrides(args, f"seed={s}")), out / f"{stem}_s{s}")
        for s in args.seeds
    ]
    return finish(specs, out, args)
