"""Transfer: a run's final best tree scored on held-out episodes (``bt_gp.heldout_evaluations``) of env settings
it was not evolved on.

Each setting changes the run's ``[env]`` (everything else, the episode cap included, stays the run's):
:data:`SETTINGS` = ``walls`` (a wall across the map with a two-cell gap), ``walls12`` (12x12, Heavy + Ranged vs 3
Lights), ``melee8x8`` (MicroRTS's 6-v-6 map: Blue has 2 Lights, 2 Heavies, 2 Rangeds), opponents ``focus`` (every
Red unit attacks the weakest Blue unit) and ``hold`` (MicroRTS Idle: attack in range, never move), each in every
episode (a run evolved on an ``opponents`` list meets that one opponent only), and
``random_start`` (start cells jittered per episode). A setting that leaves the run's env unchanged (the run was
evolved on it) is skipped.

``transfer.json`` (written by ``python -m experiments report``) holds one object per run and setting: ``run``,
``config``, ``seed``, ``setting``, ``episodes``, ``f_base_mean``, ``f_base_ci95``, ``win_rate``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from bt_gp.config import Config

from .heldout import score_tree

SETTINGS: dict[str, dict[str, Any]] = {
    "walls": {"scenario": "walls"},
    "walls12": {"scenario": "walls12"},
    "melee8x8": {"scenario": "melee8x8"},
    "focus": {"opponent": "focus", "opponents": []},  # one opponent in every episode, also for a varied run
    "hold": {"opponent": "hold", "opponents": []},
    "random_start": {"random_start": True},
}


def transfer_configs(config: Config) -> dict[str, Config]:
    """The run's config moved to every setting of :data:`SETTINGS` that changes its env, by setting name."""
    out = {}
    for name, change in SETTINGS.items():
        env = dataclasses.replace(config.env, **change)
        if env != config.env:
            out[name] = config.replace(env=env)
    return out


def transfer_scores(args: tuple[str, Config, int]) -> dict[str, dict[str, Any]]:
    """``(tree, config, episodes)`` -> per setting (:func:`transfer_configs`): the held-out ``episodes``,
    ``f_base_mean``, ``f_base_ci95`` and ``win_rate`` of ``tree`` there (seeded by ``config.seed``; a pool job)."""
    tree, config, episodes = args
    out = {}
    for name, moved in transfer_configs(config).items():
        s = score_tree(tree, moved, config.seed, episodes)
        out[name] = {
            "episodes": episodes,
            "f_base_mean": s["f_base_mean"],
            "f_base_ci95": s["f_base_ci95"],
            "win_rate": s["win_rate"],
        }
    return out
