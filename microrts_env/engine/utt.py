"""MicroRTS unit-type tables (``UnitTypeTable`` versions 1, 2 and 3) as packed arrays.

The tables are the JSON printed from the real Java classes (docs/rules.md, "The tables"), shipped in ``data/``.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources

import numpy as np

from . import layout as L

VERSIONS = (1, 2, 3)

_COLUMNS = {
    L.T_HP: "hp",
    L.T_MIN_DMG: "minDamage",
    L.T_MAX_DMG: "maxDamage",
    L.T_RANGE: "attackRange",
    L.T_MOVE_TIME: "moveTime",
    L.T_ATTACK_TIME: "attackTime",
    L.T_SIGHT: "sightRadius",
    L.T_CAN_MOVE: "canMove",
    L.T_CAN_ATTACK: "canAttack",
    L.T_CAN_HARVEST: "canHarvest",
    L.T_IS_RESOURCE: "isResource",
    L.T_IS_STOCKPILE: "isStockpile",
    L.T_COST: "cost",
    L.T_PRODUCE_TIME: "produceTime",
    L.T_HARVEST_TIME: "harvestTime",
    L.T_RETURN_TIME: "returnTime",
    L.T_HARVEST_AMOUNT: "harvestAmount",
}


def check_version(version: int) -> int:
    """Return ``version`` if it names a unit-type table, else raise ``ValueError``."""
    if version not in VERSIONS:
        raise ValueError(f"unknown unit-type table version {version!r}; expected one of {VERSIONS}")
    return int(version)


@cache
def _table(version: int) -> np.ndarray:
    text = resources.files("microrts_env").joinpath(f"data/utt_v{version}.json").read_text()
    types = json.loads(text)["unitTypes"]
    table = np.zeros((L.N_TYPES, L.T_FIELDS), dtype=np.int32)
    for t in types:
        if t["name"] != L.TYPE_NAMES[t["ID"]]:
            raise ValueError(f"utt_v{version}.json: type {t['ID']} is {t['name']}, expected {L.TYPE_NAMES[t['ID']]}")
        for col, key in _COLUMNS.items():
            table[t["ID"], col] = int(t[key])
        produced = [L.TYPE_NAMES.index(name) for name in t["produces"]]
        if produced != sorted(produced):
            raise ValueError(f"utt_v{version}.json: {t['name']} produces {t['produces']}, not in type-id order")
        table[t["ID"], L.T_PRODUCES] = sum(1 << p for p in produced)
    table.setflags(write=False)
    return table


def unit_type_table(version: int) -> np.ndarray:
    """The table of ``version`` as a read-only int32 array ``[type id, T_* column]``."""
    return _table(check_version(version))


def type_id(name: str) -> int:
    """The MicroRTS type id of a unit-type name (``"Light"`` -> 4); ``ValueError`` names unknown types."""
    try:
        return L.TYPE_NAMES.index(name)
    except ValueError:
        raise ValueError(f"unknown unit type {name!r}; expected one of {', '.join(L.TYPE_NAMES)}") from None
