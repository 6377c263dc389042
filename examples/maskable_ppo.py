"""MaskablePPO (sb3-contrib) on ``MicroRTS/Tactical-v0`` against the rushing Red team, scored on the held-out
episodes the evolved BTs are scored on.

    python examples/maskable_ppo.py --timesteps 4000 --heldout 2            # a smoke run (CI)
    python examples/maskable_ppo.py --seed 1 --timesteps 1000000 --heldout 100 --out docs/results/ppo_baseline/seed_1

Training reward: the F_base-aligned weights ``FBASE_WEIGHTS`` (+1 per hp Blue removes, -1 per hp Blue loses, the
other Table 2 terms off), so an episode's return is ``damage_Blue - damage_Red`` and
``F_base = hp0_Blue - hp0_Red + 2 * return``. Held-out episode k of seed s is reset with
``derive_seed(heldout_seed(s, k), 0)``, exactly the episode ``bt_gp.evaluate_tree(tree, config.replace(episodes=1),
heldout_seed(s, k))`` plays for a BT, and played deterministically with the action masks. With ``--out DIR`` the
model (``DIR/model.zip``) and the scores (``DIR/result.json``) are written, and the run's row of
``DIR/../heldout.json`` (one object per seed, the fields of ``python -m experiments report``) is replaced.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium
import torch
from sb3_contrib import MaskablePPO
from stable_baselines3.common.env_util import make_vec_env

from bt_gp.evaluation.seeds import derive_seed, heldout_seed
from experiments.analysis.policy_heldout import heldout_record, save_record
from microrts_env.envs.rewards import FBASE_WEIGHTS

ENV_ID = "MicroRTS/Tactical-v0"


def heldout(model: MaskablePPO, seed: int, episodes: int, opponent: str) -> list[dict]:
    """Play the run's held-out episodes 0..episodes-1 deterministically; one ``info["game"]`` per episode."""
    env = gymnasium.make(ENV_ID, opponent=opponent, flat_obs=True)
    games = []
    for k in range(episodes):
        obs, info = env.reset(seed=derive_seed(heldout_seed(seed, k), 0))
        done = False
        while not done:
            action, _ = model.predict(obs, action_masks=env.unwrapped.action_masks(), deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        games.append(info["game"])
    env.close()
    return games


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1, help="training seed and held-out stream (default 1)")
    ap.add_argument("--timesteps", type=int, default=4000, help="training env steps, all envs together")
    ap.add_argument("--n-envs", type=int, default=8, help="envs stepped side by side in one process")
    ap.add_argument("--heldout", type=int, default=2, help="held-out episodes to score (the BTs use 100)")
    ap.add_argument("--opponent", default="rush", help="Red's scripted policy (default rush)")
    ap.add_argument("--out", type=Path, help="folder for model.zip and result.json (and ../heldout.json)")
    args = ap.parse_args()
    torch.set_num_threads(1)

    env_kwargs = {"opponent": args.opponent, "flat_obs": True, "reward_weights": FBASE_WEIGHTS}
    envs = make_vec_env(ENV_ID, n_envs=args.n_envs, seed=args.seed, env_kwargs=env_kwargs)
    model = MaskablePPO(
        "MlpPolicy",
        envs,
        n_steps=256,
        batch_size=256,
        n_epochs=4,
        gamma=0.995,
        ent_coef=0.01,
        learning_rate=3e-4,
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=args.timesteps)
    train_wall_s = time.perf_counter() - start
    envs.close()

    games = heldout(model, args.seed, args.heldout, args.opponent)
    result = heldout_record(
        "MaskablePPO",
        args.seed,
        games,
        train_steps=int(model.num_timesteps),
        train_wall_s=round(train_wall_s, 1),
    )
    print(json.dumps(result))
    if args.out is not None:
        save_record(args.out, result)
        model.save(args.out / "model.zip")


if __name__ == "__main__":
    main()
