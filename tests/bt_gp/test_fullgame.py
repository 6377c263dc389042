"""BTs that play the full game (``bt_gp.fullgame``): the full-game terminals' bits read from hand-built states, the
actuators' orders checked against what the unit-type table and the map say must happen, the compiled episode equal
to MicroRTS's plain loop through the ``Game`` API, the primitive set, the config checks and a short evolution run."""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import pytest
from deap import gp

from bt_gp import Config
from bt_gp.config import ConfigError
from bt_gp.evaluation.fitness import evaluate_tree, heldout_evaluations
from bt_gp.fullgame.context import fullgame_context, new_context
from bt_gp.fullgame.episode import (
    R_F_BASE,
    R_LENGTH,
    R_PRODUCED_BLUE,
    R_WINNER,
    FullGameEpisodes,
)
from bt_gp.fullgame.evaluation import OUTCOME_WEIGHT
from bt_gp.gate import GateConfig
from bt_gp.gate.context import CX_FG_BITS
from bt_gp.primitives import make_pset
from bt_gp.runs import rundir
from bt_gp.runs.evolution import run
from bt_gp.trees.nodes import CODE_OF, FULLGAME_KEYS, FULLGAME_TERMINALS, KEY_OF_CODE, TERMINALS, compile_tree
from experiments.commands.fullgame import score_against
from microrts_env import EpisodeSpec
from microrts_env.engine import layout as L
from microrts_env.engine.state import GameState

MAP8 = "maps/8x8/basesWorkers8x8.xml"  # Blue: Base (2,1), Worker (1,1), 5 resources; Resource (0,0) of 20


def bits_of(state: GameState, u: int) -> set[str]:
    ctx = new_context()
    fullgame_context(state.arrays, u, ctx)
    return {name for name in FULLGAME_TERMINALS if (int(ctx[CX_FG_BITS]) >> CODE_OF[name]) & 1}


def blue(state: GameState, kind: int) -> int:
    return blue_units(state, kind)[0]


def test_the_terminals_bits_at_the_start_of_basesworkers8x8():
    state = GameState.from_scenario(EpisodeSpec(MAP8).game_scenario)
    utt = state.utt
    assert utt[L.BARRACKS, L.T_COST] == 5 and utt[L.BASE, L.T_COST] == 10 and utt[L.WORKER, L.T_COST] == 1
    # the Base trains Workers (5 >= 1), cannot attack, move, harvest or build; HAS_RES (5 >= a Worker's 1)
    assert bits_of(state, blue(state, L.BASE)) == {"IDLE", "TRAIN_WORKER", "HAS_RES"}
    # the Worker attacks, moves, harvests (a Resource and the Base exist), builds a Barracks (5) but not a Base (10)
    assert bits_of(state, blue(state, L.WORKER)) == {
        "ACE",
        "ACB",
        "MTCA",
        "IDLE",
        "HARVEST",
        "BUILD_BARRACKS",
        "HAS_RES",
    }
    state.glob[L.G_RES] = 0  # no resources: no Train, no Build, no HAS_RES
    assert bits_of(state, blue(state, L.WORKER)) == {"ACE", "ACB", "MTCA", "IDLE", "HARVEST"}
    red_worker = int(np.flatnonzero((state.units[:, L.U_PLAYER] == 1) & (state.units[:, L.U_TYPE] == L.WORKER))[0])
    state.units[red_worker, L.U_HP] = 2  # Red's army (its Worker) now has more hp than Blue's (1)
    assert "ENEMY_STRONGER" in bits_of(state, blue(state, L.BASE))
    state.units[blue(state, L.WORKER), L.U_TYPE] = L.BARRACKS  # pretend the Worker is a Barracks: HAS_BARRACKS
    assert "HAS_BARRACKS" in bits_of(state, blue(state, L.BASE))


def play(tree: str, opponent: str = "PassiveAI", max_cycles: int = 600, gate: GateConfig | None = None):
    games = FullGameEpisodes(EpisodeSpec(MAP8, opponent=opponent, max_cycles=max_cycles))
    row = games.play(compile_tree(tree), gate or GateConfig(), 3)
    return row, games.state


