"""Statistics of evolution logs: the paper's Table 4 measures and the cross-seed comparisons it calls for.

All functions are pure and work on plain sequences and mappings; ``generations`` are the rows of
``generations.jsonl``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy import stats as sps


def slope(ys: Sequence[float], xs: Sequence[float] | None = None) -> float:
    """Least-squares slope of ``ys`` against ``xs`` (default 0, 1, 2, ...), in y units per x unit."""
    y = np.asarray(ys, dtype=float)
    x = np.arange(len(y), dtype=float) if xs is None else np.asarray(xs, dtype=float)
    if len(y) < 2:
        return float("nan")
    xc = x - x.mean()
    return float((xc * (y - y.mean())).sum() / (xc * xc).sum())


def rolling_std(ys: Sequence[float], window: int = 20) -> np.ndarray:
    """Population std of every full window of ``window`` consecutive values (length ``len(ys) - window + 1``)."""
    y = np.asarray(ys, dtype=float)
    if len(y) < window:
        return np.array([])
    windows = np.lib.stride_tricks.sliding_window_view(y, window)
    return windows.std(axis=1)


def pearson(a: Sequence[float], b: Sequence[float]) -> float:
    """Pearson correlation coefficient (nan when either series is constant)."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(x) < 2 or x.std() == 0 or y.std() == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def vargha_delaney_a12(a: Sequence[float], b: Sequence[float]) -> float:
    """P(X > Y) + 0.5 P(X = Y) for X from ``a`` and Y from ``b`` (0.5 = no effect; 0.71+ a large effect)."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    greater = (x[:, None] > y[None, :]).sum()
    equal = (x[:, None] == y[None, :]).sum()
    return float((greater + 0.5 * equal) / (len(x) * len(y)))


def mann_whitney(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """Two-sided Mann-Whitney U test of ``a`` vs ``b``: (U of ``a``, p-value) (scipy's exact/asymptotic choice)."""
    if len(a) == 0 or len(b) == 0:
        return float("nan"), float("nan")
    r = sps.mannwhitneyu(a, b, alternative="two-sided")
    return float(r.statistic), float(r.pvalue)


def mean_ci(values: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): Student-t confidence interval of the mean (low = high = mean for one value)."""
    v = np.asarray(values, dtype=float)
    m = float(v.mean())
    if len(v) < 2:
        return m, m, m
    half = float(sps.t.ppf(0.5 + level / 2, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))
    return m, m - half, m + half


def wilson(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """(low, high): the Wilson score interval of ``k`` successes in ``n`` trials, exact at the ends (0 for
    ``k = 0``, 1 for ``k = n``)."""
    if n < 1:
        raise ValueError(f"a Wilson interval needs n >= 1 trials, got {n}")
    if not 0 <= k <= n:
        raise ValueError(f"a Wilson interval needs 0 <= k <= n, got k = {k}, n = {n}")
    z = float(sps.norm.ppf(0.5 + level / 2))
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n)) / denom
    return (0.0 if k == 0 else centre - half), (1.0 if k == n else centre + half)


def _bootstrap_means(
    treated: Sequence[float], baseline: Sequence[float], n: int, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` bootstrap replicates of each group's mean (both groups resampled with replacement)."""
    t, b = np.asarray(treated, dtype=float), np.asarray(baseline, dtype=float)
    rng = np.random.default_rng(seed)
    return rng.choice(t, size=(n, len(t))).mean(axis=1), rng.choice(b, size=(n, len(b))).mean(axis=1)


def bootstrap_difference(
    treated: Sequence[float], baseline: Sequence[float], n: int = 10_000, level: float = 0.95, seed: int = 0
) -> tuple[float, float, float]:
    """(estimate, low, high) of ``mean(treated) - mean(baseline)``, in the values' own units, with a percentile
    bootstrap that resamples both groups (``seed`` fixes the resampling). Defined for any baseline."""
    if len(treated) == 0 or len(baseline) == 0:
        return float("nan"), float("nan"), float("nan")
    est = float(np.mean(treated) - np.mean(baseline))
    ts, bs = _bootstrap_means(treated, baseline, n, seed)
    lo, hi = np.quantile(ts - bs, [(1 - level) / 2, (1 + level) / 2])
    return est, float(lo), float(hi)


def bootstrap_relative_improvement(
    treated: Sequence[float], baseline: Sequence[float], n: int = 10_000, level: float = 0.95, seed: int = 0
) -> tuple[float, float, float]:
    """(estimate, low, high) of ``mean(treated) / mean(baseline) - 1`` with a percentile bootstrap that resamples
    both groups (``seed`` fixes the resampling). A ratio means something only against a clearly positive
    baseline: unless every bootstrap replicate of the baseline mean is > 0 (so none is dropped), all three are nan
    (see :func:`bootstrap_difference`, which is always defined)."""
    if len(treated) == 0 or len(baseline) == 0:
        return float("nan"), float("nan"), float("nan")
    ts, bs = _bootstrap_means(treated, baseline, n, seed)
    if np.mean(baseline) <= 0 or bs.min() <= 0:
        return float("nan"), float("nan"), float("nan")
    est = float(np.mean(treated) / np.mean(baseline) - 1)
    lo, hi = np.quantile(ts / bs - 1, [(1 - level) / 2, (1 + level) / 2])
    return est, float(lo), float(hi)


def table4(generations: list[dict]) -> dict[str, float]:
    """The paper's Table 4 for one run, plus the Figure 3/4 figures.

    Over the best-fitness trajectory (one value per generation, generation 0 = the initial population included):
    peak, final, mean and std, peak generation (first), population-mean F_base at the peak generation, slope
    over generations 1-50, the mean rolling std (window 20); the correlation of AvgRL (population mean
    totalReward) with the best and with the mean fitness; the mean over generations of the population mean
    fitness and of its per-generation std; the combat score F_base of the best individual at the last and at
    the peak generation (so composite-fitness gains can be told apart from reward inflation).
    """
    best = [g["best_fitness"] for g in generations]
    gens = [g["gen"] for g in generations]
    peak_i = int(np.argmax(best))
    early = [(g["gen"], g["best_fitness"]) for g in generations if 1 <= g["gen"] <= 50]
    avg_rl = [g["mean_total_reward"] for g in generations]
    mean_fit = [g["mean_fitness"] for g in generations]
    rs = rolling_std(best, 20)
    return {
        "peak": best[peak_i],
        "final": best[-1],
        "mean": float(np.mean(best)),
        "std": float(np.std(best)),
        "peak_gen": gens[peak_i],
        "f_base_at_peak": generations[peak_i]["mean_f_base"],
        "slope_1_50": slope([y for _, y in early], [x for x, _ in early]) if len(early) >= 2 else float("nan"),
        "rolling_std_20": float(rs.mean()) if len(rs) else float("nan"),
        "corr_rl_best": pearson(avg_rl, best),
        "corr_rl_mean": pearson(avg_rl, mean_fit),
        "mean_population_fitness": float(np.mean(mean_fit)),
        "mean_population_std": float(np.mean([g["std_fitness"] for g in generations])),
        "final_best_f_base": generations[-1]["best_f_base"],
        "peak_best_f_base": generations[peak_i]["best_f_base"],
        "generations": gens[-1],
    }


def summary(values: Sequence[float]) -> dict[str, Any]:
    """``{"mean", "ci95": [low, high], "values"}`` (:func:`mean_ci`)."""
    m, lo, hi = mean_ci(values)
    return {"mean": m, "ci95": [lo, hi], "values": list(values)}


def comparison(treated: Sequence[float], baseline: Sequence[float]) -> dict[str, Any]:
    """``treated`` against ``baseline``: Mann-Whitney ``U`` and ``p``, ``A12``, the ``difference`` of means and
    the ``relative_change`` with their bootstrap 95% CIs (``*_ci95``), and ``n`` (both sizes)."""
    u, p = mann_whitney(treated, baseline)
    diff, dlo, dhi = bootstrap_difference(treated, baseline)
    rel, lo, hi = bootstrap_relative_improvement(treated, baseline)
    return {
        "U": u,
        "p": p,
        "A12": vargha_delaney_a12(treated, baseline),
        "difference": diff,
        "difference_ci95": [dlo, dhi],
        "relative_change": rel,
        "relative_change_ci95": [lo, hi],
        "n": [len(treated), len(baseline)],
    }


def cross_seed(
    values: Mapping[str, Mapping[str, Sequence[float]]],
    seeds: Mapping[str, Sequence[int]],
    baselines: Mapping[str, str | None],
) -> dict[str, Any]:
    """Statistics over seeds of groups of runs: ``values[group][measure]`` holds one value per seed (seeds
    ``seeds[group]``). ``groups``: per group its ``seeds`` and per measure its :func:`summary`; ``comparisons``:
    every group whose ``baselines[group]`` is not None, against that group, per measure (:func:`comparison`)."""
    out: dict[str, Any] = {"groups": {}, "comparisons": {}}
    for name, by_measure in values.items():
        out["groups"][name] = {"seeds": list(seeds[name]), **{k: summary(v) for k, v in by_measure.items()}}
    for name, by_measure in values.items():
        base = baselines.get(name)
        if base is not None:
            out["comparisons"][name] = {
                "baseline": base,
                "measures": {k: comparison(v, values[base][k]) for k, v in by_measure.items()},
            }
    return out


def direction(c: Mapping[str, Any]) -> str | None:
    """``"raises"`` / ``"lowers"`` when the bootstrap CI of a :func:`comparison`'s difference excludes 0 with at
    least two seeds on each side (one seed says nothing about seed-to-seed variation), else None."""
    lo, hi = c["difference_ci95"]
    if min(c["n"]) < 2:
        return None
    return "raises" if lo > 0 else "lowers" if hi < 0 else None
