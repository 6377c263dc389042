"""Aggregates across settings that a reader can trust, after Agarwal et al. 2021 ("Deep Reinforcement Learning at
the Edge of the Statistical Precipice"): the interquartile mean (IQM) of normalised scores, the probability of
improvement of one arm over another, and stratified bootstrap confidence intervals for both.

Scores are given per setting (a "task" in the paper): ``{setting: [score of run 1, score of run 2, ...]}``, one
score per run (here a run's held-out mean F_base, normalised per setting by the caller). The stratified bootstrap
resamples runs with replacement within each setting independently, so every setting keeps its number of runs; the
interval is the percentile interval of the resampled statistic. These are the estimators of the ``rliable`` package
(``metrics.aggregate_iqm``, ``metrics.probability_of_improvement``, ``StratifiedBootstrap``), written out here
because ``rliable`` 1.2.0 does not import beside current pandas (its ``arch`` 7.2 dependency fails at import under
pandas 3.1), and it would bring arch, pandas and statsmodels for three estimators; the tests check them on cases
worked by hand.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

Scores = Mapping[str, Sequence[float]]


def iqm(values: Sequence[float] | np.ndarray) -> float:
    """The interquartile mean: the mean of the middle half of ``values`` after dropping the lowest and the highest
    quarter (``scipy.stats.trim_mean(values, 0.25)``: with n values, ``int(0.25 n)`` are cut at each end)."""
    x = np.sort(np.asarray(values, dtype=np.float64).ravel())
    if x.size == 0:
        raise ValueError("the IQM of no values is undefined")
    cut = int(0.25 * x.size)
    return float(x[cut : x.size - cut].mean())


def aggregate_iqm(scores: Scores) -> float:
    """The IQM of every run's score over all settings pooled (``rliable.metrics.aggregate_iqm``)."""
    _check(scores)
    return iqm(np.concatenate([np.asarray(v, dtype=np.float64) for v in scores.values()]))


def probability_of_improvement(x: Scores, y: Scores) -> float:
    """P(X > Y): the probability that a run of arm X scores above a run of arm Y on a setting chosen uniformly,
    ties counting one half: the mean over settings of ``mean_ij [x_i > y_j] + 0.5 [x_i == y_j]`` (the normalised
    Mann-Whitney U statistic; ``rliable.metrics.probability_of_improvement``). Both arms need the same settings."""
    _check(x)
    _check(y)
    if set(x) != set(y):
        raise ValueError(f"the arms were scored on different settings: {sorted(x)} vs {sorted(y)}")
    per_setting = []
    for setting in x:
        a = np.asarray(x[setting], dtype=np.float64)[:, None]
        b = np.asarray(y[setting], dtype=np.float64)[None, :]
        per_setting.append(float(np.mean((a > b) + 0.5 * (a == b))))
    return float(np.mean(per_setting))


def stratified_bootstrap_ci(
    statistic: Callable[..., float], *arms: Scores, reps: int = 2000, seed: int = 0, level: float = 0.95
) -> tuple[float, float, float]:
    """(point estimate, low, high): ``statistic(*arms)`` and its percentile interval at ``level`` over ``reps``
    stratified bootstrap resamples, each arm's runs resampled with replacement within every setting, independently
    for every arm (as ``rliable.library.get_interval_estimates`` with ``StratifiedBootstrap``). Deterministic for a
    given ``seed``."""
    if reps < 1 or not 0 < level < 1:
        raise ValueError(f"need reps >= 1 and 0 < level < 1, got {reps} and {level}")
    for arm in arms:
        _check(arm)
    rng = np.random.default_rng(seed)
    point = statistic(*arms)
    samples = np.empty(reps)
    arrays = [{k: np.asarray(v, dtype=np.float64) for k, v in arm.items()} for arm in arms]
    for r in range(reps):
        resampled = [{k: v[rng.integers(0, v.size, v.size)] for k, v in arm.items()} for arm in arrays]
        samples[r] = statistic(*resampled)
    low, high = np.percentile(samples, [50 * (1 - level), 50 * (1 + level)])
    return float(point), float(low), float(high)


def normalise(scores: Scores, low: Mapping[str, float], high: Mapping[str, float]) -> dict[str, list[float]]:
    """Scores mapped per setting onto [0, 1] by ``(score - low[s]) / (high[s] - low[s])`` (a reference range per
    setting, e.g. the worst and the best held-out mean any arm reaches there), so that settings with different
    F_base scales weigh alike in an aggregate."""
    out = {}
    for setting, values in scores.items():
        span = high[setting] - low[setting]
        if not span > 0:
            raise ValueError(
                f"setting {setting!r}: the reference range must be positive, got {low[setting]} .. {high[setting]}"
            )
        out[setting] = [(v - low[setting]) / span for v in values]
    return out


def _check(scores: Scores) -> None:
    if not scores or any(len(v) == 0 for v in scores.values()):
        raise ValueError("every arm needs at least one setting with at least one run")
