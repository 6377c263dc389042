"""A single-file, CleanRL-style PPO for the full game: MicroRTS-Py's ``ppo_gridnet.py`` (the Gym-uRTS paper's
agent) over this package's drop-in ``microrts_env.gridnet.MicroRTSGridModeVecEnv``, against the scripted AIs.

The agent is the paper's encoder-decoder CNN: the ``(h, w, 27)`` planes go through two conv + max-pool stages to a
``64 x h/4 x w/4`` code, which two transposed convolutions turn back into 78 logits per cell (the
``[6, 4, 4, 4, 4, 7, 49]`` categorical heads of the cell's action) and a 128-unit layer into the value. Illegal
values (``get_action_mask()``, called before each step as MicroRTS-Py's scripts do) get a logit of -1e8; a cell's
log-probability is the sum over the components that have a legal value there (0 at a cell without an idle unit of
the agent). PPO is CleanRL's: GAE, clipped surrogate and value losses, advantage normalisation, annealed learning
rate. Bot env i plays ``opponents[i % len(opponents)]``.

    python examples/ppo_gridnet.py --total-timesteps 3072 --num-envs 4 --num-steps 64 --out runs/smoke  # a smoke run
    python examples/ppo_gridnet.py --seed 1 --total-timesteps 10002432 --out runs/ppo_gridnet/seed_1
    python examples/ppo_gridnet.py --resume runs/ppo_gridnet/seed_1      # continue from its last checkpoint
    python examples/ppo_gridnet.py --eval runs/ppo_gridnet/seed_1        # held-out games -> DIR/eval.json

Outputs in ``--out DIR``: ``args.json`` (the run's arguments); ``log.jsonl``, one line per update (global step,
steps per second, the wall seconds of the env, the policy's rollout passes and the update, the process's CPU
seconds, the finished episodes' mean return and length and win rate, per opponent too, the losses);
``checkpoint.pt`` every ``--checkpoint-every`` updates, at the end and after update ``--stop-after`` (a long run
split into jobs goes on with ``--resume``), with the model, the optimizer, torch's RNG state, the games' arrays and
the rollout's carried state, written to a temporary file and then ``os.replace``d; ``agent.pt``, the final model.
Every file is read with ``torch.load(..., weights_only=True)``. A run is a function of its arguments: torch's
generator is seeded with ``--seed`` and bot game i's generators (a random AI's draws) with ``derive_seed(seed, 0,
i)``, and ``--resume DIR`` continues a run (with the arguments of ``DIR/args.json``) to the same result as an
uninterrupted one (given the same ``--threads``, which torch's float sums depend on).

``--eval DIR`` plays ``--eval-games`` fresh games against each AI of ``--eval-ais`` with the policy *sampled*
(``--eval-greedy`` for the argmax): AI a's game k is seeded with ``heldout_seed(seed, a * eval_games + k)``, a
stream the training games never use, and the policy samples from a generator of its own. Against the deterministic
AIs the games differ only through the policy's samples (a greedy policy would play one game 100 times). Win, draw
and loss rates with 95% Wilson intervals go to ``DIR/eval.json`` (or to ``--eval-out FILE``, e.g. for a second
evaluation at another ``--eval-max-steps``); a draw is a game still on at ``--eval-max-steps``, and a game over
without a winner counts, as 0.4.3's win/loss reward has it, as a loss.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn as nn

from bt_gp.evaluation.seeds import derive_seed, heldout_seed
from experiments.analysis.stats import wilson
from microrts_env.gridnet import MicroRTSGridModeVecEnv, microrts_ai
from microrts_env.gridnet.kernels import ACTION_NVEC

ALL_AIS = ",".join(microrts_ai.AI_CLASSES)
"""Every scripted AI of ``microrts_ai``, the default of ``--eval-ais``."""

GAME_FIELDS = ("units", "grid", "glob", "pa", "events", "off_board", "env_steps")
"""The fields of the vec env's ``games`` that change as the games run (the rest is the map and the AIs)."""

