"""A fresh cross-check against the real Java MicroRTS engine (``experiments.commands.crosscheck``): shipped maps and
random scenarios, rush / hold / idle, v1 / v2 / seeded v3 / seeded CANCEL_RANDOM / CANCEL_ALTERNATING, A* / BFS,
traces compared line for line. Needs a JDK and ``MICRORTS_JAR`` (and ``MICRORTS_MAPS`` for the shipped maps);
``.ci/run`` provides them. The games differ from run to run (``MICRORTS_CROSSCHECK_SEED`` replays a run)."""

from __future__ import annotations

import json
import os
import secrets
import subprocess
import sys
from pathlib import Path

from experiments.commands.crosscheck import (
    COMPARABLE_AIS,
    FULL_GAME_PAIRS,
    POLICY_PAIRS,
    TABLES,
    Job,
    compile_harness,
    crosscheck,
    first_difference,
    java_traces,
    make_full_jobs,
    make_jobs,
    read_trace,
)
from microrts_env import Scenario
from microrts_env.engine.layout import FULL_GAME_AIS, RANDOM_AI_NAMES
from microrts_env.engine.scenario import read_trace_header
from microrts_env.maps import MAPS_DIR
from tests.helpers import TRACES, needs_java


@needs_java
def test_the_harness_writes_the_reference_traces(tmp_path):
    """``MicroRTSTrace.java`` in the real engine writes every trace of tests/data line for line (the shared reference
    traces were written by another harness; the java_* ones by this one)."""
    jar = os.environ["MICRORTS_JAR"]
    compile_harness(jar, tmp_path)
    jobs = []
    for path in TRACES:
        h = read_trace_header(path)
        xml = tmp_path / f"{path.stem}.xml"
        xml.write_text(Scenario.from_trace(path).to_xml())
        jobs.append(
            Job(path.name, xml, Scenario.from_trace(path), h["p0"], h["p1"], h["pf"], h["max_cycles"], h["seed"])
        )
    for j, path, out in zip(jobs, TRACES, java_traces(jar, tmp_path, jobs, tmp_path), strict=True):
        assert first_difference(read_trace(out), read_trace(path)) is None, j.name


UTT_DUMP = """
import rts.units.UnitTypeTable;
import java.io.StringWriter;
public class UttDump {
    public static void main(String[] args) throws Exception {
        StringWriter out = new StringWriter();
        new UnitTypeTable(Integer.parseInt(args[0])).toJSON(out);
        System.out.print(out);
    }
}
"""


@needs_java
def test_the_shipped_unit_tables_are_the_ones_microrts_writes(tmp_path):
    """``microrts_env/data/utt_v{1,2,3}.json`` (NOTICE) are byte for byte ``new UnitTypeTable(v).toJSON()``."""
    source = tmp_path / "UttDump.java"
    source.write_text(UTT_DUMP)
    data = Path(__file__).parents[2] / "microrts_env" / "data"
    for version in (1, 2, 3):
        java = subprocess.run(
            ["java", "-cp", os.environ["MICRORTS_JAR"], str(source), str(version)],
            capture_output=True,
            text=True,
            check=True,
            timeout=120,
        ).stdout
        assert java == (data / f"utt_v{version}.json").read_text(), f"utt_v{version}.json"


@needs_java
def test_java_engine_writes_our_traces():
    seed = int(os.environ.get("MICRORTS_CROSSCHECK_SEED") or secrets.randbelow(2**31))
    maps = os.environ.get("MICRORTS_MAPS")
    result = crosscheck(os.environ["MICRORTS_JAR"], maps, 18, 24, seed, max_cycles=600)
    shown = json.dumps(result["differences"][:1])[:3000]
    assert not result["differences"], (
        f"{len(result['differences'])} games differ (MICRORTS_CROSSCHECK_SEED={seed}): {shown}"
    )
    assert result["games"] == result["identical"] == 24 + (18 if maps else 0)
    if maps:
        assert result["maps"] == 18 and list(result["refused"]) == ["melee4x4Mixed2.xml"]


