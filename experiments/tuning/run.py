"""Tune each method with Optuna (TPE) on the same budget, then hand the best settings to Table 1.

    python experiments/tuning/run.py                     # run (or resume) every method's study (make tune)
    python experiments/tuning/run.py --methods ippo      # ... one method
    python experiments/tuning/run.py --export            # write the best configs now, train nothing
    python experiments/tuning/run.py --commit            # git-commit each method's trials CSV as trials finish

Each trial trains `python -m sfdpo_sumo train ... --algo-set K=V ...` into runs/tuning/<method>/trial<N>
and is scored on the trainer's own validation rows of progress.csv (traffic seeds 500,000 up: neither
the Table 1 held-out seeds 5000-5099 nor the development seeds 7000-7099). The studies live in
runs/tuning/optuna.db (SQLite), so a killed study resumes where it stopped: a trial cut off is run
again with the same settings, its training resumed from its last checkpoint. Every finished trial
is in experiments/results/tuning/<method>-trials.csv; when a method has all its trials, its best
settings go to experiments/table1/configs/<method>.toml, which experiments/table1/run.py merges
into that method's algo_config. One process per study: stop it with Ctrl-C.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
import tomllib
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import optuna
import pandas as pd
from optuna.trial import FrozenTrial, Trial, TrialState

# multivariate TPE is marked experimental; it is what the study uses, on purpose (open_study).
warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
TRAIN_INTERRUPTED = 130  # `sfdpo_sumo train`'s exit code after a Ctrl-C (checkpoint saved)
# Shown in every trials CSV, before the parameters.
RESULT_COLUMNS = (
    "trial",
    "state",
    "objective",
    "val_success_rate",
    "val_collisions",
    "val_disparity_ratio",
    "train_wall_s",
    "wall_s",
    "resumed_from",
    "started",
)


class TrialError(Exception):
    """A trial that ran and failed on its own account (training crashed, no validation row): it
    counts as one of the method's trials, so a method whose settings break does not get more tries."""


@dataclass(frozen=True)
class Settings:
    scenario: str
    methods: tuple[str, ...]
    trials: int
    steps: int
    workers: int
    steps_per_iteration: int
    seed: int
    validation_episodes: int
    validate_every: int
    sampler_seed: int
    startup_trials: int
    last_validations: int
    collision_penalty: float
    space: dict[str, dict[str, dict[str, Any]]]  # "shared" and one table per method: field -> {low, high, log}

    @classmethod
    def load(cls, path: Path = HERE / "config.toml", **overrides: Any) -> Settings:
        raw = tomllib.loads(path.read_text())
        objective = raw.pop("objective")
        raw["methods"] = tuple(raw["methods"])
        settings = cls(**raw, **objective)
        return dataclasses.replace(settings, **{k: v for k, v in overrides.items() if v is not None})

    def fingerprint(self) -> dict[str, Any]:
        """What makes trials comparable: a study resumes only under the same (trials may grow)."""
        return {k: v for k, v in dataclasses.asdict(self).items() if k not in ("trials", "methods")}


@dataclass(frozen=True)
class Paths:
    runs: Path  # trial run folders and the SQLite file of the studies
    results: Path  # <method>-trials.csv
    configs: Path  # the best settings, for Table 1

    @classmethod
    def default(cls) -> Paths:
        return cls(
            REPO / "runs" / "tuning",
            REPO / "experiments" / "results" / "tuning",
            REPO / "experiments" / "table1" / "configs",
        )

    @classmethod
    def under(cls, root: Path) -> Paths:
        """Everything in one folder (a smoke run that must leave the repository as it was)."""
        return cls(root / "runs", root / "results", root / "configs")


# ---------------------------------------------------------------------------------------------
# The search space (pure: tests/test_tuning.py checks it without training)
# ---------------------------------------------------------------------------------------------


def config_class(method: str) -> type:
    from sfdpo_sumo.algos import ALGORITHMS

    return ALGORITHMS[method].config_class


def space_for(method: str, settings: Settings) -> dict[str, dict[str, Any]]:
    """The shared ranges plus the method's own; every name must be a field of its config."""
    space = {**settings.space["shared"], **settings.space.get(method, {})}
    fields = {f.name for f in dataclasses.fields(config_class(method))}
    unknown = sorted(set(space) - fields)
    if unknown:
        raise ValueError(f"{method}: the search space names fields its config lacks: {', '.join(unknown)}")
    return space


def defaults_for(method: str, settings: Settings) -> dict[str, Any]:
    """The method's own defaults of every field it tunes: its first trial."""
    defaults = config_class(method)()
    return {name: getattr(defaults, name) for name in space_for(method, settings)}


