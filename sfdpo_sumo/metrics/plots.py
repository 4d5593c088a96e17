"""Learning-curve figures from a run's progress.csv (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

PANELS = (
    ("success_rate", "success rate", "AVs that arrived without collision / AVs that entered"),
    ("disparity_ratio", "disparity ratio", "highest / lowest AV mean speed (1 = even)"),
    ("deadlocks", "deadlocks per episode", "standstills of 2+ vehicles at a junction, >= 10 s"),
    ("collisions", "collisions per episode", "colliding vehicle pairs"),
    ("timeouts", "timeouts per episode", "AVs stopped by their time limit or the horizon"),
    ("mean_travel_time_av", "AV travel time (s)", "mean over the AVs that arrived"),
)


def learning_curves(progress_csv: Path | dict[str, Path], out_dir: Path, title: str = "") -> Path:
    """One run's curves, or several runs side by side ({label: progress.csv})."""
    runs = progress_csv if isinstance(progress_csv, dict) else {"": progress_csv}
    tables = {label: pd.read_csv(path) for label, path in runs.items()}
    progress = next(iter(tables.values()))
    out_dir.mkdir(parents=True, exist_ok=True)
    figure, axes = plt.subplots(2, 3, figsize=(15, 7), sharex=True)
    for axis, (column, label, description) in zip(axes.flat, PANELS):
        for run, table in tables.items():
            if column in table:
                axis.plot(table["env_steps"], table[column], marker=".", linewidth=1, label=run or None)
        axis.set_title(f"{label}\n{description}", fontsize=9)
        axis.grid(alpha=0.3)
        if len(tables) > 1 and axis.lines:
            axis.legend(fontsize=7)
    for axis in axes[1]:
        axis.set_xlabel("env steps (decisions)")
    figure.suptitle(title or "learning curves", fontsize=11)
    figure.tight_layout()
    path = out_dir / "learning_curves.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)

    losses = [c for c in ("policy_loss", "value_loss", "approx_kl", "entropy") if c in progress]
    if losses:
        figure, axes = plt.subplots(1, len(losses), figsize=(4 * len(losses), 3.2))
        for axis, column in zip(list(axes) if len(losses) > 1 else [axes], losses):
            axis.plot(progress["env_steps"], progress[column], linewidth=1)
            axis.set_title(column, fontsize=9)
            axis.set_xlabel("env steps")
            axis.grid(alpha=0.3)
        figure.tight_layout()
        figure.savefig(out_dir / "losses.png", dpi=110)
        plt.close(figure)
    return path
