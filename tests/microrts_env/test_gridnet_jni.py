"""``microrts_env.gridnet.MicroRTSGridModeVecEnv`` against the real ``tests.JNIGridnetVecClient`` of gym-microrts
0.4.3's jar, driven through JPype: observations, action masks, raw rewards and dones compared step for step on
random actions sampled from the masks (a tenth of the cells get unmasked random actions, so the actions 0.4.3 drops
or replaces are compared too), self-play and bot envs, several maps and bots. 0.4.3's own Python needs gym 0.18, so
``experiments.gridnet_jni.JniVecEnv`` re-implements its few numpy lines.

Needs a JDK, ``MICRORTS_JAR`` (and ``MICRORTS_MAPS``, whose parent the client reads ``maps/...`` from) and JPype1
(the ``test`` extra). The long run (2,000+ steps per case) is ``python -m tests.microrts_env.test_gridnet_jni``,
recorded in docs/results/gridnet_jni/.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
import pytest

from experiments.gridnet_jni import JniVecEnv, sample_actions
from microrts_env.gridnet import MicroRTSGridModeVecEnv, microrts_ai
from tests.helpers import needs_java

CASES = (  # (map, self-play envs, bots)
    ("maps/8x8/basesWorkers8x8.xml", 2, ("workerRushAI", "passiveAI", "lightRushAI")),
    ("maps/10x10/basesTwoWorkers10x10.xml", 2, ("workerRushAI", "rangedRushAI")),
    ("maps/16x16/basesWorkers16x16.xml", 2, ("heavyRushAI", "workerDefenseAI", "lightDefenseAI")),
    ("maps/8x8/FourBasesWorkers8x8.xml", 2, ("lightRushAI", "rangedDefenseAI")),
    ("maps/NoWhereToRun9x8.xml", 2, ("workerRushAI", "heavyDefenseAI")),  # walls, not square
    ("maps/EightBasesWorkers16x12.xml", 2, ("lightRushAI", "passiveAI")),
)
CI_STEPS = 300
LONG_STEPS = 2000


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
        if t == steps // 2:  # a reset mid-episode (0.4.3's keeps the step counts)
            np.testing.assert_array_equal(ours.reset(), java.reset(), err_msg=f"reset at step {t}")
        mask, java_mask = ours.get_action_mask(), java.get_action_mask()
        np.testing.assert_array_equal(mask, java_mask, err_msg=f"mask at step {t}")
        np.testing.assert_array_equal(ours.source_unit_mask, java.source_unit_mask, err_msg=f"source at step {t}")
        actions = sample_actions(mask, ours.source_unit_mask, rng, wild=0.1)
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
