"""The PettingZoo parallel / AEC envs and the Gymnasium env: library conformance, determinism, rewards by hand,
reference traces through the env API, and clear errors."""

from __future__ import annotations

import copy
import pickle

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

import microrts_env
from microrts_env.envs.infos import REWARD_KEYS, game_of, reward_terms
from microrts_env.envs.observations import FEATURE_NAMES
from tests.helpers import DATA, assert_same_trace, read_jsonl, tiny


@pytest.mark.parametrize(
    "kw", [{}, {"action_mode": "primitive"}, {"obs_type": "grid"}, {"random_start": True, "opponent": "hold"}]
)
def test_parallel_api(kw):
    parallel_api_test(microrts_env.parallel_env(**kw), num_cycles=300)


@pytest.mark.parametrize("kw", [{}, {"action_mode": "primitive", "random_start": True}])
def test_parallel_seed(kw):
    parallel_seed_test(lambda: microrts_env.parallel_env(**kw))


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"obs_type": "grid", "opponent": "hold"},
        {"action_mode": "primitive"},
        {"random_start": True, "partial_obs": True, "opponent": "focus", "flat_obs": True},
    ],
)
def test_one_compiled_step_equals_its_phases(kw):
    """A step is one compiled call that skips the players' orders while nobody can act and rewrites only the time
    feature when nothing happened; with a trace recorder it runs phase by phase, skipping nothing: the same
    observations, rewards, ends and infos, through episode ends."""
    kw = {"max_cycles": 300, **kw}
    fast, phased = microrts_env.parallel_env(**kw), microrts_env.parallel_env(record_trace=True, **kw)
    rng = np.random.default_rng(1)
    obs, _ = fast.reset(seed=3)
    assert repr(obs) == repr(phased.reset(seed=3)[0])
    ends = 0
    for _ in range(1500):
        if not fast.agents:
            ends += 1
            assert repr(fast.reset()) == repr(phased.reset())
        masks = {a: fast.action_mask(a) for a in fast.agents}
        actions = {a: int(rng.choice(np.flatnonzero(m))) for a, m in masks.items()}
        out = fast.step(actions)
        assert repr(out) == repr(phased.step(actions))
    assert ends >= 3


def test_aec_api():
    api_test(microrts_env.env(), num_cycles=200)


def test_same_seed_same_everything_for_500_steps():
    def run():
        e = microrts_env.parallel_env(
            scenario=microrts_env.Scenario.default().with_utt(3), random_start=True, max_cycles=400
        )
        rng = np.random.default_rng(5)
        log = [e.reset(seed=11)]
        for _ in range(500):
            if not e.agents:
                log.append(e.reset())
            acts = {a: int(rng.integers(4)) for a in e.agents}
            log.append(e.step(acts))
        return log

    a, b = run(), run()
    assert repr(a) == repr(b)


def test_gymnasium_make_and_check_env():
    env = gymnasium.make("MicroRTS/Tactical-v0")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=0)
    assert obs["observation"].shape == (2, len(FEATURE_NAMES)) and obs["action_mask"].shape == (2, 4)
    terminated = truncated = False
    while not (terminated or truncated):  # ACE while enemy units remain, then ACB on the Base
        action = np.where(obs["action_mask"][:, 0] == 1, 0, 1)
        obs, _, terminated, truncated, info = env.step(action)
    assert info["game"]["winner"] == microrts_env.WINNER_BLUE and info["game"]["cycle"] < 3000


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_envs_step(mode):
    envs = gymnasium.make_vec("MicroRTS/Tactical-v0", num_envs=2, vectorization_mode=mode)
    obs, _ = envs.reset(seed=3)
    for _ in range(20):
        obs, r, *_ = envs.step(envs.action_space.sample())
    assert obs["observation"].shape == (2, 2, len(FEATURE_NAMES)) and r.shape == (2,)
    envs.close()


