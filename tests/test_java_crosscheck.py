"""A fresh cross-check against the real Java MicroRTS engine (``experiments.crosscheck``): shipped maps and random
scenarios, rush / hold / idle, v1 / v2 / seeded v3 / seeded CANCEL_RANDOM / CANCEL_ALTERNATING, A* / BFS, traces
compared line for line. Needs a JDK and ``MICRORTS_JAR`` (and ``MICRORTS_MAPS`` for the shipped maps); ``.ci/run``
provides them. The games differ from run to run (``MICRORTS_CROSSCHECK_SEED`` replays a run)."""

from __future__ import annotations

import json
import os
import secrets
import shutil
import subprocess
import sys

import pytest

from experiments.crosscheck import crosscheck

needs_java = pytest.mark.skipif(shutil.which("javac") is None or not os.environ.get("MICRORTS_JAR"),
                                reason="needs a JDK and MICRORTS_JAR (the path of a MicroRTS microrts.jar)")


@needs_java
def test_java_engine_writes_our_traces():
    seed = int(os.environ.get("MICRORTS_CROSSCHECK_SEED") or secrets.randbelow(2**31))
    maps = os.environ.get("MICRORTS_MAPS")
    result = crosscheck(os.environ["MICRORTS_JAR"], maps, 18, 24, seed, max_cycles=1500)
    shown = json.dumps(result["differences"][:1])[:3000]
    assert not result["differences"], f"{len(result['differences'])} games differ (MICRORTS_CROSSCHECK_SEED={seed}): " \
                                      f"{shown}"
    assert result["games"] == result["identical"] == 24 + (18 if maps else 0)
    if maps:
        assert result["maps"] == 18 and list(result["refused"]) == ["melee4x4Mixed2.xml"]


def test_crosscheck_cli_errors_are_one_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "experiments", "crosscheck", "--microrts-jar", str(tmp_path / "x.jar")],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "x.jar' is not a readable file" in r.stderr and "Traceback" not in r.stderr
    r = subprocess.run([sys.executable, "-m", "experiments", "crosscheck", "--microrts-jar", "j", "--random", "-1"],
                       capture_output=True, text=True, env=dict(os.environ, MICRORTS_JAR=""))
    assert r.returncode == 2 and "must be >= 0" in r.stderr
