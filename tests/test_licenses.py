"""The distribution says what it is licensed under: the project's MIT licence, MicroRTS's GPL-3.0 for the MicroRTS
files it ships, and a NOTICE naming each of those files, checked against MicroRTS's own maps."""

from __future__ import annotations

import os
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
DATA = ROOT / "microrts_env" / "data"
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
NOTICE = (ROOT / "NOTICE").read_text()


def test_the_licence_files_exist_and_are_the_licences_the_expression_names():
    assert PROJECT["license"] == "MIT AND GPL-3.0-only"
    assert PROJECT["license-files"] == ["LICENSE", "LICENSE-MicroRTS", "NOTICE"]
    assert (ROOT / "LICENSE").read_text().startswith("MIT License\n")
    gpl = (ROOT / "LICENSE-MicroRTS").read_text().split("\n")
    assert gpl[0].strip() == "GNU GENERAL PUBLIC LICENSE" and gpl[1].strip() == "Version 3, 29 June 2007"


def test_the_citation_file_names_the_same_licences():
    text = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    block = re.search(r"^license:\n((?:  - .+\n)+)", text, flags=re.MULTILINE)
    assert block is not None
    assert " AND ".join(line.removeprefix("  - ") for line in block.group(1).splitlines()) == PROJECT["license"]


def test_every_microrts_file_shipped_is_named_in_the_notice():
    microrts_files = sorted(DATA.glob("*.xml")) + sorted(DATA.glob("utt_v*.json"))
    assert len(microrts_files) == 7
    for path in microrts_files:
        assert f"microrts_env/data/{path.name}\n" in NOTICE, f"NOTICE does not name {path.name}"


def _microrts_maps() -> Path:
    maps = os.environ.get("MICRORTS_MAPS")
    if maps and Path(maps).is_dir():
        return Path(maps)
    shared = ROOT.parent / "shared" / "microrts" / "maps"
    if shared.is_dir():
        return shared
    pytest.skip("MicroRTS's maps/ directory is not here (set MICRORTS_MAPS)")


def test_the_maps_the_notice_calls_unchanged_are_microrts_maps_byte_for_byte():
    originals = {p.name: p.read_bytes() for p in _microrts_maps().rglob("*.xml")}
    listed = NOTICE.split("Files from MicroRTS, unchanged:\n", 1)[1].split("Files holding", 1)[0].split()
    assert sorted(listed) == sorted(f"microrts_env/data/{p.name}" for p in DATA.glob("*.xml"))
    for entry in listed:
        name = Path(entry).name
        assert name in originals, f"{name} is not one of MicroRTS's maps"
        assert (ROOT / entry).read_bytes() == originals[name], f"{name} differs from MicroRTS's"
