"""The cross-setting aggregates (IQM, probability of improvement, stratified bootstrap) on cases worked by hand."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.analysis.estimators import (
    aggregate_iqm,
    iqm,
    normalise,
    probability_of_improvement,
    stratified_bootstrap_ci,
)


def test_iqm_drops_a_quarter_at_each_end():
    assert iqm([1, 2, 3, 4, 5, 6, 7, 8]) == 4.5  # cut 2 each end: mean(3, 4, 5, 6)
    assert iqm([8, 1, 7, 2, 6, 3, 5, 4, 100]) == pytest.approx((3 + 4 + 5 + 6 + 7) / 5)  # 9 values: cut 2 each end
    assert iqm([1, 2, 3]) == 2.0  # int(0.75) = 0: nothing cut
    assert aggregate_iqm({"a": [1, 2, 3, 4], "b": [5, 6, 7, 8]}) == 4.5  # pooled over settings
    with pytest.raises(ValueError, match="no values"):
        iqm([])


def test_probability_of_improvement_counts_ties_as_half_and_averages_settings():
    # setting a: x=[1, 3] vs y=[2, 2]: pairs (1,2) 0, (1,2) 0, (3,2) 1, (3,2) 1 -> 0.5
    # setting b: x=[5] vs y=[5, 4]: pairs (5,5) 0.5, (5,4) 1 -> 0.75
    x, y = {"a": [1, 3], "b": [5]}, {"a": [2, 2], "b": [5, 4]}
    assert probability_of_improvement(x, y) == pytest.approx((0.5 + 0.75) / 2)
    assert probability_of_improvement(y, x) == pytest.approx(1 - (0.5 + 0.75) / 2)  # P(X>Y) + P(Y>X) = 1
    assert probability_of_improvement({"a": [2.0]}, {"a": [2.0]}) == 0.5
    with pytest.raises(ValueError, match="different settings"):
        probability_of_improvement({"a": [1]}, {"b": [1]})


def test_the_stratified_bootstrap_keeps_each_settings_runs_and_is_deterministic():
    rng = np.random.default_rng(1)
    x = {"a": rng.normal(0, 1, 10).tolist(), "b": rng.normal(5, 1, 10).tolist()}
    point, low, high = stratified_bootstrap_ci(aggregate_iqm, x, reps=500, seed=3)
    assert low <= point <= high and (point, low, high) == stratified_bootstrap_ci(aggregate_iqm, x, reps=500, seed=3)
    seen = []

    def spy(arm):
        seen.append({k: len(v) for k, v in arm.items()})
        return 0.0

    stratified_bootstrap_ci(spy, x, reps=20)
    assert all(s == {"a": 10, "b": 10} for s in seen)  # runs resampled within each setting, none moved across
    assert stratified_bootstrap_ci(aggregate_iqm, {"a": [2.0] * 5}, reps=50) == (2.0, 2.0, 2.0)
    # the bootstrap distribution of a mean is about normal with the sample's sd / sqrt(n): width 2 * 1.96 of that
    _, lo, hi = stratified_bootstrap_ci(lambda arm: float(np.mean(arm["a"])), {"a": x["a"]}, reps=4000)
    expected = 2 * 1.96 * np.std(x["a"]) / np.sqrt(10)
    assert 0.8 * expected < hi - lo < 1.2 * expected


def test_probability_of_improvement_interval_over_two_arms():
    x, y = {"a": [3.0, 4.0, 5.0]}, {"a": [0.0, 1.0, 2.0]}
    assert stratified_bootstrap_ci(probability_of_improvement, x, y, reps=200) == (1.0, 1.0, 1.0)


def test_normalise_maps_each_setting_on_its_reference_range():
    assert normalise({"a": [0, 5, 10], "b": [-2]}, {"a": 0, "b": -4}, {"a": 10, "b": 0}) == {
        "a": [0.0, 0.5, 1.0],
        "b": [0.5],
    }
    with pytest.raises(ValueError, match="reference range must be positive"):
        normalise({"a": [1]}, {"a": 1}, {"a": 1})
