"""Table 1's evaluations: every committed policy and SUMO's driver on the held-out seeds, some at a
time, each one process with its own SUMO."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import study
from locks import claim, evaluation_lock, held_elsewhere, release
from study import REPO, cli, eval_folder, evaluated, sh, shown, sumo_folder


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


def evaluate_all(
    config: dict,
    eval_seed: int,
    policy: str,
    skip_evaluated: bool = False,
    jobs: int = 1,
    methods: list[str] | None = None,
    seeds: list[int] | None = None,
    on_done: Callable[[Path], None] | None = None,
) -> list[Path]:
    """Every committed `policy` file (of `methods` and `seeds` only, if given) and SUMO's driver on the
    held-out seeds (skip_evaluated: only what has no evaluation yet), `jobs` evaluations at a time: each
    is one process with its own SUMO, and its results depend on its seeds alone, not on what runs
    beside it. on_done(folder): after each evaluation that succeeded (the runner's commit, so a long
    re-evaluation keeps what it finished). Returns the folders this process evaluated."""
    commands = evaluation_commands(config, eval_seed, policy, methods, seeds)
    if skip_evaluated:
        commands = [c for c in commands if not evaluated(Path(c[-1]), config["eval_episodes"])]

    ran: list[Path] = []

    def claimed(command: list[str], runner: Callable[[list[str]], Any]) -> Any:
        """Run one evaluation unless another process of the study is running it (None then)."""
        out = Path(command[-1])
        lock = evaluation_lock(out)
        if not claim(lock):
            print(f"{shown(out)}: another process is evaluating it, skipped")
            return None
        try:
            if skip_evaluated and evaluated(out, config["eval_episodes"]):
                return None  # it finished while this process waited
            result = runner(command)
            ran.append(out)
            if on_done is not None and getattr(result, "returncode", 0) == 0:
                on_done(out)
            return result
        finally:
            release(lock)

    if jobs <= 1:
        for command in commands:
            claimed(command, lambda c: sh(*c))
        return ran
    # In parallel the evaluations' progress bars would interleave: one line per finished one instead.
    run_parallel(
        commands,
        jobs,
        lambda c: claimed(c, lambda c: subprocess.run(cli(*c), cwd=REPO, capture_output=True, text=True)),
    )
    return ran


def evaluation_commands(
    config: dict, eval_seed: int, policy: str, methods: list[str] | None, seeds: list[int] | None
) -> list[list[str]]:
    """The evaluate commands of every committed `policy` file of the methods and seeds, SUMO's driver last."""
    scenario = study.RESULTS / config["scenario"]
    commands = []
    for name in methods or config["methods"]:
        for seed in seeds or config["seeds"]:
            folder = scenario / name / str(seed)
            source = study.policy_source(config, name)
            checkpoint = scenario / source / str(seed) / f"{policy}_policy.pt"
            if held_elsewhere(study.run_folder(config, source, seed)):
                # Its trainer evaluates it once trained: a second evaluation into the same folder would
                # delete the first one's rows as it goes (evaluate starts each folder afresh).
                print(f"{name} seed {seed}: another process is training it; that one evaluates it")
            elif checkpoint.exists():
                out = folder / eval_folder(config, policy, eval_seed)
                commands.append(
                    evaluate_args(config, checkpoint, eval_seed, out, config["methods"][name].get("eval_options"))
                )
            elif checkpoint.parent.exists():
                where = shown(checkpoint.parent)
                print(f"warning: {where} has no {checkpoint.name}: {name}'s row leaves it out", file=sys.stderr)
    commands.append(evaluate_args(config, None, eval_seed, scenario / "sumo" / sumo_folder(config, eval_seed)))
    return commands


def run_parallel(
    commands: list[list[str]], jobs: int, run: Callable[[list[str]], subprocess.CompletedProcess | None]
) -> None:
    """`run` each command, `jobs` at a time, one line per finished one; the first failure stops the rest."""
    pool = ThreadPoolExecutor(max_workers=jobs)
    futures = {pool.submit(run, command): command for command in commands}
    try:
        for done, future in enumerate(as_completed(futures), start=1):
            result, out = future.result(), shown(Path(futures[future][-1]))
            if result is None:
                continue
            if result.returncode != 0:
                sys.stderr.write(result.stderr[-2000:])
                raise SystemExit(f"error: the evaluation into {out} failed (above); rerun with --jobs 1")
            print(f"[{done}/{len(commands)}] {out}", flush=True)
    finally:  # a failure or Ctrl-C starts none of the queued evaluations
        pool.shutdown(wait=True, cancel_futures=True)
