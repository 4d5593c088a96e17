"""`sweep`: one evaluation per point of a grid of scenario settings (the AV share, the demand, ...),
summed up as OUT/sweep.csv (one row per point) and OUT/sweep.png (each metric against the first axis).

Each point is an `evaluate` run (sfdpo_sumo/evaluate.py) into OUT/points/<point>/ on the same
traffic seeds, with SUMO's tripinfo and SSM device read in (evaluate's sumo_measures); its episodes'
metrics and SSM conflicts make the point's row: means over the episodes and their standard errors
(docs/outputs.md, sweep.csv). A point already in sweep.csv is skipped, so a sweep resumes after a
kill, and a rerun with more grid values adds their rows.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.evaluate import evaluate
from sfdpo_sumo.metrics.csv_export import CsvAppender
from sfdpo_sumo.options import option_value
from sfdpo_sumo.policies import Policy
from sfdpo_sumo.scenario.scenario import load_scenario
from sfdpo_sumo.scenario.settings import AV_AMOUNT, option_names

# Per episode, then mean and standard error over a point's episodes (docs/outputs.md).
METRICS = (
    "success_rate",
    "collisions",
    "av_collisions",
    "deadlocks",
    "timeouts",
    "throughput_veh_h",
    "mean_time_loss_av",
    "mean_time_loss_hv",
    "conflicts_below_ttc",
    "n_av",
    "n_hv",
)
# Facts about AVs: none (NaN) in an episode without AVs (av_penetration=0), where a count of 0 would
# read as "no AV failed".
AV_ONLY = ("success_rate", "av_collisions", "timeouts", "mean_time_loss_av")
PLOTTED = (
    ("success_rate", "AV success rate"),
    ("collisions", "collisions / episode (vehicle pairs)"),
    ("deadlocks", "deadlocks / episode"),
    ("timeouts", "AV timeouts / episode"),
    ("throughput_veh_h", "throughput (veh/h)"),
    ("mean_time_loss_av", "AV time loss (s)"),
    ("mean_time_loss_hv", "HV time loss (s)"),
    ("conflicts_below_ttc", "SSM conflicts under the TTC threshold / episode"),
)
Axes = list[tuple[str, list[Any]]]  # (setting, its values), in the order given


def parse_grid(items: Sequence[str], settings: dict[str, Any]) -> Axes:
    """--grid KEY=V1,V2,... items as axes; each KEY a Settings field, given once, not also in --set."""
    names = set(option_names())
    axes: Axes = []
    for item in items:
        key, _, values = item.partition("=")
        key = key.strip()
        parsed = [option_value(v.strip()) for v in values.split(",") if v.strip()]
        if not key or not parsed:
            raise UserError(f"--grid expects KEY=VALUE1,VALUE2,..., got {item!r}")
        if key not in names:
            raise UserError(f"--grid {key}: unknown setting; known: {', '.join(sorted(names))}")
        if key in (name for name, _ in axes) or key in settings:
            raise UserError(f"--grid {key} is given twice (in --grid or --set); give each setting once")
        axes.append((key, parsed))
    if not axes:
        raise UserError("sweep needs a --grid KEY=VALUE1,VALUE2,...")
    return axes


def points(axes: Axes) -> list[dict[str, Any]]:
    """Every combination of the axes' values, the first axis varying slowest."""
    return [dict(zip([name for name, _ in axes], values)) for values in itertools.product(*(v for _, v in axes))]


def point_options(base: dict[str, Any], point: dict[str, Any]) -> dict[str, Any]:
    """The env settings of a point: the point's values over the base (a checkpoint's and --set's).
    A point that says how many AVs (av_count or av_penetration) replaces the base's other way."""
    options = dict(base)
    for key in AV_AMOUNT:
        if point.get(key) is not None:
            options.pop(next(other for other in AV_AMOUNT if other != key), None)
    return {**options, **point}


def _key(values: Sequence[Any]) -> tuple:
    """A point's identity: numbers compare as numbers (1 and 1.0 are one point), the rest as text."""
    return tuple(float(v) if isinstance(v, int | float) and not isinstance(v, bool) else json.dumps(v) for v in values)


def _label(point: dict[str, Any]) -> str:
    return ",".join(f"{k}={json.dumps(v) if not isinstance(v, str) else v}" for k, v in point.items())


def columns(axes: Axes) -> list[str]:
    stats = [name for metric in METRICS for name in (metric, f"{metric}_se")]
    return [*(name for name, _ in axes), "scenario", "policy", "episodes", "first_seed", "episodes_with_avs", *stats]


def point_row(episodes: list[dict], conflicts_below_ttc: list[int]) -> dict[str, Any]:
    """A point's figures from its episodes' metrics (evaluate's rows) and SSM conflicts per episode."""
    row: dict[str, Any] = {"episodes_with_avs": sum(e["n_av"] > 0 for e in episodes)}
    for metric in METRICS:
        if metric == "conflicts_below_ttc":
            values = np.array(conflicts_below_ttc, dtype=float)
        else:
            values = np.array(
                [e[metric] if e["n_av"] > 0 or metric not in AV_ONLY else math.nan for e in episodes], dtype=float
            )
        values = values[np.isfinite(values)]
        row[metric] = float(values.mean()) if values.size else math.nan
        row[f"{metric}_se"] = float(values.std(ddof=1) / math.sqrt(values.size)) if values.size > 1 else math.nan
    return row


