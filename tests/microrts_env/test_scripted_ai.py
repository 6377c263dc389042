"""MicroRTS's scripted AIs (``engine.strategies``) and the abstraction layer's economy actions (``engine.economy``;
docs/rules.md, "The abstraction layer's economy actions" and "MicroRTS's scripted AIs"): hand-worked cases of the
quirks that decide games, full games of the real Java engine replayed line for line (``tests/data/fullgame``), and,
with a JDK and a harness that plays full games, fresh Java games."""

from __future__ import annotations

import gzip
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from microrts_env.engine import layout as L
from microrts_env.engine.economy import find_building_position
from microrts_env.engine.game import Game, policy_id
from microrts_env.engine.scenario import Scenario, UnitSpec
from microrts_env.engine.state import GameState
from microrts_env.trace.recorder import record
from tests.helpers import assert_same_trace, needs_java, read_jsonl

FULLGAME = Path(__file__).parents[1] / "data" / "fullgame"
TRACES = sorted(FULLGAME.glob("*.jsonl.gz"))
AIS = ("PassiveAI", *L.POLICY_NAMES[L.P_WORKER_RUSH : L.P_RANGED_DEFENSE + 1])  # the deterministic AIs


def scenario(width: int, height: int, *units: tuple, resources: tuple[int, int] = (0, 0)) -> Scenario:
    """A scenario from ``(player, type, x, y[, hp, id, resources])`` tuples and the players' resources."""
    return Scenario(width, height, tuple(UnitSpec(*u) for u in units), resources=resources)


def decide(game: Game) -> None:
    """One getAction + issueSafe of both players (no time passes)."""
    game.give_orders()


def aa(game: Game, u: int) -> tuple[str | None, ...]:
    """Unit ``u``'s abstract action as (name, target index, base, type name, x, y) (fields that apply)."""
    row = game.state.units[u]
    name = L.AA_NAMES[row[L.U_AA_TYPE]]
    if name in ("Attack", "Harvest"):
        return (name, int(row[L.U_AA_TARGET])) + ((int(row[L.U_AA_BASE]),) if name == "Harvest" else ())
    if name in ("Train", "Build"):
        extra = (int(row[L.U_AA_X]), int(row[L.U_AA_Y])) if name == "Build" else ()
        return (name, L.TYPE_NAMES[row[L.U_AA_UTYPE]]) + extra
    return (name,)


def action(game: Game, u: int) -> tuple[str | None, int]:
    """Unit ``u``'s unit action as (name, param)."""
    row = game.state.units[u]
    return (None if row[L.U_A_TYPE] == L.A_IDLE else L.ACTION_NAMES[row[L.U_A_TYPE]]), int(row[L.U_A_PARAM])


# ---- names -------------------------------------------------------------------------------------------------------


def test_every_ai_is_a_policy_by_its_class_name():
    assert [policy_id(name) for name in L.POLICY_NAMES[: L.P_WORKER_RUSH]] == list(range(6))  # the old codes stay
    assert policy_id("PassiveAI") == L.P_IDLE
    assert [L.POLICY_NAMES[policy_id(n)] for n in AIS[1:]] == list(AIS[1:])
    with pytest.raises(ValueError, match="LightRush"):
        policy_id("lightrush")


# ---- findBuildingPosition ----------------------------------------------------------------------------------------


def _building_position(blockers: list[tuple[int, int]], reserved: int = -1) -> int:
    units = [(0, "Worker", 2, 2)] + [(-1, "Resource", x, y, None, None, 1) for x, y in blockers]
    s = GameState.from_scenario(scenario(5, 5, *units, (1, "Worker", 4, 4)))
    return int(find_building_position(s.arrays, reserved, -1, 2, 2))


def test_find_building_position_scans_rings_top_right_bottom_left():
    """Ring 1 around (2, 2): its top row left to right first, then its right column top to bottom, then ring 2."""
    assert _building_position([]) == 1 + 1 * 5  # (1, 1), the top row's first cell
    assert _building_position([], reserved=6) == 2 + 1 * 5  # (2, 1): (1, 1) was reserved for the Base
    assert _building_position([(1, 1), (2, 1), (3, 1)]) == 3 + 2 * 5  # (3, 2): the right column after (3, 1)
    ring1 = [(x, y) for x in (1, 2, 3) for y in (1, 2, 3) if (x, y) != (2, 2)]
    assert _building_position(ring1) == 0  # (0, 0): ring 2's top row
    # with every cell taken there is no site at all
    full = GameState.from_scenario(
        scenario(
            2, 2, (0, "Worker", 0, 0), (-1, "Resource", 1, 0, None, None, 1), (1, "Worker", 0, 1), (1, "Worker", 1, 1)
        )
    )
    assert find_building_position(full.arrays, -1, -1, 0, 0) == -1


