"""``python -m experiments scenario-search [--out DIR] [--generations G] [--seeds 1] [--only NAMES] [--set ...]``:
a documented search for a scenario where GP has room to learn.

On the default scenario GP-only's best sits at F_base 25 from generation 0 (a rush-equivalent tree is in every
initial population and no gate-off tree does better), so the paper's GP-only curve (about 19 at generation 2,
22 at its peak) cannot be reproduced there. This command measures a family of MicroRTS-legal candidates
(:func:`candidates`: the Red units' number and kinds, a Red Base or not, four start layouts, unit tables v1 and
v2; Blue is always the paper's Heavy (3,3) and Ranged (2,2) on 16x16, against the ``rush`` opponent), each with
cheap GP-only measurements, all held-out (``experiments.analysis.heldout.score_tree``):

- ``rush``: the rush-equivalent tree ``Selector2(ACE, ACB)``;
- ``initial``: the best tree of a random initial population of ``--population`` (100) trees, i.e. generation 0
  of the short run below;
- ``early`` / ``late``: the best tree of generation 2 and of the last generation of a short GP-only run
  (``paper_gp_only.toml`` with ``--generations``, default 50);
- ``max_f_base``: the largest F_base the layout allows (all Blue hp kept, all Red hp removed).

A candidate is kept when the rush is not optimal (``rush < late``) and the initial population's best is clearly
below what the short run reaches (``initial + margin <= late``, ``--margin`` 2 F_base); among the kept ones the
chosen is the closest to the paper's GP-only numbers, by ``|early - 19| + |late - 22|``. With several seeds every
number is the mean over seeds. Writes ``candidates/NAME.json`` (every candidate scenario), ``runs/`` (the short
runs, resumable), ``search.json`` (every candidate and its numbers) and ``search.md`` (the table and the
command) to ``--out``, holding its lock (``bt_gp.runs.dirlock``) meanwhile. Shipping the chosen candidate as a named
scenario is copying its JSON to ``microrts_env/data/scenarios/`` and naming it in
``microrts_env.engine.scenario.NAMED_SCENARIOS``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from bt_gp.config import Config
from bt_gp.runs.dirlock import DirLock
from bt_gp.runs.evolution import run
from bt_gp.runs.rundir import write_all_atomic, write_atomic
from microrts_env import Scenario
from microrts_env.engine.scenario import UnitSpec

from .. import cli
from ..analysis.heldout import parallel_map, score_tree
from ..campaigns import CONFIGS
from ..cli import episodes_arg, positive_arg, seeds_arg

RUSH = "Selector2(ACE, ACB)"
PAPER_EARLY, PAPER_LATE = 19.0, 22.0  # the paper's GP-only best fitness at generation 2 and at its peak (1444)
COMPOSITIONS = {
    "L2": ("Light",) * 2,
    "L4": ("Light",) * 4,
    "L6": ("Light",) * 6,
    "H1L2": ("Heavy", "Light", "Light"),
    "R2L2": ("Ranged", "Ranged", "Light", "Light"),
    "H2": ("Heavy",) * 2,
    "R3": ("Ranged",) * 3,
    "W6": ("Worker",) * 6,
}
"""Red's mobile units per candidate family member (in unit-list order)."""
LAYOUTS = ("corner", "near", "spread", "walls")
"""Where Red starts on the 16x16 map: ``corner`` (the default's block at the bottom right: x = 13 - i//4,
y = 10 + i%4), ``near`` (the same block moved to the centre: x = 8 + i//4, y = 6 + i%4), ``spread`` (along
column 13, rows evenly from 2 to 13), ``walls`` (``corner`` with the ``walls`` scenario's wall)."""
SIZE = 16


