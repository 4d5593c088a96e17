"""The networks table: SFDPO with the shield on every shipped scenario and on SUMO's own signalised
networks, against SUMO's driver on the same held-out traffic; then one policy over a mix of networks.

    python experiments/networks/run.py                 # train what is missing, evaluate, tabulate
    python experiments/networks/run.py --only corridor # one network (train, evaluate), then tabulate
    python experiments/networks/run.py --mixed         # the mixed policy: train, evaluate everywhere
    python experiments/networks/run.py --tabulate      # the tables from the committed evaluations

Each network's run lands in experiments/results/networks/<name>/ as soon as it is done: the final
policy, progress.csv, and per evaluation (policy/ and sumo/) episodes.csv, evaluation.json and
vehicles.csv, junctions.csv and collisions.csv gzipped; a network whose files are there is skipped,
so the study resumes after a kill. The mixed policy: experiments/results/mixed/<seed>/. The tables:
experiments/results/networks.{md,csv}. Training runs in runs/networks/ (resumed if killed).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd

from sfdpo_sumo.metrics import intervals
from sfdpo_sumo.metrics.manifest import write_manifest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # experiments/: the seed sets
from seed_sets import refuse_test_seeds  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
RESULTS = REPO / "experiments" / "results"
RUNS = REPO / "runs" / "networks"
KEPT = ("vehicles.csv.gz", "junctions.csv.gz", "collisions.csv.gz", "evaluation.json", "episodes.csv")
# Per-episode measures of the table, with how each reads.
MEASURES = {
    "success_rate": "success %",
    "av_collisions": "collisions",
    "timeouts": "timeouts",
    "deadlocks": "deadlocks",
    "red_light_violations": "red runs",
    "mean_time_loss_av": "AV delay s",
    "mean_time_loss_hv": "HV delay s",
    "throughput_veh_h": "veh/h",
}


def scenario_argument(scenario: str) -> str:
    """A scenario name, or the path of a network inside the eclipse-sumo package ("sumo:<path>")."""
    if scenario.startswith("sumo:"):
        import sumo

        return str(Path(sumo.SUMO_HOME) / scenario.removeprefix("sumo:"))
    return scenario


def sh(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "sfdpo_sumo", *args], check=True, cwd=REPO)


def train(config: dict, scenario: str, run: Path, steps: int) -> Path:
    """Train (or resume) into `run`; returns the final checkpoint."""
    latest = run / "checkpoints" / "latest.pt"
    progress = run / "progress.csv"
    if progress.is_file() and latest.is_file():
        done = pd.read_csv(progress)["env_steps"].iloc[-1]
        if done >= steps:
            return latest
    command = ["train", "--scenario", scenario, "--algo", config["algo"], "--steps", str(steps)]
    command += ["--seed", str(config["seed"]), "--workers", str(config["workers"]), "--out", str(run)]
    command += ["--preset", config["preset"]]
    sh(*command, *(["--resume"] if latest.is_file() else []))
    return latest


def evaluate(config: dict, scenario: str, into: Path, checkpoint: Path | None) -> None:
    """Evaluate the checkpoint (or SUMO's driver) on the held-out seeds; keep the files the tables need."""
    if (into / "episodes.csv").is_file() and (into / "vehicles.csv.gz").is_file():
        return
    scratch = RUNS / "eval" / into.relative_to(RESULTS)
    shutil.rmtree(scratch, ignore_errors=True)
    source = ["--checkpoint", str(checkpoint)] if checkpoint else ["--policy", "sumo"]
    sh("evaluate", *source, "--scenario", scenario, "--episodes", str(config["eval_episodes"]),
       "--seed", str(config["eval_seed"]), "--gzip", "--out", str(scratch))  # fmt: skip
    into.mkdir(parents=True, exist_ok=True)
    for name in KEPT:  # episodes.csv last: its presence says the evaluation is complete
        shutil.copy(scratch / name, into / name)


def keep_run(run: Path, into: Path) -> None:
    into.mkdir(parents=True, exist_ok=True)
    shutil.copy(run / "checkpoints" / "latest.pt", into / "final_policy.pt")
    shutil.copy(run / "progress.csv", into / "progress.csv")
    shutil.copy(run / "config.json", into / "config.json")


def network_row(config: dict, network: dict) -> None:
    name, scenario = network["name"], scenario_argument(network["scenario"])
    into = RESULTS / "networks" / name
    if not (into / "final_policy.pt").is_file():
        run = RUNS / name
        train(config, scenario, run, config["steps"])
        keep_run(run, into)
    evaluate(config, scenario, into / "policy", into / "final_policy.pt")
    evaluate(config, scenario, into / "sumo", None)


def mixed(config: dict) -> None:
    mix = config["mixed"]
    by_name = {n["name"]: scenario_argument(n["scenario"]) for n in config["networks"]}
    into = RESULTS / "mixed" / str(config["seed"])
    if not (into / "final_policy.pt").is_file():
        run = RUNS / f"mixed-s{config['seed']}"
        train(config, "+".join(by_name[n] for n in mix["train"]), run, mix["steps"])
        keep_run(run, into)
    for name in mix["train"] + mix["held_out"]:
        evaluate(config, by_name[name], into / name, into / "final_policy.pt")


def success_gap(policy: pd.DataFrame, sumo: pd.DataFrame, rng: np.random.Generator) -> tuple[float, float, float]:
    """Policy minus SUMO's success (points), paired by traffic seed, with its 95 % bootstrap interval."""
    paired = policy.set_index("seed")["success_rate"].sub(sumo.set_index("seed")["success_rate"]).dropna()
    return intervals.over_episodes(100.0 * paired.to_numpy(), rng)


TRAINING_MINUTES = 15.0  # the target's limit for one network's training on this 2-core machine


def table_row(
    label: str,
    driver: str,
    frame: pd.DataFrame,
    rng: np.random.Generator,
    sumo: pd.DataFrame | None = None,
    run: Path | None = None,
    success_against: tuple[pd.DataFrame, float] | None = None,
) -> tuple[dict, str]:
    """One driver's row on one network: the csv row and the markdown line. sumo: SUMO's driver's
    episodes on the same seeds (None: this is SUMO's row); run: the training run's folder;
    success_against: the episodes the success target is paired with and the points it may fall short
    by (default: SUMO's driver, 0.5)."""
    cells, row = [], {"network": label, "driver": driver, "episodes": len(frame)}
    minutes = pd.read_csv(run / "progress.csv")["wall_s"].iloc[-1] / 60.0 if run else float("nan")
    row["training_min"] = minutes
    cells.append(f"{minutes:.1f}" if run else "")
    for key in MEASURES:
        values = frame[key].to_numpy(dtype=float) * (100.0 if key == "success_rate" else 1.0)
        mean, low, high = intervals.over_episodes(values, rng)
        row[key], row[f"{key}_low"], row[f"{key}_high"] = mean, low, high
        cells.append(f"{mean:.1f}" if key in ("success_rate", "throughput_veh_h") else f"{mean:.2f}")
    gap_text = target = ""
    if sumo is not None:
        gap, low, high = success_gap(frame, sumo, rng)
        row.update(success_gap=gap, success_gap_low=low, success_gap_high=high)
        gap_text = f"{gap:+.1f} [{low:+.1f}, {high:+.1f}]"
        per_episode = {k: (frame[k].mean(), sumo[k].mean()) for k in MEASURES}
        reference, margin = success_against if success_against is not None else (sumo, 0.5)
        target_gap = gap if reference is sumo else success_gap(frame, reference, rng)[0]
        met = {
            "success": target_gap >= -margin,
            "collisions": per_episode["av_collisions"][0] <= per_episode["av_collisions"][1] + 0.02,
            "deadlocks": per_episode["deadlocks"][0] <= per_episode["deadlocks"][1],
            "red runs": per_episode["red_light_violations"][0] <= per_episode["red_light_violations"][1],
            # the mixed policy's run trains on several networks, on twice the budget
            "time": success_against is not None or minutes <= TRAINING_MINUTES,
        }
        short = [k for k, ok in met.items() if not ok]
        target = row["target"] = "met" if not short else "short: " + ", ".join(short)
    return row, f"| {label} | {driver} | " + " | ".join(cells) + f" | {gap_text} | {target} |"


def tabulate(config: dict) -> None:
    rng = np.random.default_rng(0)
    header = ["network", "driver", "training min", *MEASURES.values()]
    lines = [
        "| " + " | ".join(header) + " | success vs SUMO (points, 95 % CI) | target |",
        "|" + "---|" * (len(header) + 2),
    ]
    rows = []
    for network in config["networks"]:
        folder = RESULTS / "networks" / network["name"]
        if not (folder / "policy" / "episodes.csv").is_file() or not (folder / "sumo" / "episodes.csv").is_file():
            continue
        sumo = pd.read_csv(folder / "sumo" / "episodes.csv")
        rows.append(table_row(network["name"], "SUMO", sumo, rng))
        policy = pd.read_csv(folder / "policy" / "episodes.csv")
        rows.append(table_row(network["name"], "SFDPO + shield", policy, rng, sumo, folder))
    mix = config["mixed"]
    folder = RESULTS / "mixed" / str(config["seed"])
    for name in mix["train"] + mix["held_out"]:
        own, sumo_file = folder / name / "episodes.csv", RESULTS / "networks" / name / "sumo" / "episodes.csv"
        if own.is_file() and sumo_file.is_file():
            sumo = pd.read_csv(sumo_file)
            if name in mix["train"]:  # within 1 point of the network's own policy
                own_policy = pd.read_csv(RESULTS / "networks" / name / "policy" / "episodes.csv")
                against, driver = (own_policy, 1.0), "mixed (trained on)"
            else:  # within 2 points of SUMO's driver
                against, driver = (sumo, 2.0), "mixed (zero-shot)"
            rows.append(table_row(name, driver, pd.read_csv(own), rng, sumo, folder, against))
    lines += [line for _, line in rows]
    (RESULTS / "networks.md").write_text("\n".join(lines + [""] + table_notes(config)) + "\n")
    pd.DataFrame([row for row, _ in rows]).to_csv(RESULTS / "networks.csv", index=False, float_format="%.6g")
    print("\n".join(lines))


def table_notes(config: dict) -> list[str]:
    mix, episodes, seeds = config["mixed"], config["eval_episodes"], config["eval_seed"]
    return [
        f"Per episode, {episodes} held-out traffic seeds ({seeds}..{seeds + episodes - 1}), the same for every driver",
        f"of a network; one training seed ({config['seed']}) per policy, {config['steps']:,} env steps "
        f"(the mixed policy {mix['steps']:,}, on {' + '.join(mix['train'])}). Success is the share of",
        "AVs that arrived, averaged over episodes; its gap to SUMO's driver is paired by traffic seed, with a",
        "95 % percentile-bootstrap interval over episodes (2,000 resamples). Delays are SUMO's time loss of",
        "arrived vehicles; training min is the run's wall time on this 2-core machine (other work may have",
        "shared it). Target: success at most 0.5 points under SUMO's (the mixed policy: at most 1 point under",
        "the network's own policy where it trained, 2 under SUMO's where it did not), collisions at most",
        f"SUMO's + 0.02, deadlocks and red runs at most SUMO's, training at most {TRAINING_MINUTES:.0f} minutes",
        "(the mixed policy's, on twice the budget, excepted). Written by experiments/networks/run.py --tabulate.",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=HERE / "config.toml")
    parser.add_argument("--only", nargs="*", default=None, help="these networks only (then tabulate)")
    parser.add_argument("--mixed", action="store_true", help="the mixed policy only (then tabulate)")
    parser.add_argument("--tabulate", action="store_true", help="only write the tables")
    args = parser.parse_args()
    config = tomllib.loads(args.config.read_text())
    refuse_test_seeds(config["eval_seed"], config["eval_episodes"], "the networks table")
    if not args.tabulate:
        if args.mixed:
            mixed(config)
        else:
            for network in config["networks"]:
                if args.only is None or network["name"] in args.only:
                    network_row(config, network)
            if args.only is None:
                mixed(config)
    tabulate(config)
    write_manifest(RESULTS, RESULTS / "manifest.csv")  # every committed run's settings and files, hashed


if __name__ == "__main__":
    main()