SPLITS = list(ACTION_NVEC)
"""A cell's action components and their numbers of values: type 6, four directions 4 each, unit type 7, target 49."""


@dataclass
class Args:
    seed: int = 1
    total_timesteps: int = 1_000_000
    num_envs: int = 24
    num_steps: int = 256
    map: str = "maps/8x8/basesWorkers8x8.xml"
    opponents: str = "passiveAI,randomBiasedAI,workerRushAI,lightRushAI"
    max_steps: int = 2000
    reward_weight: str = "10,1,1,0.2,1,4"
    learning_rate: float = 2.5e-4
    anneal_lr: bool = True
    gamma: float = 0.99
    gae_lambda: float = 0.95
    num_minibatches: int = 4
    update_epochs: int = 4
    norm_adv: bool = True
    clip_coef: float = 0.1
    clip_vloss: bool = True
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    threads: int = 1
    checkpoint_every: int = 10
    stop_after: int = 0
    out: str = "runs/ppo_gridnet"
    resume: str = ""
    eval: str = ""
    eval_games: int = 100
    eval_ais: str = ALL_AIS
    eval_max_steps: int = 2000
    eval_greedy: bool = False
    eval_out: str = ""


def parse_args(argv: list[str] | None = None) -> Args:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in dataclasses.fields(Args):
        flag = f"--{f.name.replace('_', '-')}"
        if f.type == "bool":
            ap.add_argument(flag, action=argparse.BooleanOptionalAction, default=f.default)
        else:
            ap.add_argument(flag, type=type(f.default), default=f.default)
    args = Args(**vars(ap.parse_args(argv)))
    for name in ("total_timesteps", "num_envs", "num_steps", "num_minibatches", "update_epochs", "threads"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    if args.checkpoint_every < 1:
        raise ValueError(f"--checkpoint-every must be >= 1, got {args.checkpoint_every}")
    if (args.num_envs * args.num_steps) % args.num_minibatches:
        raise ValueError(f"--num-minibatches {args.num_minibatches} must divide num_envs * num_steps")
    if args.resume or args.eval:  # the run's own arguments come from DIR/args.json
        mode, allowed = (
            ("--resume", {"resume", "threads", "stop_after"}) if args.resume else ("--eval", {"eval", "threads"})
        )
        if args.eval:
            allowed |= {f.name for f in dataclasses.fields(Args) if f.name.startswith("eval_")}
        given = [
            f.name for f in dataclasses.fields(Args) if f.name not in allowed and getattr(args, f.name) != f.default
        ]
        if given:
            flags = ", ".join("--" + name.replace("_", "-") for name in given)
            raise ValueError(f"{mode} DIR reads the run's arguments from DIR/args.json; it does not take {flags}")
    if args.eval_out and not args.eval:
        raise ValueError("--eval-out FILE is where --eval DIR writes its evaluation: give --eval DIR too")
    opponents(args.opponents)
    opponents(args.eval_ais)
    reward_weight(args.reward_weight)
    return args


def opponents(names: str) -> list[str]:
    """The ``microrts_ai`` names of a comma-separated list; ``ValueError`` naming an unknown one."""
    found = [n.strip() for n in names.split(",") if n.strip()]
    bad = [n for n in found if n not in microrts_ai.AI_CLASSES]
    if bad or not found:
        raise ValueError(f"unknown AI names {bad or names!r}; expected names of microrts_ai: {ALL_AIS}")
    return found


def reward_weight(text: str) -> np.ndarray:
    """The six weights of ``--reward-weight`` (win/loss, resource, worker, building, attack, combat unit)."""
    try:
        w = np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise ValueError(f"--reward-weight must be six comma-separated numbers, got {text!r}") from None
    if w.shape != (6,):
        raise ValueError(f"--reward-weight must be six comma-separated numbers, got {text!r}")
    return w


# ---- the agent ---------------------------------------------------------------------------------------------------
def layer_init(layer: nn.Module, std: float = math.sqrt(2), bias: float = 0.0) -> nn.Module:
    nn.init.orthogonal_(layer.weight, std)  # type: ignore[arg-type]
    nn.init.constant_(layer.bias, bias)  # type: ignore[arg-type]
    return layer


class Agent(nn.Module):
    """The Gym-uRTS encoder-decoder: observations ``(B, h, w, 27)`` -> logits ``(B, h*w, 78)`` and values ``(B,)``."""

    def __init__(self, height: int, width: int, planes: int = 27) -> None:
        super().__init__()
        self.height, self.width = height, width
        code = math.ceil(math.ceil(height / 2) / 2) * math.ceil(math.ceil(width / 2) / 2)  # two stride-2 pools
        self.encoder = nn.Sequential(
            layer_init(nn.Conv2d(planes, 32, kernel_size=3, padding=1)),
            nn.MaxPool2d(3, stride=2, padding=1),
            nn.ReLU(),
            layer_init(nn.Conv2d(32, 64, kernel_size=3, padding=1)),
            nn.MaxPool2d(3, stride=2, padding=1),
            nn.ReLU(),
        )
        self.actor = nn.Sequential(
            layer_init(nn.ConvTranspose2d(64, 32, 3, stride=2, padding=1, output_padding=1)),
            nn.ReLU(),
            layer_init(nn.ConvTranspose2d(32, sum(ACTION_NVEC), 3, stride=2, padding=1, output_padding=1)),
        )
        self.critic = nn.Sequential(
            nn.Flatten(), layer_init(nn.Linear(64 * code, 128)), nn.ReLU(), layer_init(nn.Linear(128, 1), std=1.0)
        )

    def encode(self, obs: torch.Tensor) -> torch.Tensor:
        return self.encoder(obs.float().permute(0, 3, 1, 2))

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(self.encode(obs)).view(-1)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        z = self.encode(obs)
        logits = self.actor(z)[:, :, : self.height, : self.width]  # the decoder rounds h and w up to 4's
        return logits.permute(0, 2, 3, 1).reshape(len(obs), self.height * self.width, -1), self.critic(z).view(-1)


def act(
    logits: torch.Tensor,
    mask: torch.Tensor,
    action: torch.Tensor | None = None,
    generator: torch.Generator | None = None,
    greedy: bool = False,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Per-cell masked categoricals: ``(action (B, cells, 7), log-probability (B,), entropy (B,))``, ``action``
    sampled (or the argmax with ``greedy``) unless given. Only the cells with a legal value (those of the agent's
    idle units) are computed; at the others the sampled action is 0 (the env reads none of them). A component
    without a legal value at a cell adds nothing to the log-probability and the entropy."""
    b, cells = mask.shape[:2]
    idx = mask.any(-1).view(-1).nonzero().squeeze(-1)  # the flat (env, cell) indices of the live cells
    lg_live, mk_live = logits.reshape(b * cells, -1)[idx], mask.reshape(b * cells, -1)[idx]
    given = None if action is None else action.reshape(b * cells, -1)[idx]
    chosen = torch.zeros((b * cells, len(SPLITS)), dtype=torch.long)
    logprob, entropy = torch.zeros(len(idx)), torch.zeros(len(idx))
    masked = lg_live.masked_fill(~mk_live, -1e8)
    for k, (lg, mk) in enumerate(zip(masked.split(SPLITS, -1), mk_live.split(SPLITS, -1), strict=True)):
        logp = lg.log_softmax(-1)
        if given is not None:
            a = given[:, k]
        elif greedy or len(idx) == 0:
            a = logp.argmax(-1)
        else:
            a = torch.multinomial(logp.exp(), 1, generator=generator).squeeze(-1)
        logprob = logprob + logp.gather(-1, a.unsqueeze(-1)).squeeze(-1) * mk.any(-1)
        entropy = entropy + (-(logp.exp() * logp).masked_fill(~mk, 0.0)).sum(-1)
        chosen[idx, k] = a
    env = idx // cells
    per_env = (torch.zeros(b).index_add(0, env, logprob), torch.zeros(b).index_add(0, env, entropy))
    return (chosen.view(b, cells, -1) if action is None else action), *per_env


# ---- the env and the run's state ---------------------------------------------------------------------------------
def make_envs(args: Args, ais: list[str], seeds: list[int], max_steps: int) -> MicroRTSGridModeVecEnv:
    """Bot envs playing ``ais`` (one each), game i's generators seeded with ``seeds[i]``, reset."""
    envs = MicroRTSGridModeVecEnv(
        num_selfplay_envs=0,
        num_bot_envs=len(ais),
        max_steps=max_steps,
        ai2s=[getattr(microrts_ai, name) for name in ais],
        map_path=args.map,
        reward_weight=reward_weight(args.reward_weight),
    )
    envs.seed_games(seeds)
    return envs


def save_atomic(obj: dict[str, Any], path: Path) -> None:
    """``torch.save`` to a temporary file beside ``path``, then ``os.replace`` (a crash leaves the old file)."""
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def games_state(envs: MicroRTSGridModeVecEnv) -> dict[str, torch.Tensor]:
    return {f: torch.from_numpy(getattr(envs.games, f).copy()) for f in GAME_FIELDS}


def restore_games(envs: MicroRTSGridModeVecEnv, state: dict[str, torch.Tensor]) -> None:
    for f in GAME_FIELDS:
        np.copyto(getattr(envs.games, f), state[f].numpy())


def write_json(path: Path, obj: Any) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2) + "\n")
    os.replace(tmp, path)


