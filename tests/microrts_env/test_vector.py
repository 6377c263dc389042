"""The native batched vector envs against independent envs: for the same seeds and actions, every observation,
reward, end flag and info of ``microrts_env.vector_env`` / ``vector_parallel_env`` equals that of N single envs
(Gymnasium's ``SyncVectorEnv`` over ``MicroRTS/Tactical-v0``; N PettingZoo parallel envs), through many episode
ends, in every opponent (fixed or drawn per episode), engine generator, action mode and observation type; then
seeding, bad input, close, the interpreter, a soak over random scenarios, and the SB3 / PufferLib adapters driven
by the real libraries."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import microrts_env
from microrts_env.engine.layout import G_N_EVENTS, G_N_MOVES
from microrts_env.engine.state import State
from microrts_env.envs.actions import RESULT_NAMES
from microrts_env.envs.step import P_NOOP, TL_OVER, new_buffers, observe
from microrts_env.envs.vector import TacticalVectorEnv, TacticalVectorParallelEnv

ID = "MicroRTS/Tactical-v0"
CONFIGS = [
    {},
    {"opponent": "hold", "random_start": True, "start_jitter": 3},
    {"opponent": "idle", "partial_obs": True, "obs_type": "grid"},
    {"opponent": "focus", "action_mode": "primitive", "random_start": True},
    {"action_mode": "primitive", "obs_type": "grid", "partial_obs": True, "flat_obs": True},
    {"scenario": "walls", "random_start": True, "flat_obs": True, "utt": 3},
    {"scenario": "melee8x8", "opponent": "focus", "partial_obs": True},
    {"scenario": "melee24x24", "random_start": True, "start_jitter": 1},
    {"scenario": "walls12", "opponent": "rush", "utt": 2, "random_start": True, "start_jitter": 1},
    {"opponents": ("rush", "hold", "idle", "focus"), "random_start": True},
    {"opponents": ("focus", "rush"), "rng": "java", "utt": 3, "partial_obs": True},
    {"scenario": "walls", "rng": "java", "action_mode": "primitive", "obs_type": "grid"},
    {"scenarios": ("pens_base_open", "pens_units_open"), "opponents": ("rush", "hold"), "random_start": True},
    {"scenarios": ("pens_units_open", "pens_base_open"), "obs_type": "grid", "partial_obs": True},
]
CONFIG_IDS = ["-".join(f"{k}={v}" for k, v in c.items()) or "default" for c in CONFIGS]


def assert_same(ours, theirs, where: str) -> None:
    """Equal values: dicts key by key (every key of ours), arrays element by element (floats bit for bit); an
    object array of lists (SyncVectorEnv's ``hp``) equals our 2-D int array."""
    if isinstance(ours, dict):
        assert isinstance(theirs, dict), where
        for key in ours:
            assert key in theirs, f"{where}: {key} missing"
            assert_same(ours[key], theirs[key], f"{where}/{key}")
        return
    if isinstance(ours, tuple):
        assert isinstance(theirs, tuple) and len(ours) == len(theirs), where
        for k, (a, b) in enumerate(zip(ours, theirs, strict=True)):
            assert_same(a, b, f"{where}[{k}]")
        return
    a, b = np.asarray(ours), np.asarray(theirs)
    if b.dtype == object and a.dtype != object:
        b = np.array([np.asarray(x) for x in b])
    assert a.shape == b.shape and np.array_equal(a, b), f"{where}:\n ours   {a}\n theirs {b}"


def masked_actions(rng: np.random.Generator, masks: np.ndarray, uniform: float = 0.2) -> np.ndarray:
    """A legal action per row of ``masks`` (..., n_actions), except a fraction ``uniform`` drawn from the whole
    space (any action is accepted; one that cannot apply leaves the unit waiting)."""
    keys = rng.random(masks.shape) * masks
    actions = keys.argmax(-1)
    wild = rng.random(actions.shape) < uniform
    return np.where(wild, rng.integers(0, masks.shape[-1], actions.shape), actions)


def rows_of(infos: dict, rows: np.ndarray) -> dict:
    """The entries of the games ``rows`` (a mask) of a batched info dict, ``_key`` masks left out."""
    return {
        k: rows_of(v, rows) if isinstance(v, dict) else np.asarray(v)[rows]
        for k, v in infos.items()
        if not k.startswith("_")
    }


def single_envs(n: int, autoreset_mode=AutoresetMode.NEXT_STEP, **kw) -> SyncVectorEnv:
    return SyncVectorEnv([lambda: gymnasium.make(ID, **kw) for _ in range(n)], autoreset_mode=autoreset_mode)


# ---- equivalence with independent single envs ---------------------------------------------------------------------
@pytest.mark.parametrize("kw", CONFIGS, ids=CONFIG_IDS)
def test_vector_env_equals_single_envs(kw):
    n, steps = 3, 400
    kw = {"max_cycles": 90, **kw}
    ours, theirs = microrts_env.vector_env(n, **kw), single_envs(n, **kw)
    assert ours.single_observation_space == theirs.single_observation_space
    assert ours.single_action_space == theirs.single_action_space
    obs, infos = ours.reset(seed=11)
    ref_obs, ref_infos = theirs.reset(seed=11)
    assert_same(obs, ref_obs, "reset obs")
    assert_same(infos, ref_infos, "reset infos")
    rng = np.random.default_rng(5)
    n_units = len(ours.possible_agents)
    ends = 0
    played = []  # the opponents the games' episodes drew
    layouts = []  # and their layouts
    for t in range(steps):
        played += ours.unwrapped._core.games.red.tolist()
        layouts += ours.unwrapped.scenario_indices.tolist()
        masks = ours.action_masks().reshape(n, n_units, -1)
        actions = masked_actions(rng, masks)
        got, want = ours.step(actions), theirs.step(actions)
        for name, a, b in zip(("obs", "reward", "terminated", "truncated", "infos"), got, want, strict=True):
            assert_same(a, b, f"step {t} {name}")
        assert got[1].dtype == np.float64 and got[2].dtype == got[3].dtype == np.bool_
        assert ours.observation_space.contains(got[0])
        ends += int((got[2] | got[3]).sum())
    assert ends >= 6  # many episode ends (and so many autoresets) were compared
    assert len(set(played)) == len(set(kw.get("opponents", ()))) or "opponents" not in kw
    assert set(layouts) == set(range(len(kw.get("scenarios", ())) or 1))
    ours.close()
    theirs.close()


@pytest.mark.parametrize("kw", [{}, {"obs_type": "grid", "random_start": True, "flat_obs": True}])
def test_same_step_autoreset_equals_single_envs(kw):
    n = 3
    kw = {"max_cycles": 70, "opponent": "hold", **kw}
    ours = microrts_env.vector_env(n, autoreset_mode="SameStep", **kw)
    theirs = single_envs(n, AutoresetMode.SAME_STEP, **kw)
    assert ours.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert_same(ours.reset(seed=2), theirs.reset(seed=2), "reset")
    rng = np.random.default_rng(1)
    finals = 0
    for t in range(300):
        actions = masked_actions(rng, ours.action_masks().reshape(n, 2, -1))
        (obs, rew, term, trunc, infos), want = ours.step(actions), theirs.step(actions)
        assert_same((obs, rew, term, trunc), want[:4], f"step {t}")
        done = term | trunc
        if done.any():
            finals += int(done.sum())
            assert infos["_final_obs"].tolist() == want[4]["_final_obs"].tolist() == done.tolist()
            for i in np.flatnonzero(done):
                assert_same(infos["final_obs"][i], want[4]["final_obs"][i], f"step {t} final obs {i}")
            assert_same(rows_of(infos["final_info"], done), rows_of(want[4]["final_info"], done), f"final_info {t}")
        assert_same({k: v for k, v in infos.items() if not k.startswith(("final", "_final"))}, want[4], f"info {t}")
    assert finals >= 6


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"obs_type": "grid", "partial_obs": True},
        {"action_mode": "primitive", "random_start": True, "flat_obs": True},
        {"scenario": "melee8x8", "opponent": "hold"},
        {"opponents": ("hold", "focus", "rush"), "rng": "java", "utt": 3},
        {"scenarios": ("pens_base_open", "pens_units_open"), "random_start": True, "start_jitter": 1},
    ],
)
def test_vector_parallel_env_equals_parallel_envs(kw):
    """Row i * n_units + k is agent k of game i of N ``parallel_env(black_death=True)``, next-step autoreset."""
    n = 3
    kw = {"max_cycles": 80, **kw}
    ours = microrts_env.vector_parallel_env(n, **kw)
    theirs = [microrts_env.parallel_env(black_death=True, **kw) for _ in range(n)]
    agents = theirs[0].possible_agents
    n_units = len(agents)
    assert ours.num_envs == n * n_units and ours.single_observation_space == theirs[0].observation_space(agents[0])

    def check(got_obs, got_infos, i, ref_obs, ref_infos, where):
        for k, a in enumerate(agents):
            r = i * n_units + k
            assert_same(
                {key: v[r] for key, v in got_obs.items()} if isinstance(got_obs, dict) else got_obs[r],
                ref_obs[a],
                f"{where} obs {a}",
            )
            ref = ref_infos[a]  # every key of the parallel env's (flat) info, and no other but the _key masks
            assert {k for k in got_infos if not k.startswith("_")} == set(ref), where
            assert_same({k: v[r] for k, v in got_infos.items() if k in ref}, ref, f"{where} info {a}")

    obs, infos = ours.reset(seed=4)
    for i, env in enumerate(theirs):
        check(obs, infos, i, *env.reset(seed=4 + i), f"reset {i}")
    rng = np.random.default_rng(3)
    ended = [False] * n
    ends = 0
    for t in range(300):
        actions = masked_actions(rng, ours.action_masks())
        obs, rewards, term, trunc, infos = ours.step(actions)
        for i, env in enumerate(theirs):
            rows = slice(i * n_units, (i + 1) * n_units)
            if ended[i]:  # the step after an end resets the game
                check(obs, infos, i, *env.reset(), f"step {t} reset {i}")
                assert not rewards[rows].any() and not term[rows].any() and not trunc[rows].any()
                ended[i] = False
                continue
            ref_obs, ref_rew, ref_term, ref_trunc, ref_infos = env.step(
                {a: int(actions[i * n_units + k]) for k, a in enumerate(agents)}
            )
            check(obs, infos, i, ref_obs, ref_infos, f"step {t} game {i}")
            assert rewards[rows].tolist() == [ref_rew[a] for a in agents]
            assert term[rows].tolist() == [ref_term[a] for a in agents]
            assert trunc[rows].tolist() == [ref_trunc[a] for a in agents]
            ended[i] = not env.agents
            ends += ended[i]
    assert ends >= 6


