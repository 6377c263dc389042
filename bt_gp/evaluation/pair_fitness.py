"""Fitness of two trees played against each other (:mod:`.pair`), for coevolution: :func:`evaluate_pair` (the
``evaluate_tree`` of a pair: both sides' :class:`~.results.Evaluation`), :func:`evaluate_against` (one tree against
several opponents: what a coevolved individual's fitness is) and :class:`PairJob`, the backends' job of it.

Every side is scored from its own perspective (:mod:`.pair`): ``fitness = F_base + lam * totalReward`` with its own
F_base and its own units' total reward, read as ``config.total_reward`` says, as for a tree against a scripted Red.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from ..config import Config, ConfigError, EnvConfig, checked_config
from ..trees.nodes import to_string
from .fitness import _compiled, _summary
from .fused import result_row
from .pair import FusedPairEvaluator, make_pair_env, pair_spec, play_pair
from .results import Evaluation
from .seeds import checked_seed, derive_seed
from .shim import BTController

_FUSED: dict[str, FusedPairEvaluator] = {}
_DETERMINISTIC: dict[str, bool] = {}
_NO_TABLE = np.zeros(0)


def checked_pair_config(config: Any) -> Config:
    """``config`` if two trees can be played against each other under it, else a ValueError naming the setting:
    each side's gate starts afresh every episode, so ``rl.inherit_q`` and ``rl.carry_q`` have no meaning here, an
    oracle gate needs a scripted Red, the two-team env has no partial observability and is tactical (the paper's
    primitives); a learned gate (``rl.kind`` dqn or actor_critic) needs ``fused = false``."""
    config = checked_config(config)
    rl = config.rl
    if rl.enabled and (rl.inherit_q or rl.carry_q or rl.oracle_veto):
        name = "rl.inherit_q" if rl.inherit_q else "rl.carry_q" if rl.carry_q else "rl.oracle_veto"
        raise ConfigError(
            f"{name} is not available when two trees play each other: each gate starts every episode afresh"
        )
    if config.env.partial_obs:
        raise ConfigError("env.partial_obs: the two-team env has no partial observability")
    if config.primitives != "paper":
        raise ConfigError(
            f"primitives = {config.primitives!r}: two trees play each other on the tactical two-team env only"
        )
    if rl.enabled and rl.learned and config.fused:
        raise ConfigError(
            f"rl.kind = {rl.kind!r}: two trees with a learned gate play through the env API (fused = false)"
        )
    return config


def pair_evaluator(env: EnvConfig) -> FusedPairEvaluator:
    """A cached :class:`FusedPairEvaluator` per env configuration (built once per process)."""
    fused = _FUSED.get(env.key)
    if fused is None:
        fused = _FUSED[env.key] = FusedPairEvaluator(env.spec())
    return fused


def _deterministic(config: Config, red_config: Config | None = None) -> bool:
    """Whether a pair's episodes are all the same game: both gates are off (``config``'s, and ``red_config``'s
    when given) and the two-team episode draws nothing."""
    if config.rl.enabled or (red_config is not None and red_config.rl.enabled):
        return False
    deterministic = _DETERMINISTIC.get(config.env.key)
    if deterministic is None:
        deterministic = _DETERMINISTIC[config.env.key] = pair_spec(config.env.spec()).deterministic()
    return deterministic


def _pair_rows(
    blue: str | Sequence[int],
    red: str | Sequence[int],
    config: Config,
    seeds: list[int],
    red_config: Config | None = None,
) -> tuple[list[list[float]], list[list[float]]]:
    """Each side's rows (``fused.R_*`` columns, in its own perspective) of the episodes reset with ``seeds``, on
    the path ``config.fused`` chooses, Blue's gate ``config.gate()`` and Red's ``(red_config or config).gate()``."""
    gate = config.gate()
    red_gate = gate if red_config is None else red_config.gate()
    trees = (_compiled(blue), _compiled(red))
    if config.fused:
        rows = pair_evaluator(config.env).play_many(*trees, gate, seeds, red_gate)
        return rows[:, 0].tolist(), rows[:, 1].tolist()
    env = make_pair_env(config.env.spec())
    blue_bt, red_bt = (BTController(to_string(t[0].tolist()), g) for t, g in zip(trees, (gate, red_gate), strict=True))
    results = [play_pair(env, blue_bt, red_bt, s) for s in seeds]
    return [result_row(b) for b, _ in results], [result_row(r) for _, r in results]


def checked_red_config(config: Config, red_config: Any) -> Config:
    """``red_config`` if Red's tree can play with it against a Blue tree under ``config``: a pair config
    (:func:`checked_pair_config`) whose two-team episode is ``config``'s, else a ValueError naming what differs."""
    red_config = checked_pair_config(red_config)
    ours, theirs = pair_spec(config.env.spec()), pair_spec(red_config.env.spec())
    if ours != theirs:
        differ = [f.name for f in dataclasses.fields(ours) if getattr(ours, f.name) != getattr(theirs, f.name)]
        raise ConfigError(
            f"Red's config plays another two-team episode than Blue's (they differ in {', '.join(differ)}): "
            "two trees play each other on one episode"
        )
    return red_config


