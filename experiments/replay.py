"""``python -m experiments replay RUN_DIR [--gif out.gif] [--trace out.jsonl] [--every N] [--seed S]``:
play the best BT of a run (``best.json``) under the run's config and write an animated GIF and/or a trace in the
engine's JSONL format, so the Heavy/Ranged roles can be watched."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from bt_gp.config import Config
from bt_gp.fitness import derive_seed
from bt_gp.shim import BTController, GateConfig
from microrts_env import parallel_env
from microrts_env.trace import write_trace


def replay(run_dir: str | Path, gif: str | Path | None = None, trace: str | Path | None = None, every: int = 2,
           seed: int | None = None) -> dict:
    """Play the run's best tree once; returns the episode's scores. Frames are taken every ``every`` cycles.
    By default the episode is the first one of the logged evaluation (same seed), so it replays exactly what
    was scored; ``seed`` plays another."""
    run_dir = Path(run_dir)
    config = Config.from_toml(run_dir / "config.toml")
    best = json.loads((run_dir / "best.json").read_text())
    env = parallel_env(**config.env.env_kwargs(), render_mode="rgb_array", record_trace=trace is not None)
    frames = []

    def grab(e) -> None:
        if gif is not None and (e.game.state.time % every == 0 or not e.agents):
            frames.append(e.render())

    gate = config.rl if config.rl.enabled else GateConfig(enabled=False)
    if seed is None:
        seed = derive_seed(best.get("seed", 0), 0)
    result = BTController(best["tree"], gate).play(env, seed, observer=grab)
    if gif is not None:
        from PIL import Image

        images = [Image.fromarray(f) for f in frames]
        images[0].save(gif, save_all=True, append_images=images[1:], duration=60, loop=0, optimize=True)
    if trace is not None:
        with open(trace, "w") as f:
            write_trace(env.trace_lines(), f)
    return {"tree": best["tree"], "f_base": result.f_base, "total_reward": result.total_reward,
            "length": result.length, "winner": result.winner, "frames": len(frames)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m experiments replay", description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", help="a run directory (with config.toml and best.json)")
    ap.add_argument("--gif", help="write an animated GIF here")
    ap.add_argument("--trace", help="write the episode as a JSONL trace here")
    ap.add_argument("--every", type=int, default=2, help="cycles between GIF frames (default 2)")
    ap.add_argument("--seed", type=int, help="episode seed (default: the logged evaluation's first episode)")
    args = ap.parse_args(argv)
    run_dir = Path(args.run_dir)
    if not (run_dir / "best.json").exists():
        ap.error(f"{run_dir} has no best.json (not a run directory, or no generation finished yet)")
    if args.every < 1:
        ap.error("--every must be >= 1")
    gif = args.gif if (args.gif or args.trace) else str(run_dir / "replay.gif")
    info = replay(run_dir, gif, args.trace, args.every, args.seed)
    print(f"{info['tree']}\nF_base {info['f_base']:.1f}, totalReward {info['total_reward']:.2f}, "
          f"{info['length']} cycles, winner {info['winner']}" + (f"; GIF {gif} ({info['frames']} frames)" if gif
                                                                  else "") + (f"; trace {args.trace}" if args.trace
                                                                              else ""))
    return 0
