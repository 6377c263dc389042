"""Behaviour metrics (experiments.analysis.behaviour): hand-worked frames for each metric, and the held-out episodes
they are measured on are the held-out episodes of heldout.json."""

from __future__ import annotations

import numpy as np
import pytest

from bt_gp import Config, EnvConfig, GateConfig, heldout_evaluations
from bt_gp.evaluation.seeds import heldout_seed
from experiments.analysis.behaviour import Counts, episode_frames, tree_behaviour
from microrts_env.engine import layout as L

H, R, LT, B = (L.TYPE_NAMES.index(n) for n in ("Heavy", "Ranged", "Light", "Base"))
IDLE, NONE, MOVE, ATTACK = L.A_IDLE, L.A_NONE, L.A_MOVE, L.A_ATTACK


def f(*units) -> np.ndarray:
    """A frame from (player, type, x, y, alive, action, order) tuples."""
    return np.array(units, dtype=np.int64)


def metrics(*frames) -> dict:
    c = Counts()
    c.add_episode(list(frames))
    return c.metrics()


def test_heavy_front_and_ranged_behind():
    light, base = (1, LT, 10, 10, 1, IDLE, 0), (1, B, 14, 14, 1, IDLE, 0)
    m = metrics(
        f((0, H, 3, 3, 1, IDLE, 0), (0, R, 2, 2, 1, IDLE, 0), light, base),
        f((0, H, 3, 3, 1, IDLE, 0), (0, R, 2, 2, 1, IDLE, 0), light, base),  # d_R 16, d_H 14: front, +2
        f((0, H, 1, 1, 1, IDLE, 0), (0, R, 2, 2, 1, IDLE, 0), light, base),  # d_R 16, d_H 18: -2
        f((0, H, 1, 1, 1, IDLE, 0), (0, R, 2, 2, 0, IDLE, 0), light, base),
    )  # the Ranged died: not counted
    assert m["heavy_front_fraction"] == 0.5 and m["ranged_behind_distance"] == 0.0


def test_the_enemy_is_the_one_closest_to_the_ranged_first_on_ties_and_never_a_building():
    units = f(
        (0, H, 2, 4, 1, IDLE, 0),
        (0, R, 2, 2, 1, IDLE, 0),
        (1, B, 2, 3, 1, IDLE, 0),
        (1, LT, 2, 5, 1, IDLE, 0),
        (1, LT, 5, 2, 1, IDLE, 0),
    )
    # both Lights are 3 from the Ranged; the first (2,5) is 1 from the Heavy: 3 - 1 = +2 (the other would give -2)
    m = metrics(units, units)
    assert m["heavy_front_fraction"] == 1.0 and m["ranged_behind_distance"] == 2.0
    no_enemy = units.copy()
    no_enemy[3:, 4] = 0  # only the Base is left
    assert metrics(units, no_enemy)["heavy_front_fraction"] is None


def test_idle_fraction_counts_waits_and_cycles_without_an_action():
    def frames(*steps):
        return [f((0, R, 2, 2, 1, a, 0), (1, LT, 9, 9, alive, IDLE, 0)) for a, alive in steps]

    m = metrics(
        *frames(
            (IDLE, 1),
            (NONE, 1),  # t1: waits
            (MOVE, 1),  # t2: moves
            (IDLE, 1),  # t3: the move completed at the end of t3: moving
            (IDLE, 1),  # t4: no action at all: waiting
            (NONE, 0),  # t5: waits; the enemy dies in t5 but lived at its start: counted
            (NONE, 0),
        )
    )  # t6: no enemy at the start: not counted
    assert m["idle_fraction"] == pytest.approx(3 / 5)
    assert m["heavy_front_fraction"] is None and m["ranged_behind_distance"] is None  # no Heavy


def test_order_switch_rate_per_100_unit_cycles():
    aa_none, aa_attack, aa_idle, aa_near = L.AA_NONE, L.AA_ATTACK, L.AA_IDLE, L.AA_MOVE_NEAR
    a = [aa_none, aa_attack, aa_attack, aa_idle, aa_idle]
    b = [(aa_none, 1), (aa_none, 1), (aa_near, 1), (aa_near, 0), (aa_near, 0)]
    frames = [
        f((0, H, 3, 3, 1, IDLE, a[t]), (0, R, 2, 2, b[t][1], IDLE, b[t][0]), (1, LT, 9, 9, 1, IDLE, 0))
        for t in range(5)
    ]
    # the Heavy: 4 cycles, switches at t1 and t3; the Ranged: alive at both ends of t1, t2 only, a switch at t2
    assert metrics(*frames)["order_switch_rate"] == pytest.approx(100 * 3 / 6)


def test_counts_pool_episodes():
    one = [f((0, R, 2, 2, 1, NONE, 0), (1, LT, 9, 9, 1, IDLE, 0))] * 3  # 2 cycles, both waiting
    two = [f((0, R, 2, 2, 1, MOVE, 0), (1, LT, 9, 9, 1, IDLE, 0))] * 3  # 2 cycles, moving
    c = Counts()
    c.add_episode(one)
    c.add_episode(two)
    assert c.metrics()["idle_fraction"] == 0.5


@pytest.mark.parametrize("rl", [GateConfig(enabled=False), GateConfig()], ids=["gp", "gprl"])
def test_behaviour_episodes_are_the_heldout_episodes(rl):
    cfg = Config(lam=0.3 if rl.enabled else 0.0, rl=rl, env=EnvConfig(max_cycles=400), seed=4)
    tree = "Selector2(Sequence2(CFE, ACE), MTCA)"
    held = heldout_evaluations(tree, cfg, 4, 3)
    for k in range(3):
        frames = episode_frames(tree, cfg, heldout_seed(4, k))
        assert len(frames) == held[k].length + 1  # frame 0 and one per cycle of that very game
        red_alive = frames[-1][(frames[-1][:, 0] == 1), 4].sum()
        assert (held[k].wins == 1.0) == (red_alive == 0)
    m = tree_behaviour(tree, cfg, 4, 3)
    assert m["episodes"] == 3 and 0 <= m["heavy_front_fraction"] <= 1 and 0 <= m["idle_fraction"] <= 1


def test_a_waiting_tree_idles_more_than_the_rush():
    cfg = Config(lam=0.0, rl=GateConfig(enabled=False), env=EnvConfig(max_cycles=400))
    idle = tree_behaviour("IDLE", cfg, 0, 1)
    rush = tree_behaviour("Selector2(ACE, ACB)", cfg, 0, 1)
    assert idle["idle_fraction"] > 0.5 > rush["idle_fraction"]
    with pytest.raises(ValueError, match="behaviour episodes must be >= 1"):
        tree_behaviour("IDLE", cfg, 0, 0)
