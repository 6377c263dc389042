"""The tables of a PPO gridnet campaign (``examples/ppo_gridnet_campaign.sh``), read from its run folders.

Each run folder is one of ``examples/ppo_gridnet.py``'s (``args.json``, ``log.jsonl`` and, once evaluated,
``eval.json``); the runs of one campaign share every argument but the seed. The report prints three Markdown tables:

- **runs**: per seed, the updates and env steps trained, the training loop's wall and CPU hours (the sums of the
  updates' own timings in ``log.jsonl``: start-up, checkpoint writes and a resumed update played twice are not in
  them) and its median env steps per wall second;
- **training curve**: the finished training episodes of every block of ``--block`` env steps, pooled over the
  seeds, as wins / games per opponent and the win rate;
- **held-out**: per scripted AI, each seed's held-out win rate (``eval.json``, 100 games each by default), the mean
  over seeds with its Student-t 95% interval (the seeds are the sample: this is the claim across seeds), and the
  games pooled over the seeds (wins, draws and losses of all of them) with a 95% Wilson interval (the games are the
  sample: this is how well the rate of these trained policies is known).

    python examples/ppo_gridnet_report.py docs/results/ppo_gridnet        # every */args.json below the folder
    python examples/ppo_gridnet_report.py runs/a runs/b --block 2000000   # named run folders
    python examples/ppo_gridnet_report.py runs/ppo_gridnet --heldout eval_3000.json  # another evaluation's file

``--heldout NAME`` reads each run's held-out games from ``NAME`` (one that ``examples/ppo_gridnet.py --eval DIR
--eval-out DIR/NAME`` wrote) instead of ``eval.json``. A run without that file is reported in the runs and curve
tables and left out of the held-out one (the report says which). Runs that differ in an argument other than
``seed``, ``out``, ``resume``, ``threads``, ``stop_after`` and the evaluation's own are refused, naming the argument.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.analysis.stats import mean_ci, wilson

HELDOUT = "eval.json"
"""The held-out evaluation's file in a run folder, as ``examples/ppo_gridnet.py --eval DIR`` writes it."""
PER_RUN = {"seed", "out", "resume", "threads", "stop_after", "eval"}
"""``args.json`` fields allowed to differ between the runs of one campaign (besides the ``eval_*`` ones)."""


@dataclass(frozen=True)
class Run:
    """One run folder: its arguments, its ``log.jsonl`` rows (one per update) and its held-out evaluation (or
    None)."""

    path: Path
    args: dict[str, Any]
    log: list[dict[str, Any]]
    heldout: dict[str, Any] | None

    @property
    def seed(self) -> int:
        return int(self.args["seed"])


def load_run(path: Path, heldout: str = HELDOUT) -> Run:
    """Read a run folder, its held-out evaluation from ``path / heldout``; ``ValueError`` naming the folder when
    ``args.json`` or ``log.jsonl`` is missing or empty."""
    if not (path / "args.json").is_file():
        raise ValueError(f"{path}: not a run folder of examples/ppo_gridnet.py (no args.json)")
    if not (path / "log.jsonl").is_file():
        raise ValueError(f"{path}: no log.jsonl (the run has not finished an update)")
    log = [json.loads(line) for line in (path / "log.jsonl").read_text().splitlines() if line.strip()]
    if not log:
        raise ValueError(f"{path}: log.jsonl is empty (the run has not finished an update)")
    games = None
    if (path / heldout).is_file():
        try:
            games = json.loads((path / heldout).read_text())
        except json.JSONDecodeError as e:
            raise ValueError(f"{path / heldout}: not a held-out evaluation of examples/ppo_gridnet.py ({e})") from e
    return Run(path, json.loads((path / "args.json").read_text()), log, games)


def find_runs(paths: Sequence[Path], heldout: str = HELDOUT) -> list[Run]:
    """The runs of ``paths`` (run folders, or folders searched for ``*/args.json``), sorted by seed, each with its
    held-out evaluation read from the file ``heldout`` (a file name, not a path); ``ValueError`` when there are
    none, when two share a seed, when they differ in a training argument, or when a held-out file is not JSON."""
    if Path(heldout).name != heldout or heldout in ("", ".", ".."):
        raise ValueError(f"--heldout takes the name of a file in each run folder, got {heldout!r}")
    folders: list[Path] = []
    for p in paths:
        folders += [p] if (p / "args.json").is_file() else sorted(a.parent for a in p.glob("*/args.json"))
    if not folders:
        raise ValueError(f"no run folders (with an args.json) in {', '.join(map(str, paths))}")
    runs = sorted((load_run(f, heldout) for f in folders), key=lambda r: r.seed)
    seeds = [r.seed for r in runs]
    if len(set(seeds)) < len(seeds):
        raise ValueError(f"two runs share a seed: {seeds}")
    first = runs[0]
    for r in runs[1:]:
        for key in sorted(set(first.args) | set(r.args)):
            if key in PER_RUN or key.startswith("eval_"):
                continue
            if first.args.get(key) != r.args.get(key):
                raise ValueError(
                    f"{r.path} and {first.path} differ in {key!r} ({r.args.get(key)!r} vs {first.args.get(key)!r}):"
                    " not one campaign"
                )
    return runs


def _rate(k: int, n: int) -> str:
    return f"{k / n:.2f}" if n else "-"


