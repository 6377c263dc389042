"""How a run directory starts a run, for ``evolve`` and ``coevolve`` alike (``bt_gp.runs.rundir.begin``): a new run
writes its ``config.toml``; a checkpoint of the very same run is continued; another run's is refused by name."""

from __future__ import annotations

from pathlib import Path

import pytest

from bt_gp.config import Config, ConfigError
from bt_gp.runs import rundir

CHECKPOINT = {"version": rundir.CHECKPOINT_VERSION, "generation": 3}


def _checkpointed(folder: Path, config: Config) -> Path:
    folder.mkdir()
    rundir.write_config(folder, config)
    rundir.write_atomic(folder / rundir.CHECKPOINT, rundir.checkpoint_json(CHECKPOINT))
    return folder


def test_a_new_run_writes_its_config_and_starts_afresh(tmp_path: Path) -> None:
    config = Config(seed=7)
    assert rundir.begin(tmp_path, config, resume=False) is None
    assert rundir.read_config(tmp_path) == config


def test_a_checkpoint_of_the_same_run_is_continued_without_asking(tmp_path: Path) -> None:
    folder = _checkpointed(tmp_path / "run", Config(seed=7))
    assert rundir.begin(folder, Config(seed=7), resume=False) == CHECKPOINT
    assert rundir.begin(folder, Config(seed=7), resume=True) == CHECKPOINT


def test_another_runs_checkpoint_is_refused_and_left_as_it_was(tmp_path: Path) -> None:
    folder = _checkpointed(tmp_path / "run", Config(seed=7))
    before = (folder / rundir.CONFIG).read_text()
    with pytest.raises(ConfigError, match="already holds a run with another config"):
        rundir.begin(folder, Config(seed=8), resume=False)
    with pytest.raises(ConfigError, match="differs from the given config"):
        rundir.begin(folder, Config(seed=8), resume=True)
    assert (folder / rundir.CONFIG).read_text() == before


def test_resuming_without_a_checkpoint_names_the_missing_file(tmp_path: Path) -> None:
    rundir.write_config(tmp_path, Config())
    with pytest.raises(rundir.RunDirError, match="nothing to resume"):
        rundir.begin(tmp_path, Config(), resume=True)
