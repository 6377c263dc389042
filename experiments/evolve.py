"""``python -m experiments evolve``: one evolution run of the paper's loop.

```bash
python -m experiments evolve --config experiments/configs/paper.toml [--set key=value ...] [--seed S]
                             [--backend serial|process|ray] [--out DIR] [--resume DIR]
```
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bt_gp.backends import WorkerCrashError
from bt_gp.config import Config, ConfigError
from bt_gp.evolution import progress_bar, run


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m experiments evolve", description="Evolve BTs (paper loop).")
    ap.add_argument("--config", help="TOML config (e.g. experiments/configs/paper.toml)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a config key (dotted for tables: rl.epsilon=0.05); repeatable")
    ap.add_argument("--seed", type=int, help="run seed (same as --set seed=S)")
    ap.add_argument("--backend", choices=("serial", "process", "ray"), help="evaluation backend")
    ap.add_argument("--out", help="run directory (default runs/<config name>_s<seed>)")
    ap.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its checkpoint")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        if args.resume:
            if args.config or args.set or args.seed is not None or args.out:
                ap.error("--resume DIR takes no other run arguments (the run's config.toml is used)")
            out = Path(args.resume)
            config = Config.from_toml(out / "config.toml")
            if args.backend:  # where a run is evaluated does not change its results
                config = config.replace(backend=args.backend)
        else:
            if not args.config:
                ap.error("--config is required (or --resume DIR)")
            overrides = list(args.set)
            if args.seed is not None:
                overrides.append(f"seed={args.seed}")
            if args.backend:
                overrides.append(f'backend="{args.backend}"')
            config = Config.from_toml(args.config, overrides)
            out = Path(args.out or f"runs/{Path(args.config).stem}_s{config.seed}")
        result = run(config, out, resume=bool(args.resume), progress=None if args.no_progress else progress_bar())
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ninterrupted: checkpoint kept in {out}; continue with --resume {out}", file=sys.stderr)
        return 130
    except WorkerCrashError as e:
        print(f"\nerror: {e}; every finished generation is checkpointed in {out} (--resume {out})", file=sys.stderr)
        return 1
    b = result.best.evaluation
    print(f"best F {b['fitness']:.3f} (F_base {b['f_base']:.1f}, totalReward {b['total_reward']:.2f}) at generation "
          f"{result.best_gen}: {result.best}\nrun directory: {out}")
    return 0