@needs_java
def test_java_engine_plays_our_full_games():
    """A fresh sample of 12 full games between MicroRTS's AIs (every table, seeded random AIs, A* and BFS) on the
    maps with a Base and Resources, line for line."""
    seed = int(os.environ.get("MICRORTS_CROSSCHECK_SEED") or secrets.randbelow(2**31))
    maps = os.environ.get("MICRORTS_MAPS") or str(MAPS_DIR)
    result = crosscheck(os.environ["MICRORTS_JAR"], maps, 0, 0, seed, n_full=12)
    shown = json.dumps(result["differences"][:1])[:3000]
    assert not result["differences"], (
        f"{len(result['differences'])} full games differ (MICRORTS_CROSSCHECK_SEED={seed}): {shown}"
    )
    assert result["full_games"] == result["full_identical"] == result["games"] == 12


def test_the_default_full_games_are_every_ai_pair_on_full_game_maps():
    """Without Java: the default full games are one per ordered pair of the comparable AIs (every MicroRTS AI but
    RandomAI), on maps with a Base and a Resource, and exactly the games that draw are seeded."""
    assert set(COMPARABLE_AIS) == set(FULL_GAME_AIS) - {"RandomAI"}
    jobs, n_maps = make_full_jobs(MAPS_DIR, None, 3)
    assert n_maps >= 80 and len(jobs) == len(FULL_GAME_PAIRS) == len(COMPARABLE_AIS) ** 2
    assert {(j.p0, j.p1) for j in jobs} == set(FULL_GAME_PAIRS)
    for j in jobs:
        assert {"Base", "Resource"} <= {u.type for u in j.scenario.units}
        random_ai = bool({j.p0, j.p1} & set(RANDOM_AI_NAMES))
        draws = random_ai or j.scenario.utt_version == 3 or j.scenario.conflict == 2
        assert (j.seed >= 0) == draws, j.name
    assert len({j.map_path for j in jobs}) == n_maps
    assert make_full_jobs(MAPS_DIR, None, 3) == (jobs, n_maps) and make_full_jobs(MAPS_DIR, None, 4)[0] != jobs


def test_crosscheck_cli_errors_are_one_line(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "experiments", "crosscheck", "--microrts-jar", str(tmp_path / "x.jar")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 1 and "x.jar' is not a readable file" in r.stderr and "Traceback" not in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "experiments", "crosscheck", "--microrts-jar", "j", "--random", "-1"],
        capture_output=True,
        text=True,
        env=dict(os.environ, MICRORTS_JAR=""),
    )
    assert r.returncode == 2 and "must be >= 0" in r.stderr


def test_any_18_games_cover_every_policy_pair_and_table(tmp_path):
    """Without Java: the random scenarios load back from their XML, 18 consecutive games cover the nine policy
    pairs and six tables, exactly the v3 and CANCEL_RANDOM games are seeded, and our side plays them."""
    jobs, n_maps, refused = make_jobs(None, None, 18, 5, tmp_path)
    assert (len(jobs), n_maps, refused) == (18, 0, {})
    assert {(j.p0, j.p1) for j in jobs} == set(POLICY_PAIRS)
    assert {(j.scenario.utt_version, j.scenario.conflict) for j in jobs} == set(TABLES)
    assert all((j.seed >= 0) == (j.scenario.utt_version == 3 or j.scenario.conflict == 2) for j in jobs)
    for j in jobs[:3]:
        lines = list(j.our_trace())
        assert lines[0]["scenario"]["map"] == str(j.map_path) and "rng" not in lines[0]["scenario"]
        assert first_difference(lines, iter(lines)) is None
        assert first_difference(lines, lines[:-1]) == {"line": len(lines), "ours": lines[-1], "java": None}
