"""One version everywhere: pyproject.toml's, reported by both packages, the CLI and the changelog."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import bt_gp
import microrts_env
from microrts_env._version import UNKNOWN, distribution_version

ROOT = Path(__file__).parents[1]
VERSION = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]


def test_packages_report_the_pyproject_version():
    assert microrts_env.__version__ == VERSION
    assert bt_gp.__version__ == VERSION


def test_cli_reports_the_version():
    for flag in ("--version", "-V"):
        out = subprocess.run(
            [sys.executable, "-m", "experiments", flag], capture_output=True, text=True, check=True, cwd=ROOT
        ).stdout
        assert out == f"microrts-bt-gp {VERSION}\n"


def test_changelog_newest_version_entry_is_the_version():
    """The newest versioned entry is pyproject.toml's version; an ``[Unreleased]`` entry above it may collect what the
    next release will say (Keep a Changelog)."""
    headings = re.findall(r"^## \[([^\]]+)\]", (ROOT / "CHANGELOG.md").read_text(), flags=re.MULTILINE)
    versions = headings[1:] if headings[:1] == ["Unreleased"] else headings
    assert versions and versions[0] == VERSION


def test_citation_file_gives_the_version():
    versions = re.findall(r"^version: (\S+)$", (ROOT / "CITATION.cff").read_text(encoding="utf-8"), flags=re.MULTILINE)
    assert versions == [VERSION]


def _package(tmp_path: Path, pyproject: str | None) -> Path:
    package = tmp_path / "microrts_env"
    package.mkdir()
    if pyproject is not None:
        (tmp_path / "pyproject.toml").write_text(pyproject)
    return package


def test_a_checkout_reads_its_own_pyproject(tmp_path):
    package = _package(tmp_path, '[project]\nname = "microrts-bt-gp"\nversion = "9.8.7"\n')
    assert distribution_version(package) == "9.8.7"


def test_without_a_checkout_the_installed_metadata_counts(tmp_path, monkeypatch):
    monkeypatch.setattr(metadata, "version", lambda name: {"microrts-bt-gp": "1.2.3"}[name])
    assert distribution_version(_package(tmp_path, None)) == "1.2.3"
    # another project's pyproject.toml above the package, or a broken one, is not this distribution's
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "other"\nversion = "5.0"\n')
    assert distribution_version(tmp_path / "microrts_env") == "1.2.3"
    (tmp_path / "pyproject.toml").write_text("not toml [")
    assert distribution_version(tmp_path / "microrts_env") == "1.2.3"


def test_neither_gives_an_explicit_unknown(tmp_path, monkeypatch):
    def missing(name: str) -> str:
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(metadata, "version", missing)
    assert distribution_version(_package(tmp_path, None)) == UNKNOWN == "0+unknown"
