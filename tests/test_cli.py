"""The command line on real SUMO: evaluate writes complete CSVs; bad input is one clear line, exit 2."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from conftest import cli, crossing_copy


def _one_line_error(done, *fragments):
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), done.stderr
    assert "Traceback" not in done.stderr
    for fragment in fragments:
        assert fragment in lines[0]


def test_evaluate_sumo_policy_writes_both_csvs(tmp_path):
    done = cli(
        "evaluate",
        "--policy",
        "sumo",
        "--scenario",
        "crossing",
        "--episodes",
        "2",
        "--seed",
        "3",
        "--out",
        str(tmp_path),
    )
    assert done.returncode == 0, done.stderr
    episodes = pd.read_csv(tmp_path / "episodes.csv")
    vehicles = pd.read_csv(tmp_path / "vehicles.csv")
    assert list(episodes["episode"]) == [0, 1] and list(episodes["seed"]) == [3, 4]
    for column in (
        "success_rate",
        "disparity_ratio",
        "deadlocks",
        "collisions",
        "timeouts",
        "n_av",
        "n_hv",
        "mean_travel_time_av",
        "mean_travel_time_hv",
        "mean_time_loss_av",
        "mean_time_loss_hv",
        "throughput_veh_h",
        "policy",
        "scenario",
    ):
        assert column in episodes.columns
    assert set(vehicles["kind"]) == {"av", "hv"}
    assert (vehicles.groupby("episode")["kind"].apply(lambda k: (k == "av").sum()) == episodes["n_av"].values).all()
    collisions = pd.read_csv(tmp_path / "collisions.csv")  # written, with its header, even without crashes
    assert "right_of_way" in collisions.columns and len(collisions) == episodes["collisions"].sum()
    assert "success_rate" in done.stdout
    assert {"collisions", "av_collisions", "timeouts"} <= {line.split()[0] for line in done.stdout.splitlines()}


def test_unknown_scenario_lists_the_known_ones():
    _one_line_error(cli("evaluate", "--scenario", "atlantis"), "atlantis", "crossing")


def test_bad_option_values():
    _one_line_error(cli("evaluate", "--episodes", "many"), "--episodes")
    _one_line_error(cli("evaluate", "--set", "horizon=-1"), "horizon")
    _one_line_error(cli("evaluate", "--policy", "telepathy"), "--policy")


def test_unreadable_network(tmp_path):
    folder = crossing_copy(tmp_path, "broken")
    (folder / "crossing.net.xml").write_text("<net><edge id=")
    _one_line_error(cli("evaluate", "--scenario", str(folder)), "cannot read network")


def test_network_without_a_junction(tmp_path):
    import subprocess

    from sfdpo_sumo.sim.backend import sumo_binary

    folder = tmp_path / "road"
    folder.mkdir()
    (folder / "road.nod.xml").write_text('<nodes><node id="a" x="0" y="0"/><node id="b" x="200" y="0"/></nodes>')
    (folder / "road.edg.xml").write_text('<edges><edge id="ab" from="a" to="b" numLanes="1"/></edges>')
    subprocess.run(
        [sumo_binary("netconvert"), "-n", "road.nod.xml", "-e", "road.edg.xml", "-o", "road.net.xml"],
        cwd=folder,
        check=True,
        capture_output=True,
    )
    (folder / "road.rou.xml").write_text('<routes><route id="r" edges="ab"/></routes>')
    _one_line_error(cli("evaluate", "--scenario", str(folder)), "no junction to cross")


def test_route_over_a_missing_edge(tmp_path):
    folder = crossing_copy(tmp_path, "misrouted")
    demand = folder / "crossing.rou.xml"
    demand.write_text(demand.read_text().replace('edges="W_in E_out"', 'edges="W_in Nowhere_out"'))
    _one_line_error(cli("evaluate", "--scenario", str(folder)), "Nowhere_out")


def test_the_train_options_are_train_config_fields():
    """One source for each setting: the CLI's defaults are TrainConfig's, its options its fields."""
    from sfdpo_sumo.cli import build_parser
    from sfdpo_sumo.options import from_args
    from sfdpo_sumo.train.trainer import TrainConfig

    parser = build_parser()
    assert from_args(TrainConfig, parser.parse_args(["train"])) == TrainConfig()
    argv = ["train", "--steps", "10", "--steps-per-iteration", "500", "--set", "horizon=30", "ttc_threshold=2.5"]
    argv += ["--algo-set", "epochs=2", "hidden_sizes=[64,64]", "--backend", "ray", "--out", "runs/x"]
    config = from_args(TrainConfig, parser.parse_args(argv))
    assert (config.steps, config.steps_per_iteration, config.backend, config.out) == (10, 500, "ray", "runs/x")
    assert config.env_options == {"horizon": 30, "ttc_threshold": 2.5}
    assert config.algo_config == {"epochs": 2, "hidden_sizes": [64, 64]}
    assert TrainConfig().run_folder().as_posix() == "runs/sfdpo-crossing-s0"


def test_method_settings_are_checked_against_their_config(capsys):
    from sfdpo_sumo.cli import main

    for argv, fragments in (
        (["--algo", "ippo", "--algo-set", "lr=abc"], ("IPPOConfig.lr", "number")),
        (["--algo", "copo", "--algo-set", "omega_lr=0.1"], ("unknown key 'omega_lr'",)),
        (["--algo", "sfdpo", "--algo-set", "hidden_sizes=[64,true]"], ("SFDPOConfig.hidden_sizes", "list")),
        (["--workers", "0"], ("--workers", ">= 1")),
    ):
        assert main(["train", *argv]) == 2  # refused before any run starts
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), lines
        assert all(fragment in lines[0] for fragment in fragments), lines[0]


def test_the_networks_options_are_networks_options_fields(capsys):
    """issue 14's networks options (--osm, --out, --check, --episodes, --seed) on issue 15's generated CLI."""
    from sfdpo_sumo.cli import NetworksOptions, build_parser, main
    from sfdpo_sumo.options import from_args

    parser = build_parser()
    assert from_args(NetworksOptions, parser.parse_args(["networks"])) == NetworksOptions()
    assert (NetworksOptions().episodes, NetworksOptions().seed, NetworksOptions().check) == (1, 1000, False)
    argv = ["networks", "--check", "--episodes", "2", "--seed", "7", "a.net.xml", "b.net.xml"]
    options = from_args(NetworksOptions, parser.parse_args(argv))
    assert (options.check, options.episodes, options.seed) == (True, 2, 7)
    assert options.folders == [Path("a.net.xml"), Path("b.net.xml")]
    options = from_args(NetworksOptions, parser.parse_args(["networks", "--osm", "town.osm", "--out", "town"]))
    assert (options.osm, options.out, options.folders) == (Path("town.osm"), Path("town"), [])
    with pytest.raises(SystemExit):
        parser.parse_args(["networks", "--help"])
    usage = capsys.readouterr().out
    assert "--osm FILE.osm" in usage and "--out FOLDER" in usage and "--check" in usage
    for argv, fragment in (
        (["--osm", "town.osm"], "go together"),
        (["--out", "town"], "go together"),
        (["--episodes", "0"], ">= 1"),
    ):
        assert main(["networks", *argv]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and fragment in lines[0], lines
