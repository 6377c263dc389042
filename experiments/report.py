"""``python -m experiments report DIR... [--out DIR]``: the paper's Table 4, Figures 2-4 and cross-seed statistics,
computed from run logs alone (``config.toml``, ``generations.jsonl``, ``best.json`` of each run directory).

Runs are grouped by configuration (everything but the seed and the backend); a group's curves are the mean over
its seeds with a 95% band. The GP-only group (lambda 0, gate off) is the baseline every other group is compared
with: Mann-Whitney U, Vargha-Delaney A12 and the relative improvement (bootstrap 95% CI) of peak and mean best
fitness, so a reader can see whether the paper's +20.2% / +17.8% hold.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bt_gp.config import Config
from bt_gp.nodes import to_mermaid, to_text

from .stats import bootstrap_relative_improvement, mann_whitney, mean_ci, table4, vargha_delaney_a12

PAPER = {"GP-only": {"peak": 22.00, "final": 20.00, "mean": 19.98, "std": 0.26, "peak_gen": 1444,
                     "f_base_at_peak": 13.94, "slope_1_50": 0.0139},
         "GP+RL (lambda=0.3)": {"peak": 26.44, "final": 24.62, "mean": 23.52, "std": 1.37, "peak_gen": 1977,
                                "f_base_at_peak": 14.63, "slope_1_50": 0.0203}}
COMPARED = ("peak", "final", "mean", "final_best_f_base")
T4_COLUMNS = [("peak", "Peak", "{:.2f}"), ("final", "Final", "{:.2f}"), ("mean", "Mean", "{:.2f}"),
              ("std", "Std", "{:.2f}"), ("peak_gen", "Peak gen.", "{:d}"),
              ("f_base_at_peak", "Avg. F_base at peak", "{:.2f}"), ("slope_1_50", "Slope (gen. 1-50)", "{:+.4f}"),
              ("rolling_std_20", "Rolling std (w=20)", "{:.4f}"), ("corr_rl_best", "r(AvgRL, best)", "{:.2f}"),
              ("corr_rl_mean", "r(AvgRL, mean)", "{:.2f}"), ("mean_population_fitness", "Mean pop. fitness",
                                                             "{:.2f}"),
              ("mean_population_std", "Mean pop. std", "{:.2f}"),
              ("final_best_f_base", "F_base of final best", "{:.2f}")]


@dataclass
class Run:
    path: Path
    config: Config
    rows: list[dict[str, Any]]
    best: dict[str, Any]
    metrics: dict[str, float] = field(default_factory=dict)


def label(config: Config) -> str:
    """A readable name of a configuration: GP-only, GP+RL (lambda=...), plus what differs from the paper."""
    if not config.rl.enabled and config.lam == 0:
        name = "GP-only"
    elif config.rl.enabled:
        name = f"GP+RL (lambda={config.lam:g})"
    else:
        name = f"lambda={config.lam:g}, gate off"
    extras = []
    if config.total_reward != "sum":
        extras.append(f"reward {config.total_reward}")
    e = config.env
    if e.scenario != "default":
        extras.append(Path(e.scenario).stem)
    if e.opponent != "rush":
        extras.append(f"vs {e.opponent}")
    if e.partial_obs:
        extras.append("partial obs.")
    return name + (f" [{', '.join(extras)}]" if extras else "")


def group_key(config: Config) -> str:
    """Configurations that differ only in seed or evaluation backend are the same experiment."""
    d = config.replace(seed=0).run_identity().to_dict()
    return json.dumps(d, sort_keys=True)


def find_runs(paths: list[str | Path]) -> list[Run]:
    """Every run directory at or below ``paths`` (a directory with ``generations.jsonl`` and ``config.toml``)."""
    found: list[Path] = []
    for p in map(Path, paths):
        if (p / "generations.jsonl").exists():
            found.append(p)
        else:
            found += sorted(q.parent for q in p.glob("**/generations.jsonl"))
    runs = []
    for d in sorted(set(found)):
        rows = [json.loads(line) for line in (d / "generations.jsonl").read_text().splitlines() if line.strip()]
        if not rows:
            continue
        best = json.loads((d / "best.json").read_text()) if (d / "best.json").exists() else {}
        run = Run(d, Config.from_toml(d / "config.toml"), rows, best)
        run.metrics = table4(rows)
        runs.append(run)
    return runs


def _fmt(key: str, fmt: str, v: Any) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    return fmt.format(int(v)) if fmt == "{:d}" else fmt.format(v)


def _nanmean(values: list[float]) -> float:
    finite = [v for v in values if not math.isnan(v)]
    return sum(finite) / len(finite) if finite else float("nan")


def _table4_md(groups: dict[str, list[Run]]) -> str:
    head = "| Variant | Seed | " + " | ".join(c[1] for c in T4_COLUMNS) + " |"
    lines = [head, "|" + "---|" * (len(T4_COLUMNS) + 2)]
    for name, runs in groups.items():
        for r in runs:
            lines.append(f"| {name} | {r.config.seed} | " +
                         " | ".join(_fmt(k, f, r.metrics[k]) for k, _, f in T4_COLUMNS) + " |")
        if len(runs) > 1:
            means = {k: _nanmean([r.metrics[k] for r in runs]) for k, _, _ in T4_COLUMNS}
            lines.append(f"| **{name}** | mean of {len(runs)} | " +
                         " | ".join(_fmt(k, f if f != "{:d}" else "{:.0f}", means[k]) for k, _, f in T4_COLUMNS) +
                         " |")
        if name in PAPER:
            lines.append(f"| {name} (paper, 1 run) | - | " +
                         " | ".join(_fmt(k, f, PAPER[name].get(k)) for k, _, f in T4_COLUMNS) + " |")
    return "\n".join(lines) + "\n"


def _curves(runs: list[Run], key: str) -> tuple[np.ndarray, np.ndarray]:
    n = min(len(r.rows) for r in runs)
    gens = np.array([row["gen"] for row in runs[0].rows[:n]])
    return gens, np.array([[row[key] for row in r.rows[:n]] for r in runs], dtype=float)


def _band(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds and its 95% t-interval per generation (no band for a single seed)."""
    m = values.mean(axis=0)
    if len(values) < 2:
        return m, m, m
    from scipy import stats as sps

    half = sps.t.ppf(0.975, len(values) - 1) * values.std(axis=0, ddof=1) / math.sqrt(len(values))
    return m, m - half, m + half


