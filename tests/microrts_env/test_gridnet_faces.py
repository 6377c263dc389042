"""The Gymnasium and PettingZoo faces of the gridnet env (``MicroRTS/Gridnet-v0``, its vector form,
``microrts_env.gridnet.parallel_env``): the libraries' API checks, real clients (MaskablePPO, a CleanRL-style loop)
and step-for-step equality with ``MicroRTSGridModeVecEnv``, whose kernels they run."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

import microrts_env  # noqa: F401  (registers MicroRTS/Gridnet-v0)
from microrts_env.gridnet import GridnetEnv, GridnetVectorEnv, MicroRTSGridModeVecEnv, microrts_ai, parallel_env
from microrts_env.gridnet.kernels import ACTION_NVEC

MAP = "maps/8x8/basesWorkers8x8.xml"
CELLS = 64
OFFSETS = np.cumsum([0, *ACTION_NVEC])


def legal_actions(rng: np.random.Generator, masks: np.ndarray) -> np.ndarray:
    """A random legal action per cell for each row of ``masks`` (``(rows, cells * 78)`` or ``(rows, cells, 78)``):
    int64 ``(rows, cells * 7)``, each component drawn among its mask's ones (any value where none is one)."""
    m = masks.reshape(len(masks), CELLS, -1).astype(bool)
    parts = []
    for k in range(len(ACTION_NVEC)):
        sub = m[..., OFFSETS[k] : OFFSETS[k + 1]]
        scores = rng.random(sub.shape) + sub
        parts.append(np.argmax(scores, -1))
    return np.stack(parts, -1).reshape(len(masks), -1)


def test_gymnasium_make_and_check_env():
    env = gymnasium.make("MicroRTS/Gridnet-v0", map=MAP, opponent="workerRushAI", max_steps=50)
    assert env.observation_space.shape == (8, 8, 27)
    assert list(env.action_space.nvec) == list(ACTION_NVEC) * CELLS
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    mask = env.unwrapped.action_masks()
    assert mask.shape == (CELLS * 78,) and mask.dtype == bool and mask.any()
    assert obs in env.observation_space


def test_the_opponent_may_be_a_function_or_a_class_name():
    for opponent in (microrts_ai.lightRushAI, "LightRush"):
        env = GridnetEnv(map=MAP, opponent=opponent)
        env.reset(seed=0)
        env.step(np.zeros(CELLS * 7, dtype=np.int64))
    with pytest.raises(ValueError, match="unknown AI"):
        GridnetEnv(map=MAP, opponent="coacAI")
    with pytest.raises(ValueError, match="6 weights"):
        GridnetEnv(map=MAP, reward_weight=np.ones(5))


@pytest.mark.parametrize("opponent", ["workerRushAI", "randomBiasedAI"])
def test_the_gym_env_equals_the_drop_in_bot_env(opponent):
    """Step for step on a seeded random legal-action sequence: observations, masks, rewards, raw rewards, dones (the
    drop-in shows the next episode's first observation at an episode's end; the Gym env shows it after reset())."""
    max_steps = 80
    ai = getattr(microrts_ai, opponent)
    ref = MicroRTSGridModeVecEnv(0, 1, max_steps=max_steps, ai2s=[ai], map_path=MAP)
    env = GridnetEnv(map=MAP, opponent=opponent, max_steps=max_steps)
    rng = np.random.default_rng(7)
    ref_obs = ref.reset()
    obs, _ = env.reset(seed=0)  # the drop-in seeds game 0 with 0
    ends = 0
    for _ in range(300):
        np.testing.assert_array_equal(obs, ref_obs[0])
        ref_mask = ref.get_action_mask()
        np.testing.assert_array_equal(env.action_masks(), ref_mask[0].reshape(-1).astype(bool))
        actions = legal_actions(rng, ref_mask)
        ref_obs, ref_reward, ref_done, ref_infos = ref.step(actions)
        obs, reward, terminated, truncated, info = env.step(actions[0])
        assert reward == ref_reward[0] and (terminated or truncated) == ref_done[0]
        np.testing.assert_array_equal(info["raw_rewards"], ref_infos[0]["raw_rewards"])
        assert terminated == (ref_done[0] and ref_infos[0]["raw_rewards"][0] != 0)
        if terminated or truncated:
            ends += 1
            obs, _ = env.reset()
    assert ends >= 2


