"""``python -m experiments replay RUN_DIR [--gif out.gif] [--trace out.jsonl] [--html out.html] [--every N]
[--seed S]``: play the best BT of a run (``best.json``) under the run's config and write an animated GIF, a trace in the
engine's JSONL format and/or an interactive replay page (the board, the BT with the nodes each unit ticked and
the gate's decisions, the reward terms), so the Heavy/Ranged roles can be watched and questioned. Each output file is
written whole (``bt_gp.runs.rundir.write_atomic``)."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from bt_gp import gate as G
from bt_gp.evaluation.seeds import derive_seed
from bt_gp.evaluation.shim import BTController
from bt_gp.runs import rundir
from bt_gp.trees.nodes import ARITY, CONDITIONS, KEYS, NAMES, BTSyntaxError, parse, to_text
from microrts_env import parallel_env
from microrts_env.envs.infos import REWARD_KEYS
from microrts_env.envs.rewards import COMPONENT_NAMES
from microrts_env.trace import write_trace
from microrts_env.trace.page import replay_page

from .. import cli


class _InfoRecorder:
    """A parallel env that keeps the infos of its last ``reset``/``step`` (``BTController.play``'s observer sees
    only the env); everything else is the wrapped env's."""

    def __init__(self, env: Any) -> None:
        self.env = env
        self.infos: dict[str, dict] = {}

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)

    def reset(self, **kwargs: Any) -> tuple[dict, dict]:
        obs, self.infos = self.env.reset(**kwargs)
        return obs, self.infos

    def step(self, actions: dict) -> tuple[dict, dict, dict, dict, dict]:
        out = self.env.step(actions)
        self.infos = out[4]
        return out


def tree_nodes(tree: str) -> list[dict[str, Any]]:
    """The BT panel's nodes in prefix order (the positions of the decision log): ``to_text``'s label and depth and
    the node's kind (``control`` / ``condition`` / ``actuator``)."""
    lines = to_text(tree).split("\n")
    return [
        {
            "label": line.strip(),
            "depth": (len(line) - len(line.lstrip())) // 2,
            "kind": "control" if ARITY[code] else ("condition" if NAMES[code] in CONDITIONS else "actuator"),
        }
        for line, code in zip(lines, parse(tree), strict=True)
    ]


def tick_decision(cycle: int, unit_id: int, rows: np.ndarray) -> dict[str, Any]:
    """One tick's decision log (``bt_gp.gate.LOG_FIELDS`` rows) as the page's decision: the nodes visited in tick order
    with the status each returned (a fallback's status is its nominated node's), and every gate judgement."""
    nodes: list[int] = []
    status: list[str] = []
    gate: list[dict[str, Any]] = []
    for row in rows:
        node, st, outcome = int(row[G.LG_NODE]), G.STATUS_NAMES[int(row[G.LG_STATUS])], int(row[G.LG_OUTCOME])
        if outcome == G.OUT_FALLBACK:
            status[nodes.index(node)] = st
        else:
            nodes.append(node)
            status.append(st)
        if outcome != G.OUT_UNGATED:
            gate.append(
                {
                    "node": node,
                    "key": KEYS[int(row[G.LG_KEY])],
                    "outcome": G.OUTCOME_NAMES[outcome],
                    "q_sel": float(row[G.LG_Q_SEL]),
                    "theta": float(row[G.LG_THETA]),
                    "status": st,
                }
            )
    return {"cycle": cycle, "unit_id": unit_id, "nodes": nodes, "status": status, "gate": gate}


class _Observer:
    """What a replay keeps of its episode, from ``BTController.play``'s observer and decision callbacks: the GIF
    frames (every ``every`` cycles, and the last), each agent's unit id and reward terms by cycle, and every tick's
    decision (:func:`tick_decision`)."""

    def __init__(self, env: _InfoRecorder, gif: bool, every: int) -> None:
        self.env, self.gif, self.every = env, gif, every
        self.frames: list[np.ndarray] = []
        self.unit_of: dict[str, int] = {}
        self.terms: dict[str, dict[int, list[float]]] = {}
        self.decided: list[dict[str, Any]] = []

    def observe(self, e: _InfoRecorder) -> None:
        now = e.game.state.time
        if self.gif and (now % self.every == 0 or not e.agents):
            self.frames.append(e.render())
        for agent, info in e.infos.items():
            self.unit_of.setdefault(agent, info["unit_id"])
            self.terms.setdefault(agent, {})[now] = [info[key] for key in REWARD_KEYS]

    def decisions(self, agent: str, rows: np.ndarray) -> None:
        self.decided.append(tick_decision(self.env.game.state.time, self.unit_of[agent], rows))

    def rewards(self, length: int) -> dict[str, Any]:
        """The page's reward panel: every agent's terms at cycles 0..``length`` (zeros before its first)."""
        zero = [0.0] * len(COMPONENT_NAMES)
        return {
            "names": list(COMPONENT_NAMES),
            "units": [
                {"unit_id": self.unit_of[a], "agent": a, "terms": [by_cycle.get(t, zero) for t in range(length + 1)]}
                for a, by_cycle in self.terms.items()
            ],
        }


