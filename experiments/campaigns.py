"""``python -m experiments reproduce | replicate | sweep | factorial``: many runs, resumable, then the report.

    python -m experiments reproduce [--quick] [--seeds K] [--set key=value ...] [--out DIR] [--backend B] [--jobs J]
    python -m experiments replicate --config C --seeds 1..10 [--set key=value ...] [--out DIR] [--backend B]
    python -m experiments sweep [--config C] --lambdas 0,0.1,0.2,0.3,0.5 --seeds 1..3 [--set ...] [--out DIR]
    python -m experiments factorial [--seeds 1..10] [--arms A,B,...] [--sweep] [--set ...] [--out DIR]

``reproduce`` runs the paper's comparison, GP-only (``paper_gp_only.toml``) and GP+RL lambda 0.3 (``paper.toml``), for
seeds 1..K (or the few-second ``quick.toml`` protocol with ``--quick``), then writes the report. ``sweep`` varies
lambda with the gate on (lambda 0 then measures the gate alone). ``factorial`` separates the two changes the
paper's comparison makes at once (:data:`DEFAULT_ARMS`: the gate off / on x lambda 0 / 0.3, and the Lamarckian arm,
gate on, lambda 0.3, ``rl.inherit_q``; the learned gates' arms of :data:`ARMS` on request), on ``paper.toml``'s
protocol; ``--sweep`` adds the gate-on lambdas
:data:`SWEEP_LAMBDAS` (with the arms' 0 and 0.3, the paper's future-work sweep). Finished runs are skipped and
interrupted ones resumed, so re-running a command continues it. Runs are played side by side, one per core
(``--jobs``). A run that fails does not stop the others; the campaign then lists the failed runs with the commands
that resume them, writes no report and exits 1. The report re-plays every run's final best on ``--test-episodes``
fresh episodes (``heldout.json``). A campaign holds its folder's lock (``bt_gp.dirlock``) until its report is
written: a second command writing the same folder exits with status 2 naming it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bt_gp.config import Config, ConfigError
from bt_gp.dirlock import DirLock

from . import cli
from .cli import episodes_arg, floats_arg, positive_arg, seeds_arg
from .commands.report import write_report
from .runs import RunsFailed, RunSpec, run_all

CONFIGS = Path(__file__).parent / "configs"
ARMS = {
    "gp_only": ["lam=0.0", "rl.enabled=false"],
    "shaped": ["lam=0.3", "rl.enabled=false"],
    "gate": ["lam=0.0", "rl.enabled=true"],
    "gp_rl": ["lam=0.3", "rl.enabled=true"],
    "lamarck": ["lam=0.3", "rl.enabled=true", "rl.inherit_q=true"],
    "dqn": ["lam=0.3", "rl.enabled=true", "rl.kind=dqn"],
    "dqn_gate": ["lam=0.0", "rl.enabled=true", "rl.kind=dqn"],
    "actor_critic": ["lam=0.3", "rl.enabled=true", "rl.kind=actor_critic"],
    "actor_critic_gate": ["lam=0.0", "rl.enabled=true", "rl.kind=actor_critic"],
    "dqn_lamarck": ["lam=0.3", "rl.enabled=true", "rl.kind=dqn", "rl.inherit_q=true"],
}
"""The factorial's arms: overrides of ``paper.toml`` (gate-off lambda-0 ``gp_only`` is every arm's reference).
The learned gates' arms (run when named in ``--arms``): ``dqn`` and ``actor_critic`` are ``gp_rl`` with that gate
kind (``rl.kind``, its other settings the defaults), ``dqn_gate`` and ``actor_critic_gate`` the same gates with
lambda 0 (the gate alone, as ``gate``), ``dqn_lamarck`` the DQN gate with its final weights inherited."""
DEFAULT_ARMS = ("gp_only", "shaped", "gate", "gp_rl", "lamarck")
"""The arms ``factorial`` runs without ``--arms``: the tabular gate's factorial."""
SWEEP_LAMBDAS = (0.1, 0.2, 0.5)


