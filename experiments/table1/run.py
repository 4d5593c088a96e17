"""Reproduce Table 1 on the crossing: train each method on 5 seeds, evaluate each run's policy (the
config's `policy`: the end of training, or the trainer's best.pt) on held-out traffic, add the sumo
policy as reference, and write experiments/results/table1.{csv,md,png}.

    python experiments/table1/run.py            # train what is missing, evaluate, tabulate (make table1)
    python experiments/table1/run.py --eval     # re-evaluate the committed policies only (make table1-eval)
    python experiments/table1/run.py --eval --eval-seed 9000   # ... on other held-out traffic
    python experiments/table1/run.py --eval --policy best      # ... the other policy, where a run has it
    python experiments/table1/run.py --eval --eval-seed 9000 --methods sfdpo-shield   # ... of these methods
    python experiments/table1/run.py --tabulate                # only the tables, from the committed evaluations
    python experiments/table1/run.py --methods ippo copo       # train only these (then evaluate, tabulate all)
    python experiments/table1/run.py --methods copo --seeds 2 1   # ... and only these seeds: split a study
    python experiments/table1/run.py --config experiments/table1/config-allav.toml   # another scenario
    python experiments/table1/run.py --regimes   # the three regimes' tables side by side
    python experiments/table1/run.py --final     # the final tabulation, on the frozen test set (seed_sets.py)

Runs whose results are committed under experiments/results/<scenario>/<method>/<seed>/ are skipped, so
the study can be spread over several sittings; each finished run is written there at once (the policy
the table shows, progress.csv, its evaluation with the big CSVs gzipped; listed in experiments/results/
manifest.csv). The config's scenario names the table: table1.* for the crossing, table1-<scenario>.*
for another; the other policy's and other seeds' add -best / -final and -seed<N> (table1-best-seed9000.md).

A method trains with its defaults unless experiments/table1/configs/<algo>.toml exists (the tuning
study's best settings, experiments/tuning/run.py): its [algo_config] is merged under the study's
[algo_config] (the same for every method: the update passes per batch) and then the method's own, so
an ablation runs SFDPO's tuned settings with its switch.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the runner's own modules beside it
sys.path.insert(1, str(Path(__file__).resolve().parents[1]))  # experiments/: the seed sets

import study  # noqa: E402
from evaluations import evaluate_all, evaluate_args  # noqa: E402
from locks import claim, release  # noqa: E402
from seed_sets import TEST_FIRST, refuse_test_seeds  # noqa: E402
from study import (  # noqa: E402
    HERE,
    POLICIES,
    REPO,
    algo_config,
    eval_folder,
    policy_file,
    protocol_policy,
    sh,
)
from tabulation import regimes_table, tabulate  # noqa: E402

from sfdpo_sumo.errors import UserError  # noqa: E402
from sfdpo_sumo.metrics.manifest import write_manifest  # noqa: E402
from sfdpo_sumo.retired import RETIRED_TRAIN_CONFIG, without_retired  # noqa: E402


def refuse_other_settings(saved: dict, where: Path, algo_settings: dict, env_options: dict) -> None:
    """A run left by another version of the study (other tuned settings, other options; `saved`: its
    training config) would be resumed with its own settings, or tabled as if it were this study's:
    stop, rather than put its policy in this table."""
    env_saved = saved.get("env_options", {})
    if saved.get("algo_config", {}) != algo_settings or any(env_saved.get(k) != v for k, v in env_options.items()):
        raise SystemExit(
            f"{where} holds a run with other settings than this study's ({saved.get('algo_config')}, "
            f"{env_saved}); move it away (committed results: under experiments/results/archive/) to train "
            "this run afresh"
        )


def train_run(config: dict, name: str, method: dict, seed: int, commit: bool = False) -> None:
    if "policy_of" in method:
        return  # a control row: it evaluates another row's policies (evaluate_all)
    folder = study.RESULTS / config["scenario"] / name / str(seed)
    run = study.run_folder(config, name, seed)
    # Done when the policy the table shows is committed: a run committed with best.pt alone is
    # trained again (the same seed and settings) for its final policy.
    done = folder / f"{protocol_policy(config)}_policy.pt"
    if done.exists():
        # Side studies share method folders with Table 1: a committed run must be what this study
        # would train, or its row would show another protocol under this one's name.
        saved = torch.load(done, map_location="cpu", weights_only=True)["config"]
        refuse_other_settings(saved, folder, algo_config(method, study=config), method.get("env_options", {}))
        print(f"{name} seed {seed}: committed, skipped")
        return
    if not claim(run):
        print(f"{name} seed {seed}: another process is training it, skipped")
        return
    try:
        if not done.exists():  # it may have finished while this one waited
            _train_and_evaluate(config, name, method, seed, folder, run, commit)
    finally:
        release(run)


def commit_evaluation(out: Path, scenario: str) -> None:
    """Commit an evaluation no run commits (control rows, SUMO's driver, --eval), where it changed."""
    if subprocess.run(["git", "status", "--porcelain", "--", str(out)], cwd=REPO, capture_output=True).stdout:
        commit_folder(out, f"Table 1 ({scenario}): {out.relative_to(study.RESULTS / scenario)} evaluated")


def commit_folder(folder: Path, message: str, tries: int = 5) -> None:
    """git-commit one run's folder alone: studies run as several processes commit side by side, so only
    this folder's paths go in, and a commit that meets another's index lock is retried."""
    for attempt in range(tries):
        added = subprocess.run(["git", "add", str(folder)], cwd=REPO)
        done = (
            added.returncode == 0
            and subprocess.run(["git", "commit", "-q", "-m", message, "--", str(folder)], cwd=REPO).returncode == 0
        )
        if done:
            return
        time.sleep(2 + attempt)
    raise SystemExit(f"error: could not git-commit {folder}; commit it by hand (git add {folder} && git commit)")


def _train_and_evaluate(
    config: dict, name: str, method: dict, seed: int, folder: Path, run: Path, commit: bool
) -> None:
    try:  # a retired trainer setting in the method's table: refused unless at its retired value
        without_retired({k: v for k, v in method.items() if k in RETIRED_TRAIN_CONFIG}, RETIRED_TRAIN_CONFIG, name)
    except UserError as error:
        raise SystemExit(f"error: {error}") from None
    args = [
        "train",
        "--preset",
        "bare",  # a method's settings are its env_options, all of them (data, in the study's config)
        "--scenario",
        config["scenario"],
        "--algo",
        method["algo"],
        "--seed",
        str(seed),
        "--steps",
        str(config["steps"]),
        "--workers",
        str(config["workers"]),
        "--steps-per-iteration",
        str(config["steps_per_iteration"]),
        "--out",
        str(run),
    ]
    settings = algo_config(method, study=config)
    if settings:
        args += ["--algo-set", *(f"{k}={json.dumps(v)}" for k, v in settings.items())]
    if method.get("env_options"):  # scenario settings of this method's runs; evaluation reads them from the policy
        args += ["--set", *(f"{k}={json.dumps(v)}" for k, v in method["env_options"].items())]
    if (run / "checkpoints" / "latest.pt").exists():
        saved = json.loads((run / "config.json").read_text())["config"]
        refuse_other_settings(saved, run, settings, method.get("env_options", {}))
        args.append("--resume")
    sh(*args)
    folder.mkdir(parents=True, exist_ok=True)
    for stale in folder.glob("eval*"):  # a run trained again: evaluations of its earlier policies go
        if stale.is_dir():
            shutil.rmtree(stale)
    shutil.copy(run / "progress.csv", folder / "progress.csv")
    # Only the policy the table shows: where validation saturates early (the shield rows), best.pt is
    # its first validation's policy, 10,000 of 150,000 env steps in (experiments/notes/table1.md).
    policy = protocol_policy(config)
    policy_file(run / "checkpoints" / ("best.pt" if policy == "best" else "latest.pt"), folder / f"{policy}_policy.pt")
    sh(
        *evaluate_args(
            config,
            folder / f"{policy}_policy.pt",
            config["eval_seed"],
            folder / eval_folder(config, policy, config["eval_seed"]),
            method.get("eval_options"),
        )
    )
    if commit:  # a study spread over sittings keeps every finished run, whatever stops it later
        commit_folder(folder, f"Table 1 ({config['scenario']}): {name} seed {seed} trained and evaluated")


def final_eval_seed(args: argparse.Namespace, config: dict) -> int:
    """The first traffic seed to evaluate or tabulate on: the frozen test set's with --final (the main
    studies only), else --eval-seed or the config's, which must stay clear of the test set."""
    if args.final:
        if args.eval_seed is not None or "table" in config:
            raise SystemExit(
                "--final evaluates a main study (config.toml, config-allav.toml, config-dense.toml) on the test set; "
                "give it no --eval-seed, and no side study's config"
            )
        study.refuse_unfinished(config, protocol_policy(config), args.config)
        return TEST_FIRST
    eval_seed = args.eval_seed if args.eval_seed is not None else config["eval_seed"]
    refuse_test_seeds(eval_seed, config["eval_episodes"], "Table 1's runner without --final")
    return eval_seed


def parse_arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--eval", action="store_true", help="only re-evaluate the committed policies")
    parser.add_argument("--eval-seed", type=int, default=None, help="first held-out traffic seed (default: config)")
    parser.add_argument("--commit", action="store_true", help="git-commit each run's results as it finishes")
    parser.add_argument(
        "--methods",
        nargs="*",
        help="train only these methods, in this order (default: all of the config's); with --eval: "
        "re-evaluate only these (and SUMO's driver)",
    )
    parser.add_argument(
        "--seeds", nargs="*", type=int, help="train (with --eval: re-evaluate) only these seeds (default: all)"
    )
    parser.add_argument(
        "--config", type=Path, default=HERE / "config.toml", help="the study (default: the crossing's config.toml)"
    )
    parser.add_argument(
        "--regimes",
        action="store_true",
        help="only write table1-regimes.{md,png} from the regimes' tables (with --final: the test set's)",
    )
    parser.add_argument(
        "--policy",
        choices=sorted(POLICIES),
        help="with --eval: evaluate and tabulate this policy of each run (default: the config's `policy`); "
        "the other one's tables add -best / -final to their names",
    )
    parser.add_argument(
        "--tabulate",
        action="store_true",
        help="only write the tables from the committed evaluations (with --policy / --eval-seed: theirs)",
    )
    parser.add_argument(
        "--jobs", type=int, default=1, help="evaluations at a time, each its own process and SUMO (default 1)"
    )
    parser.add_argument(
        "--final",
        action="store_true",
        help="the final tabulation: evaluate the committed policies on the frozen test set "
        "(experiments/seed_sets.py), which nothing else reads, and write its tables",
    )
    return parser.parse_args()


def check_arguments(args: argparse.Namespace, config: dict) -> None:
    """One line and exit for a choice the study does not have."""
    unknown = set(args.methods or ()) - set(config["methods"])
    if unknown:
        raise SystemExit(
            f"--methods {' '.join(sorted(unknown))}: not in {args.config.name} ({', '.join(config['methods'])})"
        )
    if set(args.seeds or ()) - set(config["seeds"]):
        raise SystemExit(f"--seeds: {args.config.name} has seeds {config['seeds']}; the table reads only those")
    if args.policy and not (args.eval or args.tabulate):
        raise SystemExit("--policy re-evaluates or tabulates the committed policies: use it with --eval or --tabulate")
    if args.jobs < 1:
        raise SystemExit(f"--jobs {args.jobs}: give 1 or more evaluations at a time")


def main() -> None:
    args = parse_arguments()
    if args.regimes:  # with --final: the test set's tables
        table = regimes_table(eval_seed=TEST_FIRST if args.final else None)
        print(table[["scenario", "method", "runs", "success_rate_iqm", "collisions_iqm"]].to_string(index=False))
        return
    config = tomllib.loads(args.config.read_text())
    check_arguments(args, config)
    eval_seed = final_eval_seed(args, config)
    policy = args.policy or protocol_policy(config)
    if not (args.eval or args.tabulate or args.final):
        for name in args.methods or config["methods"]:  # in the order asked for
            method = config["methods"][name]
            for seed in args.seeds or config["seeds"]:
                train_run(config, name, method, seed, commit=args.commit)
    if not args.tabulate:
        evaluate_all(
            config,
            eval_seed,
            policy,
            skip_evaluated=not (args.eval or args.final),
            jobs=args.jobs,
            methods=args.methods if args.eval else None,
            seeds=args.seeds if args.eval else None,
            on_done=(lambda out: commit_evaluation(out, config["scenario"])) if args.commit else None,
        )
    table = tabulate(config, policy, eval_seed)
    write_manifest(study.RESULTS, study.RESULTS / "manifest.csv")  # every committed run's settings and files, hashed
    print(
        table[["method", "runs", "success_rate_mean", "disparity_ratio_mean", "deadlocks_mean"]].to_string(index=False)
    )


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:  # the trainer has saved its checkpoint by now
        print(
            "interrupted: run the same command again to go on (committed runs are skipped, one in training resumes)",
            file=sys.stderr,
        )
        sys.exit(130)
