"""gym-microrts 0.4.3's ``MicroRTSGridModeVecEnv`` over the real ``tests.JNIGridnetVecClient`` of its jar, through
JPype, for the equality test (tests/microrts_env/test_gridnet_jni.py) and the bench's ``gridnet_vec_vs_jni``.

0.4.3's own Python needs gym 0.18 and a NumPy before 1.24, so :class:`JniVecEnv` re-implements its few numpy lines
(``gym_microrts/envs/new_vec_env.py``: ``_encode_obs``, ``step_async``'s action arrays, ``get_action_mask``'s
reshaping). Needs a JDK, JPype1 (the ``test`` extra), ``MICRORTS_JAR`` and ``MICRORTS_MAPS`` (the client reads
``maps/...`` under its parent).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

ACTION_NVEC = (6, 4, 4, 4, 4, 7, 49)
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


def _jpype() -> Any:
    """JPype with the JVM started on ``MICRORTS_JAR`` (once per process)."""
    import jpype
    import jpype.imports

    if not jpype.isJVMStarted():
        jpype.addClassPath(os.environ["MICRORTS_JAR"])
        jpype.startJVM(convertStrings=False)
    return jpype


class JniVecEnv:
    """0.4.3's ``MicroRTSGridModeVecEnv`` (full observability) over the real ``JNIGridnetVecClient``."""

    def __init__(
        self, num_selfplay_envs: int, num_bot_envs: int, ai2s: list[str], map_path: str, max_steps: int
    ) -> None:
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
        bots = [jpype.JClass(JAVA_AI[a])() if a == "passiveAI" else jpype.JClass(JAVA_AI[a])(utt) for a in ai2s]
        root = str(Path(os.environ["MICRORTS_MAPS"]).parent)
        system = jpype.JClass("java.lang.System")
        stdout = system.out  # the clients print the map path and the reward functions: keep stdout for our output
        system.setOut(jpype.JClass("java.io.PrintStream")(jpype.JClass("java.io.OutputStream").nullOutputStream()))
        try:
            self.client = jpype.JClass("tests.JNIGridnetVecClient")(
                num_selfplay_envs, num_bot_envs, max_steps, rfs, root, map_path,
                JArray(jpype.JClass("ai.core.AI"))(bots), utt, False,
            )  # fmt: skip
        finally:
            system.setOut(stdout)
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

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def sample_actions(mask: np.ndarray, source: np.ndarray, rng: np.random.Generator, wild: float = 0.0) -> np.ndarray:
    """Actions ``(envs, cells * 7)`` for the cells ``source`` flags (0 elsewhere: neither env reads them): each
    component drawn uniformly among the values its part of ``mask`` allows (any value when none), or, for a ``wild``
    share of those cells, uniformly over the whole component."""
    n, cells, _ = mask.shape
    out = np.zeros((n, cells, len(ACTION_NVEC)), dtype=np.int64)
    env, cell = np.nonzero(source == 1)
    wild_rows = rng.random(len(env)) < wild
    bounds = np.cumsum((0, *ACTION_NVEC))
    for k in range(len(ACTION_NVEC)):
        part = mask[env, cell, bounds[k] : bounds[k + 1]] == 1
        allowed = part | wild_rows[:, None] | ~part.any(-1, keepdims=True)
        out[env, cell, k] = np.argmax(rng.random(part.shape) * allowed, -1)
    return out.reshape(n, -1)
