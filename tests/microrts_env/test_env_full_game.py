"""MicroRTS's AIs as the tactical envs' opponent: Red plays the full game (it harvests and produces), the Blue agents
stay the units present at reset, a seeded reset replays its episode exactly, and the single and vector envs agree
step for step (docs/envs.md, "Opponents")."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import microrts_env
from microrts_env import EpisodeSpec
from microrts_env.engine import layout as L
from microrts_env.envs.spec import OPPONENT_NAMES, SpecError
from tests.microrts_env.test_vector import assert_same, masked_actions, single_envs, steps_against_fresh_observations

MAP16 = "maps/16x16/basesWorkers16x16.xml"
MAP8 = "maps/8x8/basesWorkers8x8.xml"


def test_every_microrts_ai_is_an_opponent_and_the_random_ones_are_not_deterministic():
    assert set(L.FULL_GAME_AIS) <= set(OPPONENT_NAMES)
    for name in L.FULL_GAME_AIS:
        spec = EpisodeSpec(MAP8, opponent=name)
        assert spec.scripted and spec.deterministic() == (name not in L.RANDOM_AI_NAMES), name
        assert EpisodeSpec(MAP8, opponents=("WorkerRush", name)).deterministic() == (name == "WorkerRush"), name
    assert EpisodeSpec(MAP8, opponents=("LightRush", "LightRush")).deterministic()
    with pytest.raises(SpecError, match=r"unknown opponent 'NaiveMCTS'; expected one of rush, .*, RandomAI or a"):
        EpisodeSpec(MAP8, opponent="NaiveMCTS")


def play_parallel(env, seed: int, action_seed: int) -> tuple[list, object]:
    """One episode of a parallel env with random legal actions: every step's outputs, and the game at its end."""
    obs, infos = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    steps = [(obs, infos)]
    while env.agents:
        actions = {a: int(rng.choice(np.flatnonzero(obs[a]["action_mask"]))) for a in env.agents}
        obs, rewards, term, trunc, infos = env.step(actions)
        steps.append((obs, rewards, term, trunc, infos))
    return steps, env.game


def test_a_rush_opponent_plays_the_full_game_and_a_seeded_reset_replays_it():
    env = microrts_env.parallel_env(scenario=MAP16, opponent="WorkerRush", max_cycles=1000)
    agents = list(env.possible_agents)
    first, game = play_parallel(env, seed=7, action_seed=1)
    s = game.state
    assert s.glob[L.G_PRODUCED + 1] > 0 and s.glob[L.G_N] > len(EpisodeSpec(MAP16).game_scenario.units)
    assert s.glob[L.G_PRODUCED] == 0  # Blue (its agents and its Base, which nobody orders) produced nothing
    assert env.possible_agents == agents  # the agents are the units at reset
    last = next(iter(first[-1][4].values()))["game_hp"].tolist()
    assert last == [s.team_hp(0), s.team_hp(1)]  # every living unit of a team, produced ones included
    again, _ = play_parallel(env, seed=7, action_seed=1)
    assert len(again) == len(first)
    for t, (a, b) in enumerate(zip(first, again, strict=True)):
        assert_same(a, b, f"step {t}")


@pytest.mark.parametrize("opponent", ["WorkerRush", "RandomBiasedAI"])
def test_parallel_api_with_a_full_game_opponent(opponent):
    parallel_api_test(microrts_env.parallel_env(scenario=MAP8, opponent=opponent), num_cycles=300)


@pytest.mark.parametrize(
    "kw",
    [
        {"scenario": MAP16, "opponent": "LightRush"},
        {"scenario": MAP8, "opponent": "RandomBiasedAI"},
        {"scenario": MAP8, "opponent": "RandomBiasedAI", "rng": "java", "partial_obs": True},
        {"scenario": MAP8, "opponents": ("WorkerRush", "RandomAI", "rush"), "obs_type": "grid"},
    ],
    ids=["LightRush", "RandomBiasedAI", "RandomBiasedAI-java-fog", "mixed-grid"],
)
def test_vector_env_equals_single_envs_against_full_game_ais(kw):
    """The vector env's games, reset with the same seeds, are the single envs' episode after episode (their AI
    streams drawn from each reset's seed), and Red produces units in them."""
    n, steps = 3, 500
    kw = {"max_cycles": 200, **kw}
    ours, theirs = microrts_env.vector_env(n, **kw), single_envs(n, **kw)
    assert_same(ours.reset(seed=21), theirs.reset(seed=21), "reset")
    rng = np.random.default_rng(2)
    produced = ends = 0
    n_agents = len(ours.possible_agents)
    for t in range(steps):
        actions = masked_actions(rng, ours.action_masks().reshape(n, n_agents, -1))
        got, want = ours.step(actions), theirs.step(actions)
        for name, a, b in zip(("obs", "reward", "terminated", "truncated", "infos"), got, want, strict=True):
            assert_same(a, b, f"step {t} {name}")
        assert ours.observation_space.contains(got[0])
        produced = max(produced, int(ours.unwrapped._core.games.glob[:, L.G_PRODUCED + 1].max()))
        ends += int((got[2] | got[3]).sum())
    assert produced > 0 and ends >= 3
    ours.close()
    theirs.close()


def test_the_gymnasium_env_replays_a_random_ai_episode_from_its_seed():
    def episode(seed: int) -> list:
        env = gymnasium.make("MicroRTS/Tactical-v0", scenario=MAP8, opponent="RandomBiasedAI", rng="java")
        obs, _ = env.reset(seed=seed)
        out = [obs]
        rng = np.random.default_rng(0)
        done = False
        while not done:
            obs, reward, term, trunc, info = env.step(masked_actions(rng, obs["action_mask"]))
            out.append((obs, reward, info["game"]))
            done = term or trunc
        return out

    first, again, other = episode(5), episode(5), episode(6)
    assert len(first) == len(again)
    for t, (a, b) in enumerate(zip(first, again, strict=True)):
        assert_same(a, b, f"step {t}")
    assert [x[2] for x in first[1:]] != [x[2] for x in other[1:]]  # another seed, another game


@pytest.mark.parametrize("opponent", ["LightRush", "RandomBiasedSingleUnitAI"])
def test_step_outputs_equal_observations_from_scratch_while_red_produces(opponent):
    """The step's shortcuts after a cycle that changed no unit keep the observations and masks right when Red
    produces units: a produced unit counts as a change (``engine.loop.changed_units``)."""
    n, steps = 3, 300
    envs = microrts_env.vector_env(n, scenario=MAP16, opponent=opponent, max_cycles=300)
    envs.reset(seed=9)
    produced_steps = 0
    for glob in steps_against_fresh_observations(envs, steps, np.random.default_rng(4)):
        produced_steps += int((glob[:, L.G_N_PRODUCED] > 0).sum())
    assert produced_steps > 0
    envs.close()
