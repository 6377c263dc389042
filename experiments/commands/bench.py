"""Benchmarks: ``python -m experiments bench [--quick]`` prints one JSON object per line,
``{"name": ..., "value": ..., "unit": ...}``, every figure measured in that run.

Figures so far (default scenario, rush vs rush, one core):
``engine_games_per_s`` / ``engine_cycles_per_s`` for the compiled engine (``Game.run``, one fused call per game) and
``engine_reference_games_per_s`` / ``engine_reference_cycles_per_s`` for the same source interpreted
(``MICRORTS_JIT=0``, measured in a subprocess so both run side by side); ``env_steps_per_s`` for the PettingZoo parallel
env with random actions, ``vec_env_steps_per_s`` for the native vector env ``vector_env(1024)`` (random legal actions
drawn outside the timed region) and ``vec_env_vs_single`` their ratio, measured interleaved; ``eval_gp_api_per_s`` /
``eval_gprl_api_per_s`` BT evaluations/s (GP-only and GP+RL, one episode of the paper's default scenario each, the
initial population of the paper's run as workload) through the env API, and ``eval_gp_fused_per_s`` /
``eval_gprl_fused_per_s`` on the fused compiled path, serially and with ``_process`` (all cores) / ``_ray`` backends;
``generation_wall_s`` the wall time of one generation (N 100, GP+RL, fused) with the default process backend;
``eval_gprl_evolved_cycles_per_s`` / ``eval_gp_evolved_cycles_per_s`` game cycles/s of evaluations on the evolved trees
of ``bench_workload.json`` (one core) and ``eval_gprl_evolved_vs_engine`` / ``eval_gp_evolved_vs_engine`` their ratio to
``engine_cycles_per_s``; ``eval_dqn_evolved_cycles_per_s`` / ``eval_ac_evolved_cycles_per_s`` the same GP+RL
evaluations with the default DQN / actor-critic gate (``rl.kind``) and ``eval_dqn_vs_tabular`` /
``eval_ac_vs_tabular`` their ratio to the tabular gate's: these are measured interleaved (alternating 0.1 s
slices), so that they see the same machine. ``run_eval_share`` is the share of a serial GP+RL paper-protocol run's
wall time (``configs/paper.toml``, seed 1, 300 generations; 30 with ``--quick``, whose smaller trees and longer
early episodes make the share higher) spent inside its evaluation calls (the backend's, timed by the run itself:
the compiled episodes and their set-up); the rest is DEAP's variation, selection, statistics, logs and
checkpoints. ``run_generations_per_s`` is that run's generations (the initial population is generation 0) per
second of wall time.

``gridnet_vec_steps_per_s`` is the gridnet vector env (``microrts_env.gridnet.MicroRTSGridModeVecEnv``) on 256
games of ``maps/16x16/basesWorkers16x16.xml`` against WorkerRush (``GRIDNET``), env-steps/s of ``get_action_mask()``
+ ``step()`` on actions sampled from the masks outside the timed region; with a jar and ``MICRORTS_MAPS``, gym-microrts
0.4.3's ``JNIGridnetVecClient`` plays the same interleaved (``gridnet_jni_steps_per_s``) and ``gridnet_vec_vs_jni`` is
their ratio.

``fullgame_engine_cycles_per_s`` is the compiled engine on a full game, LightRush against WorkerRush on the packaged
``maps/16x16/basesWorkers16x16.xml`` (v1, CANCEL_BOTH; ``FULL_GAME``), measured interleaved with the engine's
combat game.

With ``--microrts-jar PATH`` (default: the ``MICRORTS_JAR`` environment variable), the real Java MicroRTS engine plays
the same games (``experiments/java/MicroRTSBench.java``, a JIT warm-up first): the combat game (its LightRush vs
LightRush is our rush vs rush), ``java_engine_games_per_s`` / ``java_engine_cycles_per_s`` and
``engine_speedup_vs_java`` (our games/s over Java's), and the full game, ``java_fullgame_cycles_per_s`` and
``fullgame_speedup_vs_java``, right after our engine figures; the bench fails if a Java game does not end at our
cycle with our winner.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from microrts_env import Game, Scenario
from microrts_env.envs.spec import MAX_CYCLES
from microrts_env.maps import map_path

from .. import cli


def engine_game() -> Callable[[], tuple[int, int]]:
    """A runner of the default scenario rush vs rush (replayed from reset with a new seed each call, one compiled
    call per game): each call plays a game and returns (games, cycles) = (1, its length)."""
    game = Game(Scenario.default(), "rush", "rush", max_cycles=MAX_CYCLES, seed=0)
    game.run()  # compile / warm up
    count = itertools.count()

    def play() -> tuple[int, int]:
        game.reset(seed=next(count)).run()
        return 1, int(game.state.time)

    return play


FULL_GAME = ("maps/16x16/basesWorkers16x16.xml", "LightRush", "WorkerRush")
"""The bench's full game: a packaged map and the two AIs (player 0's, player 1's)."""


