"""Coevolved Blue trees against rush-trained ones, on fresh episodes: the numbers behind
``python -m experiments coevolution-report``.

An *arm* is a group of runs of one configuration (everything but the seed and the backend, as ``report`` groups
them, :func:`experiments.analysis.groups.group_key`): coevolution runs (``bt_gp.runs.coevolution``) are the
*coevolved* arms, one-population runs against a scripted Red (``python -m experiments evolve``, the recorded
campaigns) the *rush-trained* ones. All runs of one report play the same two-team episode
(``bt_gp.evaluation.pair.pair_spec`` of their env: the scenario, units, cycle cap and reward weights).

**Final best.** A run's final best is the best of its last generation, the rule of ``report``
(``experiments.analysis.heldout``), on both sides: a coevolution run's Blue and Red rows of its last logged
generation (``best.json`` holds the same pair); a rush-trained run's last log row; a recorded rush-trained folder
that keeps only ``config.toml`` and ``best.json`` takes it from the ``heldout.json`` of the report that scored it
(in the folder above it, or its own), which took it from the log. A rush-trained ``best.json`` is never used: it
holds the best over the whole run by training fitness, another rule.

**Measures** (held-out F_base of a run's final Blue best, seeded ``bt_gp.heldout_seed(run seed, k)``, so runs of one
seed meet the same episodes): ``scripted:NAME`` against each scripted policy (``layout.SCRIPTED_POLICIES``, the
one-team env, :func:`experiments.analysis.coevolution.scripted_scores`), ``transfer:SETTING`` on each transfer
setting (:func:`experiments.analysis.transfer.transfer_scores`; ``focus`` and ``hold``, which only change the
opponent, are their ``scripted:`` measures), and ``crossplay:ARM`` against the final Red bests
of coevolved arm ARM (the two-team env, :func:`experiments.analysis.coevolution.pair_scores`, each tree with the
gate and settings it evolved with, ``evaluate_pair``'s ``red_config``): the mean over that arm's runs, the Blue
tree's own run left out (its Red evolved with it).

**Comparisons** (over seeds, :func:`experiments.analysis.stats.cross_seed`: difference of means with a bootstrap
95% CI, Mann-Whitney p, Vargha-Delaney A12): each coevolved arm against the rush-trained arm of the same setting
(the same ``lam``, ``total_reward``, gate and ``size_penalty``), and within each kind every arm against that kind's
GP-only arm (the gate and lambda under coevolution, and under rush training, :func:`groups.find_baseline`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bt_gp.config import Config
from bt_gp.evaluation.pair import pair_spec
from bt_gp.runs import rundir
from bt_gp.runs.dirlock import holder_of

from . import stats
from .coevolution import pair_scores, scripted_scores
from .groups import find_baseline, group_key, is_gp_only, label
from .heldout import parallel_map
from .sections import comparison_verb
from .transfer import SETTINGS, transfer_scores

COEVOLVED, RUSH = "coevolved", "rush-trained"
"""The two kinds of arm."""
SCRIPTED, TRANSFER, CROSSPLAY = "scripted:", "transfer:", "crossplay:"
"""The measure prefixes (a measure is prefix + opponent, setting or coevolved arm)."""
HELDOUT = "heldout.json"  # a report's held-out file: a recorded rush-trained run's final best


@dataclass
class Arm:
    """One arm's runs: its ``kind`` (:data:`COEVOLVED` or :data:`RUSH`), its name, and per run its folder,
    config and final bests (:func:`final_bests`)."""

    kind: str
    name: str
    runs: list[FinalBest]

    @property
    def config(self) -> Config:
        return self.runs[0].config


@dataclass
class FinalBest:
    """A run's final bests: ``blue`` and (a coevolution run) ``red``, of generation ``generation``."""

    path: Path
    config: Config
    blue: str
    red: str | None
    generation: int


