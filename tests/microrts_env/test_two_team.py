"""The two-team tactical env (``red="agents"``): Red's units are agents with their own observations, masks and
reward terms, seen from Red's side of the board (turned by 180 degrees), so that one policy plays either side."""

from __future__ import annotations

import dataclasses
import itertools
import subprocess
import sys
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

import microrts_env
from microrts_env import EpisodeSpec, SpecError
from microrts_env.engine import layout as L
from microrts_env.engine.scenario import Scenario
from microrts_env.envs.actions import N_PRIMITIVE, board_action
from microrts_env.envs.infos import REWARD_KEYS
from tests.helpers import tiny

MODES = [
    {"action_mode": a, "obs_type": o, "flat_obs": f}
    for a, o, f in itertools.product(("tactical", "primitive"), ("vector", "grid"), (False, True))
]
MODE_IDS = [f"{m['action_mode']}-{m['obs_type']}{'-flat' if m['flat_obs'] else ''}" for m in MODES]
SYMMETRIC = tiny(8, 8, (0, "Heavy", 1, 2), (0, "Ranged", 2, 1), (1, "Heavy", 6, 5), (1, "Ranged", 5, 6))
"""A position the half turn with the colours swapped maps onto itself: (x, y) -> (7 - x, 7 - y)."""


def mirrored(scenario: Scenario) -> Scenario:
    """``scenario`` turned by 180 degrees with the teams swapped (neutral units stay neutral), unit order kept."""
    w, h = scenario.width, scenario.height
    units = tuple(
        dataclasses.replace(u, player=u.player if u.player < 0 else 1 - u.player, x=w - 1 - u.x, y=h - 1 - u.y)
        for u in scenario.units
    )
    walls = tuple((w - 1 - x, h - 1 - y) for x, y in scenario.walls)
    return dataclasses.replace(scenario, units=units, walls=walls)


def swapped(agent: str) -> str:
    """The agent of the other team with the same unit type and index (``red_light_0`` <-> ``blue_light_0``)."""
    team, rest = agent.split("_", 1)
    return f"{'red' if team == 'blue' else 'blue'}_{rest}"


# ---- names, spec checks --------------------------------------------------------------------------------------------
def test_agent_names_say_the_team_in_the_two_team_env_only():
    two = microrts_env.parallel_env(red="agents")
    assert two.possible_agents == ["blue_heavy_0", "blue_ranged_0"] + [f"red_light_{k}" for k in range(4)]
    assert microrts_env.parallel_env().possible_agents == ["heavy_0", "ranged_0"]
    assert EpisodeSpec(red="agents").team_agents(1) == {f"light_{k}": 2 + k for k in range(4)}


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"opponent": "focus"}, "opponent"),
        ({"opponents": ("rush", "hold")}, "opponents"),
        ({"opponent": lambda game, player: None}, "opponent"),
        ({"partial_obs": True}, "partial_obs"),
        ({"scenario": tiny(3, 1, (0, "Heavy", 0, 0), (1, "Base", 2, 0))}, "scenario"),
    ],
)
def test_what_has_no_role_with_red_agents_is_an_error_naming_the_field(kw, field):
    with pytest.raises(SpecError) as err:
        microrts_env.parallel_env(red="agents", **kw)
    assert err.value.field == field and field in str(err.value)


def test_red_must_be_scripted_or_agents():
    with pytest.raises(SpecError, match="red") as err:
        EpisodeSpec(red="learners")
    assert err.value.field == "red"


@pytest.mark.parametrize(
    "make",
    [
        lambda: gymnasium.make("MicroRTS/Tactical-v0", red="agents"),
        lambda: microrts_env.vector_env(2, red="agents"),
        lambda: microrts_env.vector_parallel_env(2, red="agents"),
    ],
)
def test_the_one_controller_faces_refuse_red_agents(make):
    with pytest.raises(ValueError, match="red='agents'"):
        make()


# ---- PettingZoo's checkers ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("black_death", [False, True])
@pytest.mark.parametrize("kw", MODES, ids=MODE_IDS)
def test_pettingzoo_checkers(kw, black_death):
    kw = {**kw, "red": "agents", "black_death": black_death, "max_cycles": 300}
    parallel_api_test(microrts_env.parallel_env(**kw), num_cycles=300)
    parallel_seed_test(lambda: microrts_env.parallel_env(**kw))
    api_test(microrts_env.env(**kw), num_cycles=100)


