"""MicroRTS's maps, packaged: every map of the ``maps/`` directory of the gym-microrts 0.4.3 sdist of at most 32x32
cells, byte for byte, under its path in that directory (``NOTICE`` lists them).

A packaged map is named as MicroRTS and gym-microrts name it, by its path relative to MicroRTS's root:
``"maps/16x16/basesWorkers16x16.xml"`` (always with ``maps/`` and ``/`` separators). :meth:`Scenario.load
<microrts_env.engine.scenario.Scenario.load>`, and so every ``scenario`` argument and option of the envs and CLIs,
takes such a name as the packaged map first and only then as a file path (docs/envs.md, "MicroRTS's maps").

Example::

    from microrts_env.maps import map_path, packaged_maps

    assert "maps/8x8/basesWorkers8x8.xml" in packaged_maps()
    xml = map_path("maps/8x8/basesWorkers8x8.xml").read_text()
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

__all__ = ["MAPS_DIR", "map_path", "packaged_map", "packaged_maps"]

MAPS_DIR = Path(__file__).resolve().parent / "data" / "maps"
"""The installed folder of the packaged maps: the map ``maps/X`` is the file ``MAPS_DIR / X``."""
_PREFIX = "maps/"


@functools.cache
def packaged_maps() -> tuple[str, ...]:
    """The names of the packaged maps, sorted: ``("maps/10x10/basesTwoWorkers10x10.xml", ...)``."""
    return tuple(sorted(_PREFIX + p.relative_to(MAPS_DIR).as_posix() for p in MAPS_DIR.rglob("*.xml")))


def packaged_map(name: str | os.PathLike[str]) -> Path | None:
    """The file of the packaged map ``name`` (``"maps/8x8/basesWorkers8x8.xml"``, a string or a relative path),
    or ``None`` if ``name`` names no packaged map. Only that exact form names one: ``"./maps/..."`` or an absolute
    path is a file path."""
    key = os.fspath(name).replace(os.sep, "/")
    return MAPS_DIR / key.removeprefix(_PREFIX) if key in packaged_maps() else None


def map_path(name: str | os.PathLike[str]) -> Path:
    """The file of the packaged map ``name`` (``"maps/8x8/basesWorkers8x8.xml"``). Raises ``FileNotFoundError``
    naming the packaged maps' folder if ``name`` is not one of :func:`packaged_maps`."""
    path = packaged_map(name)
    if path is None:
        raise FileNotFoundError(
            f"{os.fspath(name)!r} is not a packaged map: the package holds MicroRTS's maps of at most 32x32 cells "
            f"as 'maps/<path under {MAPS_DIR}>' (microrts_env.maps.packaged_maps() lists them)"
        )
    return path