def find_runs(paths: Sequence[str | Path]) -> list[Path]:
    """Every run folder (a folder with ``config.toml``) at or below ``paths``, sorted, each once;
    :class:`~bt_gp.runs.rundir.RunDirError` for a path that is no folder, or one a live process is writing."""
    found: set[Path] = set()
    for p in map(Path, paths):
        if not p.is_dir():
            raise rundir.RunDirError(f"{p}: no such folder" if not p.exists() else f"{p} is a file, not a folder")
        found.update([p] if (p / rundir.CONFIG).is_file() else (q.parent for q in p.glob(f"**/{rundir.CONFIG}")))
    for d in found:
        holder = holder_of(d)
        if holder is not None:
            raise rundir.RunDirError(f"{d} is being written by {holder}; report it once that run has ended")
    return sorted(found)


def _has_log(folder: Path) -> bool:
    return (folder / rundir.ROWS).is_file() or (folder / rundir.ROWS_ARCHIVED).is_file()


def _recorded_final(folder: Path) -> tuple[str, int] | None:
    """The final best ``(tree, generation)`` a report's ``heldout.json`` (in ``folder`` or above it) gives for the
    run in ``folder``, or None."""
    for where in (folder.parent, folder):
        path = where / HELDOUT
        if path.is_file():
            try:
                entries = json.loads(path.read_text())
            except json.JSONDecodeError as e:
                raise rundir.RunDirError(f"{path} is not valid JSON ({e})") from None
            for e in entries if isinstance(entries, list) else []:
                if isinstance(e, dict) and (where / str(e.get("run"))).resolve() == folder.resolve():
                    return e["tree"], int(e["generation"])
    return None


def final_bests(folder: Path) -> FinalBest:
    """The final bests of the run in ``folder`` (the module docstring's rule), or a RunDirError saying why they are
    unknown."""
    config = rundir.read_config(folder)
    if _has_log(folder):
        rows = rundir.read_rows(folder)
        if not rows:
            raise rundir.RunDirError(f"{folder}: its log has no generation yet")
        last = [r for r in rows if r["gen"] == rows[-1]["gen"]]
        if "side" in last[0]:
            by_side = {r["side"]: r["best_tree"] for r in last}
            return FinalBest(folder, config, by_side["blue"], by_side["red"], rows[-1]["gen"])
        return FinalBest(folder, config, last[-1]["best_tree"], None, rows[-1]["gen"])
    best = rundir.read_best(folder)
    if isinstance(best.get("red"), dict):  # a coevolution's best.json is its last generation's bests
        return FinalBest(folder, config, best["tree"], best["red"]["tree"], int(best["generation"]))
    recorded = _recorded_final(folder)
    if recorded is None:
        raise rundir.RunDirError(
            f"{folder} has no generation log and no report's {HELDOUT} names it: its final best (the best of its "
            f"last generation) is unknown ({rundir.BEST} holds the best over the whole run)"
        )
    return FinalBest(folder, config, recorded[0], None, recorded[1])


def arms(coevolved: Sequence[str | Path], rush: Sequence[str | Path]) -> list[Arm]:
    """The arms of the coevolution runs under ``coevolved`` and the rush-trained runs under ``rush``, runs ordered by
    seed; a RunDirError for a run of the wrong kind, and a ConfigError when the runs play different two-team
    episodes (one report compares one scenario)."""
    out: list[Arm] = []
    for kind, paths in ((COEVOLVED, coevolved), (RUSH, rush)):
        by_key: dict[str, list[FinalBest]] = {}
        for folder in find_runs(paths):
            fb = final_bests(folder)
            if (fb.red is not None) != (kind == COEVOLVED):
                want = "a coevolution run" if kind == COEVOLVED else "a one-population run (evolve)"
                raise rundir.RunDirError(f"{folder} is not {want}: pass it {'without' if fb.red else 'with'} --rush")
            by_key.setdefault(group_key(fb.config), []).append(fb)
        for runs in by_key.values():
            runs.sort(key=lambda r: r.config.seed)
            out.append(Arm(kind, f"{kind} {label(runs[0].config)}", runs))
    if not out:
        raise rundir.RunDirError("no run folders (with config.toml) under the given paths")
    episodes = {pair_spec(a.config.env.spec()) for a in out}
    if len(episodes) > 1:
        raise rundir.RunDirError(
            "the runs play different two-team episodes (scenario, units, cycle cap or rewards); report one at a time"
        )
    return out


