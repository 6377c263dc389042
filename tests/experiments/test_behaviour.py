"""Behaviour metrics (experiments.analysis.behaviour): hand-worked frames for each metric, and the held-out episodes
they are measured on are the held-out episodes of heldout.json."""

from __future__ import annotations

import numpy as np
import pytest

from bt_gp import Config, EnvConfig, GateConfig, heldout_evaluations
from bt_gp.evaluation.seeds import heldout_seed
from experiments.analysis.behaviour import FOCUS_WINDOW, Counts, episode_frames, episode_record, tree_behaviour
from microrts_env.engine import layout as L

H, R, LT, B = (L.TYPE_NAMES.index(n) for n in ("Heavy", "Ranged", "Light", "Base"))
IDLE, NONE, MOVE, ATTACK = L.A_IDLE, L.A_NONE, L.A_MOVE, L.A_ATTACK


def f(*units) -> np.ndarray:
    """A frame from (player, type, x, y, alive, action, order) tuples."""
    return np.array(units, dtype=np.int64)


def metrics(*frames, attacks=None) -> dict:
    c = Counts()
    c.add_episode(list(frames), attacks)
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


def test_front_line_counts_melee_units_closer_to_the_enemy_centroid_than_every_ranged():
    """Enemy Lights (10,10) and (10,12): centroid (10,11) (the Base is no enemy). Cycle 1: Heavy 15, Light 11 from
    it, the Rangeds 17 and 21: both melee units in front. Cycle 2: the second Ranged moved to (6,6), 9 away: neither
    is in front. Cycle 3: no Ranged alive: not counted."""
    enemies = ((1, LT, 10, 10, 1, IDLE, 0), (1, LT, 10, 12, 1, IDLE, 0), (1, B, 14, 14, 1, IDLE, 0))

    def frame_with(r2, alive=1):
        return f(
            (0, H, 3, 3, 1, IDLE, 0),
            (0, LT, 5, 5, 1, IDLE, 0),
            (0, R, 2, 2, alive, IDLE, 0),
            (0, R, *r2, alive, IDLE, 0),
            *enemies,
        )

    m = metrics(frame_with((0, 0)), frame_with((0, 0)), frame_with((6, 6)), frame_with((6, 6), alive=0))
    assert m["front_line_fraction"] == 0.5
    assert m["heavy_front_fraction"] == 1.0  # the first Heavy against the first Ranged (2,2): 16 > 14, twice


def test_spread_is_the_mean_distance_to_the_team_centroid():
    """Cycle 1: (0,0) and (4,0), 2 cells each from (2,0); cycle 2: (0,0) and (0,1), half a cell each; cycle 3:
    one unit alive, not counted. Mean (2 + 0.5) / 2."""
    enemy = (1, LT, 9, 9, 1, IDLE, 0)
    frames = [
        f((0, H, 0, 0, 1, IDLE, 0), (0, R, 4, 0, 1, IDLE, 0), enemy),
        f((0, H, 0, 0, 1, IDLE, 0), (0, R, 4, 0, 1, IDLE, 0), enemy),
        f((0, H, 0, 0, 1, IDLE, 0), (0, R, 0, 1, 1, IDLE, 0), enemy),
        f((0, H, 0, 0, 1, IDLE, 0), (0, R, 0, 1, 0, IDLE, 0), enemy),
    ]
    assert metrics(*frames)["spread_cells"] == pytest.approx(1.25)
    assert metrics(frames[0], frames[3])["spread_cells"] is None


def test_focus_fire_counts_attacks_on_a_victim_another_unit_hit_within_the_window():
    """Blue 0, 1, 2 against Red Lights 3, 4 and the Red Base 5, over 30 cycles. Blue-on-Red attacks: 0->3 at
    cycle 1 and 1->3 at 5 (focused, 4 apart); 2->4 at 20 and 0->4 at 30 (focused, exactly the window apart); 0->3
    at 25 (alone: the other attack on 3 is 20 cycles away, and the one at cycle 1 is its own attacker's); 1->5 at 26
    and 2->5 at 30 (focused: buildings count). Red's attack 3->0 and Blue's hit on Blue 1 are not Blue attacks on
    enemies. 6 focused of 7."""
    assert FOCUS_WINDOW == 10
    units = f(
        (0, H, 1, 1, 1, IDLE, 0),
        (0, R, 0, 0, 1, IDLE, 0),
        (0, LT, 2, 2, 1, IDLE, 0),
        (1, LT, 3, 3, 1, IDLE, 0),
        (1, LT, 4, 4, 1, IDLE, 0),
        (1, B, 6, 6, 1, IDLE, 0),
    )
    hits = {
        1: [(0, 3)],
        2: [(3, 0), (2, 1)],
        5: [(1, 3)],
        20: [(2, 4)],
        25: [(0, 3)],
        26: [(1, 5)],
        30: [(2, 5), (0, 4)],
    }
    attacks = [np.array(hits.get(t, np.zeros((0, 2))), dtype=np.int64).reshape(-1, 2) for t in range(1, 31)]
    m = metrics(*[units] * 31, attacks=attacks)
    assert m["focus_fire_fraction"] == pytest.approx(6 / 7)
    assert metrics(*[units] * 31)["focus_fire_fraction"] is None  # no attacks given, none counted


def test_a_large_battle_records_every_attack_that_destroyed_an_enemy():
    """On ``melee12x12`` (12 a side) every Red unit dead at the end is the victim of a recorded Blue attack, and
    the team metrics are measured."""
    cfg = Config(lam=0.0, rl=GateConfig(enabled=False), env=EnvConfig(scenario="melee12x12", max_cycles=300))
    frames, attacks = episode_record("Selector2(ACE, MTCA)", cfg, 3)
    assert len(attacks) == len(frames) - 1
    dead_red = set(np.flatnonzero((frames[-1][:, 0] == 1) & (frames[-1][:, 4] == 0)))
    assert dead_red and dead_red <= {int(v) for rows in attacks for a, v in rows if frames[0][a, 0] == 0}
    m = tree_behaviour("Selector2(ACE, MTCA)", cfg, 3, 1)
    assert 0 <= m["front_line_fraction"] <= 1 and 0 < m["focus_fire_fraction"] <= 1 and m["spread_cells"] > 0
