"""The envs with the RL tools researchers use, run unmodified: Gymnasium's wrappers and vector envs, SB3, sb3-contrib,
SuperSuit, and PettingZoo's / Gymnasium's own checkers in every observation and action mode."""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import gymnasium
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test, state_test

import microrts_env
from microrts_env.envs.parallel import GRID_PLANES
from tests.helpers import maskable_ppo, tiny

ID = "MicroRTS/Tactical-v0"
MODES = [
    {"action_mode": a, "obs_type": o, "flat_obs": f}
    for a, o, f in itertools.product(("tactical", "primitive"), ("vector", "grid"), (False, True))
]
MODE_IDS = [f"{m['action_mode']}-{m['obs_type']}{'-flat' if m['flat_obs'] else ''}" for m in MODES]
ENEMY = GRID_PLANES.index("owner_enemy")


def rush_actions(masks: np.ndarray) -> np.ndarray:
    """ACE while an enemy unit is left, else ACB: masks (..., 4) -> actions (...)."""
    return np.where(masks[..., 0] == 1, 0, 1)


# ---- PettingZoo's and Gymnasium's checkers in every mode ---------------------------------------------------------
@pytest.mark.parametrize("black_death", [False, True])
@pytest.mark.parametrize("kw", MODES, ids=MODE_IDS)
def test_pettingzoo_checkers(kw, black_death):
    kw = {**kw, "black_death": black_death, "max_cycles": 400}
    parallel_api_test(microrts_env.parallel_env(**kw), num_cycles=400)
    parallel_seed_test(lambda: microrts_env.parallel_env(**kw))
    api_test(microrts_env.env(**kw), num_cycles=100)
    state_test(microrts_env.env(**kw), microrts_env.parallel_env(**kw))
    render_test(lambda render_mode=None: microrts_env.env(render_mode=render_mode, **kw))


@pytest.mark.parametrize("kw", MODES, ids=MODE_IDS)
def test_gymnasium_check_env(kw):
    check_env(gymnasium.make(ID, **kw).unwrapped)


def test_performance_benchmark_samples_with_masks(capsys):
    from pettingzoo.test import performance_benchmark

    performance_benchmark(microrts_env.env())  # raises on a mask without a legal action
    assert "turns per second" in capsys.readouterr().out


# ---- masks, black death, info layout -------------------------------------------------------------------------------
@pytest.mark.parametrize("mode", ["tactical", "primitive"])
def test_every_mask_offers_an_action_and_black_death_keeps_agents(mode):
    env = microrts_env.parallel_env(action_mode=mode, black_death=True)
    rng = np.random.default_rng(0)
    obs, infos = env.reset(seed=0)
    deaths = 0
    while env.agents:
        assert env.agents == env.possible_agents  # nobody leaves before the game ends
        for a in env.agents:
            mask = obs[a]["action_mask"]
            assert mask.any() and mask[env.noop_action] == 1
            if not infos[a]["alive"]:
                assert mask.sum() == 1 and not obs[a]["observation"].any()
        obs, rewards, terms, _, infos = env.step(
            {a: rng.choice(np.flatnonzero(obs[a]["action_mask"])) for a in env.agents}
        )
        dead = [a for a in rewards if not infos[a]["alive"]]
        deaths = max(deaths, len(dead))
        for a in dead:
            assert terms[a] == env.game.over
    assert deaths >= 1  # random play against the rush loses units


def test_info_keys_and_types_are_the_same_on_every_step():
    def layout(d):
        return {k: layout(v) if isinstance(v, dict) else (type(v), np.shape(v)) for k, v in d.items()}

    env = gymnasium.make(ID, flat_obs=True)
    _, info = env.reset(seed=0)
    first = layout(info)
    assert "episode" not in info and set(info["game"]) == {"cycle", "hp", "damage_dealt", "kills", "winner"}
    done = False
    while not done:
        _, _, term, trunc, info = env.step(
            env.action_space.sample(mask=tuple(env.unwrapped.action_masks().reshape(2, 4).astype(np.int8)))
        )
        assert layout(info) == first
        done = term or trunc
    par = microrts_env.parallel_env(flat_obs=True)
    _, infos = par.reset(seed=0)
    first = layout(infos["heavy_0"])
    while par.agents:
        _, _, _, _, infos = par.step(dict.fromkeys(par.agents, 0))
        assert all(layout(i) == first for i in infos.values())


