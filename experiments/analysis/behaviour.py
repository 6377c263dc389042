"""Behaviour metrics for the paper's qualitative claims (its Section 4.7 and conclusion: "Heavy units charge
forward to absorb damage while Ranged units maintain distance and fire"; GP-only "switching unpredictably between
attacking and idling"), measured on held-out episodes of a tree through the env API.

An episode is seen as frames: the units' state after the env's reset (frame 0) and after every step (frame t, the
end of game cycle t); each frame is :data:`FRAME_COLUMNS` per unit, in unit-list order. Cycle t (t >= 1) is the
pair (frame t-1, frame t). *Enemies* are Red units that are not buildings (Base, Barracks), the units the actuator
ACE targets; *Blue units* are Blue units that can move (the env's agents). *The Heavy* and *the Ranged* are the
first Blue Heavy and the first Blue Ranged in unit-list order. Distances are Manhattan, in cells.

- ``heavy_front_fraction``: among the cycles whose end frame has the Heavy, the Ranged and an enemy alive, the
  share in which the Heavy is strictly closer than the Ranged to *e*, the living enemy closest to the Ranged
  (first in unit-list order on ties; Table 2's formation term uses the same enemy).
- ``ranged_behind_distance``: over the same cycles, the mean of ``d(Ranged, e) - d(Heavy, e)``: how many cells
  farther from the enemy the Ranged stands than the Heavy (negative: the Ranged is in front).
- ``idle_fraction``: among the Blue unit-cycles whose unit is alive at the end of the cycle and with an enemy
  alive at its start, the share the unit spent waiting: its action *during* the cycle is a wait (NONE) or there is
  none. The action during cycle t is the unit's action in frame t, or, when frame t shows it idle (its action
  completed at the end of cycle t, or it had none), its action in frame t-1; every action of the MicroRTS unit
  tables lasts at least 5 cycles, so an action that starts in a cycle is still running at its end.
- ``order_switch_rate``: changes of order kind per 100 unit-cycles, over the Blue unit-cycles whose unit is alive
  at both ends of the cycle. A unit's order kind in a frame is its abstract action (Attack, Idle, MoveNear, or
  none = waiting), which the unit keeps between its primitive actions; a change is a different kind in frame t
  than in frame t-1.

Three more read the whole team, for scenarios of many units (docs/envs.md, "Scenarios": the large battles).
*Melee units* are the Blue units that are not Rangeds; *the enemy centroid* of a frame is the mean ``(x, y)`` of
its living enemies (a point between cells; its Manhattan distance to a unit is real-valued).

- ``front_line_fraction``: among the melee unit-cycles whose end frame has that melee unit, at least one Blue
  Ranged and an enemy alive, the share in which the melee unit is strictly closer to the enemy centroid than every
  living Blue Ranged. With the paper's two units it asks whether the Heavy stands in front of the Ranged.
- ``focus_fire_fraction``: among the attacks Blue units executed on enemies (the engine's attack events whose
  victim is a Red unit, buildings included, one per executed attack), the share on a victim that another Blue unit
  also attacked within :data:`FOCUS_WINDOW` cycles (``|t - t'| <= FOCUS_WINDOW``, either order).
- ``spread_cells``: over the cycles whose end frame has at least two Blue units alive, the mean (over cycles) of
  the living Blue units' mean Manhattan distance to their own centroid, in cells: 0 for a team on one cell,
  about half its width for a line.

Each metric pools the counts of all episodes (a ratio of sums); it is None when no cycle qualifies (a scenario
without a Heavy or a Ranged, say). ``behaviour.json`` (written by ``python -m experiments report``) holds one
object per run: ``run``, ``config``, ``seed``, ``episodes`` and the seven metrics of its final best tree.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_gp.config import Config
from bt_gp.evaluation.seeds import derive_seed, heldout_seed
from bt_gp.evaluation.shim import BTController, make_env
from microrts_env.engine import layout as L

METRICS = (
    "heavy_front_fraction",
    "ranged_behind_distance",
    "idle_fraction",
    "order_switch_rate",
    "front_line_fraction",
    "focus_fire_fraction",
    "spread_cells",
)
FOCUS_WINDOW = 10
"""Cycles within which two Blue units' attacks on one victim count as focused fire (twice the attack time of the
unit tables' Lights, Heavies and Rangeds, 5 cycles)."""
FRAME_COLUMNS = (L.U_PLAYER, L.U_TYPE, L.U_X, L.U_Y, L.U_ALIVE, L.U_A_TYPE, L.U_AA_TYPE)
PLAYER, TYPE, X, Y, ALIVE, ACTION, ORDER = range(len(FRAME_COLUMNS))  # columns of a frame
HEAVY, RANGED = L.TYPE_NAMES.index("Heavy"), L.TYPE_NAMES.index("Ranged")
BUILDINGS = (L.TYPE_NAMES.index("Base"), L.TYPE_NAMES.index("Barracks"))


