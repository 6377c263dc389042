"""The library the commands share: run groups, held-out scores, statistics, estimators, report sections, figures."""