def _full_game() -> Game:
    """A fresh :class:`Game` of ``FULL_GAME``, capped at ``MAX_CYCLES``."""
    name, p0, p1 = FULL_GAME
    return Game(Scenario.load(name), p0, p1, max_cycles=MAX_CYCLES, seed=0)


def fullgame_game() -> Callable[[], tuple[int, int]]:
    """A runner of the full game ``FULL_GAME`` (deterministic: the same game every call, one compiled call each):
    each call plays it and returns (1, its length)."""
    game = _full_game()
    game.run()  # compile / warm up

    def play() -> tuple[int, int]:
        game.reset(seed=0).run()
        return 1, int(game.state.time)

    return play


def interleaved_rates(
    runners: dict[str, Callable[[], tuple[int, int]]], seconds: float, slice_s: float = 0.1
) -> dict[str, tuple[float, float]]:
    """``{name: (items/s, cycles/s)}`` of each runner (a call plays some items and returns (items, game cycles)),
    measured in alternating slices of ``slice_s`` seconds for ``seconds`` each, so that every figure sees the same
    machine: their ratios hold on a noisy machine better than figures measured one after another."""
    done = {name: [0, 0, 0.0] for name in runners}
    for _ in range(max(1, round(seconds / slice_s))):
        for name, run in runners.items():
            tally = done[name]
            start = time.perf_counter()
            while time.perf_counter() - start < slice_s:
                items, cycles = run()
                tally[0] += items
                tally[1] += cycles
            tally[2] += time.perf_counter() - start
    return {name: (items / t, cycles / t) for name, (items, cycles, t) in done.items()}


JAVA_BENCH = Path(__file__).parents[1] / "java" / "MicroRTSBench.java"


def rush_game() -> tuple[int, int]:
    """(end cycle, winner) of our engine's default scenario rush vs rush, capped at the episode default
    ``MAX_CYCLES``."""
    game = Game(Scenario.default(), "rush", "rush", max_cycles=MAX_CYCLES, seed=0).run()
    return int(game.state.time), int(game.winner())


def full_game() -> tuple[int, int]:
    """(end cycle, winner) of our engine's full game ``FULL_GAME``."""
    game = _full_game().run()
    return int(game.state.time), int(game.winner())


