"""A single-file, CleanRL-style masked PPO over ``gymnasium.make_vec("MicroRTS/Tactical-v0")``, by default the
native batched vector env (``vectorization_mode="vector_entry_point"``: every game stepped in one compiled call),
with Gymnasium's vector ``RecordEpisodeStatistics``. One MLP outputs a categorical per Blue unit; illegal actions
(``infos["action_mask"]`` with ``flat_obs=True``) get a logit of -1e8.

    python examples/cleanrl_ppo.py --total-timesteps 4096                                   # a smoke run (CI)
    python examples/cleanrl_ppo.py --seed 1 --total-timesteps 1000000 --heldout 100 --out docs/results/ppo_vector/seed_1

The vector env autoresets on the next step (Gymnasium's ``NEXT_STEP``): the step after an episode end only resets
that game, so it is left out of the loss (``valid``). ``--fbase-reward`` trains on the F_base-aligned weights
(``rewards.FBASE_WEIGHTS``: an episode's return is ``damage_Blue - damage_Red``), as the MaskablePPO baseline does.
With ``--heldout K`` the trained policy plays the BTs' held-out episodes k = 0..K-1 (game k reset with
``derive_seed(heldout_seed(seed, k), 0)``, argmax over the legal actions), in one vector env; with ``--out DIR`` the
model (``DIR/agent.pt``), the scores (``DIR/result.json``) and the run's row of ``DIR/../heldout.json`` are written.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import gymnasium
import numpy as np
import torch
import torch.nn as nn
from torch.distributions import Categorical

import microrts_env
from bt_gp.evaluation.seeds import derive_seed, heldout_seed
from experiments.analysis.policy_heldout import heldout_record, save_record
from microrts_env.envs.rewards import FBASE_WEIGHTS

ENV_ID = "MicroRTS/Tactical-v0"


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
    vectorization_mode: str = "vector_entry_point"
    opponent: str = "rush"
    fbase_reward: bool = False
    heldout: int = 0
    out: str = ""


def parse_args() -> Args:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in dataclasses.fields(Args):
        if f.type == "bool":
            ap.add_argument(f"--{f.name.replace('_', '-')}", action="store_true")
        else:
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
        self.actor = nn.Sequential(
            layer(n_obs, 64), nn.Tanh(), layer(64, 64), nn.Tanh(), layer(64, n_units * n_actions, 0.01)
        )

    def get_value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x)

    def logits(self, x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        return self.actor(x).view(-1, *self.shape).masked_fill(~mask, -1e8)

    def get_action_and_value(self, x: torch.Tensor, mask: torch.Tensor, action: torch.Tensor | None = None):
        dist = Categorical(logits=self.logits(x, mask))
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action).sum(1), dist.entropy().sum(1), self.critic(x)


def heldout(agent: Agent, seed: int, episodes: int, opponent: str) -> list[dict]:
    """The BTs' held-out episodes 0..episodes-1 of ``seed``, played greedily in one vector env (game k is episode
    k); one ``info["game"]`` (the final tallies) per episode."""
    envs = microrts_env.vector_env(episodes, opponent=opponent, flat_obs=True)
    obs, infos = envs.reset(seed=[derive_seed(heldout_seed(seed, k), 0) for k in range(episodes)])
    games: list[dict | None] = [None] * episodes
    while any(g is None for g in games):
        with torch.no_grad():
            logits = agent.logits(torch.tensor(obs.reshape(episodes, -1)), torch.tensor(infos["action_mask"] == 1))
        obs, _, terminated, truncated, infos = envs.step(logits.argmax(-1).numpy())
        for k in np.flatnonzero(terminated | truncated):
            if games[k] is None:
                games[k] = {key: infos["game"][key][k].tolist() for key in ("cycle", "hp", "damage_dealt", "winner")}
    envs.close()
    return games  # type: ignore[return-value]


def main() -> None:
    args = parse_args()
    batch_size = args.num_envs * args.num_steps
    minibatch_size = batch_size // args.num_minibatches
    num_iterations = max(args.total_timesteps // batch_size, 1)
    np.random.seed(args.seed)  # noqa: NPY002 - CleanRL's global seeding: docs/results/ppo_vector replays this stream
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)

    env_kwargs = {"opponent": args.opponent, "flat_obs": True}
    if args.fbase_reward:
        env_kwargs["reward_weights"] = FBASE_WEIGHTS
    envs = gymnasium.wrappers.vector.RecordEpisodeStatistics(
        gymnasium.make_vec(ENV_ID, num_envs=args.num_envs, vectorization_mode=args.vectorization_mode, **env_kwargs)
    )
    n_units, n_actions = len(envs.single_action_space.nvec), int(envs.single_action_space.nvec[0])
    n_obs = int(np.prod(envs.single_observation_space.shape))
    agent = Agent(n_obs, n_units, n_actions)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)

    obs = torch.zeros((args.num_steps, args.num_envs, n_obs))
    masks = torch.zeros((args.num_steps, args.num_envs, n_units, n_actions), dtype=torch.bool)
    actions = torch.zeros((args.num_steps, args.num_envs, n_units), dtype=torch.long)
    logprobs, rewards, dones, values, valid = (torch.zeros((args.num_steps, args.num_envs)) for _ in range(5))

    global_step, start = 0, time.time()
    returns: list[float] = []
    next_obs, infos = envs.reset(seed=args.seed)
    next_obs = torch.tensor(next_obs.reshape(args.num_envs, -1))
    next_mask = torch.tensor(infos["action_mask"] == 1)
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
            next_mask = torch.tensor(infos["action_mask"] == 1)
            if "episode" in infos:
                returns += infos["episode"]["r"][infos["_episode"]].tolist()

        with torch.no_grad():  # GAE; the step after an end (next_valid 0 -> the reset step) bootstraps nothing
            next_value = agent.get_value(next_obs).reshape(1, -1)
            advantages = torch.zeros_like(rewards)
            lastgaelam = 0
            for t in reversed(range(args.num_steps)):
                nextnonterminal = 1.0 - (next_done if t == args.num_steps - 1 else dones[t + 1])
                nextvalues = next_value if t == args.num_steps - 1 else values[t + 1]
                delta = rewards[t] + args.gamma * nextvalues * nextnonterminal - values[t]
                advantages[t] = lastgaelam = delta + args.gamma * args.gae_lambda * nextnonterminal * lastgaelam
            returns_t = advantages + values

        b_obs, b_masks, b_actions = (
            obs.reshape(batch_size, n_obs),
            masks.reshape(batch_size, n_units, n_actions),
            actions.reshape(batch_size, n_units),
        )
        b_logprobs, b_advantages, b_returns, b_valid = (x.reshape(-1) for x in (logprobs, advantages, returns_t, valid))
        b_inds = np.arange(batch_size)
        for _ in range(args.update_epochs):
            np.random.shuffle(b_inds)  # noqa: NPY002 - the seeded global stream above
            for lo in range(0, batch_size, minibatch_size):
                mb = b_inds[lo : lo + minibatch_size]
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(b_obs[mb], b_masks[mb], b_actions[mb])
                w = b_valid[mb] / b_valid[mb].sum().clamp(min=1.0)  # weights: reset steps count 0
                ratio = (newlogprob - b_logprobs[mb]).exp()
                adv = b_advantages[mb]
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                clipped = ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef)
                pg_loss = (w * torch.max(-adv * ratio, -adv * clipped)).sum()
                v_loss = 0.5 * (w * (newvalue.view(-1) - b_returns[mb]) ** 2).sum()
                loss = pg_loss - args.ent_coef * (w * entropy).sum() + args.vf_coef * v_loss
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
        recent = f" mean_return(last 100)={np.mean(returns[-100:]):.2f}" if returns else ""
        print(
            f"iteration {iteration}/{num_iterations}: SPS={int(global_step / (time.time() - start))} "
            f"episodes={len(returns)}{recent}",
            flush=True,
        )
    train_wall_s = time.time() - start
    envs.close()
    if not args.heldout:
        return

    games = heldout(agent, args.seed, args.heldout, args.opponent)
    result = heldout_record(
        "CleanRL PPO (vector env)",
        args.seed,
        games,
        train_steps=global_step,
        train_wall_s=round(train_wall_s, 1),
        train_steps_per_s=round(global_step / train_wall_s),
    )
    print(json.dumps(result))
    if args.out:
        out = Path(args.out)
        save_record(out, result)
        torch.save(agent.state_dict(), out / "agent.pt")


if __name__ == "__main__":
    main()
