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

Each metric pools the counts of all episodes (a ratio of sums); it is None when no cycle qualifies (a scenario
without a Heavy or a Ranged, say). ``behaviour.json`` (written by ``python -m experiments report``) holds one
object per run: ``run``, ``config``, ``seed``, ``episodes`` and the four metrics of its final best tree.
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

METRICS = ("heavy_front_fraction", "ranged_behind_distance", "idle_fraction", "order_switch_rate")
FRAME_COLUMNS = (L.U_PLAYER, L.U_TYPE, L.U_X, L.U_Y, L.U_ALIVE, L.U_A_TYPE, L.U_AA_TYPE)
PLAYER, TYPE, X, Y, ALIVE, ACTION, ORDER = range(len(FRAME_COLUMNS))  # columns of a frame
HEAVY, RANGED = L.TYPE_NAMES.index("Heavy"), L.TYPE_NAMES.index("Ranged")
BUILDINGS = (L.TYPE_NAMES.index("Base"), L.TYPE_NAMES.index("Barracks"))


def frame(units: np.ndarray) -> np.ndarray:
    """The frame of an engine unit array (``GameState.units``): a copy of its :data:`FRAME_COLUMNS`."""
    return units[:, FRAME_COLUMNS].copy()


@dataclass
class Counts:
    """The pooled counts behind the four metrics (see the module docstring); add episodes, then :meth:`metrics`."""

    formation_cycles: int = 0
    heavy_front: int = 0
    behind_sum: int = 0
    idle_cycles: int = 0
    waiting: int = 0
    order_cycles: int = 0
    switches: int = 0

    def add_episode(self, frames: Sequence[np.ndarray]) -> None:
        """Count every cycle (consecutive frame pair) of one episode."""
        if not frames:
            return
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

    def metrics(self) -> dict[str, float | None]:
        """The four metrics (fractions in [0, 1], a distance in cells, a rate per 100 unit-cycles; None when no
        cycle qualifies)."""

        def ratio(a: float, b: int, scale: float = 1.0) -> float | None:
            return scale * a / b if b else None

        return {
            "heavy_front_fraction": ratio(self.heavy_front, self.formation_cycles),
            "ranged_behind_distance": ratio(self.behind_sum, self.formation_cycles),
            "idle_fraction": ratio(self.waiting, self.idle_cycles),
            "order_switch_rate": ratio(self.switches, self.order_cycles, 100.0),
        }


def _first(mask: np.ndarray) -> int:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if len(hits) else -1


def _distance(f: np.ndarray, u: int, others: np.ndarray) -> np.ndarray:
    return np.abs(f[others, X] - f[u, X]) + np.abs(f[others, Y] - f[u, Y])


def episode_frames(tree: str, config: Config, seed: int) -> list[np.ndarray]:
    """The frames of one episode of ``tree`` through the env API (``BTController.play``'s observer), seeded as a
    one-episode ``evaluate_tree(tree, config, seed)`` seeds it (so it is that evaluation's game)."""
    frames: list[np.ndarray] = []
    BTController(tree, config.gate()).play(
        make_env(config.env.spec()),
        derive_seed(seed, 0),
        observer=lambda env: frames.append(frame(env.game.state.units)),
    )
    return frames


def tree_behaviour(tree: str, config: Config, run_seed: int, episodes: int = 20) -> dict[str, Any]:
    """The four metrics of ``tree`` pooled over the first ``episodes`` held-out episodes of a run seeded
    ``run_seed`` (episode k is ``heldout_evaluations``' episode k); a deterministic config
    (:meth:`Config.deterministic`) plays one, since every episode is that game. Also ``episodes``."""
    if episodes < 1:
        raise ValueError(f"behaviour episodes must be >= 1, got {episodes}")
    counts = Counts()
    for k in range(1 if config.deterministic() else episodes):
        counts.add_episode(episode_frames(tree, config, heldout_seed(run_seed, k)))
    return {"episodes": episodes, **counts.metrics()}


def behaviour_entry(args: tuple[str, Config, int]) -> dict[str, Any]:
    """``(tree, config, episodes) -> tree_behaviour(tree, config, config.seed, episodes)`` (a pool job)."""
    tree, config, episodes = args
    return tree_behaviour(tree, config, config.seed, episodes)