def java_engine_rate(jar: str | os.PathLike, seconds: float, full: bool = False) -> dict:
    """The Java engine on the same game (the combat game, or with ``full`` the full game ``FULL_GAME``): compiles
    ``MicroRTSBench.java`` against ``jar`` into a temp dir, runs it for ``seconds`` (after its 2,000 warm-up games)
    and returns its JSON line, ``{"games_per_s": games/s, "cycles_per_s": cycles/s, "cycles": end cycle of the
    first game, "winner": its winner}``.

    Raises SystemExit with a one-line message if the jar is unreadable, ``javac``/``java`` are missing or fail."""
    jar = Path(jar)
    if not jar.is_file() or not os.access(jar, os.R_OK):
        raise SystemExit(f"bench: MicroRTS jar {str(jar)!r} is not a readable file")
    for tool in ("javac", "java"):
        if shutil.which(tool) is None:
            raise SystemExit(f"bench: {tool!r} not found on PATH (a JDK is needed for --microrts-jar)")
    game = [str(map_path(FULL_GAME[0])), *FULL_GAME[1:]] if full else []
    with tempfile.TemporaryDirectory(prefix="microrts_bench_") as out:
        steps = (
            (["javac", "-cp", str(jar), "-d", out, str(JAVA_BENCH)], "compiling", 300),
            (
                ["java", "-cp", os.pathsep.join([str(jar), out]), "MicroRTSBench", str(seconds), *game],
                "running",
                seconds + 300,
            ),
        )
        for cmd, what, timeout in steps:
            try:
                r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
            except subprocess.TimeoutExpired:
                raise SystemExit(f"bench: {what} {JAVA_BENCH.name} timed out after {timeout:.0f} s") from None
            if r.returncode != 0:
                detail = (r.stderr.strip().splitlines() or [f"exit status {r.returncode}"])[0]
                raise SystemExit(f"bench: {what} {JAVA_BENCH.name} against {str(jar)!r} failed: {detail}")
    lines = [line for line in r.stdout.splitlines() if line.startswith("{")]
    if not lines:
        raise SystemExit(f"bench: {JAVA_BENCH.name} printed no JSON line: {r.stdout.strip()[:200]!r}")
    return json.loads(lines[-1])


def random_legal_actions(num_envs: int, rng: np.random.Generator) -> tuple[Any, Callable[[], np.ndarray]]:
    """(``vector_env(num_envs)`` reset with seed 0, a call that draws from ``rng`` a random legal action per unit of
    every game from the batch's current masks: int64 [num_envs, n_agents])."""
    import microrts_env

    envs = microrts_env.vector_env(num_envs)
    envs.reset(seed=0)
    shape = (num_envs, len(envs.possible_agents), envs.n_actions)

    def legal() -> np.ndarray:
        return (rng.random(shape) * envs.action_masks().reshape(shape)).argmax(-1)

    return envs, legal


def env_rates(seconds: float, num_envs: int = 1024, slice_s: float = 0.2) -> tuple[float, float]:
    """(``env_steps_per_s``, ``vec_env_steps_per_s``) on the default scenario, measured in alternating slices of
    ``slice_s`` seconds so that both see the same machine. The single env is the PettingZoo parallel env with
    uniformly random actions (every action valid by construction), reset when an episode ends; the vector env is
    ``vector_env(num_envs)`` with a random legal action per unit, drawn from the masks outside the timed region
    (only ``step`` is timed), finished games reset inside ``step``. One core: both run in this one thread."""
    import microrts_env

    env = microrts_env.parallel_env()
    env.reset(seed=0)
    env.step(dict.fromkeys(env.agents, 0))  # compile / warm up
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    envs, legal = random_legal_actions(num_envs, rng)
    envs.step(legal())  # warm up
    single = [0, 0.0]
    vector = [0, 0.0]
    for _ in range(max(1, round(seconds / slice_s))):
        start = time.perf_counter()
        while time.perf_counter() - start < slice_s:
            if not env.agents:
                env.reset()
            env.step({a: int(rng.integers(4)) for a in env.agents})
            single[0] += 1
        single[1] += time.perf_counter() - start
        while vector[1] < single[1]:
            actions = legal()
            start = time.perf_counter()
            envs.step(actions)
            vector[1] += time.perf_counter() - start
            vector[0] += num_envs
    envs.close()
    return single[0] / single[1], vector[0] / vector[1]


def initial_trees(n: int, seed: int = 0) -> list[str]:
    """The paper's initial population (ramped half-and-half, heights 1-4) for ``seed``: a realistic mix of BTs."""
    import random

    import bt_gp

    random.seed(seed)
    return [str(ind) for ind in bt_gp.toolbox().population(n)]