def add_campaign_options(ap: argparse.ArgumentParser) -> None:
    """The options every campaign command takes: backend, output folder, progress, jobs, held-out episodes."""
    cli.add_backend(ap)
    ap.add_argument("--out", help="campaign directory")
    cli.add_no_progress(ap)
    cli.add_jobs(ap, "runs played at once (default: one per core with the process backend; 1: one by one)")
    ap.add_argument(
        "--test-episodes",
        type=episodes_arg,
        default=100,
        metavar="M",
        help="fresh episodes each final best is re-played on in the report, and per transfer setting (default 100)",
    )
    ap.add_argument(
        "--behaviour-episodes",
        type=episodes_arg,
        default=20,
        metavar="B",
        help="held-out episodes the report's behaviour metrics are measured on (default 20)",
    )


def overrides(args: argparse.Namespace, *extra: str) -> list[str]:
    """The config overrides of a campaign's runs: its ``--set`` items, then ``extra``, then ``--backend``."""
    return cli.overrides(getattr(args, "set", []), *extra, backend=args.backend)


def finish(specs: list[RunSpec], out: Path, args: argparse.Namespace) -> int:
    """Play the runs of ``specs`` not yet finished (resuming interrupted ones), then write the report of ``out``,
    holding ``out``'s lock throughout; returns the command's exit status (``cli.EXIT_*``)."""
    with DirLock(out, f"campaign folder {out}"):
        try:
            run_all(specs, progress=not args.no_progress, jobs=args.jobs)
        except KeyboardInterrupt:
            print(f"\ninterrupted: re-run the same command to continue ({out})", file=sys.stderr)
            return cli.EXIT_INTERRUPTED
        except RunsFailed as e:  # the other runs finished
            print(
                f"\n{e}\nre-run the same command to resume the failed runs and write the report ({out})",
                file=sys.stderr,
            )
            return cli.EXIT_FAILED
        report = write_report(
            [out],
            test_episodes=args.test_episodes,
            behaviour_episodes=args.behaviour_episodes,
            transfer_episodes=args.test_episodes,
        )
    print(f"report: {report}")
    return cli.EXIT_OK


@cli.command
def reproduce(argv: list[str]) -> int:
    ap = cli.parser("reproduce", "GP-only vs GP+RL (lambda 0.3), then the report.")
    ap.add_argument("--quick", action="store_true", help="the few-second quick.toml protocol instead of the paper's")
    ap.add_argument("--seeds", type=positive_arg, default=1, help="number of seeds (1..K), default 1")
    cli.add_set(ap, "config override of every run (dotted for tables: rl.kind=dqn, env.scenario=NAME); repeatable")
    add_campaign_options(ap)
    args = ap.parse_args(argv)
    out = Path(args.out or ("runs/reproduce_quick" if args.quick else "runs/reproduce"))
    if args.quick:
        gp_rl = (CONFIGS / "quick.toml", [])
        gp_only = (CONFIGS / "quick.toml", ["lam=0.0", "rl.enabled=false"])
    else:
        gp_rl = (CONFIGS / "paper.toml", [])
        gp_only = (CONFIGS / "paper_gp_only.toml", [])
    specs = [
        RunSpec(
            f"{name} seed {seed}",
            Config.from_toml(path, sets + [f"seed={seed}"] + overrides(args)),
            out / f"{name}_s{seed}",
        )
        for seed in range(1, args.seeds + 1)
        for name, (path, sets) in (("gp_only", gp_only), ("gp_rl", gp_rl))
    ]
    return finish(specs, out, args)


