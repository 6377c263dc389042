"""``python -m experiments sensitivity``: the tabular gate's parameters one at a time around the paper's values,
over seeds, then the report, ``sensitivity.json`` and a figure per parameter.

    python -m experiments sensitivity [--params alpha,gamma,epsilon,theta_factor] [--seeds 1..10]
        [--config C] [--set key=value ...] [--out DIR] [--backend B] [--jobs J]

Every run is ``--config`` (default ``paper.toml``: the gate on, lambda 0.3) with ``--set`` applied and one ``rl``
parameter moved to one of its :data:`VALUES`; all others stay at the config's values. The runs at the config's own
values form one arm, ``base``, which every parameter's curve shares (run folders ``base_sSEED``; the others
``PARAMVALUE_sSEED``, e.g. ``alpha0.01_s3``). Finished runs are skipped and interrupted ones resumed, as in every
campaign. Beside the report (``heldout.json``: 100 fresh episodes per final best by default), ``sensitivity.json``
holds one object per run and parameter: ``param``, ``value``, ``run``, ``seed``, ``f_base_mean``, ``win_rate`` (the
held-out ones); ``sensitivity.md`` tabulates each value against the base arm; ``sensitivity_PARAM.png`` plots the
held-out F_base against the value, the mean over seeds with its 95% t-interval.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

from bt_gp.config import Config, ConfigError
from bt_gp.runs import rundir
from bt_gp.runs.dirlock import DirLock

from .. import cli
from ..analysis.stats import comparison, mean_ci
from ..campaigns import CONFIGS, add_campaign_options, finish, overrides
from ..cli import seeds_arg
from ..runs import RunSpec

VALUES = {
    "alpha": (0.01, 0.05, 0.1, 0.3),
    "gamma": (0.5, 0.9, 0.99),
    "epsilon": (0.0, 0.05, 0.1, 0.2),
    "theta_factor": (0.5, 0.78, 0.9, 1.0),
}
"""The values each gate parameter (a key of ``[rl]``) takes, around the paper's alpha 0.1, gamma 0.9, epsilon 0.1
and its threshold factor 0.78."""
BASE = "base"


def run_name(param: str, value: float, base: Config) -> str:
    """The arm of ``param = value``: :data:`BASE` at the base config's own value, else e.g. ``alpha0.01``."""
    return BASE if getattr(base.rl, param) == value else f"{param}{value:g}"


def sensitivity_specs(params: list[str], seeds: list[int], config: Path, sets: list[str], out: Path) -> list[RunSpec]:
    """The runs: the :data:`BASE` arm and every other (parameter, value) of ``params``, each for every seed, on
    ``config`` plus ``sets``; each arm once, however many parameters share it."""
    unknown = sorted(set(params) - set(VALUES))
    if unknown:
        raise ConfigError(f"unknown parameter(s) {', '.join(unknown)}; parameters: {', '.join(VALUES)}")
    base = Config.from_toml(config, sets)
    if not base.rl.enabled:
        raise ConfigError("the sensitivity of the gate needs the gate on (rl.enabled = true)")
    arms = {BASE: []}
    for param in params:
        for value in VALUES[param]:
            arms.setdefault(run_name(param, value, base), [f"rl.{param}={value}"])
    return [
        RunSpec(f"{arm} seed {s}", Config.from_toml(config, sets + extra + [f"seed={s}"]), out / f"{arm}_s{s}")
        for arm, extra in arms.items()
        for s in seeds
    ]


def sensitivity_rows(
    params: list[str], seeds: list[int], base: Config, heldout: list[dict[str, Any]]
) -> list[dict[str, Any]]:
    """``sensitivity.json``'s objects from the report's ``heldout.json`` entries: per parameter, value and seed,
    the run and its held-out F_base mean and win rate."""
    by_run = {entry["run"]: entry for entry in heldout}
    rows = []
    for param in params:
        for value in VALUES[param]:
            for s in seeds:
                run = f"{run_name(param, value, base)}_s{s}"
                entry = by_run[run]
                rows.append(
                    {
                        "param": param,
                        "value": value,
                        "run": run,
                        "seed": s,
                        "f_base_mean": entry["f_base_mean"],
                        "win_rate": entry["win_rate"],
                    }
                )
    return rows


def seeds_per_value(param: str, rows: list[dict[str, Any]]) -> str:
    """How many seeds each value of ``param`` has among ``rows``: ``"10 seeds"``, or ``"8-10 seeds"`` when the
    values have different counts."""
    values = {r["value"] for r in rows if r["param"] == param}
    counts = [sum(r["param"] == param and r["value"] == v for r in rows) for v in values]
    low, high = min(counts), max(counts)
    return f"{low} seed{'s' if high != 1 else ''}" if low == high else f"{low}-{high} seeds"


