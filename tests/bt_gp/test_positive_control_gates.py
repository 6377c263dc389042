"""The positive control's gates (docs/results/positive_control): the oracle (``rl.oracle_veto``, a fixed table per
drawn layout) and the hand-written ``patience`` learner give the same episodes on the fused path and through the
env API, score what the control was built for on the pens, and refuse settings that would not mean what they say."""

from __future__ import annotations

import random

import pytest

import bt_gp
from bt_gp import Config, ConfigError, EnvConfig, GateConfig, evaluate_tree
from bt_gp.evaluation.fused import FusedEvaluator
from bt_gp.evaluation.shim import make_env
from microrts_env import EpisodeSpec
from tests.helpers import assert_fused_plays_the_env_apis_episodes

PENS = ("pens_base_open", "pens_units_open")
SPEC = EpisodeSpec(scenarios=PENS, random_start=True, start_jitter=1, max_cycles=1000)
ORACLE = GateConfig(alpha=0.0, epsilon=0.0, oracle_veto=["ACE", ""])
PATIENCE = GateConfig(kind="patience", epsilon=0.0, credit="decider")
HAND = ["Selector2(ACE, ACB)", "Selector2(ACB, ACE)", "Selector3(ACE, MTCA, ACB)", "ACE", "ACB"]


def _trees(n: int) -> list[str]:
    random.seed(39)
    return HAND + [str(ind) for ind in bt_gp.toolbox().population(n)]


@pytest.mark.parametrize(
    "gate",
    [ORACLE, PATIENCE, GateConfig(kind="patience", epsilon=0.2, credit="decider", patience=50, progress=0.0)],
    ids=["oracle", "patience", "patience-exploring"],
)
def test_the_fused_path_plays_the_env_apis_episodes(gate):
    assert_fused_plays_the_env_apis_episodes(SPEC, gate, _trees(8), first_seed=300)


def test_the_oracle_and_the_patience_gate_lift_the_ace_first_tree_in_both_layouts():
    """On the tree that nominates the unit target first, the oracle (ACE vetoed where the Workers are sealed) and
    the patience gate (not told the layout) both score the best of each layout: the Base's 6 with the Base pen open,
    4 with the Worker pen open; with the gate off the tree is stuck on the sealed Workers in the first."""
    env, fused = make_env(SPEC), FusedEvaluator(SPEC)
    per_layout: dict[str, dict[int, set[float]]] = {"off": {}, "oracle": {}, "patience": {}}
    for name, gate in (("off", GateConfig(enabled=False)), ("oracle", ORACLE), ("patience", PATIENCE)):
        for seed in range(12):
            f_base = fused.play("Selector2(ACE, ACB)", gate, seed).f_base
            env.reset(seed=seed)
            per_layout[name].setdefault(env.scenario_index, set()).add(f_base)
    assert per_layout["off"] == {0: {-14.0}, 1: {4.0}}
    assert per_layout["oracle"] == per_layout["patience"] == {0: {6.0}, 1: {4.0}}


def test_evaluate_tree_is_the_same_on_both_paths_with_the_control_gates():
    env = EnvConfig(scenarios=list(PENS), random_start=True, start_jitter=1, max_cycles=600)
    for tree in _trees(3):
        for rl in (ORACLE, PATIENCE):
            c = Config(lam=0.3, episodes=3, rl=rl, env=env)
            assert evaluate_tree(tree, c, 5) == evaluate_tree(tree, c.replace(fused=False), 5)


@pytest.mark.parametrize(
    "rl,message",
    [
        ({"kind": "patience", "credit": "decider", "patience": 0}, r"rl\.patience must be >= 1"),
        ({"oracle_veto": ["ACE", ""]}, r"rl\.oracle_veto is a fixed table"),
        ({"alpha": 0.0, "epsilon": 0.0, "oracle_veto": ["CFE", ""]}, r"rl.oracle_veto names actuator keys"),
        ({"alpha": 0.0, "epsilon": 0.0, "oracle_veto": ["ACE"]}, r"one entry per layout of env.scenarios \(2\)"),
    ],
)
def test_bad_control_settings_name_their_key(rl, message):
    with pytest.raises(ConfigError, match=message):
        Config.from_dict({"env": {"scenarios": list(PENS)}, "rl": rl})


def test_an_oracle_needs_a_layout_list():
    with pytest.raises(ValueError, match=r"rl\.oracle_veto has 2 entries for the 0 layouts"):
        FusedEvaluator(EpisodeSpec()).play("ACE", ORACLE, seed=1)
