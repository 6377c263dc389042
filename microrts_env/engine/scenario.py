"""Scenarios: the initial layout of a MicroRTS game.

A :class:`Scenario` is a plain, validated, immutable record (map size, unit-type table, units in unit-list order,
walls, the players' and units' resources). It can be built from a dict or JSON file, from a MicroRTS XML map
(``PhysicalGameState`` format, plain or run-length terrain, hit points and resources from the file as MicroRTS
does), or from the header line of a reference trace.
Malformed input raises :class:`ScenarioError` naming the problem.
"""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import maps
from . import layout as L
from .utt import check_version, type_id, unit_type_table

if TYPE_CHECKING:
    import numpy as np

CONFLICT_POLICIES = {1: "CANCEL_BOTH", 2: "CANCEL_RANDOM", 3: "CANCEL_ALTERNATING"}
NAMED_SCENARIOS = {
    "walls": "scenarios/walls16.json",
    "walls12": "scenarios/walls12.json",
    "melee8x8": "melee8x8Mixed6.xml",
    "walls_l2": "scenarios/walls_l2.json",
    "heavies_near": "scenarios/heavies_near.json",
    "pens_base_open": "scenarios/pens_base_open.json",
    "pens_units_open": "scenarios/pens_units_open.json",
    "melee12x12": "maps/12x12/melee12x12Mixed12.xml",
    "melee14x12": "maps/melee14x12Mixed18.xml",
    "melee16x16": "maps/16x16/melee16x16Mixed12.xml",
    "melee24x24": "scenarios/melee24x24.json",
}
MELEE_TYPES = ("Light", "Heavy", "Ranged")
"""The unit types of a MicroRTS ``melee*Mixed*`` map, Blue's columns from the front (``x = 2, 1, 0``)."""


class ScenarioError(ValueError):
    """A scenario description is malformed (the message names the problem and where)."""


@dataclass(frozen=True)
class UnitSpec:
    """One unit of a scenario: owner (-1 neutral, 0 Blue, 1 Red), type name, cell, optional hp and id, and the
    resources it carries (a Worker) or holds (a Resource).

    ``hp=None`` means the type's full hit points; ``id=None`` means the position in the unit list.
    """

    player: int
    type: str
    x: int
    y: int
    hp: int | None = None
    id: int | None = None
    resources: int = 0