def test_winner_codes_by_hand():
    """A Heavy next to a 1-hp Light kills it in one attack (Blue wins); alone against the Light it dies (Red wins)."""
    blue = microrts_env.parallel_env(scenario=tiny(3, 1, (0, "Heavy", 0, 0), (1, "Light", 1, 0, 1)), opponent="idle")
    blue.reset(seed=0)
    while blue.agents:
        _, _, _, _, infos = blue.step({"heavy_0": 0})
    assert infos["heavy_0"]["game_winner"] == microrts_env.WINNER_BLUE == 1
    red = microrts_env.parallel_env(scenario=tiny(3, 1, (0, "Ranged", 0, 0), (1, "Light", 1, 0)))
    red.reset(seed=0)
    while red.agents:
        _, _, _, _, infos = red.step({"ranged_0": 3})
    assert infos["ranged_0"]["game_winner"] == microrts_env.WINNER_RED == 2


# ---- actions: lenient where the ecosystem sends odd but valid input, strict otherwise ----------------------------
def test_action_types():
    env = microrts_env.parallel_env()
    env.reset(seed=0)
    _, _, _, _, infos = env.step({"heavy_0": np.int64(0), "ranged_0": torch.tensor(2)})
    issued = microrts_env.ACTION_RESULTS.index("issued")
    assert infos["heavy_0"]["action_result"] == infos["ranged_0"]["action_result"] == issued
    for bad in (0.7, 1.0, True, "0", None):
        with pytest.raises(ValueError, match="of agent 'heavy_0' is not an integer"):
            env.step({"heavy_0": bad})
    g = gymnasium.make(ID)
    g.reset(seed=0)
    g.step(torch.tensor([0, 2]))
    g.step([3, 3])
    with pytest.raises(ValueError, match="is not integer-valued"):
        g.step(np.array([0.7, 0.0]))
    with pytest.raises(ValueError, match="outside MultiDiscrete"):
        g.step(np.array([0, 1, 2]))


def test_actions_of_gone_agents_are_ignored():
    env = microrts_env.parallel_env()
    env.reset(seed=0)
    while "ranged_0" in env.agents:  # the Ranged dies first in the default ACE game
        env.step(dict.fromkeys(env.agents, 0))
    assert env.agents == ["heavy_0"]
    _, _, _, _, infos = env.step({"heavy_0": 0, "ranged_0": 0})
    assert list(infos) == ["heavy_0"]
    with pytest.raises(ValueError, match="unknown agent 'worker_0'"):
        env.step({"worker_0": 0})


def test_unwrapped_spec_and_human_render(capsys):
    env = gymnasium.make(ID, render_mode="human")
    assert env.spec.max_episode_steps == env.unwrapped.max_cycles == 3000
    assert env.unwrapped.possible_agents == ["heavy_0", "ranged_0"] and env.unwrapped.game.state.time == 0
    env.reset(seed=0)
    assert env.render() is None and "t=0" in capsys.readouterr().out
    par = microrts_env.parallel_env()
    assert par.state_space.contains(par.reset(seed=0) and par.state())
    with pytest.raises(TypeError, match="black_death is a parallel_env option"):
        gymnasium.make(ID, black_death=True)


# ---- partial observability: the grid shows only what Blue sees --------------------------------------------------
def test_partial_obs_grid_hides_what_blue_cannot_see():
    """At the default start every Red unit is out of sight (the vector features say so too); on a 6x1 strip the
    Heavy (sight 2) sees the Light at distance 2 and not the one at distance 5."""
    full, _ = microrts_env.parallel_env(obs_type="grid").reset(seed=0)
    fog_env = microrts_env.parallel_env(obs_type="grid", partial_obs=True)
    fog, _ = fog_env.reset(seed=0)
    vec, _ = microrts_env.parallel_env(partial_obs=True).reset(seed=0)
    assert full["heavy_0"]["observation"][..., ENEMY].sum() == 5  # 4 Lights and the Base
    assert vec["heavy_0"]["observation"][8] == 0 and vec["heavy_0"]["observation"][29] == 0
    assert fog["heavy_0"]["observation"][..., ENEMY].sum() == 0
    assert fog_env.state()[..., ENEMY].sum() == 5  # the global state is not the agent's view
    sc = tiny(6, 1, (0, "Heavy", 0, 0), (1, "Light", 2, 0), (1, "Light", 5, 0))
    near, _ = microrts_env.parallel_env(scenario=sc, obs_type="grid", partial_obs=True).reset(seed=0)
    assert near["heavy_0"]["observation"][0, :, ENEMY].tolist() == [0, 0, 1, 0, 0, 0]


