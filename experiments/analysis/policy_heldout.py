"""An RL policy's held-out score in the BTs' protocol (``examples/maskable_ppo.py``, ``examples/cleanrl_ppo.py``):
the record of its held-out games, written beside the BT runs' ``heldout.json`` so that the report's tables and
the recorded-results tests read both alike."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from microrts_env import WINNER_BLUE
from microrts_env.envs.rewards import game_f_base


def heldout_record(config: str, seed: int, games: Sequence[Mapping[str, Any]], **training: Any) -> dict[str, Any]:
    """The ``heldout.json`` entry of a policy trained with ``seed``, from the final tallies of its held-out
    ``games``: ``config`` (a label), ``seed``, ``tree`` (None: not a BT), ``episodes``, the F_base mean and
    standard deviation (``fitness_mean`` is the F_base mean: a policy has no shaping term), the win rate, the
    mean length in cycles, then ``training``'s items (e.g. ``train_steps``, ``train_wall_s``)."""
    scores = np.array([game_f_base(g) for g in games])
    return {
        "config": config,
        "seed": seed,
        "tree": None,
        "episodes": len(games),
        "f_base_mean": float(scores.mean()),
        "f_base_std": float(scores.std()),
        "fitness_mean": float(scores.mean()),
        "win_rate": float(np.mean([g["winner"] == WINNER_BLUE for g in games])),
        "length_mean": float(np.mean([g["cycle"] for g in games])),
        **training,
    }


def save_record(out: Path, record: Mapping[str, Any]) -> None:
    """``out/result.json`` = ``record``, and ``record`` as run ``out.name`` in ``out/../heldout.json`` (replacing
    that run's entry; entries sorted by seed)."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "result.json").write_text(json.dumps(record, indent=1) + "\n")
    table = out.parent / "heldout.json"
    rows = json.loads(table.read_text()) if table.exists() else []
    rows = [r for r in rows if r["run"] != out.name] + [{"run": out.name, **record}]
    table.write_text(json.dumps(sorted(rows, key=lambda r: r["seed"]), indent=1) + "\n")