def sensitivity_figure(param: str, rows: list[dict[str, Any]], paper_value: float) -> bytes:
    """PNG: the held-out F_base of the runs of ``param`` against its value, the mean over seeds with its 95%
    t-interval (``stats.mean_ci``), the base config's value marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values = sorted({r["value"] for r in rows if r["param"] == param})
    stats = [mean_ci([r["f_base_mean"] for r in rows if r["param"] == param and r["value"] == v]) for v in values]
    fig, ax = plt.subplots(figsize=(6, 4))
    positions = range(len(values))
    means = [m for m, _, _ in stats]
    ax.errorbar(
        positions, means, yerr=[[m - lo for m, lo, _ in stats], [hi - m for m, _, hi in stats]], fmt="o-", capsize=4
    )
    ax.set_xticks(list(positions), [f"{v:g}" + (" (base)" if v == paper_value else "") for v in values])
    ax.set(
        xlabel=f"rl.{param}",
        ylabel="held-out F_base of the final best",
        title=f"Sensitivity to rl.{param} ({seeds_per_value(param, rows)} per value, 95% CI)",
    )
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


def sensitivity_markdown(params: list[str], rows: list[dict[str, Any]], base: Config) -> str:
    """``sensitivity.md``: per parameter and value, the held-out F_base over seeds (mean and 95% t-interval), the
    mean win rate, and each value against the base config's (``stats.comparison``: the difference of means with
    its bootstrap 95% CI, Mann-Whitney p, Vargha-Delaney A12)."""
    lines = [
        "# Sensitivity of the gate's parameters",
        "",
        (
            "Held-out F_base of each run's final best, over seeds; each value against the base config's, whose "
            "runs every parameter's table shares."
        ),
    ]
    for param in params:
        ref = getattr(base.rl, param)
        base_scores = [r["f_base_mean"] for r in rows if r["param"] == param and r["value"] == ref]
        lines += [
            "",
            f"## rl.{param}",
            "",
            "| value | seeds | held-out F_base [95% CI] | win rate | against the base [bootstrap 95% CI] | p | A12 |",
            "|---|---|---|---|---|---|---|",
        ]
        for value in VALUES[param]:
            sel = [r for r in rows if r["param"] == param and r["value"] == value]
            scores = [r["f_base_mean"] for r in sel]
            m, lo, hi = mean_ci(scores)
            win = sum(r["win_rate"] for r in sel) / len(sel)
            cells = f"| {value:g} | {len(sel)} | {m:.2f} [{lo:.2f}, {hi:.2f}] | {win:.2f} |"
            if value == ref:
                lines.append(f"{cells} (base) | | |")
                continue
            c = comparison(scores, base_scores)
            d_lo, d_hi = c["difference_ci95"]
            lines.append(f"{cells} {c['difference']:+.2f} [{d_lo:+.2f}, {d_hi:+.2f}] | {c['p']:.3g} | {c['A12']:.2f} |")
    return "\n".join(lines) + "\n"


def write_sensitivity(out: Path, params: list[str], seeds: list[int], base: Config) -> None:
    """``sensitivity.json``, ``sensitivity.md`` and the figures, from ``out/heldout.json`` (written by the report),
    atomically."""
    heldout = json.loads((out / "heldout.json").read_text())
    rows = sensitivity_rows(params, seeds, base, heldout)
    files: dict[str, str | bytes] = {
        "sensitivity.json": json.dumps(rows, indent=1) + "\n",
        "sensitivity.md": sensitivity_markdown(params, rows, base),
    }
    for param in params:
        files[f"sensitivity_{param}.png"] = sensitivity_figure(param, rows, getattr(base.rl, param))
    rundir.write_all_atomic(out, files)


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("sensitivity", "The gate's parameters one at a time, then the report and sensitivity.json.")
    ap.add_argument("--config", default=str(CONFIGS / "paper.toml"), help="base TOML config (gate on)")
    ap.add_argument(
        "--params", default=",".join(VALUES), help=f"comma-separated rl parameters (default all: {', '.join(VALUES)})"
    )
    ap.add_argument(
        "--seeds", type=seeds_arg, default="1..10", help="seeds: A..B, a comma list or one integer (default 1..10)"
    )
    cli.add_set(ap, "config override of every run (e.g. env.scenario=NAME)")
    add_campaign_options(ap)
    args = ap.parse_args(argv)
    params = [p.strip() for p in args.params.split(",") if p.strip()]
    sets = overrides(args)
    out = Path(args.out or "runs/sensitivity")
    specs = sensitivity_specs(params, args.seeds, Path(args.config), sets, out)
    with DirLock(out, f"campaign folder {out}"):
        status = finish(specs, out, args)
        if status == cli.EXIT_OK:
            write_sensitivity(out, params, args.seeds, Config.from_toml(args.config, sets))
            print(f"sensitivity: {out / 'sensitivity.json'}")
    return status