# ---- Gymnasium wrappers and vector envs -------------------------------------------------------------------------
def test_record_episode_statistics_single():
    env = gymnasium.wrappers.RecordEpisodeStatistics(gymnasium.make(ID))
    obs, _ = env.reset(seed=0)
    done, total = False, 0.0
    while not done:
        obs, r, term, trunc, info = env.step(rush_actions(obs["action_mask"]))
        total += r
        done = term or trunc
    assert info["episode"]["l"] == info["game"]["cycle"] == 314 and info["episode"]["r"] == pytest.approx(total)
    assert info["game"]["winner"] == microrts_env.WINNER_BLUE


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec_through_many_episode_ends(mode):
    envs = gymnasium.wrappers.vector.RecordEpisodeStatistics(
        gymnasium.make_vec(ID, num_envs=3, vectorization_mode=mode, max_cycles=40, opponent="idle")
    )
    obs, infos = envs.reset(seed=3)
    ends = 0
    for _ in range(130):
        obs, _, term, trunc, infos = envs.step(envs.action_space.sample())
        assert infos["game"]["winner"].dtype.kind == "i" and obs["action_mask"].any(axis=-1).all()
        done = term | trunc
        if done.any():
            ends += int(done.sum())
            assert infos["_episode"].tolist() == done.tolist() and (infos["episode"]["l"][done] == 40).all()
            assert (infos["game"]["winner"][done] == microrts_env.WINNER_DRAW).all()  # the idle Red: time-outs
        assert (infos["game"]["winner"][~done] == microrts_env.WINNER_NONE).all()
    assert ends == 9
    envs.close()


def test_make_vec_winner_blue_is_not_zero():
    envs = gymnasium.make_vec(ID, num_envs=2, vectorization_mode="sync")
    obs, _ = envs.reset(seed=0)
    for _ in range(314):
        obs, _, term, _, infos = envs.step(rush_actions(obs["action_mask"]))
    assert term.all() and infos["game"]["winner"].tolist() == [microrts_env.WINNER_BLUE] * 2
    envs.close()


def test_normalize_observation_and_supersuit_wrappers():
    import supersuit as ss

    env = gymnasium.wrappers.NormalizeObservation(gymnasium.make(ID, flat_obs=True))
    env.reset(seed=0)
    env.step(env.action_space.sample())
    par = ss.pad_observations_v0(ss.flatten_v0(microrts_env.parallel_env(flat_obs=True, obs_type="grid")))
    obs, _ = par.reset(seed=0)
    assert obs["heavy_0"].shape == (16 * 16 * len(GRID_PLANES),)


# ---- SB3, sb3-contrib, SuperSuit ----------------------------------------------------------------------------------
@pytest.mark.parametrize("flat", [False, True])
def test_sb3_ppo_with_make_vec_env(flat):
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    envs = make_vec_env(ID, n_envs=2, seed=0, env_kwargs={"max_cycles": 60, "flat_obs": flat})
    model = PPO(
        "MlpPolicy" if flat else "MultiInputPolicy", envs, n_steps=64, batch_size=64, n_epochs=1, device="cpu", seed=0
    )
    model.learn(256)
    assert len(model.ep_info_buffer) >= 4 and all(ep["l"] <= 60 for ep in model.ep_info_buffer)


def test_maskable_ppo_uses_action_masks():
    from stable_baselines3.common.env_util import make_vec_env

    envs = make_vec_env(ID, n_envs=2, seed=0, env_kwargs={"max_cycles": 60, "flat_obs": True})
    model = maskable_ppo(envs, n_envs=2, n_steps=64)
    model.learn(256)
    assert len(model.ep_info_buffer) >= 4


def test_supersuit_to_sb3_recipe():
    import supersuit as ss
    from stable_baselines3 import PPO

    env = microrts_env.parallel_env(max_cycles=60, flat_obs=True, black_death=True)
    env.reset(seed=0)
    env = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 2, num_cpus=1, base_class="stable_baselines3")
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=1, device="cpu")
    model.learn(512)
    assert model.num_timesteps >= 512
    env.close()


# ---- the examples, as CI runs them --------------------------------------------------------------------------------
EXAMPLES = Path(__file__).parents[2] / "examples"


@pytest.mark.slow
@pytest.mark.parametrize(
    "cmd",
    [
        ["maskable_ppo.py", "--timesteps", "4096", "--heldout", "2"],
        ["cleanrl_ppo.py", "--total-timesteps", "4096"],
        ["supersuit_sb3.py", "--timesteps", "4096"],
    ],
    ids=lambda c: c[0],
)
def test_examples_run(cmd):
    r = subprocess.run([sys.executable, str(EXAMPLES / cmd[0]), *cmd[1:]], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.strip()