@pytest.mark.parametrize("name", ["s1_default_utt1", "s2_k2_utt1", "s4_default_utt2"])
def test_blue_playing_ace_reproduces_reference_traces(name):
    path = DATA / f"{name}.jsonl"
    ref = read_jsonl(path)
    env = microrts_env.parallel_env(scenario=path, max_cycles=ref[0]["scenario"]["max_cycles"], record_trace=True)
    env.reset(seed=0)
    f_base = None
    while env.agents:
        _, _, _, _, infos = env.step(dict.fromkeys(env.agents, 0))
        ep = game_of(next(iter(infos.values())))
        f_base = (ep["hp"][0] - ep["hp"][1]) + (ep["damage_dealt"][0] - ep["damage_dealt"][1])
    ours = env.trace_lines()
    assert_same_trace(ours[1:], ref[1:], name)  # the header differs only in p0 ("external")
    s = ref[-1]
    assert f_base == (s["hp"][0] - s["hp"][1]) + (s["damage_dealt"][0] - s["damage_dealt"][1])


def _components(infos, agent):
    return reward_terms(infos[agent])


def test_reward_components_by_hand():
    """Heavy (1,1) ACE on an adjacent 4-hp Light (2,1); Ranged (1,3) MTCA; Red rushes, Base at (4,4).
    All three attacks are issued at t=0 and land at t=5: the Heavy kills the Light, the Light (already dead) still
    hits the Heavy for 2; the Ranged only moves."""
    sc = tiny(5, 5, (0, "Heavy", 1, 1), (0, "Ranged", 1, 3), (1, "Light", 2, 1), (1, "Base", 4, 4))
    env = microrts_env.parallel_env(scenario=sc)
    env.reset(seed=0)
    _, rewards, _, _, infos = env.step({"heavy_0": 0, "ranged_0": 2})
    for a in ("heavy_0", "ranged_0"):
        c = _components(infos, a)
        # spacing (distance 2), formation (the Light is 3 from the Ranged, 1 from the Heavy), 2 enemies alive
        assert c == pytest.approx(
            {
                "local_damage": 0,
                "team_damage": 0,
                "self_damage": 0,
                "spacing": 0.05,
                "formation": 0.05,
                "idle": 0,
                "kill": 0,
                "time_pressure": -0.001,
            }
        )
        assert rewards[a] == pytest.approx(sum(c.values()))
    for _ in range(4):
        _, rewards, _, _, infos = env.step({})
    assert env.game.state.time == 5
    assert _components(infos, "heavy_0") == pytest.approx(
        {
            "local_damage": 4.0,
            "team_damage": 0,
            "self_damage": -2.0,
            "spacing": 0.05,
            "formation": 0.0,
            "idle": 0,
            "kill": 0.5,
            "time_pressure": -0.0005,
        }
    )
    # the Base (4,4) is now the enemy closest to the Ranged, and the Ranged is the closer one: no formation bonus
    assert _components(infos, "ranged_0") == pytest.approx(
        {
            "local_damage": 0,
            "team_damage": 1.0,
            "self_damage": 0,
            "spacing": 0.05,
            "formation": 0.0,
            "idle": 0,
            "kill": 0.5,
            "time_pressure": -0.0005,
        }
    )
    assert game_of(infos["heavy_0"]) == {
        "cycle": 5,
        "hp": [3, 10],
        "damage_dealt": [4, 2],
        "kills": [1, 0],
        "winner": 0,
    }


def test_idle_penalty_and_no_ally_terms():
    env = microrts_env.parallel_env(scenario=tiny(5, 5, (0, "Heavy", 0, 0), (1, "Light", 4, 4)), opponent="idle")
    env.reset(seed=0)
    _, _, _, _, infos = env.step({"heavy_0": 3})  # IDLE, nothing in range -> waits NONE(10)
    assert microrts_env.ACTION_RESULTS[infos["heavy_0"]["action_result"]] == "issued"
    assert _components(infos, "heavy_0") == pytest.approx(
        {
            "local_damage": 0,
            "team_damage": 0,
            "self_damage": 0,
            "spacing": 0,
            "formation": 0,
            "idle": -0.05,
            "kill": 0,
            "time_pressure": -0.0005,
        }
    )
    _, _, _, _, infos = env.step({"heavy_0": 0})
    assert microrts_env.ACTION_RESULTS[infos["heavy_0"]["action_result"]] == "ignored_busy"


def test_reward_weights_override_and_sum():
    env = microrts_env.parallel_env(reward_weights={"spacing": 1.0, "time_pressure": 0.0})
    env.reset(seed=0)
    _, _, _, _, infos = env.step(dict.fromkeys(env.agents, 0))
    assert infos["heavy_0"]["reward_spacing"] == 1.0  # Heavy (3,3) and Ranged (2,2): distance 2
    assert infos["heavy_0"]["reward_time_pressure"] == 0.0
    assert {k for k in infos["heavy_0"] if k.startswith("reward_")} == set(REWARD_KEYS)