def blue_units(state: GameState, kind: int) -> list[int]:
    u = state.units
    return np.flatnonzero((u[:, L.U_ALIVE] == 1) & (u[:, L.U_PLAYER] == 0) & (u[:, L.U_TYPE] == kind)).tolist()


def test_train_worker_fills_the_bases_free_neighbours():
    """Only the Base can TRAIN_WORKER; its Workers then stand still (every terminal fails for them), so it trains
    until its free neighbour cells (3 of 4: the Worker stands on its left) are taken: 3 Workers, 3 resources."""
    row, state = play("TRAIN_WORKER")
    assert row[R_PRODUCED_BLUE] == 3 and len(blue_units(state, L.WORKER)) == 4
    assert state.glob[L.G_RES] == 5 - 3
    assert row[R_WINNER] == -1 and row[R_LENGTH] == 600  # PassiveAI never loses its units: a time-out


def test_an_actuator_that_does_not_apply_fails_and_the_selector_goes_on():
    """ACE fails for the Base (it cannot attack), so Selector2 reaches TRAIN_WORKER; the Worker attacks instead."""
    row, _ = play("Selector2(ACE, TRAIN_WORKER)", max_cycles=60)
    assert row[R_PRODUCED_BLUE] >= 1


def test_harvest_brings_resources_home():
    """HARVEST alone: the Worker walks to the Resource at (0,0), harvests and returns to the Base; the Base's HARVEST
    fails, so it waits. Each trip brings a Worker's harvest amount (1)."""
    row, state = play("HARVEST", max_cycles=400)
    assert row[R_PRODUCED_BLUE] == 0
    resource = int(np.flatnonzero(state.units[:, L.U_TYPE] == L.RESOURCE)[0])
    gathered = 20 - int(state.units[resource, L.U_RES])
    assert (
        gathered > 5 and state.glob[L.G_RES] + int(state.units[blue_units(state, L.WORKER)[0], L.U_RES]) == 5 + gathered
    )


def test_build_barracks_then_train_lights_from_harvested_resources():
    """The Worker builds a Barracks (5 resources, all Blue has), then harvests; the Barracks trains a Light (cost
    2) whenever Blue has 2; the Base has nothing to do."""
    tree = "Selector3(TRAIN_LIGHT, Sequence2(HAS_BARRACKS, HARVEST), BUILD_BARRACKS)"
    row, state = play(tree, max_cycles=1500)
    assert len(blue_units(state, L.BARRACKS)) == 1
    lights = blue_units(state, L.LIGHT)
    assert len(lights) >= 1 and row[R_PRODUCED_BLUE] == 1 + len(lights)


@pytest.mark.parametrize("opponent", ["WorkerRush", "LightRush", "RandomBiasedAI"])
@pytest.mark.parametrize("gate_on", [False, True])
def test_the_compiled_episode_equals_the_plain_game_loop(opponent, gate_on):
    """Random full-game trees: one compiled call (jumping over quiet stretches) gives the result row and the final
    Q-table of MicroRTS's plain loop stepped through the ``Game`` API."""
    pset = make_pset("fullgame")
    random.seed(7)
    games = FullGameEpisodes(EpisodeSpec(MAP8, opponent=opponent, max_cycles=800))
    gate = GateConfig(enabled=gate_on, epsilon=0.3)
    for k in range(6):
        tree = compile_tree(str(gp.PrimitiveTree(gp.genHalfAndHalf(pset, 1, 4))))
        fused = games.play(tree, gate, 11 + k)
        table = games.table.copy()
        stepped = games.play(tree, gate, 11 + k, stepwise=True)
        assert fused.tolist() == stepped.tolist(), k
        assert np.array_equal(table, games.table), k
        assert (np.abs(table).sum() > 0) == (gate_on and fused[R_LENGTH] > 0) or not gate_on


def test_the_fullgame_primitive_set_and_keys():
    pset = make_pset("fullgame")
    assert {t.name for t in pset.terminals[pset.ret]} == set(FULLGAME_TERMINALS)
    assert {t.name for t in make_pset().terminals[make_pset().ret]} == set(TERMINALS)
    assert [FULLGAME_KEYS[KEY_OF_CODE[CODE_OF[name]]] for name in FULLGAME_TERMINALS] == list(FULLGAME_TERMINALS)
    with pytest.raises(ValueError, match="primitives must be one of 'paper', 'fullgame', got 'economy'"):
        make_pset("economy")


