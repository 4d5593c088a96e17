"""Table 1's study: where its runs and evaluations live, and the names of its tables.

Every other module of the runner reads `RESULTS` from here (a test moves it).
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pandas as pd
import torch

from sfdpo_sumo.metrics.episode import HEADLINE_METRICS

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
# The crossing, then every vehicle an AV, then every vehicle an AV at twice the demand.
REGIMES = (HERE / "config.toml", HERE / "config-allav.toml", HERE / "config-dense.toml")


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


def policy_source(config: dict, name: str) -> str:
    """The method whose runs hold `name`'s policies: its `policy_of` (a control row, which trains
    nothing and evaluates another row's policies with its own eval_options), else itself."""
    return config["methods"].get(name, {}).get("policy_of", name)


def table_name(config: dict) -> str:
    """table1 for the crossing (the paper's Table 1), table1-<scenario> for another scenario; a config's
    `table` names a side study of the same runs (more training seeds), so it writes its own files."""
    if "table" in config:
        return config["table"]
    return "table1" if config["scenario"] == "crossing" else f"table1-{config['scenario']}"


def run_folder(config: dict, name: str, seed: int) -> Path:
    """Where a run trains (one folder per scenario: the two regimes' studies share method names)."""
    return REPO / "runs" / "table1" / config["scenario"] / f"{name}-s{seed}"


def missing_runs(config: dict, policy: str) -> list[str]:
    """The rows' runs whose `policy` file is not committed ("ippo seed 3"), a control row's through
    the row that holds its policies: what the final tabulation would leave out."""
    scenario = RESULTS / config["scenario"]
    return [
        f"{name} seed {seed}"
        for name in config["methods"]
        for seed in config["seeds"]
        if not (scenario / policy_source(config, name) / str(seed) / f"{policy}_policy.pt").exists()
    ]


def refuse_unfinished(config: dict, policy: str, config_path: Path) -> None:
    """Stop, in one line, where a row lacks runs: the test set is read once, for the finished table,
    not row by row as the runs land."""
    missing = missing_runs(config, policy)
    if missing:
        listed = ", ".join(missing[:4]) + (", ..." if len(missing) > 4 else "")
        raise SystemExit(
            f"error: --final reads the frozen test set once, for the finished table, and {config['scenario']} "
            f"lacks {len(missing)} of its runs ({listed}); train them first "
            f"(python experiments/table1/run.py --config {shown(config_path)})"
        )


def evaluated(out: Path, episodes: int) -> bool:
    """Whether `out` holds a whole evaluation: `evaluate` appends episodes.csv episode by episode, so
    a killed one leaves fewer rows."""
    table = out / "episodes.csv"
    return table.exists() and len(pd.read_csv(table)) >= episodes


def shown(path: Path) -> Path:
    """A path as the repository's, where it is in it."""
    return path.relative_to(REPO) if path.is_relative_to(REPO) else path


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
