"""The report's Markdown: Table 4 of the paper (``table4.md``) and the sections of ``report.md`` (runs, protocol,
held-out results with the comparisons and which factor moves what, behaviour, transfer, Table 4, figures, the
best tree of each configuration), written from the runs and their statistics (:mod:`experiments.analysis.groups`,
:mod:`experiments.analysis.stats`); nothing here computes a number that is not shown."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bt_gp.config import Config
from bt_gp.trees.nodes import to_mermaid, to_text

from .behaviour import FOCUS_WINDOW
from .groups import BEHAVIOUR_MEASURES, HELDOUT_MEASURES, TRAINING_MEASURES, TRANSFER, Run, transfer_measures
from .stats import direction, mean_ci
from .transfer import SETTINGS

PAPER = {
    "GP-only": {
        "peak": 22.00,
        "final": 20.00,
        "mean": 19.98,
        "std": 0.26,
        "peak_gen": 1444,
        "f_base_at_peak": 13.94,
        "slope_1_50": 0.0139,
    },
    "GP+RL (lambda=0.3)": {
        "peak": 26.44,
        "final": 24.62,
        "mean": 23.52,
        "std": 1.37,
        "peak_gen": 1977,
        "f_base_at_peak": 14.63,
        "slope_1_50": 0.0203,
    },
}
"""The paper's Table 4 (one run per arm)."""
T4_COLUMNS = [
    ("peak", "Peak", "{:.2f}"),
    ("final", "Final", "{:.2f}"),
    ("mean", "Mean", "{:.2f}"),
    ("std", "Std", "{:.2f}"),
    ("peak_gen", "Peak gen.", "{:d}"),
    ("f_base_at_peak", "Avg. F_base at peak", "{:.2f}"),
    ("slope_1_50", "Slope (gen. 1-50)", "{:+.4f}"),
    ("rolling_std_20", "Rolling std (w=20)", "{:.4f}"),
    ("corr_rl_best", "r(AvgRL, best)", "{:.2f}"),
    ("corr_rl_mean", "r(AvgRL, mean)", "{:.2f}"),
    ("mean_population_fitness", "Mean pop. fitness", "{:.2f}"),
    ("mean_population_std", "Mean pop. std", "{:.2f}"),
    ("final_best_f_base", "F_base of final best", "{:.2f}"),
]


def _fmt(fmt: str, v: Any) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    return fmt.format(int(v)) if fmt == "{:d}" else fmt.format(v)


def _nanmean(values: list[float]) -> float:
    finite = [v for v in values if not math.isnan(v)]
    return sum(finite) / len(finite) if finite else float("nan")


def table4(groups: dict[str, list[Run]]) -> str:
    """Table 4 per run, the mean of each group's runs, and the paper's row beside the arms it reports."""
    head = "| Variant | Seed | " + " | ".join(c[1] for c in T4_COLUMNS) + " |"
    lines = [head, "|" + "---|" * (len(T4_COLUMNS) + 2)]
    for name, runs in groups.items():
        for r in runs:
            lines.append(
                f"| {name} | {r.config.seed} | " + " | ".join(_fmt(f, r.metrics[k]) for k, _, f in T4_COLUMNS) + " |"
            )
        if len(runs) > 1:
            means = {k: _nanmean([r.metrics[k] for r in runs]) for k, _, _ in T4_COLUMNS}
            lines.append(
                f"| **{name}** | mean of {len(runs)} | "
                + " | ".join(_fmt(f if f != "{:d}" else "{:.0f}", means[k]) for k, _, f in T4_COLUMNS)
                + " |"
            )
        if name in PAPER:
            lines.append(
                f"| {name} (paper, 1 run) | - | "
                + " | ".join(_fmt(f, PAPER[name].get(k)) for k, _, f in T4_COLUMNS)
                + " |"
            )
    return "\n".join(lines) + "\n"