def sample_params(trial: Trial, method: str, settings: Settings) -> dict[str, Any]:
    """One draw from the space; a field whose default is an int is drawn as an int."""
    params: dict[str, Any] = {}
    defaults = defaults_for(method, settings)
    for name, bounds in space_for(method, settings).items():
        log = bool(bounds.get("log", False))
        if isinstance(defaults[name], int) and not isinstance(defaults[name], bool):
            params[name] = trial.suggest_int(name, int(bounds["low"]), int(bounds["high"]), log=log)
        else:
            params[name] = trial.suggest_float(name, float(bounds["low"]), float(bounds["high"]), log=log)
    return params


def score(progress: pd.DataFrame, settings: Settings) -> dict[str, float]:
    """The objective from a run's progress.csv: its last validations, success less a collision price."""
    validations = progress.dropna(subset=["val_success_rate"]).tail(settings.last_validations)
    if validations.empty:
        raise TrialError("progress.csv has no validation row")
    means = {k: float(validations[k].mean()) for k in ("val_success_rate", "val_collisions", "val_disparity_ratio")}
    objective = means["val_success_rate"] - settings.collision_penalty * means["val_collisions"]
    return {"objective": objective, **means}


# ---------------------------------------------------------------------------------------------
# The study
# ---------------------------------------------------------------------------------------------


def open_study(method: str, settings: Settings, paths: Paths, create: bool = True) -> optuna.Study | None:
    """The method's study, resumed if the SQLite file holds it; None if it does not and not create."""
    database = paths.runs / "optuna.db"
    storage = f"sqlite:///{database}"
    if not create and (not database.exists() or method not in optuna.study.get_all_study_names(storage)):
        return None
    paths.runs.mkdir(parents=True, exist_ok=True)
    sampler = optuna.samplers.TPESampler(
        seed=settings.sampler_seed, n_startup_trials=settings.startup_trials, multivariate=True
    )  # lr and epochs act together: model them jointly
    study = optuna.create_study(
        study_name=method, storage=storage, sampler=sampler, direction="maximize", load_if_exists=True
    )
    fingerprint = json.loads(json.dumps(settings.fingerprint()))  # as the storage gives it back
    saved = study.user_attrs.get("settings")
    if saved is None:
        study.set_user_attr("settings", fingerprint)
        study.enqueue_trial(defaults_for(method, settings), user_attrs={"defaults": True})
    elif saved != fingerprint:
        raise SystemExit(
            f"{method}: the study in {database} ran with other settings; move that file away to start afresh"
        )
    return study


def counted(trial: FrozenTrial) -> bool:
    """Finished trials: complete, or failed on their own (an interrupted one is run again instead)."""
    return trial.state == TrialState.COMPLETE or (trial.state == TrialState.FAIL and "error" in trial.user_attrs)


def requeue(study: optuna.Study, number: int, params: dict[str, Any]) -> None:
    """A trial cut off (Ctrl-C, or a kill that left it RUNNING) is run again with its settings."""
    study.tell(number, state=TrialState.FAIL)
    study.enqueue_trial(params, user_attrs={"resumed_from": number})


def recover(study: optuna.Study) -> None:
    # One process per study, so at its start every RUNNING trial is one a kill left behind.
    for trial in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        print(f"{study.study_name}: trial {trial.number} was cut off; running it again")
        requeue(study, trial.number, trial.params)


def train_command(method: str, params: dict[str, Any], settings: Settings, run: Path) -> list[str]:
    command = [
        sys.executable,
        "-m",
        "sfdpo_sumo",
        "train",
        "--preset",
        "bare",  # the learners alone, as Table 1's bare rows that the study tunes
        "--scenario",
        settings.scenario,
        "--algo",
        method,
        "--seed",
        str(settings.seed),
        "--steps",
        str(settings.steps),
        "--workers",
        str(settings.workers),
        "--steps-per-iteration",
        str(settings.steps_per_iteration),
        "--validation-episodes",
        str(settings.validation_episodes),
        "--validate-every",
        str(settings.validate_every),
        "--out",
        str(run),
        "--algo-set",
        *(f"{k}={json.dumps(v)}" for k, v in params.items()),
    ]
    if (run / "checkpoints" / "latest.pt").exists():
        command.append("--resume")
    return command


