"""The report's figures: Figures 2 (best fitness), 3 (mean fitness), 4 (AvgRL and lambda AvgRL) of the paper and
Figure 5 (held-out F_base per generation), as PNG bytes, one curve (or pair of curves) per group of runs: the mean
over its seeds with a 95% band."""

from __future__ import annotations

import io
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .groups import Run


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


def _best(ax: Any, group: str, runs: list[Run], colour: str) -> None:
    gens, v = _curves(runs, "best_fitness")
    m, lo, hi = _band(v)
    ax.plot(gens, m, color=colour, label=f"{group}, training ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
    if len(runs) > 1:
        ax.fill_between(gens, lo, hi, color=colour, alpha=0.2)
    _heldout_curve(ax, group, runs, colour, "fitness_mean")


def _heldout_curve(ax: Any, group: str, runs: list[Run], colour: str, key: str) -> None:
    if not all(r.heldout.get("curve") for r in runs):
        return
    n = min(len(r.heldout["curve"]) for r in runs)
    gens = [p["gen"] for p in runs[0].heldout["curve"][:n]]
    m, lo, hi = _band(np.array([[p[key] for p in r.heldout["curve"][:n]] for r in runs], dtype=float))
    ax.plot(gens, m, color=colour, linestyle="--", marker="o", markersize=3, label=f"{group}, held-out")
    if len(runs) > 1:
        ax.fill_between(gens, lo, hi, color=colour, alpha=0.1)


def _heldout_f_base(ax: Any, group: str, runs: list[Run], colour: str) -> None:
    _heldout_curve(ax, group, runs, colour, "f_base_mean")


def _mean(ax: Any, group: str, runs: list[Run], colour: str) -> None:
    gens, v = _curves(runs, "mean_fitness")
    sd = _curves(runs, "std_fitness")[1].mean(axis=0)
    m, lo, hi = _band(v)
    ax.plot(gens, m, color=colour, label=group)
    ax.fill_between(gens, m - sd, m + sd, color=colour, alpha=0.12)
    if len(runs) > 1:
        ax.fill_between(gens, lo, hi, color=colour, alpha=0.3)


def _rl(ax: Any, group: str, runs: list[Run], colour: str) -> None:
    if not runs[0].config.rl.enabled:
        return
    gens, v = _curves(runs, "mean_total_reward")
    m, lo, hi = _band(v)
    ax.plot(gens, m, color=colour, label=f"AvgRL, {group}")
    ax.plot(gens, runs[0].config.lam * m, color=colour, linestyle="--", label=f"lambda*AvgRL, {group}")
    if len(runs) > 1:
        ax.fill_between(gens, lo, hi, color=colour, alpha=0.2)


_DRAW: dict[str, tuple[str, str, Callable[[Any, str, list[Run], str], None]]] = {
    "fig2_best.png": (
        "Figure 2: best fitness per generation (dashed: re-scored on fresh episodes)",
        "best fitness",
        _best,
    ),
    "fig5_heldout_f_base.png": (
        "Figure 5: held-out F_base of each generation's best",
        "held-out F_base",
        _heldout_f_base,
    ),
    "fig3_mean.png": (
        "Figure 3: mean fitness, +-1 std (light) and 95% band over seeds (dark)",
        "mean population fitness",
        _mean,
    ),
    "fig4_rl.png": ("Figure 4: AvgRL and lambda*AvgRL", "population mean totalReward", _rl),
}
FIGURES = tuple(_DRAW)
"""The figures' file names, in the order the report shows them."""


def figures(groups: dict[str, list[Run]]) -> dict[str, bytes]:
    """Every figure of :data:`FIGURES` as PNG bytes, by file name (Figures 2 and 5 need the runs' ``heldout``
    curves; without them they show the training curves only, or nothing)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    out = {}
    for name, (title, ylabel, draw) in _DRAW.items():
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for i, (group, runs) in enumerate(groups.items()):
            draw(ax, group, runs, colours[i % len(colours)])
        ax.set(xlabel="generation", ylabel=ylabel, title=title)
        if ax.lines:
            ax.legend()
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
        plt.close(fig)
        out[name] = buf.getvalue()
    return out