def _ci(v: dict[str, Any], fmt: str = "{:.2f}") -> str:
    return f"{fmt.format(v['mean'])} [{fmt.format(v['ci95'][0])}, {fmt.format(v['ci95'][1])}]"


def cross_seed_tables(stats: dict[str, Any], measures: dict[str, str]) -> str:
    """A ``stats.cross_seed`` result as tables: every group's means with 95% CIs, then each comparison."""
    lines = [
        "| Variant | seeds | " + " | ".join(f"{measures[k]}: mean [95% CI]" for k in measures) + " |",
        "|---|---|" + "---|" * len(measures),
    ]
    for name, g in stats["groups"].items():
        lines.append(f"| {name} | {len(g['seeds'])} | " + " | ".join(_ci(g[k]) for k in measures) + " |")
    for name, c in stats["comparisons"].items():
        lines += [
            "",
            f"**{name} vs {c['baseline']}**",
            "",
            "| measure | difference of means [bootstrap 95% CI] | relative change [bootstrap 95% CI] | "
            "Mann-Whitney U | p | A12 |",
            "|---|---|---|---|---|---|",
        ]
        for k, m in c["measures"].items():
            lo, hi = m["relative_change_ci95"]
            rel = (
                f"{100 * m['relative_change']:+.1f}% [{100 * lo:+.1f}%, {100 * hi:+.1f}%]"
                if not math.isnan(m["relative_change"])
                else "n/a (baseline not clearly positive)"
            )
            dlo, dhi = m["difference_ci95"]
            lines.append(
                f"| {measures[k]} | {m['difference']:+.2f} [{dlo:+.2f}, {dhi:+.2f}] | {rel} | "
                f"{m['U']:.1f} | {m['p']:.3g} | {m['A12']:.2f} |"
            )
    return "\n".join(lines) + "\n"


def comparison_verb(low: float, high: float, even: float = 0.0) -> str:
    """How an arm compares with its baseline when an interval ``[low, high]`` of a statistic lies above ``even``
    (``"beats"``), below it (``"loses to"``) or around it (``"is not distinguishable from"``): ``even`` is 0 for a
    difference of means, 0.5 for a probability of improvement."""
    if low > even:
        return "beats"
    if high < even:
        return "loses to"
    return "is not distinguishable from"


def verdict(name: str, c: dict[str, Any], groups: dict[str, list[Run]]) -> str:
    """One plain sentence on the held-out F_base of group ``name`` against its baseline (comparison ``c``)."""
    m = c["measures"]["f_base_mean"]
    a = np.mean([r.value("f_base_mean") for r in groups[name]])
    b = np.mean([r.value("f_base_mean") for r in groups[c["baseline"]]])
    lo, hi = m["difference_ci95"]
    verb = comparison_verb(lo, hi)
    return (
        f"On fresh episodes, {name} {verb} {c['baseline']}: held-out F_base {a:.2f} vs {b:.2f}, a difference "
        f"of {m['difference']:+.2f} (bootstrap 95% CI [{lo:+.2f}, {hi:+.2f}]; Mann-Whitney p = {m['p']:.3g}, "
        f"A12 = {m['A12']:.2f}, {m['n'][0]} vs {m['n'][1]} seeds)."
    )


