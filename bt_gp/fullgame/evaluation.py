"""The full-game fitness of a BT: ``F = F_base + OUTCOME_WEIGHT * (win - loss) + lam * totalReward`` averaged over
the evaluation's episodes (minus the size penalty), what ``bt_gp.evaluate_tree`` returns for a config with
``primitives = "fullgame"``.

``F_base`` is the paper's (hit points on the board and hit points removed, both teams, buildings and produced units
included); the outcome term makes any win worth more than any hp margin on an 8x8 map (F_base there stays within a
few dozen); ``totalReward`` is :mod:`.episode`'s team reward summed over Blue's units and cycles, the gate's
learning signal, which ``lam`` (0 in ``experiments/configs/fullgame.toml``) may add.
"""

from __future__ import annotations

import numpy as np

from ..config import Config, EnvConfig
from ..evaluation.results import Evaluation
from ..evaluation.seeds import derive_seed
from .episode import (
    R_DECISIONS,
    R_F_BASE,
    R_LENGTH,
    R_PRODUCED_BLUE,
    R_PRODUCED_RED,
    R_TOTAL,
    R_WINNER,
    FullGameEpisodes,
)

OUTCOME_WEIGHT = 100.0
"""What a win adds to the fitness (a loss takes it away; a draw or time-out: 0)."""
COMPONENTS = ("outcome", "decisions", "produced_blue", "produced_red")
"""The full-game evaluation's ``components``: the mean outcome (+1 win, -1 loss, 0 draw), Blue's tree ticks, and
the units each player produced, per episode."""

_EPISODES: dict[str, FullGameEpisodes] = {}


def episodes_for(env: EnvConfig) -> FullGameEpisodes:
    """A cached :class:`FullGameEpisodes` per env configuration (built once per process)."""
    episodes = _EPISODES.get(env.key)
    if episodes is None:
        episodes = _EPISODES[env.key] = FullGameEpisodes(env.spec())
    return episodes


def outcome(winner: int) -> int:
    """+1 for a Blue win, -1 for a loss, 0 for a draw or a time-out."""
    return 1 if winner == 0 else (-1 if winner == 1 else 0)


def play_rows(compiled: np.ndarray, config: Config, seed: int, episodes: int) -> list[np.ndarray]:
    """The result rows of ``episodes`` episodes of the compiled tree (episode k reset with ``derive_seed(seed,
    k)``), in one compiled call each, or through the ``Game`` API with ``config.fused`` false."""
    games = episodes_for(config.env)
    gate = config.gate()
    return [games.play(compiled, gate, derive_seed(seed, k), stepwise=not config.fused) for k in range(episodes)]


def evaluate_fullgame(compiled: np.ndarray, config: Config, seed: int, played: int) -> Evaluation:
    """The :class:`Evaluation` of a compiled tree over ``played`` episodes standing for ``config.episodes`` (one
    when the evaluation is deterministic)."""
    rows = play_rows(compiled, config, seed, played)
    n = len(rows)
    outcomes = [outcome(int(r[R_WINNER])) for r in rows]
    f_base = sum(float(r[R_F_BASE]) for r in rows) / n
    total = sum(float(r[R_TOTAL]) for r in rows) / n
    mean_outcome = sum(outcomes) / n
    fitness = f_base + OUTCOME_WEIGHT * mean_outcome + config.lam * total
    if config.size_penalty:
        fitness -= config.size_penalty * compiled.shape[1]
    columns = (R_DECISIONS, R_PRODUCED_BLUE, R_PRODUCED_RED)
    components = {"outcome": mean_outcome}
    components.update(
        {name: sum(float(r[c]) for r in rows) / n for name, c in zip(COMPONENTS[1:], columns, strict=True)}
    )
    length = sum(float(r[R_LENGTH]) for r in rows) / n
    return Evaluation(fitness, f_base, total, components, length, outcomes.count(1) / n, seed)
