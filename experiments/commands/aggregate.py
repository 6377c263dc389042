"""``python -m experiments aggregate``: arms compared across training settings, from the held-out scores of
recorded campaigns, with the estimators of :mod:`experiments.analysis.estimators` (Agarwal et al. 2021).

    python -m experiments aggregate --setting NAME=DIR[,DIR...] [--setting ...] [--arms A,B,...]
        [--baseline gp_only] [--reps 2000] [--seed 0] --out OUT

Each ``DIR`` is a campaign folder whose report has been written (its ``heldout.json``: one entry per run, the
run's final best re-played on fresh episodes); several folders of one setting pool their arms (an arm may be in
only one of them). A run's arm is its folder name without the ``_sSEED`` suffix
(``gate_s3`` is a run of arm ``gate``), as every campaign names its runs. A run's score is its held-out mean
F_base, normalised on its setting by the range F_base can take there: with ``H`` the hit points both teams start
with, F_base lies in ``[-H, H]`` (from Blue wiped out with Red unharmed to Red wiped out with Blue unharmed; the
damage terms count hp actually removed), and the normalised score is ``(F_base + H) / (2 H)`` in ``[0, 1]``. The
range is fixed by the scenario, not by the runs, so adding an arm never moves another arm's scores.

Written to ``OUT`` (atomically, under the folder's lock): ``aggregate.json`` (per setting: its folder, ``H`` and
every arm's scores; per arm: the IQM of the normalised scores and the probability of improvement over the
baseline, each with its stratified bootstrap 95% interval, and per setting P(arm > baseline)) and ``aggregate.md``,
the same as tables with the sentence a reader needs.
"""

from __future__ import annotations

import argparse
import json
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from bt_gp.config import ConfigError
from bt_gp.runs import rundir
from bt_gp.runs.dirlock import DirLock

from .. import cli
from ..analysis.estimators import aggregate_iqm, normalise, probability_of_improvement, stratified_bootstrap_ci
from ..analysis.sections import comparison_verb

HELDOUT = "heldout.json"
_SEED_SUFFIX = re.compile(r"_s\d+$")


def arm_of(run: str) -> str:
    """The arm of a run folder name: ``gate_s3`` -> ``gate``; a name without a seed suffix is its own arm."""
    return _SEED_SUFFIX.sub("", run)


def setting_arg(text: str) -> tuple[str, list[Path]]:
    """``NAME=DIR[,DIR...]`` of ``--setting``."""
    name, sep, folders = text.partition("=")
    paths = [Path(f.strip()) for f in folders.split(",") if f.strip()]
    if not sep or not name.strip() or not paths:
        raise argparse.ArgumentTypeError(
            f"expected NAME=DIR[,DIR...] (e.g. heavies_near=runs/heavies_near), got {text!r}"
        )
    return name.strip(), paths


def hp_range(run_dir: Path) -> int:
    """``H``, the hit points both teams start with in the run's episodes (the scenario's units with the run's
    unit-type table): F_base lies in ``[-H, H]``."""
    spec = rundir.read_config(run_dir).env.spec()
    scenario = spec.scenario.with_utt(spec.utt) if spec.utt else spec.scenario
    return sum(hp for u, hp in zip(scenario.units, scenario.unit_hp(), strict=True) if u.player in (0, 1))


def read_setting(name: str, folders: Sequence[Path]) -> dict[str, Any]:
    """One setting: ``{"dir", "hp_range", "f_base": {arm: [held-out mean F_base per run, by seed]}}`` from the
    ``heldout.json`` of each of ``folders`` (campaigns run on that setting; ``dir`` names them, comma-separated);
    :class:`ConfigError` if a report is missing, an arm is in two of the folders, or the runs disagree on ``H``."""
    f_base: dict[str, list[float]] = {}
    found_in: dict[str, Path] = {}
    ranges: set[int] = set()
    for folder in folders:
        path = folder / HELDOUT
        if not path.is_file():
            raise ConfigError(
                f"setting {name}: {path} does not exist; write the report first (python -m experiments report {folder})"
            )
        try:
            entries = json.loads(path.read_text())
            runs = sorted((entry["seed"], entry["run"], float(entry["f_base_mean"])) for entry in entries)
        except (json.JSONDecodeError, KeyError, TypeError, ValueError) as e:
            raise ConfigError(f"setting {name}: {path} is not a report's heldout.json ({e})") from None
        ranges |= {hp_range(folder / run) for _, run, _ in runs}
        for arm in sorted({arm_of(run) for _, run, _ in runs}):
            if arm in found_in:
                raise ConfigError(f"setting {name}: arm {arm} is in both {found_in[arm]} and {folder}")
            found_in[arm] = folder
        for _, run, value in runs:
            f_base.setdefault(arm_of(run), []).append(value)
    if len(ranges) != 1:
        raise ConfigError(f"setting {name}: the runs start with different hit points {sorted(ranges)}")
    return {"dir": ",".join(map(str, folders)), "hp_range": ranges.pop(), "f_base": f_base}


def normalised(settings: Mapping[str, Mapping[str, Any]], arm: str) -> dict[str, list[float]]:
    """The arm's runs on every setting as ``(F_base + H) / (2 H)``."""
    h = {name: s["hp_range"] for name, s in settings.items()}
    return normalise({name: s["f_base"][arm] for name, s in settings.items()}, {n: -v for n, v in h.items()}, h)


