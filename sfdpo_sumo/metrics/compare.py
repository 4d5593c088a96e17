"""`compare DIR1 DIR2 ...`: methods (or a method and the sumo policy) side by side on the same
traffic seeds: one CSV of means and standard deviations and one figure."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.metrics.episode import HEADLINE_METRICS

METRICS = HEADLINE_METRICS


def _episodes(folder: Path) -> pd.DataFrame:
    for candidate in (folder / "episodes.csv", folder / "eval-heldout" / "episodes.csv"):
        if candidate.exists():
            return pd.read_csv(candidate)
    raise UserError(f"{folder} has no episodes.csv (nor eval-heldout/episodes.csv); evaluate it first")


def compare(folders: list[Path], out: Path) -> tuple[Path, Path]:
    if len(folders) < 2:
        raise UserError("compare needs at least two evaluation folders")
    tables = {str(folder): _episodes(Path(folder)) for folder in folders}
    seeds = set.intersection(*(set(t["seed"]) for t in tables.values()))
    if not seeds:
        raise UserError("the evaluations share no traffic seed; evaluate them with the same --seed and --episodes")
    rows = []
    for folder, table in tables.items():
        common = table[table["seed"].isin(seeds)]
        if "timeouts" not in common:  # evaluations from before timeouts were recorded
            common = common.assign(timeouts=float("nan"))
        row = {"folder": folder, "policy": common["policy"].iloc[0], "episodes": len(common)}
        for metric in METRICS:
            row[f"{metric}_mean"] = common[metric].mean()
            row[f"{metric}_std"] = common[metric].std(ddof=0)
        rows.append(row)
    out.mkdir(parents=True, exist_ok=True)
    frame = pd.DataFrame(rows)
    csv_path = out / "comparison.csv"
    frame.to_csv(csv_path, index=False)
    labels = [f"{r['policy']}\n{Path(r['folder']).name}" for r in rows]
    columns = -(-len(METRICS) // 2)
    figure, axes = plt.subplots(2, columns, figsize=(4.4 * columns, 6.5))
    for axis in axes.flat[len(METRICS) :]:
        axis.set_visible(False)
    for axis, metric in zip(axes.flat, METRICS):
        axis.bar(labels, frame[f"{metric}_mean"], yerr=frame[f"{metric}_std"], capsize=4, alpha=0.85)
        axis.set_title(metric.replace("_", " "), fontsize=10)
        axis.tick_params(axis="x", labelsize=8)
        axis.grid(axis="y", alpha=0.3)
    figure.suptitle(f"side by side on {len(seeds)} common traffic seeds (mean and std over episodes)", fontsize=11)
    figure.tight_layout()
    figure_path = out / "comparison.png"
    figure.savefig(figure_path, dpi=110)
    plt.close(figure)
    return csv_path, figure_path
