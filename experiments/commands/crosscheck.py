"""The engine against the real Java MicroRTS engine, line for line: ``python -m experiments crosscheck
[--microrts-jar JAR] [--maps DIR] [--sample K] [--random N] [--full F] [--seed S] [--all] [--max-cycles N]``.

Each game is played twice: by this engine (``microrts_env.trace.record``, with ``rng="java"`` for a seeded game) and
by MicroRTS itself through ``experiments/java/MicroRTSTrace.java`` (compiled against the jar into a temporary
directory), which writes the same trace format (docs/trace-format.md) from the real classes; the two traces must be
equal line for line. Games: the shipped maps of ``--maps`` (MicroRTS's ``maps/``; by default ``$MICRORTS_MAPS``, else
the same maps as the package ships them, :mod:`microrts_env.maps`) of at most 32x32 cells that
:meth:`Scenario.from_xml` accepts (all, or ``--sample K`` of them drawn at random), then ``--random`` random scenarios
(Workers, Lights, Heavies, Ranged, Bases, Barracks and Resources on walled maps, 100-600 cycles). Game ``k`` takes the
``(k0 + k)``-th policy pair of rush / hold / idle and the ``(k0 + k)``-th of v1, v2, v3, v1 + CANCEL_RANDOM,
v3 + CANCEL_RANDOM, v2 + CANCEL_ALTERNATING (``k0`` drawn from ``--seed``), A* or (one in four) BFS; a v3 or
CANCEL_RANDOM game gets a seed from ``--seed`` (the harness convention of docs/trace-format.md).

Then ``--full`` full games (default: one per ordered pair of the comparable MicroRTS AIs, ``FULL_GAME_PAIRS``) on the
shipped maps that have a Base and Resources: full game ``k`` takes the ``(f0 + k)``-th AI pair and table (the same
six as above), a map of a random order, A* or (one in four) BFS, the cycle cap ``--max-cycles``, and a seed when a
random AI plays or the table draws. ``RandomAI`` is left out: Java draws it from a fresh unseeded generator.
``--all`` plays every shipped map under every policy pair and table, and every full-game map under every AI pair
and table, instead.
Prints one JSON line per game that differs and a closing line ``{"games", "identical", "full_games",
"full_identical", "maps", "full_maps", "refused": {map: reason}, "seed"}``; exits 1 if a game differs.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from microrts_env import Scenario, ScenarioError, UnitSpec
from microrts_env.engine.layout import FULL_GAME_AIS, RANDOM_AI_NAMES, T_HP
from microrts_env.engine.utt import type_id, unit_type_table
from microrts_env.envs.spec import MAX_CYCLES
from microrts_env.maps import MAPS_DIR
from microrts_env.trace import record

HARNESS = Path(__file__).parents[1] / "java" / "MicroRTSTrace.java"
MAX_MAP_CELLS = 32 * 32
BATCH = 64  # games per JVM
POLICIES = ("rush", "hold", "idle")
RANDOM_TYPES = ("Worker", "Light", "Heavy", "Ranged", "Base", "Barracks")


@dataclasses.dataclass(frozen=True)
class Job:
    """One game of the cross-check: ``scenario`` (the layout of the XML map ``map_path``, which the Java side loads;
    its ``map_file``, if any, is the trace header's ``map``), the two policies, pathfinder, cycle cap and seed (-1:
    none)."""

    name: str
    map_path: Path
    scenario: Scenario
    p0: str
    p1: str
    pf: str
    max_cycles: int
    seed: int

    def java_args(self, out: Path) -> list[str]:
        """The harness's command-line arguments for this game, writing its trace to ``out``."""
        s = self.scenario
        args = [
            str(self.map_path),
            "--utt",
            str(s.utt_version),
            "--conflict",
            str(s.conflict),
            "--p0",
            self.p0,
            "--p1",
            self.p1,
            "--pf",
            self.pf,
            "--max-cycles",
            str(self.max_cycles),
            "--seed",
            str(self.seed),
            "--out",
            str(out),
        ]
        return args if s.map_file is None else [*args, "--map-name", s.map_file]

    def our_trace(self) -> Iterator[dict[str, Any]]:
        """This engine's trace of the game (seeded games with MicroRTS's java.util.Random draws)."""
        seed = None if self.seed < 0 else self.seed
        rng = "java" if self.seed >= 0 else "fast"
        return record(self.scenario, self.p0, self.p1, self.max_cycles, seed, self.pf, rng)


