"""Two evaluations on the same traffic seeds, compared episode by episode: each measure's mean in
both and their difference, paired by seed, with its 95 % percentile-bootstrap interval over the
seeds (the convention for one training run per arm, experiments/README.md).

    python experiments/probes/paired.py runs/probe-eval/new runs/probe-eval/old [--sumo runs/probe-eval/sumo]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from sfdpo_sumo.metrics import intervals

MEASURES = ("success_rate", "collisions", "timeouts", "deadlocks", "red_light_violations", "mean_time_loss_av")


def paired_difference(first: pd.DataFrame, second: pd.DataFrame, measure: str) -> tuple[float, float, float]:
    """first - second on their common seeds: the mean and its 95 % bootstrap interval."""
    difference = (first.set_index("seed")[measure] - second.set_index("seed")[measure]).dropna().to_numpy()
    return intervals.over_episodes(difference, np.random.default_rng(0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first", type=Path, help="an evaluation folder (its episodes.csv)")
    parser.add_argument("second", type=Path, help="the one it is compared with, on the same seeds")
    parser.add_argument("--sumo", type=Path, help="SUMO's driver's evaluation on the same seeds, for the first")
    args = parser.parse_args()
    frames = {}
    for folder in (args.first, args.second, args.sumo):
        if folder is not None:
            episodes = folder / "episodes.csv"
            if not episodes.is_file():
                raise SystemExit(f"error: {episodes} does not exist: give an evaluation folder")
            frames[folder] = pd.read_csv(episodes)
    first, second = frames[args.first], frames[args.second]
    common = sorted(set(first["seed"]) & set(second["seed"]))
    print(f"{len(common)} common seeds ({common[0]}..{common[-1]}); first - second, 95 % CI over seeds")
    for measure in MEASURES:
        scale = 100.0 if measure == "success_rate" else 1.0
        mean, low, high = (scale * v for v in paired_difference(first, second, measure))
        line = f"  {measure:22s} {scale * first[measure].mean():8.2f} {scale * second[measure].mean():8.2f}"
        line += f"   {mean:+.2f} [{low:+.2f}, {high:+.2f}]"
        if args.sumo is not None:
            versus = [scale * v for v in paired_difference(first, frames[args.sumo], measure)]
            line += f"   vs SUMO {versus[0]:+.2f} [{versus[1]:+.2f}, {versus[2]:+.2f}]"
        print(line)


if __name__ == "__main__":
    main()