def frame(units: np.ndarray) -> np.ndarray:
    """The frame of an engine unit array (``GameState.units``): a copy of its :data:`FRAME_COLUMNS`."""
    return units[:, FRAME_COLUMNS].copy()


@dataclass
class Counts:
    """The pooled counts behind the metrics (see the module docstring); add episodes, then :meth:`metrics`."""

    formation_cycles: int = 0
    heavy_front: int = 0
    behind_sum: int = 0
    idle_cycles: int = 0
    waiting: int = 0
    order_cycles: int = 0
    switches: int = 0
    melee_cycles: int = 0
    front_line: int = 0
    attacks: int = 0
    focused: int = 0
    spread_cycles: int = 0
    spread_sum: float = 0.0

    def add_episode(self, frames: Sequence[np.ndarray], attacks: Sequence[np.ndarray] | None = None) -> None:
        """Count every cycle (consecutive frame pair) of one episode. ``attacks[t - 1]`` (optional: without it no
        attack is counted) holds the attacks executed in cycle t as ``(attacker, victim)`` rows of unit indices
        (:func:`cycle_attacks`)."""
        if not frames:
            return
        if attacks is not None:
            self._add_attacks(frames[0], attacks)
        first = frames[0]
        blue = (first[:, PLAYER] == 0) & (first[:, TYPE] != BUILDINGS[0]) & (first[:, TYPE] != BUILDINGS[1])
        enemy = (first[:, PLAYER] == 1) & (first[:, TYPE] != BUILDINGS[0]) & (first[:, TYPE] != BUILDINGS[1])
        heavy = _first(blue & (first[:, TYPE] == HEAVY))
        ranged = _first(blue & (first[:, TYPE] == RANGED))
        for prev, cur in itertools.pairwise(frames):
            alive_now = cur[:, ALIVE] == 1
            enemies_now = np.flatnonzero(enemy & alive_now)
            if heavy >= 0 and ranged >= 0 and alive_now[heavy] and alive_now[ranged] and len(enemies_now):
                d_ranged = _distance(cur, ranged, enemies_now)
                e = enemies_now[int(np.argmin(d_ranged))]
                behind = int(d_ranged.min()) - int(_distance(cur, heavy, np.array([e]))[0])
                self.formation_cycles += 1
                self.heavy_front += behind > 0
                self.behind_sum += behind
            units = np.flatnonzero(blue & alive_now)
            if (enemy & (prev[:, ALIVE] == 1)).any():
                during = np.where(cur[units, ACTION] == L.A_IDLE, prev[units, ACTION], cur[units, ACTION])
                self.idle_cycles += len(units)
                self.waiting += int(np.isin(during, (L.A_NONE, L.A_IDLE)).sum())
            both = units[prev[units, ALIVE] == 1]
            self.order_cycles += len(both)
            self.switches += int((cur[both, ORDER] != prev[both, ORDER]).sum())
            self._add_team_frame(cur, units, enemies_now)

    def _add_team_frame(self, cur: np.ndarray, units: np.ndarray, enemies: np.ndarray) -> None:
        """The front-line and spread counts of one end frame (``units``: the living Blue units, ``enemies``: the
        living enemies)."""
        if len(units) >= 2:
            xy = cur[units][:, [X, Y]].astype(float)
            self.spread_cycles += 1
            self.spread_sum += float(np.abs(xy - xy.mean(axis=0)).sum(axis=1).mean())
        rangeds = units[cur[units, TYPE] == RANGED]
        melee = units[cur[units, TYPE] != RANGED]
        if not (len(rangeds) and len(melee) and len(enemies)):
            return
        centroid = cur[enemies][:, [X, Y]].astype(float).mean(axis=0)

        def to_centroid(group: np.ndarray) -> np.ndarray:
            return np.abs(cur[group][:, [X, Y]] - centroid).sum(axis=1)

        self.melee_cycles += len(melee)
        self.front_line += int((to_centroid(melee) < to_centroid(rangeds).min()).sum())

    def _add_attacks(self, first: np.ndarray, attacks: Sequence[np.ndarray]) -> None:
        """The focus-fire counts of one episode's attacks (``first``: its frame 0, for the units' owners)."""
        by_victim: dict[int, list[tuple[int, int]]] = {}  # victim -> its Blue attacks (cycle, attacker)
        for t, rows in enumerate(attacks):
            for a, v in rows:
                if first[a, PLAYER] == 0 and v >= 0 and first[v, PLAYER] == 1:
                    by_victim.setdefault(int(v), []).append((t, int(a)))
        for hits in by_victim.values():
            for t, a in hits:
                self.attacks += 1
                self.focused += any(a2 != a and abs(t2 - t) <= FOCUS_WINDOW for t2, a2 in hits)

    def metrics(self) -> dict[str, float | None]:
        """The metrics (fractions in [0, 1], distances in cells, a rate per 100 unit-cycles; None when no cycle
        qualifies)."""

        def ratio(a: float, b: int, scale: float = 1.0) -> float | None:
            return scale * a / b if b else None

        return {
            "heavy_front_fraction": ratio(self.heavy_front, self.formation_cycles),
            "ranged_behind_distance": ratio(self.behind_sum, self.formation_cycles),
            "idle_fraction": ratio(self.waiting, self.idle_cycles),
            "order_switch_rate": ratio(self.switches, self.order_cycles, 100.0),
            "front_line_fraction": ratio(self.front_line, self.melee_cycles),
            "focus_fire_fraction": ratio(self.focused, self.attacks),
            "spread_cells": ratio(self.spread_sum, self.spread_cycles),
        }


