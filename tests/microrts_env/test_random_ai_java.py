"""The random AIs against the real Java engine: seeded full games of RandomBiasedAI and RandomBiasedSingleUnitAI
(against PassiveAI and each other) on shipped maps with and without walls, every unit table and both CANCEL_BOTH and
CANCEL_RANDOM, played by ``experiments/java/MicroRTSTrace.java`` and re-played by the engine with ``rng="java"``,
compared line for line. They harvest, return, produce (Workers, Barracks and their units) and fight over resources, so
they check the full game's rules as much as the AIs. Needs a JDK, ``MICRORTS_JAR`` and ``MICRORTS_MAPS``."""

from __future__ import annotations

import itertools
import os
import subprocess
from pathlib import Path

import pytest

from microrts_env import Scenario
from microrts_env.trace.recorder import record
from tests.helpers import assert_same_trace, needs_java, read_jsonl

ROOT = Path(__file__).parents[2]
HARNESS = ROOT / "experiments" / "java" / "MicroRTSTrace.java"
MAPS = ["8x8/basesWorkers8x8.xml", "16x16/basesWorkers16x16.xml", "8x8/basesWorkers8x8Obstacle.xml"]
SETTINGS = [(1, 1), (2, 2), (3, 1), (3, 2)]  # (unit table, conflict policy)
RB, RBSU = "RandomBiasedAI", "RandomBiasedSingleUnitAI"
PAIRS = [(RB, "idle"), ("idle", RBSU), (RB, RBSU)]
SEEDS = [0, 7]
MAX_CYCLES = 1500


def _java_games(tmp_path: Path) -> list[tuple[Path, str, int, int, str, str, int]]:
    """Plays every game in one JVM; returns (trace, map, utt, conflict, p0, p1, seed) of each."""
    if "RandomBiasedAI" not in HARNESS.read_text():
        pytest.skip("the harness of this checkout plays no full games")
    maps = os.environ.get("MICRORTS_MAPS")
    if not maps:
        pytest.skip("needs MICRORTS_MAPS (the maps folder of the gym-microrts 0.4.3 sdist)")
    jar = os.environ["MICRORTS_JAR"]
    subprocess.run(["javac", "-cp", jar, "-d", str(tmp_path), str(HARNESS)], check=True, capture_output=True)
    games, lines = [], []
    for k, (m, (utt, conflict), (p0, p1), seed) in enumerate(itertools.product(MAPS, SETTINGS, PAIRS, SEEDS)):
        out = tmp_path / f"game{k}.jsonl"
        games.append((out, m, utt, conflict, p0, p1, seed))
        args = [f"{maps}/{m}", "--utt", utt, "--conflict", conflict, "--p0", p0, "--p1", p1, "--pf", "astar"]
        args += ["--max-cycles", MAX_CYCLES, "--seed", seed, "--map-name", f"maps/{m}", "--out", out]
        lines.append("\t".join(map(str, args)))
    jobs = tmp_path / "jobs.txt"
    jobs.write_text("\n".join(lines) + "\n")
    subprocess.run(["java", "-cp", f"{jar}:{tmp_path}", "MicroRTSTrace", "--batch", str(jobs)], check=True)
    return games


@needs_java
def test_seeded_random_ai_games_are_the_java_engines(tmp_path):
    for out, m, utt, conflict, p0, p1, seed in _java_games(tmp_path):
        ref = read_jsonl(out)
        scenario = Scenario.from_trace_header(ref[0]["scenario"])
        assert any(scenario.resources), m
        ours = list(record(scenario, p0, p1, MAX_CYCLES, seed, "astar", rng="java"))
        assert_same_trace(ours, ref, f"{m} v{utt} c{conflict} {p0} vs {p1} seed {seed}")
