"""Every command answers bad input with one line on stderr naming the problem and exit status 2, never a
traceback, and writes nothing: in-process through ``experiments.__main__.main`` and
``microrts_env.trace.main``, plus a few real subprocesses."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import experiments.__main__ as experiments_main
from bt_gp import Config
from microrts_env import trace

QUICK = "experiments/configs/quick.toml"


@pytest.fixture(scope="module")
def bad(tmp_path_factory) -> dict[str, Path]:
    """Broken inputs of every kind, and one good run directory to break copies of."""
    d = tmp_path_factory.mktemp("bad")
    files = {
        "malformed.toml": "population = [1,\n",
        "unknown_key.toml": "populaton = 10\n",
        "env_not_table.toml": "env = 3\n",
        "off_map.json": json.dumps(
            {"width": 4, "height": 4, "units": [{"player": 0, "type": "Heavy", "x": 9, "y": 1}]}
        ),
        "unknown_type.json": json.dumps(
            {"width": 4, "height": 4, "units": [{"player": 0, "type": "Dragon", "x": 1, "y": 1}]}
        ),
        "shared_cell.json": json.dumps(
            {
                "width": 4,
                "height": 4,
                "units": [
                    {"player": 0, "type": "Heavy", "x": 1, "y": 1},
                    {"player": 1, "type": "Light", "x": 1, "y": 1},
                ],
            }
        ),
        "broken.xml": "<rts.PhysicalGameState width='4' height='4'><terrain>",
        "wrong_root.xml": "<map/>",
        "not_a_trace.jsonl": '{"hello": 1}\n',
        "garbage.jsonl": "this is not json\n",
        "map.txt": "nothing",
    }
    for name, text in files.items():
        (d / name).write_text(text)
    (d / "empty").mkdir()
    run = d / "run"
    run.mkdir()
    cfg = Config.from_dict({"population": 4, "generations": 1, "elites": 1, "backend": "serial"})
    (run / "config.toml").write_text(cfg.to_toml())
    row = {
        "gen": 0,
        "best_fitness": 1.0,
        "mean_fitness": 1.0,
        "std_fitness": 0.0,
        "mean_f_base": 1.0,
        "best_f_base": 1.0,
        "mean_total_reward": 0.0,
        "best_tree": "Selector2(ACE, ACB)",
    }
    (run / "generations.jsonl").write_text(json.dumps(row) + "\n" + '{"gen": 1, "best_fi')  # killed mid-line
    (run / "best.json").write_text("{not json")
    bad_tree = d / "bad_tree"
    bad_tree.mkdir()
    (bad_tree / "config.toml").write_text(cfg.to_toml())
    (bad_tree / "generations.jsonl").write_text(json.dumps(row) + "\n")
    (bad_tree / "best.json").write_text(json.dumps({"tree": "Selector2(ACE)"}))
    bad_config = d / "bad_config"
    bad_config.mkdir()
    (bad_config / "config.toml").write_text("population = 1\n")
    (bad_config / "generations.jsonl").write_text(json.dumps(row) + "\n")
    (bad_config / "best.json").write_text(json.dumps({"tree": "Selector2(ACE, ACB)"}))
    no_config = d / "no_config"
    no_config.mkdir()
    (no_config / "generations.jsonl").write_text(json.dumps(row) + "\n")
    (d / "a_file").write_text("x")
    return {name: d / name for name in [*files, "empty", "run", "bad_tree", "bad_config", "no_config", "a_file"]}


def _out(bad: dict[str, Path]) -> str:
    return str(bad["empty"].parent / "never_written")


# (command line with {name} placeholders, a fragment the one line must contain)
CASES = [
    # evolve
    (["evolve", "--config", "{missing}"], "config file not found"),
    (["evolve", "--config", "{malformed.toml}"], "invalid TOML"),
    (["evolve", "--config", "{unknown_key.toml}"], "unknown config key(s) populaton"),
    (["evolve", "--config", "{env_not_table.toml}"], "env must be a table"),
    (["evolve", "--config", QUICK, "--set", "env.scenario=nope"], "env.scenario: scenario file not found: nope"),
    (
        ["evolve", "--config", QUICK, "--set", "env.scenario={off_map.json}"],
        "off_map.json': unit 0 (Heavy at 9,1) is off the 4x4 map",
    ),
    (["evolve", "--config", QUICK, "--set", "env.scenario={unknown_type.json}"], "Dragon"),
    (["evolve", "--config", QUICK, "--set", "env.scenario={shared_cell.json}"], "shares its cell"),
    (["evolve", "--config", QUICK, "--set", "env.scenario={broken.xml}"], "bad XML"),
    (["evolve", "--config", QUICK, "--set", "env.scenario={not_a_trace.jsonl}"], "trace header"),
    (["evolve", "--config", QUICK, "--set", "env.scenario={map.txt}"], "unknown scenario file type"),
    (["evolve", "--config", QUICK, "--set", "populaton=10"], "unknown config key(s) populaton"),
    (["evolve", "--config", QUICK, "--set", "population=lots"], "population must be int"),
    (["evolve", "--config", QUICK, "--set", "population=1"], "population must be >= 2"),
    (["evolve", "--config", QUICK, "--set", "rl.alpha=2"], "rl.alpha must be in [0, 1]"),
    (["evolve", "--config", QUICK, "--set", "env.opponent=bogus"], "env.opponent: unknown opponent 'bogus'"),
    (["evolve", "--config", QUICK, "--set", "noequals"], "--set expects key=value"),
    (["evolve", "--config", QUICK, "--seed", "-3"], "must be a non-negative integer"),
    (["evolve", "--config", QUICK, "--backend", "gpu"], "invalid choice: 'gpu'"),
    (["evolve", "--config", QUICK, "--out", "{a_file}"], "not a folder"),
    (["evolve"], "--config is required"),
    (["evolve", "--resume", "{missing}"], "no such folder"),
    (["evolve", "--resume", "{empty}"], "has no config.toml: not a run directory"),
    (["evolve", "--resume", "{bad_config}"], "population must be >= 2"),
    (["evolve", "--resume", "{run}"], "nothing to resume"),
    (["evolve", "--resume", "{run}", "--seed", "2"], "takes no other run arguments"),
    # campaigns
    (["replicate", "--config", "{missing}", "--out", "{out}"], "config file not found"),
    (["replicate", "--config", QUICK, "--seeds", "5..1", "--out", "{out}"], "bad seed list '5..1'"),
    (["replicate", "--config", QUICK, "--set", "lam=-1", "--out", "{out}"], "lam must be a finite number >= 0"),
    (["sweep", "--lambdas", "0,x", "--out", "{out}"], "bad number list"),
    (["factorial", "--arms", "gp_only,nope", "--out", "{out}"], "unknown arm(s) nope"),
    (
        ["factorial", "--set", "env.scenario=walls99", "--out", "{out}"],
        "env.scenario: scenario file not found: walls99 (not a file, nor a shipped",
    ),
    (["reproduce", "--quick", "--seeds", "0", "--out", "{out}"], "must be at least 1"),
    (["reproduce", "--quick", "--jobs", "-2", "--out", "{out}"], "must be a non-negative integer"),
    (["scenario-search", "--only", "nope", "--out", "{out}"], "unknown candidate(s) nope"),
    (["scenario-search", "--generations", "1", "--out", "{out}"], "--generations must be >= 2"),
    (["scenario-search", "--set", "rl.epsilon=x", "--out", "{out}"], "rl.epsilon must be float"),
    (["gate-readings", "--seeds", "x", "--out", "{out}"], "bad seed list 'x'"),
    (["gate-readings", "--generations", "0", "--out", "{out}"], "must be at least 1"),
    # report
    (["report", "{missing}"], "no such folder"),
    (["report", "{a_file}"], "is a file, not a folder of runs"),
    (["report", "{empty}"], "no run directories"),
    (["report", "{run}", "--out", "{out}"], "line 2 is not JSON"),
    (["report", "{no_config}", "--out", "{out}"], "has no config.toml: not a run directory"),
    (["report", "{bad_config}", "--out", "{out}"], "population must be >= 2"),
    (["report", "{empty}", "--test-episodes", "1"], "must be at least 2"),
    (["report", "{bad_tree}", "--out", "{a_file}"], "a_file: not a folder"),
    (["report", "{bad_tree}", "--out", "{a_file}/sub"], "a_file/sub: Not a directory"),
    # replay
    (["replay", "{empty}"], "has no config.toml: not a run directory"),
    (["replay", "{run}"], "best.json is not valid JSON"),
    (["replay", "{bad_tree}"], "bad tree"),
    (["replay", "{bad_config}"], "population must be >= 2"),
    (["replay", "{bad_tree}", "--every", "0"], "must be at least 1"),
    # bench
    (["bench", "--microrts-jar", "{missing}"], "is not a readable file"),
    (["bench", "--fast"], "unrecognized arguments: --fast"),
    # profile
    (["profile", "nope"], "invalid choice: 'nope'"),
    (["profile", "engine", "--seconds", "0"], "--seconds must be > 0"),
    (["profile", "engine", "--top", "0"], "must be at least 1"),
    (["teleport"], "unknown command 'teleport'"),
]
TRACE_CASES = [
    (["{missing}"], "scenario file not found"),
    (["nope"], "scenario file not found"),
    (["{not_a_trace.jsonl}"], "trace header"),
    (["{garbage.jsonl}"], "not a trace header"),
    (["{broken.xml}"], "bad XML"),
    (["{wrong_root.xml}"], "expected <rts.PhysicalGameState>"),
    (["{off_map.json}"], "off the 4x4 map"),
    (["{unknown_type.json}"], "Dragon"),
    (["default", "--max-cycles", "-1"], "--max-cycles must be >= 0"),
    (["default", "--as-is"], "--as-is needs a .jsonl trace"),
    (["{garbage.jsonl}", "--as-is", "--html", "{out}"], "not a readable JSONL trace"),
    (["default", "--out", "{a_file}/x.jsonl"], "a_file is a file, not a folder"),
    (["default", "--p0", "wizard"], "invalid choice: 'wizard'"),
]


def _fill(argv: list[str], bad: dict[str, Path]) -> list[str]:
    names = {
        **{k: str(v) for k, v in bad.items()},
        "missing": str(bad["empty"].parent / "missing.toml"),
        "out": _out(bad),
    }
    out = []
    for a in argv:
        for k, v in names.items():
            a = a.replace("{" + k + "}", v)
        out.append(a)
    return out


def _call(main, argv: list[str], capsys) -> tuple[int, str]:
    try:
        code = main(argv)
    except SystemExit as e:
        code = e.code
    return code, capsys.readouterr().err


def _check_one_line(code: int, err: str, fragment: str) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and "Traceback" not in err, err
    assert len(lines) == 1 and "error: " in lines[0], err
    assert fragment in lines[0], (fragment, lines[0])


@pytest.mark.parametrize("argv,fragment", CASES, ids=[" ".join(c[0])[:60] for c in CASES])
def test_experiments_command_rejects_bad_input_in_one_line(argv, fragment, bad, capsys):
    code, err = _call(experiments_main.main, _fill(argv, bad), capsys)
    _check_one_line(code, err, fragment)
    assert not Path(_out(bad)).exists()  # nothing was written


@pytest.mark.parametrize("argv,fragment", TRACE_CASES, ids=[" ".join(c[0])[:60] for c in TRACE_CASES])
def test_trace_cli_rejects_bad_input_in_one_line(argv, fragment, bad, capsys):
    code, err = _call(trace.main, _fill(argv, bad), capsys)
    _check_one_line(code, err, fragment)


def test_enough_bad_inputs_are_driven():
    assert len(CASES) + len(TRACE_CASES) >= 30
    commands = {c[0][0] for c in CASES}
    assert commands >= {
        "evolve",
        "reproduce",
        "replicate",
        "sweep",
        "factorial",
        "scenario-search",
        "gate-readings",
        "report",
        "replay",
        "bench",
    }


@pytest.mark.parametrize(
    "argv,fragment",
    [
        (
            ["-m", "experiments", "evolve", "--config", QUICK, "--set", "env.scenario=nope", "--out", "{out}"],
            "env.scenario: scenario file not found: nope (not a file, nor a shipped scenario: default, walls",
        ),
        (["-m", "experiments", "report", "{empty}"], "no run directories"),
        (["-m", "microrts_env.trace", "{not_a_trace.jsonl}"], "trace header"),
    ],
    ids=["evolve", "report", "trace"],
)
def test_real_processes_print_one_line_and_exit_2(argv, fragment, bad):
    r = subprocess.run([sys.executable, *_fill(argv, bad)], capture_output=True, text=True, timeout=300)
    _check_one_line(r.returncode, r.stderr, fragment)
    assert not Path(_out(bad)).exists()