def resumed_log(path: Path, update: int) -> None:
    """Keep the log's lines of updates 1..``update`` (those after the checkpoint are done again)."""
    if path.exists():
        lines = [ln for ln in path.read_text().splitlines() if ln and json.loads(ln)["update"] <= update]
        path.write_text("".join(ln + "\n" for ln in lines))


# ---- training ----------------------------------------------------------------------------------------------------
def train(args: Args) -> Path:
    """Train (or continue with ``args.resume``) and return the run's folder."""
    out = Path(args.resume or args.out)
    if args.resume:
        saved = json.loads((out / "args.json").read_text())
        args = Args(**{**saved, "resume": args.resume, "threads": args.threads, "stop_after": args.stop_after})
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "args.json", {**dataclasses.asdict(args), "resume": "", "stop_after": 0, "out": str(out)})
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)

    n, steps = args.num_envs, args.num_steps
    names = opponents(args.opponents)
    ais = [names[i % len(names)] for i in range(n)]
    envs = make_envs(args, ais, [derive_seed(args.seed, 0, i) for i in range(n)], args.max_steps)
    cells, h, w = envs.height * envs.width, envs.height, envs.width
    agent = Agent(h, w)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)
    batch = n * steps
    minibatch = batch // args.num_minibatches
    num_updates = max(args.total_timesteps // batch, 1)

    obs_buf = torch.zeros((steps, n, h, w, 27), dtype=torch.uint8)
    mask_buf = torch.zeros((steps, n, cells, sum(ACTION_NVEC)), dtype=torch.bool)
    act_buf = torch.zeros((steps, n, cells, len(ACTION_NVEC)), dtype=torch.long)
    logp_buf, rew_buf, done_buf, val_buf = (torch.zeros((steps, n)) for _ in range(4))

    next_obs = torch.from_numpy(envs.reset()).to(torch.uint8)
    next_done = torch.zeros(n)
    ep_return, ep_length = torch.zeros(n, dtype=torch.float64), torch.zeros(n, dtype=torch.long)
    first, global_step = 1, 0
    if args.resume:
        if not (out / "checkpoint.pt").exists():
            raise FileNotFoundError(f"--resume {args.resume}: no checkpoint.pt there to continue from")
        ck = torch.load(out / "checkpoint.pt", weights_only=True)
        agent.load_state_dict(ck["model"])
        optimizer.load_state_dict(ck["optimizer"])
        torch.set_rng_state(ck["torch_rng"])
        restore_games(envs, ck["games"])
        next_obs, next_done, ep_return, ep_length = ck["next_obs"], ck["next_done"], ck["ep_return"], ck["ep_length"]
        first, global_step = int(ck["update"]) + 1, int(ck["global_step"])
        resumed_log(out / "log.jsonl", first - 1)
        print(f"resumed {out} after update {first - 1} (global step {global_step})", flush=True)
    elif (out / "log.jsonl").exists():
        (out / "log.jsonl").unlink()

    def checkpoint(update: int) -> None:
        state = {
            "update": update,
            "global_step": global_step,
            "model": agent.state_dict(),
            "optimizer": optimizer.state_dict(),
            "torch_rng": torch.get_rng_state(),
            "games": games_state(envs),
            "next_obs": next_obs,
            "next_done": next_done,
            "ep_return": ep_return,
            "ep_length": ep_length,
        }
        save_atomic(state, out / "checkpoint.pt")

    for update in range(first, num_updates + 1):
        t_start, cpu_start = time.perf_counter(), time.process_time()
        env_s = policy_s = 0.0
        frac = 1.0 - (update - 1.0) / num_updates if args.anneal_lr else 1.0
        optimizer.param_groups[0]["lr"] = frac * args.learning_rate
        returns, lengths, wins = [], [], {a: [0, 0] for a in names}
        for step in range(steps):
            global_step += n
            t0 = time.perf_counter()
            mask = torch.from_numpy(envs.get_action_mask()).bool()
            t1 = time.perf_counter()
            obs_buf[step], mask_buf[step], done_buf[step] = next_obs, mask, next_done
            with torch.no_grad():
                logits, value = agent(next_obs)
                action, logprob, _ = act(logits, mask)
            act_buf[step], logp_buf[step], val_buf[step] = action, logprob, value
            t2 = time.perf_counter()
            obs_np, reward, done, infos = envs.step(action.view(n, -1).numpy())
            t3 = time.perf_counter()
            env_s += (t1 - t0) + (t3 - t2)
            policy_s += t2 - t1
            next_obs, next_done = torch.from_numpy(obs_np).to(torch.uint8), torch.from_numpy(done.astype(np.float32))
            rew_buf[step] = torch.from_numpy(reward).float()
            ep_return += torch.from_numpy(reward)
            ep_length += 1
            for e in np.flatnonzero(done):
                returns.append(float(ep_return[e]))
                lengths.append(int(ep_length[e]))
                wins[ais[e]][0] += int(infos[e]["raw_rewards"][0] == 1.0)
                wins[ais[e]][1] += 1
                ep_return[e], ep_length[e] = 0.0, 0

        t_update = time.perf_counter()
        with torch.no_grad():  # GAE (CleanRL's): a done step bootstraps nothing
            next_value = agent.value(next_obs)
            adv = torch.zeros_like(rew_buf)
            lastgaelam = torch.zeros(n)
            for t in reversed(range(steps)):
                nonterminal = 1.0 - (next_done if t == steps - 1 else done_buf[t + 1])
                nextvalues = next_value if t == steps - 1 else val_buf[t + 1]
                delta = rew_buf[t] + args.gamma * nextvalues * nonterminal - val_buf[t]
                adv[t] = lastgaelam = delta + args.gamma * args.gae_lambda * nonterminal * lastgaelam
            ret = adv + val_buf

        b_obs, b_mask, b_act = (
            obs_buf.view(batch, h, w, 27),
            mask_buf.view(batch, cells, -1),
            act_buf.view(batch, cells, -1),
        )
        b_logp, b_adv, b_ret, b_val = logp_buf.view(-1), adv.view(-1), ret.view(-1), val_buf.view(-1)
        clipfracs, kls = [], []
        for _ in range(args.update_epochs):
            order = torch.randperm(batch)
            for lo in range(0, batch, minibatch):
                mb = order[lo : lo + minibatch]
                logits, newvalue = agent(b_obs[mb])
                _, newlogp, entropy = act(logits, b_mask[mb], b_act[mb])
                logratio = newlogp - b_logp[mb]
                ratio = logratio.exp()
                with torch.no_grad():
                    kls.append(float(((ratio - 1) - logratio).mean()))
                    clipfracs.append(float(((ratio - 1.0).abs() > args.clip_coef).float().mean()))
                mb_adv = b_adv[mb]
                if args.norm_adv:
                    mb_adv = (mb_adv - mb_adv.mean()) / (mb_adv.std() + 1e-8)
                pg_loss = torch.max(
                    -mb_adv * ratio, -mb_adv * ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef)
                ).mean()
                if args.clip_vloss:
                    v_clipped = b_val[mb] + (newvalue - b_val[mb]).clamp(-args.clip_coef, args.clip_coef)
                    v_loss = 0.5 * torch.max((newvalue - b_ret[mb]) ** 2, (v_clipped - b_ret[mb]) ** 2).mean()
                else:
                    v_loss = 0.5 * ((newvalue - b_ret[mb]) ** 2).mean()
                ent = entropy.mean()
                loss = pg_loss - args.ent_coef * ent + args.vf_coef * v_loss
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
        t_end = time.perf_counter()

        played = sum(g for _, g in wins.values())
        row = {
            "update": update,
            "global_step": global_step,
            "sps": round(batch / (t_end - t_start)),
            "env_s": round(env_s, 3),
            "policy_s": round(policy_s, 3),
            "update_s": round(t_end - t_update, 3),
            "cpu_s": round(time.process_time() - cpu_start, 3),
            "episodes": len(returns),
            "episodic_return": float(np.mean(returns)) if returns else None,
            "episodic_length": float(np.mean(lengths)) if lengths else None,
            "win_rate": sum(k for k, _ in wins.values()) / played if played else None,
            "wins_by_opponent": wins,
            "learning_rate": optimizer.param_groups[0]["lr"],
            "pg_loss": pg_loss.item(),
            "v_loss": v_loss.item(),
            "entropy": ent.item(),
            "approx_kl": float(np.mean(kls)),
            "clipfrac": float(np.mean(clipfracs)),
        }
        with open(out / "log.jsonl", "a") as f:
            f.write(json.dumps(row) + "\n")
        print(
            f"update {update}/{num_updates} step {global_step} SPS {row['sps']} (env {env_s:.1f}s policy "
            f"{policy_s:.1f}s update {row['update_s']:.1f}s) episodes {len(returns)} win rate {row['win_rate']}",
            flush=True,
        )
        if update % args.checkpoint_every == 0 or update in (num_updates, args.stop_after):
            checkpoint(update)
        if update == args.stop_after:
            print(f"stopped after update {update}; continue with --resume {out}", flush=True)
            envs.close()
            return out
    save_atomic({"model": agent.state_dict(), "global_step": global_step}, out / "agent.pt")
    envs.close()
    return out