def test_the_parallel_env_equals_the_drop_in_self_play_pair():
    max_steps = 80
    ref = MicroRTSGridModeVecEnv(2, 0, max_steps=max_steps, map_path=MAP)
    env = parallel_env(map=MAP, max_steps=max_steps)
    rng = np.random.default_rng(11)
    ref_obs = ref.reset()
    obs, infos = env.reset(seed=0)
    ends = 0
    for _ in range(200):
        ref_mask = ref.get_action_mask()
        for k, agent in enumerate(env.possible_agents):
            np.testing.assert_array_equal(obs[agent], ref_obs[k])
            np.testing.assert_array_equal(env.action_mask(agent), ref_mask[k].reshape(-1).astype(bool))
            per_component = infos[agent]["action_mask"]  # as MultiDiscrete.sample(mask=...) takes it
            assert len(per_component) == CELLS * len(ACTION_NVEC)
            np.testing.assert_array_equal(np.concatenate(per_component), ref_mask[k].reshape(-1))
        actions = legal_actions(rng, ref_mask)
        ref_obs, ref_reward, ref_done, ref_infos = ref.step(actions)
        obs, rewards, terminations, truncations, infos = env.step(dict(zip(env.possible_agents, actions, strict=True)))
        for k, agent in enumerate(env.possible_agents):
            assert rewards[agent] == ref_reward[k]
            assert (terminations[agent] or truncations[agent]) == ref_done[k]
            np.testing.assert_array_equal(infos[agent]["raw_rewards"], ref_infos[k]["raw_rewards"])
        if not env.agents:
            ends += 1
            obs, infos = env.reset()
    assert ends >= 2


def test_parallel_env_passes_pettingzoo_api_and_seed_tests():
    parallel_api_test(parallel_env(map=MAP, max_steps=60), num_cycles=100)
    parallel_seed_test(lambda: parallel_env(map=MAP, max_steps=60), num_cycles=20)


def test_the_vector_form_equals_single_envs_with_next_step_autoreset():
    n, max_steps = 3, 30
    envs = gymnasium.make_vec(
        "MicroRTS/Gridnet-v0", num_envs=n, vectorization_mode="vector_entry_point", map=MAP, max_steps=max_steps
    )
    assert (
        isinstance(envs, GridnetVectorEnv)
        and envs.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    )
    singles = [GridnetEnv(map=MAP, max_steps=max_steps) for _ in range(n)]
    rng = np.random.default_rng(5)
    obs, _ = envs.reset(seed=3)
    single_obs = [e.reset(seed=3 + i)[0] for i, e in enumerate(singles)]
    ended = np.zeros(n, dtype=bool)
    ends = 0
    for _ in range(2 * max_steps + 2):
        np.testing.assert_array_equal(obs, np.stack(single_obs))
        masks = envs.action_masks()
        np.testing.assert_array_equal(masks, np.stack([e.action_masks() for e in singles]))
        actions = legal_actions(rng, masks)
        obs, rewards, terminations, truncations, infos = envs.step(actions)
        assert infos["raw_rewards"].shape == (n, 6) and infos["_raw_rewards"].all()
        for i, e in enumerate(singles):
            if ended[i]:  # NEXT_STEP: this step reset game i, ignoring its actions
                single_obs[i], _ = e.reset()
                assert rewards[i] == 0.0 and not terminations[i] and not truncations[i]
                continue
            single_obs[i], reward, terminated, truncated, _ = e.step(actions[i])
            assert (reward, terminated, truncated) == (rewards[i], terminations[i], truncations[i])
        ended = terminations | truncations
        ends += int(ended.sum())
    assert ends >= 2 * n


def test_maskable_ppo_learns_on_the_gym_env():
    """One rollout and one update (sb3-contrib builds one torch Categorical per action component, 448 here, at
    every step: about 0.3 s a step, so a longer run is left out of the quick tests)."""
    from sb3_contrib import MaskablePPO

    env = gymnasium.make("MicroRTS/Gridnet-v0", map=MAP, opponent="workerRushAI", max_steps=100)
    model = MaskablePPO("MlpPolicy", env, n_steps=32, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.learn(32)
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, action_masks=env.unwrapped.action_masks())
    assert env.action_space.contains(action)


def test_a_cleanrl_style_loop_over_the_vector_form():
    """A linear masked policy over the vector form: logits per cell and component, masked, sampled."""
    envs = GridnetVectorEnv(4, map=MAP, opponent="lightRushAI", max_steps=40)
    rng = np.random.default_rng(0)
    weights = rng.normal(size=(27, sum(ACTION_NVEC)))
    obs, _ = envs.reset(seed=0)
    returns = np.zeros(4)
    for _ in range(60):
        logits = obs.reshape(4, CELLS, 27) @ weights
        masks = envs.action_masks().reshape(4, CELLS, -1)
        logits = np.where(masks, logits, -1e8)
        actions = legal_actions(rng, masks) * 0
        for k in range(len(ACTION_NVEC)):
            sub = logits[..., OFFSETS[k] : OFFSETS[k + 1]] + rng.gumbel(size=(4, CELLS, ACTION_NVEC[k]))
            actions.reshape(4, CELLS, -1)[..., k] = np.argmax(sub, -1)
        obs, rewards, _, _, _ = envs.step(actions)
        returns += rewards
        assert obs.shape == (4, 8, 8, 27) and rewards.shape == (4,)
    assert np.isfinite(returns).all()
