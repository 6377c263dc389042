"""The Java harness's full games (``experiments/java/MicroRTSTrace.java``; docs/trace-format.md, "Full games"):
games of MicroRTS's own AIs in the real engine write traces whose economy lines agree with themselves (the new
units' ids and cells, their producers' orders, the summary's counts), one JVM playing several games gives each the
same ids (``Unit.next_ID`` reset), and a seeded game of the random AIs is the same game every time. Needs a JDK and
``MICRORTS_JAR``."""

from __future__ import annotations

import itertools
import json
import os
import subprocess
from pathlib import Path
from typing import Any

from experiments.commands.crosscheck import compile_harness
from tests.helpers import needs_java

# MicroRTS's maps/8x8/basesWorkers8x8.xml: ids 4-9, 5 resources each, 20 in each Resource
BASES_WORKERS_8X8 = """<rts.PhysicalGameState width="8" height="8">
  <terrain>{}</terrain>
  <players><rts.Player ID="0" resources="5"></rts.Player><rts.Player ID="1" resources="5"></rts.Player></players>
  <units>
    <rts.units.Unit type="Resource" ID="4" player="-1" x="0" y="0" resources="20" hitpoints="1"></rts.units.Unit>
    <rts.units.Unit type="Resource" ID="5" player="-1" x="7" y="7" resources="20" hitpoints="1"></rts.units.Unit>
    <rts.units.Unit type="Base" ID="6" player="0" x="2" y="1" resources="0" hitpoints="10"></rts.units.Unit>
    <rts.units.Unit type="Base" ID="7" player="1" x="5" y="6" resources="0" hitpoints="10"></rts.units.Unit>
    <rts.units.Unit type="Worker" ID="8" player="0" x="1" y="1" resources="0" hitpoints="1"></rts.units.Unit>
    <rts.units.Unit type="Worker" ID="9" player="1" x="6" y="6" resources="0" hitpoints="1"></rts.units.Unit>
  </units>
</rts.PhysicalGameState>""".format("0" * 64)


def play(tmp_path: Path, games: list[list[str]]) -> list[list[dict[str, Any]]]:
    """The traces of ``games`` (harness options after the map), all played by one JVM on basesWorkers8x8."""
    jar = os.environ["MICRORTS_JAR"]
    compile_harness(jar, tmp_path)
    xml = tmp_path / "basesWorkers8x8.xml"
    xml.write_text(BASES_WORKERS_8X8)
    outs = [tmp_path / f"game_{i}.jsonl" for i in range(len(games))]
    batch = tmp_path / "jobs.txt"
    batch.write_text(
        "".join("\t".join([str(xml), *g, "--out", str(o)]) + "\n" for g, o in zip(games, outs, strict=True))
    )
    subprocess.run(
        ["java", "-cp", os.pathsep.join([jar, str(tmp_path)]), "MicroRTSTrace", "--batch", str(batch)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        check=True,
        timeout=600,
    )
    return [[json.loads(line) for line in o.read_text().splitlines()] for o in outs]


def check_economy(trace: list[dict[str, Any]]) -> None:
    """The produce events, the unit lists, the orders and the summary of a full-game trace agree."""
    head, *lines, summary = trace
    assert head["scenario"]["economy"] is True and head["scenario"]["res"] == [5, 5]
    assert [u["r"] for u in head["scenario"]["units"]] == [20, 20, 0, 0, 0, 0]
    next_id, produced = 10, [0, 0]
    for before, line in itertools.pairwise(lines):
        units = {u["id"]: u for u in line["units"]}
        owners = {u["id"]: u for u in before["units"]}
        new = [e for e in line["events"] if e["ev"] == "produce"]
        assert [e["unit"] for e in new] == list(range(next_id, next_id + len(new)))
        assert set(units) - set(owners) == {e["unit"] for e in new}
        kinds = [e["ev"] for e in line["events"]]
        assert kinds == sorted(kinds, key=["attack", "produce", "move"].index)
        for e in new:
            made, by = units[e["unit"]], owners[e["by"]]
            assert (made["type"], [made["x"], made["y"]], made["r"]) == (e["type"], e["at"], 0)
            assert (by["act"], by["ptype"], by["end"]) == ("produce", e["type"], line["t"])
            produced[by["p"]] += 1
        next_id += len(new)
    assert summary["produced"] == produced and summary["res"] == lines[-1]["res"]
    assert summary["units_alive"] == [sum(u["p"] == p for u in lines[-1]["units"]) for p in (0, 1)]
    if summary["friendly_fire_hits"] == [0, 0]:
        assert summary["damage_dealt"] == summary["damage_taken"][::-1]


@needs_java
def test_full_games_of_microrts_ais_write_consistent_traces(tmp_path):
    games = [["--p0", "LightRush", "--p1", "WorkerRush"], ["--p0", "WorkerRush", "--p1", "HeavyDefense"]]
    first, second, again = play(tmp_path, [*games, games[0]])
    assert first == again  # the third game of the JVM has the first's ids: Unit.next_ID starts at 0 each game
    for trace in (first, second):
        check_economy(trace)
        assert trace[-1]["gameover"] and sum(trace[-1]["produced"]) > 0
    kinds = {u.get("aa") for line in first[1:-2] for u in line["units"]}
    assert {"Harvest", "Train", "Build", "Attack"} <= kinds


@needs_java
def test_a_seeded_game_of_the_random_ais_is_the_same_every_time(tmp_path):
    game = ["--p0", "RandomBiasedSingleUnitAI", "--p1", "RandomBiasedAI", "--max-cycles", "400", "--seed"]
    a, b, c = play(tmp_path, [[*game, "3"], [*game, "3"], [*game, "4"]])
    assert a == b != c
    check_economy(a)
