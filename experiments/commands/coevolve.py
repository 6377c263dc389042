"""``python -m experiments coevolve``: one coevolution run, Blue's and Red's BTs evolved against each other
(``bt_gp.runs.coevolution``), with the options of ``evolve``; ``--score DIR`` writes the held-out scores of a
finished run's final bests (``experiments.analysis.coevolution``).

```bash
python -m experiments coevolve --config experiments/configs/coevolve.toml [--set key=value ...] [--seed S]
                               [--backend serial|process|ray] [--out DIR] [--resume DIR]
python -m experiments coevolve --score DIR [--episodes 100]
```
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from bt_gp.runs.coevolution import run

from .. import cli
from ..analysis.coevolution import HELDOUT_FILE, score_run
from .evolve import build_parser, run_command


def _summary(result: Any, out: Path) -> str:
    lines = []
    for name, side in zip(("Blue", "Red"), result.sides, strict=True):
        b = side.best.evaluation
        lines.append(f"{name}'s last best F {b['fitness']:.3f} (F_base {b['f_base']:.1f}): {side.best}")
    return "\n".join([*lines, f"run directory: {out}"])


@cli.command
def main(argv: list[str]) -> int:
    ap = build_parser("coevolve", "Coevolve Blue's and Red's BTs (two populations, each against the other's bests).")
    ap.add_argument("--score", metavar="DIR", help=f"write the held-out scores of the run in DIR ({HELDOUT_FILE})")
    ap.add_argument("--episodes", type=cli.positive_arg, default=100, help="held-out episodes per score (--score)")
    args = ap.parse_args(argv)
    if args.score:
        if args.config or args.set or args.seed is not None or args.out or args.resume:
            ap.error("--score DIR takes no run arguments (the run's config.toml is used)")
        scores = score_run(Path(args.score), args.episodes)
        print(json.dumps({k: scores[k] for k in ("scripted", "pair")}, indent=1))
        return cli.EXIT_OK
    return run_command(ap, args, run, _summary)
