"""Table 1's tables, from the committed evaluations: each study's table1*.{csv,md,png} with its
comparisons (-comparisons.csv), and the regimes side by side. Statistics: metrics/intervals.py."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pandas as pd
import study
from figures import profiles_figure, regimes_figure, table_figure
from study import (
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

from sfdpo_sumo.metrics import intervals
from sfdpo_sumo.metrics.episode import av_hv_disparity, persona_disparity

# Each run's mean over its episodes of these, tabled as the IQM over runs with its interval
# (metrics/intervals.py). Evaluations from before a measure existed leave its cells empty.
ROW_METRICS = (
    "success_rate",
    "persona_disparity",
    "av_hv_disparity",
    "disparity_ratio",
    "av_standoffs",  # standoffs that hold an AV: those among SUMO's drivers alone are not the AVs' doing
    "deadlocks",
    "collisions",
    "timeouts",
    "red_light_violations",
    "mean_travel_time_av",
    "mean_travel_time_hv",
)
# What a comparison of two rows shows, and which way is better.
COMPARED = {"success_rate": True, "collisions": False, "persona_disparity": False, "av_standoffs": False}


def tabulate(config: dict, policy: str | None = None, eval_seed: int | None = None) -> pd.DataFrame:
    """The table of every run's `policy` (default: the study's) evaluated on the seeds from `eval_seed`
    (default: the study's), with SUMO's driver's evaluation on the same seeds."""
    policy = policy or protocol_policy(config)
    eval_seed = config["eval_seed"] if eval_seed is None else eval_seed
    out_name, sumo_out = eval_folder(config, policy, eval_seed), sumo_folder(config, eval_seed)
    suffix = table_suffix(config, policy, eval_seed)
    rows = []
    scores: dict[str, pd.DataFrame] = {}  # each row's per-run means
    for name in [*config["methods"], "sumo"]:
        per_seed, pooled = _run_scores(config, name, sumo_out if name == "sumo" else out_name)
        if per_seed:
            scores[name] = pd.DataFrame(per_seed)
            rows.append(_row(config, name, scores[name], pd.concat(pooled)))
    table = pd.DataFrame(rows)
    _versus_sumo(table, scores)
    comparisons = compare_rows(config, scores)
    stem = table_name(config)
    table.to_csv(study.RESULTS / f"{stem}{suffix}.csv", index=False)
    comparisons.to_csv(study.RESULTS / f"{stem}{suffix}-comparisons.csv", index=False)
    _markdown(table, comparisons, config, study.RESULTS / f"{stem}{suffix}.md", policy, eval_seed)
    table_figure(table, study.RESULTS / f"{stem}{suffix}.png")
    profiles_figure(scores, study.RESULTS / f"{stem}{suffix}-profiles.png")
    return table


def _run_scores(config: dict, name: str, evaluation: str) -> tuple[list[pd.Series], list[pd.DataFrame]]:
    """A row's complete evaluations: each run's means (with its training's wall time and agent steps)
    and its episodes."""
    scenario = study.RESULTS / config["scenario"]
    per_seed, pooled = [], []
    for seed in config["seeds"] if name != "sumo" else ["-"]:
        folder = scenario / name / str(seed) if name != "sumo" else scenario / "sumo"
        episodes = folder / evaluation / "episodes.csv"
        if not episodes.exists():
            continue
        if not evaluated(folder / evaluation, config["eval_episodes"]):
            # Being written by another process of the study, or killed: that process tabulates it.
            print(f"warning: {shown(folder / evaluation)} is short of its episodes: its row leaves it out")
            continue
        frame_episodes = pd.read_csv(episodes)
        means = frame_episodes.reindex(columns=list(ROW_METRICS)).mean()
        means.update(pd.Series(pooled_fairness(folder / evaluation), dtype=float))
        pooled.append(frame_episodes)
        trained = scenario / study.policy_source(config, name) / str(seed) / "progress.csv"
        if name != "sumo" and trained.exists():
            last = pd.read_csv(trained).iloc[-1]
            means["train_wall_s"], means["train_agent_steps"] = last["wall_s"], last["agent_steps"]
        per_seed.append(means)
    return per_seed, pooled


def _row(config: dict, name: str, frame: pd.DataFrame, episodes: pd.DataFrame) -> dict:
    """One row of the table: each measure's mean and spread over runs, and the IQM with its interval."""
    row = {"method": name, "runs": len(frame), "episodes": len(episodes)}
    for column in frame:
        row[f"{column}_mean"] = frame[column].mean()
        row[f"{column}_std"] = frame[column].std(ddof=0)
        if column in ROW_METRICS and frame[column].notna().all():
            estimate = intervals.iqm(frame[column].tolist())
            row[f"{column}_iqm"], row[f"{column}_low"], row[f"{column}_high"] = (
                estimate.point,
                estimate.low,
                estimate.high,
            )
    row["disparity_ratio_median"] = episodes["disparity_ratio"].median()
    paper = config.get("paper", {}).get(name, {})  # the paper's Table 1 is the crossing's alone
    for metric in ("success_rate", "disparity_ratio", "deadlocks"):
        row[f"paper_{metric}"] = paper.get(metric, float("nan"))
    return row


def _versus_sumo(table: pd.DataFrame, scores: dict[str, pd.DataFrame]) -> None:
    """Each row's success against SUMO's driver on the same traffic seeds: the difference of the IQMs,
    over the runs (columns success_vs_sumo*)."""
    if "sumo" not in scores:
        return
    for index, name in table["method"].items():
        if name != "sumo":
            gap = intervals.difference(scores[name]["success_rate"].tolist(), scores["sumo"]["success_rate"].tolist())
            table.loc[index, ["success_vs_sumo", "success_vs_sumo_low", "success_vs_sumo_high"]] = (
                gap.point,
                gap.low,
                gap.high,
            )


def pooled_fairness(evaluation: Path) -> dict[str, float]:
    """A run's persona and AV/HV disparities over all its episodes' vehicles at once (vehicles.csv):
    an episode holds one to three AVs of each persona on the crossing, and the mean of per-episode
    ratios of such small groups' means sits well above 1 for any driver (SUMO's driver: 1.38 per
    episode against 1.08 pooled). Empty for an evaluation from before vehicles.csv had personas."""
    for name in ("vehicles.csv", "vehicles.csv.gz"):
        if (evaluation / name).exists():
            vehicles = pd.read_csv(evaluation / name)
            break
    else:
        return {}
    if "persona" not in vehicles:
        return {}
    arrived = vehicles[vehicles["outcome"] == "arrived"]
    avs = arrived[arrived["kind"] == "av"].to_dict("records")
    hvs = arrived[arrived["kind"] == "hv"].to_dict("records")
    return {"persona_disparity": persona_disparity(avs), "av_hv_disparity": av_hv_disparity(avs, hvs)}


def compare_rows(config: dict, scores: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """The config's `comparisons` ([better, other] pairs of rows): for each measure of COMPARED, the
    difference of their IQMs and the probability that a run of the first is better, with intervals."""
    rows = []
    for first, second in config.get("comparisons", []):
        if first not in scores or second not in scores:
            continue
        row: dict = {"first": first, "second": second}
        for metric, higher_is_better in COMPARED.items():
            x, y = scores[first][metric], scores[second][metric]
            if x.isna().any() or y.isna().any():
                continue  # not measured by one of the two rows' evaluations
            for key, estimate in (
                ("difference", intervals.difference(x.tolist(), y.tolist())),
                ("improvement", intervals.improvement(x.tolist(), y.tolist(), higher_is_better)),
            ):
                row[f"{metric}_{key}"], row[f"{metric}_{key}_low"], row[f"{metric}_{key}_high"] = (
                    estimate.point,
                    estimate.low,
                    estimate.high,
                )
        rows.append(row)
    return pd.DataFrame(rows)


def _cell(row: pd.Series, metric: str, digits: int, scale: float = 1.0) -> str:
    """'IQM [low, high]' of a row's runs; empty where the row's evaluations lack the measure."""
    if pd.isna(row.get(f"{metric}_iqm", float("nan"))):
        return ""
    if row["method"] == "sumo":  # no training seeds: its one score
        return f"{scale * row[f'{metric}_iqm']:.{digits}f}"
    return intervals.Interval(row[f"{metric}_iqm"], row[f"{metric}_low"], row[f"{metric}_high"]).cell(scale, digits)


def _paper(row: pd.Series, metric: str, scale: float = 1.0) -> str:
    """The paper's value of `metric` in a Table 1 row, formatted, or "" where the paper gives none."""
    return "" if pd.isna(row[f"paper_{metric}"]) else f"{scale * row[f'paper_{metric}']:.2f}"


def _label(row: pd.Series, config: dict) -> str:
    """The row's name, with how many of its runs it holds where it holds fewer than the study's."""
    short = row["method"] != "sumo" and row["runs"] < len(config["seeds"])
    return f"{row['method']} ({row['runs']} of {len(config['seeds'])} runs)" if short else row["method"]


CONVENTION = (
    "Each cell: the interquartile mean (IQM) over the row's training runs of each run's mean over the "
    "episodes, with its 95 % stratified-bootstrap confidence interval over runs (rliable; "
    "sfdpo_sumo/metrics/intervals.py). Every run is evaluated on the same traffic seeds, so differences "
    "are paired by traffic seed; SUMO's driver has no training seeds (one score, no interval)."
)


def _markdown(
    table: pd.DataFrame, comparisons: pd.DataFrame, config: dict, path: Path, policy: str, eval_seed: int
) -> None:
    side = f" ({config['table']}, a side study)" if "table" in config else ""
    paper = " Paper values (its Table 1) beside ours." if config.get("paper") else ""
    controls = [n for n, m in config["methods"].items() if "policy_of" in m]
    control = (
        f" {', '.join(controls)}: another row's policies, trained without the shield, evaluated with it "
        "(`policy_of`, `eval_options`): what the shield adds to a policy that did not learn with it."
        if controls
        else ""
    )
    lines = [
        f"# Table 1 on the {config['scenario']}{side}",
        "",
        f"{POLICIES[policy].capitalize()} on held-out traffic seeds from {eval_seed}: {config['eval_episodes']} "
        f"episodes per run, {len(config['seeds'])} training seeds per row ({config['steps']} env steps each, "
        f"{config['workers']} workers).{paper}{control}",
        "",
        CONVENTION + " `vs SUMO`: the success rate's difference from SUMO's driver (points). Persona disparity: the "
        "highest over the lowest persona's mean travel-time index (1 = equal treatment); AV/HV: the AVs' "
        "travel-time index over the HVs' on the same movements; both over each run's episodes pooled; speed "
        "disparity: the highest over the lowest AV mean speed of an episode (the measure the paper's Table 1 "
        "names disparity); docs/outputs.md.",
        "",
        "| method | success rate (%) | vs SUMO | paper | persona disparity | AV/HV | speed disparity | paper "
        "| AV standoffs / episode | deadlocks / episode | paper | collisions / episode | timeouts / episode "
        "| red-light runs / episode | AV travel time (s) | HV travel time (s) | training wall time (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, row in table.iterrows():
        wall = row.get("train_wall_s_mean", float("nan"))
        versus = row.get("success_vs_sumo", float("nan"))
        cells = [
            _label(row, config),
            _cell(row, "success_rate", 1, 100),
            ""
            if pd.isna(versus)
            else intervals.Interval(versus, row["success_vs_sumo_low"], row["success_vs_sumo_high"]).cell(
                100, 2, signed=True
            ),
            _paper(row, "success_rate", 100),
            _cell(row, "persona_disparity", 2),
            _cell(row, "av_hv_disparity", 2),
            _cell(row, "disparity_ratio", 2),
            _paper(row, "disparity_ratio"),
            _cell(row, "av_standoffs", 2),
            _cell(row, "deadlocks", 2),
            _paper(row, "deadlocks"),
            _cell(row, "collisions", 2),
            _cell(row, "timeouts", 2),
            _cell(row, "red_light_violations", 2),
            _cell(row, "mean_travel_time_av", 1),
            _cell(row, "mean_travel_time_hv", 1),
            "" if pd.isna(wall) else f"{wall:.0f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lines += _comparison_lines(comparisons)
    path.write_text("\n".join(lines) + "\n")


def _comparison_lines(comparisons: pd.DataFrame) -> list[str]:
    """The comparisons' section: each pair's differences and probabilities of improvement."""
    if comparisons.empty:
        return []
    header = [
        "first vs second",
        *(f"{metric.replace('_', ' ')}: difference" for metric in COMPARED),
        *(f"P({metric.replace('_', ' ')} better)" for metric in COMPARED),
    ]
    lines = [
        "",
        "## Comparisons",
        "",
        "The first row's IQM less the second's (success in points), and the probability of improvement: "
        "that a run of the first is better than a run of the second (higher success; fewer collisions and "
        'AV standoffs; lower persona disparity). "Ahead": the difference\'s interval excludes 0.',
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for _, row in comparisons.iterrows():
        cells = [f"{row['first']} vs {row['second']}"]
        for key in ("difference", "improvement"):
            for metric in COMPARED:
                name = f"{metric}_{key}"
                if pd.isna(row.get(name, float("nan"))):
                    cells.append("")
                    continue
                estimate = intervals.Interval(row[name], row[f"{name}_low"], row[f"{name}_high"])
                scale = 100 if (metric == "success_rate" and key == "difference") else 1
                cells.append(estimate.cell(scale, 2, signed=key == "difference"))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


# The regimes table's measures: title, column, digits, scale.
REGIME_METRICS = (
    ("success (%)", "success_rate", 1, 100),
    ("persona disparity", "persona_disparity", 2, 1),
    ("speed disparity", "disparity_ratio", 2, 1),
    ("AV standoffs", "av_standoffs", 2, 1),
    ("deadlocks", "deadlocks", 2, 1),
    ("collisions", "collisions", 2, 1),
)


def _regime_tables(configs: tuple[Path, ...], eval_seed: int | None) -> tuple[pd.DataFrame, str]:
    """Every study's table, one frame (its regime in `scenario`), and the tables' file suffix."""
    frames = []
    suffix = ""
    for path in configs:
        config = tomllib.loads(path.read_text())
        suffix = table_suffix(config, protocol_policy(config), config["eval_seed"] if eval_seed is None else eval_seed)
        table_file = study.RESULTS / f"{table_name(config)}{suffix}.csv"
        if not table_file.exists():
            raise SystemExit(f"{table_file} is missing: run `python experiments/table1/run.py --config {path}` first")
        frame = pd.read_csv(table_file)
        frame["scenario"] = config["scenario"]
        frames.append(frame)
    return pd.concat(frames, ignore_index=True), suffix


def _regime_cells(row: pd.DataFrame) -> list[str]:
    """A method's cells in one regime (empty where the regime has no such row)."""
    if row.empty:
        return [""] * (len(REGIME_METRICS) + 1)
    r = row.iloc[0]
    versus = r.get("success_vs_sumo", float("nan"))
    versus_cell = (
        ""
        if pd.isna(versus)
        else intervals.Interval(versus, r["success_vs_sumo_low"], r["success_vs_sumo_high"]).cell(100, 2, signed=True)
    )
    values = [_cell(r, metric, digits, scale) for _, metric, digits, scale in REGIME_METRICS]
    return [values[0], versus_cell, *values[1:]]


def regimes_table(configs: tuple[Path, ...] = REGIMES, eval_seed: int | None = None) -> pd.DataFrame:
    """The regimes' Table 1 side by side, with the paper's crossing figures: experiments/results/
    table1-regimes{suffix}.{md,png}, from each study's table1*{suffix}.csv (run its study or --eval
    first); eval_seed: the tables of the evaluations on the seeds from it (None: the studies' own)."""
    table, suffix = _regime_tables(configs, eval_seed)
    policies = " / ".join(dict.fromkeys(POLICIES[protocol_policy(tomllib.loads(path.read_text()))] for path in configs))
    scenarios = list(dict.fromkeys(table["scenario"]))
    methods = list(dict.fromkeys(table["method"]))
    paper = tomllib.loads(configs[0].read_text()).get("paper", {})
    header = ["method"]
    for scenario in scenarios:
        header += [f"{scenario}: {title}" for title, *_ in REGIME_METRICS[:1]] + [f"{scenario}: vs SUMO"]
        header += [f"{scenario}: {title}" for title, *_ in REGIME_METRICS[1:]]
    header += ["paper: success (%)", "paper: disparity", "paper: deadlocks"]
    lines = [
        "# Table 1 in every regime",
        "",
        f"Each regime's study (experiments/table1/README.md): {policies} on 100 held-out traffic seeds "
        f"from {5000 if eval_seed is None else eval_seed}. {CONVENTION} Standoffs, deadlocks and collisions "
        "per episode. The paper reports the crossing only, with every vehicle a learning agent.",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for method in methods:
        cells = [method]
        for scenario in scenarios:
            cells += _regime_cells(table[(table["method"] == method) & (table["scenario"] == scenario)])
        figures = paper.get(method, {})
        cells += [
            f"{100 * figures['success_rate']:.2f}" if "success_rate" in figures else "",
            f"{figures['disparity_ratio']:.2f}" if "disparity_ratio" in figures else "",
            f"{figures['deadlocks']:.2f}" if "deadlocks" in figures else "",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    (study.RESULTS / f"table1-regimes{suffix}.md").write_text("\n".join(lines) + "\n")
    regimes_figure(table, scenarios, methods, paper, study.RESULTS / f"table1-regimes{suffix}.png")
    return table
