"""TorchRL's PettingZoo wrapper (BenchMARL's route) on the parallel envs, unmodified: the flat infos become tensors
in its specs, ``check_env_specs`` passes, a rollout runs through episode ends and a collector gathers batches, for
the one-team and the two-team env."""

from __future__ import annotations

import pytest
import torch

import microrts_env

torchrl = pytest.importorskip("torchrl")
from torchrl.collectors import Collector  # noqa: E402 - after the skip: torchrl is a test extra
from torchrl.envs import PettingZooWrapper  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

ENVS = {"one_team": {}, "two_teams": {"red": "agents"}}


def wrapped(**kw) -> PettingZooWrapper:
    return PettingZooWrapper(env=microrts_env.parallel_env(max_cycles=60, **kw), use_mask=True)


@pytest.mark.filterwarnings("ignore:PettingZoo in TorchRL is tested using version")
@pytest.mark.parametrize("kw", ENVS.values(), ids=ENVS.keys())
def test_pettingzoo_wrapper_specs_rollout_and_collector(kw):
    torch.manual_seed(0)
    env = wrapped(**kw)
    groups = {a.rsplit("_", 1)[0] for a in microrts_env.parallel_env(**kw).possible_agents}
    assert set(env.group_map) == groups  # grouped by name: heavy / ranged, or blue_heavy / ... / red_light
    check_env_specs(env)
    keys = set(env.observation_spec[next(iter(groups)), "info"].keys())
    assert {"unit_id", "alive", "action_result", "game_cycle", "game_hp", "reward_kill"} <= keys
    rollout = env.rollout(150, break_when_any_done=False)  # random actions through episode ends (reset in place)
    assert rollout.batch_size == torch.Size([150]) and rollout["next", "done"].sum() >= 2
    group = next(iter(groups))
    assert rollout["next", group, "info", "game_hp"].shape[-1] == 2
    collector = Collector(env, policy=None, frames_per_batch=64, total_frames=128)
    batches = [batch.batch_size for batch in collector]
    collector.shutdown()
    assert batches == [torch.Size([64])] * 2
