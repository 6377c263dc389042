"""What every campaign command (``reproduce``, ``replicate``, ``sweep``, ``factorial``, ``sensitivity``) shares:
the shipped configs (:data:`CONFIGS`), the options, the config overrides of its runs, and :func:`finish`, which
plays the runs and writes the report.

Finished runs are skipped and interrupted ones resumed, so re-running a command continues it. Runs are played side
by side, one per core (``--jobs``). A run that fails does not stop the others; the campaign then lists the failed
runs with the commands that resume them, writes no report and exits 1. The report re-plays every run's final best
on ``--test-episodes`` fresh episodes (``heldout.json``). A campaign holds its folder's lock (``bt_gp.runs.dirlock``)
until its report is written: a second command writing the same folder exits with status 2 naming it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bt_gp.runs.dirlock import DirLock

from . import cli
from .cli import episodes_arg
from .commands.report import write_report
from .runs import RunsFailed, RunSpec, run_all

CONFIGS = Path(__file__).parent / "configs"
"""The shipped configs (``paper.toml``, ``paper_gp_only.toml``, ``quick.toml``, ...)."""


def add_campaign_options(ap: argparse.ArgumentParser) -> None:
    """The options every campaign command takes: backend, output folder, progress, jobs, held-out episodes."""
    cli.add_backend(ap)
    ap.add_argument("--out", help="campaign directory")
    cli.add_no_progress(ap)
    cli.add_jobs(ap, "runs played at once (default: one per core with the process backend; 1: one by one)")
    ap.add_argument(
        "--test-episodes",
        type=episodes_arg,
        default=100,
        metavar="M",
        help="fresh episodes each final best is re-played on in the report, and per transfer setting (default 100)",
    )
    ap.add_argument(
        "--behaviour-episodes",
        type=episodes_arg,
        default=20,
        metavar="B",
        help="held-out episodes the report's behaviour metrics are measured on (default 20)",
    )


def overrides(args: argparse.Namespace, *extra: str) -> list[str]:
    """The config overrides of a campaign's runs: its ``--set`` items, then ``extra``, then ``--backend``."""
    return cli.overrides(getattr(args, "set", []), *extra, backend=args.backend)


def finish(specs: list[RunSpec], out: Path, args: argparse.Namespace) -> int:
    """Play the runs of ``specs`` not yet finished (resuming interrupted ones), then write the report of ``out``,
    holding ``out``'s lock throughout; returns the command's exit status (``cli.EXIT_*``)."""
    with DirLock(out, f"campaign folder {out}"):
        try:
            run_all(specs, progress=not args.no_progress, jobs=args.jobs)
        except KeyboardInterrupt:
            print(f"\ninterrupted: re-run the same command to continue ({out})", file=sys.stderr)
            return cli.EXIT_INTERRUPTED
        except RunsFailed as e:  # the other runs finished
            print(
                f"\n{e}\nre-run the same command to resume the failed runs and write the report ({out})",
                file=sys.stderr,
            )
            return cli.EXIT_FAILED
        report = write_report(
            [out],
            test_episodes=args.test_episodes,
            behaviour_episodes=args.behaviour_episodes,
            transfer_episodes=args.test_episodes,
        )
    print(f"report: {report}")
    return cli.EXIT_OK
