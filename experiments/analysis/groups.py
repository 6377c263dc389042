"""The runs a report covers: each run directory loaded (:class:`Run`), the runs grouped by configuration under
readable names, what each group is compared with (its GP-only baseline; a Lamarckian group also its Baldwinian
twin), and the measures a run is compared on.

Runs are grouped by configuration (everything but the seed and the backend). A group is compared with the GP-only
group (lambda 0, gate off) of the same protocol, scenario, opponent and env settings (:func:`find_baseline`).
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bt_gp.config import Config
from bt_gp.gate import GateConfig
from bt_gp.runs import rundir
from bt_gp.runs.dirlock import holder_of

from . import stats
from .behaviour import FOCUS_WINDOW, METRICS

TRAINING_MEASURES = {
    "peak": "peak best fitness (paper: +20.2%)",
    "final": "final best fitness (paper: +23.1%)",
    "mean": "mean best fitness (paper: +17.8%)",
    "final_best_f_base": "F_base of the final best, as logged",
}
HELDOUT_MEASURES = {
    "f_base_mean": "held-out F_base of the final best",
    "fitness_mean": "held-out F of the final best",
    "win_rate": "held-out win rate of the final best",
}
BEHAVIOUR_MEASURES = dict(
    zip(
        METRICS,
        (
            "Heavy in front (share of cycles)",
            "Ranged behind the Heavy (cells)",
            "waiting (share of unit-cycles)",
            "order switches per 100 unit-cycles",
            "melee units in front of every Ranged (share of unit-cycles)",
            f"attacks on a target another unit attacked within {FOCUS_WINDOW} cycles (share)",
            "Blue units' mean distance to their centroid (cells)",
        ),
        strict=True,
    )
)
TRANSFER = "transfer:"  # a transfer measure is TRANSFER + setting name: the held-out F_base there


@dataclass
class Run:
    """One run directory: its config, log rows and ``best.json`` (empty if absent), the Table 4 measures of its
    log (``stats.table4``), and what the report measures of its final best: ``heldout`` (``heldout.json``'s
    entry), ``behaviour`` (the behaviour metrics) and ``transfer`` (per setting)."""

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
            return self.transfer[measure[len(TRANSFER) :]]["f_base_mean"]
        return self.metrics[measure]


def load_runs(paths: Iterable[str | Path]) -> list[Run]:
    """Every run directory at or below ``paths`` (``bt_gp.runs.rundir.find``) with at least one logged generation;
    :class:`bt_gp.runs.rundir.RunDirError` for a path that is not a folder, a broken run directory, or one that a live
    process is still writing (its numbers would not be final)."""
    runs = []
    for d in rundir.find(paths):
        holder = holder_of(d)
        if holder is not None:
            raise rundir.RunDirError(f"{d} is being written by {holder}; report it once that run has ended")
        rows = rundir.read_rows(d)
        if not rows:
            continue
        best = rundir.read_best(d) if (d / rundir.BEST).exists() else {}
        runs.append(Run(d, rundir.read_config(d), rows, best, stats.table4(rows)))
    return runs


def is_gp_only(config: Config) -> bool:
    return not config.rl.enabled and config.lam == 0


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
        if config.rl.kind != "tabular":
            extras.append(f"{config.rl.kind} gate")
        if config.rl.oracle_veto:
            extras.append("oracle vetoing " + " / ".join(v or "nothing" for v in config.rl.oracle_veto))
        network = ("inputs", "hidden", "layers", "lr", "optimizer", "replay", "batch", "target_period")
        learning = ("alpha", "gamma", "epsilon", "theta_factor")
        extras += [
            f"{k} {getattr(config.rl, k):g}" if k in learning else f"{k} {getattr(config.rl, k)}"
            for k in ("credit", "gate_conditions", "fallback", "threshold", *learning)
            + (network if config.rl.learned else ())
            if getattr(config.rl, k) != getattr(defaults, k)
        ]
    if config.total_reward != "sum":
        extras.append(f"reward {config.total_reward}")
    e = config.env
    if e.scenarios:
        extras.append(" or ".join(Path(s).stem for s in e.scenarios))
    elif e.scenario != "default":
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


def group_runs(runs: list[Run]) -> dict[str, list[Run]]:
    """Runs by configuration (:func:`group_key`), each group under a unique readable name (:func:`label`)."""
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


def baseline_key(config: Config) -> str:
    """What a configuration is compared against: the same run with the gate off and lambda 0 (the GP-only arm
    of the same protocol, scenario, opponent and env settings); gate and reward settings do not matter then."""
    return group_key(config.replace(lam=0.0, total_reward="sum", rl=GateConfig(enabled=False)))


def find_baseline(name: str, groups: Mapping[str, Sequence[Any]]) -> str | None:
    """The GP-only group to compare group ``name`` with (:func:`baseline_key`), or None; ``groups`` maps names to
    runs, anything with a ``config`` (:class:`Run`)."""
    want = baseline_key(groups[name][0].config)
    return next(
        (
            g
            for g, rs in groups.items()
            if g != name and is_gp_only(rs[0].config) and baseline_key(rs[0].config) == want
        ),
        None,
    )


def baldwinian_twin(name: str, groups: dict[str, list[Run]]) -> str | None:
    """For a Lamarckian group (``rl.inherit_q``): the group of the same config with the default (Baldwinian)
    inheritance, or None (also for any other group)."""
    config = groups[name][0].config
    if not config.rl.inherit_q:
        return None
    want = group_key(config.replace(rl=dataclasses.replace(config.rl, inherit_q=False)))
    return next((g for g, rs in groups.items() if group_key(rs[0].config) == want), None)


def cross_seed(
    groups: dict[str, list[Run]],
    measures: dict[str, str],
    against: Callable[[str, dict[str, list[Run]]], str | None] = find_baseline,
) -> dict[str, Any]:
    """:func:`experiments.analysis.stats.cross_seed` of ``groups`` on ``measures`` (:meth:`Run.value`), every group
    compared with the group ``against`` names (default its GP-only baseline, :func:`find_baseline`)."""
    values = {name: {k: [r.value(k) for r in runs] for k in measures} for name, runs in groups.items()}
    seeds = {name: [r.config.seed for r in runs] for name, runs in groups.items()}
    return stats.cross_seed(values, seeds, {name: against(name, groups) for name in groups})


def transfer_families(groups: dict[str, list[Run]]) -> dict[tuple[str, ...], dict[str, list[Run]]]:
    """The groups with transfer scores, by the transfer settings they were scored on (groups that share them are
    compared in one table), in order of first appearance."""
    families: dict[tuple[str, ...], dict[str, list[Run]]] = {}
    for name, rs in groups.items():
        families.setdefault(tuple(rs[0].transfer), {})[name] = rs
    return {settings: family for settings, family in families.items() if settings}


def transfer_measures(settings: tuple[str, ...]) -> dict[str, str]:
    """A transfer family's measures: the held-out F_base on its own setting and on each of ``settings``."""
    return {"f_base_mean": "own setting", **{TRANSFER + s: s for s in settings}}
