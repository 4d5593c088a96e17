"""Table 1's figures: one study's bars, and both regimes' beside the paper's."""

from __future__ import annotations

from pathlib import Path

import pandas as pd


def table_figure(table: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 3, figsize=(14, 4))
    for axis, metric, title in zip(
        axes,
        ("success_rate", "disparity_ratio", "deadlocks"),
        ("success rate", "disparity ratio (max/min AV speed)", "deadlocks per episode"),
    ):
        axis.bar(table["method"], table[f"{metric}_mean"], yerr=table[f"{metric}_std"], capsize=4, alpha=0.85)
        axis.set_title(title, fontsize=10)
        axis.tick_params(axis="x", labelrotation=30, labelsize=8)
        axis.grid(axis="y", alpha=0.3)
    figure.suptitle("held-out evaluation, mean and std over training seeds", fontsize=11)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def regimes_figure(table: pd.DataFrame, scenarios: list, methods: list, paper: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    figure, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    width = 0.8 / (len(scenarios) + 1)
    where = np.arange(len(methods))
    for axis, metric, title in zip(
        axes,
        ("success_rate", "disparity_ratio", "deadlocks"),
        ("success rate", "disparity ratio (max/min AV speed)", "deadlocks per episode"),
    ):
        for k, scenario in enumerate(scenarios):
            rows = table[table["scenario"] == scenario].set_index("method").reindex(methods)
            axis.bar(
                where + k * width,
                rows[f"{metric}_mean"],
                width,
                yerr=rows[f"{metric}_std"],
                capsize=3,
                label=scenario,
                alpha=0.85,
            )
        reported = [paper.get(m, {}).get(metric, np.nan) for m in methods]
        axis.bar(where + len(scenarios) * width, reported, width, label="paper (crossing)", color="0.6")
        axis.set_xticks(where + width * len(scenarios) / 2, methods, rotation=30, fontsize=8)
        axis.set_title(title, fontsize=10)
        axis.grid(axis="y", alpha=0.3)
    axes[0].set_ylim(0.4, 1.02)
    axes[2].set_yscale("symlog", linthresh=0.1)  # the paper's 6 and 23 beside our 0 to 0.05
    axes[2].set_ylim(0.0, 30.0)
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="upper right", ncol=len(labels), fontsize=8)
    figure.suptitle(
        "Table 1 in both regimes: held-out evaluation, mean and std over training seeds", fontsize=11, x=0.3
    )
    figure.tight_layout(rect=(0, 0, 1, 0.94))
    figure.savefig(path, dpi=110)
    plt.close(figure)
