"""The studies' runners: the tuning study's pure parts (experiments/tuning/run.py) and Table 1's runner
(experiments/table1/run.py) on committed policies: no training."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import optuna
import pandas as pd
import pytest

from sfdpo_sumo.algos import make_algorithm
from sfdpo_sumo.scenario import SETTINGS_PRESETS

REPO = Path(__file__).resolve().parents[2]
OBS_DIM, F, M = 10, 6, 4
METHODS = ("ippo", "copo", "sfdpo")
# Committed policies the runner's tests evaluate: a crossing policy trained with the shield (the
# networks table's) and Table 1 v8's bare SFDPO runs on the crossing (seeds 0 and 1).
SHIELDED_POLICY = REPO / "experiments" / "results" / "networks" / "crossing"
BARE_RUNS = REPO / "experiments" / "results" / "crossing" / "sfdpo"
# The evaluation settings that switch the "shield" preset's shield off (its conflict zones stay).
SHIELD_OFF = {key: False for key in SETTINGS_PRESETS["shield"] if key != "conflict_zones"}


def load_script(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


tuning = load_script(REPO / "experiments" / "tuning" / "run.py", "tuning_run")
table1 = load_script(REPO / "experiments" / "table1" / "run.py", "table1_run")
table1_study, table1_tables = sys.modules["study"], sys.modules["tabulation"]  # run.py's own modules


@pytest.fixture(scope="module")
def settings():
    return tuning.Settings.load()


@pytest.mark.parametrize("method", METHODS)
def test_sampled_configs_build(settings, method: str) -> None:
    """Draws from the space (random, then TPE's, as in a study) are configs the method accepts."""
    study = optuna.create_study(
        direction="maximize",
        sampler=optuna.samplers.TPESampler(seed=0, n_startup_trials=settings.startup_trials, multivariate=True),
    )
    for _ in range(settings.startup_trials + 3):
        trial = study.ask()
        params = tuning.sample_params(trial, method, settings)
        assert isinstance(params["epochs"], int)
        make_algorithm(method, OBS_DIM, F, M, seed=0, **params)
        study.tell(trial, params["lr"])  # any value, so TPE has something to model


@pytest.mark.parametrize("method", METHODS)
def test_defaults_are_the_first_trial(settings, method: str) -> None:
    """Each study starts from the method's defaults, which every range holds (Optuna would warn)."""
    defaults = tuning.defaults_for(method, settings)
    for name, bounds in tuning.space_for(method, settings).items():
        assert bounds["low"] <= defaults[name] <= bounds["high"], name
    study = optuna.create_study()
    study.enqueue_trial(defaults)
    assert tuning.sample_params(study.ask(), method, settings) == defaults


def test_shared_space_is_the_same_for_every_method(settings) -> None:
    spaces = {m: tuning.space_for(m, settings) for m in METHODS}
    shared = settings.space["shared"]
    for space in spaces.values():
        assert {k: space[k] for k in shared} == shared
    assert set(spaces["ippo"]) == set(shared)
    assert set(spaces["copo"]) - set(shared) == {"lcf_lr"}
    assert set(spaces["sfdpo"]) - set(shared) == {"omega_lr", "lambda_prefer", "inner_lr"}


def test_score_uses_the_last_validations(settings) -> None:
    nan = float("nan")
    progress = pd.DataFrame(
        {
            "val_success_rate": [0.5, nan, 0.99, nan, 0.8, 0.9],
            "val_collisions": [2.0, nan, 0.0, nan, 0.4, 0.2],
            "val_disparity_ratio": [3.0, nan, 2.0, nan, 2.5, 1.5],
        }
    )
    result = tuning.score(progress, settings)
    k = settings.last_validations
    assert k == 2  # the figures below assume it
    assert math.isclose(result["val_success_rate"], 0.85)
    assert math.isclose(result["objective"], 0.85 - settings.collision_penalty * 0.3)
    with pytest.raises(tuning.TrialError):
        tuning.score(progress.iloc[[1, 3]], settings)


def test_table1_merges_tuned_configs(tmp_path: Path) -> None:
    """configs/<algo>.toml under config.toml's own algo_config; no file, the defaults."""
    config = table1.tomllib.loads((REPO / "experiments" / "table1" / "config.toml").read_text())
    methods = config["methods"]
    assert table1.algo_config(methods["sfdpo-no-meta"], tmp_path) == {"meta": False}
    assert table1.algo_config(methods["ippo"], tmp_path) == {}
    (tmp_path / "sfdpo.toml").write_text("[tuning]\ntrial = 3\n\n[algo_config]\nlr = 0.0005\nepochs = 7\nmeta = true\n")
    assert table1.algo_config(methods["sfdpo"], tmp_path) == {"lr": 0.0005, "epochs": 7, "meta": True}
    assert table1.algo_config(methods["sfdpo-no-meta"], tmp_path) == {"lr": 0.0005, "epochs": 7, "meta": False}
    assert table1.algo_config(methods["sfdpo-no-social"], tmp_path) == {
        "lr": 0.0005,
        "epochs": 7,
        "meta": True,
        "social": False,
    }
    assert table1.algo_config(methods["copo"], tmp_path) == {}
    # The study's own [algo_config] (the update passes of every method) over the tuned settings, under
    # the method's.
    assert config["algo_config"] == {"epochs": 6}
    assert table1.algo_config(methods["sfdpo-no-meta"], tmp_path, study=config) == {
        "lr": 0.0005,
        "epochs": 6,
        "meta": False,
    }
    assert table1.algo_config(methods["copo"], tmp_path, study=config) == {"epochs": 6}
    assert table1.algo_config({"algo": "copo", "algo_config": {"epochs": 3}}, tmp_path, study=config) == {"epochs": 3}


def test_export_is_what_table1_reads(settings, tmp_path: Path) -> None:
    """A study's best trial, exported, comes back as Table 1's algo_config for that method."""
    paths = tuning.Paths.under(tmp_path)
    study = optuna.create_study(direction="maximize")
    for value in (0.8, 0.9, 0.85):
        trial = study.ask()
        tuning.sample_params(trial, "sfdpo", settings)
        trial.set_user_attr("objective", value)
        study.tell(trial, value)
    path = tuning.export_best(study, "sfdpo", settings, paths)
    assert path == paths.configs / "sfdpo.toml"
    assert table1.algo_config({"algo": "sfdpo", "algo_config": {"social": False}}, paths.configs) == {
        **study.best_params,
        "social": False,
    }
    assert study.best_trial.number == 1  # the 0.9 trial


@pytest.mark.parametrize("regime", ["config-allav.toml", "config-dense.toml"])
def test_table1_runs_the_other_regimes_with_the_crossings_protocol(regime: str) -> None:
    """config-allav.toml and config-dense.toml are config.toml's study on crossing-allav and
    crossing-dense, tabulated under their own names; their shield rows (and the control rows' test-time
    shield) add one option, the AVs' decisions read together (shield_coordination)."""
    from sfdpo_sumo.scenario import load_scenario

    folder = REPO / "experiments" / "table1"
    crossing = table1.tomllib.loads((folder / "config.toml").read_text())
    other_study = table1.tomllib.loads((folder / regime).read_text())
    assert table1_study.table_name(crossing) == "table1"
    assert table1_study.table_name(other_study) == f"table1-{other_study['scenario']}"
    protocol = ("steps", "workers", "steps_per_iteration", "eval_episodes", "eval_seed", "policy", "comparisons")
    assert {k: other_study[k] for k in protocol} == {k: crossing[k] for k in protocol}
    assert list(other_study["methods"]) == list(crossing["methods"])
    for name, method in crossing["methods"].items():
        other = dict(other_study["methods"][name])
        for key in ("env_options", "eval_options"):
            options = dict(other.pop(key, {}))
            if method.get(key, {}).get("safety_shield"):
                assert options.pop("shield_coordination") is True, name
            if options:
                other[key] = options
        assert other == method, name
    assert load_scenario(other_study["scenario"]).settings.av_penetration == 1.0


def test_a_split_table1_study_never_trains_one_run_twice(tmp_path: Path) -> None:
    """Two processes of one study (--methods / --seeds) once trained into the same folder; a run is
    now claimed by a lock file with its trainer's pid, and a dead trainer's lock is taken over."""
    import subprocess
    import sys

    run = tmp_path / "runs" / "ippo-s2"
    assert table1.claim(run)
    assert not table1.claim(run), "held by a live process (this one)"
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    run.with_name(run.name + ".lock").write_text(gone.stdout.strip())
    assert table1.claim(run), "a killed study's lock is taken over, so the run resumes"


def test_table1_will_not_resume_a_run_with_other_settings(tmp_path: Path) -> None:
    """A run folder left by an earlier version of the study is resumed only with its own settings:
    with other tuned settings or options the study stops, in one line, instead of tabling it."""
    saved = {"algo_config": {"lr": 3e-4}, "env_options": {"gap_encoding": "tanh", "safety_shield": False}}
    run = tmp_path / "ippo-s0"
    table1.refuse_other_settings(saved, run, {"lr": 3e-4}, {})  # the same run: resumed
    table1.refuse_other_settings(saved, run, {"lr": 3e-4}, {"safety_shield": False})
    with pytest.raises(SystemExit, match="move it away"):
        table1.refuse_other_settings(saved, run, {"lr": 4e-4}, {})
    with pytest.raises(SystemExit, match="other settings"):
        table1.refuse_other_settings(saved, run, {"lr": 3e-4}, {"safety_shield": True})


def test_table1_will_not_table_a_committed_run_of_another_protocol(tmp_path: Path, monkeypatch) -> None:
    """A side study shares method folders with Table 1: a committed run is skipped only when it was
    trained with what this study would train it with (the study's shared [algo_config] included)."""
    import shutil

    folder = tmp_path / "crossing" / "sfdpo" / "0"
    folder.mkdir(parents=True)
    shutil.copy(BARE_RUNS / "0" / "final_policy.pt", folder)
    monkeypatch.setattr(table1_study, "RESULTS", tmp_path)
    config = table1.tomllib.loads((REPO / "experiments" / "table1" / "config.toml").read_text())
    config["seeds"] = [0]
    method = config["methods"]["sfdpo"]
    table1.train_run(config, "sfdpo", method, 0)  # Table 1's own: committed, skipped
    config["algo_config"] = {"epochs": 4}  # a study that gives every method 4 passes
    with pytest.raises(SystemExit, match="other settings than this study's"):
        table1.train_run(config, "sfdpo", method, 0)


def test_table1_names_follow_its_policy() -> None:
    """The study's own table shows its config's policy; the other policy's and other seeds' tables and
    evaluation folders say which they are, and SUMO's driver has one evaluation per seed set."""
    config = {"eval_seed": 5000, "policy": "final"}
    assert table1_study.protocol_policy(config) == "final" and table1_study.protocol_policy({}) == "best"
    assert table1_study.table_suffix(config, "final", 5000) == ""
    assert table1_study.table_suffix(config, "final", 9000) == "-seed9000"
    assert table1_study.table_suffix(config, "best", 9000) == "-best-seed9000"
    assert [table1_study.eval_folder(config, p, s) for p in ("final", "best") for s in (5000, 9000)] == [
        "eval-final",
        "eval-final-seed9000",
        "eval",
        "eval-seed9000",
    ]
    assert table1_study.sumo_folder(config, 9000) == "eval-seed9000"
    assert table1_study.table_name({"scenario": "crossing"}) == "table1"
    assert table1_study.table_name({"scenario": "crossing-allav", "table": "table1-more"}) == "table1-more"
    with pytest.raises(SystemExit, match="policy = 'last'"):
        table1_study.protocol_policy({"policy": "last"})
    for name in ("config.toml", "config-allav.toml"):
        study = table1.tomllib.loads((REPO / "experiments" / "table1" / name).read_text())
        assert table1_study.protocol_policy(study) == "final", name


def _shield_study(eval_episodes: int) -> dict:
    """A Table 1 study of two runs of a committed shielded policy (SHIELDED_POLICY), final policies."""
    return {
        "scenario": "crossing",
        "eval_episodes": eval_episodes,
        "eval_seed": 5000,
        "policy": "final",
        "methods": {"ippo-shield": {"algo": "ippo"}},
        "seeds": [0, 1],
        "steps": 150000,
        "workers": 2,
    }


def _runs_under(tmp_path: Path, monkeypatch) -> None:
    """Run folders (and their locks) under tmp_path, not the real runs/: a study training there must
    not make a test skip a run."""
    monkeypatch.setattr(table1_study, "run_folder", lambda config, name, seed: tmp_path / "runs" / f"{name}-s{seed}")


def test_table1_evaluations_in_parallel_are_the_same(tmp_path: Path, monkeypatch) -> None:
    """`--jobs 2` runs the evaluations side by side (each its own process and SUMO): the same episodes
    as one at a time, SUMO's driver's included, and the table names the policy it shows."""
    import shutil

    committed = SHIELDED_POLICY
    config = _shield_study(eval_episodes=1)
    frames = {}
    for jobs in (1, 2):
        results = tmp_path / f"jobs{jobs}"
        for seed in config["seeds"]:
            run = results / "crossing" / "ippo-shield" / str(seed)
            run.mkdir(parents=True)
            shutil.copy(committed / "final_policy.pt", run)
            shutil.copy(committed / "progress.csv", run)
        monkeypatch.setattr(table1_study, "RESULTS", results)
        _runs_under(tmp_path, monkeypatch)
        table1.evaluate_all(config, 5000, "final", jobs=jobs)
        frames[jobs] = [
            pd.read_csv(results / "crossing" / path / "episodes.csv")
            for path in ("ippo-shield/0/eval-final", "ippo-shield/1/eval-final", "sumo/eval")
        ]
        table = table1_tables.tabulate(config)
        assert list(table["method"]) == ["ippo-shield", "sumo"] and table["runs"].tolist() == [2, 1]
        assert "final policy" in (results / "table1.md").read_text()
    for one, two in zip(frames[1], frames[2]):
        pd.testing.assert_frame_equal(one, two)


def _committed_policy_as(methods: dict, tmp_path: Path, monkeypatch) -> tuple[dict, Path]:
    """A one-seed, one-episode shield study whose `methods` each hold a copy of the committed
    shielded policy (SHIELDED_POLICY), its results and run folders under tmp_path."""
    import shutil

    committed = SHIELDED_POLICY
    config = _shield_study(eval_episodes=1)
    config["methods"], config["seeds"] = methods, [0]
    results = tmp_path / "results"
    for name in methods:
        (results / "crossing" / name / "0").mkdir(parents=True)
        shutil.copy(committed / "final_policy.pt", results / "crossing" / name / "0")
    monkeypatch.setattr(table1_study, "RESULTS", results)
    _runs_under(tmp_path, monkeypatch)
    return config, results


def test_table1_reads_the_test_set_only_once_every_row_has_its_runs(tmp_path: Path, monkeypatch) -> None:
    """--final refuses, in one line, a study whose rows lack runs (a control row's through the row
    that holds its policies): the test set is read once, for the finished table."""
    import argparse

    config, _ = _committed_policy_as({"ippo-shield": {"algo": "ippo"}}, tmp_path, monkeypatch)
    config["methods"]["control"] = {"algo": "ippo", "policy_of": "ippo-shield"}
    final = argparse.Namespace(final=True, eval_seed=None, config=Path("config-x.toml"))
    assert table1.final_eval_seed(final, config) == 60000  # seed 0 of each row is committed
    config["seeds"] = [0, 1]
    with pytest.raises(SystemExit, match=r"lacks 2 of its runs \(ippo-shield seed 1, control seed 1\)"):
        table1.final_eval_seed(final, config)


def test_table1_re_evaluates_only_the_methods_asked_for(tmp_path: Path, monkeypatch) -> None:
    """`--eval --methods M`: M's runs and SUMO's driver are evaluated, the other methods' left as they are."""
    methods = {"ippo-shield": {"algo": "ippo"}, "other": {"algo": "ippo"}}
    config, results = _committed_policy_as(methods, tmp_path, monkeypatch)
    finished: list[Path] = []  # on_done: the runner commits each evaluation as it finishes
    table1.evaluate_all(config, 5000, "final", methods=["ippo-shield"], on_done=finished.append)
    assert finished == [
        results / "crossing" / "ippo-shield" / "0" / "eval-final",
        results / "crossing" / "sumo" / "eval",
    ]
    assert len(pd.read_csv(results / "crossing" / "ippo-shield" / "0" / "eval-final" / "episodes.csv")) == 1
    assert len(pd.read_csv(results / "crossing" / "sumo" / "eval" / "episodes.csv")) == 1
    assert not (results / "crossing" / "other" / "0" / "eval-final").exists()


def test_table1_leaves_a_run_that_another_process_holds_to_it(tmp_path: Path, monkeypatch) -> None:
    """Two processes of one study: when one finishes, it must not evaluate the run the other has just
    trained and is evaluating (`evaluate` starts its folder afresh, so both would lose rows), nor an
    evaluation another process is running."""
    import shutil
    import subprocess
    import sys

    committed = SHIELDED_POLICY
    config = _shield_study(eval_episodes=1)
    results = tmp_path / "results"
    for seed in config["seeds"]:
        run = results / "crossing" / "ippo-shield" / str(seed)
        run.mkdir(parents=True)
        shutil.copy(committed / "final_policy.pt", run)
    monkeypatch.setattr(table1_study, "RESULTS", results)
    _runs_under(tmp_path, monkeypatch)
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    try:
        training = tmp_path / "runs" / "ippo-shield-s0.lock"  # seed 0: the other process trains it
        training.parent.mkdir(parents=True)
        training.write_text(str(other.pid))
        evaluating = results / "crossing" / "ippo-shield" / "1" / "eval-final.lock"  # seed 1: it evaluates it
        evaluating.write_text(str(other.pid))
        evaluated_here = table1.evaluate_all(config, 5000, "final", skip_evaluated=True)
    finally:
        other.kill()
        other.wait()
    assert not (results / "crossing" / "ippo-shield" / "0" / "eval-final").exists()
    assert not (results / "crossing" / "ippo-shield" / "1" / "eval-final").exists()
    assert len(pd.read_csv(results / "crossing" / "sumo" / "eval" / "episodes.csv")) == 1
    assert evaluated_here == [results / "crossing" / "sumo" / "eval"]  # what `--commit` commits
    assert evaluating.read_text() == str(other.pid), "another process's claim stays as it was"


def test_table1_leaves_out_an_evaluation_short_of_its_episodes(tmp_path: Path, monkeypatch) -> None:
    """An evaluation another process is still writing (or one killed) is not tabled as if whole."""
    import shutil

    config = _shield_study(eval_episodes=100)
    results = tmp_path / "results"
    for seed in config["seeds"]:  # v8's bare runs with their evaluations, under the study's row name
        shutil.copytree(BARE_RUNS / str(seed), results / "crossing" / "ippo-shield" / str(seed))
    shutil.copytree(BARE_RUNS.parent / "sumo", results / "crossing" / "sumo")
    short = results / "crossing" / "ippo-shield" / "1" / "eval-final" / "episodes.csv"
    pd.read_csv(short).head(40).to_csv(short, index=False)
    monkeypatch.setattr(table1_study, "RESULTS", results)
    table = table1_tables.tabulate(config).set_index("method")
    assert table.loc["ippo-shield", "runs"] == 1 and table.loc["ippo-shield", "episodes"] == 100


def test_table1_evaluates_with_a_methods_eval_options(tmp_path: Path, monkeypatch) -> None:
    """`eval_options`, a method's evaluation settings: a policy trained with the shield is evaluated
    without it, its own settings otherwise."""
    import json

    off = SHIELD_OFF
    methods = {"taught": {"algo": "ippo", "eval_options": off}, "shielded": {"algo": "ippo"}}
    config, results = _committed_policy_as(methods, tmp_path, monkeypatch)
    table1.evaluate_all(config, 5000, "final")
    used = {
        name: json.loads((results / "crossing" / name / "0" / "eval-final" / "evaluation.json").read_text())["options"]
        for name in config["methods"]
    }
    assert used["taught"]["safety_shield"] is False and used["taught"]["conflict_zones"] is True
    assert used["shielded"]["safety_shield"] is True


def test_table1_evaluate_args_put_a_methods_settings_before_the_output_folder(tmp_path: Path) -> None:
    """The runner reads an evaluation's folder from the command's last argument."""
    config = {"scenario": "crossing", "eval_episodes": 3}
    command = table1.evaluate_args(config, tmp_path / "p.pt", 5000, tmp_path / "out", {"safety_shield": False})
    assert command[-2:] == ["--out", str(tmp_path / "out")]
    assert command[command.index("--set") + 1] == "safety_shield=false"
    assert "--set" not in table1.evaluate_args(config, None, 5000, tmp_path / "out")


def test_the_frozen_test_seeds_are_refused_outside_table1s_final_tabulation() -> None:
    """Table 1's runner reads the test set only with --final; with --eval-seed or a side study's config
    it stops in one line before anything runs, and so do the probes."""
    import subprocess

    runner = [sys.executable, str(REPO / "experiments" / "table1" / "run.py")]
    for extra in (["--tabulate", "--eval-seed", "60040"], ["--eval", "--eval-seed", "59950"]):
        done = subprocess.run([*runner, *extra], capture_output=True, text=True, cwd=REPO, timeout=120)
        assert done.returncode != 0 and "frozen test set 60000-60099" in done.stderr, extra
        assert len(done.stderr.strip().splitlines()) == 1
    side = ["--final", "--config", str(REPO / "experiments" / "table1" / "config-wide.toml")]
    done = subprocess.run([*runner, *side], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert done.returncode != 0 and "no side study" in done.stderr
    probe = [sys.executable, str(REPO / "experiments" / "probes" / "signals.py"), "sumo", "--seed", "60000"]
    done = subprocess.run(probe, capture_output=True, text=True, cwd=REPO, timeout=120)
    assert done.returncode != 0 and "frozen test set" in done.stderr
    sys.path.insert(0, str(REPO / "experiments"))
    from seed_sets import refuse_test_seeds

    refuse_test_seeds(7000, 100, "a probe")  # development seeds pass
    with pytest.raises(SystemExit):
        refuse_test_seeds(60099, 1, "a probe")


def test_table1_control_row_evaluates_another_rows_policy_and_tables_intervals(tmp_path: Path, monkeypatch) -> None:
    """A control row (`policy_of`) trains nothing: it evaluates the other row's policy with its own
    eval_options, into its own folder; the table shows IQMs with intervals and the comparisons."""
    import json

    off = SHIELD_OFF
    methods = {"ippo-shield": {"algo": "ippo"}}
    config, results = _committed_policy_as(methods, tmp_path, monkeypatch)
    config["methods"]["control"] = {"algo": "ippo", "policy_of": "ippo-shield", "eval_options": off}
    config["comparisons"] = [["ippo-shield", "control"]]
    table1.train_run(config, "control", config["methods"]["control"], 0)  # nothing to train
    assert not (results / "crossing" / "control").exists()
    table1.evaluate_all(config, 5000, "final")
    control = results / "crossing" / "control" / "0"
    assert not (control / "final_policy.pt").exists()
    assert json.loads((control / "eval-final" / "evaluation.json").read_text())["options"]["safety_shield"] is False
    table = table1_tables.tabulate(config).set_index("method")
    assert table.loc["control", "runs"] == 1
    for name in ("ippo-shield", "control"):
        row = table.loc[name]
        assert row["success_rate_low"] <= row["success_rate_iqm"] <= row["success_rate_high"]
    comparisons = pd.read_csv(results / "table1-comparisons.csv")
    assert comparisons[["first", "second"]].values.tolist() == [["ippo-shield", "control"]]
    assert "## Comparisons" in (results / "table1.md").read_text()