def compile_harness(jar: str | os.PathLike, out_dir: str | os.PathLike) -> None:
    """``javac`` the harness against ``jar`` into ``out_dir``; SystemExit with javac's first error line if it fails."""
    jar = Path(jar)
    if not jar.is_file():
        raise SystemExit(f"crosscheck: MicroRTS jar {str(jar)!r} is not a readable file")
    for tool in ("javac", "java"):
        if shutil.which(tool) is None:
            raise SystemExit(f"crosscheck: {tool!r} not found on PATH (a JDK is needed)")
    r = subprocess.run(["javac", "-cp", str(jar), "-d", str(out_dir), str(HARNESS)], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(
            f"crosscheck: compiling {HARNESS.name} against {str(jar)!r} failed: "
            f"{(r.stderr.strip().splitlines() or ['?'])[0]}"
        )


def java_traces(
    jar: str | os.PathLike, classes: str | os.PathLike, jobs: Sequence[Job], work_dir: str | os.PathLike
) -> list[Path]:
    """The files of the Java engine's traces of ``jobs`` (in ``work_dir``), all played by one JVM (``--batch``) from
    the compiled harness."""
    work = Path(work_dir)
    outs = [work / f"java_{i}.jsonl" for i in range(len(jobs))]
    batch = work / "jobs.txt"
    batch.write_text("".join("\t".join(job.java_args(out)) + "\n" for job, out in zip(jobs, outs, strict=True)))
    with open(work / "java_stderr.txt", "w") as err:  # issueSafe reports every illegal order on stderr
        r = subprocess.run(
            ["java", "-cp", os.pathsep.join([str(jar), str(classes)]), "MicroRTSTrace", "--batch", str(batch)],
            stdout=subprocess.DEVNULL,
            stderr=err,
        )
    if r.returncode != 0:
        lines = (work / "java_stderr.txt").read_text().strip().splitlines()
        raise SystemExit(f"crosscheck: the Java harness failed: {next((s for s in lines if 'Exception' in s), '?')}")
    return outs


def first_difference(ours: Iterable[dict[str, Any]], java: Iterable[dict[str, Any]]) -> dict[str, Any] | None:
    """``None`` if the traces are equal line for line, else the first differing line (1-based) and both versions
    (``None`` for the trace that ended first). Both are read one line at a time."""
    for i, (a, b) in enumerate(itertools.zip_longest(ours, java)):
        if a != b:
            return {"line": i + 1, "ours": a, "java": b}
    return None


def read_trace(path: Path) -> Iterator[dict[str, Any]]:
    """The objects of a JSONL trace file, one line at a time."""
    with open(path) as f:
        for line in f:
            yield json.loads(line)


def shipped_maps(maps_dir: str | os.PathLike) -> tuple[list[tuple[Path, Scenario]], dict[str, str]]:
    """The maps of ``maps_dir`` (recursively) of at most 32x32 cells that ``Scenario.from_xml`` reads, and the
    refused ones with the reason (``{path relative to maps_dir: message}``)."""
    root = Path(maps_dir)
    if not root.is_dir():
        raise SystemExit(f"crosscheck: maps directory {str(root)!r} not found")
    ok, refused = [], {}
    for path in sorted(root.rglob("*.xml")):
        try:
            scenario = Scenario.from_xml(path)
        except ScenarioError as e:
            refused[str(path.relative_to(root))] = str(e)
            continue
        if scenario.width * scenario.height <= MAX_MAP_CELLS:
            ok.append((path, scenario))
    return ok, refused


def full_game_maps(maps: Sequence[tuple[Path, Scenario]]) -> list[tuple[Path, Scenario]]:
    """The maps of ``maps`` on which a full game can be played: those with a Base and a Resource."""
    return [(path, s) for path, s in maps if {"Base", "Resource"} <= {u.type for u in s.units}]


def random_scenario(rng: np.random.Generator) -> Scenario:
    """A random layout: 3-12 cells a side, up to 15% walls, 1-5 units of each player (Workers, Lights, Heavies,
    Ranged, Bases, Barracks; some with less than full hp) and up to 3 Resources, on distinct free cells, with
    ids shuffled from 0..99 (so that ids and unit-list order differ)."""
    w, h = int(rng.integers(3, 13)), int(rng.integers(3, 13))
    cells = [(x, y) for y in range(h) for x in range(w)]
    order = rng.permutation(len(cells))
    n_walls = int(rng.integers(0, len(cells) * 15 // 100 + 1))
    walls = [cells[i] for i in order[:n_walls]]
    free = [cells[i] for i in order[n_walls:]]
    kinds = [
        (p, str(RANDOM_TYPES[int(rng.integers(len(RANDOM_TYPES)))]))
        for p in (0, 1)
        for _ in range(int(rng.integers(1, 6)))
    ]
    kinds += [(-1, "Resource")] * int(rng.integers(0, 4))
    kinds = [kinds[i] for i in rng.permutation(len(kinds))][: len(free)]
    full_hp = unit_type_table(2)[:, T_HP]
    ids = rng.permutation(100)
    units = [
        UnitSpec(p, t, *free[k], hp=int(rng.integers(1, full_hp[type_id(t)] + 1)), id=int(ids[k]))
        for k, (p, t) in enumerate(kinds)
    ]
    return Scenario(w, h, tuple(units), tuple(walls), int(rng.integers(1, 4)), int(rng.integers(1, 4)))


POLICY_PAIRS = tuple((p0, p1) for p0 in POLICIES for p1 in POLICIES)
COMPARABLE_AIS = tuple(ai for ai in FULL_GAME_AIS if ai != "RandomAI")  # RandomAI: Java's fresh unseeded Random
FULL_GAME_PAIRS = tuple((p0, p1) for p0 in COMPARABLE_AIS for p1 in COMPARABLE_AIS)
# (unit-type table, move-conflict policy): v1, v2, seeded v3, seeded CANCEL_RANDOM (v1 and v3), CANCEL_ALTERNATING
TABLES = ((1, 1), (2, 1), (3, 1), (1, 2), (3, 2), (2, 3))


def settings(k: int, rng: np.random.Generator, pairs: Sequence[tuple[str, str]] = POLICY_PAIRS) -> dict[str, Any]:
    """The settings of the ``k``-th game: the ``k``-th policy pair and table / conflict policy of the cycles
    ``pairs`` and ``TABLES`` (so that any 18 consecutive games of ``POLICY_PAIRS`` cover them all), A* or (one in
    four) BFS, and a seed from ``rng`` for a game that draws (-1 otherwise)."""
    p0, p1 = pairs[k % len(pairs)]
    utt, conflict = TABLES[k % len(TABLES)]
    pf = "bfs" if rng.random() < 0.25 else "astar"
    s = {"p0": p0, "p1": p1, "pf": pf, "utt": utt, "conflict": conflict, "seed": -1}
    return s | {"seed": int(rng.integers(0, 2**62))} if draws(s) else s


def draws(s: dict[str, Any]) -> bool:
    """Whether a game of the settings ``s`` draws random numbers: v3 damage, CANCEL_RANDOM or a random AI."""
    return s["utt"] == 3 or s["conflict"] == 2 or bool({s["p0"], s["p1"]} & set(RANDOM_AI_NAMES))


def job(name: str, path: Path, scenario: Scenario, s: dict[str, Any], max_cycles: int) -> Job:
    """The game of ``scenario`` (read from ``path``) under the settings ``s`` (see :func:`settings`)."""
    scenario = dataclasses.replace(scenario.with_utt(s["utt"]), conflict=s["conflict"])
    label = f"{name} {s['p0']}-{s['p1']} v{s['utt']} c{s['conflict']} {s['pf']} seed {s['seed']}"
    return Job(label, path, scenario, s["p0"], s["p1"], s["pf"], max_cycles, s["seed"])


def every_setting(
    name: str,
    path: Path,
    scenario: Scenario,
    max_cycles: int,
    seed: int,
    pairs: Sequence[tuple[str, str]] = POLICY_PAIRS,
) -> Iterator[Job]:
    """Every policy pair of ``pairs`` under every table / conflict policy of ``TABLES`` with A* (the games that
    draw: seeded ``seed``)."""
    for utt, conflict in TABLES:
        for p0, p1 in pairs:
            s = {"p0": p0, "p1": p1, "pf": "astar", "utt": utt, "conflict": conflict, "seed": -1}
            yield job(name, path, scenario, s | {"seed": seed} if draws(s) else s, max_cycles)


def make_full_jobs(
    maps_dir: str | os.PathLike,
    n_games: int | None,
    seed: int,
    all_settings: bool = False,
    max_cycles: int = MAX_CYCLES,
) -> tuple[list[Job], int]:
    """The full games of a cross-check (see the module docstring): ``n_games`` of them (``None``: one per pair of
    ``FULL_GAME_PAIRS``) on the full-game maps of ``maps_dir``, or with ``all_settings`` every map under every pair
    and table; also returns the number of full-game maps."""
    rng = np.random.default_rng([seed, 1])
    maps = full_game_maps(shipped_maps(maps_dir)[0])
    if not maps:
        return [], 0
    names = [str(path.relative_to(maps_dir)) for path, _ in maps]
    if all_settings:
        jobs = [
            j
            for (path, scenario), name in zip(maps, names, strict=True)
            for j in every_setting(name, path, scenario, max_cycles, seed, FULL_GAME_PAIRS)
        ]
        return jobs, len(maps)
    f0 = int(rng.integers(len(FULL_GAME_PAIRS) * len(TABLES)))
    order = rng.permutation(len(maps))
    jobs = []
    for k in range(len(FULL_GAME_PAIRS) if n_games is None else n_games):
        m = int(order[k % len(maps)])
        path, scenario = maps[m]
        jobs.append(job(names[m], path, scenario, settings(f0 + k, rng, FULL_GAME_PAIRS), max_cycles))
    return jobs, len(maps)


def make_jobs(
    maps_dir: str | os.PathLike | None,
    n_maps: int | None,
    n_random: int,
    seed: int,
    work_dir: Path,
    all_settings: bool = False,
    max_cycles: int = MAX_CYCLES,
) -> tuple[list[Job], int, dict[str, str]]:
    """The games of a cross-check (see the module docstring): ``n_maps`` shipped maps drawn at random (``None``:
    all), then ``n_random`` random scenarios (written to ``work_dir``); also returns the number of shipped maps
    played and the refused ones."""
    rng = np.random.default_rng(seed)
    k0 = int(rng.integers(len(POLICY_PAIRS) * len(TABLES)))  # where this run starts in the settings cycles
    jobs: list[Job] = []
    maps: list[tuple[Path, Scenario]] = []
    refused: dict[str, str] = {}
    if maps_dir is not None:
        maps, refused = shipped_maps(maps_dir)
        if n_maps is not None:
            maps = [maps[i] for i in sorted(rng.permutation(len(maps))[:n_maps])]
        for path, scenario in maps:
            name = str(path.relative_to(maps_dir))
            if all_settings:
                jobs += every_setting(name, path, scenario, max_cycles, seed)
            else:
                jobs.append(job(name, path, scenario, settings(k0 + len(jobs), rng), max_cycles))
    for k in range(n_random):
        path = work_dir / f"random_{k}.xml"
        path.write_text(random_scenario(rng).to_xml())
        jobs.append(
            job(path.stem, path, Scenario.from_xml(path), settings(k0 + len(jobs), rng), int(rng.integers(100, 600)))
        )
    return jobs, len(maps), refused


def crosscheck(
    jar: str | os.PathLike,
    maps_dir: str | os.PathLike | None,
    n_maps: int | None,
    n_random: int,
    seed: int,
    all_settings: bool = False,
    max_cycles: int = MAX_CYCLES,
    n_full: int | None = 0,
) -> dict[str, Any]:
    """Play the cross-check's games (:func:`make_jobs`, then ``n_full`` full games of :func:`make_full_jobs`, whose
    ``None`` is one per AI pair) in both engines; returns ``{"games", "identical", "full_games", "full_identical",
    "maps", "full_maps", "refused", "seed", "differences": [{"game", "line", "ours", "java"}, ...]}``."""
    with tempfile.TemporaryDirectory(prefix="microrts_crosscheck_") as tmp:
        work = Path(tmp)
        jobs, played, refused = make_jobs(maps_dir, n_maps, n_random, seed, work, all_settings, max_cycles)
        full, full_maps = (
            ([], 0)
            if maps_dir is None or n_full == 0
            else make_full_jobs(maps_dir, n_full, seed, all_settings, max_cycles)
        )
        jobs += full
        compile_harness(jar, work)
        differences = []
        for start in range(0, len(jobs), BATCH):  # one JVM per batch: its traces wait on disk to be compared
            batch = jobs[start : start + BATCH]
            for j, theirs in zip(batch, java_traces(jar, work, batch, work), strict=True):
                diff = first_difference(j.our_trace(), read_trace(theirs))
                if diff is not None:
                    differences.append({"game": j.name, **diff})
                theirs.unlink()
    full_names = {j.name for j in full}
    return {
        "games": len(jobs),
        "identical": len(jobs) - len(differences),
        "full_games": len(full),
        "full_identical": len(full) - sum(d["game"] in full_names for d in differences),
        "maps": played,
        "full_maps": full_maps,
        "refused": refused,
        "seed": seed,
        "differences": differences,
    }


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m experiments crosscheck``."""
    ap = argparse.ArgumentParser(prog="python -m experiments crosscheck", description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--microrts-jar",
        default=os.environ.get("MICRORTS_JAR"),
        metavar="PATH",
        help="MicroRTS's microrts.jar (default: $MICRORTS_JAR)",
    )
    ap.add_argument(
        "--maps",
        default=os.environ.get("MICRORTS_MAPS") or str(MAPS_DIR),
        metavar="DIR",
        help="MicroRTS's maps/ directory (default: $MICRORTS_MAPS, else the packaged maps, microrts_env.maps)",
    )
    ap.add_argument("--sample", type=int, metavar="K", help="play K shipped maps drawn at random (default: all)")
    ap.add_argument("--random", type=int, default=24, metavar="N", help="random scenarios (default 24)")
    ap.add_argument(
        "--full",
        type=int,
        metavar="F",
        help=f"full games between MicroRTS's AIs (default: one per ordered AI pair, {len(FULL_GAME_PAIRS)})",
    )
    ap.add_argument("--seed", type=int, default=0, help="seed of the settings and random scenarios (default 0)")
    ap.add_argument("--all", action="store_true", help="every shipped map under every setting")
    ap.add_argument("--max-cycles", type=int, default=MAX_CYCLES, help="cycle cap of the shipped maps' games")
    args = ap.parse_args(argv)
    if not args.microrts_jar:
        ap.error("no MicroRTS jar: pass --microrts-jar or set MICRORTS_JAR")
    if min(args.random, args.max_cycles, args.seed, args.sample or 0, args.full or 0) < 0:
        ap.error("--sample, --random, --full, --max-cycles and --seed must be >= 0")
    result = crosscheck(
        args.microrts_jar, args.maps, args.sample, args.random, args.seed, args.all, args.max_cycles, args.full
    )
    for d in result.pop("differences"):
        print(json.dumps(d, separators=(",", ":")))
    print(json.dumps(result, separators=(",", ":")))
    return 0 if result["games"] == result["identical"] else 1


if __name__ == "__main__":
    sys.exit(main())