def heldout_table(groups: dict[str, list[Run]], episodes: int) -> str:
    """Every run's final best on fresh episodes beside what was logged for it, and the selection bias per group."""
    lines = [
        f"Every run's final best tree (the best of its last generation) re-played on {episodes} fresh "
        "episodes (`heldout.json`), beside what evolution logged for it on its training episode.",
        "",
        "| Variant | seed | logged F_base | held-out F_base [95% CI] | held-out F [95% CI] | win rate | mean length |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, runs in groups.items():
        for r in runs:
            h = r.heldout
            lines.append(
                f"| {name} | {r.config.seed} | {h['train_f_base']:.2f} | "
                f"{h['f_base_mean']:.2f} [{h['f_base_ci95'][0]:.2f}, {h['f_base_ci95'][1]:.2f}] | "
                f"{h['fitness_mean']:.2f} [{h['fitness_ci95'][0]:.2f}, {h['fitness_ci95'][1]:.2f}] | "
                f"{h['win_rate']:.2f} | {h['length_mean']:.0f} |"
            )
    lines += [
        "",
        "**Selection bias** (what evolution logged for the final best, minus what it scores on fresh "
        "episodes, mean over seeds):",
        "",
    ]
    for name, runs in groups.items():
        logged = [r.heldout["train_f_base"] for r in runs]
        held = [r.heldout["f_base_mean"] for r in runs]
        gap, lo, hi = mean_ci([a - b for a, b in zip(logged, held, strict=True)])
        fit_gap = np.mean([r.heldout["train_fitness"] - r.heldout["fitness_mean"] for r in runs])
        if abs(gap) < 1e-9 and abs(hi - lo) < 1e-9:
            words = "no gap: the final bests score on fresh episodes exactly what was logged for them"
        elif lo > 0:
            words = (
                f"the logged score overstates the tree by {gap:.2f} F_base [95% CI {lo:.2f}, {hi:.2f}]: the "
                "training number is partly luck of the one episode it was selected on"
            )
        else:
            words = f"no clear gap ({gap:+.2f} F_base, 95% CI [{lo:.2f}, {hi:.2f}])"
        lines.append(
            f"- {name}: logged F_base {np.mean(logged):.2f}, held-out {np.mean(held):.2f}; {words} "
            f"(F: logged minus held-out {fit_gap:+.2f})."
        )
        inherited = [r.heldout.get("inherited") for r in runs if r.config.rl.inherit_q]
        if inherited and all(inherited):
            own = "weights instead of a fresh draw" if runs[0].config.rl.learned else "Q-table instead of zeros"
            lines.append(
                f"  Re-played from each final best's own {own} (Lamarckian): held-out "
                f"F_base {np.mean([h['f_base_mean'] for h in inherited]):.2f}, F "
                f"{np.mean([h['fitness_mean'] for h in inherited]):.2f}, win rate "
                f"{np.mean([h['win_rate'] for h in inherited]):.2f}, mean length "
                f"{np.mean([h['length_mean'] for h in inherited]):.0f} cycles."
            )
    return "\n".join(lines) + "\n"


def factor(config: Config, base: Config) -> str:
    """What group ``config`` changes against ``base``, in words (the gate, lambda, inheritance)."""
    parts = []
    if config.rl.enabled != base.rl.enabled:
        parts.append("the gate on" if config.rl.enabled else "the gate off")
    if config.lam != base.lam:
        parts.append(f"lambda {config.lam:g}")
    if config.rl.enabled and config.rl.kind != base.rl.kind:
        parts.append(f"the {config.rl.kind} gate")
    if config.rl.inherit_q != base.rl.inherit_q:
        parts.append("Lamarckian inheritance" if config.rl.inherit_q else "Baldwinian inheritance")
    return " + ".join(parts) or "nothing of the gate, lambda or inheritance"


def factors(
    groups: dict[str, list[Run]], heldout: dict[str, Any], training: dict[str, Any], lamarck: dict[str, Any]
) -> str:
    """Per comparison (with the GP-only arm, and a Lamarckian arm with its Baldwinian twin): which factor moves
    the held-out F_base of the final bests, and which moves only what evolution logged (the final best fitness)."""
    lines = []
    summary: dict[str, list[str]] = {"held-out F_base": [], "only the training fitness": [], "neither": []}
    for stats in (heldout, lamarck):
        for name, c in stats["comparisons"].items():
            base = c["baseline"]
            what = factor(groups[name][0].config, groups[base][0].config)
            held = c["measures"]["f_base_mean"]
            train = training["comparisons"].get(name, {}).get("measures", {}).get("final") if stats is heldout else None
            hv, tv = direction(held), (direction(train) if train else None)
            dlo, dhi = held["difference_ci95"]
            held_words = (
                f"{hv} the held-out F_base ({held['difference']:+.2f}, 95% CI [{dlo:+.2f}, {dhi:+.2f}])"
                if hv
                else f"does not move the held-out F_base ({held['difference']:+.2f}, 95% CI [{dlo:+.2f}, {dhi:+.2f}])"
            )
            if train is None:
                train_words = ""
            else:
                tlo, thi = train["difference_ci95"]
                train_words = (
                    f"; it {tv or 'does not move'} the logged final best fitness "
                    f"({train['difference']:+.2f}, 95% CI [{tlo:+.2f}, {thi:+.2f}])"
                )
                if tv and not hv:
                    train_words += ": it moves only the training fitness"
            lines.append(f"- {what} ({name} vs {base}) {held_words}{train_words}.")
            summary["held-out F_base" if hv else "only the training fitness" if tv else "neither"].append(what)
    if not lines:
        return "No group has a comparison arm here.\n"
    few = any(min(c["measures"]["f_base_mean"]["n"]) < 2 for c in heldout["comparisons"].values())
    words = "; ".join(f"{k}: {', '.join(v)}" for k, v in summary.items() if v)
    return (
        "\n".join(lines)
        + f"\n\nIn short, what each change moves: {words}."
        + (" (Arms with a single seed are never counted as moving anything.)" if few else "")
        + "\n"
    )


def transfer(families: dict[tuple[str, ...], dict[str, Any]]) -> str:
    """The transfer tables: per family of groups scored on the same settings (its ``cross_seed`` statistics by
    those settings), the held-out F_base on each setting and, per comparison, where the group is better, worse or
    not distinguishable."""
    md = []
    for settings, st in families.items():
        measures = transfer_measures(settings)
        md += [
            "Held-out F_base of the final bests (columns: the setting; 'own setting' is the one evolved on).",
            "",
            cross_seed_tables(st, measures),
        ]
        for name, c in st["comparisons"].items():
            verdicts: dict[str | None, list[str]] = {"raises": [], "lowers": [], None: []}
            for s in settings:
                verdicts[direction(c["measures"][TRANSFER + s])].append(s)
            md.append(
                f"- Off its own setting, {name} against {c['baseline']}: better on "
                f"{', '.join(verdicts['raises']) or 'none'}; worse on {', '.join(verdicts['lowers']) or 'none'}; "
                f"not distinguishable on {', '.join(verdicts[None]) or 'none'} (bootstrap 95% CI of the "
                "difference of means)."
            )
        md.append("")
    return "\n".join(md) + "\n"


def protocol(groups: dict[str, list[Run]]) -> str:
    """One line per group: population, generations, lambda, the gate's reading, episodes, elites, scenario."""
    lines = []
    for name, rs in groups.items():
        c = rs[0].config
        elites = (
            "re-scored on fresh episodes every generation"
            if c.reevaluate_elites
            else "keep the fitness of the episodes they were first scored on"
        )
        gate = (
            f"gate on (credit {c.rl.credit}, conditions {'gated' if c.rl.gate_conditions else 'ungated'}, "
            f"fallback on {c.rl.fallback})"
            if c.rl.enabled
            else "gate off"
        )
        if c.rl.enabled and c.rl.learned:
            r = c.rl
            shape = "linear" if r.layers == 0 else f"{r.layers} hidden layers of {r.hidden}"
            updates = f"replay {r.replay}, batch {r.batch}" if r.replay else "online"
            target = f", target network every {r.target_period} steps" if r.target_period else ""
            gate += (
                f", the {r.kind} gate over the {r.inputs} features ({shape}, {r.optimizer} at lr {r.lr:g}, "
                f"{updates}{target})"
            )
        if c.rl.inherit_q:
            kept, fresh = (
                ("weights", "from weights drawn from the episode's seed")
                if c.rl.learned
                else ("Q-table", "from a zero table")
            )
            gate += (
                f", Lamarckian (children start from the first parent's final {kept}; held-out, behaviour and "
                f"transfer episodes replay the tree alone, {fresh}, like every other arm; the selection-bias "
                f"list also gives the final bests re-played from their own {kept})"
            )
        setting = (
            f"one of the layouts {', '.join(c.env.scenarios)} per episode"
            if c.env.scenarios
            else f"{c.env.scenario} scenario"
        )
        lines.append(
            f"- {name}: N {c.population}, G {rs[0].rows[-1]['gen']}, lambda {c.lam:g}, {gate}, "
            f"{c.episodes} episode{'s' if c.episodes > 1 else ''} per evaluation, elites {elites}; "
            f"{setting} vs {c.env.opponent}, {c.env.max_cycles}-cycle cap."
        )
    return "\n".join(lines) + "\n"


def best_trees(groups: dict[str, list[Run]]) -> list[str]:
    """Per group: its best final tree by held-out F_base, its scores, and the tree as text and Mermaid."""
    md = []
    for name, rs in groups.items():
        best = max(rs, key=lambda r: r.heldout["f_base_mean"])
        h = best.heldout
        md += [
            f"### {name}",
            "",
            f"Held-out F_base {h['f_base_mean']:.2f} [95% CI {h['f_base_ci95'][0]:.2f}, {h['f_base_ci95'][1]:.2f}]"
            f", F {h['fitness_mean']:.2f}, win rate {h['win_rate']:.2f} over {h['episodes']} fresh episodes "
            f"(logged: F {h['train_fitness']:.2f}, F_base {h['train_f_base']:.2f}); seed {best.config.seed}, "
            f"generation {h['generation']}.",
            "",
            f"`{h['tree']}`",
            "",
            "```",
            to_text(h["tree"]),
            "```",
            "",
            "```mermaid",
            to_mermaid(h["tree"]),
            "```",
            "",
        ]
    return md


def _runs_and_protocol(groups: dict[str, list[Run]], test_episodes: int) -> list[str]:
    """The title, the runs of each configuration and the protocol section."""
    n_runs = sum(len(rs) for rs in groups.values())
    return [
        "# Report: GP-only vs GP+RL behaviour-tree evolution",
        "",
        f"Runs: {n_runs} in {len(groups)} configuration(s): "
        + ", ".join(
            f"{n} ({len(rs)} seed{'s' if len(rs) > 1 else ''}, G={rs[0].rows[-1]['gen']}, N={rs[0].config.population})"
            for n, rs in groups.items()
        ),
        "",
        "## Protocol",
        "",
        protocol(groups),
        "Every comparison below is made on held-out numbers: the final best tree of each run re-played on "
        f"{test_episodes} fresh episodes from a seed stream evolution never draws from "
        "(`bt_gp.evaluation.fitness.heldout_seed`). A training fitness is one episode (GP+RL episodes are noisy: the "
        "gate explores), and the best of a generation is the best of a hundred such draws, so logged numbers "
        "overstate what a tree does.",
        "",
    ]


def _heldout_results(groups: dict[str, list[Run]], stats: dict[str, Any], test_episodes: int) -> list[str]:
    """The held-out results: each comparison's verdict, the table, the cross-seed statistics (and the Lamarckian
    arms' against their Baldwinian twins), and which factor moves what."""
    heldout_stats, lamarck_stats = stats["heldout"], stats["lamarckian_vs_baldwinian"]
    verdicts = [verdict(name, c, groups) for name, c in heldout_stats["comparisons"].items()]
    return [
        "## Held-out results",
        "",
        *(v + "\n" for v in verdicts),
        heldout_table(groups, test_episodes),
        "### Across seeds (held-out)",
        "",
        cross_seed_tables(heldout_stats, HELDOUT_MEASURES),
        *(
            ["### Lamarckian vs Baldwinian (held-out)", "", cross_seed_tables(lamarck_stats, HELDOUT_MEASURES)]
            if lamarck_stats["comparisons"]
            else []
        ),
        "### Which factor moves what",
        "",
        "Each arm against its reference arm: a factor 'moves' a number when the bootstrap 95% CI of the "
        "difference of means excludes 0. The held-out F_base is what the final best tree does on fresh "
        "episodes; the logged final best fitness is what evolution selected on (with lambda > 0 it includes "
        "lambda * totalReward).",
        "",
        factors(groups, heldout_stats, stats["training"], lamarck_stats),
    ]


def _behaviour_and_transfer(
    stats: dict[str, Any],
    transfer_stats: dict[tuple[str, ...], Any],
    behaviour_episodes: int,
    transfer_episodes: int,
) -> list[str]:
    """The behaviour of the final bests and their transfer to settings they were not evolved on."""
    return [
        "## Behaviour of the final bests",
        "",
        f"Measured on the first {behaviour_episodes} held-out episodes of each final best through the env API "
        "(`behaviour.json`; definitions in `experiments/analysis/behaviour.py`): the share of cycles the Heavy is "
        "closer than the Ranged to the enemy nearest the Ranged; how many cells farther from that enemy the Ranged "
        "stands than the Heavy; the share of Blue unit-cycles spent waiting while an enemy lives; changes of "
        "order kind (Attack, Idle, MoveNear, none) per 100 unit-cycles; and, for the team, the share of melee "
        "unit-cycles in which the unit is closer to the enemy centroid than every Ranged, the share of attacks on "
        f"a target another Blue unit attacked within {FOCUS_WINDOW} cycles, and the Blue units' mean distance to "
        "their centroid in cells.",
        "",
        cross_seed_tables(stats["behaviour"], BEHAVIOUR_MEASURES),
        "## Transfer",
        "",
        f"Each final best on {transfer_episodes} held-out episodes of settings it was not evolved on "
        f"(`transfer.json`; {', '.join(SETTINGS)}; a setting equal to the run's own is skipped).",
        "",
        transfer(transfer_stats),
    ]


def _training(groups: dict[str, list[Run]], stats: dict[str, Any]) -> list[str]:
    """What evolution saw: Table 4 of the training episodes and its cross-seed statistics."""
    return [
        "## What evolution saw: Table 4 (training episodes)",
        "",
        "Generation 0 is the initial population. Peak/Final/Mean/Std are over the best-fitness trajectory as "
        "logged (training episodes); 'Avg. F_base at peak' is the population mean F_base at the peak "
        "generation; the slope is a least-squares fit over generations 1-50; the rolling std is the mean std "
        "of 20-generation windows.",
        "",
        table4(groups),
        "### Across seeds (training numbers, for comparison with the paper only)",
        "",
        cross_seed_tables(stats["training"], TRAINING_MEASURES),
    ]


def report(
    groups: dict[str, list[Run]],
    stats: dict[str, Any],
    transfer_stats: dict[tuple[str, ...], Any],
    figures: list[str],
    test_episodes: int,
    behaviour_episodes: int,
    transfer_episodes: int,
) -> str:
    """``report.md`` from the grouped runs, ``stats.json``'s content (its transfer statistics by their settings in
    ``transfer_stats``) and the figures' file names."""
    md = [
        *_runs_and_protocol(groups, test_episodes),
        *_heldout_results(groups, stats, test_episodes),
        *_behaviour_and_transfer(stats, transfer_stats, behaviour_episodes, transfer_episodes),
        *_training(groups, stats),
        "## Figures",
        "",
    ]
    md += [f"![{name.removesuffix('.png')}]({name})" for name in figures]
    md += ["", "## Best behaviour tree of each configuration (by held-out F_base of the final bests)", ""]
    return "\n".join(md + best_trees(groups))
