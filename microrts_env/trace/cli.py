"""The trace CLI: writes games in the JSONL format of the reference traces (docs/trace-format.md).

Usage::

    python -m microrts_env.trace SCENARIO [--p0 POLICY] [--p1 POLICY] [--max-cycles N] [--utt V]
                                 [--seed S] [--rng fast|java] [--pf astar|bfs] [--out FILE] [--html PAGE] [--as-is]

SCENARIO is a scenario JSON, a MicroRTS XML map (a packaged one by its name, ``maps/8x8/basesWorkers8x8.xml``:
:mod:`microrts_env.maps`), a reference trace (its header supplies ``p0``, ``p1``,
``max_cycles``, ``utt``, ``pf``, ``seed`` unless given, and ``rng``: ``java`` when its seed is >= 0, the convention of
the Java reference traces, unless the header says ``"rng": "fast"``), or ``default`` (the paper scenario). Options
left out take :class:`~microrts_env.engine.game.Game`'s defaults.
``--html`` writes the game as an interactive replay page (:mod:`microrts_env.trace.page`); ``--as-is`` shows a trace
file's own lines instead of re-playing its header (for a trace whose policies this engine does not have).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any, NoReturn

from ..engine import layout as L
from ..engine.scenario import Scenario, ScenarioError, read_trace_header
from ..envs.spec import OPPONENT_NAMES
from .recorder import GAME_DEFAULTS, record, write_trace


def _read_trace(path: str, ap: argparse.ArgumentParser) -> list[dict[str, Any]]:
    """The JSON objects of a trace file (an argparse error naming the line if one is not JSON)."""
    try:
        with open(path) as f:
            return [json.loads(line) for line in f if line.strip()]
    except (OSError, json.JSONDecodeError) as e:
        ap.error(f"{path}: not a readable JSONL trace ({e})")


def _write_page(path: str, lines: Iterable[dict[str, Any]], title: str, ap: argparse.ArgumentParser) -> None:
    from .page import PageError, replay_page

    try:
        text = replay_page(lines, title=title)
    except PageError as e:
        ap.error(str(e))
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(text, encoding="utf-8")


class _Parser(argparse.ArgumentParser):
    """Errors in one line (``PROG: error: MESSAGE``) with exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m microrts_env.trace``: a bad scenario, trace, option or output path is one line on
    stderr and exit status 2."""
    ap = _Parser(prog="python -m microrts_env.trace", description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario", help="scenario .json, MicroRTS .xml map (or maps/...), trace .jsonl, or 'default'")
    policies = OPPONENT_NAMES  # the scripted policies and MicroRTS's AIs
    ap.add_argument("--p0", choices=policies, help=f"player 0 policy (default {GAME_DEFAULTS['p0']})")
    ap.add_argument("--p1", choices=policies, help=f"player 1 policy (default {GAME_DEFAULTS['p1']})")
    ap.add_argument("--max-cycles", type=int, help=f"cycle cap (default {GAME_DEFAULTS['max_cycles']})")
    ap.add_argument("--utt", type=int, choices=(1, 2, 3), help="unit-type table version")
    ap.add_argument("--seed", type=int, help="engine seed (v3 damage, CANCEL_RANDOM); -1 for none")
    ap.add_argument(
        "--rng",
        choices=L.RNG_NAMES,
        help="the engine's generator: fast (default) or java "
        "(MicroRTS's java.util.Random draws; the default for a trace whose header has a seed >= 0)",
    )
    ap.add_argument("--pf", choices=L.PF_NAMES, help=f"pathfinder (default {GAME_DEFAULTS['pathfinder']})")
    ap.add_argument("--out", help="output file (default stdout, unless --html is given)")
    ap.add_argument("--html", help="write an interactive replay page (one self-contained HTML file) here")
    ap.add_argument(
        "--as-is",
        action="store_true",
        help="with a .jsonl SCENARIO and --html: show that file's own lines, not a re-play of its header",
    )
    args = ap.parse_args(argv)
    try:
        return _run(ap, args)
    except FileExistsError as e:  # mkdir of an output folder where a file is
        ap.error(f"{e.filename} is a file, not a folder")
    except (ScenarioError, OSError) as e:
        ap.error(f"{e.filename}: {e.strerror}" if isinstance(e, OSError) and e.strerror else str(e))


def _run(ap: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    if args.as_is:
        if not (args.html and args.scenario.endswith(".jsonl")):
            ap.error("--as-is needs a .jsonl trace as SCENARIO and --html")
        _write_page(args.html, _read_trace(args.scenario, ap), Path(args.scenario).name, ap)
        return 0
    defaults: dict[str, Any] = {
        "p0": GAME_DEFAULTS["p0"],
        "p1": GAME_DEFAULTS["p1"],
        "max_cycles": GAME_DEFAULTS["max_cycles"],
        "seed": -1,
        "pf": GAME_DEFAULTS["pathfinder"],
        "rng": GAME_DEFAULTS["rng"],
    }
    try:
        if args.scenario == "default":
            scenario = Scenario.default()
        else:
            scenario = Scenario.load(args.scenario)
            if args.scenario.endswith(".jsonl"):
                header = read_trace_header(args.scenario)
                defaults.update({k: header[k] for k in defaults if k in header})
                if "rng" not in header and isinstance(header.get("seed"), int) and header["seed"] >= 0:
                    defaults["rng"] = "java"  # the reference traces' convention (docs/trace-format.md, "Seeds")
        if args.utt is not None:
            scenario = scenario.with_utt(args.utt)
    except (ScenarioError, OSError) as e:
        ap.error(str(e))
    opts = {k: getattr(args, k) if getattr(args, k) is not None else v for k, v in defaults.items()}
    if opts["max_cycles"] < 0:
        ap.error(f"--max-cycles must be >= 0, got {opts['max_cycles']}")
    seed = None if opts["seed"] == -1 else opts["seed"]
    if opts["rng"] not in L.RNG_NAMES:
        ap.error(f"unknown generator rng={opts['rng']!r} in the trace header; expected one of {L.RNG_NAMES}")
    lines: Iterable[dict[str, Any]] = record(
        scenario, opts["p0"], opts["p1"], opts["max_cycles"], seed, opts["pf"], opts["rng"]
    )
    if args.html:
        lines = list(lines)
        _write_page(args.html, lines, f"{args.scenario}: {opts['p0']} vs {opts['p1']}", ap)
        if not args.out:
            return 0
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "w") as f:
            write_trace(lines, f)
    else:
        write_trace(lines, sys.stdout)
    return 0
