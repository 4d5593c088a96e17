"""Reproduce Table 1 on the crossing: train each method on 3 seeds, evaluate each run's policy (the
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
    python experiments/table1/run.py --regimes   # both regimes' tables side by side (after both studies)

Runs whose results are committed under experiments/results/<scenario>/<method>/<seed>/ are skipped, so
the study can be spread over several sittings; each finished run is written there at once (the policy
the table shows, progress.csv, its evaluation with the big CSVs gzipped; experiments/results/
manifest.csv lists it). The
config's scenario names the table: table1.* for the crossing, table1-<scenario>.* for another; the
other policy's tables and other seeds' add -best / -final and -seed<N> (table1-best-seed9000.md).

A method trains with its defaults unless experiments/table1/configs/<algo>.toml exists (the tuning
study's best settings, experiments/tuning/run.py): its [algo_config] is merged under the study's
[algo_config] (the same for every method: the update passes per batch) and then the method's own, so
an ablation runs SFDPO's tuned settings with its switch.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
import tomllib
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import pandas as pd
import torch

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.metrics.episode import HEADLINE_METRICS
from sfdpo_sumo.metrics.manifest import write_manifest
from sfdpo_sumo.retired import RETIRED_TRAIN_CONFIG, without_retired

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
RESULTS = REPO / "experiments" / "results"
CONFIGS = HERE / "configs"  # tuned settings per algorithm, written by experiments/tuning/run.py
METRICS = HEADLINE_METRICS  # the figures every summary shows, timeouts included
# What a run contributes to the table: its final policy (the end of training), or best.pt, the
# trainer's pick by its 20-episode validation (which saturates early with the shield: experiments/notes/table1.md).
POLICIES = {
    "final": "each run's final policy (the end of training)",
    "best": "each run's best.pt (the trainer's validation)",
}


def cli(*args: str) -> list[str]:
    """The command line of `python -m sfdpo_sumo ARGS` with this interpreter."""
    return [sys.executable, "-m", "sfdpo_sumo", *args]


def sh(*args: str) -> None:
    subprocess.run(cli(*args), check=True, cwd=REPO)


def protocol_policy(config: dict) -> str:
    """The policy of each run the study's table shows: config.toml's `policy` (default "best")."""
    policy = config.get("policy", "best")
    if policy not in POLICIES:
        raise SystemExit(f"policy = {policy!r} in the study's config: use one of {', '.join(POLICIES)}")
    return policy


def eval_folder(config: dict, policy: str, eval_seed: int) -> str:
    """The folder of a run's evaluation: eval (best.pt) or eval-final, with -seed<N> on other traffic."""
    stem = "eval" if policy == "best" else f"eval-{policy}"
    return stem if eval_seed == config["eval_seed"] else f"{stem}-seed{eval_seed}"


def sumo_folder(config: dict, eval_seed: int) -> str:
    """SUMO's driver's evaluation on these seeds (it has no policy to choose)."""
    return eval_folder(config, "best", eval_seed)


def table_suffix(config: dict, policy: str, eval_seed: int) -> str:
    """The table name's suffix: none for the study's own table, -best / -final for the other policy,
    -seed<N> for other traffic."""
    parts = [policy] if policy != protocol_policy(config) else []
    if eval_seed != config["eval_seed"]:
        parts.append(f"seed{eval_seed}")
    return "".join(f"-{part}" for part in parts)


def policy_file(checkpoint: Path, target: Path) -> None:
    """Keep what evaluation needs (config, actor weights): a small file fit to commit."""
    state = torch.load(checkpoint, map_location="cpu", weights_only=True)
    keep = {k: state[k] for k in ("config", "actor", "obs_dim", "iteration", "env_steps", "agent_steps", "wall_s")}
    torch.save(keep, target)


def algo_config(method: dict, configs: Path = CONFIGS, study: dict | None = None) -> dict:
    """The method's settings: its algorithm's tuned [algo_config] (configs/<algo>.toml, if any), then
    the study's own [algo_config], the same for every method (the update passes per batch), then the
    method's algo_config; later wins on conflicts (an ablation keeps its switch)."""
    tuned = configs / f"{method['algo']}.toml"
    merged = tomllib.loads(tuned.read_text()).get("algo_config", {}) if tuned.exists() else {}
    shared = (study or {}).get("algo_config", {})
    return {**merged, **shared, **method.get("algo_config", {})}


