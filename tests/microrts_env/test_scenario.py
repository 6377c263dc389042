"""Scenario construction from dicts, JSON, MicroRTS XML maps and trace headers; clear errors for bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from microrts_env import Scenario, ScenarioError
from microrts_env.engine.scenario import decode_terrain
from tests.helpers import TRACES

MAPS = Path(__file__).parents[2] / "microrts_env" / "data"


def test_default_is_the_design_scenario():
    s = Scenario.default()
    assert (s.width, s.height, s.utt_version, s.walls) == (16, 16, 1, ())
    assert [(u.player, u.type, u.x, u.y) for u in s.units] == [
        (0, "Heavy", 3, 3),
        (0, "Ranged", 2, 2),
        (1, "Light", 13, 10),
        (1, "Light", 13, 11),
        (1, "Light", 13, 12),
        (1, "Light", 13, 13),
        (1, "Base", 14, 14),
    ]
    assert s.unit_hp() == [4, 1, 4, 4, 4, 4, 10]
    t = Scenario.from_trace(next(p for p in TRACES if p.name.startswith("s0_paper_default_utt1")))
    assert [(u.player, u.type, u.x, u.y) for u in t.units] == [(u.player, u.type, u.x, u.y) for u in s.units]
    assert (t.unit_hp(), t.unit_ids(), t.walls) == (s.unit_hp(), s.unit_ids(), s.walls)


def test_dict_and_json_round_trip(tmp_path):
    s = Scenario.from_trace(next(p for p in TRACES if p.name.startswith("s10")))
    assert Scenario.from_dict(s.to_dict()) == s
    path = tmp_path / "s.json"
    path.write_text(json.dumps(s.to_dict()))
    assert Scenario.from_json(path) == s == Scenario.load(path)


def test_xml_map_keeps_file_hit_points_and_ids():
    s = Scenario.from_xml(MAPS / "melee8x8Mixed6.xml", utt_version=2)
    heavy = [u for u in s.units if u.type == "Heavy"]
    assert heavy and all(u.hp == 4 for u in heavy)  # the v1 value stored in the file, even under v2
    assert s.unit_ids()[:2] == [52, 53]


def test_xml_map_with_walls_and_resources():
    s = Scenario.from_xml(MAPS / "letMeOut.xml")
    assert (s.width, s.height, len(s.walls)) == (16, 8, 14)
    assert any(u.type == "Resource" and u.player == -1 for u in s.units)


def test_run_length_terrain():
    assert decode_terrain("A6B4A10", 20) == "00000011110000000000"
    assert decode_terrain("AB2A", 4) == "0110"


def test_xml_run_length_terrain(tmp_path):
    p = tmp_path / "m.xml"
    p.write_text(
        '<rts.PhysicalGameState width="3" height="2"><terrain>A2BA3</terrain><players/>'
        '<units><rts.units.Unit type="Light" ID="5" player="0" x="0" y="0" resources="0" hitpoints="3"/>'
        "</units></rts.PhysicalGameState>"
    )
    s = Scenario.from_xml(p)
    assert s.walls == ((2, 0),) and s.units[0].hp == 3 and s.unit_ids() == [5]


def test_xml_round_trip_is_read_by_both_loaders(tmp_path):
    """``to_xml`` writes MicroRTS's map format (the cross-check feeds it to ``PhysicalGameState.load``)."""
    for s in (
        Scenario.from_trace(next(p for p in TRACES if p.name.startswith("s10"))),
        Scenario.from_xml(MAPS / "letMeOut.xml", utt_version=2),
    ):
        path = tmp_path / "m.xml"
        path.write_text(s.to_xml())
        back = Scenario.from_xml(path, utt_version=s.utt_version)
        assert (back.units, back.walls, back.width, back.height) == (s.units, s.walls, s.width, s.height)
    default = Scenario.default()
    path.write_text(default.to_xml())
    back = Scenario.from_xml(path)
    assert (back.unit_ids(), back.unit_hp()) == (default.unit_ids(), default.unit_hp())


