"""The replay page's data (microrts_env.trace.page) and the two commands that write it, without a browser: the
delta-encoded frames decode to exactly the trace's units, the running F_base ends at the summary's, the BT page
records the logged episode, and bad input is a clear error."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from experiments.commands.replay import tick_decision, tree_nodes
from microrts_env.trace.page import PageError, page_data, replay_page
from tests.helpers import BT_TREE, DATA, TRACES, make_bt_run, page_payload, read_jsonl


def decode_units(data: dict) -> list[list[dict]]:
    """The page's frames decoded as replay.js does: per cycle the alive units as trace-style dicts."""
    types = data["tables"]["types"]
    static = {u[0]: u for u in data["units"]}
    cur: dict[int, list] = {}
    out = []
    for f in data["frames"]:
        for i in f[1] if len(f) > 1 else []:
            del cur[i]
        for c in f[0] if f else []:
            cur[c[0]] = c[1:]
        out.append(
            [
                {"id": i, "p": static[i][1], "type": types[static[i][2]], "x": s[0], "y": s[1], "hp": s[2]}
                for i, s in cur.items()
            ]
        )
    return out


def f_base(summary: dict) -> int:
    return summary["hp"][0] - summary["hp"][1] + summary["damage_dealt"][0] - summary["damage_dealt"][1]


@pytest.mark.parametrize("path", TRACES, ids=lambda p: p.stem)
def test_frames_decode_to_the_trace_and_f_base_ends_at_the_summary(path):
    lines = read_jsonl(path)
    data = page_data(lines)
    cycles = [x for x in lines if "t" in x]
    assert data["cycles"] == len(cycles) - 1 == lines[-1]["cycles"]
    keep = ("id", "p", "type", "x", "y", "hp")
    assert decode_units(data) == [[{k: u[k] for k in keep} for u in c["units"]] for c in cycles]
    assert data["fbase"][-1] == f_base(lines[-1])
    assert len(data["fbase"]) == len(cycles)


def test_bad_traces_are_clear_errors():
    lines = read_jsonl(DATA / "s2_k2_utt1.jsonl")
    with pytest.raises(PageError, match="no header"):
        page_data(lines[1:])
    with pytest.raises(PageError, match="has t = 2"):
        page_data(lines[:2] + lines[3:])
    with pytest.raises(PageError, match="not a trace line"):
        page_data(lines[:2] + [{"hello": 1}])
    with pytest.raises(PageError, match="rewards of unit 0"):
        page_data(lines, rewards={"names": ["a"], "units": [{"unit_id": 0, "agent": "heavy_0", "terms": [[0.0]]}]})
    bad = {
        "tree": "ACE",
        "gate": False,
        "nodes": [{"label": "ACE", "depth": 0, "kind": "actuator"}],
        "decisions": [{"cycle": 0, "unit_id": 0, "nodes": [3], "status": ["running"], "gate": []}],
    }
    with pytest.raises(PageError, match="does not fit the tree"):
        page_data(lines, bt=bad)


def test_page_is_one_file_with_the_data_inline_and_no_external_reference():
    page = replay_page(read_jsonl(DATA / "s1_default_utt1.jsonl"), title="a </script> title")
    assert page.count("<script") == 2 and "src=" not in page and "http" not in page.replace("http-equiv", "")
    assert "</script> title" not in page  # the title is escaped, and the data cannot close its script element
    assert "window.replay" in page and '"v":1' in page


