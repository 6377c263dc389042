"""Shared helpers: reference traces and tiny hand-built games."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from microrts_env import Game, Scenario, UnitSpec

DATA = Path(__file__).parent / "data"
TRACES = sorted(DATA.glob("*.jsonl"))


def needs_java(test):
    """Mark ``test`` ``java`` (it runs the real MicroRTS engine) and skip it without a JDK and ``MICRORTS_JAR``."""
    no_java = shutil.which("javac") is None or not os.environ.get("MICRORTS_JAR")
    skip = pytest.mark.skipif(no_java, reason="needs a JDK and MICRORTS_JAR (the path of a MicroRTS microrts.jar)")
    return pytest.mark.java(skip(test))


def read_jsonl(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def assert_same_trace(ours: list[dict], ref: list[dict], name: str) -> None:
    """Compare parsed trace objects line by line; fail on the first differing line with both versions."""
    for i, (a, b) in enumerate(zip(ours, ref, strict=False)):
        if a != b:
            pytest.fail(f"{name}: first difference at line {i + 1}\n ours: {json.dumps(a)}\n  ref: {json.dumps(b)}")
    assert len(ours) == len(ref), f"{name}: {len(ours)} lines, reference has {len(ref)}"


def tiny(width: int, height: int, *units: tuple, walls=(), utt_version: int = 1, conflict: int = 1) -> Scenario:
    """A scenario from ``(player, type, x, y[, hp])`` tuples."""
    return Scenario(width, height, tuple(UnitSpec(*u) for u in units), tuple(walls), utt_version, conflict)


def raw_game(scenario: Scenario, **kw) -> Game:
    """A game where both players are driven with :meth:`Game.set_actions`."""
    return Game(scenario, "raw", "raw", **kw)


def advance(game: Game, cycles: int) -> None:
    """Run ``cycles`` cycles issuing nothing new."""
    for _ in range(cycles):
        game.set_actions(0, [])
        game.set_actions(1, [])
        game.give_orders()
        game.cycle()


def command(module: str, *args: object, **kwargs) -> subprocess.CompletedProcess[str]:
    """``python -m module args...`` in a new process (each argument as a string, so paths pass as they are), its
    output captured as text; ``kwargs`` go to :func:`subprocess.run` (``timeout`` in seconds, ``env``, ``check``)."""
    argv = [sys.executable, "-m", module, *map(str, args)]
    return subprocess.run(argv, capture_output=True, text=True, check=kwargs.pop("check", False), **kwargs)


def compiled_and_interpreted(code: str, *args: str) -> list[str]:
    """The standard output of ``python -c code args`` with the kernels compiled (``MICRORTS_JIT=1``) and run by the
    interpreter (``MICRORTS_JIT=0``), in that order; a failing process fails the test."""
    return [
        subprocess.run(
            [sys.executable, "-c", code, *args],
            check=True,
            capture_output=True,
            text=True,
            env=dict(os.environ, MICRORTS_JIT=jit),
        ).stdout
        for jit in ("1", "0")
    ]


def result_fields(result) -> tuple:
    """What two evaluation paths must agree on in an ``EpisodeResult``: F_base, total reward, its components,
    length, winner and the potential."""
    return (result.f_base, result.total_reward, result.components, result.length, result.winner, result.potential)


def assert_fused_plays_the_env_apis_episodes(spec, gate, trees: list[str], first_seed: int) -> None:
    """Each tree of ``trees`` played under ``gate`` on ``spec`` by the env-API shim and by the fused evaluator, on
    seeds ``first_seed``, ``first_seed + 1``, ...: the two episodes agree on :func:`result_fields`."""
    from bt_gp.evaluation.fused import FusedEvaluator
    from bt_gp.evaluation.shim import BTController, make_env

    env, fused = make_env(spec), FusedEvaluator(spec)
    for i, tree in enumerate(trees):
        a = BTController(tree, gate).play(env, seed=first_seed + i)
        b = fused.play(tree, gate, seed=first_seed + i)
        assert result_fields(b) == result_fields(a), tree


def maskable_ppo(envs, n_envs: int, n_steps: int):
    """sb3-contrib's ``MaskablePPO`` on the SB3 ``envs`` (``n_envs`` games), after checking that it finds their
    action masks and that every action applies at reset."""
    from sb3_contrib import MaskablePPO
    from sb3_contrib.common.maskable.utils import get_action_masks, is_masking_supported

    assert is_masking_supported(envs)
    envs.reset()
    masks = get_action_masks(envs)
    assert masks.shape == (n_envs, 8) and masks.dtype == bool and masks.all()
    return MaskablePPO("MlpPolicy", envs, n_steps=n_steps, batch_size=64, n_epochs=1, device="cpu", seed=0)


def start_command(module: str, *args: object, **popen) -> subprocess.Popen:
    """``python -m module args...`` started in a new process (each argument as a string); ``popen`` go to
    :class:`subprocess.Popen`."""
    return subprocess.Popen([sys.executable, "-m", module, *map(str, args)], **popen)


def wait_for_lines(*paths: Path, lines: int, seconds: float = 120) -> None:
    """Return once every file of ``paths`` holds at least ``lines`` lines, or after ``seconds``."""
    deadline = time.time() + seconds
    while not all(p.exists() and p.read_text().count("\n") >= lines for p in paths) and time.time() < deadline:
        time.sleep(0.02)


LONG_CAMPAIGN = ["replicate", "--config", "experiments/configs/quick.toml", "--seeds", "1..2", "--jobs", "2"]
LONG_CAMPAIGN += ["--set", "generations=2000", "--set", "population=10", "--set", "elites=1", "--no-progress"]


def start_long_campaign(out: Path, **popen) -> tuple[subprocess.Popen, list[Path]]:
    """Start ``experiments replicate`` of two 2000-generation quick.toml runs on two workers into ``out``; returns the
    process and the runs' ``generations.jsonl`` once both hold 3 generations (or 120 s have passed)."""
    proc = start_command("experiments", *LONG_CAMPAIGN, "--out", out, **popen)
    logs = [out / f"quick_s{s}" / "generations.jsonl" for s in (1, 2)]
    wait_for_lines(*logs, lines=3)
    return proc, logs