def test_old_map_format_is_refused_with_the_reason(tmp_path):
    p = tmp_path / "old.xml"
    p.write_text(
        '<rts.PhysicalGameState width="2" height="1"><terrain>00</terrain><players/><units>'
        '<rts.units.Light ID="0" player="0" x="0" y="0" resources="0" hitpoints="4"/></units>'
        "</rts.PhysicalGameState>"
    )
    with pytest.raises(ScenarioError, match=r"unit 0 <rts.units.Light> has no type attribute \(an old map format"):
        Scenario.from_xml(p)


def _bad(units=None, **kw):
    d = {"width": 4, "height": 4, "units": units or [{"player": 0, "type": "Light", "x": 0, "y": 0}]}
    d.update(kw)
    return d


@pytest.mark.parametrize(
    "d,message",
    [
        (_bad([{"player": 0, "type": "Tank", "x": 0, "y": 0}]), "unknown unit type 'Tank'"),
        (
            _bad([{"player": 0, "type": "Light", "x": 1, "y": 1}, {"player": 1, "type": "Light", "x": 1, "y": 1}]),
            "shares its cell with unit 0",
        ),
        (_bad(walls=[[0, 0]]), "stands on a wall"),
        (_bad([{"player": 0, "type": "Light", "x": 4, "y": 0}]), "off the 4x4 map"),
        (_bad(walls=[[9, 9]]), "wall (9,9) is off"),
        (_bad(colour="red"), "unknown key(s) ['colour']"),
        (_bad([{"player": 0, "type": "Light", "x": 0}]), "missing key(s) ['y']"),
        (_bad([{"player": 2, "type": "Light", "x": 0, "y": 0}]), "player must be 0 or 1"),
        (_bad([{"player": 0, "type": "Resource", "x": 0, "y": 0}]), "Resources are neutral"),
        (_bad([{"player": 0, "type": "Light", "x": 0, "y": 0, "hp": 0}]), "hp must be a positive integer"),
        (_bad(width=0), "width must be a positive integer"),
        (_bad(utt_version=4), "unknown unit-type table version 4"),
        (_bad(conflict=9), "unknown move-conflict policy 9"),
        ({"width": 4, "height": 4, "units": []}, "at least one unit"),
    ],
)
def test_malformed_scenarios_are_rejected_with_a_clear_message(d, message):
    with pytest.raises(ScenarioError) as e:
        Scenario.from_dict(d)
    assert message in str(e.value)


@pytest.mark.parametrize(
    "text,message",
    [
        (
            "<rts.PhysicalGameState width='2' height='2'><terrain>000</terrain></rts.PhysicalGameState>",
            "terrain has 3 cells, expected width*height = 4",
        ),
        (
            "<rts.PhysicalGameState width='2' height='2'><terrain>0002</terrain></rts.PhysicalGameState>",
            "terrain may only contain 0 and 1",
        ),
        ("<rts.PhysicalGameState width='2' height='2'><terrain>0000</terrain>", "bad XML"),
        ("<map/>", "expected <rts.PhysicalGameState>"),
        ("<rts.PhysicalGameState width='two' height='2'/>", "width='two' is not an integer"),
        ("<rts.PhysicalGameState width='2' height='2'/>", "missing <terrain>"),
    ],
)
def test_malformed_xml_is_rejected(tmp_path, text, message):
    p = tmp_path / "bad.xml"
    p.write_text(text)
    with pytest.raises(ScenarioError) as e:
        Scenario.from_xml(p)
    assert message in str(e.value)


def test_load_dispatches_and_rejects_unknown_sources(tmp_path):
    assert Scenario.load(None) == Scenario.default()
    assert Scenario.load(MAPS / "melee4x4light2.xml").width == 4
    with pytest.raises(ScenarioError, match="not found"):
        Scenario.load(tmp_path / "nope.json")
    (tmp_path / "x.txt").write_text("")
    with pytest.raises(ScenarioError, match="unknown scenario file type"):
        Scenario.load(tmp_path / "x.txt")
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"t": 0}\n')
    with pytest.raises(ScenarioError, match="not a trace header"):
        Scenario.load(bad)