def test_make_vec_vector_entry_point_and_time_limit():
    """``make_vec`` gives the native env with the registered ``max_episode_steps``; a step limit below
    ``max_cycles`` truncates as Gymnasium's TimeLimit does in the sync env (time features still over max_cycles)."""
    envs = gymnasium.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(envs.unwrapped, TacticalVectorEnv) and envs.unwrapped.max_episode_steps == 3000
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    envs.close()
    kw = {"max_cycles": 100, "max_episode_steps": 45, "opponent": "idle"}
    ours = gymnasium.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", **kw)
    theirs = gymnasium.make_vec(ID, num_envs=2, vectorization_mode="sync", **kw)
    assert_same(ours.reset(seed=0), theirs.reset(seed=0), "reset")
    truncations = 0
    for t in range(100):
        actions = np.zeros((2, 2), dtype=np.int64)
        got, want = ours.step(actions), theirs.step(actions)
        assert_same(got, want, f"step {t}")
        truncations += int(got[3].sum())
    assert truncations == 4  # two episodes of 45 steps in each game


# ---- seeding ------------------------------------------------------------------------------------------------------
def test_seeds_follow_gymnasium():
    """Game i of ``reset(seed=s)`` is a single env reset with ``s + i``; a list seeds game by game (None: the game's
    generator goes on); ``reset()`` continues every game's generator as the single env's ``reset()`` does."""
    kw = {"random_start": True, "scenario": microrts_env.Scenario.default().with_utt(3)}
    envs = microrts_env.vector_env(3, flat_obs=True, **kw)
    single = gymnasium.make(ID, flat_obs=True, **kw)

    def starts(obs):
        return obs[:, :, 5:7].tolist()  # the units' x, y

    obs, _ = envs.reset(seed=100)
    assert starts(obs) == [single.reset(seed=100 + i)[0][:, 5:7].tolist() for i in range(3)]
    expected = []
    for i in range(3):
        single.reset(seed=100 + i)
        expected.append(single.reset()[0][:, 5:7].tolist())
    assert starts(envs.reset()[0]) == expected
    obs, _ = envs.reset(seed=[7, None, 9])
    assert starts(obs)[0] == single.reset(seed=7)[0][:, 5:7].tolist()
    assert starts(obs)[2] == single.reset(seed=9)[0][:, 5:7].tolist()
    for bad, message in (
        (-1, "non-negative integer"),
        (1.5, "non-negative integer"),
        ("3", "non-negative integer"),
        ([1, 2], "2 seeds for 3 games"),
    ):
        with pytest.raises(ValueError, match=message):
            envs.reset(seed=bad)


