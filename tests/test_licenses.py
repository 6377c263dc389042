"""The distribution says what it is licensed under: the GPL-3.0 (``GPL-3.0-only``, as MicroRTS) for the whole package,
in pyproject.toml, LICENSE, CITATION.cff and the README, and a NOTICE naming each MicroRTS file it ships, checked
against MicroRTS's own maps."""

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


def test_the_licence_files_exist_and_are_the_licence_the_expression_names():
    assert PROJECT["license"] == "GPL-3.0-only"
    assert PROJECT["license-files"] == ["LICENSE", "NOTICE"]
    gpl = (ROOT / "LICENSE").read_text().split("\n")
    assert gpl[0].strip() == "GNU GENERAL PUBLIC LICENSE" and gpl[1].strip() == "Version 3, 29 June 2007"
    assert not (ROOT / "LICENSE-MicroRTS").exists()  # one licence for all of it: no second licence file
    assert "GPL-3.0-only" in NOTICE and re.search(r"\bMIT\b", NOTICE) is None


def test_the_citation_file_and_the_readme_name_the_same_licence():
    text = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert re.findall(r"^license: (.+)$", text, flags=re.MULTILINE) == [PROJECT["license"]]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert re.findall(r"^License: (\S+) \(\[LICENSE\]\(LICENSE\)\)", readme, flags=re.MULTILINE) == [PROJECT["license"]]
    assert re.search(r"\bMIT\b", readme) is None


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


def test_the_notice_lists_every_packaged_map():
    """NOTICE names each file of ``microrts_env/data/maps/`` (MicroRTS's maps of at most 32x32 cells) and their count;
    tests/microrts_env/test_maps.py checks them byte for byte against the sdist's."""
    packaged = sorted(p.relative_to(ROOT).as_posix() for p in (DATA / "maps").rglob("*.xml"))
    block = NOTICE.split("MicroRTS's maps (GPL-3.0", 1)[1].split("\n\n", 1)[0]
    listed = [line.strip() for line in block.splitlines() if line.startswith("    microrts_env/")]
    assert listed == packaged and f"{len(packaged)} files" in " ".join(block.split())
