"""One probe of the learning stack: train a variant, evaluate its policy on held-out traffic.

    python experiments/probes/run.py NAME --algo ippo --seed 0 --steps 150000 [--algo-set K=V ...] [--set K=V ...]
        [--eval-set K=V ...] [--scenario crossing-allav] [--policy best]

Trains into runs/probes/NAME (resumed if it exists), evaluates its final policy (checkpoints/latest.pt,
as Table 1 does since cacd7d6; `--policy best`: best.pt, as every probe before) with mean actions
on 100 traffic seeds from 7000 (a development set: neither the training, validation nor Table 1
seeds, 5000-5099 and 9000-9099), and appends one row to experiments/results/probes.csv. A probe whose
row is there already is skipped, so a queue of probes can be rerun after a kill.
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[2]
TABLE = REPO / "experiments" / "results" / "probes.csv"
DEV_SEED, DEV_EPISODES = 7000, 100


def sh(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "sfdpo_sumo", *args], check=True, cwd=REPO)


def summarise(episodes: pd.DataFrame) -> dict[str, float]:
    """Success over all AVs (with its standard error), and per-episode means of the failure counts."""
    avs = episodes["n_av"].to_numpy(float)
    successes = episodes["success_rate"].to_numpy(float) * avs
    p = successes.sum() / avs.sum()
    return {
        "success": p,
        "success_se": float(np.sqrt(p * (1 - p) / avs.sum())),
        "collisions": episodes["collisions"].mean(),
        "timeouts": episodes["timeouts"].mean(),
        "deadlocks": episodes["deadlocks"].mean(),
        "disparity": episodes["disparity_ratio"].mean(),
        "travel_time_av": episodes["mean_travel_time_av"].mean(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name")
    parser.add_argument("--algo", default="ippo")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=150_000)
    parser.add_argument("--steps-per-iteration", type=int, default=2000)
    parser.add_argument("--algo-set", nargs="*", default=[])
    parser.add_argument("--set", nargs="*", default=[])
    parser.add_argument("--eval-set", nargs="*", default=[], help="settings for the evaluation only, over --set's")
    parser.add_argument("--note", default="")
    parser.add_argument("--checkpoint", type=Path, help="evaluate this policy instead of training one")
    parser.add_argument("--scenario", default="crossing")
    parser.add_argument("--policy", choices=("final", "best"), default="final", help="the policy evaluated")
    args = parser.parse_args()
    if TABLE.exists() and args.name in set(pd.read_csv(TABLE)["name"]):
        print(f"probe {args.name}: in {TABLE.name}, skipped")
        return
    run = REPO / "runs" / "probes" / args.name
    if args.checkpoint:
        evaluate(args, run, args.checkpoint.resolve(), train_wall_s=float("nan"))
        return
    train = [
        "train",
        "--preset",
        "bare",  # the probes' settings are their --set, on the scenario's own
        "--scenario",
        args.scenario,
        "--algo",
        args.algo,
        "--seed",
        str(args.seed),
        "--steps",
        str(args.steps),
        "--steps-per-iteration",
        str(args.steps_per_iteration),
        "--out",
        str(run),
    ]
    train += ["--algo-set", *args.algo_set] if args.algo_set else []
    train += ["--set", *args.set] if args.set else []
    if (run / "checkpoints" / "latest.pt").exists():
        train.append("--resume")
    sh(*train)
    progress = pd.read_csv(run / "progress.csv")
    checkpoint = run / "checkpoints" / ("latest.pt" if args.policy == "final" else "best.pt")
    evaluate(args, run, checkpoint, float(progress["wall_s"].iloc[-1]))


def evaluate(args: argparse.Namespace, run: Path, checkpoint: Path, train_wall_s: float) -> None:
    evaluation = run / "eval-dev"
    sh(
        "evaluate",
        "--checkpoint",
        str(checkpoint),
        "--scenario",
        args.scenario,
        "--episodes",
        str(DEV_EPISODES),
        "--seed",
        str(DEV_SEED),
        "--out",
        str(evaluation),
        *(["--set", *args.set, *args.eval_set] if args.set or args.eval_set else []),
    )
    row = {
        "name": args.name,
        "algo": args.algo,
        "seed": args.seed,
        "steps": args.steps,
        "algo_set": " ".join(args.algo_set),
        # The CSV's columns stay as they are: evaluation-only settings join the training's after a bar.
        "set": " ".join(args.set) + (f" | evaluated with {' '.join(args.eval_set)}" if args.eval_set else ""),
        **{k: round(float(v), 4) for k, v in summarise(pd.read_csv(evaluation / "episodes.csv")).items()},
        "train_wall_s": round(train_wall_s, 1),
        "note": args.note,
    }
    new = not TABLE.exists()
    with TABLE.open("a", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(row))
        if new:
            writer.writeheader()
        writer.writerow(row)
    print(json.dumps(row))


if __name__ == "__main__":
    main()
