"""Shared helpers: reference traces and tiny hand-built games."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from microrts_env import Game, Scenario, UnitSpec

DATA = Path(__file__).parent / "data"
TRACES = sorted(DATA.glob("*.jsonl"))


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


@pytest.fixture(scope="session")
def bt_run(tmp_path_factory):
    """``make_bt_run`` of ``BT_TREE`` with the gate on: one 3000-cycle episode (a time-out)."""
    return make_bt_run(tmp_path_factory.mktemp("bt_run"), BT_TREE)
