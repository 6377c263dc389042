"""``python -m experiments profile``: numba's symbols named back to Python, perf's map file, the report's shares,
and (where Linux perf is installed) a real profile of the engine."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from experiments.commands import profile
from microrts_env import Game, Scenario


def test_python_names_of_numba_symbols_by_hand():
    mangled = "_ZN12microrts_env6engine11pathfinding7_searchB4v216B52c8tJTIeFIjxB2IKSgI4CrvSCKg1MMbE5ArrayIiLi2E1C"
    assert profile.python_name(mangled) == "microrts_env.engine.pathfinding._search"
    assert (
        profile.python_name("_ZN5bt_gp10evaluation5fused12play_episodeB3v87B52xE")
        == "bt_gp.evaluation.fused.play_episode"
    )
    wrapper = "_ZN7cpython5bt_gp10evaluation5fused19play_episodes_entryB2v3B52xE5Tuple"
    assert profile.python_name(wrapper) == "bt_gp.evaluation.fused.play_episodes_entry (wrapper)"
    assert (
        profile.python_name("cfunc._ZN5bt_gp5trees5nodes13_subtree_endsB2v1E")
        == "bt_gp.trees.nodes._subtree_ends (wrapper)"
    )
    assert profile.python_name("_PyEval_EvalFrameDefault") == "_PyEval_EvalFrameDefault"


def test_perf_map_lines_run_to_the_next_function():
    text = profile.perf_map({0x2000: "b", 0x1000: "a", 0x2400: "c"}, max_size=0x800)
    assert text == "1000 800 a\n2000 400 b\n2400 800 c\n"  # a is capped at max_size, the last gets max_size
    assert profile.perf_map({}) == ""


def test_shares_sum_the_lines_of_one_python_name():
    report = """# Samples: 1K of event 'cpu-clock'
#
    40.50%  [.] _ZN12microrts_env6engine11pathfinding7_searchB4v216B52xE5Array
     2.00%  [.] _ZN12microrts_env6engine11pathfinding7_searchB4v290B52xE5Array
     1.25%  [.] _PyEval_EvalFrameDefault
     0.50%  [k] clear_page_erms
            |--0.30%--0x43
"""
    table = profile.shares(report)
    assert table == {
        "microrts_env.engine.pathfinding._search": 42.5,
        "_PyEval_EvalFrameDefault": 1.25,
        "clear_page_erms": 0.5,
    }


def test_kernel_symbols_name_the_compiled_engine():
    Game(Scenario.default(), "rush", "rush", max_cycles=50, seed=0).run()
    symbols = profile.kernel_symbols()
    names = {profile.python_name(s) for s in symbols.values()}
    assert {"microrts_env.engine.rules.cycle", "microrts_env.engine.pathfinding._search"} <= names
    assert all(address > 0 for address in symbols)


def test_without_perf_the_command_says_so_in_one_line(monkeypatch, capsys):
    monkeypatch.setattr(profile.shutil, "which", lambda name: None)
    assert profile.main(["engine", "--seconds", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "error: perf not found on PATH (Debian: apt-get install linux-perf)"


def _perf_works() -> bool:
    if shutil.which("perf") is None:
        return False
    r = subprocess.run(["perf", "stat", "-e", "task-clock", "true"], capture_output=True, text=True)
    return r.returncode == 0


needs_perf = pytest.mark.skipif(
    not _perf_works(), reason="needs Linux perf with the right to profile (apt-get install linux-perf)"
)


def _real_profile(workload: str) -> tuple[float, list[str]]:
    """(the compiled kernels' share of the samples in %, the top 8 functions' names) of a 1 s profile."""
    r = subprocess.run(
        [sys.executable, "-m", "experiments", "profile", workload, "--seconds", "1", "--top", "8"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    head, *rows = r.stdout.splitlines()
    return float(head.split("compiled kernels ")[1].split("%")[0]), [row.split(None, 1)[1] for row in rows]


@needs_perf
def test_a_real_profile_of_the_engine_names_its_kernels():
    kernels, names = _real_profile("engine")
    assert kernels > 50  # the engine's game is compiled code
    assert "microrts_env.engine.pathfinding._search" in names[:3]  # A* is most of a game (docs/performance.md)


@needs_perf
def test_a_real_profile_of_the_dqn_gate_names_its_optimiser_step():
    _, names = _real_profile("dqn")
    # a network's optimiser step is the largest share of a DQN-gated evaluation (docs/performance.md)
    assert "bt_gp.gate.learner.network_learn" in names[:2]