def _best_tree(run_dir: Path) -> dict[str, Any]:
    """The run's ``best.json``; a tree that does not parse raises :class:`bt_gp.runs.rundir.RunDirError`."""
    best = rundir.read_best(run_dir)
    try:
        parse(best["tree"])
    except BTSyntaxError as e:
        raise rundir.RunDirError(f"{run_dir / rundir.BEST}: bad tree: {e}") from None
    return best


def _write_gif(path: Path, frames: list[np.ndarray]) -> None:
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=60, loop=0, optimize=True)
    rundir.write_atomic(path, buf.getvalue())


def _write_trace(path: Path, lines: Any) -> None:
    text = io.StringIO()
    write_trace(lines, text)
    rundir.write_atomic(path, text.getvalue())


def replay(
    run_dir: str | Path,
    gif: str | Path | None = None,
    trace: str | Path | None = None,
    every: int = 2,
    seed: int | None = None,
    html: str | Path | None = None,
) -> dict:
    """Play the run's best tree once; returns the episode's scores. Frames are taken every ``every`` cycles.
    By default the episode is the first one of the logged evaluation (same seed), so it replays exactly what
    was scored; ``seed`` plays another. A folder that is not a run directory, or whose ``best.json`` holds no
    valid tree, raises :class:`bt_gp.runs.rundir.RunDirError`."""
    run_dir = Path(run_dir)
    config = rundir.read_config(run_dir)
    best = _best_tree(run_dir)
    record = trace is not None or html is not None
    env = _InfoRecorder(parallel_env(episode_spec=config.env.spec(), render_mode="rgb_array", record_trace=record))
    seen = _Observer(env, gif is not None, every)
    gate = config.gate()
    if seed is None:
        seed = derive_seed(best.get("seed", 0), 0)
    result = BTController(best["tree"], gate).play(
        env, seed, observer=seen.observe, decisions=seen.decisions if html is not None else None
    )
    if gif is not None:
        _write_gif(Path(gif), seen.frames)
    if trace is not None:
        _write_trace(Path(trace), env.trace_lines())
    if html is not None:
        bt = {
            "tree": best["tree"],
            "gate": gate.enabled,
            "kind": gate.kind,
            "nodes": tree_nodes(best["tree"]),
            "decisions": seen.decided,
        }
        page = replay_page(
            env.trace_lines(),
            bt=bt,
            rewards=seen.rewards(result.length),
            title=f"{run_dir.name}: best BT, episode seed {seed}",
        )
        rundir.write_atomic(Path(html), page)
    return {
        "tree": best["tree"],
        "f_base": result.f_base,
        "total_reward": result.total_reward,
        "length": result.length,
        "winner": result.winner,
        "frames": len(seen.frames),
        "seed": seed,
    }


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("replay", __doc__)
    ap.add_argument("run_dir", help="a run directory (with config.toml and best.json)")
    ap.add_argument("--gif", help="write an animated GIF here")
    ap.add_argument("--trace", help="write the episode as a JSONL trace here")
    ap.add_argument("--html", help="write an interactive replay page (one self-contained HTML file) here")
    ap.add_argument("--every", type=cli.positive_arg, default=2, help="cycles between GIF frames (default 2)")
    ap.add_argument(
        "--seed", type=cli.count_arg, help="episode seed, >= 0 (default: the logged evaluation's first episode)"
    )
    args = ap.parse_args(argv)
    run_dir = Path(args.run_dir)
    gif = args.gif if (args.gif or args.trace or args.html) else str(run_dir / "replay.gif")
    info = replay(run_dir, gif, args.trace, args.every, args.seed, args.html)
    outputs = [
        f"GIF {gif} ({info['frames']} frames)" if gif else "",
        f"trace {args.trace}" if args.trace else "",
        f"page {args.html}" if args.html else "",
    ]
    print(
        f"{info['tree']}\nF_base {info['f_base']:.1f}, totalReward {info['total_reward']:.2f}, "
        f"{info['length']} cycles, winner {info['winner']}, seed {info['seed']}; " + "; ".join(o for o in outputs if o)
    )
    return cli.EXIT_OK