# ---- held-out evaluation -----------------------------------------------------------------------------------------
def evaluate(
    agent: Agent, args: Args, ais: list[str], games: int, max_steps: int, greedy: bool = False
) -> dict[str, Any]:
    """Play ``games`` fresh games against each of ``ais`` (all in one vec env; AI a's game k seeded with
    ``heldout_seed(args.seed, a * games + k)``), each to its first end; the policy sampled from its own generator
    (seeded ``heldout_seed(args.seed, len(ais) * games)``) or, with ``greedy``, its argmax. Per AI: wins, draws
    (still on at ``max_steps``), losses, their rates and 95% Wilson intervals, mean length (steps)."""
    if games < 1:
        raise ValueError(f"--eval-games must be >= 1, got {games}")
    total = len(ais) * games
    envs = make_envs(
        args, [a for a in ais for _ in range(games)], [heldout_seed(args.seed, j) for j in range(total)], max_steps
    )
    generator = torch.Generator().manual_seed(heldout_seed(args.seed, total))
    outcome = np.full(total, 2, dtype=np.int64)  # 2: not finished yet; then 1 win, 0 draw, -1 loss
    length = np.zeros(total, dtype=np.int64)
    obs = torch.from_numpy(envs.reset())
    for t in range(1, max_steps + 1):
        mask = torch.from_numpy(envs.get_action_mask()).bool()
        playing = torch.from_numpy(np.flatnonzero(outcome == 2))  # a finished game's next episode gets no-ops
        action = torch.zeros((total, *mask.shape[1:2], len(SPLITS)), dtype=torch.long)
        with torch.no_grad():
            logits, _ = agent(obs[playing])
            action[playing] = act(logits, mask[playing], generator=generator, greedy=greedy)[0]
        obs_np, _, done, infos = envs.step(action.view(total, -1).numpy())
        obs = torch.from_numpy(obs_np)
        for e in np.flatnonzero(done & (outcome == 2)):
            outcome[e], length[e] = int(infos[e]["raw_rewards"][0]), t
        if not (outcome == 2).any():
            break
    envs.close()
    results = {}
    for a, name in enumerate(ais):
        o = outcome[a * games : (a + 1) * games]
        row: dict[str, Any] = {"games": games, "mean_length": float(length[a * games : (a + 1) * games].mean())}
        for label, count, value in (("win", "wins", 1), ("draw", "draws", 0), ("loss", "losses", -1)):
            k = int((o == value).sum())
            row[count], row[f"{label}_rate"], row[f"{label}_ci95"] = k, k / games, list(wilson(k, games))
        results[name] = row
    return {
        "map": args.map,
        "policy": "greedy" if greedy else "sampled",
        "games_per_ai": games,
        "max_steps": max_steps,
        "seeds": f"AI a's game k: heldout_seed({args.seed}, a * {games} + k); training: derive_seed({args.seed}, 0, i)",
        "results": results,
    }