def fullgame_config(**kw) -> Config:
    data = {
        "primitives": "fullgame",
        "population": 6,
        "generations": 1,
        "elites": 1,
        "episodes": 2,
        "backend": "serial",
        "env": {"scenario": MAP8, "opponents": ["WorkerRush", "LightRush"], "max_cycles": 600},
        "rl": {"enabled": True},
    }
    data.update(kw)
    return Config.from_dict(data)


def test_config_checks():
    with pytest.raises(ConfigError, match="primitives must be one of 'paper', 'fullgame', got 'x'"):
        Config(primitives="x")
    with pytest.raises(ConfigError, match=r"needs rl\.kind = 'tabular', got 'dqn'"):
        fullgame_config(rl={"enabled": True, "kind": "dqn"})
    with pytest.raises(ConfigError, match=r"does not support rl\.inherit_q"):
        fullgame_config(rl={"enabled": True, "inherit_q": True})
    with pytest.raises(ValueError, match="has full-game terminals: they need primitives = 'fullgame'"):
        evaluate_tree("Selector2(HARVEST, ACE)", Config(backend="serial"), 1)


def test_the_fitness_and_the_heldout_episodes():
    config = fullgame_config()
    tree = "Selector3(TRAIN_WORKER, Sequence2(HAS_RES, HARVEST), ACE)"
    e = evaluate_tree(tree, config, 5)
    assert config.lam == 0.3  # the default: the gate's total reward counts too
    assert e.fitness == pytest.approx(e.f_base + OUTCOME_WEIGHT * e.components["outcome"] + 0.3 * e.total_reward)
    assert evaluate_tree(tree, config.replace(fused=False), 5) == e  # the Game-API path: the same numbers
    one = heldout_evaluations(tree, config, 3, episodes=3)
    assert [h.seed for h in one] == [h.seed for h in heldout_evaluations(tree, config, 3, episodes=3)]
    assert all(h.wins in (0.0, 1.0) for h in one)


def test_a_short_fullgame_run_and_its_resume(tmp_path):
    config = fullgame_config(generations=2, checkpoint_every=1)
    first = run(config, tmp_path / "a")
    names = set(FULLGAME_TERMINALS) | {"Selector2", "Selector3", "Sequence2", "Sequence3"}
    assert all({node.name for node in ind} <= names for ind in first.population)
    assert first.rows[-1]["gen"] == 2 and (tmp_path / "a" / "best.json").exists()
    again = run(config, tmp_path / "b")
    assert [r["best_tree"] for r in again.rows] == [r["best_tree"] for r in first.rows]
    assert [r["best_fitness"] for r in again.rows] == [r["best_fitness"] for r in first.rows]
    assert first.rows[-1]["best_f_base"] == again.rows[-1]["best_f_base"] and R_F_BASE == 0


RESULTS = Path(__file__).parents[2] / "docs" / "results"


@pytest.mark.parametrize(
    "campaign, newest",
    [("fullgame_bt", False), ("fullgame_bt_g500", True)],
    ids=["g100-first-runs", "g500-last-runs"],
)
def test_the_recorded_campaigns_win_rates_replay(campaign, newest):
    """docs/results/fullgame_bt (its first recorded entry of each arm and opponent family) and fullgame_bt_g500 (its
    last, from the runs of seed 10) re-played with the public API from their run's config.toml give the recorded
    held-out rates."""
    recorded = RESULTS / campaign / "fullgame_heldout.json"
    if not recorded.is_file():
        pytest.skip(f"no recorded full-game campaign {campaign}")
    entries = json.loads(recorded.read_text())
    picked = {}
    for e in reversed(entries) if newest else entries:
        picked.setdefault((e["arm"], e["opponent"] in ("WorkerRush", "LightRush")), e)
    for e in picked.values():
        config = rundir.read_config(recorded.parent / e["run"])
        got = score_against(e["tree"], config, e["opponent"], e["games"])
        assert got == {k: e[k] for k in got}, e["run"]