def figures(groups: dict[str, list[Run]], out: Path) -> list[Path]:
    """Figures 2 (best fitness), 3 (mean fitness +- 1 std) and 4 (AvgRL and lambda AvgRL) as PNGs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    written = []

    def figure(name: str, title: str, ylabel: str, draw) -> None:
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for i, (group, runs) in enumerate(groups.items()):
            draw(ax, group, runs, colours[i % len(colours)])
        ax.set(xlabel="generation", ylabel=ylabel, title=title)
        if ax.lines:
            ax.legend()
        fig.tight_layout()
        written.append(out / name)
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)

    def best(ax, group: str, runs: list[Run], colour: str) -> None:
        gens, v = _curves(runs, "best_fitness")
        m, lo, hi = _band(v)
        ax.plot(gens, m, color=colour, label=f"{group} ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
        if len(runs) > 1:
            ax.fill_between(gens, lo, hi, color=colour, alpha=0.2)

    def mean(ax, group: str, runs: list[Run], colour: str) -> None:
        gens, v = _curves(runs, "mean_fitness")
        sd = _curves(runs, "std_fitness")[1].mean(axis=0)
        m, lo, hi = _band(v)
        ax.plot(gens, m, color=colour, label=group)
        ax.fill_between(gens, m - sd, m + sd, color=colour, alpha=0.12)
        if len(runs) > 1:
            ax.fill_between(gens, lo, hi, color=colour, alpha=0.3)

    def rl(ax, group: str, runs: list[Run], colour: str) -> None:
        if not runs[0].config.rl.enabled:
            return
        gens, v = _curves(runs, "mean_total_reward")
        m, lo, hi = _band(v)
        ax.plot(gens, m, color=colour, label=f"AvgRL, {group}")
        ax.plot(gens, runs[0].config.lam * m, color=colour, linestyle="--", label=f"lambda*AvgRL, {group}")
        if len(runs) > 1:
            ax.fill_between(gens, lo, hi, color=colour, alpha=0.2)

    figure("fig2_best.png", "Figure 2: best fitness per generation", "best fitness", best)
    figure("fig3_mean.png", "Figure 3: mean fitness, +-1 std (light) and 95% band over seeds (dark)",
           "mean population fitness", mean)
    figure("fig4_rl.png", "Figure 4: AvgRL and lambda*AvgRL", "population mean totalReward", rl)
    return written


def cross_seed(groups: dict[str, list[Run]]) -> dict[str, Any]:
    """Per group: mean and 95% CI of peak / final / mean best fitness; every group against the GP-only baseline:
    Mann-Whitney U, A12 and the relative improvement with a bootstrap CI."""
    out: dict[str, Any] = {"groups": {}, "comparisons": {}}
    for name, runs in groups.items():
        out["groups"][name] = {"seeds": [r.config.seed for r in runs]}
        for k in COMPARED:
            m, lo, hi = mean_ci([r.metrics[k] for r in runs])
            out["groups"][name][k] = {"mean": m, "ci95": [lo, hi], "values": [r.metrics[k] for r in runs]}
    base = next((n for n in groups if n.startswith("GP-only")), None)
    if base is None:
        return out
    for name, runs in groups.items():
        if name == base:
            continue
        comp = {}
        for k in COMPARED:
            a = [r.metrics[k] for r in runs]
            b = [r.metrics[k] for r in groups[base]]
            u, p = mann_whitney(a, b)
            est, lo, hi = bootstrap_relative_improvement(a, b)
            comp[k] = {"U": u, "p": p, "A12": vargha_delaney_a12(a, b), "relative_improvement": est,
                       "relative_improvement_ci95": [lo, hi], "n": [len(a), len(b)]}
        out["comparisons"][f"{name} vs {base}"] = comp
    return out


def _cross_md(stats: dict[str, Any]) -> str:
    lines = ["| Variant | seeds | peak: mean [95% CI] | final: mean [95% CI] | mean best: mean [95% CI] | "
             "F_base of final best: mean [95% CI] |", "|---|---|---|---|---|---|"]
    for name, g in stats["groups"].items():
        cells = [f"{g[k]['mean']:.2f} [{g[k]['ci95'][0]:.2f}, {g[k]['ci95'][1]:.2f}]" for k in COMPARED]
        lines.append(f"| {name} | {len(g['seeds'])} | " + " | ".join(cells) + " |")
    for title, comp in stats["comparisons"].items():
        lines += ["", f"**{title}**", "",
                  "| measure | relative improvement [bootstrap 95% CI] | Mann-Whitney U | p | A12 |",
                  "|---|---|---|---|---|"]
        paper = {"peak": "peak best fitness (paper: +20.2%)", "mean": "mean best fitness (paper: +17.8%)",
                 "final": "final best fitness (paper: +23.1%)",
                 "final_best_f_base": "F_base (combat score) of the final best"}
        for k, c in comp.items():
            lo, hi = c["relative_improvement_ci95"]
            rel = (f"{100 * c['relative_improvement']:+.1f}% [{100 * lo:+.1f}%, {100 * hi:+.1f}%]"
                   if not math.isnan(c["relative_improvement"]) else "n/a (zero baseline)")
            lines.append(f"| {paper[k]} | {rel} | {c['U']:.1f} | {c['p']:.3g} | {c['A12']:.2f} |")
    return "\n".join(lines) + "\n"


def write_report(paths: list[str | Path], out: str | Path | None = None) -> Path:
    """Compute everything from the runs under ``paths`` and write it to ``out`` (default: the first path)."""
    runs = find_runs(paths)
    if not runs:
        raise SystemExit(f"no run directories (with generations.jsonl) under {', '.join(map(str, paths))}")
    out = Path(out or paths[0])
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[str, list[Run]] = {}
    names: dict[str, str] = {}  # group key -> unique display name
    for r in sorted(runs, key=lambda r: (r.config.lam, r.config.rl.enabled, r.config.seed)):
        k = group_key(r.config)
        if k not in names:
            base, i = label(r.config), 2
            name = base
            while name in names.values():
                name, i = f"{base} #{i}", i + 1
            names[k] = name
        groups.setdefault(names[k], []).append(r)
    t4 = _table4_md(groups)
    (out / "table4.md").write_text(t4)
    stats = cross_seed(groups)
    stats["table4"] = {name: [dict(r.metrics, seed=r.config.seed, run=str(r.path)) for r in rs]
                       for name, rs in groups.items()}
    (out / "stats.json").write_text(json.dumps(stats, indent=2))
    figs = figures(groups, out)
    md = ["# Report: GP-only vs GP+RL behaviour-tree evolution", "",
          f"Runs: {len(runs)} in {len(groups)} configuration(s): " +
          ", ".join(f"{n} ({len(rs)} seed{'s' if len(rs) > 1 else ''}, G={rs[0].rows[-1]['gen']}, "
                    f"N={rs[0].config.population})" for n, rs in groups.items()), "",
          "## Table 4: best-fitness dynamics", "",
          "Generation 0 is the initial population. Peak/Final/Mean/Std are over the best-fitness trajectory; "
          "'Avg. F_base at peak' is the population mean F_base at the peak generation; the slope is a "
          "least-squares fit over generations 1-50; the rolling std is the mean std of 20-generation windows.",
          "", t4, "## Across seeds", "", _cross_md(stats), "## Figures", ""]
    md += [f"![{f.stem}]({f.name})" for f in figs]
    md += ["", "## Best behaviour tree of each configuration", ""]
    for name, rs in groups.items():
        best = max((r for r in rs if r.best), key=lambda r: r.best.get("fitness", -math.inf), default=None)
        if best is None:
            continue
        b = best.best
        md += [f"### {name}", "",
               f"F = {b['fitness']:.2f} (F_base {b['f_base']:.1f}, totalReward {b['total_reward']:.2f}), "
               f"generation {b['generation']}, seed {best.config.seed}, {b['size']} nodes, height {b['height']}.",
               "", f"`{b['tree']}`", "", "```", to_text(b["tree"]), "```", "", "```mermaid",
               to_mermaid(b["tree"]), "```", ""]
    (out / "report.md").write_text("\n".join(md))
    return out / "report.md"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m experiments report", description=__doc__.split("\n\n")[0])
    ap.add_argument("dirs", nargs="+", help="run directories, or directories holding run directories")
    ap.add_argument("--out", help="where to write the report (default: the first DIR)")
    args = ap.parse_args(argv)
    path = write_report(args.dirs, args.out)
    print(f"report written: {path}")
    return 0
