"""``python -m experiments baldwin DIR... (--threshold F | --threshold-arm NAME) [--fraction 0.9] [--every 50]
[--episodes 100] [--out DIR]``: the Baldwin-effect measures of finished runs (``experiments.analysis.baldwin``),
written to ``baldwin.json``.

Runs are grouped into arms as the report groups them (``experiments.analysis.groups.group_runs``). The threshold
is ``--threshold`` (e.g. 90% of the oracle gate's held-out mean on the positive control,
``docs/results/positive_control/controls``), or ``--fraction`` times the mean final held-out F_base of the runs of
arm ``--threshold-arm`` (e.g. GP-only's on ``heavies_near``; ``--threshold-arm`` takes the name ``baldwin.json``
gives an arm, such as ``GP-only [elites re-scored, heavies_near]``, or a beginning of it that only one arm's name
has, such as ``GP-only``).
"""

from __future__ import annotations

import json
from pathlib import Path

from bt_gp.runs.dirlock import DirLock
from bt_gp.runs.rundir import RunDirError, write_all_atomic

from .. import cli
from ..analysis.baldwin import baldwin
from ..analysis.groups import group_runs, load_runs
from ..cli import episodes_arg, positive_arg


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("baldwin", __doc__)
    cli.add_jobs(ap)
    ap.add_argument("dirs", nargs="+", help="run directories, or directories holding run directories")
    ap.add_argument("--out", help="where to write baldwin.json (default: the first DIR)")
    which = ap.add_mutually_exclusive_group(required=True)
    which.add_argument("--threshold", type=float, help="the held-out mean F_base a run must reach")
    which.add_argument(
        "--threshold-arm",
        metavar="NAME",
        help="the arm whose final held-out mean sets it (its name, or a beginning only its name has)",
    )
    ap.add_argument("--fraction", type=float, default=0.9, help="the share of that arm's mean (default 0.9)")
    ap.add_argument("--every", type=positive_arg, default=50, help="re-play every N-th generation (default 50)")
    ap.add_argument("--episodes", type=episodes_arg, default=100, help="held-out episodes per re-play (default 100)")
    args = ap.parse_args(argv)
    runs = load_runs(args.dirs)
    if not runs:
        raise RunDirError(f"no run directories (with generations.jsonl) under {', '.join(args.dirs)}")
    groups = {name: [(r.config, r.rows) for r in rs] for name, rs in group_runs(runs).items()}
    if args.threshold_arm is not None and args.threshold_arm not in groups:
        named = [name for name in groups if name.startswith(args.threshold_arm)]
        if len(named) != 1:
            which = "no arm" if not named else "more than one arm begins with"
            return cli.fail(f"{which} {args.threshold_arm!r}; the arms are: {', '.join(groups)}")
        args.threshold_arm = named[0]
    out = Path(args.out or args.dirs[0])
    with DirLock(out, f"output folder {out}"):
        result = baldwin(
            groups, args.threshold, args.threshold_arm, args.fraction, args.every, args.episodes, args.jobs
        )
        write_all_atomic(out, {"baldwin.json": json.dumps(result, indent=2)})
    print(f"written: {out / 'baldwin.json'}")
    return cli.EXIT_OK