def eval_rate(trees: list[str], gate: bool, backend: str, fused: bool) -> tuple[float, float]:
    """(evaluations/s, wall seconds) of scoring ``trees`` (GP+RL if ``gate``) on ``backend``, on the fused path or
    through the env API."""
    from bt_gp.config import Config
    from bt_gp.gate import GateConfig
    from bt_gp.runs.backends import make_backend

    config = Config(lam=0.3 if gate else 0.0, rl=GateConfig(enabled=gate), backend=backend, fused=fused)
    pool = make_backend(config)
    pool.map([(trees[0], config, 0)] * (2 if backend != "serial" else 1))  # start workers, compile
    start = time.perf_counter()
    pool.map([(t, config, i) for i, t in enumerate(trees)])
    elapsed = time.perf_counter() - start
    pool.close()
    return len(trees) / elapsed, elapsed


EVOLVED_WORKLOAD = Path(__file__).parents[1] / "bench_workload.json"


def evolved_evaluations(gate: bool, kind: str = "tabular") -> Callable[[], tuple[int, int]]:
    """A runner of ``bt_gp.evaluate_tree`` (one core, fused path, one episode per call, a fresh seed each call) on
    the evolved workload shipped with the bench (``bench_workload.json``: the best trees of a recorded paper
    campaign, sent as the evolution jobs send them, ``bytes`` of node codes as ``ScoredTree.codes`` gives them),
    GP+RL (the paper's lambda and a gate of ``kind`` with its default settings; the GP+RL trees for every kind)
    or GP-only: each call returns (1, the episode's cycles). Beside ``engine_game``, the per-cycle cost of BT
    ticking, the gate, contexts, rewards and the per-call Python on trees evolution actually produces."""
    from bt_gp import Config, GateConfig, evaluate_tree
    from bt_gp.trees.nodes import parse

    trees = [bytes(parse(t)) for t in json.loads(EVOLVED_WORKLOAD.read_text())["gprl" if gate else "gp"]]
    config = Config(lam=0.3 if gate else 0.0, rl=GateConfig(enabled=gate, kind=kind))
    evaluate_tree(trees[0], config, 0)  # compile / warm up
    count = itertools.count(1)

    def evaluate() -> tuple[int, int]:
        k = next(count)
        return 1, int(evaluate_tree(trees[k % len(trees)], config, k).length)

    return evaluate


PAPER_CONFIG = Path(__file__).parents[1] / "configs" / "paper.toml"


def paper_run(generations: int) -> tuple[float, float]:
    """(share of the wall time inside the evaluation calls, generations/s) of a serial GP+RL paper-protocol run
    (``paper.toml``, seed 1) of ``generations`` generations in a temporary directory, after a one-generation
    warm-up run (compiled kernels loaded)."""
    from bt_gp import Config
    from bt_gp.runs.evolution import run

    config = Config.from_toml(PAPER_CONFIG, ["seed=1", 'backend="serial"', f"generations={generations}"])
    with tempfile.TemporaryDirectory(prefix="microrts_bench_run_") as out:
        run(config.replace(generations=1, population=10, elites=1), Path(out) / "warm_up")
        start = time.perf_counter()
        result = run(config, Path(out) / "run")
        wall = time.perf_counter() - start
    return result.evaluation_s / wall, (generations + 1) / wall


GRIDNET = ("maps/16x16/basesWorkers16x16.xml", "workerRushAI", 256)
"""The gridnet figures' workload: (map, bot, games), one agent against the bot in each game."""