def red_cells(layout: str, n: int) -> list[tuple[int, int]]:
    """The start cells of ``n`` Red mobile units in ``layout`` (:data:`LAYOUTS`)."""
    if layout in ("corner", "walls"):
        return [(SIZE - 3 - i // 4, SIZE - 6 + i % 4) for i in range(n)]
    if layout == "near":
        return [(8 + i // 4, 6 + i % 4) for i in range(n)]
    if layout == "spread":
        return [(SIZE - 3, round(2 + i * 11 / max(n - 1, 1))) for i in range(n)]
    raise ValueError(f"unknown layout {layout!r}; layouts: {', '.join(LAYOUTS)}")


def candidate(composition: str, base: bool, layout: str, utt: int) -> Scenario:
    """One candidate: Blue Heavy (3,3) and Ranged (2,2), Red :data:`COMPOSITIONS` [composition] in ``layout``,
    a Red Base at (14,14) if ``base``, unit table ``utt`` (validated by :class:`microrts_env.Scenario`)."""
    if composition not in COMPOSITIONS:
        raise ValueError(f"unknown composition {composition!r}; compositions: {', '.join(COMPOSITIONS)}")
    kinds = COMPOSITIONS[composition]
    units = [UnitSpec(0, "Heavy", 3, 3), UnitSpec(0, "Ranged", 2, 2)]
    units += [UnitSpec(1, kind, x, y) for kind, (x, y) in zip(kinds, red_cells(layout, len(kinds)), strict=True)]
    if base:
        units.append(UnitSpec(1, "Base", SIZE - 2, SIZE - 2))
    walls = Scenario.named("walls").walls if layout == "walls" else ()
    return Scenario(SIZE, SIZE, tuple(units), walls, utt_version=utt)


def candidates() -> dict[str, Scenario]:
    """Every candidate of the family, by name ``COMPOSITION-base|nobase-LAYOUT-vUTT``."""
    return {
        f"{c}-{'base' if b else 'nobase'}-{lay}-v{u}": candidate(c, b, lay, u)
        for c, b, lay, u in itertools.product(COMPOSITIONS, (True, False), LAYOUTS, (1, 2))
    }


def max_f_base(scenario: Scenario) -> int:
    """The largest F_base the layout allows: every Blue hp kept and every Red hp removed (hp + damage)."""
    hp = scenario.unit_hp()
    blue = sum(h for u, h in zip(scenario.units, hp, strict=True) if u.player == 0)
    red = sum(h for u, h in zip(scenario.units, hp, strict=True) if u.player == 1)
    return blue + 2 * red


def measure(args: tuple[str, Path, int, list[str], int]) -> dict[str, Any]:
    """``(name, scenario file, seed, config overrides, held-out episodes)``: the candidate's measurements for one
    seed (a pool job; the short run goes to ``runs/NAME_sSEED`` beside the candidates folder and is resumed)."""
    name, path, seed, overrides, episodes = args
    cfg = Config.from_toml(
        CONFIGS / "paper_gp_only.toml", [f'env.scenario="{path}"', f"seed={seed}", 'backend="serial"'] + overrides
    )
    t0 = time.perf_counter()
    rows = run(cfg, path.parent.parent / "runs" / f"{name}_s{seed}").rows
    by_gen = {r["gen"]: r for r in rows}

    def held(tree: str) -> float:
        return score_tree(tree, cfg, seed, episodes)["f_base_mean"]

    return {
        "rush": held(RUSH),
        "initial": held(by_gen[0]["best_tree"]),
        "early": held(by_gen[min(2, rows[-1]["gen"])]["best_tree"]),
        "late": held(rows[-1]["best_tree"]),
        "late_tree": rows[-1]["best_tree"],
        "wall_s": time.perf_counter() - t0,
    }


def judge(entry: dict[str, Any], margin: float) -> dict[str, Any]:
    """``kept`` (the rush is not optimal and the initial best is at least ``margin`` below the short run's) and
    ``distance`` to the paper's GP-only numbers (``|early - 19| + |late - 22|``)."""
    kept = entry["rush"] < entry["late"] and entry["initial"] + margin <= entry["late"]
    return {"kept": kept, "distance": abs(entry["early"] - PAPER_EARLY) + abs(entry["late"] - PAPER_LATE)}


def _markdown(entries: list[dict[str, Any]], chosen: str | None, command: str, wall: float) -> str:
    lines = [
        "# Scenario search: where does GP-only have room to learn?",
        "",
        f"Command: `{command}` ({wall:.0f} s).",
        "",
        (
            "Every number is a held-out F_base (mean over seeds). Kept: the rush is not optimal and the random "
            "initial population's best is clearly below the short run's final best; distance: "
            f"|early - {PAPER_EARLY:g}| + |late - {PAPER_LATE:g}| (the paper's GP-only)."
        ),
        "",
        f"Chosen: **{chosen}**." if chosen else "Chosen: none (no candidate was kept).",
        "",
        "| candidate | max F_base | rush | initial best | early (gen 2) | late (final) | kept | distance |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for e in sorted(entries, key=lambda e: (not e["kept"], e["distance"])):
        lines.append(
            f"| {e['name']} | {e['max_f_base']} | {e['rush']:.2f} | {e['initial']:.2f} | {e['early']:.2f} | "
            f"{e['late']:.2f} | {'yes' if e['kept'] else 'no'} | {e['distance']:.2f} |"
        )
    return "\n".join(lines) + "\n"


def _search(
    args: argparse.Namespace, family: dict[str, Scenario], overrides: list[str], out: Path, command: str
) -> str | None:
    """Measure the candidates of ``family`` (``args``: seeds, episodes, margin, jobs) and write the candidates,
    ``search.json`` and ``search.md`` to ``out``; the chosen candidate's name (None if none was kept)."""
    (out / "candidates").mkdir(parents=True, exist_ok=True)
    paths = {}
    for n, scenario in family.items():
        paths[n] = (out / "candidates" / f"{n}.json").resolve()
        write_atomic(paths[n], json.dumps(scenario.to_dict(), indent=1))
    t0 = time.perf_counter()
    jobs = [(n, paths[n], s, overrides, args.episodes) for n in family for s in args.seeds]
    results = parallel_map(measure, jobs, args.jobs)
    entries = []
    k = len(args.seeds)
    for i, (n, scenario) in enumerate(family.items()):
        per_seed = results[i * k : (i + 1) * k]
        entry = {
            "name": n,
            "scenario": f"candidates/{n}.json",
            "max_f_base": max_f_base(scenario),
            "seeds": args.seeds,
            "per_seed": per_seed,
            **{m: float(np.mean([r[m] for r in per_seed])) for m in ("rush", "initial", "early", "late")},
        }
        entries.append({**entry, **judge(entry, args.margin)})
    kept = [e for e in entries if e["kept"]]
    chosen = min(kept, key=lambda e: e["distance"])["name"] if kept else None
    wall = time.perf_counter() - t0
    write_all_atomic(
        out,
        {
            "search.json": json.dumps(
                {"command": command, "chosen": chosen, "wall_s": wall, "margin": args.margin, "candidates": entries},
                indent=2,
            ),
            "search.md": _markdown(entries, chosen, command, wall),
        },
    )
    return chosen


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("scenario-search", __doc__)
    cli.add_jobs(ap)
    ap.add_argument("--out", default="runs/scenario_search", help="output directory")
    ap.add_argument(
        "--generations", type=positive_arg, default=50, help="generations of each short GP-only run (default 50)"
    )
    ap.add_argument("--population", type=positive_arg, default=100, help="population of the short runs (default 100)")
    ap.add_argument(
        "--seeds", type=seeds_arg, default="1", help="seeds of the short runs: A..B, a comma list or one integer"
    )
    ap.add_argument(
        "--episodes", type=episodes_arg, default=20, help="held-out episodes per measured tree (default 20)"
    )
    ap.add_argument("--margin", type=float, default=2.0, help="F_base the short run must beat the initial best by")
    ap.add_argument("--only", default="", help="comma-separated candidate names (default: the whole family)")
    cli.add_set(ap, "config override of the runs")
    args = ap.parse_args(argv)
    if args.generations < 2:
        ap.error(f"--generations must be >= 2 (the early measurement is generation 2), got {args.generations}")
    family = candidates()
    names = [n.strip() for n in args.only.split(",") if n.strip()] or list(family)
    unknown = [n for n in names if n not in family]
    if unknown:
        ap.error(f"unknown candidate(s) {', '.join(unknown)}; names look like {next(iter(family))}")
    overrides = [f"generations={args.generations}", f"population={args.population}", *args.set]
    Config.from_toml(CONFIGS / "paper_gp_only.toml", overrides)  # bad overrides: an error before anything is written
    out = Path(args.out)
    command = "python -m experiments scenario-search " + " ".join(argv)
    with DirLock(out, f"output folder {out}"):
        chosen = _search(args, {n: family[n] for n in names}, overrides, out, command)
    print(f"chosen: {chosen}; written: {out / 'search.md'}")
    return cli.EXIT_OK