def test_a_build_without_a_free_site_names_the_cell_minus_one_zero():
    """LightRush's Worker must build a Barracks on a full 2x2 board: findBuildingPosition gives -1, and Java's
    ``-1 % w``, ``-1 / w`` make the site (-1, 0); no step leads next to it, so the Worker waits NONE(10)."""
    sc = scenario(
        2,
        2,
        (0, "Base", 0, 0),
        (-1, "Resource", 1, 0, None, None, 10),
        (1, "Worker", 0, 1),
        (0, "Worker", 1, 1),
        resources=(5, 0),
    )
    game = Game(sc, "LightRush", "PassiveAI")
    decide(game)
    assert aa(game, 3) == ("Build", "Barracks", -1, 0)
    assert action(game, 3) == ("wait", L.NONE_DURATION)
    lines = list(record(sc, "LightRush", "PassiveAI", max_cycles=1))
    worker = next(u for u in lines[1]["units"] if u["p"] == 0 and u["type"] == "Worker")
    assert (worker["aa"], worker["build"], worker["bx"], worker["by"]) == ("Build", "Barracks", -1, 0)


def test_a_build_completes_once_any_unit_stands_on_its_site():
    """The enemy Worker steps onto the Barracks site (1, 1) at t=10: the Build is deleted (the site holds a unit),
    and the next getAction gives a new Build at another site."""
    sc = scenario(6, 6, (0, "Worker", 2, 2), (1, "Worker", 1, 2), (0, "Base", 5, 5), resources=(5, 0))
    game = Game(sc, "LightRush", "raw")
    game.set_actions(1, [(1, L.A_MOVE, L.UP, 0, 0)])
    decide(game)
    assert aa(game, 0) == ("Build", "Barracks", 1, 1)
    game.cycle()
    while game.state.time < 10:
        game.set_actions(1, [])
        decide(game)
        game.cycle()
    assert (game.state.units[1, L.U_X], game.state.units[1, L.U_Y]) == (1, 1)
    decide(game)
    assert aa(game, 0) == (None,)
    game.cycle()
    decide(game)
    assert aa(game, 0)[:2] == ("Build", "Barracks") and aa(game, 0)[2:] != (1, 1)


# ---- Train ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "resource, direction",
    [((4, 2), L.RIGHT), ((2, 4), L.DOWN), ((0, 0), L.UP)],  # (0, 0): up and left tie at 3, up is first
)
def test_train_produces_towards_the_best_score(resource, direction):
    """A Worker is trained towards the free neighbour closest to a Resource (Train.score), the first of up, right,
    down, left on ties."""
    sc = scenario(
        5, 5, (0, "Base", 2, 2), (-1, "Resource", *resource, None, None, 5), (1, "Worker", 4, 4), resources=(1, 0)
    )
    game = Game(sc, "WorkerRush", "PassiveAI")
    decide(game)
    assert action(game, 0) == ("produce", direction)
    assert aa(game, 0) == ("Train", "Worker")


def test_train_of_a_fighter_faces_the_closest_enemy():
    sc = scenario(5, 5, (0, "Barracks", 2, 2), (1, "Worker", 0, 2), resources=(2, 0))
    game = Game(sc, "LightRush", "PassiveAI")
    decide(game)
    assert action(game, 0) == ("produce", L.LEFT)


def test_two_trains_for_the_cost_of_one_keep_the_first_and_lose_the_other():
    """Both idle Barracks get Train(Light) (3 >= 2 each); the second PRODUCE would reserve 4 > 3, so the composition
    drops it: that Barracks waits NONE(10) and its Train, completed, is deleted by the next getAction."""
    sc = scenario(5, 5, (0, "Barracks", 1, 1), (0, "Barracks", 3, 3), (1, "Worker", 4, 0), resources=(3, 0))
    game = Game(sc, "LightRush", "PassiveAI")
    decide(game)
    assert action(game, 0)[0] == "produce"
    assert action(game, 1) == ("wait", L.NONE_DURATION)
    game.cycle()
    decide(game)
    assert aa(game, 0) == (None,) and aa(game, 1) == (None,)


# ---- fighters -------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "enemy, base, attacks",
    [((3, 0), (0, 7), True), ((4, 0), (0, 7), False), ((7, 7), (0, 1), True)],
)
def test_defense_attacks_within_half_the_height(enemy, base, attacks):
    """LightDefense's Light attacks only an enemy closer than height / 2 = 4, or when its Base is that close;
    otherwise ``attack(u, null)`` leaves it without an abstract action."""
    sc = scenario(8, 8, (0, "Light", 0, 0), (0, "Base", *base), (1, "Worker", *enemy))
    game = Game(sc, "LightDefense", "PassiveAI")
    decide(game)
    assert aa(game, 0) == (("Attack", 2) if attacks else (None,))


def test_worker_rush_retargets_busy_workers():
    """WorkerRush sends every Worker but the harvester to the closest enemy each cycle, busy or not: at t=8 the
    Light has stepped closer while the Worker is still moving (until t=10), and the Worker's Attack now targets it."""
    sc = scenario(
        12,
        3,
        (0, "Base", 0, 0),
        (0, "Worker", 1, 0),
        (0, "Worker", 0, 2),
        (-1, "Resource", 3, 0, None, None, 5),
        (1, "Worker", 7, 2),
        (1, "Light", 6, 1),
    )
    game = Game(sc, "WorkerRush", "raw")
    game.set_actions(1, [(5, L.A_MOVE, L.LEFT, 0, 0)])
    decide(game)
    assert aa(game, 1) == ("Harvest", 3, 0)
    assert aa(game, 2) == ("Attack", 4)  # 7 = 7: the first in unit-list order
    game.cycle()
    while game.state.time < 8:
        game.set_actions(1, [])
        decide(game)
        game.cycle()
    decide(game)
    assert action(game, 2)[0] == "move"
    assert aa(game, 2) == ("Attack", 5)


