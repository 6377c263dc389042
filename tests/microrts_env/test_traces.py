"""Every reference trace of the Java engine is reproduced line for line, compiled and interpreted, API and CLI.

``tests/data/s*.jsonl`` are the shared reference traces (docs/trace-format.md); ``tests/data/java_*.jsonl`` were written
by the real engine (gym-microrts 0.4.3's ``microrts.jar``) through ``experiments/java/MicroRTSTrace.java``, which
reproduces every shared reference trace: Workers under ``hold`` next to Resources on ``maps/4x4/basesWorkers4x4.xml``
and a random walled map, and seeded v3 / CANCEL_RANDOM games (a header seed >= 0 means ``rng="java"``).
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from microrts_env.engine.scenario import Scenario, UnitSpec, read_trace_header
from microrts_env.trace import record
from tests.helpers import DATA, TRACES, assert_same_trace, read_jsonl


@pytest.mark.parametrize("path", TRACES, ids=[p.stem for p in TRACES])
def test_trace_reproduced_by_api(path):
    h = read_trace_header(path)
    seed = None if h["seed"] == -1 else h["seed"]
    ours = list(
        record(
            Scenario.from_trace(path),
            h["p0"],
            h["p1"],
            h["max_cycles"],
            seed,
            h["pf"],
            "fast" if seed is None else "java",
        )
    )
    assert_same_trace(ours, read_jsonl(path), path.name)


@pytest.mark.parametrize("jit", ["1", "0"], ids=["compiled", "interpreted"])
def test_all_traces_reproduced_by_cli(tmp_path, jit):
    """``python -m microrts_env.trace REF.jsonl`` takes every default from the header and writes the same file.
    ``MICRORTS_JIT=0`` runs the pure-Python reference path of the same source."""
    env = dict(os.environ, MICRORTS_JIT=jit)
    for path in TRACES:
        out = tmp_path / path.name
        subprocess.run([sys.executable, "-m", "microrts_env.trace", str(path), "--out", str(out)], check=True, env=env)
        assert_same_trace(read_jsonl(out), read_jsonl(path), f"{path.name} (MICRORTS_JIT={jit})")


def test_cli_flags_override_header(tmp_path):
    ref = next(p for p in TRACES if p.name.startswith("s1_"))
    out = tmp_path / "t.jsonl"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "microrts_env.trace",
            str(ref),
            "--p0",
            "hold",
            "--max-cycles",
            "50",
            "--utt",
            "2",
            "--out",
            str(out),
        ],
        check=True,
    )
    lines = read_jsonl(out)
    header = lines[0]["scenario"]
    assert (header["p0"], header["p1"], header["max_cycles"], header["utt"]) == ("hold", "rush", 50, 2)
    assert header["units"][0]["hp"] == 4  # hit points written in the scenario are kept, as MicroRTS keeps a map's
    assert lines[-1]["cycles"] == 50 and lines[-1]["gameover"] is False and lines[-1]["winner"] == -1
    subprocess.run([sys.executable, "-m", "microrts_env.trace", "default", "--utt", "2", "--out", str(out)], check=True)
    assert read_jsonl(out)[0]["scenario"]["units"][0]["hp"] == 8  # Heavy under the fine-tuned table


def test_cli_rejects_bad_scenario(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"width": 4, "height": 4, "units": [{"player": 0, "type": "Tank", "x": 0, "y": 0}]}')
    r = subprocess.run([sys.executable, "-m", "microrts_env.trace", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and "unknown unit type 'Tank'" in r.stderr and "Traceback" not in r.stderr


def test_hold_gives_workers_idle_and_neutral_units_aa_null():
    """A Blue Worker holding next to a Red Light attacks it (Idle: the first enemy in range; v1 damage 1, at t=5);
    the Resource carries ``"act": null, "aa": null``; Red's PassiveAI units carry no ``aa``."""
    sc = Scenario(4, 1, (UnitSpec(0, "Worker", 0, 0), UnitSpec(1, "Light", 1, 0), UnitSpec(-1, "Resource", 3, 0)))
    lines = list(record(sc, "hold", "idle", max_cycles=6))
    worker, light, resource = lines[1]["units"]
    assert worker == {
        "id": 0,
        "p": 0,
        "type": "Worker",
        "x": 0,
        "y": 0,
        "hp": 1,
        "act": "attack_location",
        "tx": 1,
        "ty": 0,
        "start": 0,
        "end": 5,
        "aa": "Idle",
    }
    assert "aa" not in light and resource == {
        "id": 2,
        "p": -1,
        "type": "Resource",
        "x": 3,
        "y": 0,
        "hp": 1,
        "act": None,
        "aa": None,
    }
    assert lines[6]["events"][0] == {
        "ev": "attack",
        "by": 0,
        "p": 0,
        "at": [1, 0],
        "attacker_alive": True,
        "victim": 1,
        "vp": 1,
        "vtype": "Light",
        "hp_before": 4,
        "hp_after": 3,
        "dmg": 1,
        "killed": False,
    }
    assert lines[-1]["damage_dealt"] == [1, 0]


def test_cli_plays_a_seeded_header_with_the_java_generator(tmp_path):
    """A header seed >= 0 means MicroRTS's java.util.Random (s9 reproduces); ``--rng fast`` plays another game, and
    its header says so, so that re-playing that file gives the same game again."""
    ref = DATA / "s9_default_utt3_seed1.jsonl"
    fast = tmp_path / "fast.jsonl"
    subprocess.run(
        [sys.executable, "-m", "microrts_env.trace", str(ref), "--rng", "fast", "--out", str(fast)], check=True
    )
    lines = read_jsonl(fast)
    assert lines[0]["scenario"]["rng"] == "fast" and lines != read_jsonl(ref)
    again = tmp_path / "again.jsonl"
    subprocess.run([sys.executable, "-m", "microrts_env.trace", str(fast), "--out", str(again)], check=True)
    assert read_jsonl(again) == lines
