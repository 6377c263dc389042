"""``microrts_env.gridnet.MicroRTSGridModeVecEnv`` against the real ``tests.JNIGridnetVecClient`` of gym-microrts
0.4.3's jar, driven through JPype: observations, action masks, raw rewards and dones compared step for step on
random actions sampled from the masks (a tenth of the cells get unmasked random actions, so the actions 0.4.3 drops
or replaces are compared too), self-play and bot envs, several maps and bots. 0.4.3's own Python needs gym 0.18, so
:class:`JniVecEnv` re-implements its few numpy lines (``gym_microrts/envs/new_vec_env.py``).

Needs a JDK, ``MICRORTS_JAR`` (and ``MICRORTS_MAPS``, whose parent the client reads ``maps/...`` from) and JPype1
(the ``test`` extra). The long run (2,000+ steps per case) is ``python -m tests.microrts_env.test_gridnet_jni``,
recorded in docs/results/gridnet_jni/.
"""

from __future__ import annotations

import os
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from microrts_env.gridnet import MicroRTSGridModeVecEnv, microrts_ai
from tests.helpers import needs_java

ACTION_NVEC = (6, 4, 4, 4, 4, 7, 49)
CASES = (  # (map, self-play envs, bots)
    ("maps/8x8/basesWorkers8x8.xml", 2, ("workerRushAI", "passiveAI", "lightRushAI")),
    ("maps/10x10/basesTwoWorkers10x10.xml", 2, ("workerRushAI", "rangedRushAI")),
    ("maps/16x16/basesWorkers16x16.xml", 2, ("heavyRushAI", "workerDefenseAI", "lightDefenseAI")),
    ("maps/8x8/FourBasesWorkers8x8.xml", 2, ("lightRushAI", "rangedDefenseAI")),
)
CI_STEPS = 300
LONG_STEPS = 2000
JAVA_AI = {  # gym-microrts' microrts_ai functions: the Java class each makes
    "passiveAI": "ai.PassiveAI",
    "workerRushAI": "ai.abstraction.WorkerRush",
    "lightRushAI": "ai.abstraction.LightRush",
    "heavyRushAI": "ai.abstraction.HeavyRush",
    "rangedRushAI": "ai.abstraction.RangedRush",
    "workerDefenseAI": "ai.abstraction.WorkerDefense",
    "lightDefenseAI": "ai.abstraction.LightDefense",
    "heavyDefenseAI": "ai.abstraction.HeavyDefense",
    "rangedDefenseAI": "ai.abstraction.RangedDefense",
}


def _jpype():
    """JPype with the JVM started on ``MICRORTS_JAR`` (once per process)."""
    import jpype
    import jpype.imports  # noqa: F401

    if not jpype.isJVMStarted():
        jpype.addClassPath(os.environ["MICRORTS_JAR"])
        jpype.startJVM(convertStrings=False)
    return jpype


class JniVecEnv:
    """0.4.3's ``MicroRTSGridModeVecEnv`` (full observability) over the real ``JNIGridnetVecClient``."""

    def __init__(self, num_selfplay_envs: int, num_bot_envs: int, ai2s: list[str], map_path: str, max_steps: int):
        jpype = _jpype()
        from jpype.types import JArray, JInt

        self.JArray, self.JInt = JArray, JInt
        utt = jpype.JClass("rts.units.UnitTypeTable")()
        rf = "ai.rewardfunction."
        rfs = JArray(jpype.JClass(rf + "RewardFunctionInterface"))(
            [
                jpype.JClass(rf + name)()
                for name in (
                    "WinLossRewardFunction",
                    "ResourceGatherRewardFunction",
                    "ProduceWorkerRewardFunction",
                    "ProduceBuildingRewardFunction",
                    "AttackRewardFunction",
                    "ProduceCombatUnitRewardFunction",
                )
            ]
        )
        bots = [
            jpype.JClass(JAVA_AI[a])() if a == "passiveAI" else jpype.JClass(JAVA_AI[a])(utt) for a in ai2s
        ]
        root = str(Path(os.environ["MICRORTS_MAPS"]).parent)
        self.client = jpype.JClass("tests.JNIGridnetVecClient")(
            num_selfplay_envs, num_bot_envs, max_steps, rfs, root, map_path,
            JArray(jpype.JClass("ai.core.AI"))(bots), utt, False,
        )  # fmt: skip
        self.num_envs = num_selfplay_envs + num_bot_envs
        root_el = ET.parse(Path(root) / map_path).getroot()
        self.height, self.width = int(root_el.get("height")), int(root_el.get("width"))
        self.num_planes = [5, 5, 3, 8, 6]
        cells = self.height * self.width
        self.source_unit_idxs = np.stack([np.arange(cells) for _ in range(self.num_envs)])[:, :, None]

    def _encode_obs(self, obs: np.ndarray) -> np.ndarray:
        obs = obs.reshape(len(obs), -1).clip(0, np.array([self.num_planes]).T - 1)
        planes = np.zeros((self.height * self.width, sum(self.num_planes)), dtype=np.int64)
        planes[np.arange(len(planes)), obs[0]] = 1
        for i in range(1, len(self.num_planes)):
            planes[np.arange(len(planes)), obs[i] + sum(self.num_planes[:i])] = 1
        return planes.reshape(self.height, self.width, -1)

    def reset(self) -> np.ndarray:
        r = self.client.reset([0] * self.num_envs)
        return np.array([self._encode_obs(o) for o in np.array(r.observation)])

    def get_action_mask(self) -> np.ndarray:
        m = np.array(self.client.getMasks(0))
        self.source_unit_mask = m[:, :, :, 0].reshape(self.num_envs, -1)
        return m[:, :, :, 1:].reshape(self.num_envs, self.height * self.width, -1)

    def step(self, actions: np.ndarray):
        JArray, JInt = self.JArray, self.JInt
        actions = actions.reshape((self.num_envs, self.width * self.height, -1))
        actions = np.concatenate((self.source_unit_idxs, actions), 2)
        actions = actions[np.where(self.source_unit_mask == 1)]
        per_env, k = [], 0
        for count in self.source_unit_mask.sum(1):
            per_env.append(JArray(JArray(JInt))([JArray(JInt)(actions[k + j].tolist()) for j in range(count)]))
            k += count
        r = self.client.gameStep(JArray(JArray(JArray(JInt)))(per_env), [0] * self.num_envs)
        obs = np.array([self._encode_obs(o) for o in np.array(r.observation)])
        return obs, np.array(r.reward), np.array(r.done)[:, 0]