def claim(run: Path) -> bool:
    """Take `run` for this process (a lock file beside it holding its pid), unless a live process
    holds it: two processes of a split study must never train into one folder. A lock whose process
    is gone (a killed study) is taken over, so the run resumes."""
    lock = run.with_name(run.name + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    try:
        descriptor = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        if lock_holder(run) is not None:
            return False
        lock.unlink(missing_ok=True)  # released meanwhile, or left by a process that is gone
        return claim(run)
    os.write(descriptor, str(os.getpid()).encode())
    os.close(descriptor)
    return True


def lock_holder(run: Path) -> int | None:
    """The live process that holds `run`'s lock (this one's pid included), or None: no lock, or its
    process is gone. A lock just created and not yet written counts as held (pid 0)."""
    try:
        holder = int(run.with_name(run.name + ".lock").read_text().strip() or 0)
    except (FileNotFoundError, ValueError):
        return None
    if holder == 0:
        return 0
    try:
        os.kill(holder, 0)  # signal 0: only asks whether the process exists
    except ProcessLookupError:
        return None
    except PermissionError:
        pass  # alive, another user's
    return holder


def release(run: Path) -> None:
    run.with_name(run.name + ".lock").unlink(missing_ok=True)


def evaluation_lock(out: Path) -> Path:
    """What an evaluation into `out` is claimed as: a path under the ignored runs/ tree, so that no lock
    file lands in the committed results folder."""
    return REPO / "runs" / "locks" / out.relative_to(REPO) if out.is_relative_to(REPO) else out


def run_folder(config: dict, name: str, seed: int) -> Path:
    """Where a run trains (one folder per scenario: the two regimes' studies share method names)."""
    return REPO / "runs" / "table1" / config["scenario"] / f"{name}-s{seed}"


def held_elsewhere(run: Path) -> bool:
    """Whether another live process holds `run`'s lock (claim), without taking it."""
    return lock_holder(run) not in (None, os.getpid())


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
    folder = RESULTS / config["scenario"] / name / str(seed)
    run = run_folder(config, name, seed)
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


def evaluate_args(
    config: dict, checkpoint: Path | None, eval_seed: int, out: Path, options: dict | None = None
) -> list[str]:
    """The `evaluate` command of one policy file (None: SUMO's driver) on the held-out seeds; options:
    scenario settings over the policy's own (a method's `eval_options`). The output folder comes last."""
    policy = ["--checkpoint", str(checkpoint)] if checkpoint is not None else ["--policy", "sumo"]
    settings = ["--set", *(f"{k}={json.dumps(v)}" for k, v in options.items())] if options else []
    return [
        "evaluate",
        *policy,
        "--scenario",
        config["scenario"],
        "--episodes",
        str(config["eval_episodes"]),
        "--seed",
        str(eval_seed),
        *settings,
        "--gzip",  # the committed tables read episodes.csv; the per-vehicle ones stay small
        "--out",
        str(out),
    ]


def evaluated(out: Path, episodes: int) -> bool:
    """Whether `out` holds a whole evaluation: `evaluate` appends episodes.csv episode by episode, so
    a killed one leaves fewer rows."""
    table = out / "episodes.csv"
    return table.exists() and len(pd.read_csv(table)) >= episodes


def evaluate_all(
    config: dict,
    eval_seed: int,
    policy: str,
    skip_evaluated: bool = False,
    jobs: int = 1,
    methods: list[str] | None = None,
    seeds: list[int] | None = None,
) -> None:
    """Every committed `policy` file (of `methods` and `seeds` only, if given) and SUMO's driver on the
    held-out seeds (skip_evaluated: only what has no evaluation yet), `jobs` evaluations at a time: each
    is one process with its own SUMO, and its results depend on its seeds alone, not on what runs
    beside it."""
    scenario = RESULTS / config["scenario"]
    commands = []
    for name in methods or config["methods"]:
        for seed in seeds or config["seeds"]:
            folder = scenario / name / str(seed)
            checkpoint = folder / f"{policy}_policy.pt"
            if held_elsewhere(run_folder(config, name, seed)):
                # Its trainer evaluates it once trained: a second evaluation into the same folder would
                # delete the first one's rows as it goes (evaluate starts each folder afresh).
                print(f"{name} seed {seed}: another process is training it; that one evaluates it")
            elif checkpoint.exists():
                out = folder / eval_folder(config, policy, eval_seed)
                commands.append(
                    evaluate_args(config, checkpoint, eval_seed, out, config["methods"][name].get("eval_options"))
                )
            elif folder.exists():
                print(f"warning: {_shown(folder)} has no {checkpoint.name}: its row leaves it out", file=sys.stderr)
    commands.append(evaluate_args(config, None, eval_seed, scenario / "sumo" / sumo_folder(config, eval_seed)))
    if skip_evaluated:
        commands = [c for c in commands if not evaluated(Path(c[-1]), config["eval_episodes"])]

    def claimed(command: list[str], runner: Callable[[list[str]], Any]) -> Any:
        """Run one evaluation unless another process of the study is running it (None then)."""
        out = Path(command[-1])
        lock = evaluation_lock(out)
        if not claim(lock):
            print(f"{_shown(out)}: another process is evaluating it, skipped")
            return None
        try:
            if skip_evaluated and evaluated(out, config["eval_episodes"]):
                return None  # it finished while this process waited
            return runner(command)
        finally:
            release(lock)

    if jobs <= 1:
        for command in commands:
            claimed(command, lambda c: sh(*c))
        return

    # In parallel the evaluations' progress bars would interleave: one line per finished one instead.
    def run(command: list[str]) -> subprocess.CompletedProcess | None:
        return claimed(command, lambda c: subprocess.run(cli(*c), cwd=REPO, capture_output=True, text=True))

    pool = ThreadPoolExecutor(max_workers=jobs)
    futures = {pool.submit(run, command): command for command in commands}
    try:
        for done, future in enumerate(as_completed(futures), start=1):
            result, out = future.result(), _shown(Path(futures[future][-1]))
            if result is None:
                continue
            if result.returncode != 0:
                sys.stderr.write(result.stderr[-2000:])
                raise SystemExit(f"error: the evaluation into {out} failed (above); rerun with --jobs 1")
            print(f"[{done}/{len(commands)}] {out}", flush=True)
    finally:  # a failure or Ctrl-C starts none of the queued evaluations
        pool.shutdown(wait=True, cancel_futures=True)


def _shown(path: Path) -> Path:
    """A path as the repository's, where it is in it."""
    return path.relative_to(REPO) if path.is_relative_to(REPO) else path


def tabulate(config: dict, policy: str | None = None, eval_seed: int | None = None) -> pd.DataFrame:
    """The table of every run's `policy` (default: the study's) evaluated on the seeds from `eval_seed`
    (default: the study's), with SUMO's driver's evaluation on the same seeds."""
    policy = policy or protocol_policy(config)
    eval_seed = config["eval_seed"] if eval_seed is None else eval_seed
    out_name, sumo_out = eval_folder(config, policy, eval_seed), sumo_folder(config, eval_seed)
    suffix = table_suffix(config, policy, eval_seed)
    rows = []
    per_traffic: dict[str, pd.Series] = {}  # each method's success per traffic seed, over its runs
    scenario = RESULTS / config["scenario"]
    for name in [*config["methods"], "sumo"]:
        per_seed, pooled = [], []
        seeds = config["seeds"] if name != "sumo" else ["-"]
        evaluation = sumo_out if name == "sumo" else out_name
        for seed in seeds:
            folder = scenario / name / str(seed) if name != "sumo" else scenario / "sumo"
            episodes = folder / evaluation / "episodes.csv"
            if not episodes.exists():
                continue
            if not evaluated(folder / evaluation, config["eval_episodes"]):
                # Being written by another process of the study, or killed: that process tabulates it.
                print(f"warning: {_shown(folder / evaluation)} is short of its episodes: its row leaves it out")
                continue
            frame_episodes = pd.read_csv(episodes)
            means = frame_episodes[list(METRICS)].mean()
            pooled.append(frame_episodes)
            if name != "sumo":
                last = pd.read_csv(folder / "progress.csv").iloc[-1]
                means["train_wall_s"], means["train_agent_steps"] = last["wall_s"], last["agent_steps"]
            per_seed.append(means)
        if not per_seed:
            continue
        frame = pd.DataFrame(per_seed)
        row = {"method": name, "runs": len(per_seed)}
        for column in frame:
            row[f"{column}_mean"] = frame[column].mean()
            row[f"{column}_std"] = frame[column].std(ddof=0)
        # Noise of the evaluation itself: the standard error of the mean over all episodes of the
        # method (every seed's), the yardstick for "the same figure on other traffic seeds".
        episodes_all = pd.concat(pooled)
        row["episodes"] = len(episodes_all)
        for metric in ("success_rate", "disparity_ratio", "deadlocks", "collisions"):
            values = episodes_all[metric].dropna()
            row[f"{metric}_se"] = values.std(ddof=1) / max(len(values), 1) ** 0.5
        row["disparity_ratio_median"] = episodes_all["disparity_ratio"].median()
        per_traffic[name] = success_by_traffic_seed(config, name, evaluation)
        paper = config.get("paper", {}).get(name, {})  # the paper's Table 1 is the crossing's alone
        for metric in ("success_rate", "disparity_ratio", "deadlocks"):
            row[f"paper_{metric}"] = paper.get(metric, float("nan"))
        rows.append(row)
    table = pd.DataFrame(rows)
    # Against SUMO's driver on the same traffic, seed by seed: the episodes' own difficulty (a queue
    # that times out every driver) cancels out, so this difference is far less noisy than the two se.
    if "sumo" in per_traffic:
        for index, name in table["method"].items():
            difference = (per_traffic[name] - per_traffic["sumo"]).dropna()
            if name != "sumo" and len(difference) > 1:
                table.loc[index, "success_vs_sumo"] = difference.mean()
                table.loc[index, "success_vs_sumo_se"] = difference.std(ddof=1) / len(difference) ** 0.5
    stem = table_name(config)
    table.to_csv(RESULTS / f"{stem}{suffix}.csv", index=False)
    _markdown(table, config, RESULTS / f"{stem}{suffix}.md", policy, eval_seed)
    _figure(table, RESULTS / f"{stem}{suffix}.png")
    return table


def write_tables(config: dict, policy: str, eval_seed: int) -> pd.DataFrame:
    """The table of `policy` on the seeds from `eval_seed` (tabulate); on other seeds than the study's
    also its -check.md: each figure's shift from the study's seeds, then SUMO's driver against the
    same policies over both sets of seeds."""
    table = tabulate(config, policy, eval_seed)
    stem, own = table_name(config), table_suffix(config, policy, config["eval_seed"])
    if eval_seed != config["eval_seed"] and (RESULTS / f"{stem}{own}.csv").exists():
        pooled = versus_sumo_pooled(
            config,
            [eval_folder(config, policy, config["eval_seed"]), eval_folder(config, policy, eval_seed)],
            [sumo_folder(config, config["eval_seed"]), sumo_folder(config, eval_seed)],
        )
        check = RESULTS / f"{stem}{table_suffix(config, policy, eval_seed)}-check.md"
        holdout_check(pd.read_csv(RESULTS / f"{stem}{own}.csv"), table, f"seeds from {eval_seed}", check, pooled)
    return table


def table_name(config: dict) -> str:
    """table1 for the crossing (the paper's Table 1), table1-<scenario> for another scenario; a config's
    `table` names a side study of the same runs (more training seeds), so it writes its own files."""
    if "table" in config:
        return config["table"]
    return "table1" if config["scenario"] == "crossing" else f"table1-{config['scenario']}"


def success_by_traffic_seed(config: dict, name: str, out_name: str) -> pd.Series:
    """A method's success rate per held-out traffic seed, averaged over its runs (empty: none evaluated)."""
    scenario = RESULTS / config["scenario"]
    folders = [scenario / "sumo"] if name == "sumo" else [scenario / name / str(seed) for seed in config["seeds"]]
    frames = [pd.read_csv(f / out_name / "episodes.csv") for f in folders if (f / out_name / "episodes.csv").exists()]
    if not frames:
        return pd.Series(dtype=float)
    return pd.concat(frames).groupby("seed")["success_rate"].mean()


def versus_sumo_pooled(config: dict, out_names: list[str], sumo_outs: list[str]) -> list[str]:
    """Markdown lines: each method's success against SUMO's driver seed by seed, over the traffic seeds
    of every evaluation named (the table's and the check's together: twice the episodes, so about
    1/sqrt(2) the standard error of either alone). sumo_outs: SUMO's driver's evaluations on the same
    seeds (sumo_folder)."""
    sumo = pd.concat([success_by_traffic_seed(config, "sumo", out) for out in sumo_outs])
    lines = [
        f"## Against SUMO's driver over both sets of traffic seeds ({', '.join(out_names)})",
        "",
        "The success rate's difference from SUMO's driver on the same traffic seed, averaged over the seeds "
        "of both evaluations (points; se: its standard error over those seeds; z = difference / se).",
        "",
        "| method | traffic seeds | vs SUMO | se | z |",
        "|---|---|---|---|---|",
    ]
    for name in config["methods"]:
        per_set = [success_by_traffic_seed(config, name, out) for out in out_names]
        if any(part.empty for part in per_set):
            continue  # not evaluated on every set: "both sets" would be one
        method = pd.concat(per_set)
        difference = (method - sumo).dropna()
        if len(difference) < 2:
            continue
        mean, se = 100 * difference.mean(), 100 * difference.std(ddof=1) / len(difference) ** 0.5
        lines.append(f"| {name} | {len(difference)} | {mean:+.2f} | {se:.2f} | {mean / se if se > 0 else 0.0:+.1f} |")
    return lines


def holdout_check(main: pd.DataFrame, other: pd.DataFrame, out_name: str, path: Path, appendix: list[str] = ()) -> None:
    """Each method's figures on other held-out seeds against the table's, in standard errors; then
    the lines of `appendix`."""
    lines = [
        f"# Table 1 figures on other held-out traffic ({out_name}) against the table's",
        "",
        "z = (other - table) / sqrt(se_table^2 + se_other^2), se the standard error over all the method's "
        "evaluation episodes; |z| < 2 reads as the same figure within noise.",
        "",
        "| method | metric | table | other seeds | z |",
        "|---|---|---|---|---|",
    ]
    merged = main.merge(other, on="method", suffixes=("_table", "_other"))
    for _, row in merged.iterrows():
        for metric in ("success_rate", "disparity_ratio", "deadlocks"):
            a, b = row[f"{metric}_mean_table"], row[f"{metric}_mean_other"]
            se = (row[f"{metric}_se_table"] ** 2 + row[f"{metric}_se_other"] ** 2) ** 0.5
            z = (b - a) / se if se > 0 else 0.0
            lines.append(f"| {row['method']} | {metric} | {a:.3f} | {b:.3f} | {z:+.1f} |")
    path.write_text("\n".join([*lines, *(["", *appendix] if appendix else [])]) + "\n")


def _cell(row, metric: str, digits: int, percent: bool = False) -> str:
    mean, std = row[f"{metric}_mean"], row[f"{metric}_std"]
    if percent:
        return f"{100 * mean:.1f} ± {100 * std:.1f}"
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def _paper(row: pd.Series, metric: str, scale: float = 1.0) -> str:
    """The paper's value of `metric` in a Table 1 row, formatted, or "" where the paper gives none."""
    return "" if pd.isna(row[f"paper_{metric}"]) else f"{scale * row[f'paper_{metric}']:.2f}"


def _markdown(table: pd.DataFrame, config: dict, path: Path, policy: str, eval_seed: int) -> None:
    side = f" ({config['table']}, a side study)" if "table" in config else ""
    paper = " Paper values (its Table 1) beside ours." if config.get("paper") else ""
    lines = [
        f"# Table 1 on the {config['scenario']}{side}",
        "",
        f"{POLICIES[policy].capitalize()} on held-out traffic seeds from {eval_seed}: {config['eval_episodes']} "
        f"episodes per run; mean ± std over {len(config['seeds'])} training seeds ({config['steps']} env steps each, "
        f"{config['workers']} workers).{paper}",
        "",
        "Success, disparity and the rest: mean ± std over training seeds of each run's episode mean; "
        "`se`: the standard error of the success rate over all the method's episodes (the evaluation's own "
        "noise); `median`: the median episode disparity ratio (the mean is pulled up by episodes in which an "
        "AV crashed early or stood); `vs SUMO`: the success rate's difference from SUMO's driver on the same "
        "traffic seeds, seed by seed (points, ± its standard error over the seeds).",
        "",
        "| method | success rate (%) | se | vs SUMO | paper | disparity ratio | median | paper | deadlocks / episode "
        "| paper | collisions / episode | timeouts / episode | AV travel time (s) | HV travel time (s) "
        "| training wall time (s) | agent-steps |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, row in table.iterrows():
        train = (
            (f"{row['train_wall_s_mean']:.0f}", f"{row['train_agent_steps_mean']:.0f}")
            if "train_wall_s_mean" in row and not pd.isna(row["train_wall_s_mean"])
            else ("", "")
        )
        versus = (
            f"{100 * row['success_vs_sumo']:+.2f} ± {100 * row['success_vs_sumo_se']:.2f}"
            if not pd.isna(row.get("success_vs_sumo", float("nan")))
            else ""
        )
        short = row["method"] != "sumo" and row["runs"] < len(config["seeds"])  # a run without the policy
        label = f"{row['method']} ({row['runs']} of {len(config['seeds'])} runs)" if short else row["method"]
        lines.append(
            f"| {label} | {_cell(row, 'success_rate', 1, True)} | {100 * row['success_rate_se']:.1f} | "
            f"{versus} | {_paper(row, 'success_rate', 100)} | {_cell(row, 'disparity_ratio', 2)} | "
            f"{row['disparity_ratio_median']:.2f} | {_paper(row, 'disparity_ratio')} | {_cell(row, 'deadlocks', 2)} | "
            f"{_paper(row, 'deadlocks')} | {_cell(row, 'collisions', 2)} | {_cell(row, 'timeouts', 2)} | "
            f"{_cell(row, 'mean_travel_time_av', 1)} | {_cell(row, 'mean_travel_time_hv', 1)} | "
            f"{train[0]} | {train[1]} |"
        )
    path.write_text("\n".join(lines) + "\n")


def _figure(table: pd.DataFrame, path: Path) -> None:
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


REGIMES = (HERE / "config.toml", HERE / "config-allav.toml")  # the crossing, then every vehicle an AV


def regimes_table(configs: tuple[Path, ...] = REGIMES) -> pd.DataFrame:
    """Both regimes' Table 1 side by side, with the paper's crossing figures: experiments/results/
    table1-regimes.{md,png}, from each study's table1*.csv (run its study or --eval first)."""
    frames = []
    for path in configs:
        config = tomllib.loads(path.read_text())
        table_file = RESULTS / f"{table_name(config)}.csv"
        if not table_file.exists():
            raise SystemExit(f"{table_file} is missing: run `python experiments/table1/run.py --config {path}` first")
        frame = pd.read_csv(table_file)
        frame["scenario"] = config["scenario"]
        frames.append(frame)
    table = pd.concat(frames, ignore_index=True)
    policies = " / ".join(dict.fromkeys(POLICIES[protocol_policy(tomllib.loads(path.read_text()))] for path in configs))
    scenarios = list(dict.fromkeys(table["scenario"]))
    methods = list(dict.fromkeys(table["method"]))
    paper = tomllib.loads(configs[0].read_text()).get("paper", {})
    header = ["method"]
    for scenario in scenarios:
        header += [f"{scenario}: {name}" for name in ("success (%)", "vs SUMO", "disparity", "deadlocks", "collisions")]
    header += ["paper: success (%)", "paper: disparity", "paper: deadlocks"]
    lines = [
        "# Table 1 in both regimes",
        "",
        f"Each regime's study (experiments/table1/README.md): 3 training seeds per method, {policies} on "
        "100 held-out traffic seeds from 5000. Success: mean ± std over the training seeds; "
        "`vs SUMO`: the success rate's difference from SUMO's driver on the same traffic seeds, seed by "
        "seed (points ± its standard error); disparity, deadlocks and collisions per episode: means over "
        "the training seeds. The paper reports the crossing only, with every vehicle a learning agent.",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for method in methods:
        cells = [method]
        for scenario in scenarios:
            row = table[(table["method"] == method) & (table["scenario"] == scenario)]
            if row.empty:
                cells += [""] * 5
                continue
            r = row.iloc[0]
            versus = r.get("success_vs_sumo", float("nan"))
            cells += [
                f"{100 * r['success_rate_mean']:.1f} ± {100 * r['success_rate_std']:.1f}",
                "" if pd.isna(versus) else f"{100 * versus:+.2f} ± {100 * r['success_vs_sumo_se']:.2f}",
                f"{r['disparity_ratio_mean']:.2f}",
                f"{r['deadlocks_mean']:.2f}",
                f"{r['collisions_mean']:.2f}",
            ]
        figures = paper.get(method, {})
        cells += [
            f"{100 * figures['success_rate']:.2f}" if "success_rate" in figures else "",
            f"{figures['disparity_ratio']:.2f}" if "disparity_ratio" in figures else "",
            f"{figures['deadlocks']:.2f}" if "deadlocks" in figures else "",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    (RESULTS / "table1-regimes.md").write_text("\n".join(lines) + "\n")
    _regimes_figure(table, scenarios, methods, paper, RESULTS / "table1-regimes.png")
    return table


def _regimes_figure(table: pd.DataFrame, scenarios: list, methods: list, paper: dict, path: Path) -> None:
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


def main() -> None:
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
        "--regimes", action="store_true", help="only write table1-regimes.{md,png} from both studies' tables"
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
    args = parser.parse_args()
    if args.regimes:
        print(
            regimes_table()[["scenario", "method", "runs", "success_rate_mean", "deadlocks_mean"]].to_string(
                index=False
            )
        )
        return
    config = tomllib.loads(args.config.read_text())
    unknown = set(args.methods or ()) - set(config["methods"])
    if unknown:
        raise SystemExit(
            f"--methods {' '.join(sorted(unknown))}: not in {args.config.name} ({', '.join(config['methods'])})"
        )
    if set(args.seeds or ()) - set(config["seeds"]):
        raise SystemExit(f"--seeds: {args.config.name} has seeds {config['seeds']}; the table reads only those")
    eval_seed = args.eval_seed if args.eval_seed is not None else config["eval_seed"]
    policy = args.policy or protocol_policy(config)
    if args.policy and not (args.eval or args.tabulate):
        raise SystemExit("--policy re-evaluates or tabulates the committed policies: use it with --eval or --tabulate")
    if args.jobs < 1:
        raise SystemExit(f"--jobs {args.jobs}: give 1 or more evaluations at a time")
    if not (args.eval or args.tabulate):
        for name in args.methods or config["methods"]:  # in the order asked for
            method = config["methods"][name]
            for seed in args.seeds or config["seeds"]:
                train_run(config, name, method, seed, commit=args.commit)
    if not args.tabulate:
        evaluate_all(
            config,
            eval_seed,
            policy,
            skip_evaluated=not args.eval,
            jobs=args.jobs,
            methods=args.methods if args.eval else None,
            seeds=args.seeds if args.eval else None,
        )
    table = write_tables(config, policy, eval_seed)
    write_manifest(RESULTS, RESULTS / "manifest.csv")  # every committed run's settings and files, hashed
    print(
        table[["method", "runs", "success_rate_mean", "disparity_ratio_mean", "deadlocks_mean"]].to_string(index=False)
    )


if __name__ == "__main__":
    main()
