"""Run a policy for N episodes and write DIR/episodes.csv, vehicles.csv, junctions.csv and collisions.csv.

Episode k uses traffic seed `seed + k`, so two evaluations with the same seed see the same traffic.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from sfdpo_sumo.metrics.csv_export import CsvAppender
from sfdpo_sumo.policies import Policy, run_episode

SUMMARY_KEYS = (
    "success_rate",
    "disparity_ratio",
    "deadlocks",
    "collisions",  # vehicle pairs, AVs and HVs alike
    "av_collisions",  # AVs whose trip ended in a collision
    "timeouts",  # AVs whose trip ended at their time limit or the horizon
    "mean_travel_time_av",
    "mean_travel_time_hv",
    "throughput_veh_h",
)


# SUMO's outputs that evaluate reads into its CSVs (tripinfo: vehicles.csv, ssm: conflicts.csv).
MEASURE_KINDS = ("tripinfo", "ssm")
CSV_FILES = ("episodes.csv", "vehicles.csv", "junctions.csv", "collisions.csv", "conflicts.csv")


def evaluate(
    policy: Policy,
    policy_name: str,
    scenario: str,
    episodes: int,
    seed: int,
    out: Path | None,
    progress: bool = True,
    sumo_outputs: bool = False,
    sumo_measures: bool = False,
    **options: Any,
) -> list[dict]:
    """Write episodes.csv, vehicles.csv, junctions.csv and collisions.csv (from SUMO's collision
    output) into `out`; with sumo_outputs also SUMO's own files under out/sumo/ and conflicts.csv
    from the SSM device. sumo_measures: what sumo_outputs reads (tripinfo into vehicles.csv, the SSM
    device into conflicts.csv) without keeping SUMO's files, nor writing fcd and statistic output."""
    if (sumo_outputs or sumo_measures) and out is None:
        raise ValueError("SUMO's outputs need an output folder")
    # Without sumo_outputs SUMO's files are only read, so they live in a scratch folder.
    with tempfile.TemporaryDirectory(prefix="sfdpo-collisions-") as scratch:
        return _evaluate(
            policy,
            policy_name,
            scenario,
            episodes,
            seed,
            out,
            progress,
            sumo_outputs,
            sumo_measures and not sumo_outputs,
            Path(scratch) if out and not sumo_outputs else None,
            **options,
        )


def _evaluate(
    policy: Policy,
    policy_name: str,
    scenario: str,
    episodes: int,
    seed: int,
    out: Path | None,
    progress: bool,
    sumo_outputs: bool,
    measures_in_scratch: bool,
    scratch: Path | None,
    **options: Any,
) -> list[dict]:
    from sfdpo_sumo import make_env
    from sfdpo_sumo.sim.kernel import OUTPUT_KINDS

    if sumo_outputs and out is not None:
        sumo_folder: str | None = str(out / "sumo")
    else:
        sumo_folder = str(scratch) if measures_in_scratch and scratch else None
    env = make_env(
        scenario,
        seed=seed,
        av_control=policy.av_control,
        sumo_outputs=sumo_folder,
        collision_outputs=str(scratch) if scratch else None,
        sumo_output_kinds=OUTPUT_KINDS if sumo_outputs else MEASURE_KINDS,
        **options,
    )
    tables = _EvaluationTables(out, env, policy_name, scenario, episodes, seed, options) if out else None
    ttc_threshold = env.settings.ttc_threshold
    if sumo_outputs and out is not None:
        from sfdpo_sumo.metrics.sumo_outputs import write_vtypes

        (out / "sumo").mkdir(parents=True, exist_ok=True)
        write_vtypes(env.scenario.route_files, out / "sumo" / "vtypes.add.xml")
    rows = []
    try:
        for episode in tqdm(range(episodes), desc=f"evaluate {policy_name}", unit="episode", disable=not progress):
            run_episode(env, policy, seed + episode)
            files = env.finish_outputs() if out else None  # closes SUMO, so its files are complete
            row = {
                "episode": episode,
                "seed": seed + episode,
                "policy": policy_name,
                "scenario": env.scenario.name,
                **env.episode_metrics(),
            }
            rows.append(row)
            if tables is not None:
                assert files is not None
                tables.write(episode, row, files, ttc_threshold)
    finally:
        env.close()
    return rows


class _EvaluationTables:
    """An evaluation folder's tables (episodes, vehicles, junctions, conflicts, collisions) and its
    evaluation.json, written as the episodes come."""

    def __init__(
        self, out: Path, env: Any, policy_name: str, scenario: str, episodes: int, seed: int, options: dict
    ) -> None:
        from sfdpo_sumo.metrics import collisions as crashes

        self.env, self.crashes = env, crashes
        # An evaluation folder holds one evaluation, its tables plain or gzipped. The old tables go
        # before the appenders open: one opened on an old file would keep its header's columns and
        # drop the measures added since.
        for name in CSV_FILES:
            (out / name).unlink(missing_ok=True)
            (out / f"{name}.gz").unlink(missing_ok=True)
        self.csv = {name: CsvAppender(out / name) for name in CSV_FILES}
        self.csv["collisions.csv"] = CsvAppender(out / "collisions.csv", list(crashes.COLUMNS))
        self.csv["collisions.csv"].write_header()  # written even when nothing crashed
        self.lanes = crashes.lane_geometry(env.scenario.net_file)
        recorded = {
            "policy": policy_name,
            "scenario": scenario,
            "net_file": _portable(env.scenario.net_file),
            "episodes": episodes,
            "first_seed": seed,
            "options": options,
        }
        (out / "evaluation.json").write_text(json.dumps(recorded, indent=2, default=str) + "\n")

    def write(self, episode: int, row: dict, files: dict[str, Path], ttc_threshold: float) -> None:
        """One episode's rows, from the env and SUMO's output files of the episode just finished."""
        from sfdpo_sumo.metrics.sumo_outputs import read_conflicts

        env, csv = self.env, self.csv
        records = env.vehicle_records()
        junctions = env.junction_records()
        collisions = self.crashes.read_collisions(
            files["collisions"], env.network, env.settings.av_type, env.vehicle_movements(), self.lanes
        )
        csv["collisions.csv"].append({"episode": episode, **c} for c in collisions)
        if "ssm" in files:
            kinds = {r["vehicle_id"]: r["kind"] for r in records}
            conflicts = read_conflicts(files["ssm"], kinds, env.network.junction_ids, env.network.junction_xy)
            csv["conflicts.csv"].append({"episode": episode, **c} for c in conflicts)
            for junction in junctions:
                junction["conflicts_below_ttc"] = sum(
                    c["junction"] == junction["junction"] and c["min_ttc"] < ttc_threshold for c in conflicts
                )
        csv["episodes.csv"].append([row])
        csv["vehicles.csv"].append({"episode": episode, **record} for record in records)
        csv["junctions.csv"].append({"episode": episode, **junction} for junction in junctions)


def _portable(path: Path) -> str:
    """Relative to the working directory where it lies below it, so committed records stay valid."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def summary_table(rows: list[dict]) -> str:
    lines = [f"{'metric':<22}{'mean':>10}{'std':>10}"]
    for key in SUMMARY_KEYS:
        values = np.array([r[key] for r in rows], dtype=float)
        values = values[np.isfinite(values)]
        mean = f"{values.mean():.3f}" if values.size else "n/a"
        std = f"{values.std():.3f}" if values.size else "n/a"
        lines.append(f"{key:<22}{mean:>10}{std:>10}")
    return "\n".join(lines)