# ---- whole games ----------------------------------------------------------------------------------------------


def _trace(path: Path) -> list[dict]:
    with gzip.open(path, "rt") as f:
        return [json.loads(line) for line in f if line.strip()]


def _replay(ref: list[dict]) -> list[dict]:
    h = ref[0]["scenario"]
    seed = None if h.get("seed", -1) == -1 else h["seed"]
    sc = Scenario.from_trace_header(ref[0]["scenario"])
    return list(record(sc, h["p0"], h["p1"], h["max_cycles"], seed, h["pf"], "java" if seed is not None else "fast"))


@pytest.mark.parametrize("path", TRACES, ids=lambda p: p.name.removesuffix(".jsonl.gz"))
def test_java_full_games_replay_line_for_line(path):
    """Full games of the real engine (gym-microrts 0.4.3's jar, the full-game harness) reproduce cycle for cycle."""
    ref = _trace(path)
    assert_same_trace(_replay(ref), ref, path.name)


def test_the_trace_cli_replays_a_java_full_game_from_its_header(tmp_path):
    """``python -m microrts_env.trace REF.jsonl`` plays a full game's AIs, map, table and cap from the header of a
    Java trace and writes the same file."""
    path = next(p for p in TRACES if p.name.startswith("basesWorkers16x16_v1_c1_LightRush_WorkerRush"))
    ref = tmp_path / "ref.jsonl"
    ref.write_bytes(gzip.decompress(path.read_bytes()))
    out = tmp_path / "ours.jsonl"
    subprocess.run([sys.executable, "-m", "microrts_env.trace", str(ref), "--out", str(out)], check=True)
    assert_same_trace(read_jsonl(out), read_jsonl(ref), path.name)


@pytest.mark.parametrize("path", TRACES, ids=lambda p: p.name.removesuffix(".jsonl.gz"))
def test_the_compiled_loop_skips_quiet_cycles_without_changing_the_game(path):
    """``Game.run`` (which jumps over quiet stretches) ends where the cycle-by-cycle recorder ends."""
    ref = _trace(path)
    h = ref[0]["scenario"]
    game = Game(Scenario.from_trace_header(ref[0]["scenario"]), h["p0"], h["p1"], h["max_cycles"]).run()
    summary = ref[-1]
    assert (game.state.time, game.over, game.winner()) == (summary["cycles"], summary["gameover"], summary["winner"])
    assert game.state.tally(L.G_RES) == summary["res"] and game.state.tally(L.G_PRODUCED) == summary["produced"]


def test_the_reference_games_cover_every_ai():
    named = {n for p in TRACES for n in p.name.removesuffix(".jsonl.gz").split("_")}
    assert set(AIS) <= named


# ---- fresh games of the Java engine ------------------------------------------------------------------------------

HARNESS = Path(__file__).parents[2] / "experiments" / "java" / "MicroRTSTrace.java"


@needs_java
def test_fresh_java_full_games_replay_line_for_line(tmp_path):
    """A few full games of the AIs on the shipped maps, played now in the Java engine by the harness (when it plays
    MicroRTS's AIs) and in this engine, compared line for line."""
    maps = os.environ.get("MICRORTS_MAPS")
    if "ai.abstraction.Harvest" not in HARNESS.read_text() or not maps:  # the full-game harness
        pytest.skip("the harness does not play MicroRTS's AIs, or MICRORTS_MAPS is not set")
    jar = os.environ["MICRORTS_JAR"]
    subprocess.run(["javac", "-cp", jar, "-d", str(tmp_path), str(HARNESS)], check=True)
    games = [
        ("8x8/basesWorkers8x8.xml", "LightRush", "WorkerRush"),
        ("8x8/basesWorkers8x8.xml", "WorkerDefense", "HeavyRush"),
    ]
    games.append(("16x16/basesWorkers16x16.xml", "RangedDefense", "LightDefense"))
    for k, (m, p0, p1) in enumerate(games):
        out = tmp_path / f"{k}.jsonl"
        args = ["--utt", "1", "--conflict", "1", "--p0", p0, "--p1", p1, "--pf", "astar", "--max-cycles", "3000"]
        args += ["--seed", "-1", "--map-name", f"maps/{m}", "--out", str(out)]
        subprocess.run(
            ["java", "-cp", os.pathsep.join([jar, str(tmp_path)]), "MicroRTSTrace", f"{maps}/{m}", *args], check=True
        )
        ref = [json.loads(line) for line in out.read_text().splitlines() if line.strip()]
        assert_same_trace(_replay(ref), ref, f"{m} {p0} {p1}")