# ---- bad input, close -----------------------------------------------------------------------------------------------
def test_a_pickled_vector_env_plays_on_as_the_original():
    """A pickled batch (a checkpoint; a copy for another process) continues every game: the compiled reset and step
    entry points are left out of the pickle and made again."""
    envs = microrts_env.vector_env(4, random_start=True)
    envs.reset(seed=5)
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, 4, size=(4, 2)) for _ in range(300)]
    for a in actions[:30]:
        envs.step(a)
    copy = pickle.loads(pickle.dumps(envs))
    for a in actions[30:]:
        mine, theirs = envs.step(a), copy.step(a)
        assert np.array_equal(mine[0]["observation"], theirs[0]["observation"])
        for k in (1, 2, 3):
            assert np.array_equal(mine[k], theirs[k])
    envs.close()
    copy.close()


def test_bad_input_raises_clear_errors():
    envs = microrts_env.vector_env(4)
    with pytest.raises(RuntimeError, match="before reset"):
        envs.step(np.zeros((4, 2), dtype=np.int64))
    envs.reset(seed=0)
    for bad, message in (
        (np.zeros((4, 2)), "must be integers"),
        (np.zeros((4, 2), dtype=bool), "must be integers"),
        (np.zeros((4, 3), dtype=np.int64), r"must have shape \(4, 2\)"),
        (np.zeros(8, dtype=np.int64), r"must have shape \(4, 2\)"),
        (np.full((4, 2), 4), r"every action must be in 0\.\.3"),
        (np.full((4, 2), -1), r"every action must be in 0\.\.3"),
    ):
        with pytest.raises(ValueError, match=message):
            envs.step(bad)
    envs.step([[0, 1]] * 4)  # lists are integer arrays
    for num_envs in (0, -3, 2.5, True, "4", None):
        with pytest.raises(ValueError, match="num_envs must be a positive integer"):
            microrts_env.vector_env(num_envs)
    with pytest.raises(ValueError, match="scripted policy by name"):
        microrts_env.vector_env(2, opponent=lambda game, player: None)
    with pytest.raises(ValueError, match="autoreset_mode must be one of"):
        microrts_env.vector_env(2, autoreset_mode="Disabled")
    with pytest.raises(ValueError, match="max_episode_steps must be a positive integer"):
        microrts_env.vector_env(2, max_episode_steps=0)
    with pytest.raises(TypeError, match="unknown keyword argument"):
        microrts_env.vector_env(2, oponent="rush")
    with pytest.raises(ValueError, match="unknown opponent"):
        microrts_env.vector_parallel_env(2, opponent="turtle")
    with pytest.raises(ValueError, match="unknown rng 'mersenne'"):
        microrts_env.vector_env(2, rng="mersenne")
    with pytest.raises(ValueError, match="opponents must be scripted policy names"):
        microrts_env.vector_env(2, opponents=["rush", "turtle"])
    par = microrts_env.vector_parallel_env(3, action_mode="primitive")
    par.reset(seed=0)
    with pytest.raises(ValueError, match=r"every action must be in 0\.\.53"):
        par.step(np.full(6, 54))
    with pytest.raises(ValueError, match=r"must have shape \(6,\)"):
        par.step(np.zeros((3, 2), dtype=np.int64))


