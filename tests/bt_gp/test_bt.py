"""Behaviour trees: parsing and export, tick semantics, Algorithm 1 on hand-set Q-tables, the TD(0) update."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
import pytest
from deap import gp

from bt_gp import BTController, BTSyntaxError, GateConfig
from bt_gp.gate import (
    CX_ALLY2,
    CX_BUILDING,
    CX_DETECTED,
    CX_ENEMY,
    CX_IDLE,
    CX_IN_RANGE,
    CX_MTCA,
    CX_STATE,
    FAILURE,
    LG_KEY,
    LG_NODE,
    LG_OUTCOME,
    LG_Q_SEL,
    LG_STATUS,
    LG_THETA,
    LOG_FIELDS,
    MTCA_ADJACENT,
    MTCA_GO,
    MTCA_NO_ALLY,
    N_CONTEXT,
    N_KEYS,
    N_STATES,
    OUT_BLOCK,
    OUT_FALLBACK,
    OUT_UNGATED,
    RUNNING,
    SUCCESS,
    THRESHOLDS,
    context_from_features,
    gated_terminal,
    td_update_keys,
    threshold,
    tick,
)
from bt_gp.gate.algorithm import row_threshold
from bt_gp.primitives import make_pset
from bt_gp.trees.nodes import KEYS, compile_tree, height, parse, to_dot, to_mermaid, to_string, to_text
from microrts_env.engine.prng import seed_words
from microrts_env.envs.actions import ACB, ACE, IDLE, MTCA
from microrts_env.envs.infos import REWARD_KEYS, flat_game
from microrts_env.envs.observations import FEATURE_NAMES

K = {name: i for i, name in enumerate(KEYS)}


def ctx(enemy=1, ally2=0, building=1, mtca=MTCA_GO, detected=0, in_range=0, state=0):
    c = np.zeros(N_CONTEXT, dtype=np.int64)
    c[CX_STATE], c[CX_ENEMY], c[CX_ALLY2], c[CX_BUILDING] = state, enemy, ally2, building
    c[CX_MTCA], c[CX_DETECTED], c[CX_IN_RANGE], c[CX_IDLE] = mtca, detected, in_range, 1
    return c


def run(tree, c, q=None, gate=False, epsilon=0.0, seed=0, mode=0, **readings):
    """(action, deciding key) of one tick; -1, -1 without an order."""
    q = np.zeros((N_STATES, N_KEYS)) if q is None else q
    readings.setdefault("credit", "decider")  # one key: the one that issued the order
    params = GateConfig(enabled=gate, epsilon=epsilon, threshold=THRESHOLDS[mode], **readings).params()
    a, mask, _ = tick(compile_tree(tree), c, q, c[CX_STATE], params, seed_words(seed), np.zeros((0, LOG_FIELDS)))
    if a < 0:
        return -1, -1
    return int(a), int(mask).bit_length() - 1


# ---- strings ------------------------------------------------------------------------------------------------------
def test_deap_strings_round_trip():
    pset = make_pset()
    text = "Selector2(Sequence2(CFE, ACE), Selector3(ACB, MTCA, IDLE))"
    tree = gp.PrimitiveTree.from_string(text, pset)
    assert str(tree) == text == gp.compile(tree, pset) == to_string(parse(text))
    assert (len(parse(text)), height(text)) == (len(tree), tree.height) == (8, 2)


@pytest.mark.parametrize(
    "text,message",
    [
        ("Selector2(ACE)", "Selector2 at position 0 needs 2 children"),
        ("Selector2(ACE, ACB, MTCA)", "takes exactly 2 children"),
        ("Attack(ACE, ACB)", "unknown BT node 'Attack'"),
        ("ACE ACB", "trailing text"),
        ("Sequence3(ACE, CFE", "needs 3 children"),
        ("", "unexpected end"),
        ("ACE; rm", "unexpected character ';'"),
    ],
)
def test_malformed_strings_are_rejected(text, message):
    with pytest.raises(BTSyntaxError, match=message):
        parse(text)


def test_exports():
    text = "Selector2(Sequence2(CFE, ACE), MTCA)"
    assert to_text(text).splitlines() == [
        "? Selector",
        "  -> Sequence",
        "    CFE: an enemy unit exists?",
        "    ACE: attack the closest enemy unit",
        "  MTCA: move toward the closest ally",
    ]
    dot = to_dot(text)
    assert dot.startswith("digraph BT {") and dot.count(" -> n") == 4
    assert "n0 -> n1;" in dot and "n0 -> n4;" in dot
    mermaid = to_mermaid(text)
    assert mermaid.startswith("flowchart TD") and "n1 --> n3" in mermaid and 'n2{"CFE' in mermaid


# ---- tick semantics (gate off) ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "tree,c,expected",
    [
        ("ACE", ctx(), (ACE, K["ACE"])),
        ("ACE", ctx(enemy=0), (-1, -1)),  # cannot apply: FAILURE, no order
        ("Selector2(ACE, ACB)", ctx(enemy=0), (ACB, K["ACB"])),
        ("Selector2(ACE, ACB)", ctx(enemy=0, building=0), (-1, -1)),
        ("Sequence2(CFE, ACE)", ctx(enemy=0), (-1, -1)),
        ("Sequence2(CFA, ACE)", ctx(ally2=1), (ACE, K["ACE"])),
        ("Sequence2(CFA, ACE)", ctx(ally2=0), (-1, -1)),
        ("Sequence2(MTCA, ACE)", ctx(mtca=MTCA_ADJACENT), (ACE, K["ACE"])),  # next to the ally: SUCCESS, go on
        ("Sequence2(MTCA, ACE)", ctx(mtca=MTCA_GO), (MTCA, K["MTCA"])),  # RUNNING ends the tick
        ("Selector2(MTCA, IDLE)", ctx(mtca=MTCA_NO_ALLY), (IDLE, K["IDLE"])),
        ("Selector2(MTCA, IDLE)", ctx(mtca=MTCA_ADJACENT), (-1, -1)),  # SUCCESS without an order: the unit waits
        ("Sequence3(CFE, CFB, Selector2(CFA, ACB))", ctx(), (ACB, K["ACB"])),
        ("Selector3(Sequence2(CFB, CFE), ACE, ACB)", ctx(), (-1, -1)),  # the first child succeeds with no order
        ("Selector3(Sequence3(CFB, CFA, ACE), Sequence2(CFE, IDLE), ACB)", ctx(), (IDLE, K["IDLE"])),
    ],
)
def test_tick_semantics(tree, c, expected):
    assert run(tree, c) == expected


# ---- Algorithm 1 ----------------------------------------------------------------------------------------------
def q_table(state, **values):
    q = np.zeros((N_STATES, N_KEYS))
    for name, v in values.items():
        q[state, K[name]] = v
    return q


def test_gate_passes_when_q_sel_reaches_theta():
    q = q_table(5, ACE=1.0, ACB=0.8)  # theta = 0.78: ACB (0.8) passes
    assert run("ACB", ctx(state=5), q, gate=True) == (ACB, K["ACB"])


def test_gate_blocks_without_enemy_detected():
    q = q_table(5, ACE=1.0, ACB=0.5)  # 0.5 < 0.78: cancelled, no enemy in sight -> FAILURE
    assert run("ACB", ctx(state=5, detected=0), q, gate=True) == (-1, -1)
    assert run("Selector2(ACB, IDLE)", ctx(state=5, detected=0), q_table(5, ACE=1.0, IDLE=0.9), gate=True) == (
        IDLE,
        K["IDLE"],
    )


@pytest.mark.parametrize("in_range,expected", [(1, (ACE, K["ACE"])), (0, (MTCA, K["MTCA"]))])
def test_gate_blocks_then_deterministic_fallback(in_range, expected):
    q = q_table(5, ACE=1.0, ACB=0.5)
    assert run("ACB", ctx(state=5, detected=1, in_range=in_range), q, gate=True) == expected


def test_fallback_also_follows_a_failing_terminal():
    """Algorithm 1 line 11 tests the status, so a condition that executes and fails also triggers it."""
    assert run("Sequence2(CFA, ACB)", ctx(ally2=0, detected=1, in_range=1), gate=True) == (ACE, K["ACE"])
    assert run("Sequence2(CFA, ACB)", ctx(ally2=0, detected=1, in_range=1), gate=False) == (-1, -1)


def test_exploration_runs_a_blocked_terminal():
    q = q_table(5, ACE=1.0, ACB=0.5)
    assert run("ACB", ctx(state=5), q, gate=True, epsilon=1.0) == (ACB, K["ACB"])
    hits = [
        run("ACB", ctx(state=5), q, gate=True, epsilon=0.3, seed=3 + 1000 * i) == (ACB, K["ACB"]) for i in range(200)
    ]
    assert 0.15 < np.mean(hits) < 0.45


def test_all_negative_q_quirk_and_relative_threshold():
    q = q_table(5, ACE=-1.0, ACB=-2.0, MTCA=-1.5, CFE=-1, CFA=-1, CFB=-1, IDLE=-1)
    # paper: theta = 0.78 * (-1) = -0.78 > q_max, nothing passes without exploration
    assert threshold(-1.0, 0.78, 0) == pytest.approx(-0.78)
    assert run("ACE", ctx(state=5), q, gate=True) == (-1, -1)
    # relative: theta = q_max - 0.22 |q_max| = -1.22, so the best key passes
    assert threshold(-1.0, 0.78, 1) == pytest.approx(-1.22)
    assert run("ACE", ctx(state=5), q, gate=True, mode=1) == (ACE, K["ACE"])
    assert run("ACB", ctx(state=5), q, gate=True, mode=1) == (-1, -1)


def test_row_threshold_by_hand():
    q = np.zeros((N_STATES, N_KEYS))
    q[3, :] = [0.1, 0.4, -0.2, 0.9, 0.3, 0.2, -1.0]  # best key in the middle of the row
    paper = GateConfig(theta_factor=0.5).params()
    assert row_threshold(q, 3, paper) == pytest.approx(0.45)
    q[4, :] = -np.arange(1.0, 8.0)  # every value negative: best -1.0
    assert row_threshold(q, 4, paper) == pytest.approx(-0.5)
    relative = GateConfig(theta_factor=0.5, threshold="relative").params()
    assert row_threshold(q, 4, relative) == pytest.approx(-1.5)


def test_gated_terminal_statuses():
    q = np.zeros((N_STATES, N_KEYS))
    rng = seed_words(0)
    p = GateConfig(epsilon=0.0).params()
    log = np.zeros((0, LOG_FIELDS))
    assert gated_terminal(4, 0, ctx(enemy=1), q, 0, p, rng, log, 0)[0] == SUCCESS  # CFE
    assert gated_terminal(5, 0, ctx(ally2=0), q, 0, p, rng, log, 0)[0] == FAILURE  # CFA
    assert gated_terminal(0, 0, ctx(), q, 0, p, rng, log, 0)[0] == RUNNING  # ACE


def test_td_update_by_hand():
    q = np.zeros((N_STATES, N_KEYS))
    q[7, 2] = 0.5
    q[9, :] = [0.1, 0.4, -0.2, 0.0, 0.3, 0.2, -1.0]
    td_update_keys(q, 7, 1 << 2, 1.5, 9, 0.1, 0.9, False)
    assert q[7, 2] == pytest.approx(0.5 + 0.1 * (1.5 + 0.9 * 0.4 - 0.5))
    # two keys share one target, taken before either changes; a terminal update does not bootstrap
    q[7, 0] = 0.2
    before = q.copy()
    td_update_keys(q, 9, 0b11, 1.0, 9, 0.1, 0.9, False)
    target = 1.0 + 0.9 * 0.4
    assert q[9, 0] == pytest.approx(0.1 + 0.1 * (target - 0.1)) and q[9, 1] == pytest.approx(0.4 + 0.1 * (target - 0.4))
    td_update_keys(q, 7, 1 << 0, -2.0, 9, 0.1, 0.9, True)
    assert q[7, 0] == pytest.approx(0.2 + 0.1 * (-2.0 - 0.2))
    assert np.array_equal(np.delete(q, [0, 1], axis=1)[[7, 9]], np.delete(before, [0, 1], axis=1)[[7, 9]])


def test_context_from_features():
    f = np.zeros(len(FEATURE_NAMES), dtype=np.float32)
    names = {n: i for i, n in enumerate(FEATURE_NAMES)}
    f[names["hp_ratio"]] = 0.5
    f[names["enemy0_exists"]] = 1
    f[names["enemy0_in_range"]] = 1
    f[names["ally_exists"]] = 1
    f[names["ally_dx"]] = np.float32(-3 / 16)
    f[names["ally_dy"]] = np.float32(1 / 16)
    f[names["building_exists"]] = 1
    f[names["enemy_in_sight"]] = 1
    c = np.zeros(N_CONTEXT, dtype=np.int64)
    context_from_features(f, 16, 16, c)
    # b_hp 1, b_enemy 1, b_inRange 1, b_allyDist 1 (distance 4), b_base 1
    assert c[CX_STATE] == (((1 * 2 + 1) * 2 + 1) * 3 + 1) * 2 + 1
    assert (c[CX_ENEMY], c[CX_ALLY2], c[CX_BUILDING], c[CX_MTCA], c[CX_DETECTED], c[CX_IN_RANGE], c[CX_IDLE]) == (
        1,
        0,
        1,
        MTCA_GO,
        1,
        1,
        1,
    )


def test_scored_trees_height_and_codes_match_deap_and_the_parser():
    import random

    from bt_gp import toolbox
    from bt_gp.primitives import ScoredTree

    random.seed(3)
    for ind in toolbox().population(60):
        assert isinstance(ind, ScoredTree)
        assert ind.height == gp.PrimitiveTree(ind).height
        assert list(ind.codes()) == parse(str(ind))
        assert np.array_equal(compile_tree(ind.codes()), compile_tree(str(ind)))


@pytest.mark.parametrize(
    "codes,message",
    [
        ([7, 0], "lacks children"),  # Selector2 with one child
        ([0, 1], "not exactly one tree"),
        ([21], "not a list of node codes"),  # one past the last code (ENEMY_STRONGER, 20)
        ([0.0], "not a list of node codes"),
        ([[7, 0, 1]], "not a list of node codes"),
        ([], "not exactly one tree"),
    ],
)
@pytest.mark.parametrize("reader", [compile_tree, height, to_string])
def test_malformed_code_lists_are_rejected(codes, message, reader):
    with pytest.raises(BTSyntaxError, match=message):
        reader(codes)


# ---- the gate's readings (GateConfig.credit / gate_conditions / fallback), worked by hand -----------------------
GUARDED = "Selector2(Sequence2(CFE, ACE), ACB)"  # nodes: 0 Selector2, 1 Sequence2, 2 CFE, 3 ACE, 4 ACB


def tick_mask(tree, c, q, **readings):
    """(action, credit mask as key names, decision log rows) of one gated tick without exploration."""
    log = np.zeros((2 * len(parse(tree)), LOG_FIELDS))
    a, mask, n = tick(
        compile_tree(tree), c, q, c[CX_STATE], GateConfig(epsilon=0.0, **readings).params(), seed_words(0), log
    )
    return int(a), {KEYS[k] for k in range(N_KEYS) if (mask >> k) & 1}, log[:n]


@pytest.mark.parametrize("credit,expected", [("decider", {"ACE"}), ("nominated", {"CFE", "ACE"}), ("last", {"ACE"})])
def test_credit_readings_with_an_empty_table(credit, expected):
    # q = 0: theta = 0, every judged terminal passes; CFE succeeds, ACE issues the order
    assert tick_mask(GUARDED, ctx(state=5), q_table(5), credit=credit)[:2] == (ACE, expected)


@pytest.mark.parametrize("credit,expected", [("decider", {"MTCA"}), ("nominated", {"CFE", "MTCA"}), ("last", {"CFE"})])
def test_credit_readings_when_the_fallback_decides(credit, expected):
    # Q(s, ACE) = 1: theta 0.78 blocks CFE (q_sel 0); an enemy detected out of range: the fallback MTCA
    q = q_table(5, ACE=1.0)
    assert tick_mask(GUARDED, ctx(state=5, detected=1), q, credit=credit)[:2] == (MTCA, expected)


@pytest.mark.parametrize("credit,expected", [("decider", set()), ("nominated", {"CFE", "ACB"}), ("last", {"ACB"})])
def test_credit_readings_without_an_order(credit, expected):
    # no enemy detected, so no fallback: CFE blocked, ACB blocked, the unit waits
    q = q_table(5, ACE=1.0)
    assert tick_mask(GUARDED, ctx(state=5), q, credit=credit)[:2] == (-1, expected)


def test_ungated_conditions_are_plain_predicates():
    q = q_table(5, ACE=1.0)  # would block CFE if it were gated
    a, keys, log = tick_mask(GUARDED, ctx(state=5, detected=1), q, credit="nominated", gate_conditions=False)
    assert (a, keys) == (ACE, {"ACE"})  # CFE succeeds unjudged; ACE passes (1 >= 0.78) and is the only key judged
    assert [int(r[LG_OUTCOME]) for r in log if r[LG_NODE] == 2] == [OUT_UNGATED]


@pytest.mark.parametrize("fallback,expected", [("failure", ACE), ("cancel", -1)])
def test_fallback_on_failure_or_only_on_cancel(fallback, expected):
    # ACB passes the gate (q = 0) but fails (no building); an enemy is detected in range
    c = ctx(state=5, building=0, detected=1, in_range=1)
    assert tick_mask("ACB", c, q_table(5), fallback=fallback)[0] == expected
    # a cancelled terminal falls back under both readings
    assert tick_mask("ACB", ctx(state=5, detected=1, in_range=1), q_table(5, ACE=1.0), fallback=fallback)[0] == ACE


def test_decision_log_of_a_tick():
    q = q_table(5, ACE=1.0)
    _, _, log = tick_mask(GUARDED, ctx(state=5, detected=1), q)
    rows = [(int(r[LG_NODE]), int(r[LG_STATUS]), int(r[LG_KEY]), int(r[LG_OUTCOME])) for r in log]
    assert rows == [
        (0, RUNNING, -1, OUT_UNGATED),  # Selector2: returns RUNNING (the order ends the tick)
        (1, RUNNING, -1, OUT_UNGATED),  # Sequence2
        (2, FAILURE, K["CFE"], OUT_BLOCK),  # CFE judged: q_sel 0 < theta 0.78
        (2, RUNNING, K["MTCA"], OUT_FALLBACK),
    ]  # the fallback MTCA issues the order
    assert log[2, LG_Q_SEL] == 0.0 and log[2, LG_THETA] == pytest.approx(0.78)
    # a tick without an order: the Sequence fails, the Selector tries ACB (blocked), both fail
    _, _, log = tick_mask(GUARDED, ctx(state=5), q)
    assert [(int(r[LG_NODE]), int(r[LG_STATUS])) for r in log] == [
        (0, FAILURE),
        (1, FAILURE),
        (2, FAILURE),
        (4, FAILURE),
    ]


class _ScriptedEnv:
    """A one-agent stand-in for the parallel env: an idle unit at reset, busy after its order, then it dies."""

    possible_agents: ClassVar[list[str]] = ["heavy_0"]

    def __init__(self, rewards):
        self.rewards = list(rewards)
        self.scenario = type("S", (), {"width": 16, "height": 16})()
        self.agents = []

    @staticmethod
    def _obs(busy):
        f = np.zeros(len(FEATURE_NAMES), dtype=np.float32)
        names = {n: i for i, n in enumerate(FEATURE_NAMES)}
        f[names["hp_ratio"]] = 1.0
        f[names["busy"]] = float(busy)
        f[names["enemy0_exists"]] = 1.0
        return {"observation": f}

    def reset(self, seed=None):
        self.agents = list(self.possible_agents)
        self.t = 0
        return {"heavy_0": self._obs(False)}, {"heavy_0": {}}

    def step(self, actions):
        r = self.rewards[self.t]
        self.t += 1
        dead = self.t == len(self.rewards)
        tally = {"cycle": self.t, "hp": [0, 1], "damage_dealt": [0, 4], "kills": [0, 1], "winner": 2 if dead else 0}
        info = dict.fromkeys(REWARD_KEYS, 0.0) | {"reward_self_damage": r, "alive": not dead} | flat_game(tally)
        if dead:
            self.agents = []
        return ({"heavy_0": self._obs(True)}, {"heavy_0": r}, {"heavy_0": dead}, {"heavy_0": False}, {"heavy_0": info})


def test_a_dying_unit_gets_a_terminal_update():
    controller = BTController("ACE", GateConfig(epsilon=0.0))
    controller.play(_ScriptedEnv([1.0, -5.0]), seed=0)
    s = int(np.flatnonzero(controller.q[:, K["ACE"]])[0])
    # tick 1: Q = 0.1 * (1 + 0.9 * 0) = 0.1; tick 2 (death): Q += 0.1 * (-5 - Q), no bootstrap
    assert controller.q[s, K["ACE"]] == pytest.approx(0.1 + 0.1 * (-5.0 - 0.1))
    assert np.count_nonzero(controller.q) == 1