def gridnet_rates(seconds: float, jni: bool) -> tuple[float, float | None]:
    """(``gridnet_vec_steps_per_s``, the JNI client's env-steps/s or None) on ``GRIDNET``, one core: each step is
    ``get_action_mask()`` then ``step()`` on actions sampled from that mask (the sampling not timed). With ``jni``
    the real ``JNIGridnetVecClient`` (``experiments.gridnet_jni``, 0.4.3's encoding and mask reshaping in numpy) plays
    the same workload interleaved with ours: one JNI step, then ours until its time catches up."""
    from microrts_env.gridnet import MicroRTSGridModeVecEnv, microrts_ai

    from ..gridnet_jni import JniVecEnv, sample_actions

    map_name, bot, n = GRIDNET
    rng = np.random.default_rng(0)
    envs: dict[str, Any] = {
        "ours": MicroRTSGridModeVecEnv(0, n, ai2s=[getattr(microrts_ai, bot)] * n, map_path=map_name)
    }
    if jni:
        envs["jni"] = JniVecEnv(0, n, [bot] * n, map_name, 2000)
    tally = {name: [0, 0.0] for name in envs}

    def one_step(name: str) -> None:
        env = envs[name]
        start = time.perf_counter()
        mask = env.get_action_mask()
        timed = time.perf_counter() - start
        actions = sample_actions(mask, env.source_unit_mask, rng)
        start = time.perf_counter()
        env.step(actions)
        tally[name][0] += n
        tally[name][1] += timed + time.perf_counter() - start

    for env in envs.values():
        env.reset()
    one_step("ours")  # compile / warm up
    tally["ours"] = [0, 0.0]
    while tally["ours"][1] < seconds:
        if jni:
            one_step("jni")
        while tally["ours"][1] < (tally["jni"][1] if jni else seconds):
            one_step("ours")
    rates = {name: steps / t for name, (steps, t) in tally.items()}
    return rates["ours"], rates.get("jni")


def _gridnet_figures(seconds: float, jni: bool) -> None:
    ours, java = gridnet_rates(seconds, jni)
    _emit("gridnet_vec_steps_per_s", ours, "steps/s")
    if java is not None:
        _emit("gridnet_jni_steps_per_s", java, "steps/s")
        _emit("gridnet_vec_vs_jni", ours / java, "x")


def _emit(name: str, value: float, unit: str) -> None:
    print(json.dumps({"name": name, "value": round(value, 3), "unit": unit}), flush=True)


def _runners(engine_only: bool) -> dict[str, Callable[[], tuple[int, int]]]:
    """The workloads measured interleaved: the engine's game and, unless ``engine_only``, the evolved evaluations
    (GP+RL, GP-only, the DQN and the actor-critic gate)."""
    runners = {"engine": engine_game()}
    if not engine_only:
        runners.update(
            fullgame=fullgame_game(),
            gprl=evolved_evaluations(True),
            gp=evolved_evaluations(False),
            dqn=evolved_evaluations(True, "dqn"),
            ac=evolved_evaluations(True, "actor_critic"),
        )
    return runners


def _java_rate(jar: str, seconds: float, full: bool) -> dict:
    """The Java engine's rates on our combat game (or ``full`` game), which must end as ours does."""
    java = java_engine_rate(jar, seconds, full)
    ours = full_game() if full else rush_game()
    if (java["cycles"], java["winner"]) != ours:
        raise SystemExit(
            f"bench: the Java game ended at cycle {java['cycles']} with winner {java['winner']}, "
            f"ours at cycle {ours[0]} with winner {ours[1]}: not the same game"
        )
    return java


def _java_figures(jar: str, seconds: float, rates: dict[str, tuple[float, float]]) -> None:
    """The Java engine's rates on the combat game and (if measured) the full game, and our speed-ups over it."""
    java = _java_rate(jar, seconds, full=False)
    _emit("java_engine_games_per_s", java["games_per_s"], "games/s")
    _emit("java_engine_cycles_per_s", java["cycles_per_s"], "cycles/s")
    _emit("engine_speedup_vs_java", rates["engine"][0] / java["games_per_s"], "x")
    if "fullgame" in rates:
        java = _java_rate(jar, seconds, full=True)
        _emit("java_fullgame_cycles_per_s", java["cycles_per_s"], "cycles/s")
        _emit("fullgame_speedup_vs_java", rates["fullgame"][1] / java["cycles_per_s"], "x")