def test_close_releases_everything():
    envs = microrts_env.vector_env(8, render_mode="ansi")
    envs.reset(seed=0)
    assert len(envs.render()) == 8 and envs.render()[0].startswith("t=0")
    envs.close()
    assert envs.closed and envs._core is None
    for call in (
        lambda: envs.reset(seed=0),
        lambda: envs.step(np.zeros((8, 2), dtype=np.int64)),
        envs.action_masks,
        envs.render,
    ):
        with pytest.raises(RuntimeError, match="closed"):
            call()
    envs.close()  # closing twice is fine


# ---- the interpreter runs the same source -------------------------------------------------------------------------
RUN = """
import hashlib, json, sys
import numpy as np
import microrts_env
kw = json.loads(sys.argv[1])
envs = microrts_env.vector_env(3, **kw)
obs, _ = envs.reset(seed=5)
rng = np.random.default_rng(0)
h = hashlib.sha256()
for t in range(120):
    masks = envs.action_masks().reshape(3, 2, -1)
    obs, rew, term, trunc, infos = envs.step((rng.random(masks.shape) * masks).argmax(-1))
    for a in (obs["observation"], obs["action_mask"], rew, term, trunc, infos["game"]["hp"], infos["game"]["cycle"]):
        h.update(np.ascontiguousarray(a).tobytes())
print(h.hexdigest())
"""


