"""Short recorded evolution runs (``tests/data/golden_runs``) are reproduced byte for byte, except ``wall_s``, on
every backend: ``generations.jsonl``, ``generations.csv``, ``best.json`` and ``checkpoint.json``.

Re-record (only when a change of the logs is intended): ``PYTHONPATH=. python tests/bt_gp/test_golden_runs.py``.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from bt_gp.config import Config
from bt_gp.runs.evolution import run

GOLDEN = Path(__file__).parents[1] / "data" / "golden_runs"
PAPER = Path(__file__).parents[2] / "experiments" / "configs"
SMALL = ["generations=40", "population=30", "elites=3", "seed=1", "checkpoint_every=10"]
RUNS = {  # name -> (config file, overrides): GP-only (with a size limit), GP+RL, Lamarckian
    "gp_only": ("paper_gp_only.toml", SMALL + ["max_size=25"]),
    "gp_rl": ("paper.toml", SMALL),
    "lamarck": (
        "paper.toml",
        ["generations=30", "population=20", "elites=2", "seed=2", "checkpoint_every=7", "rl.inherit_q=true"],
    ),
}
FILES = ("generations.jsonl", "generations.csv", "best.json", "checkpoint.json")
_JSON_WALL = re.compile(r'"wall_s": [^,}]+')
_CSV_WALL = re.compile(r"^((?:[^,\n]*,){18})[^,\n]*,", re.MULTILINE)  # wall_s: the 19th column, after numbers


def config(name: str, backend: str) -> Config:
    path, overrides = RUNS[name]
    return Config.from_toml(PAPER / path, overrides + [f'backend="{backend}"', "workers=2"])


def without_wall(name: str, text: str) -> str:
    """``text`` of log file ``name`` with every ``wall_s`` value blanked (the one thing allowed to differ)."""
    return _CSV_WALL.sub(r"\1,", text) if name.endswith(".csv") else _JSON_WALL.sub('"wall_s": _', text)


def _backends() -> list[str]:
    try:
        import ray  # noqa: F401
    except ImportError:
        return ["serial", "process"]
    return ["serial", "process", "ray"]


@pytest.mark.parametrize("backend", _backends())
@pytest.mark.parametrize("name", list(RUNS))
def test_logs_equal_the_recorded_run(tmp_path, name, backend):
    run(config(name, backend), tmp_path / name)
    for file in FILES:
        got, want = ((d / name / file).read_text() for d in (tmp_path, GOLDEN))
        assert want.count("wall_s") >= 1 or file == "best.json"
        assert without_wall(file, got) == without_wall(file, want), f"{name} on {backend}: {file} differs"


def test_only_wall_s_is_blanked():
    """The comparison hides nothing but the wall times: a changed digit elsewhere shows."""
    line = (GOLDEN / "gp_rl" / "generations.csv").read_text().splitlines()[1]
    fields, blanked = line.split(","), without_wall("x.csv", line).split(",")
    assert blanked[:18] == fields[:18] and blanked[18] == "" and blanked[19:] == fields[19:]
    changed = ",".join(fields[:17] + [fields[17] + "1"] + fields[18:])
    assert without_wall("x.csv", changed) != without_wall("x.csv", line)
    row = (GOLDEN / "gp_rl" / "generations.jsonl").read_text().splitlines()[1]
    assert without_wall("x.jsonl", row.replace('"gen": 1', '"gen": 2')) != without_wall("x.jsonl", row)


def record() -> None:
    """Write the golden runs (serial backend) into ``tests/data/golden_runs``."""
    import shutil

    for name in RUNS:
        out = GOLDEN / name
        shutil.rmtree(out, ignore_errors=True)
        run(config(name, "serial"), out)
        (out / "config.toml").unlink()
        print(name, sum((out / f).stat().st_size for f in FILES), "bytes")


if __name__ == "__main__":
    sys.exit(record())