def confirm_heldout(heldout_json: Path, replays: int = 40) -> int:
    """Re-play every tree of a ``heldout.json`` with the public API alone (``bt_gp.evaluate_tree`` with the run's
    ``config.toml``, on seeds other than the held-out ones) and check that its F_base mean agrees with the
    recorded one within sampling error (4 standard errors of the difference, from the two samples' pooled
    variance: under agreement both come from one distribution, and a few replays of a tree that wins most games
    but not all can show almost no spread); returns how many were checked. Entries without a tree (a deep-RL
    baseline's) are left out."""
    import numpy as np

    from bt_gp import Config, evaluate_tree

    entries = [e for e in json.loads(heldout_json.read_text()) if e["tree"] is not None]  # not a policy network
    for e in entries:
        config = Config.from_toml(heldout_json.parent / e["run"] / "config.toml")
        f_base = [evaluate_tree(e["tree"], config, 987_654_321 + k).f_base for k in range(replays)]
        n = e["episodes"]
        pooled = ((replays - 1) * np.var(f_base, ddof=1) + (n - 1) * e["f_base_std"] ** 2) / (replays + n - 2)
        se = np.sqrt(pooled * (1 / replays + 1 / n))
        assert abs(np.mean(f_base) - e["f_base_mean"]) <= 4 * se + 1e-9, (e["run"], np.mean(f_base), e)
    return len(entries)


def page_payload(page: str) -> dict:
    """The data object embedded in a replay page (microrts_env.trace.page)."""
    return json.loads(page.split('id="replay-data">', 1)[1].split("</script>", 1)[0])


BT_TREE = "Selector3(Sequence2(CFE, ACE), Sequence2(CFA, IDLE), MTCA)"


def make_bt_run(run_dir: Path, tree: str, overrides: list[str] | None = None) -> tuple[Path, Path, dict]:
    """A run directory of quick.toml (with ``overrides``) whose best.json holds ``tree`` scored by
    ``evaluate_tree``, and its replay page: ``(run_dir, page path, best)``."""
    from bt_gp import Config, evaluate_tree
    from experiments.commands.replay import replay

    config = Config.from_toml(Path(__file__).parents[1] / "experiments" / "configs" / "quick.toml", overrides)
    best = {"tree": tree, **evaluate_tree(tree, config, 7).to_dict()}
    (run_dir / "config.toml").write_text(config.to_toml())
    (run_dir / "best.json").write_text(json.dumps(best))
    page = run_dir / "replay.html"
    replay(run_dir, html=page)
    return run_dir, page, best