# ---- Red's view: Blue's, the board turned by 180 degrees ------------------------------------------------------------
def test_board_action_turns_moves_and_attack_offsets_and_is_its_own_inverse():
    assert [board_action(a, 1) for a in range(5)] == [0, 3, 4, 1, 2]  # up <-> down, right <-> left
    attack = 5 + (0 + 3) * 7 + (2 + 3)  # offset (dx, dy) = (2, 0)
    assert board_action(attack, 1) == 5 + (0 + 3) * 7 + (-2 + 3)
    assert [board_action(board_action(a, 1), 1) for a in range(N_PRIMITIVE)] == list(range(N_PRIMITIVE))
    assert [board_action(a, 0) for a in range(N_PRIMITIVE)] == list(range(N_PRIMITIVE))


@pytest.mark.parametrize("obs_type", ["vector", "grid"])
@pytest.mark.parametrize("action_mode", ["tactical", "primitive"])
def test_in_a_symmetric_position_each_red_unit_sees_what_its_blue_twin_sees(action_mode, obs_type):
    """``SYMMETRIC`` by hand: the Blue Heavy (1,2) sees both Red units at Manhattan distance 8 (the Red Heavy first,
    in unit order), at offsets (+5, +3) and (+4, +4); the Red Heavy (6,5) sees the Blue Heavy at (-5, -3) on the
    board, which its turned view makes (+5, +3), at the turned position (1, 2). So every Red observation and mask
    equals its Blue twin's, and stays so while both teams make the same moves."""
    env = microrts_env.parallel_env(scenario=SYMMETRIC, red="agents", action_mode=action_mode, obs_type=obs_type)
    obs, _ = env.reset(seed=0)
    if obs_type == "vector":
        f = obs["red_heavy_0"]["observation"]
        assert f[5:7].tolist() == pytest.approx([1 / 7, 2 / 7])  # the turned cell (1, 2)
        assert f[9:11].tolist() == [5 / 8, 3 / 8] and f[14:16].tolist() == [4 / 8, 4 / 8]
        assert f[19:21].tolist() == [1 / 8, -1 / 8]  # the Ranged at (5, 6): turned, (2, 1) - (1, 2)
    else:
        planes = obs["red_heavy_0"]["observation"]
        own = microrts_env.envs.parallel.GRID_PLANES.index("this_unit")
        assert planes[2, 1, own] == 1 and planes.sum(axis=(0, 1))[own] == 1  # row y=2, column x=1
    moves = [2, 3] * 15 if action_mode == "primitive" else [3] * 30  # right, down, ... (busy units ignore it); IDLE
    for move in moves:
        for blue in ("blue_heavy_0", "blue_ranged_0"):
            for key in ("observation", "action_mask"):
                assert np.array_equal(obs[blue][key], obs[swapped(blue)][key]), (blue, key, env.game.state.time)
        obs, rewards, *_ = env.step(dict.fromkeys(env.agents, move))
        assert rewards["blue_heavy_0"] == rewards["red_heavy_0"]
        assert rewards["blue_ranged_0"] == rewards["red_ranged_0"]
    cells = env.game.state.units[:4, [L.U_X, L.U_Y]].tolist()
    assert [[7 - x, 7 - y] for x, y in cells[:2]] == cells[2:]
    if action_mode == "primitive":
        assert cells[0] != [1, 2] and cells[1] != [2, 1]  # both Blue units moved (and their Red twins with them)