@cli.command
def replicate(argv: list[str]) -> int:
    ap = cli.parser("replicate", "One config over many seeds.")
    ap.add_argument("--config", required=True, help="TOML config")
    ap.add_argument(
        "--seeds", type=seeds_arg, default="1..10", help="seeds: A..B, a comma list or one integer (default 1..10)"
    )
    cli.add_set(ap)
    add_campaign_options(ap)
    args = ap.parse_args(argv)
    stem = Path(args.config).stem
    out = Path(args.out or f"runs/replicate_{stem}")
    specs = [
        RunSpec(f"{stem} seed {s}", Config.from_toml(args.config, overrides(args, f"seed={s}")), out / f"{stem}_s{s}")
        for s in args.seeds
    ]
    return finish(specs, out, args)


@cli.command
def sweep(argv: list[str]) -> int:
    ap = cli.parser("sweep", "A lambda sweep over seeds.")
    ap.add_argument("--config", default=str(CONFIGS / "paper.toml"), help="base TOML config (gate on)")
    ap.add_argument("--lambdas", type=floats_arg, default="0,0.1,0.2,0.3,0.5", help="comma-separated lambda values")
    ap.add_argument(
        "--seeds", type=seeds_arg, default="1..3", help="seeds: A..B, a comma list or one integer (default 1..3)"
    )
    cli.add_set(ap)
    add_campaign_options(ap)
    args = ap.parse_args(argv)
    out = Path(args.out or f"runs/sweep_{Path(args.config).stem}")
    specs = [
        RunSpec(
            f"lambda {lam:g} seed {s}",
            Config.from_toml(args.config, overrides(args, f"lam={lam}", "rl.enabled=true", f"seed={s}")),
            out / f"lam{lam:g}_s{s}",
        )
        for lam in args.lambdas
        for s in args.seeds
    ]
    return finish(specs, out, args)


def factorial_specs(
    seeds: list[int], arms: list[str], sweep: bool, overrides: list[str], out: Path, base: Path = CONFIGS / "paper.toml"
) -> list[RunSpec]:
    """The runs of the factorial: every arm of ``arms`` (:data:`ARMS`) and, with ``sweep``, the gate-on lambdas
    :data:`SWEEP_LAMBDAS`, for every seed, on ``base`` plus ``overrides``; run directories ``out/ARM_sSEED``
    (``out/lamL_sSEED`` for the sweep)."""
    unknown = sorted(set(arms) - set(ARMS))
    if unknown:
        raise ConfigError(f"unknown arm(s) {', '.join(unknown)}; arms: {', '.join(ARMS)}")
    variants = [(arm, ARMS[arm]) for arm in arms]
    variants += [(f"lam{lam:g}", [f"lam={lam}", "rl.enabled=true"]) for lam in (SWEEP_LAMBDAS if sweep else ())]
    return [
        RunSpec(f"{name} seed {s}", Config.from_toml(base, sets + overrides + [f"seed={s}"]), out / f"{name}_s{s}")
        for name, sets in variants
        for s in seeds
    ]


@cli.command
def factorial(argv: list[str]) -> int:
    ap = cli.parser("factorial", "The gate x lambda factorial and the Lamarckian arm, then the report.")
    ap.add_argument(
        "--seeds", type=seeds_arg, default="1..10", help="seeds: A..B, a comma list or one integer (default 1..10)"
    )
    ap.add_argument(
        "--arms",
        default=",".join(DEFAULT_ARMS),
        help=f"comma-separated arms of {', '.join(ARMS)} (default: {', '.join(DEFAULT_ARMS)})",
    )
    ap.add_argument(
        "--sweep",
        action="store_true",
        help=f"also the gate-on lambdas {', '.join(map(str, SWEEP_LAMBDAS))} (the lambda sweep)",
    )
    cli.add_set(ap, "config override of every arm (e.g. env.scenario=NAME)")
    add_campaign_options(ap)
    args = ap.parse_args(argv)
    out = Path(args.out or "runs/factorial")
    arms = [a.strip() for a in args.arms.split(",") if a.strip()]
    specs = factorial_specs(args.seeds, arms, args.sweep, overrides(args), out)
    return finish(specs, out, args)