def _evolved_figures(rates: dict[str, tuple[float, float]], cycles: float) -> None:
    """The evolved evaluations' cycles/s, against the engine's (tabular gates) or the tabular gate's (learned)."""
    for label in ("gprl", "gp"):
        _emit(f"eval_{label}_evolved_cycles_per_s", rates[label][1], "cycles/s")
        _emit(f"eval_{label}_evolved_vs_engine", rates[label][1] / cycles, "x")
    for label in ("dqn", "ac"):
        _emit(f"eval_{label}_evolved_cycles_per_s", rates[label][1], "cycles/s")
        _emit(f"eval_{label}_vs_tabular", rates[label][1] / rates["gprl"][1], "x")


def _evaluation_figures(quick: bool, ray: bool) -> None:
    """Evaluations/s of the initial population, fused and through the env API, on every backend, and the wall time
    of a generation of 100 on the process backend."""
    trees = initial_trees(20 if quick else 100)
    backends = ["serial", "process"] + (["ray"] if ray else [])
    for path, fused, pool in (("fused", True, trees * (1 if quick else 5)), ("api", False, trees)):
        for backend in backends:
            suffix = "" if backend == "serial" else f"_{backend}"
            for gate, label in ((False, "gp"), (True, "gprl")):
                rate, wall = eval_rate(pool, gate, backend, fused)
                _emit(f"eval_{label}_{path}{suffix}_per_s", rate, "evaluations/s")
                if backend == "process" and gate and fused:
                    _emit("generation_wall_s", wall * 100 / len(pool), "s")


def _reference_engine_figures(quick: bool) -> None:
    """The engine's figures of the interpreted source (``MICRORTS_JIT=0``), measured in a subprocess, renamed
    ``engine_reference_*``."""
    env = dict(os.environ, MICRORTS_JIT="0")
    cmd = [sys.executable, "-m", "experiments", "bench", "--engine-only", "--microrts-jar="]  # no Java run there
    cmd += ["--quick"] if quick else []
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        row = json.loads(line)
        _emit(row["name"].replace("engine_", "engine_reference_"), row["value"], row["unit"])


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("bench", __doc__)
    ap.add_argument("--quick", action="store_true", help="short measurements (about 5 s in all)")
    ap.add_argument("--ray", action="store_true", help="also measure the Ray backend (starts a local Ray)")
    ap.add_argument(
        "--microrts-jar",
        default=os.environ.get("MICRORTS_JAR"),
        metavar="PATH",
        help="also measure the Java engine of this microrts.jar (default: $MICRORTS_JAR)",
    )
    ap.add_argument("--engine-only", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.microrts_jar and not (os.path.isfile(args.microrts_jar) and os.access(args.microrts_jar, os.R_OK)):
        ap.error(f"--microrts-jar: {args.microrts_jar!r} is not a readable file")
    seconds = 1.0 if args.quick else 5.0
    rates = interleaved_rates(_runners(args.engine_only), seconds)
    games, cycles = rates["engine"]
    _emit("engine_games_per_s", games, "games/s")
    _emit("engine_cycles_per_s", cycles, "cycles/s")
    if "fullgame" in rates:
        _emit("fullgame_engine_cycles_per_s", rates["fullgame"][1], "cycles/s")
    if args.microrts_jar:
        _java_figures(args.microrts_jar, seconds, rates)
    if args.engine_only:
        return 0
    _evolved_figures(rates, cycles)
    single, vector = env_rates(seconds)
    _emit("env_steps_per_s", single, "steps/s")
    _emit("vec_env_steps_per_s", vector, "steps/s")
    _emit("vec_env_vs_single", vector / single, "x")
    _gridnet_figures(seconds, jni=bool(args.microrts_jar and os.environ.get("MICRORTS_MAPS")))
    _evaluation_figures(args.quick, args.ray)
    share, generations_per_s = paper_run(30 if args.quick else 300)
    _emit("run_eval_share", share, "fraction")
    _emit("run_generations_per_s", generations_per_s, "generations/s")
    _reference_engine_figures(args.quick)
    return 0
