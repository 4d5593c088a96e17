"""Table 1's figures: one study's bars, and the regimes' beside the paper's, each bar an IQM over
runs with its 95 % interval; a study's performance profiles (metrics/intervals.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from sfdpo_sumo.metrics import intervals

SHOWN = (
    ("success_rate", "success rate"),
    ("persona_disparity", "persona disparity (travel-time index)"),
    ("collisions", "collisions per episode"),
)


def _bars(rows: pd.DataFrame, metric: str) -> tuple[np.ndarray, np.ndarray]:
    """The rows' IQMs and their intervals as error bars (NaN where a row lacks the measure)."""
    iqm = rows.get(f"{metric}_iqm", pd.Series(np.nan, index=rows.index)).to_numpy(dtype=float)
    low = rows.get(f"{metric}_low", pd.Series(np.nan, index=rows.index)).to_numpy(dtype=float)
    high = rows.get(f"{metric}_high", pd.Series(np.nan, index=rows.index)).to_numpy(dtype=float)
    return iqm, np.nan_to_num(np.vstack([iqm - low, high - iqm]))


def table_figure(table: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 3, figsize=(14, 4))
    for axis, (metric, title) in zip(axes, SHOWN):
        iqm, error = _bars(table, metric)
        axis.bar(table["method"], iqm, yerr=error, capsize=4, alpha=0.85)
        axis.set_title(title, fontsize=10)
        axis.tick_params(axis="x", labelrotation=30, labelsize=8)
        axis.grid(axis="y", alpha=0.3)
    figure.suptitle("held-out evaluation: IQM over training runs, 95 % interval", fontsize=11)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def regimes_figure(table: pd.DataFrame, scenarios: list, methods: list, paper: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    width = 0.8 / (len(scenarios) + 1)
    where = np.arange(len(methods))
    for axis, (metric, title) in zip(axes, SHOWN):
        for k, scenario in enumerate(scenarios):
            rows = table[table["scenario"] == scenario].set_index("method").reindex(methods)
            iqm, error = _bars(rows, metric)
            axis.bar(where + k * width, iqm, width, yerr=error, capsize=3, label=scenario, alpha=0.85)
        # The paper's disparity is its fairness figure, 1.00 for SFDPO: beside the persona disparity.
        key = "disparity_ratio" if metric == "persona_disparity" else metric
        reported = [paper.get(m, {}).get(key, np.nan) for m in methods]
        axis.bar(where + len(scenarios) * width, reported, width, label="paper (crossing)", color="0.6")
        axis.set_xticks(where + width * len(scenarios) / 2, methods, rotation=30, fontsize=8)
        axis.set_title(title, fontsize=10)
        axis.grid(axis="y", alpha=0.3)
    axes[0].set_ylim(0.4, 1.02)
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="upper right", ncol=len(labels), fontsize=8)
    figure.suptitle("Table 1 in every regime: IQM over training runs, 95 % interval", fontsize=11, x=0.3)
    figure.tight_layout(rect=(0, 0, 1, 0.94))
    figure.savefig(path, dpi=110)
    plt.close(figure)


# The profiles' measures: column, axis label, whether higher is better.
PROFILED = (
    ("success_rate", "success rate", True),
    ("collisions", "collisions per episode", False),
)


def profiles_figure(scores: dict[str, pd.DataFrame], path: Path) -> None:
    """Performance profiles (rliable's score distributions): for each row, the fraction of its runs
    whose score is better than each threshold (above it for success, below it for collisions), with a
    95 % bootstrap band over runs; SUMO's driver's score as a dashed line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = {name: frame for name, frame in scores.items() if name != "sumo"}
    colours = plt.get_cmap("tab10")
    figure, axes = plt.subplots(1, len(PROFILED), figsize=(13, 4.2))
    for axis, (metric, label, higher) in zip(axes, PROFILED):
        runs = {name: frame[metric].to_numpy(dtype=float) for name, frame in rows.items() if metric in frame}
        runs = {name: values for name, values in runs.items() if values.size and np.isfinite(values).all()}
        if not runs:
            continue
        pooled = np.concatenate(list(runs.values()))
        if "sumo" in scores:
            pooled = np.append(pooled, scores["sumo"][metric].to_numpy(dtype=float))
        span = max(pooled.max() - pooled.min(), 1e-3)
        thresholds = np.linspace(pooled.min() - 0.05 * span, pooled.max() + 0.05 * span, 201)
        sign = 1.0 if higher else -1.0  # below a threshold is above its negative
        profiles = intervals.performance_profile({n: list(sign * v) for n, v in runs.items()}, sign * thresholds)
        for k, (name, (profile, low, high)) in enumerate(profiles.items()):
            style = "-" if k < 10 else ":"
            axis.plot(thresholds, profile, color=colours(k % 10), linestyle=style, label=name, linewidth=1.4)
            axis.fill_between(thresholds, low, high, color=colours(k % 10), alpha=0.1)
        if "sumo" in scores:
            axis.axvline(float(scores["sumo"][metric].iloc[0]), color="k", linestyle="--", label="SUMO's driver")
        axis.set_xlabel(f"{label} threshold")
        axis.set_ylabel("fraction of runs better than it")
        axis.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="center right", fontsize=7)
    figure.suptitle("performance profiles over training runs, 95 % bands", fontsize=11)
    figure.tight_layout(rect=(0, 0, 0.87, 0.95))
    figure.savefig(path, dpi=110)
    plt.close(figure)