def run_trial(study: optuna.Study, method: str, settings: Settings, paths: Paths) -> None:
    trial = study.ask()
    params = sample_params(trial, method, settings)
    run = paths.runs / method / f"trial{trial.number}"
    previous = trial.user_attrs.get("resumed_from")
    if previous is not None and (paths.runs / method / f"trial{previous}").exists() and not run.exists():
        (paths.runs / method / f"trial{previous}").rename(run)  # its checkpoint carries on under the new number
    elif previous is None and run.exists():
        raise SystemExit(
            f"{run} exists but the study has no trial for it: the study file was replaced; "
            f"move the old runs/tuning/{method} away"
        )
    trial.set_user_attr("started", time.strftime("%Y-%m-%d %H:%M:%S"))
    start = time.perf_counter()
    print(
        f"{method}: trial {trial.number} ({sum(counted(t) for t in study.trials) + 1} of {settings.trials}): "
        f"{json.dumps(params)}",
        flush=True,
    )
    process = subprocess.Popen(train_command(method, params, settings, run), cwd=REPO)
    try:
        code = process.wait()
    except KeyboardInterrupt:
        process.wait()  # the trainer got the same Ctrl-C: let it save its checkpoint
        code = TRAIN_INTERRUPTED
    if code == TRAIN_INTERRUPTED:  # also a Ctrl-C that reached the trainer alone
        requeue(study, trial.number, params)
        raise KeyboardInterrupt
    trial.set_user_attr("wall_s", round(time.perf_counter() - start, 1))
    try:
        if code != 0:
            raise TrialError(f"train exited with {code}")
        progress = complete_validation(pd.read_csv(run / "progress.csv"), run, settings)
        result = score(progress, settings)
    except (TrialError, subprocess.CalledProcessError) as error:
        trial.set_user_attr("error", str(error))
        study.tell(trial, state=TrialState.FAIL)
        print(f"{method}: trial {trial.number} failed: {error}")
        return
    for key, value in result.items():
        trial.set_user_attr(key, round(value, 5))
    trial.set_user_attr("train_wall_s", float(progress["wall_s"].iloc[-1]))
    study.tell(trial, result["objective"])
    print(
        f"{method}: trial {trial.number}: objective {result['objective']:.4f} (validation success "
        f"{result['val_success_rate']:.3f}, {result['val_collisions']:.2f} collisions per episode)",
        flush=True,
    )


def complete_validation(progress: pd.DataFrame, run: Path, settings: Settings) -> pd.DataFrame:
    """The trainer validates at its last iteration, but a Ctrl-C during that validation leaves the
    row without it, and --resume, with the steps done, does not redo it: then the final policy
    (latest.pt) is played here on the same validation traffic, with mean actions, as the trainer would."""
    if progress.empty or not pd.isna(progress["val_success_rate"].iloc[-1]):
        return progress
    from sfdpo_sumo.train.trainer import VALIDATION_SEED_BASE

    out = run / "final-validation"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "sfdpo_sumo",
            "evaluate",
            "--checkpoint",
            str(run / "checkpoints" / "latest.pt"),
            "--scenario",
            settings.scenario,
            "--episodes",
            str(settings.validation_episodes),
            "--seed",
            str(VALIDATION_SEED_BASE),
            "--out",
            str(out),
        ],
        check=True,
        cwd=REPO,
    )
    episodes = pd.read_csv(out / "episodes.csv")
    progress = progress.copy()
    for key in ("success_rate", "collisions", "disparity_ratio"):
        progress.loc[progress.index[-1], f"val_{key}"] = episodes[key].mean()
    return progress


def write_trials_csv(study: optuna.Study, method: str, settings: Settings, paths: Paths) -> Path:
    """Every counted trial, rewritten whole from the study (the storage is the record, so a kill
    between a trial and its row loses nothing) and swapped in atomically."""
    names = list(space_for(method, settings))
    rows = []
    for trial in study.trials:
        if not counted(trial):
            continue
        attrs = trial.user_attrs
        objective = None if trial.value is None else round(trial.value, 5)
        row = {
            "trial": trial.number,
            "state": trial.state.name,
            "objective": objective,
            **{k: attrs.get(k) for k in RESULT_COLUMNS[3:]},
            **{n: trial.params.get(n) for n in names},
            "error": attrs.get("error", ""),
        }
        rows.append(row)
    path = paths.results / f"{method}-trials.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_suffix(".csv.tmp")
    with temporary.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=[*RESULT_COLUMNS, *names, "error"])
        writer.writeheader()
        writer.writerows(rows)
    os.replace(temporary, path)
    return path


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return json.dumps(value)  # a string: TOML's basic strings escape as JSON's