@pytest.mark.slow
@pytest.mark.parametrize(
    "kw",
    [
        {"max_cycles": 50, "random_start": True, "opponents": ["rush", "focus", "hold"], "rng": "java", "utt": 3},
        {"max_cycles": 40, "obs_type": "grid", "action_mode": "primitive", "autoreset_mode": "SameStep"},
        {"max_cycles": 40, "scenarios": ["pens_base_open", "pens_units_open"], "random_start": True},
    ],
)
def test_interpreted_equals_compiled(kw):
    digests = {}
    for jit in ("0", "1"):
        r = subprocess.run(
            [sys.executable, "-c", RUN, json.dumps(kw)],
            capture_output=True,
            text=True,
            check=True,
            env=dict(os.environ, MICRORTS_JIT=jit),
            timeout=900,
        )
        digests[jit] = r.stdout.strip()
    assert digests["0"] == digests["1"]


# ---- a soak over random scenarios ---------------------------------------------------------------------------------
def random_scenario(rng: np.random.Generator) -> dict:
    """A random small layout: walls, a few units of every mobile type for Blue, Red units and buildings,
    random unit table and move-conflict policy."""
    w, h = int(rng.integers(4, 13)), int(rng.integers(4, 13))
    cells = rng.permutation(w * h)
    n_units = int(rng.integers(3, min(12, w * h // 2)))
    n_walls = int(rng.integers(0, w * h // 6 + 1))
    units = []
    for k, c in enumerate(cells[:n_units]):
        player = 0 if k < 2 else int(rng.integers(0, 2))
        kind = (
            ["Worker", "Light", "Heavy", "Ranged"][int(rng.integers(4))]
            if player == 0 or rng.random() < 0.8
            else ["Base", "Barracks"][int(rng.integers(2))]
        )
        units.append({"player": player, "type": kind, "x": int(c % w), "y": int(c // w)})
    walls = [[int(c % w), int(c // w)] for c in cells[n_units : n_units + n_walls]]
    return {
        "width": w,
        "height": h,
        "units": units,
        "walls": walls,
        "utt_version": int(rng.integers(1, 4)),
        "conflict": int(rng.integers(1, 4)),
    }


def soak(games: int, steps: int, seed: int) -> int:
    """Random batched steps (uniform over the action space) of ``games`` random scenarios with random settings:
    every observation in its space, every mask offering the no-op; returns the episode ends seen."""
    rng = np.random.default_rng(seed)
    kw = {
        "scenario": random_scenario(rng),
        "opponent": str(rng.choice(["rush", "hold", "idle", "focus"])),
        "max_cycles": int(rng.integers(20, 400)),
        "random_start": bool(rng.random() < 0.5),
        "partial_obs": bool(rng.random() < 0.5),
        "action_mode": str(rng.choice(["tactical", "primitive"])),
        "obs_type": str(rng.choice(["vector", "grid"])),
        "flat_obs": bool(rng.random() < 0.5),
        "rng": str(rng.choice(["fast", "java"])),
    }
    if rng.random() < 0.3:
        kw["opponents"] = tuple(rng.choice(["rush", "hold", "idle", "focus"], int(rng.integers(1, 4))).tolist())
    make = microrts_env.vector_env if rng.random() < 0.5 else microrts_env.vector_parallel_env
    envs = make(games, autoreset_mode=str(rng.choice(["NextStep", "SameStep"])), **kw)
    envs.reset(seed=int(rng.integers(2**31)))
    ends = 0
    for _ in range(steps):
        obs, _, term, trunc, _ = envs.step(envs.action_space.sample())
        masks = envs.action_masks().reshape(-1, envs.n_actions)
        assert masks[:, envs.unwrapped._core.setup.params[P_NOOP]].all()  # the no-op is always legal
        assert envs.observation_space.contains(obs)
        ends += int((term | trunc).sum())
    envs.close()
    return ends


def test_random_batched_steps_over_random_scenarios_raise_nothing():
    steps = int(os.environ.get("MICRORTS_SOAK_STEPS", "40000"))  # batched env steps; 1,000,000 in the soak run
    games, per_run = 16, 250
    ends = sum(soak(games, per_run, seed) for seed in range(max(1, steps // (games * per_run))))
    assert ends > 0


@pytest.mark.parametrize("kw", CONFIGS, ids=CONFIG_IDS)
def test_step_outputs_equal_observations_from_scratch(kw):
    """After every step, each game's observation and masks equal what ``step.observe`` computes from the game's
    state alone: the step's shortcuts (a cycle in which only time passed, or in which nobody moved or was hit) keep
    only what such a cycle cannot change. Many steps of the batch run a cycle that moved and hit nobody (counted
    from the engine's move and attack tallies), so the shortcuts are exercised."""
    n, steps = 4, 300
    envs = microrts_env.vector_env(n, max_cycles=120, **kw)
    envs.reset(seed=3)
    still = 0
    for glob in steps_against_fresh_observations(envs, steps, np.random.default_rng(8)):
        still += int(((glob[:, G_N_MOVES] == 0) & (glob[:, G_N_EVENTS] == 0)).sum())
    assert still >= steps * n // 4


def steps_against_fresh_observations(envs, steps: int, rng: np.random.Generator):
    """Step the vector env ``envs`` ``steps`` times with random legal actions from ``rng``; after each step assert
    that every game's observation and masks equal what ``step.observe`` computes from the game's state alone, and
    yield the games' ``glob`` rows ``[num_envs, G_FIELDS]``."""
    core = envs.unwrapped._core
    n = envs.num_envs
    for t in range(steps):
        envs.step(masked_actions(rng, envs.action_masks().reshape(n, len(envs.possible_agents), -1)))
        for i in range(n):
            state = State(*(a[i] for a in core.games[:3]), core.batch.utt, core.games.pa[i], core.games.events[i])
            fresh = new_buffers(core.games.units.shape[1], *core.out.masks.shape[1:], core.out.obs.shape[1:])
            observe(state, core.setup, fresh, bool(core.out.tallies[i, TL_OVER]))
            assert np.array_equal(fresh.obs, core.out.obs[i]), f"step {t} game {i}: observation"
            assert np.array_equal(fresh.masks, core.out.masks[i]), f"step {t} game {i}: masks"
        yield core.games.glob
    envs.close()


# ---- adapters, with the real libraries -----------------------------------------------------------------------------
def test_to_sb3_with_maskable_ppo_and_ppo():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from microrts_env.vector import to_sb3
    from tests.helpers import maskable_ppo

    envs = VecMonitor(to_sb3(microrts_env.vector_env(8, flat_obs=True, max_cycles=60, autoreset_mode="SameStep")))
    model = maskable_ppo(envs, n_envs=8, n_steps=32)
    model.learn(1024)
    assert len(model.ep_info_buffer) >= 8 and all(ep["l"] <= 60 for ep in model.ep_info_buffer)
    envs.close()
    rows = VecMonitor(to_sb3(microrts_env.vector_parallel_env(4, max_cycles=50, autoreset_mode="SameStep")))
    PPO("MultiInputPolicy", rows, n_steps=32, batch_size=64, n_epochs=1, device="cpu", seed=0).learn(512)
    with pytest.raises(ValueError, match="autoreset_mode='SameStep'"):
        to_sb3(microrts_env.vector_env(2))


def test_to_sb3_step_infos():
    from microrts_env.vector import to_sb3

    venv = to_sb3(microrts_env.vector_env(3, max_cycles=30, opponent="idle", autoreset_mode="SameStep"))
    venv.seed(5)
    first = venv.reset()
    single = gymnasium.make(ID, max_cycles=30, opponent="idle")
    assert np.array_equal(first["observation"][1], single.reset(seed=6)[0]["observation"])
    for _ in range(30):
        venv.step_async(np.full((3, 2), 3))
        obs, rewards, dones, infos = venv.step_wait()
        assert rewards.dtype == np.float32
    assert dones.all() and all(i["TimeLimit.truncated"] for i in infos)
    assert all(i["game"]["cycle"] == 30 and i["game"]["winner"] == microrts_env.WINNER_DRAW for i in infos)
    assert infos[0]["terminal_observation"]["observation"].shape == (2, 30)
    assert (obs["observation"][:, :, 28] == 0).all()  # the next episodes started
    venv.close()


def test_puffer_env_native_and_serial():
    pufferlib = pytest.importorskip("pufferlib")
    pytest.importorskip("pufferlib.vector")  # pufferlib.vector.make

    from microrts_env.vector import puffer_env

    envs = pufferlib.vector.make(puffer_env, env_kwargs={"num_envs": 6, "max_cycles": 60}, backend=pufferlib.PufferEnv)
    assert isinstance(envs, pufferlib.PufferEnv) and envs.num_agents == 12
    reference = microrts_env.vector_parallel_env(6, max_cycles=60, flat_obs=True, autoreset_mode="SameStep")
    obs, _ = envs.reset(seed=3)
    ref_obs, _ = reference.reset(seed=3)
    assert np.array_equal(obs, ref_obs) and np.shares_memory(envs.observations, envs._core.out.obs)
    rng = np.random.default_rng(0)
    episodes = []
    for _ in range(200):
        actions = masked_actions(rng, envs.action_masks())
        obs, rewards, terminals, truncations, infos = envs.step(actions)
        ref_obs, ref_rewards, ref_term, ref_trunc, _ = reference.step(actions)
        assert np.array_equal(obs, ref_obs) and np.array_equal(rewards, ref_rewards.astype(np.float32))
        assert np.array_equal(terminals, ref_term) and np.array_equal(truncations, ref_trunc)
        episodes += infos
    assert len(episodes) >= 6 and all(e["episode_length"] <= 60 for e in episodes)
    assert all(set(e) == {"episode_return", "episode_length", "f_base", "win"} for e in episodes)
    serial = pufferlib.vector.make(
        puffer_env, env_kwargs={"num_envs": 3, "max_cycles": 40}, backend=pufferlib.vector.Serial, num_envs=2
    )
    serial.async_reset(7)
    first = serial.recv()[0].copy()
    assert first.shape == (12, 30)
    for _ in range(50):
        serial.send(np.full(12, 3, dtype=np.int32))
        serial.recv()
    serial.close()


def test_the_result_codes_of_the_envs_are_the_names():
    assert RESULT_NAMES == ("issued", "ignored_busy", "not_applicable", "already_there", "no_action", "dead")
    assert issubclass(TacticalVectorParallelEnv, gymnasium.vector.VectorEnv)
