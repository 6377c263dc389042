"""Fitness of a BT: ``F = F_base + lambda * totalReward`` (paper Eq. 8-9), averaged over the evaluation's
episodes, minus an optional size penalty. Every evaluation is a pure function of (tree, config, seed)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from microrts_env.envs.rewards import COMPONENT_NAMES, potential_shaped
from microrts_env.validation import checked_integer

from ..config import Config, EnvConfig, checked_config
from ..gate import N_KEYS, N_STATES, GateConfig
from ..trees.nodes import HARVEST, compile_tree, to_string
from .fused import R_COMPONENTS, R_F_BASE, R_LENGTH, R_POTENTIAL, R_TOTAL, R_WINNER, FusedEvaluator, result_row
from .results import Evaluation
from .seeds import checked_seed, derive_seed, heldout_seed
from .shim import BTController, make_env

_FUSED: dict[str, FusedEvaluator] = {}
_COMPILED: dict[object, np.ndarray] = {}
_COMPILED_MAX = 4096


def _compiled(tree: str | Sequence[int]) -> np.ndarray:
    """``compile_tree(tree)``, cached per tree in this process (a population evaluates the same tree many
    times; a string or ``bytes`` of codes, as evolution sends them, is its own key, other code sequences are keyed
    as a tuple). The array is shared: its scratch rows are only used during one tick, and a process ticks one tree
    at a time."""
    key = tree if isinstance(tree, (str, bytes)) else tuple(tree)
    compiled = _COMPILED.get(key)
    if compiled is None:
        if len(_COMPILED) >= _COMPILED_MAX:
            _COMPILED.clear()
        compiled = _COMPILED[key] = compile_tree(tree)
    return compiled


def fused_evaluator(env: EnvConfig) -> FusedEvaluator:
    """A cached :class:`FusedEvaluator` per env configuration (built once per process)."""
    fused = _FUSED.get(env.key)
    if fused is None:
        fused = _FUSED[env.key] = FusedEvaluator(env.spec())
    return fused


def start_table(q0: Sequence[float] | np.ndarray, gate: GateConfig = GateConfig()) -> np.ndarray:
    """What ``gate``'s episodes start from, checked: ``q0`` (given flat, as ``Evaluation.q_table``, or in any
    shape) as float64, ``gate.n_weights()`` values (a Q-table's ``N_STATES x N_KEYS``, the patience gate's two rows
    of ``N_KEYS``, or a learned gate's weights); a clear error for any other size or a non-finite value."""
    q = np.asarray(q0, dtype=np.float64)
    if q.size != gate.n_weights():
        if gate.kind != "tabular":
            raise ValueError(
                f"the weights of a {gate.kind} gate with these settings are {gate.n_weights()} values, got {q.size}"
            )
        raise ValueError(f"a Q-table has {N_STATES} x {N_KEYS} = {N_STATES * N_KEYS} values, got {q.size}")
    if not np.isfinite(q).all():
        raise ValueError("a Q-table must hold finite values" if not gate.learned else "weights must be finite")
    return q.ravel() if gate.learned else q.reshape(-1, N_KEYS)


def evaluate_tree(
    tree: str | Sequence[int], config: Config, seed: int, q0: Sequence[float] | np.ndarray | None = None
) -> Evaluation:
    """Play ``config.episodes`` episodes of ``tree`` (a BT string, or its prefix node codes as the evolution driver
    sends them; episode k reset with ``derive_seed(seed, k)``) and score it (``fitness = F_base + lam *
    totalReward``, totalReward read as ``config.total_reward`` says: :class:`~bt_gp.config.Config`), on the fused
    compiled path (``config.fused``, default; all episodes in one compiled call) or through the env API; both give
    the same numbers. GP-only is ``rl.enabled = false`` (the gate is off) with ``lam = 0``. When the evaluation is
    deterministic (:meth:`Config.deterministic`) one episode is played and stands for all ``config.episodes``
    (the same numbers, at a fraction of the cost). Episodes start from ``q0``, a Q-table or a learned gate's
    weights (:func:`start_table`; None: zeros, or weights drawn from each episode's gate stream; with
    ``rl.carry_q`` only the first does, the others continue); with ``rl.inherit_q`` the result carries what the
    last episode ended with (``Evaluation.q_table``)."""
    config, seed = checked_config(config), checked_seed(seed)
    # a deterministic evaluation plays one episode: the others would be the same game
    played = 1 if _deterministic(config) else config.episodes
    compiled = _compiled(tree)
    if config.primitives == "fullgame":
        if q0 is not None:
            raise ValueError("a full-game evaluation starts from a zero Q-table: q0 is not supported")
        from ..fullgame.evaluation import evaluate_fullgame  # imported here: it imports this package's modules

        return evaluate_fullgame(compiled, config, seed, played)
    if compiled[0].max() >= HARVEST:
        raise ValueError(
            f"{to_string(compiled[0].tolist())!r} has full-game terminals: they need primitives = 'fullgame'"
        )
    rows, final = _play(compiled, config, [seed], played, q0)
    return _summary(rows * (config.episodes // played), config, compiled.shape[1], seed, final)


def _play(
    compiled: np.ndarray, config: Config, eval_seeds: list[int], episodes: int, q0: Sequence[float] | np.ndarray | None
) -> tuple[list[list[float]], np.ndarray]:
    """(one row per episode: f_base, total reward, length, winner, the components in ``COMPONENT_NAMES`` order, the
    change of the state terms' potential, as ``fused.play_many`` gives them; the Q-table the last episode ended with) of
    ``episodes`` episodes of the compiled tree for each evaluation seed ``s`` (reset with ``derive_seed(s, i)``), each
    evaluation from ``q0`` (``rl.carry_q``: only its first episode), on the path ``config.fused`` chooses."""
    gate = config.gate()
    start = None if q0 is None else start_table(q0, gate)
    if config.fused:
        fused = fused_evaluator(config.env)
        rows = fused.play_evaluations(compiled, gate, eval_seeds, episodes, start, carry_q=gate.carry_q).tolist()
        return rows, fused.weights
    controller = BTController(to_string(compiled[0].tolist()), gate)
    env = make_env(config.env.spec())
    results = [
        controller.play(env, derive_seed(s, k), q0=start, carry_q=k > 0 and gate.carry_q)
        for s in eval_seeds
        for k in range(episodes)
    ]
    return [result_row(r) for r in results], controller.weights


def _summary(rows: list[list[float]], config: Config, size: int, seed: int, final: np.ndarray) -> Evaluation:
    """The :class:`Evaluation` of episode ``rows`` (:func:`_play`'s) of a tree of ``size`` nodes: means over the
    rows, ``fitness = F_base + lam * shaped`` (minus the size penalty), the final Q-table if ``rl.inherit_q``."""
    n = len(rows)
    # one episode is its own mean (rows hold no -0.0, which sum() would turn into 0.0)
    means = rows[0] if n == 1 else [sum(column) / n for column in zip(*rows, strict=True)]
    f_base, total = means[R_F_BASE], means[R_TOTAL]
    shaped = total
    if config.total_reward == "per_tick":
        shaped = sum(r[R_TOTAL] / max(r[R_LENGTH], 1) for r in rows) / n
    elif config.total_reward == "potential":
        shaped = sum(potential_shaped(r[R_TOTAL], r[R_COMPONENTS:R_POTENTIAL], r[R_POTENTIAL]) for r in rows) / n
    fitness = f_base + config.lam * shaped
    if config.size_penalty:
        fitness -= config.size_penalty * size
    q_table = tuple(final.ravel().tolist()) if config.rl.inherit_q else None
    components = dict(zip(COMPONENT_NAMES, means[R_COMPONENTS:R_POTENTIAL], strict=True))
    return Evaluation(
        fitness, f_base, total, components, means[R_LENGTH], [r[R_WINNER] for r in rows].count(0) / n, seed, q_table
    )


_DETERMINISTIC: dict[str, bool] = {}


def _deterministic(config: Config) -> bool:
    """``config.deterministic()``, cached per env configuration (it loads the scenario)."""
    if config.rl.enabled:
        return False
    deterministic = _DETERMINISTIC.get(config.env.key)
    if deterministic is None:
        deterministic = _DETERMINISTIC[config.env.key] = config.env.spec().deterministic()
    return deterministic


def heldout_evaluations(
    tree: str | Sequence[int],
    config: Config,
    run_seed: int,
    episodes: int = 100,
    q0: Sequence[float] | np.ndarray | None = None,
) -> list[Evaluation]:
    """Score ``tree`` on ``episodes`` fresh episodes that evolution never saw: episode k is exactly the one-episode
    ``evaluate_tree(tree, config, heldout_seed(run_seed, k), q0)`` (so any of them can be re-played with the
    public API; ``q0``: the Q-table every episode starts from, zeros if None), all played in one compiled call. A
    deterministic config (:meth:`Config.deterministic`) plays one and repeats it. With ``rl.inherit_q``, and in the
    full game (``primitives = "fullgame"``), each episode is its own call, so that each evaluation carries the
    table its own episode ended with."""
    config, run_seed = checked_config(config), checked_seed(run_seed, "run_seed")
    episodes = checked_integer(episodes, 1, "episodes must be a positive integer")
    one = config.replace(episodes=1, rl=dataclasses.replace(config.rl, carry_q=False))
    if config.rl.inherit_q or config.primitives == "fullgame":
        return [evaluate_tree(tree, one, heldout_seed(run_seed, k), q0) for k in range(episodes)]
    seeds = [heldout_seed(run_seed, k) for k in range(1 if _deterministic(config) else episodes)]
    compiled = _compiled(tree)
    rows, final = _play(compiled, one, seeds, 1, q0)
    size = compiled.shape[1]
    if len(rows) < episodes:
        first = _summary(rows, one, size, seeds[0], final)
        return [first] + [dataclasses.replace(first, seed=heldout_seed(run_seed, k)) for k in range(1, episodes)]
    return [_summary([row], one, size, s, final) for row, s in zip(rows, seeds, strict=True)]


def evaluate_job(job: tuple[Any, ...]) -> dict[str, Any]:
    """Backend entry point: ``(tree string or node codes, config, seed)``, or with a fourth element, the flat
    Q-table the episodes start from (``Evaluation.q_table``; None = zeros), or a coevolution's
    :class:`~bt_gp.evaluation.pair_fitness.PairJob`, ``-> Evaluation.to_dict()`` (plain data crosses
    processes)."""
    from .pair_fitness import PairJob, evaluate_pair_job  # here: that module builds on this one

    if isinstance(job, PairJob):
        return evaluate_pair_job(job)
    if len(job) not in (3, 4):
        raise ValueError(f"an evaluation job is (tree, config, seed[, q0]), got {len(job)} elements")
    return evaluate_tree(*job).to_dict()