def export_best(study: optuna.Study, method: str, settings: Settings, paths: Paths) -> Path | None:
    """The best trial's settings as configs/<method>.toml: [algo_config] is what Table 1 merges."""
    complete = [t for t in study.trials if t.state == TrialState.COMPLETE]
    if not complete:
        print(f"{method}: no complete trial, nothing exported")
        return None
    best = study.best_trial
    done = sum(counted(t) for t in study.trials)
    lines = [
        f"# The best of {done} trials ({settings.steps} env steps each, scored on validation traffic) of",
        f"# experiments/tuning/run.py; every trial: experiments/results/tuning/{method}-trials.csv.",
        "# experiments/table1/run.py merges [algo_config] into this method's (and its ablations') settings.",
        "",
        "[tuning]",
        f"trial = {best.number}",
        f"trials = {done}",
        f"steps = {settings.steps}",
    ]
    lines += [f"{k} = {_toml_value(best.user_attrs[k])}" for k in RESULT_COLUMNS[2:5] if k in best.user_attrs]
    lines += ["", "[algo_config]", *(f"{k} = {_toml_value(v)}" for k, v in best.params.items())]
    path = paths.configs / f"{method}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_suffix(".toml.tmp")
    temporary.write_text("\n".join(lines) + "\n")
    os.replace(temporary, path)  # Table 1 may read it at any moment: never half a file
    print(f"{method}: trial {best.number} (objective {best.value:.4f}) -> {path}")
    return path


def git_commit(paths: list[Path], message: str) -> None:
    # Only these paths, whatever else is staged; a failure (another process holding the index)
    # is not worth stopping the study for: the next trial's commit carries the row.
    names = list(map(str, paths))
    if (
        subprocess.run(["git", "add", *names], cwd=REPO, check=False).returncode == 0
        and subprocess.run(["git", "diff", "--cached", "--quiet", "--", *names], cwd=REPO, check=False).returncode == 0
    ):
        return  # nothing new in them
    done = subprocess.run(["git", "commit", "-q", "-m", message, "--", *names], cwd=REPO, check=False).returncode == 0
    if not done:
        subprocess.run(
            ["git", "reset", "-q", "--", *names], cwd=REPO, check=False
        )  # leave nothing staged for others' commits
        print(f"git commit of {', '.join(p.name for p in paths)} failed; carried by the next one", file=sys.stderr)


def tune(method: str, settings: Settings, paths: Paths, commit: bool) -> optuna.Study:
    study = open_study(method, settings, paths)
    recover(study)
    while sum(counted(t) for t in study.trials) < settings.trials:
        run_trial(study, method, settings, paths)
        csv_path = write_trials_csv(study, method, settings, paths)
        if commit:
            git_commit([csv_path], f"tuning: {method} trial {study.trials[-1].number} finished")
    write_trials_csv(study, method, settings, paths)
    return study


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", choices=["ippo", "copo", "sfdpo"], help="default: config.toml's")
    parser.add_argument("--trials", type=int, help="trials per method (default: config.toml's)")
    parser.add_argument("--steps", type=int, help="env steps per trial (default: config.toml's; a new study)")
    parser.add_argument("--out", type=Path, help="put runs, trials CSVs and configs under this folder instead")
    parser.add_argument("--export", action="store_true", help="write each method's best config now; train nothing")
    parser.add_argument("--commit", action="store_true", help="git-commit the trials CSVs and configs as they change")
    args = parser.parse_args()
    # Ctrl-C must reach us as KeyboardInterrupt even when a shell started us with SIGINT ignored
    # (background jobs), or a cut-off trial would be scored as a failed one.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    if args.commit and args.out:
        parser.error("--commit writes into the repository; --out keeps everything out of it")
    settings = Settings.load(
        methods=tuple(args.methods) if args.methods else None, trials=args.trials, steps=args.steps
    )
    paths = Paths.under(args.out.resolve()) if args.out else Paths.default()
    exported: list[Path] = []
    for method in settings.methods:
        if args.export:
            study = open_study(method, settings, paths, create=False)
            if study is None:
                print(f"{method}: no study in {paths.runs / 'optuna.db'}, nothing exported")
                continue
            write_trials_csv(study, method, settings, paths)
        else:
            try:
                study = tune(method, settings, paths, args.commit)
            except KeyboardInterrupt:
                raise SystemExit(f"{method}: interrupted; run the same command again to resume") from None
        # A study that has all its trials hands its best on; --export hands on what is there.
        if args.export or sum(counted(t) for t in study.trials) >= settings.trials:
            exported += [p for p in [export_best(study, method, settings, paths)] if p]
    if args.commit and exported:
        csvs = [
            paths.results / f"{m}-trials.csv" for m in settings.methods if (paths.results / f"{m}-trials.csv").exists()
        ]
        git_commit([*exported, *csvs], "tuning: best configs for Table 1 exported")


if __name__ == "__main__":
    main()