def test_dead_agents_leave_and_mask_is_the_noop_while_busy():
    env = microrts_env.parallel_env()
    obs, _ = env.reset(seed=0)
    assert obs["heavy_0"]["action_mask"].tolist() == [1, 1, 1, 1]
    obs, *_ = env.step(dict.fromkeys(env.agents, 0))
    assert obs["heavy_0"]["action_mask"].tolist() == [0, 0, 0, 1]  # moving for 12 cycles: only the no-op (IDLE)
    _, _, _, _, infos = env.step({"heavy_0": 3, "ranged_0": 3})
    assert (
        microrts_env.ACTION_RESULTS[infos["heavy_0"]["action_result"]] == "ignored_busy"
    )  # the no-op keeps the move going
    seen_death = False
    while env.agents:
        before = list(env.agents)
        _, _, term, _, _ = env.step(dict.fromkeys(env.agents, 0))
        for a in before:
            if term[a] and env.game.state.units[env._agent_unit[a], 6] == 0:
                seen_death = True
                assert a not in env.agents
    assert seen_death  # the Ranged dies in the default rush-vs-ACE game


def test_truncation_at_max_cycles():
    env = microrts_env.parallel_env(opponent="idle", max_cycles=30)
    env.reset(seed=0)
    for _ in range(30):
        _, _, term, trunc, infos = env.step(dict.fromkeys(env.agents, 3))
    assert all(trunc.values()) and not any(term.values()) and env.agents == []
    assert infos["heavy_0"]["game_winner"] == microrts_env.WINNER_DRAW


def test_custom_scripted_opponent():
    calls = []

    def focus_heavy(game, player):
        s = game.state
        for u in s.alive():
            if s.units[u, 1] == player and s.units[u, 8] == -1 and s.units[u, 2] == 4:
                game.attack(int(u), 0)  # every idle Light attacks unit 0, the Heavy
        calls.append(s.time)

    env = microrts_env.parallel_env(opponent=focus_heavy, record_trace=True)
    env.reset(seed=0)
    env.step(dict.fromkeys(env.agents, 3))
    line = env.trace_lines()[1]
    assert calls == [0] and all(u["tgt"] == 0 for u in line["units"] if u["type"] == "Light")


