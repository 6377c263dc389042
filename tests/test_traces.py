"""Every reference trace of the Java engine is reproduced line for line, compiled and interpreted, API and CLI."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import TRACES, assert_same_trace, read_jsonl

from microrts_env.engine.scenario import Scenario, read_trace_header
from microrts_env.trace import record


@pytest.mark.parametrize("path", TRACES, ids=[p.stem for p in TRACES])
def test_trace_reproduced_by_api(path):
    h = read_trace_header(path)
    seed = None if h["seed"] == -1 else h["seed"]
    ours = list(record(Scenario.from_trace(path), h["p0"], h["p1"], h["max_cycles"], seed, h["pf"]))
    assert_same_trace(ours, read_jsonl(path), path.name)


@pytest.mark.parametrize("jit", ["1", "0"], ids=["compiled", "interpreted"])
def test_all_traces_reproduced_by_cli(tmp_path, jit):
    """``python -m microrts_env.trace REF.jsonl`` takes every default from the header and writes the same file.
    ``MICRORTS_JIT=0`` runs the pure-Python reference path of the same source."""
    env = dict(os.environ, MICRORTS_JIT=jit)
    for path in TRACES:
        out = tmp_path / path.name
        subprocess.run([sys.executable, "-m", "microrts_env.trace", str(path), "--out", str(out)], check=True,
                       env=env)
        assert_same_trace(read_jsonl(out), read_jsonl(path), f"{path.name} (MICRORTS_JIT={jit})")


def test_cli_flags_override_header(tmp_path):
    ref = next(p for p in TRACES if p.name.startswith("s1_"))
    out = tmp_path / "t.jsonl"
    subprocess.run([sys.executable, "-m", "microrts_env.trace", str(ref), "--p0", "hold", "--max-cycles", "50",
                    "--utt", "2", "--out", str(out)], check=True)
    lines = read_jsonl(out)
    header = lines[0]["scenario"]
    assert (header["p0"], header["p1"], header["max_cycles"], header["utt"]) == ("hold", "rush", 50, 2)
    assert header["units"][0]["hp"] == 4  # hit points written in the scenario are kept, as MicroRTS keeps a map's
    assert lines[-1]["cycles"] == 50 and lines[-1]["gameover"] is False and lines[-1]["winner"] == -1
    subprocess.run([sys.executable, "-m", "microrts_env.trace", "default", "--utt", "2", "--out", str(out)],
                   check=True)
    assert read_jsonl(out)[0]["scenario"]["units"][0]["hp"] == 8  # Heavy under the fine-tuned table


def test_cli_rejects_bad_scenario(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"width": 4, "height": 4, "units": [{"player": 0, "type": "Tank", "x": 0, "y": 0}]}')
    r = subprocess.run([sys.executable, "-m", "microrts_env.trace", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and "unknown unit type 'Tank'" in r.stderr and "Traceback" not in r.stderr