def same_setting(a: Config, b: Config) -> bool:
    """Whether two runs evolved their trees under the same setting: ``lam``, ``total_reward``, ``size_penalty`` and
    the gate an episode plays with (``Config.gate()``: any disabled gate is the same)."""
    return (a.lam, a.total_reward, a.size_penalty, a.gate()) == (b.lam, b.total_reward, b.size_penalty, b.gate())


def score_blue(args: tuple[FinalBest, int, dict[str, list[FinalBest]]]) -> dict[str, Any]:
    """``(run, episodes, reds)`` -> the held-out scores of the run's final Blue best (a pool job): ``scripted`` and
    ``transfer`` (per opponent or setting, their summaries) and ``crossplay`` (per coevolved arm of ``reds``: per
    opponent run its ``pair_scores`` of Blue, and their mean ``f_base_mean`` and ``win_rate``)."""
    run, episodes, reds = args
    cross: dict[str, Any] = {}
    for arm, opponents in reds.items():
        played = [
            {"run": str(o.path), **pair_scores(run.blue, o.red, run.config, episodes, o.config)["blue"]}
            for o in opponents
            if o.path != run.path and o.red is not None
        ]
        cross[arm] = {
            "opponents": played,
            "f_base_mean": sum(p["f_base_mean"] for p in played) / len(played) if played else float("nan"),
            "win_rate": sum(p["win_rate"] for p in played) / len(played) if played else float("nan"),
        }
    return {
        "scripted": scripted_scores(run.blue, run.config, episodes),
        "transfer": transfer_scores((run.blue, run.config, episodes)),
        "crossplay": cross,
    }


def measures_of(scores: dict[str, Any]) -> dict[str, float]:
    """A run's held-out F_base per measure (:data:`SCRIPTED`, :data:`TRANSFER`, :data:`CROSSPLAY` + name), rush
    first; a transfer setting that only changes the opponent (``focus``, ``hold``) is its scripted measure, the same
    episodes, and is not repeated."""
    return {
        **{SCRIPTED + k: v["f_base_mean"] for k, v in scores["scripted"].items()},
        **{TRANSFER + k: v["f_base_mean"] for k, v in scores["transfer"].items() if "opponent" not in SETTINGS[k]},
        **{CROSSPLAY + k: v["f_base_mean"] for k, v in scores["crossplay"].items()},
    }


def score_arms(all_arms: list[Arm], out: Path, episodes: int, jobs: int = 0) -> list[dict[str, Any]]:
    """One entry per run of ``all_arms``: ``run`` (relative to ``out``), ``arm``, ``kind``, ``seed``,
    ``generation``, ``blue_tree``, ``red_tree`` (None for a rush-trained run), then :func:`score_blue`'s scores and
    ``measures`` (:func:`measures_of`), every run scored on ``episodes`` held-out episodes per opponent, setting or
    Red, in ``jobs`` processes."""
    reds = {a.name: a.runs for a in all_arms if a.kind == COEVOLVED}
    ordered = [(a, r) for a in all_arms for r in a.runs]
    scored = parallel_map(score_blue, [(r, episodes, reds) for _, r in ordered], jobs)
    for s in scored:
        for arm in s["crossplay"].values():
            for o in arm["opponents"]:
                o["run"] = os.path.relpath(o["run"], out)
    return [
        {
            "run": os.path.relpath(r.path, out),
            "arm": a.name,
            "kind": a.kind,
            "seed": r.config.seed,
            "generation": r.generation,
            "blue_tree": r.blue,
            "red_tree": r.red,
            **s,
            "measures": measures_of(s),
        }
        for (a, r), s in zip(ordered, scored, strict=True)
    ]


