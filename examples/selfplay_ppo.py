"""A single-file, CleanRL-style masked PPO in self-play: one policy plays every unit of both teams of the two-team
tactical env (``microrts_env.parallel_env(red="agents")``), vectorised by SuperSuit as CleanRL's PettingZoo scripts
do (``pettingzoo_env_to_vec_env_v1``, then ``concat_vec_envs_v1``: one row per agent of every game copy).

    python examples/selfplay_ppo.py --total-timesteps 4096

Red sees the board turned by 180 degrees (its feature offsets and positions, its grid planes, its primitive move and
attack directions), so the same network fits both sides. ``flat_obs=True`` gives the Box observations, each row's
legal actions are its info's ``action_mask`` (illegal ones get a logit of -1e8), and ``black_death=True`` keeps dead
units as zero rows until their game ends, as SuperSuit's conversion needs. A game whose agents are all done is reset
by SuperSuit in the same step.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass

import numpy as np
import supersuit as ss
import torch
import torch.nn as nn
from torch.distributions import Categorical

import microrts_env


@dataclass
class Args:
    seed: int = 1
    total_timesteps: int = 4096
    num_envs: int = 2
    num_steps: int = 128
    max_cycles: int = 400
    learning_rate: float = 2.5e-4
    gamma: float = 0.995
    gae_lambda: float = 0.95
    num_minibatches: int = 4
    update_epochs: int = 4
    clip_coef: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5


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
    """One unit's policy and value, shared by every unit of both teams."""

    def __init__(self, n_obs: int, n_actions: int) -> None:
        super().__init__()
        self.critic = nn.Sequential(layer(n_obs, 64), nn.Tanh(), layer(64, 64), nn.Tanh(), layer(64, 1, 1.0))
        self.actor = nn.Sequential(layer(n_obs, 64), nn.Tanh(), layer(64, 64), nn.Tanh(), layer(64, n_actions, 0.01))

    def get_value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x)

    def get_action_and_value(self, x: torch.Tensor, mask: torch.Tensor, action: torch.Tensor | None = None):
        dist = Categorical(logits=self.actor(x).masked_fill(~mask, -1e8))
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action), dist.entropy(), self.critic(x)


def masks_of(infos: list[dict]) -> torch.Tensor:
    """The rows' legal actions (their infos' ``action_mask``) as bool."""
    return torch.tensor(np.stack([info["action_mask"] for info in infos]) == 1)


def main() -> None:
    args = parse_args()
    np.random.seed(args.seed)  # noqa: NPY002 - CleanRL's global seeding
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)

    env = microrts_env.parallel_env(red="agents", max_cycles=args.max_cycles, flat_obs=True, black_death=True)
    agents = list(env.possible_agents)
    envs = ss.pettingzoo_env_to_vec_env_v1(env)
    envs = ss.concat_vec_envs_v1(envs, args.num_envs, num_cpus=0, base_class="gymnasium")
    rows = args.num_envs * len(agents)
    n_obs, n_actions = int(np.prod(envs.observation_space.shape)), int(envs.action_space.n)  # one row's spaces
    agent = Agent(n_obs, n_actions)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)
    batch_size = args.num_steps * rows
    minibatch_size = batch_size // args.num_minibatches
    num_iterations = max(args.total_timesteps // batch_size, 1)

    obs = torch.zeros((args.num_steps, rows, n_obs))
    masks = torch.zeros((args.num_steps, rows, n_actions), dtype=torch.bool)
    actions = torch.zeros((args.num_steps, rows), dtype=torch.long)
    logprobs, rewards, dones, values = (torch.zeros((args.num_steps, rows)) for _ in range(4))

    global_step, start = 0, time.time()
    blue = np.array([a.startswith("blue_") for a in agents] * args.num_envs)
    episode_return, team_returns = np.zeros(rows), {"Blue": [], "Red": []}
    next_obs, infos = envs.reset(seed=args.seed)
    next_obs, next_mask, next_done = torch.tensor(next_obs), masks_of(infos), torch.zeros(rows)
    for iteration in range(1, num_iterations + 1):
        optimizer.param_groups[0]["lr"] = (1.0 - (iteration - 1.0) / num_iterations) * args.learning_rate
        for step in range(args.num_steps):
            global_step += rows
            obs[step], masks[step], dones[step] = next_obs, next_mask, next_done
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_obs, next_mask)
            actions[step], logprobs[step], values[step] = action, logprob, value.flatten()
            next_obs, reward, terminations, truncations, infos = envs.step(action.numpy())
            rewards[step] = torch.tensor(reward, dtype=torch.float32)
            ended = np.logical_or(terminations, truncations)
            next_obs, next_mask, next_done = torch.tensor(next_obs), masks_of(infos), torch.tensor(ended).float()
            episode_return += reward  # a game's rows end together (SuperSuit then resets it: its infos are the reset's)
            for row in range(0, rows, len(agents)):
                if ended[row]:
                    game = slice(row, row + len(agents))
                    team_returns["Blue"].append(episode_return[game][blue[game]].sum())
                    team_returns["Red"].append(episode_return[game][~blue[game]].sum())
                    episode_return[game] = 0.0

        with torch.no_grad():  # GAE over every row; a done row bootstraps nothing
            next_value = agent.get_value(next_obs).reshape(1, -1)
            advantages = torch.zeros_like(rewards)
            lastgaelam = 0
            for t in reversed(range(args.num_steps)):
                nextnonterminal = 1.0 - (next_done if t == args.num_steps - 1 else dones[t + 1])
                nextvalues = next_value if t == args.num_steps - 1 else values[t + 1]
                delta = rewards[t] + args.gamma * nextvalues * nextnonterminal - values[t]
                advantages[t] = lastgaelam = delta + args.gamma * args.gae_lambda * nextnonterminal * lastgaelam
            returns = advantages + values

        b_obs, b_masks, b_actions = obs.reshape(-1, n_obs), masks.reshape(-1, n_actions), actions.reshape(-1)
        b_logprobs, b_advantages, b_returns = logprobs.reshape(-1), advantages.reshape(-1), returns.reshape(-1)
        b_inds = np.arange(batch_size)
        for _ in range(args.update_epochs):
            np.random.shuffle(b_inds)  # noqa: NPY002 - the seeded global stream above
            for lo in range(0, batch_size, minibatch_size):
                mb = b_inds[lo : lo + minibatch_size]
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(b_obs[mb], b_masks[mb], b_actions[mb])
                ratio = (newlogprob - b_logprobs[mb]).exp()
                adv = b_advantages[mb]
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                pg_loss = torch.max(-adv * ratio, -adv * ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef)).mean()
                v_loss = 0.5 * ((newvalue.view(-1) - b_returns[mb]) ** 2).mean()
                loss = pg_loss - args.ent_coef * entropy.mean() + args.vf_coef * v_loss
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
        recent = {team: np.mean(r[-20:]) if r else float("nan") for team, r in team_returns.items()}
        print(
            f"iteration {iteration}/{num_iterations}: SPS={int(global_step / (time.time() - start))} "
            f"games={len(team_returns['Blue'])} team return (last 20): "
            f"Blue {recent['Blue']:.2f}, Red {recent['Red']:.2f}",
            flush=True,
        )
    envs.close()


if __name__ == "__main__":
    main()