@pytest.mark.parametrize("obs_type", ["vector", "grid"])
@pytest.mark.parametrize("action_mode", ["tactical", "primitive"])
def test_red_observations_equal_blue_ones_in_the_mirrored_game(action_mode, obs_type):
    """Any position: Red's observations and masks are Blue's in the game turned by 180 degrees with the teams
    swapped (and Blue's are Red's there)."""
    scenario = EpisodeSpec(random_start=True, start_jitter=3).game_scenario.jittered(np.random.default_rng(5), 3)
    kw = {"red": "agents", "action_mode": action_mode, "obs_type": obs_type}
    game, _ = microrts_env.parallel_env(scenario=scenario, **kw).reset(seed=0)
    twin, _ = microrts_env.parallel_env(scenario=mirrored(scenario), **kw).reset(seed=0)
    assert set(game) == {swapped(a) for a in twin}
    for agent in game:
        for key in ("observation", "action_mask"):
            assert np.array_equal(game[agent][key], twin[swapped(agent)][key]), (agent, key)


# ---- Red's rewards ---------------------------------------------------------------------------------------------------
def test_red_reward_terms_by_hand():
    """A Red Light next to a 1-hp Blue Heavy attacks it (ACE) while the Heavy is given nothing: the Light removes
    1 hp and kills within distance 3; the Heavy loses 1 hp. Red wins; every agent's terms sum to its reward."""
    env = microrts_env.parallel_env(scenario=tiny(4, 1, (0, "Heavy", 0, 0, 1), (1, "Light", 1, 0)), red="agents")
    env.reset(seed=0)
    red = dict.fromkeys(REWARD_KEYS, 0.0)
    blue = dict(red)
    while env.agents:
        _, rewards, _, _, infos = env.step({"red_light_0": 0})
        for agent, total in (("red_light_0", red), ("blue_heavy_0", blue)):
            assert rewards[agent] == sum(infos[agent][k] for k in REWARD_KEYS)
            for k in REWARD_KEYS:
                total[k] += infos[agent][k]
    assert red["reward_local_damage"] == 1.0 and red["reward_kill"] == 0.5 and red["reward_self_damage"] == 0.0
    assert blue["reward_self_damage"] == -1.0 and blue["reward_local_damage"] == 0.0
    assert infos["red_light_0"]["game_winner"] == microrts_env.WINNER_RED
    assert infos["red_light_0"]["game_damage_dealt"].tolist() == [0, 1]


def test_blue_plays_as_in_the_one_team_env_when_red_agents_play_the_rush():
    """The same game: Red's agents given the rush's orders (ACE) and Blue's its own reproduce the scripted rush's
    episode for Blue, reward for reward (the one-team env against ``opponent="rush"``)."""
    one = microrts_env.parallel_env(max_cycles=400)
    two = microrts_env.parallel_env(red="agents", max_cycles=400)
    obs1, _ = one.reset(seed=3)
    two.reset(seed=3)
    while one.agents:
        actions = {a: 0 if obs1[a]["action_mask"][0] else 1 for a in one.agents}
        obs1, rewards1, _, _, infos1 = one.step(actions)
        red = dict.fromkeys((a for a in two.agents if a.startswith("red_")), 0)
        _, rewards2, _, _, infos2 = two.step({f"blue_{a}": act for a, act in actions.items()} | red)
        for a in rewards1:
            assert rewards1[a] == rewards2[f"blue_{a}"]
            assert infos1[a]["game_hp"].tolist() == infos2[f"blue_{a}"]["game_hp"].tolist()


# ---- self-play: one policy for both teams ----------------------------------------------------------------------------
def test_supersuit_to_sb3_self_play():
    """PettingZoo's SB3 recipe on the two-team env: SuperSuit's rows are every unit of both teams, one PPO policy."""
    import supersuit as ss
    from stable_baselines3 import PPO

    env = microrts_env.parallel_env(red="agents", max_cycles=60, flat_obs=True, black_death=True)
    env.reset(seed=0)
    env = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 2, num_cpus=1, base_class="stable_baselines3")
    assert env.num_envs == 2 * 6
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, device="cpu")
    model.learn(768)
    assert model.num_timesteps >= 768
    env.close()


def test_cleanrl_self_play_example_runs():
    """examples/selfplay_ppo.py: CleanRL-style masked PPO, one policy for every unit of both teams, over SuperSuit."""
    example = Path(__file__).parents[2] / "examples" / "selfplay_ppo.py"
    args = ["--total-timesteps", "1536", "--num-steps", "64", "--max-cycles", "100"]
    r = subprocess.run([sys.executable, str(example), *args], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "iteration 2/2" in r.stdout and "team return" in r.stdout
