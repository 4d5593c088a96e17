"""`report DIR`: figures and a short report.md for an evaluation folder or a training run folder.

Pictures (each drawn only when its input exists): learning curves (progress.csv), the paper's three
metrics per policy (episodes.csv), AV and HV speed and travel-time distributions (vehicles.csv),
time-space diagrams per approach (SUMO's fcd output), a conflict map over the network's geometry
(conflicts.csv, sumolib shapes), and a crash map zoomed on the junctions with a table of crash kinds
(collisions.csv).
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import cast

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.metrics.episode import HEADLINE_METRICS
from sfdpo_sumo.metrics.plots import learning_curves

CRASH_KINDS = ("junction", "rear-end", "lane change")  # the table's first columns; others follow if present
CRASH_COLOURS = {"junction": "tab:red", "rear-end": "tab:blue", "lane change": "tab:orange"}
PAIR_MARKERS = {"AV-AV": "o", "AV-HV": "^", "HV-AV": "v", "HV-HV": "s"}
PAPER_METRICS = (
    ("success_rate", "success rate", "fraction of AVs"),
    ("disparity_ratio", "disparity ratio", "max / min AV speed"),
    ("deadlocks", "deadlocks", "per episode"),
)


def _evaluation_folders(folder: Path) -> list[Path]:
    """The folder itself if it holds episodes.csv, else its sub-folders that do (a run's eval-*)."""
    if (folder / "episodes.csv").exists():
        return [folder]
    return sorted(p.parent for p in folder.glob("*/episodes.csv"))


def paper_metrics(episodes: pd.DataFrame, out: Path) -> Path:
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    policies = list(dict.fromkeys(episodes["policy"]))
    for axis, (column, title, unit) in zip(axes, PAPER_METRICS):
        means = [episodes.loc[episodes["policy"] == p, column].mean() for p in policies]
        stds = [episodes.loc[episodes["policy"] == p, column].std(ddof=0) for p in policies]
        axis.bar(policies, means, yerr=stds, capsize=4, color="tab:blue", alpha=0.8)
        axis.set_title(f"{title} ({unit})", fontsize=10)
        axis.grid(axis="y", alpha=0.3)
    figure.suptitle("the paper's three metrics, mean and std over episodes", fontsize=11)
    figure.tight_layout()
    path = out / "paper_metrics.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def distributions(vehicles: pd.DataFrame, out: Path) -> Path:
    figure, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    arrived = vehicles[vehicles["outcome"] == "arrived"]
    for kind, colour in (("av", "tab:red"), ("hv", "tab:blue")):
        group = vehicles[vehicles["kind"] == kind]
        axes[0].hist(group["mean_speed"], bins=20, alpha=0.6, color=colour, label=f"{kind.upper()} (n={len(group)})")
        done = arrived[arrived["kind"] == kind]
        axes[1].hist(done["travel_time"], bins=20, alpha=0.6, color=colour, label=f"{kind.upper()} (n={len(done)})")
    axes[0].set(title="mean speed per vehicle", xlabel="m/s", ylabel="vehicles")
    axes[1].set(title="travel time of arrived vehicles", xlabel="s", ylabel="vehicles")
    for axis in axes:
        axis.legend(loc="upper right")  # a fixed corner: matplotlib's "best" search is slow over many bars
        axis.grid(alpha=0.3)
    figure.tight_layout()
    path = out / "speed_travel_time.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def read_fcd(path: Path) -> pd.DataFrame:
    rows = []
    for timestep in ElementTree.parse(path).getroot().iter("timestep"):
        time = float(cast(str, timestep.get("time")))
        for vehicle in timestep.iter("vehicle"):
            rows.append(
                (
                    time,
                    vehicle.get("id"),
                    vehicle.get("lane"),
                    float(cast(str, vehicle.get("pos"))),
                    float(cast(str, vehicle.get("speed"))),
                )
            )
    return pd.DataFrame(rows, columns=["time", "vehicle_id", "lane", "pos", "speed"])


def time_space(fcd: pd.DataFrame, out: Path, approaches: list[str] | None = None, max_panels: int = 8) -> Path:
    """One panel per approach (an edge leading into a junction), position along it against time."""
    fcd = fcd.assign(edge=fcd["lane"].str.rsplit("_", n=1).str[0])
    present = set(fcd["edge"])
    approaches = [e for e in (approaches or dict.fromkeys(fcd["edge"])) if e in present and not e.startswith(":")][
        :max_panels
    ]
    columns = min(4, len(approaches))
    rows = -(-len(approaches) // columns)
    figure, axes = plt.subplots(
        rows, columns, figsize=(4.2 * columns, 3.4 * rows), squeeze=False, constrained_layout=True
    )
    for axis, edge in zip(axes.flat, approaches):
        on_edge = fcd[fcd["edge"] == edge]
        scatter = axis.scatter(
            on_edge["time"], on_edge["pos"], c=on_edge["speed"], s=2, cmap="viridis", vmin=0, vmax=15
        )
        axis.set(title=f"approach {edge}", xlabel="time (s)", ylabel="position on edge (m)")
    for axis in list(axes.flat)[len(approaches) :]:
        axis.axis("off")
    figure.colorbar(scatter, ax=axes, label="speed (m/s)", shrink=0.8)
    figure.suptitle("time-space diagrams per approach (first episode, SUMO fcd)", fontsize=11)
    path = out / "time_space.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def conflict_map(conflicts: pd.DataFrame, net_file: Path, out: Path, ttc_threshold: float = 3.0) -> Path:
    import sumolib

    net = sumolib.net.readNet(str(net_file))
    figure, axis = plt.subplots(figsize=(7, 7))
    for edge in net.getEdges():
        for lane in edge.getLanes():
            x, y = zip(*lane.getShape())
            axis.plot(x, y, color="0.75", linewidth=2, zorder=1)
    serious = conflicts["min_ttc"] < ttc_threshold
    axis.scatter(
        conflicts.loc[~serious, "x"],
        conflicts.loc[~serious, "y"],
        s=10,
        color="tab:orange",
        label=f"conflict, min TTC >= {ttc_threshold:g} s or n/a",
        zorder=2,
    )
    axis.scatter(
        conflicts.loc[serious, "x"],
        conflicts.loc[serious, "y"],
        s=18,
        color="tab:red",
        label=f"min TTC < {ttc_threshold:g} s",
        zorder=3,
    )
    axis.set(title=f"SSM conflicts over the network ({len(conflicts)})", xlabel="x (m)", ylabel="y (m)")
    axis.set_aspect("equal")
    axis.legend(loc="upper right", fontsize=8)
    path = out / "conflict_map.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _pairs(collisions: pd.DataFrame) -> pd.Series:
    return collisions["collider_kind"].str.upper() + "-" + collisions["victim_kind"].str.upper()


def crash_map(
    collisions: pd.DataFrame, net_file: Path, junction_xy: list[tuple[float, float]], out: Path, margin: float = 40.0
) -> Path:
    """Crash positions (lane + pos on the lane's shape) over the network, zoomed on the junctions."""
    from sfdpo_sumo.metrics.collisions import crash_xy, lane_geometry

    lanes = lane_geometry(net_file)
    figure, axis = plt.subplots(figsize=(7, 7))
    for shape, _ in lanes.values():
        x, y = zip(*shape)
        axis.plot(x, y, color="0.8", linewidth=1.5, zorder=1)
    known = collisions[collisions["lane"].isin(list(lanes))]
    xy = pd.DataFrame(
        [crash_xy(lanes[r.lane][0], r.pos) for r in known.itertuples()], columns=["x", "y"], index=known.index
    )
    known = known.join(xy).assign(pair=_pairs(known))
    xs, ys = zip(*junction_xy)
    x_low, x_high, y_low, y_high = min(xs) - margin, max(xs) + margin, min(ys) - margin, max(ys) + margin
    for (kind, pair), group in known.groupby(["kind", "pair"]):
        axis.scatter(
            group["x"],
            group["y"],
            s=36,
            marker=PAIR_MARKERS.get(pair, "x"),
            color=CRASH_COLOURS.get(kind, "0.3"),
            edgecolor="black",
            linewidth=0.4,
            label=f"{kind}, {pair} ({len(group)})",
            zorder=3,
        )
    shown = known["x"].between(x_low, x_high) & known["y"].between(y_low, y_high)
    axis.set(
        xlim=(x_low, x_high),
        ylim=(y_low, y_high),
        xlabel="x (m)",
        ylabel="y (m)",
        title=f"crashes within {margin:g} m of the junctions: {int(shown.sum())} of {len(collisions)}",
    )
    axis.set_aspect("equal")
    if len(known):
        axis.legend(loc="upper right", fontsize=8, title="kind, collider-victim")
    path = out / "crash_map.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def crash_table(collisions: pd.DataFrame) -> list[str]:
    """report.md lines: crashes by collider-victim kinds and crash kind, and who had the right of way."""
    kinds = list(CRASH_KINDS) + sorted(set(collisions["kind"]) - set(CRASH_KINDS))
    counts = pd.crosstab(_pairs(collisions), collisions["kind"]).reindex(
        index=list(PAIR_MARKERS), columns=kinds, fill_value=0
    )
    lines = ["| collider-victim | " + " | ".join(kinds) + " | all |", "|---" * (len(kinds) + 2) + "|"]
    lines += [
        f"| {pair} | " + " | ".join(str(int(v)) for v in row) + f" | {int(row.sum())} |"
        for pair, row in counts.iterrows()
    ]
    at_junction = collisions.loc[collisions["kind"] == "junction", "right_of_way"].fillna("")
    if len(at_junction):
        lines += [
            "",
            (
                f"Right of way at junction crashes (SUMO's right-of-way matrix): the collider had it in "
                f"{(at_junction == 'collider').sum()}, the victim in {(at_junction == 'victim').sum()}, "
                f"undefined in {(at_junction == '').sum()}."
            ),
        ]
    return lines


def folder_of_net(evaluation: Path) -> Path | None:
    """The network an evaluation ran on, from the evaluation.json that evaluate writes."""
    import json

    described = evaluation / "evaluation.json"
    if not described.exists():
        return None
    net = Path(json.loads(described.read_text())["net_file"])
    return net if net.exists() else None


def build_report(folder: Path) -> Path:
    folder = Path(folder)
    if not folder.is_dir():
        raise UserError(f"no folder {folder}; give an evaluation folder or a run folder")
    out = folder / "report"
    out.mkdir(exist_ok=True)
    figures: list[tuple[str, Path]] = []
    lines = [f"# Report: {folder.name}", ""]
    runs = {p.parent.name: p for p in sorted(folder.glob("*/progress.csv"))}
    if runs and not (folder / "progress.csv").exists():  # several runs side by side (e.g. seeds)
        figures.append(("Learning curves, runs side by side", learning_curves(runs, out, title=folder.name)))
    if (folder / "progress.csv").exists():
        figures.append(("Learning curves", learning_curves(folder / "progress.csv", out, title=folder.name)))
        last = pd.read_csv(folder / "progress.csv").iloc[-1]
        lines += [
            f"Training: {int(last['env_steps'])} env steps, {int(last['agent_steps'])} agent steps in "
            f"{last['wall_s']:.0f} s; last iteration's success rate {last['success_rate']:.3f}.",
            "",
        ]
    evaluations = _evaluation_folders(folder)
    evaluations += sorted(p.parent for p in folder.glob("*/*/episodes.csv")) if not evaluations else []
    if not evaluations and not figures:
        raise UserError(f"{folder} holds neither progress.csv nor episodes.csv; run train or evaluate first")
    if evaluations:
        lines += _evaluation_section(evaluations, out, figures)
    for title, path in figures:
        lines += [f"## {title}", "", f"![{title}]({path.name})", ""]
    report = out / "report.md"
    report.write_text("\n".join(lines))
    return report


def _evaluation_section(evaluations: list[Path], out: Path, figures: list[tuple[str, Path]]) -> list[str]:
    """The report's lines on the evaluations (a summary table, crashes); their figures go to `figures`."""
    lines: list[str] = []
    episodes = pd.concat([pd.read_csv(f / "episodes.csv") for f in evaluations], ignore_index=True)
    vehicle_files = _tables(evaluations, "vehicles.csv")
    vehicles = pd.DataFrame()
    if vehicle_files:
        vehicles = pd.concat([pd.read_csv(p) for p in vehicle_files], ignore_index=True)
    figures.append(("The paper's three metrics", paper_metrics(episodes, out)))
    if len(vehicles):
        figures.append(("Speeds and travel times, AVs against HVs", distributions(vehicles, out)))
    if "timeouts" not in episodes:  # evaluations from before timeouts were recorded
        episodes = episodes.assign(timeouts=float("nan"))
    summary = episodes.groupby("policy")[list(HEADLINE_METRICS)].mean()
    lines += [
        "| policy | success rate | disparity ratio | deadlocks | collisions / episode | timeouts / episode "
        "| AV travel time (s) | HV travel time (s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {p} | {r.success_rate:.3f} | {r.disparity_ratio:.2f} | {r.deadlocks:.2f} | {r.collisions:.2f} | "
        f"{r.timeouts:.2f} | {r.mean_travel_time_av:.1f} | {r.mean_travel_time_hv:.1f} |"
        for p, r in summary.iterrows()
    ]
    lines += [
        "",
        f"Episodes: {len(episodes)} (traffic seeds {episodes['seed'].min()}-{episodes['seed'].max()}).",
        "",
    ]
    fcd_files = sorted(p for f in evaluations for p in (f / "sumo").glob("*.fcd.xml"))
    if fcd_files:
        net = folder_of_net(evaluations[0])
        approaches = None
        if net is not None:
            from sfdpo_sumo.scenario.road_model import RoadNetwork

            approaches = list(dict.fromkeys(m.from_edge for m in RoadNetwork(net).movements))
        figures.append(("Time-space diagrams per approach", time_space(read_fcd(fcd_files[0]), out, approaches)))
    conflict_files = _tables(evaluations, "conflicts.csv")
    if conflict_files:
        conflicts = pd.concat([pd.read_csv(p) for p in conflict_files], ignore_index=True)
        described = folder_of_net(evaluations[0])
        if len(conflicts) and described is not None:
            figures.append(("Conflict map", conflict_map(conflicts, described, out)))
    lines += _crash_section(evaluations, episodes, out, figures)
    return lines


def _crash_section(
    evaluations: list[Path], episodes: pd.DataFrame, out: Path, figures: list[tuple[str, Path]]
) -> list[str]:
    """The report's crashes: a table from SUMO's collision output, and their map."""
    lines: list[str] = []
    collision_files = _tables(evaluations, "collisions.csv")
    if collision_files:
        collisions = pd.concat(
            [pd.read_csv(p, keep_default_na=False, na_values={"pos": [""]}) for p in collision_files],
            ignore_index=True,
        )
        lines += ["## Crashes", ""]
        if not len(collisions):
            lines += [f"No collisions in the {len(episodes)} episodes.", ""]
        else:
            lines += [f"{len(collisions)} collisions in {len(episodes)} episodes (SUMO's collision output).", ""]
            lines += crash_table(collisions) + [""]
            net = folder_of_net(evaluations[0])
            if net is not None:
                from sfdpo_sumo.scenario.road_model import RoadNetwork

                junctions = RoadNetwork(net).junction_xy
                figures.append(("Crash map", crash_map(collisions, net, junctions, out)))
    return lines


def _tables(evaluations: list[Path], name: str) -> list[Path]:
    """Each evaluation's table `name`, plain or gzipped (the committed results are gzipped)."""
    found = []
    for folder in evaluations:
        found += [p for p in (folder / name, folder / f"{name}.gz") if p.exists()][:1]
    return found
