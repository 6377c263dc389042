"""A run's generation log archived as ``generations.jsonl.gz`` (as recorded campaigns commit it) reads as the plain
log does, for the report, ``baldwin`` and every other reader of run directories."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import pytest

from bt_gp.config import Config
from bt_gp.runs import rundir
from experiments.analysis.groups import load_runs

FIELDS = ("best_fitness", "mean_fitness", "std_fitness", "min_fitness", "best_f_base", "mean_f_base")
FIELDS += ("mean_total_reward", "best_total_reward", "max_total_reward", "mean_size", "mean_length", "best_wins")
ROWS = [
    {"gen": g, **dict.fromkeys(FIELDS, 0.5 * g), "evaluations": 100 * (g + 1), "best_tree": "ACE"} for g in range(3)
]


def _run_dir(folder: Path) -> Path:
    folder.mkdir(parents=True)
    rundir.write_config(folder, Config())
    (folder / rundir.ROWS).write_text("".join(json.dumps(r) + "\n" for r in ROWS))
    return folder


def _archive(folder: Path) -> None:
    plain = folder / rundir.ROWS
    (folder / rundir.ROWS_ARCHIVED).write_bytes(gzip.compress(plain.read_bytes()))
    plain.unlink()


def test_an_archived_log_is_found_and_read_as_the_plain_one(tmp_path: Path) -> None:
    plain, archived = _run_dir(tmp_path / "a"), _run_dir(tmp_path / "b")
    _archive(archived)
    assert rundir.find([tmp_path]) == [plain, archived]
    assert rundir.read_rows(archived) == rundir.read_rows(plain) == ROWS
    assert rundir.read_rows(archived, limit=2) == ROWS[:2]
    assert [r.rows for r in load_runs([tmp_path])] == [ROWS, ROWS]


def test_the_plain_log_wins_over_an_archive_beside_it(tmp_path: Path) -> None:
    folder = _run_dir(tmp_path / "a")
    (folder / rundir.ROWS_ARCHIVED).write_bytes(gzip.compress(b'{"gen": 0}\n'))
    assert rundir.read_rows(folder) == ROWS


def test_a_broken_archive_is_named(tmp_path: Path) -> None:
    folder = _run_dir(tmp_path / "a")
    (folder / rundir.ROWS).unlink()
    (folder / rundir.ROWS_ARCHIVED).write_bytes(b"not gzip")
    with pytest.raises(rundir.RunDirError, match=r"generations\.jsonl\.gz is not a gzipped generation log"):
        rundir.read_rows(folder)


def test_a_folder_with_neither_log_is_no_run_directory(tmp_path: Path) -> None:
    folder = tmp_path / "a"
    folder.mkdir()
    with pytest.raises(rundir.RunDirError, match=r"has no generations\.jsonl: not a run directory"):
        rundir.read_rows(folder)
