"""The per-agent infos of the PettingZoo faces (the parallel and AEC envs, the per-unit vector env) in their two
formats (docs/envs.md, "Infos").

``info_format="flat"`` (the default): numbers and fixed-shape numpy arrays only, the same keys at every step, what
array-based libraries (TorchRL's ``PettingZooWrapper``, BenchMARL) stack into tensors:

* ``unit_id`` (int): the engine id of the agent's unit; ``alive`` (bool): whether its unit is alive.
* ``reward_<term>`` (float), one per ``rewards.COMPONENT_NAMES`` term (:data:`REWARD_KEYS`): the tick's weighted
  Table 2 terms of the agent; they sum to its reward.
* ``action_result`` (int): what became of its action, a code named by :data:`ACTION_RESULTS`.
* ``game_cycle``, ``game_winner`` (int): the game's time and its ``WINNER_*`` code.
* ``game_hp``, ``game_damage_dealt``, ``game_kills`` (int64 ``(2,)``, [Blue, Red]): the teams' hp on the board,
  the hp each has actually removed, their kills.

``info_format="nested"``: the format before 0.3.0, ``reward_components`` (term -> float), ``game`` (:func:`game_info`)
and ``action_result`` as its name.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .actions import RESULT_NAMES
from .rewards import COMPONENT_NAMES
from .step import TL_CYCLE, TL_DAMAGE, TL_HP, TL_KILLS, TL_WINNER

INFO_FORMATS = ("flat", "nested")
"""The ``info_format`` options of the PettingZoo faces."""
ACTION_RESULTS = RESULT_NAMES
"""The names of the flat infos' ``action_result`` codes: code i is ``ACTION_RESULTS[i]`` (``issued``,
``ignored_busy``, ``not_applicable``, ``already_there``, ``no_action``, ``dead``)."""
REWARD_KEYS = tuple(f"reward_{name}" for name in COMPONENT_NAMES)
"""The flat infos' reward terms, in ``COMPONENT_NAMES`` order."""
GAME_KEYS = ("cycle", "hp", "damage_dealt", "kills", "winner")
"""The game tallies (the flat infos' ``game_<key>``) in :func:`game_info`'s order."""
GAME_PAIRS = ("hp", "damage_dealt", "kills")
"""The game tallies kept per team, [Blue, Red]; ``cycle`` and ``winner`` are single numbers."""


def checked_info_format(value: Any) -> str:
    """``value`` if it is one of :data:`INFO_FORMATS`, else a ValueError listing them."""
    if value not in INFO_FORMATS:
        raise ValueError(f"info_format must be one of {', '.join(map(repr, INFO_FORMATS))}, got {value!r}")
    return str(value)


def game_info(tallies: list[int]) -> dict[str, Any]:
    """The nested ``info["game"]`` from a step's ``tallies`` (``step.TL_*``, as a list): ``cycle``, ``hp`` /
    ``damage_dealt`` / ``kills`` [Blue, Red] (lists), ``winner``."""
    return {
        "cycle": tallies[TL_CYCLE],
        "hp": tallies[TL_HP : TL_HP + 2],
        "damage_dealt": tallies[TL_DAMAGE : TL_DAMAGE + 2],
        "kills": tallies[TL_KILLS : TL_KILLS + 2],
        "winner": tallies[TL_WINNER],
    }


def flat_game(game: Mapping[str, Any]) -> dict[str, Any]:
    """The flat infos' ``game_*`` entries of a :func:`game_info` dict (or of batched tallies: one array per key),
    every per-team pair as a fresh int64 array."""
    return {
        f"game_{key}": np.array(value, dtype=np.int64) if key in GAME_PAIRS else value for key, value in game.items()
    }


def game_entries(info: Mapping[str, Any]) -> dict[str, Any]:
    """The game tallies of an info in either format (one agent's, or a vector env's batched infos) by their nested
    names (``cycle``, ``hp``, ``damage_dealt``, ``kills``, ``winner``), the values as the info holds them."""
    if "game" in info:
        return dict(info["game"])
    return {key: info[f"game_{key}"] for key in GAME_KEYS}


def game_of(info: Mapping[str, Any]) -> dict[str, Any]:
    """The :func:`game_info` dict (ints, and lists for the pairs) of one agent's info in either format."""
    return {key: np.asarray(value).tolist() for key, value in game_entries(info).items()}


def reward_terms(info: Mapping[str, Any]) -> dict[str, float]:
    """An agent's weighted reward terms by ``COMPONENT_NAMES`` name, from its info in either format."""
    if "reward_components" in info:
        return dict(info["reward_components"])
    return {name: info[key] for name, key in zip(COMPONENT_NAMES, REWARD_KEYS, strict=True)}
