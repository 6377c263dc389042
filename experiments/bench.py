"""Benchmarks: ``python -m experiments bench [--quick]`` prints one JSON object per line,
``{"name": ..., "value": ..., "unit": ...}``, every figure measured in that run.

Figures so far (default scenario, rush vs rush, one core):
``engine_games_per_s`` / ``engine_cycles_per_s`` for the compiled engine (``Game.run``, one fused call per game)
and ``engine_reference_games_per_s`` / ``engine_reference_cycles_per_s`` for the same source interpreted
(``MICRORTS_JIT=0``, measured in a subprocess so both run side by side); ``env_steps_per_s`` for the PettingZoo
parallel env with random actions; ``eval_gp_api_per_s`` / ``eval_gprl_api_per_s`` BT evaluations/s (GP-only and
GP+RL, one episode of the paper's default scenario each, the initial population of the paper's run as workload)
through the env API, and ``eval_gp_fused_per_s`` / ``eval_gprl_fused_per_s`` on the fused compiled path, serially
and with ``_process`` (all cores) / ``_ray`` backends; ``generation_wall_s`` the wall time of one generation
(N 100, GP+RL, fused) with the default process backend.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

from microrts_env import Game, Scenario


def engine_rate(seconds: float) -> tuple[float, float]:
    """(games/s, cycles/s) of the default scenario rush vs rush, replaying from reset for ``seconds``."""
    game = Game(Scenario.default(), "rush", "rush", max_cycles=3000, seed=0)
    game.run()  # compile / warm up
    games = cycles = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        game.reset(seed=games).run()
        games += 1
        cycles += game.state.time
    elapsed = time.perf_counter() - start
    return games / elapsed, cycles / elapsed


def env_rate(seconds: float) -> float:
    """Parallel-env steps/s with uniformly random actions (every action valid by construction) on the default
    scenario, resetting when an episode ends."""
    import microrts_env

    env = microrts_env.parallel_env()
    env.reset(seed=0)
    env.step({a: 0 for a in env.agents})  # compile / warm up
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    steps = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        if not env.agents:
            env.reset()
        env.step({a: int(rng.integers(4)) for a in env.agents})
        steps += 1
    return steps / (time.perf_counter() - start)


def initial_trees(n: int, seed: int = 0) -> list[str]:
    """The paper's initial population (ramped half-and-half, heights 1-4) for ``seed``: a realistic mix of BTs."""
    import random

    import bt_gp

    random.seed(seed)
    return [str(ind) for ind in bt_gp.toolbox().population(n)]


def eval_rate(trees: list[str], gate: bool, backend: str, fused: bool) -> tuple[float, float]:
    """(evaluations/s, wall seconds) of scoring ``trees`` (GP+RL if ``gate``) on ``backend``, on the fused path or
    through the env API."""
    from bt_gp.backends import make_backend
    from bt_gp.config import Config
    from bt_gp.shim import GateConfig

    config = Config(lam=0.3 if gate else 0.0, rl=GateConfig(enabled=gate), backend=backend, fused=fused)
    pool = make_backend(config)
    pool.map([(trees[0], config, 0)] * (2 if backend != "serial" else 1))  # start workers, compile
    start = time.perf_counter()
    pool.map([(t, config, i) for i, t in enumerate(trees)])
    elapsed = time.perf_counter() - start
    pool.close()
    return len(trees) / elapsed, elapsed


def _emit(name: str, value: float, unit: str) -> None:
    print(json.dumps({"name": name, "value": round(value, 3), "unit": unit}), flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m experiments bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="short measurements (about 5 s in all)")
    ap.add_argument("--ray", action="store_true", help="also measure the Ray backend (starts a local Ray)")
    ap.add_argument("--engine-only", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    seconds = 1.0 if args.quick else 5.0
    games, cycles = engine_rate(seconds)
    _emit("engine_games_per_s", games, "games/s")
    _emit("engine_cycles_per_s", cycles, "cycles/s")
    if args.engine_only:
        return 0
    _emit("env_steps_per_s", env_rate(seconds), "steps/s")
    trees = initial_trees(20 if args.quick else 100)
    backends = ["serial", "process"] + (["ray"] if args.ray else [])
    for path, fused, pool in (("fused", True, trees * (1 if args.quick else 5)), ("api", False, trees)):
        for backend in backends:
            suffix = "" if backend == "serial" else f"_{backend}"
            for gate, label in ((False, "gp"), (True, "gprl")):
                rate, wall = eval_rate(pool, gate, backend, fused)
                _emit(f"eval_{label}_{path}{suffix}_per_s", rate, "evaluations/s")
                if backend == "process" and gate and fused:
                    _emit("generation_wall_s", wall * 100 / len(pool), "s")
    env = dict(os.environ, MICRORTS_JIT="0")
    cmd = [sys.executable, "-m", "experiments", "bench", "--engine-only"] + (["--quick"] if args.quick else [])
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        row = json.loads(line)
        _emit(row["name"].replace("engine_", "engine_reference_"), row["value"], row["unit"])
    return 0
