"""Table 1's tables, from the committed evaluations: each study's table1*.{csv,md,png}, the check on
other held-out seeds, and both regimes side by side."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pandas as pd
import study
from figures import regimes_figure, table_figure
from study import (
    METRICS,
    POLICIES,
    REGIMES,
    eval_folder,
    evaluated,
    protocol_policy,
    shown,
    sumo_folder,
    table_name,
    table_suffix,
)


def tabulate(config: dict, policy: str | None = None, eval_seed: int | None = None) -> pd.DataFrame:
    """The table of every run's `policy` (default: the study's) evaluated on the seeds from `eval_seed`
    (default: the study's), with SUMO's driver's evaluation on the same seeds."""
    policy = policy or protocol_policy(config)
    eval_seed = config["eval_seed"] if eval_seed is None else eval_seed
    out_name, sumo_out = eval_folder(config, policy, eval_seed), sumo_folder(config, eval_seed)
    suffix = table_suffix(config, policy, eval_seed)
    rows = []
    per_traffic: dict[str, pd.Series] = {}  # each method's success per traffic seed, over its runs
    scenario = study.RESULTS / config["scenario"]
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
                print(f"warning: {shown(folder / evaluation)} is short of its episodes: its row leaves it out")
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
    table.to_csv(study.RESULTS / f"{stem}{suffix}.csv", index=False)
    _markdown(table, config, study.RESULTS / f"{stem}{suffix}.md", policy, eval_seed)
    table_figure(table, study.RESULTS / f"{stem}{suffix}.png")
    return table


def write_tables(config: dict, policy: str, eval_seed: int) -> pd.DataFrame:
    """The table of `policy` on the seeds from `eval_seed` (tabulate); on other seeds than the study's
    also its -check.md: each figure's shift from the study's seeds, then SUMO's driver against the
    same policies over both sets of seeds."""
    table = tabulate(config, policy, eval_seed)
    stem, own = table_name(config), table_suffix(config, policy, config["eval_seed"])
    if eval_seed != config["eval_seed"] and (study.RESULTS / f"{stem}{own}.csv").exists():
        pooled = versus_sumo_pooled(
            config,
            [eval_folder(config, policy, config["eval_seed"]), eval_folder(config, policy, eval_seed)],
            [sumo_folder(config, config["eval_seed"]), sumo_folder(config, eval_seed)],
        )
        check = study.RESULTS / f"{stem}{table_suffix(config, policy, eval_seed)}-check.md"
        holdout_check(pd.read_csv(study.RESULTS / f"{stem}{own}.csv"), table, f"seeds from {eval_seed}", check, pooled)
    return table


def success_by_traffic_seed(config: dict, name: str, out_name: str) -> pd.Series:
    """A method's success rate per held-out traffic seed, averaged over its runs (empty: none evaluated)."""
    scenario = study.RESULTS / config["scenario"]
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


def regimes_table(configs: tuple[Path, ...] = REGIMES) -> pd.DataFrame:
    """Both regimes' Table 1 side by side, with the paper's crossing figures: experiments/results/
    table1-regimes.{md,png}, from each study's table1*.csv (run its study or --eval first)."""
    frames = []
    for path in configs:
        config = tomllib.loads(path.read_text())
        table_file = study.RESULTS / f"{table_name(config)}.csv"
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
    (study.RESULTS / "table1-regimes.md").write_text("\n".join(lines) + "\n")
    regimes_figure(table, scenarios, methods, paper, study.RESULTS / "table1-regimes.png")
    return table
