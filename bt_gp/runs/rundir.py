"""A run directory: the files of one evolution run (:func:`bt_gp.runs.evolution.run` writes them), their names, and the
functions that read them back and write files whole.

- ``config.toml``: the run's resolved :class:`~bt_gp.config.Config`, written when the run starts.
- ``generations.jsonl`` and ``generations.csv``: one row per logged generation (``bt_gp.runs.evolution.LOG_KEYS``).
- ``best.json``: the best individual so far: ``tree``, ``generation``, its evaluation's keys (``fitness``,
  ``f_base``, ``total_reward``, ``seed``, ...), ``size``, ``height``, ``text``, ``mermaid`` (and ``q_table`` in a
  Lamarckian run).
- ``checkpoint.json``: ``version``, ``generation``, ``evaluations``, ``wall_s``, ``population`` (each individual's
  ``tree``, ``evaluation`` and, Lamarckian, ``q_table``) and ``best`` (the same, with its ``generation``).
- ``.lock`` while a process writes the folder (:mod:`bt_gp.runs.dirlock`).

A folder is a run directory when it holds ``config.toml`` and ``generations.jsonl``. Every reader raises
:class:`RunDirError` (one line naming the folder or file and what is wrong) for a folder that is not a run
directory or a file that is missing or unreadable. Writers replace a file whole (:func:`write_atomic`): a reader,
or a process killed halfway, sees the old file or the new one.
"""

from __future__ import annotations

import gzip
import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ..config import Config, ConfigError

CONFIG = "config.toml"
ROWS = "generations.jsonl"
ROWS_ARCHIVED = "generations.jsonl.gz"  # a finished run's log gzipped, as the recorded campaigns commit it
ROWS_CSV = "generations.csv"
BEST = "best.json"
CHECKPOINT = "checkpoint.json"
CHECKPOINT_VERSION = 1


class RunDirError(ConfigError):
    """A folder is not a run directory, or one of its files is missing or unreadable (the message names it)."""


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write ``data`` (text as UTF-8) to ``path`` via a temporary file in the same folder, fsync and rename:
    readers see the old or the new file, never part of one."""
    write_all_atomic(path.parent, {path.name: data})


def write_all_atomic(folder: Path, files: Mapping[str, str | bytes]) -> None:
    """Write every ``name: data`` of ``files`` into ``folder``: all are staged as fsynced temporary files first and
    only then renamed over their targets, so a failure (or a kill) while staging leaves every previous file as it
    was (a failed staging removes its temporary files), and the renames that follow take milliseconds."""
    staged: list[tuple[Path, Path]] = []
    try:
        for name, data in files.items():
            target = folder / name
            tmp = target.with_name(f".{target.name}.tmp")
            staged.append((tmp, target))
            with open(tmp, "wb") as f:
                f.write(data.encode() if isinstance(data, str) else data)
                f.flush()
                os.fsync(f.fileno())
    except BaseException:
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)
        raise
    for tmp, target in staged:
        os.replace(tmp, target)


def find(paths: Iterable[str | Path]) -> list[Path]:
    """Every folder at or below ``paths`` that holds a ``generations.jsonl`` or ``generations.jsonl.gz`` (sorted,
    each once; reading one that is no run directory, without ``config.toml``, raises); :class:`RunDirError` for a
    path that is not a folder."""
    found: set[Path] = set()
    for p in map(Path, paths):
        if not p.is_dir():
            raise RunDirError(f"{p}: no such folder" if not p.exists() else f"{p} is a file, not a folder of runs")
        for name in (ROWS, ROWS_ARCHIVED):
            found.update([p] if (p / name).is_file() else (q.parent for q in p.glob(f"**/{name}")))
    return sorted(found)


def _require(folder: Path, name: str) -> Path:
    path = folder / name
    if not path.is_file():
        if not folder.is_dir():
            raise RunDirError(f"{folder}: no such folder")
        raise RunDirError(
            f"{folder} has no {name}: not a run directory"
            if name in (CONFIG, ROWS)
            else f"{folder} has no {name} (no generation of its run has finished yet?)"
        )
    return path


def read_config(folder: Path) -> Config:
    """The run's configuration (``config.toml``)."""
    path = _require(folder, CONFIG)
    try:
        return Config.from_toml(path)
    except ConfigError as e:
        raise RunDirError(str(e) if str(path) in str(e) else f"{path}: {e}") from None


