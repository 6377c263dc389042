"""``python -m experiments factorial``: the two changes the paper's comparison makes at once, separated, then the
report.

    python -m experiments factorial [--seeds 1..10] [--arms A,B,...] [--sweep] [--set ...] [--out DIR]

:data:`DEFAULT_ARMS`: the gate off / on x lambda 0 / 0.3, and the Lamarckian arm, gate on, lambda 0.3,
``rl.inherit_q``; the learned gates' arms of :data:`ARMS` on request, on ``paper.toml``'s protocol; ``--sweep`` adds
the gate-on lambdas :data:`SWEEP_LAMBDAS` (with the arms' 0 and 0.3, the paper's future-work sweep). Resumable as
every campaign (:mod:`experiments.campaigns`).
"""

from __future__ import annotations

from pathlib import Path

from bt_gp.config import Config, ConfigError

from .. import cli
from ..campaigns import CONFIGS, add_campaign_options, finish, overrides
from ..cli import seeds_arg
from ..runs import RunSpec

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
def main(argv: list[str]) -> int:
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
