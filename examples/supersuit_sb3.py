"""The recipe of PettingZoo's own Stable-Baselines3 tutorial on the parallel env: SuperSuit turns the agents into
a vector env, SB3's PPO trains one policy shared by all Blue units, then the AEC env plays an episode with it.

    python examples/supersuit_sb3.py --timesteps 4000

``flat_obs=True`` gives the Box observations SB3's MlpPolicy takes and ``black_death=True`` keeps dead units in
``agents`` (zero observations and rewards) as ``pettingzoo_env_to_vec_env_v1`` needs. Plain PPO sees no mask: an
order to a busy unit is ignored by the env, so any action is safe.
"""

from __future__ import annotations

import argparse

import supersuit as ss
import torch
from stable_baselines3 import PPO

import microrts_env
from microrts_env.envs.infos import game_of
from microrts_env.envs.rewards import game_f_base


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timesteps", type=int, default=4000, help="training steps (agent steps, all envs together)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-cycles", type=int, default=3000)
    args = ap.parse_args()
    torch.set_num_threads(1)

    env = microrts_env.parallel_env(opponent="rush", max_cycles=args.max_cycles, flat_obs=True, black_death=True)
    env.reset(seed=args.seed)
    env = ss.pettingzoo_env_to_vec_env_v1(env)
    env = ss.concat_vec_envs_v1(env, 4, num_cpus=1, base_class="stable_baselines3")
    torch.manual_seed(args.seed)  # SuperSuit's vec env has no seed(), so PPO(seed=...) fails; the tutorial passes none
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=256, learning_rate=1e-3, device="cpu")
    model.learn(total_timesteps=args.timesteps)
    env.close()

    aec = microrts_env.env(opponent="rush", max_cycles=args.max_cycles, flat_obs=True)
    aec.reset(seed=args.seed)
    for _agent in aec.agent_iter():
        obs, _reward, termination, truncation, info = aec.last()
        aec.step(None if termination or truncation else int(model.predict(obs, deterministic=True)[0]))
    game = game_of(info)  # the tallies of the info's game_* keys, as a dict
    print(f"winner code {game['winner']} after {game['cycle']} cycles, F_base {game_f_base(game):g}")
    aec.close()


if __name__ == "__main__":
    main()