def runs_table(runs: Sequence[Run]) -> list[str]:
    """Per seed: updates, env steps, the training loop's wall and CPU hours and median env steps per wall second."""
    lines = [
        "| seed | updates | env steps | training wall (h) | training CPU (h) | median env steps / wall s | evaluated |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        steps = [row["global_step"] for row in r.log]
        batches = [b - a for a, b in zip([0, *steps[:-1]], steps, strict=True)]
        wall = sum(b / row["sps"] for b, row in zip(batches, r.log, strict=True))
        cpu = sum(row["cpu_s"] for row in r.log)
        done = f"{r.heldout['global_step']:,} steps" if r.heldout else "no"
        lines.append(
            f"| {r.seed} | {len(r.log):,} | {steps[-1]:,} | {wall / 3600:.2f} | {cpu / 3600:.2f} | "
            f"{statistics.median(row['sps'] for row in r.log):,.0f} | {done} |"
        )
    return lines


def curve_table(runs: Sequence[Run], block: int = 1_000_000) -> list[str]:
    """The finished training episodes of each block of ``block`` env steps (an update counts in the block its last
    step falls in; the last block ends at the longest run's last step), pooled over the runs: wins / games per
    opponent, the win rate and the episodes' mean return."""
    if block < 1:
        raise ValueError(f"--block must be >= 1 env steps, got {block}")
    names = list(runs[0].log[0]["wins_by_opponent"])
    blocks: dict[int, dict[str, Any]] = {}
    for r in runs:
        for row in r.log:
            b = blocks.setdefault((row["global_step"] - 1) // block, {"wins": {n: [0, 0] for n in names}, "ret": []})
            for n, (k, g) in row["wins_by_opponent"].items():
                b["wins"][n][0] += k
                b["wins"][n][1] += g
            if row["episodes"]:
                b["ret"] += [row["episodic_return"]] * row["episodes"]
    lines = [
        f"| env steps | win rate | {' | '.join(names)} | mean return |",
        "|---|---|" + "---|" * len(names) + "---|",
    ]
    end = max(r.log[-1]["global_step"] for r in runs)
    for i in sorted(blocks):
        b = blocks[i]
        won, played = sum(k for k, _ in b["wins"].values()), sum(g for _, g in b["wins"].values())
        cells = " | ".join(f"{k}/{g}" for k, g in b["wins"].values())
        ret = f"{statistics.fmean(b['ret']):.1f}" if b["ret"] else "-"
        steps = f"{i * block / 1e6:g}-{min((i + 1) * block, end) / 1e6:g} M"
        lines.append(f"| {steps} | {_rate(won, played)} ({won}/{played}) | {cells} | {ret} |")
    return lines


def heldout_table(runs: Sequence[Run], heldout: str = HELDOUT) -> list[str]:
    """Per scripted AI: each evaluated seed's held-out win rate, their mean with its Student-t 95% interval, and the
    games pooled over the seeds (win rate with its 95% Wilson interval, draws and losses); ``heldout`` is the file
    the runs' evaluations were read from, named when a run lacks it."""
    done = [r for r in runs if r.heldout]
    if not done:
        return [f"No run has an {heldout} yet."]
    ais = list(done[0].heldout["results"])  # type: ignore[index]
    head = " | ".join(f"seed {r.seed}" for r in done)
    lines = [
        f"| scripted AI | {head} | mean over seeds [95% t] | pooled wins / games [95% Wilson] | draws / losses |",
        "|---|" + "---|" * len(done) + "---|---|---|",
    ]
    for ai in ais:
        rows = [r.heldout["results"][ai] for r in done]  # type: ignore[index]
        m, lo, hi = mean_ci([row["win_rate"] for row in rows])
        interval = f"[{max(lo, 0.0):.2f}, {min(hi, 1.0):.2f}]" if len(rows) > 1 else "(one seed)"
        wins, games = sum(row["wins"] for row in rows), sum(row["games"] for row in rows)
        draws, losses = sum(row["draws"] for row in rows), sum(row["losses"] for row in rows)
        wlo, whi = wilson(wins, games)
        per_seed = " | ".join(f"{row['win_rate']:.2f}" for row in rows)
        lines.append(
            f"| `{ai}` | {per_seed} | {m:.2f} {interval} | "
            f"{wins / games:.2f} ({wins}/{games}) [{wlo:.2f}, {whi:.2f}] | {draws} / {losses} |"
        )
    missing = [r.seed for r in runs if not r.heldout]
    if missing:
        lines.append("")
        lines.append(f"Not evaluated yet (no {heldout}): seeds {', '.join(map(str, missing))}.")
    return lines


def report(runs: Sequence[Run], block: int = 1_000_000, heldout: str = HELDOUT) -> str:
    """The three tables, each under a heading, as one Markdown text; a held-out file other than ``eval.json`` is
    named in its table's heading."""
    parts = [
        ("Runs", runs_table(runs)),
        (f"Training curve (finished training episodes per {block:,} env steps, all seeds)", curve_table(runs, block)),
        ("Held-out win rates" + ("" if heldout == HELDOUT else f" ({heldout})"), heldout_table(runs, heldout)),
    ]
    return "\n\n".join(f"### {title}\n\n" + "\n".join(lines) for title, lines in parts) + "\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+", type=Path, help="run folders, or folders holding them")
    ap.add_argument("--block", type=int, default=1_000_000, help="env steps per row of the training curve")
    ap.add_argument("--heldout", default=HELDOUT, help="the held-out evaluation's file name in each run folder")
    args = ap.parse_args(argv)
    try:
        text = report(find_runs(args.paths, args.heldout), args.block, args.heldout)
    except ValueError as e:
        ap.exit(2, f"{ap.prog}: error: {e}\n")
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
