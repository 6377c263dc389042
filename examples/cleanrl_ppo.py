"""A single-file, CleanRL-style masked PPO over ``gymnasium.make_vec("MicroRTS/Tactical-v0")`` with Gymnasium's
``RecordEpisodeStatistics``: one MLP outputs a categorical per Blue unit; illegal actions (``info["action_mask"]``
with ``flat_obs=True``) get a logit of -1e8.

    python examples/cleanrl_ppo.py --total-timesteps 4096

The vector env autoresets on the next step (Gymnasium 1.x ``NEXT_STEP``): the step after an episode end only
resets that sub-env, so it is left out of the loss (``valid``).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass

import gymnasium
import numpy as np
import torch
import torch.nn as nn
from torch.distributions import Categorical

import microrts_env  # noqa: F401  (registers MicroRTS/Tactical-v0)


@dataclass
class Args:
    seed: int = 1
    total_timesteps: int = 4096
    num_envs: int = 4
    num_steps: int = 128
    learning_rate: float = 2.5e-4
    gamma: float = 0.995
    gae_lambda: float = 0.95
    num_minibatches: int = 4
    update_epochs: int = 4
    clip_coef: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    vectorization_mode: str = "sync"


def parse_args() -> Args:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in dataclasses.fields(Args):
        ap.add_argument(f"--{f.name.replace('_', '-')}", type=type(f.default), default=f.default)
    return Args(**vars(ap.parse_args()))


def layer(n_in: int, n_out: int, std: float = np.sqrt(2)) -> nn.Linear:
    lin = nn.Linear(n_in, n_out)
    nn.init.orthogonal_(lin.weight, std)
    nn.init.constant_(lin.bias, 0.0)
    return lin


class Agent(nn.Module):
    """Shared trunk, a value head, and ``n_units`` categorical heads of ``n_actions`` logits."""

    def __init__(self, n_obs: int, n_units: int, n_actions: int) -> None:
        super().__init__()
        self.shape = (n_units, n_actions)
        self.critic = nn.Sequential(layer(n_obs, 64), nn.Tanh(), layer(64, 64), nn.Tanh(), layer(64, 1, 1.0))
        self.actor = nn.Sequential(layer(n_obs, 64), nn.Tanh(), layer(64, 64), nn.Tanh(),
                                   layer(64, n_units * n_actions, 0.01))

    def get_value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x)

    def get_action_and_value(self, x: torch.Tensor, mask: torch.Tensor, action: torch.Tensor | None = None):
        logits = self.actor(x).view(-1, *self.shape).masked_fill(~mask, -1e8)
        dist = Categorical(logits=logits)
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action).sum(1), dist.entropy().sum(1), self.critic(x)


def main() -> None:
    args = parse_args()
    batch_size = args.num_envs * args.num_steps
    minibatch_size = batch_size // args.num_minibatches
    num_iterations = max(args.total_timesteps // batch_size, 1)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)

    envs = gymnasium.make_vec("MicroRTS/Tactical-v0", num_envs=args.num_envs, flat_obs=True,
                              vectorization_mode=args.vectorization_mode,
                              wrappers=[gymnasium.wrappers.RecordEpisodeStatistics])
    n_units, n_actions = len(envs.single_action_space.nvec), int(envs.single_action_space.nvec[0])
    n_obs = int(np.prod(envs.single_observation_space.shape))
    agent = Agent(n_obs, n_units, n_actions)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)

    obs = torch.zeros((args.num_steps, args.num_envs, n_obs))
    masks = torch.zeros((args.num_steps, args.num_envs, n_units, n_actions), dtype=torch.bool)
    actions = torch.zeros((args.num_steps, args.num_envs, n_units), dtype=torch.long)
    logprobs, rewards, dones, values, valid = (torch.zeros((args.num_steps, args.num_envs)) for _ in range(5))

    global_step, start = 0, time.time()
    next_obs, infos = envs.reset(seed=args.seed)
    next_obs = torch.tensor(next_obs.reshape(args.num_envs, -1))
    next_mask = torch.tensor(infos["action_mask"], dtype=torch.bool)
    next_done, next_valid = torch.zeros(args.num_envs), torch.ones(args.num_envs)
    for iteration in range(1, num_iterations + 1):
        optimizer.param_groups[0]["lr"] = (1.0 - (iteration - 1.0) / num_iterations) * args.learning_rate
        for step in range(args.num_steps):
            global_step += args.num_envs
            obs[step], masks[step], dones[step], valid[step] = next_obs, next_mask, next_done, next_valid
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_obs, next_mask)
            actions[step], logprobs[step], values[step] = action, logprob, value.flatten()
            next_obs, reward, terminations, truncations, infos = envs.step(action.numpy())
            rewards[step] = torch.tensor(reward, dtype=torch.float32)
            next_valid = 1.0 - torch.tensor(np.logical_or(terminations, truncations), dtype=torch.float32)
            next_done = 1.0 - next_valid
            next_obs = torch.tensor(next_obs.reshape(args.num_envs, -1))
            next_mask = torch.tensor(infos["action_mask"], dtype=torch.bool)
            if "episode" in infos:
                for i in np.nonzero(infos["_episode"])[0]:
                    g = {k: infos["game"][k][i] for k in ("hp", "damage_dealt")}
                    f_base = (g["hp"][0] - g["hp"][1]) + (g["damage_dealt"][0] - g["damage_dealt"][1])
                    print(f"global_step={global_step} episodic_return={infos['episode']['r'][i]:.2f} "
                          f"length={infos['episode']['l'][i]} winner={infos['game']['winner'][i]} F_base={f_base}")

        with torch.no_grad():  # GAE; the step after an end (next_valid 0 -> the reset step) bootstraps nothing
            next_value = agent.get_value(next_obs).reshape(1, -1)
            advantages = torch.zeros_like(rewards)
            lastgaelam = 0
            for t in reversed(range(args.num_steps)):
                nextnonterminal = 1.0 - (next_done if t == args.num_steps - 1 else dones[t + 1])
                nextvalues = next_value if t == args.num_steps - 1 else values[t + 1]
                delta = rewards[t] + args.gamma * nextvalues * nextnonterminal - values[t]
                advantages[t] = lastgaelam = delta + args.gamma * args.gae_lambda * nextnonterminal * lastgaelam
            returns = advantages + values

        b_obs, b_masks, b_actions = obs.reshape(batch_size, n_obs), masks.reshape(batch_size, n_units, n_actions), \
            actions.reshape(batch_size, n_units)
        b_logprobs, b_advantages, b_returns, b_valid = (x.reshape(-1) for x in (logprobs, advantages, returns, valid))
        b_inds = np.arange(batch_size)
        for _ in range(args.update_epochs):
            np.random.shuffle(b_inds)
            for lo in range(0, batch_size, minibatch_size):
                mb = b_inds[lo:lo + minibatch_size]
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(b_obs[mb], b_masks[mb], b_actions[mb])
                w = b_valid[mb] / b_valid[mb].sum().clamp(min=1.0)  # weights: reset steps count 0
                ratio = (newlogprob - b_logprobs[mb]).exp()
                adv = b_advantages[mb]
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                pg_loss = (w * torch.max(-adv * ratio, -adv * ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef))).sum()
                v_loss = 0.5 * (w * (newvalue.view(-1) - b_returns[mb]) ** 2).sum()
                loss = pg_loss - args.ent_coef * (w * entropy).sum() + args.vf_coef * v_loss
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
        print(f"iteration {iteration}/{num_iterations}: SPS={int(global_step / (time.time() - start))}")
    envs.close()


if __name__ == "__main__":
    main()