def aggregate(
    settings: Mapping[str, Mapping[str, Any]], arms: list[str], baseline: str, reps: int, seed: int
) -> dict[str, Any]:
    """``aggregate.json``'s object: every arm's IQM and, for every arm but ``baseline``, P(arm > baseline)
    overall (with stratified bootstrap intervals) and per setting."""
    for name, setting in settings.items():
        missing = [a for a in [*arms, baseline] if a not in setting["f_base"]]
        if missing:
            raise ConfigError(
                f"setting {name}: no runs of arm(s) {', '.join(missing)} in {setting['dir']} "
                f"(its arms: {', '.join(sorted(setting['f_base']))})"
            )
    scores = {arm: normalised(settings, arm) for arm in dict.fromkeys([*arms, baseline])}
    out: dict[str, Any] = {
        "settings": {name: dict(s) for name, s in settings.items()},
        "baseline": baseline,
        "bootstrap": {"reps": reps, "seed": seed, "level": 0.95},
        "arms": {},
    }
    for arm, arm_scores in scores.items():
        row: dict[str, Any] = {"iqm": stratified_bootstrap_ci(aggregate_iqm, arm_scores, reps=reps, seed=seed)}
        if arm != baseline:
            row["p_improvement"] = stratified_bootstrap_ci(
                probability_of_improvement, arm_scores, scores[baseline], reps=reps, seed=seed
            )
            row["p_improvement_per_setting"] = {
                name: probability_of_improvement({name: arm_scores[name]}, {name: scores[baseline][name]})
                for name in settings
            }
        out["arms"][arm] = row
    return out


def _ci(triple: list[float] | tuple[float, float, float], digits: int = 2) -> str:
    point, low, high = triple
    return f"{point:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def markdown(result: Mapping[str, Any]) -> str:
    """``aggregate.md``: the settings, the arms' IQM and probability of improvement, and the plain sentence."""
    settings, baseline = result["settings"], result["baseline"]
    names = list(settings)
    described = ", ".join(f"{n} (`{s['dir']}`, H = {s['hp_range']})" for n, s in settings.items())
    lines = [
        "# Arms across settings",
        "",
        (
            f"Settings: {described}. Scores: held-out mean F_base per run, normalised per setting to "
            f"(F_base + H) / (2 H). Intervals: 95%, stratified bootstrap ({result['bootstrap']['reps']} resamples)."
        ),
        "",
        "| arm | runs | IQM (normalised) | P(arm > " + baseline + ") | " + " | ".join(f"P, {n}" for n in names) + " |",
        "|---|---|---|---|" + "---|" * len(names),
    ]
    for arm, row in result["arms"].items():
        runs = sum(len(s["f_base"][arm]) for s in settings.values())
        if arm == baseline:
            lines.append(
                f"| {arm} (baseline) | {runs} | {_ci(row['iqm'], 3)} | | " + " | ".join("" for _ in names) + " |"
            )
            continue
        per = row["p_improvement_per_setting"]
        lines.append(
            f"| {arm} | {runs} | {_ci(row['iqm'], 3)} | {_ci(row['p_improvement'])} | "
            + " | ".join(f"{per[n]:.2f}" for n in names)
            + " |"
        )
    lines += ["", "Mean held-out F_base per setting:", "", "| arm | " + " | ".join(names) + " |"]
    lines.append("|---|" + "---|" * len(names))
    for arm in result["arms"]:
        means = [sum(settings[n]["f_base"][arm]) / len(settings[n]["f_base"][arm]) for n in names]
        lines.append(f"| {arm} | " + " | ".join(f"{m:.2f}" for m in means) + " |")
    lines.append("")
    for arm, row in result["arms"].items():
        if arm == baseline:
            continue
        p, low, high = row["p_improvement"]
        verb = comparison_verb(low, high, 0.5)
        lines.append(
            f"On fresh episodes of these {len(names)} settings, {arm} {verb} {baseline}: a run of {arm} scores "
            f"above a run of {baseline} with probability {p:.2f} [{low:.2f}, {high:.2f}]."
        )
    return "\n".join(lines) + "\n"


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("aggregate", __doc__)
    ap.add_argument(
        "--setting",
        action="append",
        type=setting_arg,
        required=True,
        metavar="NAME=DIR[,DIR...]",
        help="a training setting and the campaign folders (with their reports) run on it; repeat per setting",
    )
    ap.add_argument("--arms", default="", help="comma-separated arms to compare (default: those in every setting)")
    ap.add_argument("--baseline", default="gp_only", help="the arm every other is compared with (default gp_only)")
    ap.add_argument("--reps", type=cli.positive_arg, default=2000, help="bootstrap resamples (default 2000)")
    ap.add_argument("--seed", type=cli.count_arg, default=0, help="bootstrap seed (default 0)")
    ap.add_argument("--out", required=True, help="folder for aggregate.json and aggregate.md")
    args = ap.parse_args(argv)
    names = [name for name, _ in args.setting]
    if len(set(names)) != len(names):
        return cli.fail(f"--setting: a setting is named twice ({', '.join(names)})")
    settings = {name: read_setting(name, folder) for name, folder in args.setting}
    if args.arms:
        arms = [a.strip() for a in args.arms.split(",") if a.strip()]
    else:
        common = set.intersection(*(set(s["f_base"]) for s in settings.values()))
        arms = sorted(common - {args.baseline})
    if not arms:
        return cli.fail("no arm to compare with the baseline (name them with --arms)")
    result = aggregate(settings, arms, args.baseline, args.reps, args.seed)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with DirLock(out, f"aggregate folder {out}"):
        rundir.write_all_atomic(
            out, {"aggregate.json": json.dumps(result, indent=1) + "\n", "aggregate.md": markdown(result)}
        )
    print(markdown(result), end="")
    return cli.EXIT_OK