@dataclass(frozen=True)
class Scenario:
    """A MicroRTS layout. Cell ``(x, y)`` has index ``x + y*width``; ``y`` grows downwards.

    Attributes:
        width, height: board size in cells.
        units: the units in MicroRTS unit-list order (this order breaks every tie in scans and AI decisions).
        walls: wall cells ``(x, y)``.
        utt_version: unit-type table version (1 original, 2 fine-tuned, 3 random damage).
        conflict: move-conflict policy (1 CANCEL_BOTH, 2 CANCEL_RANDOM, 3 CANCEL_ALTERNATING).
        map_file: the MicroRTS map the layout came from, if any (recorded in trace headers).
        resources: the players' resources at the start, ``(player 0, player 1)`` (``Player.resources``).
    """

    width: int
    height: int
    units: tuple[UnitSpec, ...]
    walls: tuple[tuple[int, int], ...] = ()
    utt_version: int = 1
    conflict: int = 1
    map_file: str | None = field(default=None, compare=False)
    resources: tuple[int, int] = (0, 0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "units", tuple(self.units))
        object.__setattr__(self, "resources", tuple(self.resources))
        object.__setattr__(
            self, "walls", tuple(sorted({(int(x), int(y)) for x, y in self.walls}, key=lambda c: (c[1], c[0])))
        )
        self._validate()

    # ---- validation --------------------------------------------------------------------------------------------
    def _validate(self) -> None:
        for name in ("width", "height"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ScenarioError(f"{name} must be a positive integer, got {value!r}")
        try:
            check_version(self.utt_version)
        except ValueError as e:
            raise ScenarioError(str(e)) from None
        if self.conflict not in CONFLICT_POLICIES:
            raise ScenarioError(
                f"unknown move-conflict policy {self.conflict!r}; expected one of "
                f"{sorted(CONFLICT_POLICIES)} ({', '.join(CONFLICT_POLICIES.values())})"
            )
        if len(self.resources) != 2 or not all(_is_count(r) for r in self.resources):
            raise ScenarioError(
                f"resources must be two non-negative integers (player 0, player 1), got {self.resources!r}"
            )
        for x, y in self.walls:
            if not (0 <= x < self.width and 0 <= y < self.height):
                raise ScenarioError(f"wall ({x},{y}) is off the {self.width}x{self.height} map")
        walls = set(self.walls)
        taken: dict[tuple[int, int], int] = {}
        ids: set[int] = set()
        if not self.units:
            raise ScenarioError("a scenario needs at least one unit")
        for i, u in enumerate(self.units):
            where = f"unit {i} ({u.type} at {u.x},{u.y})"
            try:
                t = type_id(u.type)
            except ValueError as e:
                raise ScenarioError(f"{where}: {e}") from None
            for name in ("player", "x", "y"):
                value = getattr(u, name)
                if not isinstance(value, int) or isinstance(value, bool):
                    raise ScenarioError(f"{where}: {name} must be an integer, got {value!r}")
            if t == L.RESOURCE and u.player != -1:
                raise ScenarioError(f"{where}: Resources are neutral (player -1), got player {u.player}")
            if t != L.RESOURCE and u.player not in (0, 1):
                raise ScenarioError(f"{where}: player must be 0 or 1, got {u.player}")
            if not (0 <= u.x < self.width and 0 <= u.y < self.height):
                raise ScenarioError(f"{where} is off the {self.width}x{self.height} map")
            if (u.x, u.y) in walls:
                raise ScenarioError(f"{where} stands on a wall")
            if (u.x, u.y) in taken:
                raise ScenarioError(f"{where} shares its cell with unit {taken[(u.x, u.y)]}")
            taken[(u.x, u.y)] = i
            if u.hp is not None and (not isinstance(u.hp, int) or isinstance(u.hp, bool) or u.hp < 1):
                raise ScenarioError(f"{where}: hp must be a positive integer, got {u.hp!r}")
            if not _is_count(u.resources):
                raise ScenarioError(f"{where}: resources must be a non-negative integer, got {u.resources!r}")
            uid = i if u.id is None else u.id
            if not isinstance(uid, int) or isinstance(uid, bool) or uid in ids:
                raise ScenarioError(f"{where}: id {uid!r} is not a unique integer")
            ids.add(uid)

    # ---- derived ---------------------------------------------------------------------------------------------------
    def unit_ids(self) -> list[int]:
        """Engine ids of the units (the file's ids, or list positions)."""
        return [i if u.id is None else u.id for i, u in enumerate(self.units)]

    def unit_hp(self) -> list[int]:
        """Initial hit points of the units (the given hp, or the type's full hp)."""
        table = unit_type_table(self.utt_version)
        return [int(table[type_id(u.type), L.T_HP]) if u.hp is None else u.hp for u in self.units]

    # ---- constructors ---------------------------------------------------------------------------------------------
    @classmethod
    def default(cls) -> Scenario:
        """The paper scenario (docs/envs.md): 16x16 plain, Blue Heavy (3,3) + Ranged (2,2), 4 Red Lights, a Red Base."""
        return cls.default_layout()

    @classmethod
    def default_layout(
        cls, width: int = 16, height: int = 16, lights: int = 4, base: bool = True, utt_version: int = 1
    ) -> Scenario:
        """The reference-trace layout: Blue Heavy (3,3) and Ranged (2,2); Red Lights at ``x = W-3 - i//4``,
        ``y = H-6 + i%4``; optionally a Red Base at ``(W-2, H-2)`` (docs/trace-format.md, "The default layout")."""
        if lights < 0:
            raise ScenarioError(f"lights must be >= 0, got {lights}")
        units = [UnitSpec(0, "Heavy", 3, 3), UnitSpec(0, "Ranged", 2, 2)]
        units += [UnitSpec(1, "Light", width - 3 - i // 4, height - 6 + i % 4) for i in range(lights)]
        if base:
            units.append(UnitSpec(1, "Base", width - 2, height - 2))
        return cls(width, height, tuple(units), utt_version=utt_version)

    @classmethod
    def melee(cls, width: int, height: int, per_type: int, utt_version: int = 1) -> Scenario:
        """The layout of MicroRTS's ``melee*Mixed*`` maps at any size: ``per_type`` Lights, Heavies and Rangeds a
        side (``3 * per_type`` units), full hit points, no walls. Blue's Lights stand in column ``x = 2``, its
        Heavies in ``x = 1`` and its Rangeds in ``x = 0``, rows ``y = 1 .. per_type``; Red's units are Blue's
        mirrored through the centre (``(W-1-x, H-1-y)``); unit-list order is Blue's Lights, Heavies, Rangeds, then
        Red's, each type by increasing ``y``. ``melee(12, 12, 4)``, ``melee(14, 12, 6)`` and ``melee(16, 16, 4)`` are
        ``maps/12x12/melee12x12Mixed12.xml``, ``maps/melee14x12Mixed18.xml`` and
        ``maps/16x16/melee16x16Mixed12.xml`` unit for unit (only the engine ids differ)."""
        if not isinstance(per_type, int) or isinstance(per_type, bool) or per_type < 1:
            raise ScenarioError(f"per_type must be a positive integer, got {per_type!r}")
        if height < per_type + 2 or width < 6:
            raise ScenarioError(
                f"a melee layout of {per_type} units a type needs width >= 6 and height >= {per_type + 2}, "
                f"got {width}x{height}"
            )
        blue = [(t, 2 - k, y) for k, t in enumerate(MELEE_TYPES) for y in range(1, per_type + 1)]
        units = [UnitSpec(0, t, x, y) for t, x, y in blue]
        red = [(t, width - 1 - x, height - 1 - y) for t, x, y in blue]
        units += [UnitSpec(1, t, x, y) for t, x, y in sorted(red, key=lambda u: (MELEE_TYPES.index(u[0]), u[2]))]
        return cls(width, height, tuple(units), utt_version=utt_version)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Scenario:
        """Build from ``{"width", "height", "units": [{"player", "type", "x", "y", "hp"?, "id"?, "resources"?}],
        "walls"?, "utt_version"?, "conflict"?, "map_file"?, "resources"?}`` (the format of :meth:`to_dict`)."""
        if not isinstance(d, Mapping):
            raise ScenarioError(f"a scenario must be a mapping, got {type(d).__name__}")
        allowed = {"width", "height", "units", "walls", "utt_version", "conflict", "map_file", "resources"}
        _check_keys(d, allowed, {"width", "height", "units"}, "scenario")
        units = d["units"]
        if not isinstance(units, list):
            raise ScenarioError("scenario 'units' must be a list")
        specs = []
        for i, u in enumerate(units):
            if not isinstance(u, Mapping):
                raise ScenarioError(f"unit {i} must be a mapping, got {type(u).__name__}")
            _check_keys(
                u, {"player", "type", "x", "y", "hp", "id", "resources"}, {"player", "type", "x", "y"}, f"unit {i}"
            )
            specs.append(
                UnitSpec(u["player"], u["type"], u["x"], u["y"], u.get("hp"), u.get("id"), u.get("resources", 0))
            )
        return cls(
            d["width"],
            d["height"],
            tuple(specs),
            _walls(d.get("walls", ())),
            d.get("utt_version", 1),
            d.get("conflict", 1),
            d.get("map_file"),
            _resource_pair(d.get("resources", (0, 0)), "scenario 'resources'"),
        )

    @classmethod
    def from_json(cls, path: str | os.PathLike[str]) -> Scenario:
        """Read a scenario JSON file (the :meth:`to_dict` format)."""
        try:
            data = json.loads(Path(path).read_text())
        except json.JSONDecodeError as e:
            raise ScenarioError(f"{path}: not valid JSON ({e})") from None
        return cls.from_dict(data)

    @classmethod
    def from_xml(cls, path: str | os.PathLike[str], utt_version: int = 1) -> Scenario:
        """Read a MicroRTS ``PhysicalGameState`` XML map. Unit hit points and resources, and the players'
        resources, come from the file (as ``Unit.fromXML`` and ``Player.fromXML`` do), so the shipped melee maps give
        4-hp Heavies under every table version."""
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            raise ScenarioError(f"{path}: bad XML ({e})") from None
        if root.tag != "rts.PhysicalGameState":
            raise ScenarioError(f"{path}: root element is <{root.tag}>, expected <rts.PhysicalGameState>")
        width, height = _int_attr(root, "width", path), _int_attr(root, "height", path)
        terrain_el = root.find("terrain")
        if terrain_el is None or terrain_el.text is None:
            raise ScenarioError(f"{path}: missing <terrain>")
        terrain = decode_terrain(terrain_el.text.strip(), width * height, str(path))
        walls = [(i % width, i // width) for i, c in enumerate(terrain) if c == "1"]
        units_el = root.find("units")
        specs = []
        for i, el in enumerate([] if units_el is None else units_el):
            if el.get("type") is None:
                raise ScenarioError(
                    f"{path}: unit {i} <{el.tag}> has no type attribute (an old map format that "
                    f"MicroRTS's Unit.fromXML does not read; write <rts.units.Unit type=...>)"
                )
            specs.append(
                UnitSpec(
                    _int_attr(el, "player", path),
                    el.get("type", "?"),
                    _int_attr(el, "x", path),
                    _int_attr(el, "y", path),
                    _int_attr(el, "hitpoints", path),
                    _int_attr(el, "ID", path),
                    _int_attr(el, "resources", path) if el.get("resources") is not None else 0,
                )
            )
        players = {_int_attr(el, "ID", path): _int_attr(el, "resources", path) for el in root.iter("rts.Player")}
        stock = (players.get(0, 0), players.get(1, 0))
        return cls(width, height, tuple(specs), tuple(walls), utt_version, 1, str(path), stock)

    @classmethod
    def from_trace(cls, path: str | os.PathLike[str]) -> Scenario:
        """Read the scenario from the header line of a reference trace (docs/trace-format.md)."""
        return cls.from_trace_header(read_trace_header(path))

    @classmethod
    def from_trace_header(cls, header: Mapping[str, Any]) -> Scenario:
        """Build from a trace header's ``"scenario"`` object."""
        try:
            specs = tuple(
                UnitSpec(u["p"], u["type"], u["x"], u["y"], u.get("hp"), u.get("id"), u.get("r", 0))
                for u in header["units"]
            )
            return cls(
                header["w"],
                header["h"],
                specs,
                _walls(header.get("walls", ())),
                header.get("utt", 1),
                header.get("conflict", 1),
                header.get("map"),
                _resource_pair(header.get("res", (0, 0)), "trace header 'res'"),
            )
        except (KeyError, TypeError) as e:
            raise ScenarioError(f"malformed trace header: missing or bad field {e}") from None

    @classmethod
    def named(cls, name: str) -> Scenario:
        """A shipped scenario by name (``NAMED_SCENARIOS``): ``default`` (the paper's), ``walls`` (the default
        units with a wall across the middle of the map and a two-cell gap), ``walls12`` (12x12, 6 wall cells,
        Heavy+Ranged vs 3 Lights: reference trace s10), ``melee8x8`` (MicroRTS ``melee8x8Mixed6.xml``, 6 v 6),
        ``heavies_near`` (the default Blue units against 2 Red Heavies near the middle and a Red Base, unit table
        v1: the candidate ``H2-base-near-v1`` chosen by ``python -m experiments scenario-search`` at full scale,
        docs/results/scenario_search), ``walls_l2`` (the ``walls`` map, unit table v2, Red 2 Lights and a Base:
        the small-scale search's pick, not kept at full scale; a scenario where the rush loses), the large battles
        ``melee12x12``, ``melee14x12`` and ``melee16x16`` (MicroRTS's ``melee12x12Mixed12.xml``,
        ``melee14x12Mixed18.xml`` and ``melee16x16Mixed12.xml``: 12, 18 and 12 units a side; their ``map_file`` is the
        packaged map's name) and ``melee24x24`` (``Scenario.melee(24, 24, 8)``: 24 units a side)."""
        if name == "default":
            return cls.default()
        if name not in NAMED_SCENARIOS:
            raise ScenarioError(
                f"unknown scenario name {name!r}; expected a file path or one of "
                f"{', '.join(['default', *NAMED_SCENARIOS])}"
            )
        entry = NAMED_SCENARIOS[name]
        if maps.packaged_map(entry) is not None:
            return cls.load(entry)
        path = resources.files("microrts_env").joinpath("data", *entry.split("/"))
        with resources.as_file(path) as p:
            return cls.load(p)

    @classmethod
    def load(cls, source: Scenario | Mapping[str, Any] | str | os.PathLike[str] | None) -> Scenario:
        """Accept a Scenario, a dict, ``None`` (the default), a shipped scenario's name (:meth:`named`), a packaged
        MicroRTS map's name (``"maps/8x8/basesWorkers8x8.xml"``, :mod:`microrts_env.maps`; its ``map_file`` is that
        name), or a path to a ``.json`` scenario, a ``.xml`` map or a ``.jsonl`` trace. A packaged map's name is
        looked up in the package first, then as a path."""
        if source is None:
            return cls.default()
        if isinstance(source, Scenario):
            return source
        if isinstance(source, Mapping):
            return cls.from_dict(source)
        if isinstance(source, str) and (source == "default" or source in NAMED_SCENARIOS):
            return cls.named(source)
        if isinstance(source, (str, os.PathLike)):
            packaged = maps.packaged_map(source)
            path = Path(source) if packaged is None else packaged
            if not path.is_file():
                raise ScenarioError(
                    f"scenario file not found: {path} (not a file, nor a shipped scenario: "
                    f"{', '.join(['default', *NAMED_SCENARIOS])}, nor a packaged map, named 'maps/...' after the "
                    f"files under {maps.MAPS_DIR}; the file looked for: {path.resolve()})"
                )
            suffix = path.suffix.lower()
            if suffix == ".xml":
                scenario = cls.from_xml(path)
                return scenario if packaged is None else replace(scenario, map_file=os.fspath(source))
            if suffix == ".jsonl":
                return cls.from_trace(path)
            if suffix == ".json":
                return cls.from_json(path)
            raise ScenarioError(f"{path}: unknown scenario file type {suffix!r} (expected .json, .xml or .jsonl)")
        raise ScenarioError(f"cannot make a scenario from {type(source).__name__}")

    # ---- export ------------------------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready form read back by :meth:`from_dict`."""
        units = []
        for u in self.units:
            d: dict[str, Any] = {"player": u.player, "type": u.type, "x": u.x, "y": u.y}
            if u.hp is not None:
                d["hp"] = u.hp
            if u.id is not None:
                d["id"] = u.id
            if u.resources:
                d["resources"] = u.resources
            units.append(d)
        out: dict[str, Any] = {
            "width": self.width,
            "height": self.height,
            "utt_version": self.utt_version,
            "conflict": self.conflict,
            "units": units,
            "walls": [list(w) for w in self.walls],
        }
        if self.map_file is not None:
            out["map_file"] = self.map_file
        if any(self.resources):
            out["resources"] = list(self.resources)
        return out

    def to_xml(self) -> str:
        """The layout as a MicroRTS ``PhysicalGameState`` XML map (plain terrain), read back by :meth:`from_xml` and
        by MicroRTS's ``PhysicalGameState.load``. Every unit's ``ID``, ``hitpoints`` and ``resources`` and the players'
        resources are written."""
        walls = set(self.walls)
        terrain = "".join("1" if (x, y) in walls else "0" for y in range(self.height) for x in range(self.width))
        players = "".join(f'<rts.Player ID="{p}" resources="{r}"></rts.Player>' for p, r in enumerate(self.resources))
        units = "".join(
            f'<rts.units.Unit type="{u.type}" ID="{uid}" player="{u.player}" x="{u.x}" y="{u.y}" '
            f'resources="{u.resources}" hitpoints="{hp}"></rts.units.Unit>'
            for u, uid, hp in zip(self.units, self.unit_ids(), self.unit_hp(), strict=True)
        )
        return (
            f'<rts.PhysicalGameState width="{self.width}" height="{self.height}"><terrain>{terrain}</terrain>'
            f"<players>{players}</players><units>{units}</units></rts.PhysicalGameState>\n"
        )

    def jittered(self, rng: np.random.Generator, radius: int = 2) -> Scenario:
        """The same units, each moved (in unit-list order) to a random free cell within Chebyshev distance
        ``radius`` of its position (its own cell included), drawn from ``rng``; walls and sizes unchanged."""
        if radius < 0:
            raise ScenarioError(f"jitter radius must be >= 0, got {radius}")
        walls = set(self.walls)
        taken = {(u.x, u.y) for u in self.units}
        moved = []
        for u in self.units:
            taken.discard((u.x, u.y))
            options = [
                (x, y)
                for y in range(max(0, u.y - radius), min(self.height, u.y + radius + 1))
                for x in range(max(0, u.x - radius), min(self.width, u.x + radius + 1))
                if (x, y) not in walls and (x, y) not in taken
            ]
            x, y = options[int(rng.integers(len(options)))]  # never empty: the unit's own cell is free
            taken.add((x, y))
            moved.append(replace(u, x=x, y=y))
        return replace(self, units=tuple(moved))

    def with_utt(self, utt_version: int) -> Scenario:
        """The same layout under another unit-type table (given hit points are kept, as MicroRTS does)."""
        return replace(self, utt_version=utt_version)


def read_trace_header(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``"scenario"`` object of a trace file's first line."""
    with open(path) as f:
        first = f.readline()
    try:
        header = json.loads(first)["scenario"]
    except (json.JSONDecodeError, KeyError, TypeError):
        raise ScenarioError(f'{path}: first line is not a trace header {{"scenario": ...}}') from None
    if not isinstance(header, dict):
        raise ScenarioError(f"{path}: trace header 'scenario' must be an object")
    return header


def decode_terrain(text: str, cells: int, where: str = "terrain") -> str:
    """Expand MicroRTS terrain text to one ``'0'``/``'1'`` char per cell. Run-length form (``A`` = 0,
    ``B`` = 1, each optionally followed by a repeat count) is detected by the presence of ``A`` or ``B``."""
    if "A" in text or "B" in text:
        out, i = [], 0
        while i < len(text):
            c = text[i]
            if c not in "AB":
                raise ScenarioError(f"{where}: bad run-length terrain character {c!r} at {i}")
            j = i + 1
            while j < len(text) and text[j].isdigit():
                j += 1
            out.append(("0" if c == "A" else "1") * (int(text[i + 1 : j]) if j > i + 1 else 1))
            i = j
        text = "".join(out)
    if len(text) != cells:
        raise ScenarioError(f"{where}: terrain has {len(text)} cells, expected width*height = {cells}")
    bad = set(text) - {"0", "1"}
    if bad:
        raise ScenarioError(f"{where}: terrain may only contain 0 and 1, found {sorted(bad)}")
    return text


def _check_keys(d: Mapping[str, Any], allowed: set[str], required: set[str], what: str) -> None:
    unknown = set(d) - allowed
    if unknown:
        raise ScenarioError(f"{what}: unknown key(s) {sorted(unknown)}; allowed: {sorted(allowed)}")
    missing = required - set(d)
    if missing:
        raise ScenarioError(f"{what}: missing key(s) {sorted(missing)}")


def _walls(walls: Iterable[Any]) -> tuple[tuple[int, int], ...]:
    out = []
    for w in walls:
        if not (isinstance(w, (list, tuple)) and len(w) == 2 and all(isinstance(c, int) for c in w)):
            raise ScenarioError(f"a wall must be [x, y] with integer coordinates, got {w!r}")
        out.append((w[0], w[1]))
    return tuple(out)


def _is_count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _resource_pair(value: Any, what: str) -> tuple[int, int]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ScenarioError(f"{what} must be [player 0, player 1], got {value!r}")
    return (value[0], value[1])


def _int_attr(el: ET.Element, name: str, path: Any) -> int:
    value = el.get(name)
    try:
        return int(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ScenarioError(f"{path}: <{el.tag}> attribute {name}={value!r} is not an integer") from None
