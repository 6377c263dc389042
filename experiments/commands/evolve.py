"""``python -m experiments evolve``: one evolution run of the paper's loop.

```bash
python -m experiments evolve --config experiments/configs/paper.toml [--set key=value ...] [--seed S]
                             [--backend serial|process|ray] [--out DIR] [--resume DIR]
```

The run holds its run directory's lock while it writes there: a second command writing the same directory exits
with status 2 naming the first (``bt_gp.runs.dirlock``); after a crash, ``--resume DIR`` takes the stale lock over.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bt_gp.config import Config
from bt_gp.runs import rundir
from bt_gp.runs.backends import WorkerCrashError
from bt_gp.runs.evolution import run

from .. import cli


def build_parser(name: str = "evolve", doc: str = "Evolve BTs (paper loop).") -> cli.Parser:
    """The parser of ``evolve``, and of commands with its options (``coevolve``)."""
    ap = cli.parser(name, doc)
    ap.add_argument("--config", help="TOML config (e.g. experiments/configs/paper.toml)")
    cli.add_set(ap)
    ap.add_argument("--seed", type=cli.count_arg, help="run seed (same as --set seed=S)")
    cli.add_backend(ap)
    ap.add_argument("--out", help="run directory (default runs/<config name>_s<seed>)")
    ap.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its checkpoint")
    cli.add_no_progress(ap)
    return ap


def run_command(ap: cli.Parser, args: Any, run_fn: Callable[..., Any], summary: Callable[[Any, Path], str]) -> int:
    """``evolve``'s run with the parsed ``args``: the config (or the resumed run's), ``run_fn(config, out,
    resume=..., progress=...)``, then ``summary(result, out)`` printed; Ctrl-C and crashed workers end with the
    command that resumes the run."""
    if args.resume:
        if args.config or args.set or args.seed is not None or args.out:
            ap.error("--resume DIR takes no other run arguments (the run's config.toml is used)")
        out = Path(args.resume)
        config = rundir.read_config(out)
        if args.backend:  # where a run is evaluated does not change its results
            config = config.replace(backend=args.backend)
    else:
        if not args.config:
            ap.error("--config is required (or --resume DIR)")
        config = Config.from_toml(args.config, cli.overrides(args.set, seed=args.seed, backend=args.backend))
        out = Path(args.out or f"runs/{Path(args.config).stem}_s{config.seed}")
    try:
        result = run_fn(
            config, out, resume=bool(args.resume), progress=None if args.no_progress else cli.progress_bar()
        )
    except KeyboardInterrupt:
        print(f"\ninterrupted: checkpoint kept in {out}; continue with --resume {out}", file=sys.stderr)
        return cli.EXIT_INTERRUPTED
    except WorkerCrashError as e:
        print(f"\nerror: {e}; every finished generation is checkpointed in {out} (--resume {out})", file=sys.stderr)
        return cli.EXIT_FAILED
    print(summary(result, out))
    return cli.EXIT_OK


def _summary(result: Any, out: Path) -> str:
    b = result.best.evaluation
    return (
        f"best F {b['fitness']:.3f} (F_base {b['f_base']:.1f}, totalReward {b['total_reward']:.2f}) at generation "
        f"{result.best_gen}: {result.best}\nrun directory: {out}"
    )


@cli.command
def main(argv: list[str]) -> int:
    ap = build_parser()
    return run_command(ap, ap.parse_args(argv), run, _summary)
