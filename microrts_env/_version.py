"""The version of the ``microrts-bt-gp`` distribution, whose single source is ``[project] version`` in
``pyproject.toml``.

Imported from a source checkout (the directory above the package holds this distribution's ``pyproject.toml``), the
version is read from that file, so it is the checked-out source's even when the environment holds an older
(editable) install. Installed from a wheel or an sdist, it is the installed distribution's metadata
(``importlib.metadata``). Neither (the package copied somewhere on its own): ``"0+unknown"``.
"""

from __future__ import annotations

import tomllib
from importlib import metadata
from pathlib import Path

DISTRIBUTION = "microrts-bt-gp"
UNKNOWN = "0+unknown"


def distribution_version(package_dir: Path | None = None) -> str:
    """The version of the source in ``package_dir`` (a package of the distribution, default this one; see the module
    docstring for where the version comes from)."""
    pyproject = (package_dir or Path(__file__).resolve().parent).parent / "pyproject.toml"
    try:
        project = tomllib.loads(pyproject.read_text(encoding="utf-8")).get("project", {})
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError):
        project = {}
    if project.get("name") == DISTRIBUTION and isinstance(project.get("version"), str):
        return project["version"]
    try:
        return metadata.version(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return UNKNOWN


__version__ = distribution_version()