def evaluate_pair(
    blue: str | Sequence[int], red: str | Sequence[int], config: Config, seed: int, red_config: Config | None = None
) -> tuple[Evaluation, Evaluation]:
    """Play ``config.episodes`` episodes of Blue's tree ``blue`` against Red's tree ``red`` on the two-team
    episode of ``config.env`` (episode k reset with ``derive_seed(seed, k)``, each side's gate afresh) and score
    both: (Blue's :class:`Evaluation`, Red's), each from its own side (``fitness = F_base + lam * totalReward``,
    ``wins`` the fraction that side won), on the fused path (``config.fused``) or through the env API, with the
    same numbers. A deterministic pair (both gates off, a start that draws nothing) plays one episode for all.

    ``red_config`` is Red's own configuration (None: ``config``): Red's tree plays with its gate (``rl``) and its
    Evaluation uses its ``lam``, ``total_reward`` and ``size_penalty``, so that two trees evolved under different
    settings each play as they evolved; the episodes (env, ``episodes``, ``fused``) are ``config``'s, and
    ``red_config`` must describe the same two-team episode (:func:`checked_red_config`)."""
    config, seed = checked_pair_config(config), checked_seed(seed)
    red_config = None if red_config is None else checked_red_config(config, red_config)
    played = 1 if _deterministic(config, red_config) else config.episodes
    seeds = [derive_seed(seed, k) for k in range(played)]
    sides = _pair_rows(blue, red, config, seeds, red_config)
    repeat = config.episodes // played
    sizes = (_compiled(blue).shape[1], _compiled(red).shape[1])
    scorers = (config, config if red_config is None else red_config)
    b, r = (
        _summary(rows * repeat, c, size, seed, _NO_TABLE) for rows, c, size in zip(sides, scorers, sizes, strict=True)
    )
    return b, r


def evaluate_against(
    tree: str | Sequence[int], side: int, opponents: Sequence[str | Sequence[int]], config: Config, seed: int
) -> Evaluation:
    """The fitness of ``tree`` playing ``side`` (0 Blue, 1 Red) against each of ``opponents`` (trees of the other
    side): opponent j's ``config.episodes`` episodes are :func:`evaluate_pair`'s with seed ``derive_seed(seed,
    j)``, and the :class:`Evaluation` is the mean over all of them (``seed`` is its seed)."""
    config, seed = checked_pair_config(config), checked_seed(seed)
    if side not in (0, 1):
        raise ValueError(f"side must be 0 (Blue) or 1 (Red), got {side!r}")
    if not opponents:
        raise ValueError("evaluate_against needs at least one opponent")
    played = 1 if _deterministic(config) else config.episodes
    rows: list[list[float]] = []
    for j, opponent in enumerate(opponents):
        seeds = [derive_seed(derive_seed(seed, j), k) for k in range(played)]
        pair = (tree, opponent) if side == 0 else (opponent, tree)
        rows += _pair_rows(*pair, config, seeds)[side] * (config.episodes // played)
    return _summary(rows, config, _compiled(tree).shape[1], seed, _NO_TABLE)


class PairJob(NamedTuple):
    """A backend's job of a coevolution: ``evaluate_against(tree, side, opponents, config, seed)``."""

    tree: bytes | str
    config: Config
    seed: int
    opponents: tuple
    side: int


def evaluate_pair_job(job: PairJob) -> dict[str, Any]:
    """:func:`evaluate_against` of a :class:`PairJob`, as plain data (``Evaluation.to_dict()``)."""
    return evaluate_against(job.tree, job.side, job.opponents, job.config, job.seed).to_dict()