def _conflicts_below_ttc(folder: Path, episodes: int, ttc_threshold: float) -> list[int]:
    """Per episode: SSM conflicts (conflicts.csv, any two vehicles) whose minimum TTC was under the threshold."""
    counts = [0] * episodes
    path = folder / "conflicts.csv"
    if path.exists():  # evaluate writes it with the first conflict
        with path.open(newline="") as handle:
            for conflict in csv.DictReader(handle):
                if conflict["min_ttc"] and float(conflict["min_ttc"]) < ttc_threshold:
                    counts[int(conflict["episode"])] += 1
    return counts


def _done_points(path: Path, axes: Axes) -> set[tuple]:
    if not path.exists() or path.stat().st_size == 0:
        return set()
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {_key([option_value(row[name]) for name, _ in axes]) for row in rows}


def _check_definition(out: Path, definition: dict[str, Any]) -> None:
    """OUT/sweep.json records what the sweep measures; resuming into it with other settings is refused."""
    path = out / "sweep.json"
    if path.exists():
        before = json.loads(path.read_text())
        changed = sorted(k for k in {*before, *definition} if before.get(k) != definition.get(k))
        if changed:
            what = ", ".join(f"{k} {before.get(k)!r} (now {definition.get(k)!r})" for k in changed)
            raise UserError(
                f"{out} holds a sweep with other settings: {what}; "
                "give another --out, or the same settings to resume it"
            )
    else:
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(definition, indent=2, default=str) + "\n")


def run_sweep(
    make_policy: Callable[[], Policy],
    policy_name: str,
    scenario: str,
    axes: Axes,
    episodes: int,
    seed: int,
    out: Path,
    base_options: dict[str, Any],
    definition: dict[str, Any],
    progress: bool = True,
) -> tuple[Path, Path]:
    """Evaluate every grid point not yet in OUT/sweep.csv, append its row, then draw OUT/sweep.png.
    make_policy: a fresh policy per point, so that a resumed sweep acts as an uninterrupted one."""
    grid = points(axes)
    # Every point is loaded once first: a bad value stops the sweep before any episode runs.
    thresholds = [load_scenario(scenario, **point_options(base_options, p)).settings.ttc_threshold for p in grid]
    _check_definition(out, {**definition, "axes": [name for name, _ in axes]})
    table = out / "sweep.csv"
    done = _done_points(table, axes)
    appender = CsvAppender(table, columns(axes))
    appender.write_header()
    todo = [(p, t) for p, t in zip(grid, thresholds) if _key(list(p.values())) not in done]
    bar = tqdm(total=len(grid), initial=len(grid) - len(todo), desc="sweep", unit="point", disable=not progress)
    try:
        for point, ttc_threshold in todo:
            bar.set_postfix_str(_label(point))
            folder = out / "points" / _label(point)
            folder.mkdir(parents=True, exist_ok=True)
            rows = evaluate(
                make_policy(),
                policy_name,
                scenario,
                episodes,
                seed,
                folder,
                progress=False,
                sumo_measures=True,
                **point_options(base_options, point),
            )
            row = {
                **point,
                "scenario": rows[0]["scenario"],
                "policy": policy_name,
                "episodes": episodes,
                "first_seed": seed,
                **point_row(rows, _conflicts_below_ttc(folder, episodes, ttc_threshold)),
            }
            appender.append([row])
            bar.update()
    finally:
        bar.close()
    return table, plot_sweep(table, [name for name, _ in axes], out / "sweep.png")


def plot_sweep(table: Path, axes: list[str], path: Path) -> Path:
    """Each metric against the first axis, one line per combination of the other axes' values,
    standard errors as bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    frame = pd.read_csv(table)
    x_axis, others = axes[0], axes[1:]
    groups = list(frame.groupby(others, sort=True)) if others else [((), frame)]
    figure, panels = plt.subplots(2, 4, figsize=(17, 7.5), sharex=True)
    for panel, (metric, title) in zip(panels.flat, PLOTTED):
        for values, group in groups:
            group = group.sort_values(x_axis)
            values = values if isinstance(values, tuple) else (values,)
            label = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in zip(others, values))
            panel.errorbar(
                group[x_axis], group[metric], yerr=group[f"{metric}_se"], marker="o", capsize=3, label=label or None
            )
        panel.set_title(title, fontsize=9)
        panel.set_xlabel(x_axis, fontsize=8)
        panel.grid(alpha=0.3)
        if others:
            panel.legend(fontsize=7)
    scenario, policy = frame["scenario"].iloc[0], frame["policy"].iloc[0]
    figure.suptitle(
        f"sweep of {scenario}, policy {policy}: mean over episodes ± standard error "
        f"({int(frame['episodes'].iloc[0])} episodes per point from seed {int(frame['first_seed'].iloc[0])})",
        fontsize=11,
    )
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
