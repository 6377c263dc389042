"""``python -m experiments report DIR... [--out DIR] [--test-episodes M]``: held-out scores, the paper's Table 4,
Figures 2-5 and cross-seed statistics.

Training numbers come from the run logs (``config.toml``, ``generations.jsonl``, ``best.json``): they are what
evolution saw, one noisy episode per evaluation, and the logged best is the best of many draws. Every reported
comparison is made on held-out numbers instead: each run's final best tree re-played on M fresh episodes
(``experiments.heldout``, written to ``heldout.json``), and Figure 2's dashed curves re-score the best of every K-th
generation the same way.

Runs are grouped by configuration (everything but the seed and the backend); a group's curves are the mean over
its seeds with a 95% band. Each group is compared with the GP-only group (lambda 0, gate off) of the same
protocol, scenario, opponent and env settings: Mann-Whitney U, Vargha-Delaney A12, the difference of means and
(only against a clearly positive baseline) the relative change, both with bootstrap 95% CIs; a Lamarckian group
(``rl.inherit_q``) also with its Baldwinian twin. The same statistics are given for the behaviour metrics of the
final bests (``experiments.behaviour``, ``behaviour.json``) and for their held-out F_base on settings they were
not evolved on (``experiments.transfer``, ``transfer.json``), and the report says which factor (gate, lambda,
inheritance) moves the held-out F_base and which only moves the training fitness.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from bt_gp.config import Config
from bt_gp.nodes import to_mermaid, to_text
from bt_gp.gate import GateConfig

from .behaviour import METRICS, behaviour_entry
from .heldout import parallel_map, score_runs
from .runs import episodes_arg, positive_arg
from .stats import (bootstrap_difference, bootstrap_relative_improvement, mann_whitney, mean_ci, table4,
                    vargha_delaney_a12)
from .transfer import SETTINGS, transfer_scores

PAPER = {"GP-only": {"peak": 22.00, "final": 20.00, "mean": 19.98, "std": 0.26, "peak_gen": 1444,
                     "f_base_at_peak": 13.94, "slope_1_50": 0.0139},
         "GP+RL (lambda=0.3)": {"peak": 26.44, "final": 24.62, "mean": 23.52, "std": 1.37, "peak_gen": 1977,
                                "f_base_at_peak": 14.63, "slope_1_50": 0.0203}}
TRAINING_MEASURES = {"peak": "peak best fitness (paper: +20.2%)", "final": "final best fitness (paper: +23.1%)",
                     "mean": "mean best fitness (paper: +17.8%)",
                     "final_best_f_base": "F_base of the final best, as logged"}
HELDOUT_MEASURES = {"f_base_mean": "held-out F_base of the final best", "fitness_mean": "held-out F of the final best",
                    "win_rate": "held-out win rate of the final best"}
BEHAVIOUR_MEASURES = dict(zip(METRICS, ("Heavy in front (share of cycles)", "Ranged behind the Heavy (cells)",
                                        "waiting (share of unit-cycles)", "order switches per 100 unit-cycles")))
TRANSFER = "transfer:"  # a transfer measure is TRANSFER + setting name: the held-out F_base there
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
    heldout: dict[str, Any] = field(default_factory=dict)
    behaviour: dict[str, Any] = field(default_factory=dict)
    transfer: dict[str, dict[str, Any]] = field(default_factory=dict)

    def value(self, measure: str) -> float:
        """A held-out measure (``HELDOUT_MEASURES``), a behaviour metric (``BEHAVIOUR_MEASURES``; nan when no
        cycle qualified), ``TRANSFER + setting`` (the held-out F_base on that setting), else a training one
        (``TRAINING_MEASURES``)."""
        if measure in HELDOUT_MEASURES:
            return self.heldout[measure]
        if measure in BEHAVIOUR_MEASURES:
            v = self.behaviour[measure]
            return float("nan") if v is None else v
        if measure.startswith(TRANSFER):
            return self.transfer[measure[len(TRANSFER):]]["f_base_mean"]
        return self.metrics[measure]


def label(config: Config) -> str:
    """A readable name of a configuration: GP-only, GP+RL (lambda=...), plus what differs from the paper."""
    if is_gp_only(config):
        name = "GP-only"
    elif config.rl.enabled:
        name = f"GP+RL (lambda={config.lam:g})"
    else:
        name = f"lambda={config.lam:g}, gate off"
    extras = []
    if config.episodes != 1:
        extras.append(f"{config.episodes} episodes/eval.")
    if config.reevaluate_elites:
        extras.append("elites re-scored")
    if config.rl.inherit_q:
        extras.append("Lamarckian")
    if config.rl.enabled:
        defaults = GateConfig()
        extras += [f"{k} {getattr(config.rl, k)}" for k in ("credit", "gate_conditions", "fallback", "threshold")
                   if getattr(config.rl, k) != getattr(defaults, k)]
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


def is_gp_only(config: Config) -> bool:
    return not config.rl.enabled and config.lam == 0


def baseline_key(config: Config) -> str:
    """What a configuration is compared against: the same run with the gate off and lambda 0 (the GP-only arm
    of the same protocol, scenario, opponent and env settings); gate and reward settings do not matter then."""
    return group_key(config.replace(lam=0.0, total_reward="sum", rl=GateConfig(enabled=False)))


def find_baseline(name: str, groups: dict[str, list[Run]]) -> str | None:
    """The GP-only group to compare group ``name`` with (:func:`baseline_key`), or None."""
    want = baseline_key(groups[name][0].config)
    return next((g for g, rs in groups.items() if g != name and is_gp_only(rs[0].config)
                 and baseline_key(rs[0].config) == want), None)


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
        ax.plot(gens, m, color=colour, label=f"{group}, training ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
        if len(runs) > 1:
            ax.fill_between(gens, lo, hi, color=colour, alpha=0.2)
        heldout_curve(ax, group, runs, colour, "fitness_mean")

    def heldout_curve(ax, group: str, runs: list[Run], colour: str, key: str) -> None:
        if not all(r.heldout.get("curve") for r in runs):
            return
        n = min(len(r.heldout["curve"]) for r in runs)
        gens = [p["gen"] for p in runs[0].heldout["curve"][:n]]
        m, lo, hi = _band(np.array([[p[key] for p in r.heldout["curve"][:n]] for r in runs], dtype=float))
        ax.plot(gens, m, color=colour, linestyle="--", marker="o", markersize=3, label=f"{group}, held-out")
        if len(runs) > 1:
            ax.fill_between(gens, lo, hi, color=colour, alpha=0.1)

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

    figure("fig2_best.png", "Figure 2: best fitness per generation (dashed: re-scored on fresh episodes)",
           "best fitness", best)
    figure("fig5_heldout_f_base.png", "Figure 5: held-out F_base of each generation's best", "held-out F_base",
           lambda ax, group, runs, colour: heldout_curve(ax, group, runs, colour, "f_base_mean"))
    figure("fig3_mean.png", "Figure 3: mean fitness, +-1 std (light) and 95% band over seeds (dark)",
           "mean population fitness", mean)
    figure("fig4_rl.png", "Figure 4: AvgRL and lambda*AvgRL", "population mean totalReward", rl)
    return written


def baldwinian_twin(name: str, groups: dict[str, list[Run]]) -> str | None:
    """For a Lamarckian group (``rl.inherit_q``): the group of the same config with the default (Baldwinian)
    inheritance, or None (also for any other group)."""
    config = groups[name][0].config
    if not config.rl.inherit_q:
        return None
    want = group_key(config.replace(rl=dataclasses.replace(config.rl, inherit_q=False)))
    return next((g for g, rs in groups.items() if group_key(rs[0].config) == want), None)


def cross_seed(groups: dict[str, list[Run]], measures: dict[str, str],
               against: Callable[[str, dict[str, list[Run]]], str | None] = find_baseline) -> dict[str, Any]:
    """Per group: the mean and 95% CI over seeds of each measure (``Run.value``); every group against the group
    ``against`` names (default its GP-only baseline, :func:`find_baseline`): Mann-Whitney U, A12, the difference
    of means and the relative change (only against a clearly positive baseline), both with bootstrap 95% CIs."""
    out: dict[str, Any] = {"groups": {}, "comparisons": {}}
    for name, runs in groups.items():
        out["groups"][name] = {"seeds": [r.config.seed for r in runs]}
        for k in measures:
            values = [r.value(k) for r in runs]
            m, lo, hi = mean_ci(values)
            out["groups"][name][k] = {"mean": m, "ci95": [lo, hi], "values": values}
    for name, runs in groups.items():
        base = against(name, groups)
        if base is None:
            continue
        comp = {}
        for k in measures:
            a = [r.value(k) for r in runs]
            b = [r.value(k) for r in groups[base]]
            u, p = mann_whitney(a, b)
            diff, dlo, dhi = bootstrap_difference(a, b)
            rel, lo, hi = bootstrap_relative_improvement(a, b)
            comp[k] = {"U": u, "p": p, "A12": vargha_delaney_a12(a, b), "difference": diff,
                       "difference_ci95": [dlo, dhi], "relative_change": rel, "relative_change_ci95": [lo, hi],
                       "n": [len(a), len(b)]}
        out["comparisons"][name] = {"baseline": base, "measures": comp}
    return out


def _ci(v: dict[str, Any], fmt: str = "{:.2f}") -> str:
    return f"{fmt.format(v['mean'])} [{fmt.format(v['ci95'][0])}, {fmt.format(v['ci95'][1])}]"


def _cross_md(stats: dict[str, Any], measures: dict[str, str]) -> str:
    lines = ["| Variant | seeds | " + " | ".join(f"{measures[k]}: mean [95% CI]" for k in measures) + " |",
             "|---|---|" + "---|" * len(measures)]
    for name, g in stats["groups"].items():
        lines.append(f"| {name} | {len(g['seeds'])} | " + " | ".join(_ci(g[k]) for k in measures) + " |")
    for name, c in stats["comparisons"].items():
        lines += ["", f"**{name} vs {c['baseline']}**", "",
                  "| measure | difference of means [bootstrap 95% CI] | relative change [bootstrap 95% CI] | "
                  "Mann-Whitney U | p | A12 |", "|---|---|---|---|---|---|"]
        for k, m in c["measures"].items():
            lo, hi = m["relative_change_ci95"]
            rel = (f"{100 * m['relative_change']:+.1f}% [{100 * lo:+.1f}%, {100 * hi:+.1f}%]"
                   if not math.isnan(m["relative_change"]) else "n/a (baseline not clearly positive)")
            dlo, dhi = m["difference_ci95"]
            lines.append(f"| {measures[k]} | {m['difference']:+.2f} [{dlo:+.2f}, {dhi:+.2f}] | {rel} | "
                         f"{m['U']:.1f} | {m['p']:.3g} | {m['A12']:.2f} |")
    return "\n".join(lines) + "\n"


def _verdict(name: str, c: dict[str, Any], groups: dict[str, list[Run]]) -> str:
    """One plain sentence on the held-out F_base of group ``name`` against its baseline."""
    m = c["measures"]["f_base_mean"]
    a = np.mean([r.value("f_base_mean") for r in groups[name]])
    b = np.mean([r.value("f_base_mean") for r in groups[c["baseline"]]])
    lo, hi = m["difference_ci95"]
    if lo > 0:
        verb = "beats"
    elif hi < 0:
        verb = "loses to"
    else:
        verb = "is not distinguishable from"
    return (f"On fresh episodes, {name} {verb} {c['baseline']}: held-out F_base {a:.2f} vs {b:.2f}, a difference "
            f"of {m['difference']:+.2f} (bootstrap 95% CI [{lo:+.2f}, {hi:+.2f}]; Mann-Whitney p = {m['p']:.3g}, "
            f"A12 = {m['A12']:.2f}, {m['n'][0]} vs {m['n'][1]} seeds).")


def _heldout_md(groups: dict[str, list[Run]], episodes: int) -> str:
    lines = [f"Every run's final best tree (the best of its last generation) re-played on {episodes} fresh "
             "episodes (`heldout.json`), beside what evolution logged for it on its training episode.", "",
             "| Variant | seed | logged F_base | held-out F_base [95% CI] | held-out F [95% CI] | win rate | "
             "mean length |", "|---|---|---|---|---|---|---|"]
    for name, runs in groups.items():
        for r in runs:
            h = r.heldout
            lines.append(f"| {name} | {r.config.seed} | {h['train_f_base']:.2f} | "
                         f"{h['f_base_mean']:.2f} [{h['f_base_ci95'][0]:.2f}, {h['f_base_ci95'][1]:.2f}] | "
                         f"{h['fitness_mean']:.2f} [{h['fitness_ci95'][0]:.2f}, {h['fitness_ci95'][1]:.2f}] | "
                         f"{h['win_rate']:.2f} | {h['length_mean']:.0f} |")
    lines += ["", "**Selection bias** (what evolution logged for the final best, minus what it scores on fresh "
              "episodes, mean over seeds):", ""]
    for name, runs in groups.items():
        logged = [r.heldout["train_f_base"] for r in runs]
        held = [r.heldout["f_base_mean"] for r in runs]
        gap, lo, hi = mean_ci([a - b for a, b in zip(logged, held)])
        fit_gap = np.mean([r.heldout["train_fitness"] - r.heldout["fitness_mean"] for r in runs])
        if abs(gap) < 1e-9 and abs(hi - lo) < 1e-9:
            words = "no gap: the final bests score on fresh episodes exactly what was logged for them"
        elif lo > 0:
            words = (f"the logged score overstates the tree by {gap:.2f} F_base [95% CI {lo:.2f}, {hi:.2f}]: the "
                     "training number is partly luck of the one episode it was selected on")
        else:
            words = f"no clear gap ({gap:+.2f} F_base, 95% CI [{lo:.2f}, {hi:.2f}])"
        lines.append(f"- {name}: logged F_base {np.mean(logged):.2f}, held-out {np.mean(held):.2f}; {words} "
                     f"(F: logged minus held-out {fit_gap:+.2f}).")
        inherited = [r.heldout.get("inherited") for r in runs if r.config.rl.inherit_q]
        if inherited and all(inherited):
            lines.append(f"  Re-played from each final best's own Q-table instead of zeros (Lamarckian): held-out "
                         f"F_base {np.mean([h['f_base_mean'] for h in inherited]):.2f}, F "
                         f"{np.mean([h['fitness_mean'] for h in inherited]):.2f}, win rate "
                         f"{np.mean([h['win_rate'] for h in inherited]):.2f}, mean length "
                         f"{np.mean([h['length_mean'] for h in inherited]):.0f} cycles.")
    return "\n".join(lines) + "\n"


def _factor(config: Config, base: Config) -> str:
    """What group ``config`` changes against ``base``, in words (the gate, lambda, inheritance)."""
    parts = []
    if config.rl.enabled != base.rl.enabled:
        parts.append("the gate on" if config.rl.enabled else "the gate off")
    if config.lam != base.lam:
        parts.append(f"lambda {config.lam:g}")
    if config.rl.inherit_q != base.rl.inherit_q:
        parts.append("Lamarckian inheritance" if config.rl.inherit_q else "Baldwinian inheritance")
    return " + ".join(parts) or "nothing of the gate, lambda or inheritance"


def _moves(m: dict[str, Any]) -> str | None:
    """'raises' / 'lowers' when the bootstrap CI of the difference excludes 0 with at least two seeds on each
    side (one seed says nothing about seed-to-seed variation), else None."""
    lo, hi = m["difference_ci95"]
    if min(m["n"]) < 2:
        return None
    return "raises" if lo > 0 else "lowers" if hi < 0 else None


def _factors_md(groups: dict[str, list[Run]], heldout: dict[str, Any], training: dict[str, Any],
                lamarck: dict[str, Any]) -> str:
    """Per comparison (with the GP-only arm, and a Lamarckian arm with its Baldwinian twin): which factor moves
    the held-out F_base of the final bests, and which moves only what evolution logged (the final best fitness)."""
    lines = []
    summary: dict[str, list[str]] = {"held-out F_base": [], "only the training fitness": [], "neither": []}
    for stats in (heldout, lamarck):
        for name, c in stats["comparisons"].items():
            base = c["baseline"]
            factor = _factor(groups[name][0].config, groups[base][0].config)
            held = c["measures"]["f_base_mean"]
            train = (training["comparisons"].get(name, {}).get("measures", {}).get("final")
                     if stats is heldout else None)
            hv, tv = _moves(held), (_moves(train) if train else None)
            dlo, dhi = held["difference_ci95"]
            held_words = (f"{hv} the held-out F_base ({held['difference']:+.2f}, 95% CI [{dlo:+.2f}, {dhi:+.2f}])"
                          if hv else f"does not move the held-out F_base ({held['difference']:+.2f}, 95% CI "
                          f"[{dlo:+.2f}, {dhi:+.2f}])")
            if train is None:
                train_words = ""
            else:
                tlo, thi = train["difference_ci95"]
                train_words = (f"; it {tv or 'does not move'} the logged final best fitness "
                               f"({train['difference']:+.2f}, 95% CI [{tlo:+.2f}, {thi:+.2f}])")
                if tv and not hv:
                    train_words += ": it moves only the training fitness"
            lines.append(f"- {factor} ({name} vs {base}) {held_words}{train_words}.")
            summary["held-out F_base" if hv else "only the training fitness" if tv else "neither"].append(factor)
    if not lines:
        return "No group has a comparison arm here.\n"
    few = any(min(c["measures"]["f_base_mean"]["n"]) < 2 for c in heldout["comparisons"].values())
    words = "; ".join(f"{k}: {', '.join(v)}" for k, v in summary.items() if v)
    return ("\n".join(lines) + f"\n\nIn short, what each change moves: {words}."
            + (" (Arms with a single seed are never counted as moving anything.)" if few else "") + "\n")


def _transfer_md(groups: dict[str, list[Run]]) -> tuple[str, dict[str, Any]]:
    """Transfer tables (groups that share the same transfer settings together) and their statistics."""
    families: dict[tuple, dict[str, list[Run]]] = {}
    for name, rs in groups.items():
        families.setdefault(tuple(rs[0].transfer), {})[name] = rs
    md, stats = [], {}
    for settings, family in families.items():
        if not settings:
            continue
        measures = {"f_base_mean": "own setting", **{TRANSFER + s: s for s in settings}}
        st = cross_seed(family, measures)
        stats[", ".join(settings)] = st
        md += ["Held-out F_base of the final bests (columns: the setting; 'own setting' is the one evolved on).",
               "", _cross_md(st, measures)]
        for name, c in st["comparisons"].items():
            verdicts: dict[str, list[str]] = {"raises": [], "lowers": [], None: []}
            for s in settings:
                verdicts[_moves(c["measures"][TRANSFER + s])].append(s)
            md.append(f"- Off its own setting, {name} against {c['baseline']}: better on "
                      f"{', '.join(verdicts['raises']) or 'none'}; worse on {', '.join(verdicts['lowers']) or 'none'}; "
                      f"not distinguishable on {', '.join(verdicts[None]) or 'none'} (bootstrap 95% CI of the "
                      "difference of means).")
        md.append("")
    return "\n".join(md) + "\n", stats


def _groups(runs: list[Run]) -> dict[str, list[Run]]:
    """Runs by configuration (:func:`group_key`), each group under a unique readable name."""
    groups: dict[str, list[Run]] = {}
    names: dict[str, str] = {}  # group key -> unique display name
    for r in sorted(runs, key=lambda r: (r.config.lam, r.config.rl.enabled, group_key(r.config), r.config.seed)):
        k = group_key(r.config)
        if k not in names:
            base, i = label(r.config), 2
            name = base
            while name in names.values():
                name, i = f"{base} #{i}", i + 1
            names[k] = name
        groups.setdefault(names[k], []).append(r)
    return groups


def _protocol_md(groups: dict[str, list[Run]]) -> str:
    lines = []
    for name, rs in groups.items():
        c = rs[0].config
        elites = "re-scored on fresh episodes every generation" if c.reevaluate_elites else \
            "keep the fitness of the episodes they were first scored on"
        gate = (f"gate on (credit {c.rl.credit}, conditions {'gated' if c.rl.gate_conditions else 'ungated'}, "
                f"fallback on {c.rl.fallback})" if c.rl.enabled else "gate off")
        if c.rl.inherit_q:
            gate += (", Lamarckian (children start from the first parent's final Q-table; held-out, behaviour and "
                     "transfer episodes replay the tree alone, from a zero table, like every other arm; the "
                     "selection-bias list also gives the final bests re-played from their own tables)")
        lines.append(f"- {name}: N {c.population}, G {rs[0].rows[-1]['gen']}, lambda {c.lam:g}, {gate}, "
                     f"{c.episodes} episode{'s' if c.episodes > 1 else ''} per evaluation, elites {elites}; "
                     f"{c.env.scenario} scenario vs {c.env.opponent}, {c.env.max_cycles}-cycle cap.")
    return "\n".join(lines) + "\n"


def write_report(paths: list[str | Path], out: str | Path | None = None, test_episodes: int = 100,
                 curve_points: int = 20, jobs: int = 0, behaviour_episodes: int = 20,
                 transfer_episodes: int = 100) -> Path:
    """Compute everything from the runs under ``paths`` and write it to ``out`` (default: the first path):
    ``heldout.json`` (each run's final best on ``test_episodes`` fresh episodes, and the best of every K-th
    generation, ``curve_points`` of them), ``behaviour.json`` (the behaviour metrics of each final best on its
    first ``behaviour_episodes`` held-out episodes, through the env API), ``transfer.json`` (each final best on
    ``transfer_episodes`` held-out episodes of every transfer setting), ``stats.json``, ``table4.md``, the
    figures and ``report.md``."""
    runs = find_runs(paths)
    if not runs:
        raise SystemExit(f"no run directories (with generations.jsonl) under {', '.join(map(str, paths))}")
    if test_episodes < 2:
        raise SystemExit(f"--test-episodes must be >= 2 (a mean and its interval), got {test_episodes}")
    out = Path(out or paths[0])
    out.mkdir(parents=True, exist_ok=True)
    groups = _groups(runs)
    ordered = [(name, r) for name, rs in groups.items() for r in rs]
    entries = score_runs([(r.path, r.config, r.rows) for _, r in ordered], out, [n for n, _ in ordered],
                         test_episodes, curve_points, jobs)
    for (_, r), entry in zip(ordered, entries):
        r.heldout = entry
    (out / "heldout.json").write_text(json.dumps(entries, indent=2))
    finals = [(r.heldout["tree"], r.config) for _, r in ordered]
    behaviour = parallel_map(behaviour_entry, [(t, c, behaviour_episodes) for t, c in finals], jobs)
    transfer = parallel_map(transfer_scores, [(t, c, transfer_episodes) for t, c in finals], jobs)
    behaviour_json, transfer_json = [], []
    for (name, r), entry, b, t in zip(ordered, entries, behaviour, transfer):
        r.behaviour, r.transfer = b, t
        who = {"run": entry["run"], "config": name, "seed": r.config.seed}
        behaviour_json.append({**who, **b})
        transfer_json += [{**who, "setting": s, **v} for s, v in t.items()]
    (out / "behaviour.json").write_text(json.dumps(behaviour_json, indent=2))
    (out / "transfer.json").write_text(json.dumps(transfer_json, indent=2))
    t4 = _table4_md(groups)
    (out / "table4.md").write_text(t4)
    heldout_stats = cross_seed(groups, HELDOUT_MEASURES)
    training_stats = cross_seed(groups, TRAINING_MEASURES)
    lamarck_stats = cross_seed(groups, HELDOUT_MEASURES, against=baldwinian_twin)
    behaviour_stats = cross_seed(groups, BEHAVIOUR_MEASURES)
    transfer_md, transfer_stats = _transfer_md(groups)
    stats = {"heldout": heldout_stats, "training": training_stats, "lamarckian_vs_baldwinian": lamarck_stats,
             "behaviour": behaviour_stats, "transfer": transfer_stats,
             "table4": {name: [dict(r.metrics, seed=r.config.seed, run=str(r.path)) for r in rs]
                        for name, rs in groups.items()}}
    (out / "stats.json").write_text(json.dumps(stats, indent=2))
    figs = figures(groups, out)
    verdicts = [_verdict(name, c, groups) for name, c in heldout_stats["comparisons"].items()]
    md = ["# Report: GP-only vs GP+RL behaviour-tree evolution", "",
          f"Runs: {len(runs)} in {len(groups)} configuration(s): " +
          ", ".join(f"{n} ({len(rs)} seed{'s' if len(rs) > 1 else ''}, G={rs[0].rows[-1]['gen']}, "
                    f"N={rs[0].config.population})" for n, rs in groups.items()), "",
          "## Protocol", "", _protocol_md(groups),
          "Every comparison below is made on held-out numbers: the final best tree of each run re-played on "
          f"{test_episodes} fresh episodes from a seed stream evolution never draws from "
          "(`bt_gp.fitness.heldout_seed`). A training fitness is one episode (GP+RL episodes are noisy: the gate "
          "explores), and the best of a generation is the best of a hundred such draws, so logged numbers "
          "overstate what a tree does.", "",
          "## Held-out results", "", *(v + "\n" for v in verdicts), _heldout_md(groups, test_episodes),
          "### Across seeds (held-out)", "", _cross_md(heldout_stats, HELDOUT_MEASURES),
          *(["### Lamarckian vs Baldwinian (held-out)", "", _cross_md(lamarck_stats, HELDOUT_MEASURES)]
            if lamarck_stats["comparisons"] else []),
          "### Which factor moves what", "",
          "Each arm against its reference arm: a factor 'moves' a number when the bootstrap 95% CI of the "
          "difference of means excludes 0. The held-out F_base is what the final best tree does on fresh "
          "episodes; the logged final best fitness is what evolution selected on (with lambda > 0 it includes "
          "lambda * totalReward).", "", _factors_md(groups, heldout_stats, training_stats, lamarck_stats),
          "## Behaviour of the final bests", "",
          f"Measured on the first {behaviour_episodes} held-out episodes of each final best through the env API "
          "(`behaviour.json`; definitions in `experiments/behaviour.py`): the share of cycles the Heavy is closer "
          "than the Ranged to the enemy nearest the Ranged; how many cells farther from that enemy the Ranged "
          "stands than the Heavy; the share of Blue unit-cycles spent waiting while an enemy lives; changes of "
          "order kind (Attack, Idle, MoveNear, none) per 100 unit-cycles.", "",
          _cross_md(behaviour_stats, BEHAVIOUR_MEASURES),
          "## Transfer", "",
          f"Each final best on {transfer_episodes} held-out episodes of settings it was not evolved on "
          f"(`transfer.json`; {', '.join(SETTINGS)}; a setting equal to the run's own is skipped).", "",
          transfer_md,
          "## What evolution saw: Table 4 (training episodes)", "",
          "Generation 0 is the initial population. Peak/Final/Mean/Std are over the best-fitness trajectory as "
          "logged (training episodes); 'Avg. F_base at peak' is the population mean F_base at the peak "
          "generation; the slope is a least-squares fit over generations 1-50; the rolling std is the mean std "
          "of 20-generation windows.", "", t4,
          "### Across seeds (training numbers, for comparison with the paper only)", "",
          _cross_md(training_stats, TRAINING_MEASURES), "## Figures", ""]
    md += [f"![{f.stem}]({f.name})" for f in figs]
    md += ["", "## Best behaviour tree of each configuration (by held-out F_base of the final bests)", ""]
    for name, rs in groups.items():
        best = max(rs, key=lambda r: r.heldout["f_base_mean"])
        h = best.heldout
        md += [f"### {name}", "",
               f"Held-out F_base {h['f_base_mean']:.2f} [95% CI {h['f_base_ci95'][0]:.2f}, {h['f_base_ci95'][1]:.2f}]"
               f", F {h['fitness_mean']:.2f}, win rate {h['win_rate']:.2f} over {h['episodes']} fresh episodes "
               f"(logged: F {h['train_fitness']:.2f}, F_base {h['train_f_base']:.2f}); seed {best.config.seed}, "
               f"generation {h['generation']}.", "", f"`{h['tree']}`", "", "```", to_text(h["tree"]), "```", "",
               "```mermaid", to_mermaid(h["tree"]), "```", ""]
    (out / "report.md").write_text("\n".join(md))
    return out / "report.md"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m experiments report", description=__doc__.split("\n\n")[0])
    ap.add_argument("dirs", nargs="+", help="run directories, or directories holding run directories")
    ap.add_argument("--out", help="where to write the report (default: the first DIR)")
    ap.add_argument("--test-episodes", type=episodes_arg, default=100, metavar="M",
                    help="fresh episodes each final best is re-played on (default 100)")
    ap.add_argument("--curve-points", type=positive_arg, default=20, metavar="P",
                    help="generations re-scored for the held-out curves (every G/P-th; default 20)")
    ap.add_argument("--behaviour-episodes", type=positive_arg, default=20, metavar="B",
                    help="held-out episodes the behaviour metrics are measured on (env API; default 20)")
    ap.add_argument("--transfer-episodes", type=episodes_arg, default=100, metavar="T",
                    help="held-out episodes per transfer setting (default 100)")
    args = ap.parse_args(argv)
    path = write_report(args.dirs, args.out, args.test_episodes, args.curve_points,
                        behaviour_episodes=args.behaviour_episodes, transfer_episodes=args.transfer_episodes)
    print(f"report written: {path}")
    return 0