def write_config(folder: Path, config: Config) -> None:
    write_atomic(folder / CONFIG, config.to_toml())


def begin(folder: Path, config: Config, resume: bool) -> dict[str, Any] | None:
    """Start the run of ``config`` in ``folder`` (whose lock the caller holds): the data of the checkpoint it continues
    from, or None for a new run, whose ``config.toml`` is written here. A run continues with ``resume``, or when
    ``folder`` already holds a checkpoint of this very run (so repeating a command finishes or just reports it).
    Raises :class:`bt_gp.config.ConfigError` when ``folder``'s ``config.toml`` describes another run."""
    if not resume:
        if not has_checkpoint(folder):
            write_config(folder, config)
            return None
        if not ((folder / CONFIG).exists() and read_config(folder).same_run(config)):
            raise ConfigError(f"{folder} already holds a run with another config; use another --out")
        return read_checkpoint(folder)
    data = read_checkpoint(folder)
    if not read_config(folder).same_run(config):
        raise ConfigError(f"{folder}/{CONFIG} differs from the given config; resume with the saved one")
    return data


def read_rows(folder: Path, limit: int | None = None) -> list[dict[str, Any]]:
    """The logged generations (``generations.jsonl``, else its archived ``generations.jsonl.gz``), or its first
    ``limit`` rows (a resumed run keeps those: a line cut short by a killed process can only come after them)."""
    if not (folder / ROWS).is_file() and (folder / ROWS_ARCHIVED).is_file():
        path = folder / ROWS_ARCHIVED
        try:
            text = gzip.decompress(path.read_bytes()).decode()
        except (OSError, EOFError, UnicodeDecodeError) as e:
            raise RunDirError(f"{path} is not a gzipped generation log ({e})") from None
    else:
        path = _require(folder, ROWS)
        text = path.read_text()
    lines = text.splitlines()
    rows = []
    for i, line in enumerate(lines[:limit] if limit is not None else lines):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            raise RunDirError(
                f"{path}: line {i + 1} is not JSON (a run killed while writing it? "
                f"continue it with: python -m experiments evolve --resume {folder})"
            ) from None
        if not isinstance(row, dict) or "gen" not in row:
            raise RunDirError(f'{path}: line {i + 1} is not a generation row (no "gen")')
        rows.append(row)
    return rows


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise RunDirError(f"{path} is not valid JSON ({e})") from None


def read_best(folder: Path) -> dict[str, Any]:
    """The run's best individual so far (``best.json``), with a ``tree`` string."""
    path = _require(folder, BEST)
    best = _read_json(path)
    if not isinstance(best, dict) or not isinstance(best.get("tree"), str):
        raise RunDirError(f'{path} has no "tree" string')
    return best


def best_json(best: Mapping[str, Any]) -> str:
    """The text of ``best.json`` holding ``best``."""
    return json.dumps(best, indent=2)


def has_checkpoint(folder: Path) -> bool:
    return (folder / CHECKPOINT).is_file()


def read_checkpoint(folder: Path) -> dict[str, Any]:
    """The run's last checkpoint (``checkpoint.json``) of version :data:`CHECKPOINT_VERSION`."""
    path = folder / CHECKPOINT
    if not path.is_file():
        raise RunDirError(f"nothing to resume: {path} does not exist")
    data = _read_json(path)
    if not isinstance(data, dict) or data.get("version") != CHECKPOINT_VERSION:
        raise RunDirError(
            f"{path}: unsupported checkpoint version {data.get('version') if isinstance(data, dict) else None!r}"
        )
    return data


def checkpoint_json(data: Mapping[str, Any]) -> str:
    """The text of ``checkpoint.json`` holding ``data``."""
    return json.dumps(data)
