"""The PettingZoo faces' infos: numbers and fixed-shape arrays only by default (the same keys and shapes at every
step, the reward terms summing to the reward), the nested dicts of earlier versions with ``info_format="nested"``,
the same in the parallel, AEC and per-unit vector envs."""

from __future__ import annotations

import numbers

import numpy as np
import pytest

import microrts_env
from microrts_env.envs.infos import ACTION_RESULTS, REWARD_KEYS, game_of, reward_terms
from microrts_env.envs.rewards import COMPONENT_NAMES

FLAT_KEYS = {"unit_id", "alive", *REWARD_KEYS, "action_result", "game_cycle", "game_winner"}
PAIRS = {"game_hp", "game_damage_dealt", "game_kills"}


def layout(info: dict) -> dict:
    """Each value's type and shape; every value a number or a numpy array."""
    for key, value in info.items():
        assert isinstance(value, numbers.Number | np.ndarray), (key, type(value))
    return {key: (type(value), np.shape(value)) for key, value in info.items()}


@pytest.mark.parametrize("kw", [{}, {"red": "agents"}, {"action_mode": "primitive", "flat_obs": True}])
def test_flat_infos_hold_numbers_and_arrays_with_the_same_keys_every_step(kw):
    env = microrts_env.parallel_env(**kw)
    _, infos = env.reset(seed=0)
    first = layout(next(iter(infos.values())))
    assert set(first) == FLAT_KEYS | PAIRS | ({"action_mask"} if kw.get("flat_obs") else set())
    assert all(first[k] == (np.ndarray, (2,)) for k in PAIRS) and microrts_env.ACTION_RESULTS is ACTION_RESULTS
    rng = np.random.default_rng(0)
    results = set()
    while env.agents:
        masks = {a: env.action_mask(a) for a in env.agents}
        actions = {a: int(rng.choice(np.flatnonzero(m))) for a, m in masks.items()}
        _, rewards, _, _, infos = env.step(actions)
        for agent, info in infos.items():
            assert layout(info) == first, agent
            assert rewards[agent] == sum(info[k] for k in REWARD_KEYS)  # summed in COMPONENT_NAMES order
            assert info["game_hp"].dtype == np.int64 and 0 <= info["action_result"] < len(ACTION_RESULTS)
            results.add(ACTION_RESULTS[info["action_result"]])
    assert {"issued", "ignored_busy"} <= results


def test_nested_format_keeps_the_dicts_with_the_same_values():
    flat, nested = microrts_env.parallel_env(), microrts_env.parallel_env(info_format="nested")
    flat.reset(seed=2)
    nested.reset(seed=2)
    while flat.agents:
        actions = dict.fromkeys(flat.agents, 0)
        _, _, _, _, a = flat.step(actions)
        _, _, _, _, b = nested.step(actions)
        for agent in a:
            assert set(b[agent]) == {"unit_id", "alive", "reward_components", "action_result", "game"}
            assert list(b[agent]["reward_components"]) == list(COMPONENT_NAMES)
            assert reward_terms(a[agent]) == reward_terms(b[agent]) == b[agent]["reward_components"]
            assert game_of(a[agent]) == game_of(b[agent]) == b[agent]["game"]
            assert ACTION_RESULTS[a[agent]["action_result"]] == b[agent]["action_result"]
            assert (a[agent]["unit_id"], a[agent]["alive"]) == (b[agent]["unit_id"], b[agent]["alive"])


def test_aec_env_infos_are_the_parallel_envs():
    aec = microrts_env.env()
    aec.reset(seed=0)
    assert set(aec.infos["heavy_0"]) == FLAT_KEYS | PAIRS
    nested = microrts_env.env(info_format="nested")
    nested.reset(seed=0)
    assert set(nested.infos["heavy_0"]) == {"unit_id", "alive", "reward_components", "action_result", "game"}
    with pytest.raises(ValueError, match="info_format"):
        microrts_env.parallel_env(info_format="dicts")


def test_per_unit_vector_env_infos_in_both_formats():
    flat = microrts_env.vector_parallel_env(2)
    _, infos = flat.reset(seed=0)
    keys = {k for k in infos if not k.startswith("_")}
    assert keys == FLAT_KEYS | PAIRS and all(f"_{k}" in infos for k in keys)
    assert infos["game_hp"].shape == (4, 2) and infos["action_result"].dtype.kind == "i"
    nested = microrts_env.vector_parallel_env(2, info_format="nested")
    _, infos = nested.reset(seed=0)
    nested_keys = {"alive", "unit_id", "game", "reward_components", "action_result"}
    assert {k for k in infos if not k.startswith("_")} == nested_keys
    assert infos["action_result"].tolist() == ["no_action"] * 4
    with pytest.raises(ValueError, match="info_format"):
        microrts_env.vector_parallel_env(2, info_format="dicts")
