"""The packaged MicroRTS maps (``microrts_env.maps``): exactly the sdist's maps of at most 32x32 cells, byte for byte
(checked against ``MICRORTS_MAPS``, the sdist's ``maps/``, when it is set), named ``maps/...`` and looked up in the
package before the file system, wherever a scenario is accepted."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import gymnasium
import pytest

import microrts_env
from experiments.commands.crosscheck import make_jobs
from microrts_env import Scenario, ScenarioError
from microrts_env.maps import MAPS_DIR, map_path, packaged_map, packaged_maps
from tests.helpers import DATA, assert_same_trace, command, read_jsonl

DATA_XML = Path(__file__).parents[2] / "microrts_env" / "data"


def _sdist_maps() -> Path:
    """The gym-microrts 0.4.3 sdist's ``maps/`` (``MICRORTS_MAPS``), or skip."""
    maps = os.environ.get("MICRORTS_MAPS")
    if not (maps and Path(maps).is_dir()):
        pytest.skip("needs MICRORTS_MAPS (the maps/ directory of the gym-microrts 0.4.3 sdist)")
    return Path(maps)


def test_the_packaged_maps_are_the_sdists_maps_of_at_most_32x32_cells():
    root = _sdist_maps()
    small = set()
    for path in root.rglob("*.xml"):
        xml = ET.parse(path).getroot()
        if int(xml.get("width", "0")) <= 32 and int(xml.get("height", "0")) <= 32:
            small.add("maps/" + path.relative_to(root).as_posix())
    assert set(packaged_maps()) == small


def test_every_packaged_map_is_byte_for_byte_the_sdists():
    root = _sdist_maps()
    for name in packaged_maps():
        assert map_path(name).read_bytes() == (root / name.removeprefix("maps/")).read_bytes(), name


def test_packaged_maps_lists_the_files_under_their_microrts_names():
    names = packaged_maps()
    assert len(names) == 99 and list(names) == sorted(names)
    assert {"maps/8x8/basesWorkers8x8.xml", "maps/16x16/basesWorkers16x16.xml", "maps/letMeOut.xml"} <= set(names)
    assert {MAPS_DIR / n.removeprefix("maps/") for n in names} == set(MAPS_DIR.rglob("*.xml"))
    assert map_path(Path("maps/16x16/basesWorkers16x16.xml")) == MAPS_DIR / "16x16" / "basesWorkers16x16.xml"
    for path in DATA_XML.glob("*.xml"):  # the named scenarios' copies are the same maps
        assert path.read_bytes() in {map_path(n).read_bytes() for n in names if n.endswith("/" + path.name)}


def test_every_packaged_map_loads_but_the_old_format_one():
    refused = {}
    for name in packaged_maps():
        try:
            scenario = Scenario.load(name)
        except ScenarioError as e:
            refused[name] = str(e)
            continue
        assert scenario.map_file == name and scenario.width <= 32 and scenario.height <= 32
        assert scenario == Scenario.from_xml(map_path(name))
    assert list(refused) == ["maps/melee4x4Mixed2.xml"] and "no type attribute" in refused["maps/melee4x4Mixed2.xml"]


def test_a_map_name_is_the_packaged_map_first_then_a_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    local = tmp_path / "maps" / "8x8" / "basesWorkers8x8.xml"
    local.parent.mkdir(parents=True)
    local.write_text(Scenario.default_layout(8, 8, lights=1).to_xml())
    packaged = Scenario.from_xml(map_path("maps/8x8/basesWorkers8x8.xml"))
    for name in ("maps/8x8/basesWorkers8x8.xml", Path("maps/8x8/basesWorkers8x8.xml")):
        assert Scenario.load(name) == packaged and Scenario.load(name).map_file == "maps/8x8/basesWorkers8x8.xml"
    assert Scenario.load("./maps/8x8/basesWorkers8x8.xml") == Scenario.from_xml(local) != packaged
    assert Scenario.load(local) == Scenario.from_xml(local)
    mine = tmp_path / "maps" / "mine.xml"  # not a packaged name: the file
    mine.write_text(Scenario.default_layout(6, 6, lights=2).to_xml())
    assert packaged_map("maps/mine.xml") is None
    assert Scenario.load("maps/mine.xml") == Scenario.from_xml(mine)
    assert Scenario.load("maps/mine.xml").map_file == "maps/mine.xml"


def test_a_name_that_is_neither_names_both_places(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioError, match=r"scenario file not found: maps/64x64/nowhere\.xml") as e:
        Scenario.load("maps/64x64/nowhere.xml")
    assert str(MAPS_DIR) in str(e.value) and str(tmp_path / "maps" / "64x64" / "nowhere.xml") in str(e.value)
    assert packaged_map("maps/64x64/nowhere.xml") is None
    for name in ("maps/64x64/nowhere.xml", "8x8/basesWorkers8x8.xml", "maps/../utt_v1.json"):
        with pytest.raises(FileNotFoundError, match="not a packaged map"):
            map_path(name)


def test_the_trace_cli_plays_a_packaged_map_as_java_does_by_its_name(tmp_path):
    """Run from a folder without ``maps/``, the trace CLI's game of ``maps/4x4/basesWorkers4x4.xml`` (Workers under
    ``hold`` against ``rush``) is the Java reference trace of that map, header (``"map"``) included."""
    out = tmp_path / "trace.jsonl"
    args = ("maps/4x4/basesWorkers4x4.xml", "--p0", "hold", "--p1", "rush", "--max-cycles", 80, "--out", out)
    done = command("microrts_env.trace", *args, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr
    reference = read_jsonl(DATA / "java_basesWorkers4x4_hold_vs_rush_utt1.jsonl")
    assert_same_trace(read_jsonl(out), reference, "maps/4x4/basesWorkers4x4.xml")


def test_the_envs_take_a_packaged_map_as_scenario():
    name = "maps/8x8/melee8x8Mixed6.xml"
    expected = Scenario.from_xml(map_path(name))
    env = microrts_env.parallel_env(scenario=name)
    env.reset(seed=0)
    assert env.scenario == expected and len(env.agents) == 6
    gym_env = gymnasium.make("MicroRTS/Tactical-v0", scenario=name)
    gym_env.reset(seed=0)
    assert gym_env.unwrapped.episode_spec.scenario == expected


def test_the_crosscheck_plays_the_packaged_maps_as_the_sdists(tmp_path):
    """The packaged maps, ``crosscheck --maps``'s default without ``MICRORTS_MAPS``, give the cross-check the games
    the sdist's maps give, map for map."""
    jobs, n_maps, refused = make_jobs(MAPS_DIR, 5, 0, 7, tmp_path)
    assert n_maps == 5 and list(refused) == ["melee4x4Mixed2.xml"]
    sdist_jobs, _, sdist_refused = make_jobs(_sdist_maps(), 5, 0, 7, tmp_path)
    assert list(sdist_refused) == list(refused)
    assert [(j.name, j.scenario) for j in jobs] == [(j.name, j.scenario) for j in sdist_jobs]