def test_render_modes():
    env = microrts_env.parallel_env(render_mode="ansi")
    env.reset(seed=0)
    text = env.render()
    assert text.splitlines()[4][3] == "H" and text.splitlines()[3][2] == "R" and "l" in text
    env = microrts_env.parallel_env(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (256, 256, 3) and frame.dtype == np.uint8
    assert tuple(frame[3 * 16 + 8, 3 * 16 + 8]) == (40, 90, 230)  # the Heavy is drawn in Blue


@pytest.mark.parametrize(
    "kw,message",
    [
        ({"opponent": "turtle"}, "unknown opponent 'turtle'"),
        ({"action_mode": "macro"}, "unknown action_mode 'macro'"),
        ({"obs_type": "pixels"}, "unknown obs_type 'pixels'"),
        ({"render_mode": "pixels"}, "unknown render_mode 'pixels'"),
        ({"reward_weights": {"greed": 1.0}}, "unknown reward component 'greed'"),
        ({"max_cycles": 0}, "max_cycles must be a positive integer"),
        ({"record_trace": "episode.jsonl"}, "record_trace must be a bool, got 'episode.jsonl'"),
        ({"flat_obs": 1}, "flat_obs must be a bool, got 1"),
        ({"black_death": "yes"}, "black_death must be a bool, got 'yes'"),
    ],
)
def test_bad_arguments(kw, message):
    with pytest.raises(ValueError, match=message):
        microrts_env.parallel_env(**kw)


def test_the_gymnasium_and_vector_envs_take_only_bools_for_flags():
    with pytest.raises(ValueError, match="flat_obs must be a bool, got 'yes'"):
        gymnasium.make("MicroRTS/Tactical-v0", flat_obs="yes")
    with pytest.raises(ValueError, match="flat_obs must be a bool, got 0"):
        microrts_env.vector_env(2, flat_obs=0)
    assert microrts_env.parallel_env(flat_obs=np.bool_(True)).flat_obs is True


def test_bad_actions():
    env = microrts_env.parallel_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action 7 of agent 'heavy_0' is outside Discrete\(4\)"):
        env.step({"heavy_0": 7})
    with pytest.raises(ValueError, match="unknown agent 'light_0'"):
        env.step({"light_0": 0})
    with pytest.raises(ValueError, match="actions must be a dict of agent name -> action, got list"):
        env.step([0, 0])
    g = gymnasium.make("MicroRTS/Tactical-v0")
    g.reset(seed=0)
    with pytest.raises(ValueError, match="outside MultiDiscrete"):
        g.step(np.array([0, 9]))


def test_named_scenarios():
    for name, (w, n_units, n_walls) in {
        "default": (16, 7, 0),
        "walls": (16, 7, 12),
        "walls12": (12, 5, 6),
        "melee8x8": (8, 12, 0),
    }.items():
        env = microrts_env.parallel_env(scenario=name)
        assert (env.scenario.width, len(env.scenario.units), len(env.scenario.walls)) == (w, n_units, n_walls)
    assert microrts_env.parallel_env(scenario="melee8x8").possible_agents == [
        "light_0",
        "light_1",
        "heavy_0",
        "heavy_1",
        "ranged_0",
        "ranged_1",
    ]
    with pytest.raises(microrts_env.ScenarioError, match="scenario file not found"):
        microrts_env.parallel_env(scenario="mountains")


def test_partial_observability_hides_enemies_out_of_sight():
    """Default start: the nearest Light (13,10) is far outside the Heavy's and Ranged's sight (2 and 3)."""
    full = microrts_env.parallel_env()
    fog = microrts_env.parallel_env(partial_obs=True)
    a, _ = full.reset(seed=0)
    b, _ = fog.reset(seed=0)
    assert a["heavy_0"]["action_mask"].tolist() == [1, 1, 1, 1]
    assert b["heavy_0"]["action_mask"].tolist() == [0, 0, 1, 1]  # no visible enemy unit or building
    assert a["heavy_0"]["observation"][8] == 1 and b["heavy_0"]["observation"][8] == 0
    _, _, _, _, infos = fog.step({"heavy_0": 0, "ranged_0": 0})  # ACE cannot apply: the units wait
    assert microrts_env.ACTION_RESULTS[infos["heavy_0"]["action_result"]] == "not_applicable"
    sc = tiny(6, 1, (0, "Heavy", 0, 0), (1, "Light", 2, 0), (1, "Light", 5, 0))
    near, _ = microrts_env.parallel_env(scenario=sc, partial_obs=True).reset(seed=0)
    f = near["heavy_0"]["observation"]
    assert f[8] == 1 and f[13] == 0 and f[26] == pytest.approx(0.5)  # sees the Light at distance 2 only


def test_focus_opponent_targets_the_weakest_unit():
    env = microrts_env.parallel_env(opponent="focus", record_trace=True)
    env.reset(seed=0)
    env.step(dict.fromkeys(env.agents, 3))
    lights = [u for u in env.trace_lines()[1]["units"] if u["type"] == "Light"]
    assert lights and all(u["tgt"] == 1 for u in lights)  # the 1-hp Ranged (id 1), not the closer Heavy


@pytest.mark.parametrize("copy_of", ["pickle", "deepcopy"])
def test_an_env_copied_mid_episode_plays_on_as_the_original(copy_of):
    """A pickled or deep-copied env (a checkpoint, a copy sent to another process) continues the same game: the
    compiled step's entry point is left out of the pickle and made again."""
    clone = (lambda env: pickle.loads(pickle.dumps(env))) if copy_of == "pickle" else copy.deepcopy
    gym = gymnasium.make("MicroRTS/Tactical-v0", opponent="rush")
    gym.reset(seed=3)
    par = microrts_env.parallel_env(opponent="rush")
    par.reset(seed=3)
    for _ in range(20):
        gym.step([0, 2])
        par.step({"heavy_0": 0, "ranged_0": 2})
    gym2, par2 = clone(gym), clone(par)
    for _ in range(400):
        a, b = gym.step([1, 0]), gym2.step([1, 0])
        assert np.array_equal(a[0]["observation"], b[0]["observation"]) and a[1:4] == b[1:4]
        if a[2] or a[3]:
            break
    while par.agents:
        actions = dict.fromkeys(par.agents, 1)
        assert par.step(actions)[1] == par2.step(actions)[1]
    assert not par2.agents
