"""``microrts_env.gridnet.MicroRTSGridModeVecEnv`` on its own: gym-microrts 0.4.3's arrays and spaces, its episode
ends and autoreset, and clear errors for bad input (its equality with 0.4.3's JNI client is test_gridnet_jni.py)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from microrts_env.engine.layout import FULL_GAME_AIS
from microrts_env.gridnet import MicroRTSGridModeVecEnv, microrts_ai
from microrts_env.gridnet.microrts_ai import AI_CLASSES

MAP = "maps/8x8/basesWorkers8x8.xml"


def _env(selfplay: int = 2, bots: tuple = (microrts_ai.workerRushAI,), **kw) -> MicroRTSGridModeVecEnv:
    return MicroRTSGridModeVecEnv(selfplay, len(bots), ai2s=list(bots), map_path=MAP, **kw)


def test_arrays_and_spaces_are_0_4_3s():
    env = _env()
    obs = env.reset()
    assert obs.shape == (3, 8, 8, 27) and obs.dtype == np.int32
    assert env.observation_space.shape == (8, 8, 27)
    assert list(env.action_plane_space.nvec) == [6, 4, 4, 4, 4, 7, 49]
    assert env.action_space.shape == (8 * 8 * 7,)
    starts = np.cumsum([0, *env.num_planes])
    for lo, hi in itertools.pairwise(starts):  # one value per feature and cell
        assert (obs[..., lo:hi].sum(-1) == 1).all()
    mask = env.get_action_mask()
    assert mask.shape == (3, 64, 78) and env.source_unit_mask.shape == (3, 64)
    assert (env.source_unit_mask.sum(1) == 2).all()  # a Base and a Worker each
    assert ((mask.sum(-1) > 0) == (env.source_unit_mask == 1)).all()
    obs, reward, done, infos = env.step(np.zeros((3, 64 * 7), dtype=np.int64))
    assert reward.shape == (3,) and done.shape == (3,) and done.dtype == bool
    assert [sorted(i) for i in infos] == [["raw_rewards"]] * 3 and infos[0]["raw_rewards"].shape == (6,)
    assert env.getattr_depth_check("num_envs", True).endswith(".MicroRTSGridModeVecEnv")  # for SB3's wrappers
    assert env.getattr_depth_check("num_envs", False) is None


def test_self_play_players_see_their_own_units_as_owner_1():
    obs = _env(bots=()).reset()
    own, enemy = 10 + 1, 10 + 2  # the owner planes start at 10
    p0_units = obs[0, ..., own] == 1
    assert (obs[1, ..., enemy][p0_units] == 1).all()  # player 0's units are player 1's enemies
    resources = obs[0, ..., 13 + 1] == 1  # type plane 0 + 1: Resource
    assert (obs[0, ..., 10][resources] == 1).all() and (obs[1, ..., own][resources] == 1).all()  # 0.4.3's owner quirk


def test_an_episode_ends_after_max_steps_and_restarts_at_once():
    env = _env(selfplay=0, bots=(microrts_ai.passiveAI,), max_steps=5)
    first = env.reset()
    noop = np.zeros((1, 64 * 7), dtype=np.int64)
    for t in range(5):
        env.get_action_mask()
        obs, _, done, _infos = env.step(noop)
        assert done[0] == (t == 4)
    np.testing.assert_array_equal(obs, first)  # the new episode's first observation
    env.reset()  # 0.4.3's reset() keeps the step count of an unfinished episode
    env.get_action_mask()
    env.step(noop)
    env.reset()
    for t in range(4):
        env.get_action_mask()
        assert env.step(noop)[2][0] == (t == 3)


def test_the_same_actions_replay_the_same_games():
    def run() -> list[np.ndarray]:
        env = _env()
        out = [env.reset()]
        rng = np.random.default_rng(3)
        for _ in range(60):
            mask = env.get_action_mask()
            actions = np.stack([rng.integers(0, n, (3, 64)) for n in env.action_plane_space.nvec], -1)
            actions[..., 0] = np.argmax(rng.random((3, 64, 6)) * mask[..., :6], -1)
            obs, reward, done, _ = env.step(actions.reshape(3, -1))
            out += [obs, reward, done]
        return out

    for a, b in zip(run(), run(), strict=True):
        np.testing.assert_array_equal(a, b)


def test_seed_games_seeds_the_random_ais_draws():
    def run(seeds: list | None) -> list[np.ndarray]:
        env = _env(selfplay=0, bots=(microrts_ai.randomBiasedAI,) * 2)
        if seeds is not None:
            env.seed_games(seeds)
        out = [env.reset()]
        for _ in range(80):
            env.get_action_mask()
            out.append(env.step(np.zeros((2, 64 * 7), dtype=np.int64))[0])
        return out

    default, same, reseeded = run(None), run([0, None]), run([7, 1])  # the constructor seeds game i with i
    for a, b, c in zip(default, same, reseeded, strict=True):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a[1], c[1])
    assert any((a[0] != c[0]).any() for a, c in zip(default, reseeded, strict=True))  # game 0's AI drew otherwise
    with pytest.raises(ValueError, match="one seed"):
        _env().seed_games([1, 2, 3])  # two games: one self-play, one bot


def test_microrts_ai_names_make_the_engine_ais():
    assert set(AI_CLASSES.values()) <= set(FULL_GAME_AIS)
    assert microrts_ai.randomAI(None) == "RandomBiasedSingleUnitAI" and microrts_ai.workerRushAI() == "WorkerRush"
    env = MicroRTSGridModeVecEnv(0, 2, ai2s=["LightRush", microrts_ai.randomBiasedAI], map_path=MAP)
    env.reset()
    env.get_action_mask()
    env.step(np.zeros(2 * 64 * 7, dtype=np.int64))


@pytest.mark.parametrize(
    "args, kwargs, error, match",
    [
        ((0, 0), {}, ValueError, "at least 1"),
        ((1, 0), {}, ValueError, "even"),
        ((0, 2), {"ai2s": [microrts_ai.passiveAI]}, ValueError, "a microrts ai should be provided"),
        ((0, 1), {"ai2s": ["coacAI"]}, ValueError, "unknown AI"),
        ((2, 0), {"map_path": "maps/nowhere.xml"}, FileNotFoundError, "not found"),
        ((2, 0), {"partial_obs": True}, NotImplementedError, "partial_obs"),
    ],
)
def test_bad_constructor_arguments_say_what_is_wrong(args, kwargs, error, match):
    with pytest.raises(error, match=match):
        MicroRTSGridModeVecEnv(*args, **kwargs)


def test_bad_steps_say_what_is_wrong():
    env = _env(selfplay=0)
    with pytest.raises(RuntimeError, match="reset"):
        env.get_action_mask()
    env.reset()
    with pytest.raises(RuntimeError, match="get_action_mask"):
        env.step(np.zeros(64 * 7, dtype=np.int64))
    mask = env.get_action_mask()
    with pytest.raises(ValueError, match="448 integers"):
        env.step(np.zeros(64 * 6, dtype=np.int64))
    actions = np.zeros((1, 64, 7), dtype=np.int64)
    cell = int(np.flatnonzero(env.source_unit_mask[0])[0])
    actions[0, cell, 6] = 49
    with pytest.raises(ValueError, match=f"cell {cell}: action component 6 is 49"):
        env.step(actions)
    actions[0, cell, 6] = 0
    actions[0, env.source_unit_mask[0] == 0, 0] = 9  # the cells not sent are not read, as in 0.4.3
    env.step(actions)
    assert mask.shape == (1, 64, 78)


def test_render_draws_the_first_game():
    env = _env()
    env.reset()
    frame = env.render("rgb_array")
    assert frame.shape == (640, 640, 3) and frame.dtype == np.uint8
    with pytest.raises(ValueError, match="render mode"):
        env.render("video")