def run_eval(args: Args) -> Path:
    """``--eval DIR``: evaluate DIR's final model (``agent.pt``, else its last checkpoint); writes DIR/eval.json
    (or ``--eval-out FILE``) and returns its path."""
    run = Path(args.eval)
    target = Path(args.eval_out) if args.eval_out else run / "eval.json"
    if not target.parent.is_dir():
        raise FileNotFoundError(f"--eval-out {target}: there is no folder {target.parent} to write it in")
    saved = Args(**{**json.loads((run / "args.json").read_text()), "resume": "", "eval": ""})
    torch.set_num_threads(args.threads)
    path = run / "agent.pt" if (run / "agent.pt").exists() else run / "checkpoint.pt"
    state = torch.load(path, weights_only=True)
    envs = make_envs(saved, ["passiveAI"], [0], 1)
    agent = Agent(envs.height, envs.width)
    agent.load_state_dict(state["model"])
    agent.eval()
    start = time.perf_counter()
    report = evaluate(agent, saved, opponents(args.eval_ais), args.eval_games, args.eval_max_steps, args.eval_greedy)
    report.update(model=path.name, global_step=int(state["global_step"]), wall_s=round(time.perf_counter() - start, 1))
    write_json(target, report)
    for name, r in report["results"].items():
        print(f"{name}: win {r['win_rate']:.2f} draw {r['draw_rate']:.2f} loss {r['loss_rate']:.2f}", flush=True)
    return target


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    if args.eval:
        run_eval(args)
    else:
        train(args)


if __name__ == "__main__":
    main()