def test_trace_cli_writes_pages_replayed_and_as_is(tmp_path):
    ref = DATA / "s1_default_utt1.jsonl"
    for extra, name in (([], "replayed.html"), (["--as-is"], "as_is.html")):
        r = subprocess.run(
            [sys.executable, "-m", "microrts_env.trace", str(ref), "--html", str(tmp_path / name)] + extra,
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0 and r.stdout == "", r.stderr
    # the engine reproduces the reference trace, so both pages show the same game
    replayed, as_is = (page_payload((tmp_path / n).read_text()) for n in ("replayed.html", "as_is.html"))
    assert {k: v for k, v in replayed.items() if k != "title"} == {k: v for k, v in as_is.items() if k != "title"}
    r = subprocess.run(
        [sys.executable, "-m", "microrts_env.trace", "default", "--as-is", "--html", "x.html"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "--as-is needs a .jsonl trace" in r.stderr
    (tmp_path / "broken.jsonl").write_text('{"scenario": {}}\nnot json\n')
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "microrts_env.trace",
            str(tmp_path / "broken.jsonl"),
            "--as-is",
            "--html",
            str(tmp_path / "b.html"),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "not a readable JSONL trace" in r.stderr


def test_tick_decision_folds_the_fallback_into_its_node():
    # Selector2(ACB, MTCA) at the root: node 1 (ACB) blocked by the gate, the fallback MTCA runs; the root returns
    rows = np.array([[0, 2, -1, -1, 0.0, 0.0], [1, 1, 1, 2, -0.1, 0.3], [1, 2, 2, 3, -0.1, 0.3]])
    d = tick_decision(12, 0, rows)
    assert d == {
        "cycle": 12,
        "unit_id": 0,
        "nodes": [0, 1],
        "status": ["running", "running"],
        "gate": [
            {"node": 1, "key": "ACB", "outcome": "block", "q_sel": -0.1, "theta": 0.3, "status": "failure"},
            {"node": 1, "key": "MTCA", "outcome": "fallback", "q_sel": -0.1, "theta": 0.3, "status": "running"},
        ],
    }


def test_tree_nodes_follow_to_text_in_prefix_order():
    nodes = tree_nodes(BT_TREE)
    assert [n["depth"] for n in nodes] == [0, 1, 2, 2, 1, 2, 2, 1]
    assert [n["kind"] for n in nodes] == [
        "control",
        "control",
        "condition",
        "actuator",
        "control",
        "condition",
        "actuator",
        "actuator",
    ]
    assert nodes[0]["label"] == "? Selector" and nodes[3]["label"].startswith("ACE:")


def test_bt_page_is_the_logged_episode(bt_run):
    _, page, best = bt_run
    data = page_payload(page.read_text())
    assert data["fbase"][-1] == best["f_base"]  # exactly the logged evaluation's episode
    assert data["cycles"] == best["length"]
    ticks = data["bt"]["ticks"]
    assert ticks and all(flat[0] == 0 for _, _, flat, _ in ticks)  # every tick starts at the root
    assert {uid for _, uid, _, _ in ticks} == {0, 1}
    assert any(gate for *_, gate in ticks)  # the gate is on in quick.toml
    assert {u[0] for u in data["rewards"]["units"]} == {0, 1}


@pytest.mark.parametrize("kind", ["dqn", "actor_critic"])
def test_learned_gate_pages_show_their_values_and_thresholds(tmp_path, kind):
    """A run of a learned gate re-plays its logged episode; every judgement carries the nominated key's value (a
    Q-network output, or the policy's probability) and the threshold ``theta_factor`` times the best key's."""
    _, page, best = make_bt_run(tmp_path, "Selector2(Sequence2(CFE, ACE), ACB)", [f"rl.kind={kind}"])
    data = page_payload(page.read_text())
    assert data["fbase"][-1] == best["f_base"] and data["bt"]["gate"] and data["bt"]["kind"] == kind
    judged = [g for *_, gate in data["bt"]["ticks"] for g in gate]
    assert judged
    outcomes = data["bt"]["tables"]["outcomes"]
    for _node, _key, outcome, value, theta, _status in judged:
        if kind == "actor_critic":
            assert 0 <= value <= 1 and 0 < theta < 1  # theta: 0.78 times the likeliest key's probability
        if outcomes[outcome] == "block":
            assert value <= theta  # (4 decimals kept)
        if outcomes[outcome] == "pass":
            assert value >= theta
    assert {outcomes[o] for *_, o, _, _, _ in judged} >= {"pass"}


def test_gp_only_page_has_ticks_but_no_gate_judgements(tmp_path):
    _, page, best = make_bt_run(tmp_path, "Selector2(Sequence2(CFE, ACE), ACB)", ["rl.enabled=false", "lam=0"])
    data = page_payload(page.read_text())
    assert data["fbase"][-1] == best["f_base"] and not data["bt"]["gate"]
    assert data["bt"]["ticks"] and all(gate == [] for *_, gate in data["bt"]["ticks"])


def test_replay_cli_rejects_bad_input(tmp_path, bt_run):
    run_dir = bt_run[0]
    cases = [
        ([str(tmp_path)], "has no config.toml: not a run directory"),
        ([str(run_dir), "--seed", "-3", "--html", "x.html"], "argument --seed: must be a non-negative integer"),
    ]
    (tmp_path / "r2").mkdir()
    (tmp_path / "r2" / "best.json").write_text('{"tree": "Selector2(ACE"}')
    (tmp_path / "r2" / "config.toml").write_text((run_dir / "config.toml").read_text())
    cases.append(([str(tmp_path / "r2")], "bad tree"))
    for args, message in cases:
        r = subprocess.run([sys.executable, "-m", "experiments", "replay", *args], capture_output=True, text=True)
        assert r.returncode == 2 and message in r.stderr, r.stderr