def sample_actions(mask: np.ndarray, rng: np.random.Generator, wild: float = 0.1) -> np.ndarray:
    """One action array per cell: each component drawn uniformly among the values its part of ``mask`` allows (0
    when none), or, for a ``wild`` share of the cells, uniformly over the whole component."""
    n, cells, _ = mask.shape
    out = np.zeros((n, cells, len(ACTION_NVEC)), dtype=np.int64)
    bounds = np.cumsum((0,) + ACTION_NVEC)
    for k, size in enumerate(ACTION_NVEC):
        part = mask[:, :, bounds[k] : bounds[k + 1]].astype(float)
        wild_cells = rng.random((n, cells)) < wild
        part[wild_cells | (part.sum(-1) == 0)] = 1.0
        cdf = np.cumsum(part / part.sum(-1, keepdims=True), -1)
        out[:, :, k] = np.minimum((rng.random((n, cells, 1)) > cdf).sum(-1), size - 1)
    return out.reshape(n, -1)


def compare(map_path: str, selfplay: int, bots: tuple[str, ...], steps: int, seed: int, max_steps: int) -> dict:
    """Run both envs ``steps`` steps on the same actions; assert every array equal; return counts."""
    ours = MicroRTSGridModeVecEnv(
        selfplay, len(bots), max_steps=max_steps, map_path=map_path, ai2s=[getattr(microrts_ai, b) for b in bots]
    )
    java = JniVecEnv(selfplay, len(bots), list(bots), map_path, max_steps)
    np.testing.assert_array_equal(ours.reset(), java.reset())
    rng = np.random.default_rng(seed)
    episodes = 0
    for t in range(steps):
        mask, java_mask = ours.get_action_mask(), java.get_action_mask()
        np.testing.assert_array_equal(mask, java_mask, err_msg=f"mask at step {t}")
        np.testing.assert_array_equal(ours.source_unit_mask, java.source_unit_mask, err_msg=f"source at step {t}")
        actions = sample_actions(mask, rng)
        obs, _, done, infos = ours.step(actions)
        java_obs, java_raw, java_done = java.step(actions)
        raw = np.array([info["raw_rewards"] for info in infos])
        np.testing.assert_array_equal(raw, java_raw, err_msg=f"raw rewards at step {t}")
        np.testing.assert_array_equal(done, java_done, err_msg=f"dones at step {t}")
        np.testing.assert_array_equal(obs, java_obs, err_msg=f"observations at step {t}")
        episodes += int(done.sum())
    return {"map": map_path, "selfplay_envs": selfplay, "bots": list(bots), "steps": steps, "episode_ends": episodes}


def _java_ready() -> bool:
    try:
        import jpype  # noqa: F401
    except ImportError:
        return False
    return bool(os.environ.get("MICRORTS_MAPS"))


@needs_java
@pytest.mark.skipif(not _java_ready(), reason="needs JPype1 (the test extra) and MICRORTS_MAPS")
@pytest.mark.parametrize("case", CASES, ids=[c[0].split("/")[-1] for c in CASES])
def test_gridnet_equals_the_jni_client(case):
    map_path, selfplay, bots = case
    result = compare(map_path, selfplay, bots, CI_STEPS, seed=len(map_path), max_steps=150)
    assert result["episode_ends"] > 0  # the autoreset path ran


def main() -> None:
    """The long run: every case for :data:`LONG_STEPS` steps (episodes up to 2,000 steps, 0.4.3's default, and up
    to 300, so that resets happen), printed as JSON lines with the wall time."""
    import json

    for max_steps in (2000, 300):
        for case in CASES:
            start = time.perf_counter()
            result = compare(*case, LONG_STEPS, seed=7, max_steps=max_steps)
            result.update(max_steps=max_steps, wall_s=round(time.perf_counter() - start, 1))
            print(json.dumps(result), flush=True)


if __name__ == "__main__":
    sys.exit(main())