def _first(mask: np.ndarray) -> int:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if len(hits) else -1


def _distance(f: np.ndarray, u: int, others: np.ndarray) -> np.ndarray:
    return np.abs(f[others, X] - f[u, X]) + np.abs(f[others, Y] - f[u, Y])


def cycle_attacks(state: Any) -> np.ndarray:
    """The attacks the last ``cycle()`` of an engine state (``GameState.state``) executed that hit a unit:
    ``(attacker, victim)`` rows of unit indices, in engine order."""
    events = state.events[: state.glob[L.G_N_EVENTS]]
    return events[events[:, L.E_VICTIM] >= 0][:, [L.E_BY, L.E_VICTIM]].copy()


def episode_record(tree: str, config: Config, seed: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The frames of one episode of ``tree`` through the env API (``BTController.play``'s observer) and the
    attacks of each of its cycles (:func:`cycle_attacks`; ``attacks[t - 1]`` for cycle t), seeded as a one-episode
    ``evaluate_tree(tree, config, seed)`` seeds it (so it is that evaluation's game)."""
    frames: list[np.ndarray] = []
    attacks: list[np.ndarray] = []

    def observe(env: Any) -> None:
        if frames:
            attacks.append(cycle_attacks(env.game.state))
        frames.append(frame(env.game.state.units))

    BTController(tree, config.gate()).play(make_env(config.env.spec()), derive_seed(seed, 0), observer=observe)
    return frames, attacks


def episode_frames(tree: str, config: Config, seed: int) -> list[np.ndarray]:
    """The frames of :func:`episode_record`'s episode."""
    return episode_record(tree, config, seed)[0]


def tree_behaviour(tree: str, config: Config, run_seed: int, episodes: int = 20) -> dict[str, Any]:
    """The metrics of ``tree`` pooled over the first ``episodes`` held-out episodes of a run seeded
    ``run_seed`` (episode k is ``heldout_evaluations``' episode k); a deterministic config
    (:meth:`Config.deterministic`) plays one, since every episode is that game. Also ``episodes``."""
    if episodes < 1:
        raise ValueError(f"behaviour episodes must be >= 1, got {episodes}")
    counts = Counts()
    for k in range(1 if config.deterministic() else episodes):
        counts.add_episode(*episode_record(tree, config, heldout_seed(run_seed, k)))
    return {"episodes": episodes, **counts.metrics()}


def behaviour_entry(args: tuple[str, Config, int]) -> dict[str, Any]:
    """``(tree, config, episodes) -> tree_behaviour(tree, config, config.seed, episodes)`` (a pool job)."""
    tree, config, episodes = args
    return tree_behaviour(tree, config, config.seed, episodes)