def comparisons(all_arms: list[Arm], entries: list[dict[str, Any]]) -> dict[str, Any]:
    """The cross-seed statistics of ``entries`` on the measures every run has: ``measures`` (their names),
    ``coevolved_vs_rush`` (each coevolved arm against the rush-trained arm of the same setting), ``within_coevolved``
    and ``within_rush`` (each arm against the GP-only arm of its kind), each ``stats.cross_seed``'s ``{groups,
    comparisons}``."""
    common = [m for m in entries[0]["measures"] if all(m in e["measures"] for e in entries)]
    values = {a.name: {m: [e["measures"][m] for e in entries if e["arm"] == a.name] for m in common} for a in all_arms}
    seeds = {a.name: [r.config.seed for r in a.runs] for a in all_arms}
    rush = [a for a in all_arms if a.kind == RUSH]
    against_rush = {
        a.name: next((b.name for b in rush if same_setting(a.config, b.config)), None)
        for a in all_arms
        if a.kind == COEVOLVED
    }
    out: dict[str, Any] = {"measures": common, "coevolved_vs_rush": stats.cross_seed(values, seeds, against_rush)}
    for kind, key in ((COEVOLVED, "within_coevolved"), (RUSH, "within_rush")):
        groups = {a.name: a.runs for a in all_arms if a.kind == kind}
        base = {
            name: find_baseline(name, groups) if not is_gp_only(rs[0].config) else None for name, rs in groups.items()
        }
        out[key] = stats.cross_seed({n: values[n] for n in groups}, seeds, base)
    return out


def measure_phrase(measure: str) -> str:
    """How a sentence names a measure: ``against the rush``, ``on walls``, ``against coevolved ... Red``."""
    prefix, name = measure.split(":", 1)
    if prefix + ":" == SCRIPTED:
        return f"against the {name}" if name == "rush" else f"against {name}"
    if prefix + ":" == TRANSFER:
        return f"on {name}"
    return f"against {name} Red"


def sentence(treated: str, baseline: str, comparison: dict[str, Any], means: dict[str, dict[str, Any]]) -> str:
    """One plain sentence on every measure of ``comparison`` (``stats.cross_seed``'s, ``treated`` against
    ``baseline``; ``means`` the two groups' summaries): per measure the verb
    (:func:`experiments.analysis.sections.comparison_verb` of the difference's bootstrap CI), the difference of
    held-out F_base with its CI, p and A12 (the baseline named in the first clause, ``it`` after)."""
    parts = []
    for i, (m, c) in enumerate(comparison["measures"].items()):
        lo, hi = c["difference_ci95"]
        verb = comparison_verb(lo, hi)
        if i:
            verb = verb.replace(" from", " from it").replace(" to", " to it") if verb != "beats" else "beats it"
        parts.append(
            f"{verb}{'' if i else ' ' + baseline} {measure_phrase(m)} by {c['difference']:+.2f} [{lo:+.2f}, "
            f"{hi:+.2f}] ({means[treated][m]['mean']:.2f} vs {means[baseline][m]['mean']:.2f}, p = {c['p']:.3g}, "
            f"A12 {c['A12']:.2f})"
        )
    n = next(iter(comparison["measures"].values()))["n"] if comparison["measures"] else [0, 0]
    return (
        f"On fresh episodes, {treated} Blue (held-out F_base, {n[0]} vs {n[1]} seeds, difference of means "
        f"[bootstrap 95% CI]) " + "; ".join(parts) + "."
    )


def sentences(study: dict[str, Any]) -> list[str]:
    """:func:`sentence` of every comparison of ``study`` (:func:`comparisons`), coevolved against rush-trained
    first."""
    out = []
    for key in ("coevolved_vs_rush", "within_coevolved", "within_rush"):
        groups = study[key]["groups"]
        out += [sentence(name, c["baseline"], c, groups) for name, c in study[key]["comparisons"].items()]
    return out
