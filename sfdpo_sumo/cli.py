"""Command line: `python -m sfdpo_sumo train|evaluate|sweep|report|compare|replay|bench|networks ...`
(the Makefile wraps these). `networks` rebuilds the scenarios' .net.xml files, and also imports an
OpenStreetMap extract as a new scenario (--osm FILE --out FOLDER) and checks the networks SUMO ships
(--check).

Every command's options are generated from a dataclass (sfdpo_sumo/options.py): TrainConfig for
`train`, the ones below for the others, so each default and help text is written once. Bad input
ends with one line on stderr that says what is wrong and what to do, and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.options import add_options, check_typed, describe, from_args, option
from sfdpo_sumo.train.trainer import TrainConfig


@dataclass
class EvaluateOptions:
    policy: str = option("sumo", "a reference policy", choices=("sumo", "random"))
    checkpoint: Path | None = option(None, "evaluate a trained policy (its mean action) instead")
    scenario: str = option("crossing", "a name under networks/ or a scenario folder")
    episodes: int = option(3, "episodes, on traffic seeds seed, seed + 1, ...", minimum=1)
    seed: int = option(1000, "traffic seed of the first episode", minimum=0)
    out: Path = option(Path("runs/eval"), "folder for the CSVs")
    settings: dict[str, Any] = option({}, "override scenario settings", flag="--set")
    sumo_outputs: bool = option(
        False,
        "also keep SUMO's tripinfo, SSM, fcd, statistic and collision files under OUT/sumo/ and write conflicts.csv",
    )
    gzip: bool = option(False, "once done, gzip vehicles.csv, junctions.csv, collisions.csv and conflicts.csv")


@dataclass
class SweepOptions:
    scenario: str = option("crossing", "a name under networks/ or a scenario folder")
    policy: str = option("sumo", "a reference policy", choices=("sumo", "random"))
    checkpoint: Path | None = option(None, "sweep a trained policy (its mean action) instead")
    grid: list[str] = option(
        [],
        "a setting and the values it takes, e.g. av_penetration=0,0.5,1; every combination of the axes is a "
        "point, the first axis the plots' x axis",
        required=True,
        metavar="KEY=V1,V2,...",
    )
    episodes: int = option(
        5, "episodes per point, on traffic seeds seed, seed + 1, ... (the same for every point)", minimum=1
    )
    seed: int = option(1000, "traffic seed of every point's first episode", minimum=0)
    out: Path = option(Path("runs/sweep"), "folder for sweep.csv, sweep.png and each point's evaluation (points/)")
    settings: dict[str, Any] = option({}, "override scenario settings at every point", flag="--set")


@dataclass
class BenchOptions:
    scenario: str = option("crossing", "a name under networks/ or a scenario folder")
    episodes: int = option(5, "timed episodes", minimum=1)
    seed: int = option(0, "traffic seed of the first episode", minimum=0)
    out: Path = option(Path("runs/bench.json"), "file for the results")
    settings: dict[str, Any] = option({}, "override scenario settings", flag="--set")


@dataclass
class NetworksOptions:
    folders: list[Path] = option(
        [],
        "scenario folders to rebuild (default: every shipped one); with --check, the networks to check "
        "(default: every network SUMO ships)",
        positional="*",
    )
    osm: Path | None = option(None, "build a scenario folder (--out) from it", metavar="FILE.osm")
    out: Path | None = option(None, "the new scenario folder of --osm", metavar="FOLDER")
    check: bool = option(False, "evaluate SUMO's own driver on each network, one line each (make networks-check)")
    episodes: int = option(1, "episodes per network with --check", minimum=1)
    seed: int = option(1000, "first traffic seed with --check", minimum=0)


@dataclass
class ReportOptions:
    folder: Path = option(Path("."), "an evaluation or run folder", positional=True)


@dataclass
class CompareOptions:
    folders: list[Path] = option([], "evaluation folders", positional="+")
    out: Path = option(Path("runs/compare"), "folder for comparison.csv and comparison.png")


@dataclass
class ReplayOptions:
    checkpoint: Path | None = option(None, "the trained policy", required=True)
    scenario: str = option("crossing", "a name under networks/ or a scenario folder")
    seed: int = option(1000, "traffic seed of the episode", minimum=0)
    gui: bool = option(False, "show the episode in sumo-gui (needs a display)")


COMMANDS: dict[str, tuple[type, str]] = {
    "evaluate": (EvaluateOptions, "run a policy and write its CSVs (episodes, vehicles, ...)"),
    "sweep": (
        SweepOptions,
        "evaluate a policy over a grid of settings (AV share, demand, ...): sweep.csv and sweep.png, resumable",
    ),
    "bench": (BenchOptions, "environment overhead against a bare libsumo loop"),
    "networks": (
        NetworksOptions,
        "rebuild .net.xml files from their sources (plain XML or OSM) with netconvert, import an "
        "OpenStreetMap extract (--osm), or check every network SUMO ships (--check)",
    ),
    "report": (ReportOptions, "figures and report.md for an evaluation or run folder"),
    "compare": (CompareOptions, "evaluations side by side on their common traffic seeds"),
    "replay": (ReplayOptions, "drive a trained policy through SUMO over TraCI, in sumo-gui with --gui"),
    "train": (TrainConfig, "train IPPO, CoPO or SFDPO with parallel SUMO workers"),
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, not argparse's usage block
        raise UserError(f"{message} (see `python -m sfdpo_sumo {self.prog.split()[-1]} --help`)")


def _algo_configs() -> str:
    from sfdpo_sumo.algos import ALGORITHMS

    return "--algo-set keys and defaults per method:\n" + "\n".join(
        f"  {name}: {describe(cls.config_class)}" for name, cls in sorted(ALGORITHMS.items())
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sfdpo_sumo", description="Socially friendly driving on SUMO: train, evaluate, measure.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, (options, help_text) in COMMANDS.items():
        if name == "train":
            command = commands.add_parser(
                name, help=help_text, epilog=_algo_configs(), formatter_class=argparse.RawDescriptionHelpFormatter
            )
        else:
            command = commands.add_parser(name, help=help_text)
        add_options(command, options)
        if name == "train":
            command.add_argument(
                "--resume", action="store_true", help="continue the run in --out from its last checkpoint"
            )
    return parser


def run(argv: Sequence[str] | None = None) -> int:
    parsed = build_parser().parse_args(argv)
    options_class = COMMANDS[parsed.command][0]
    if parsed.command == "train":
        return _train(from_args(TrainConfig, parsed), parsed.resume)
    args = from_args(options_class, parsed)
    if isinstance(args, EvaluateOptions):
        from sfdpo_sumo.evaluate import CSV_FILES, evaluate, summary_table
        from sfdpo_sumo.metrics.csv_export import gzip_tables
        from sfdpo_sumo.policies import REFERENCE_POLICIES

        options = args.settings
        if args.checkpoint:
            from sfdpo_sumo.train.checkpoint_policy import CheckpointPolicy

            policy = CheckpointPolicy(args.checkpoint, seed=args.seed)
            name, options = policy.name, {**policy.env_options, **options}
        else:
            name = args.policy
            policy = REFERENCE_POLICIES[name]() if name == "sumo" else REFERENCE_POLICIES[name](args.seed)
        args.out.mkdir(parents=True, exist_ok=True)
        rows = evaluate(
            policy, name, args.scenario, args.episodes, args.seed, args.out, sumo_outputs=args.sumo_outputs, **options
        )
        print(summary_table(rows))
        if args.gzip:
            gzip_tables(args.out)
        tables = [args.out / name for name in CSV_FILES] + [args.out / f"{name}.gz" for name in CSV_FILES]
        written = ", ".join(f.name for f in tables if f.exists())
        print(
            f"wrote {written} in {args.out}"
            + (f" and SUMO's files in {args.out / 'sumo'}" if args.sumo_outputs else "")
        )
    elif isinstance(args, SweepOptions):
        _sweep(args)
    elif isinstance(args, BenchOptions):
        from sfdpo_sumo.bench import run_bench

        result = run_bench(args.scenario, episodes=args.episodes, seed=args.seed, **args.settings)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n")
        print(json.dumps(result, indent=2))
    elif isinstance(args, ReportOptions):
        from sfdpo_sumo.metrics.report import build_report

        print(f"wrote {build_report(args.folder)}")
    elif isinstance(args, CompareOptions):
        from sfdpo_sumo.metrics.compare import compare

        for path in compare(args.folders, args.out):
            print(f"wrote {path}")
    elif isinstance(args, ReplayOptions):
        _replay(args)
    elif isinstance(args, NetworksOptions):
        return _networks(args)
    return 0


def _sweep(args: SweepOptions) -> None:
    from functools import partial

    from sfdpo_sumo.policies import REFERENCE_POLICIES, Policy
    from sfdpo_sumo.sweep import parse_grid, run_sweep

    axes = parse_grid(args.grid, args.settings)
    # A fresh policy per point: a resumed sweep then acts as an uninterrupted one would.
    make_policy: Callable[[], Policy]
    if args.checkpoint:
        from sfdpo_sumo.train.checkpoint_policy import CheckpointPolicy

        trained = CheckpointPolicy(args.checkpoint, seed=args.seed)
        name, options = trained.name, {**trained.env_options, **args.settings}
        make_policy = partial(CheckpointPolicy, args.checkpoint, seed=args.seed)
        what = {"checkpoint": str(args.checkpoint.resolve())}
    else:
        name, options = args.policy, dict(args.settings)
        reference = REFERENCE_POLICIES[name]
        make_policy = partial(reference) if name == "sumo" else partial(reference, args.seed)
        what = {"policy": name}
    definition = {**what, "scenario": args.scenario, "episodes": args.episodes, "seed": args.seed}
    definition["settings"] = args.settings
    table, figure = run_sweep(
        make_policy, name, args.scenario, axes, args.episodes, args.seed, args.out, options, definition
    )
    print(f"wrote {table} and {figure}; each point's evaluation in {args.out / 'points'}")


def _networks(args: NetworksOptions) -> int:
    if args.check:
        from sfdpo_sumo.network_check import check_networks, sumo_networks

        networks = args.folders or sumo_networks()
        if not networks:
            raise UserError("found no network in the eclipse-sumo package (tools/game, tools/sumolib/scenario)")
        results = check_networks(networks, args.episodes, args.seed, report=lambda line: print(line, flush=True))
        return 0 if all(r.passed for r in results) else 1
    if args.osm or args.out:
        if not (args.osm and args.out) or args.folders:
            raise UserError("--osm FILE.osm and --out FOLDER go together (and without folders to rebuild)")
        _osm(args.osm, args.out)
        return 0
    from sfdpo_sumo.network_build import build_all, build_network

    built: list[Path | None] = [build_network(folder) for folder in args.folders] if args.folders else build_all()
    for folder, net_file in zip(args.folders or built, built):
        if net_file is None:
            raise UserError(f"{folder} has no .nod.xml and .edg.xml (nor an .osm file) to build a network from")
        print(f"built {net_file}")
    return 0


def _osm(osm_file: Path, out: Path) -> None:
    import shutil

    from sfdpo_sumo.osm import build_osm_scenario
    from sfdpo_sumo.scenario import load_scenario

    net_file = build_osm_scenario(osm_file, out)
    try:
        scenario = load_scenario(out)  # usable as it is: roads, junctions, demand through them
    except UserError as error:
        shutil.rmtree(out, ignore_errors=True)
        raise UserError(f"{osm_file} gives no usable scenario: {error}") from None
    network = scenario.network
    signalised = len({m.junction for m in network.movements if m.signal >= 0})
    print(
        f"built {net_file} from {osm_file}: {len(network.edge_length)} edges, {len(network.junction_ids)} "
        f"junctions ({signalised} signalised), {len(scenario.av_routes)} AV routes generated; "
        f"episodes of up to {scenario.horizon:g} s"
    )
    print(f"next: make eval SCENARIO={out}  (or: python -m sfdpo_sumo evaluate --policy sumo --scenario {out})")


def _train(config: TrainConfig, resume: bool) -> int:
    from sfdpo_sumo.algos import ALGORITHMS
    from sfdpo_sumo.retired import RETIRED_ALGO_CONFIG, without_retired
    from sfdpo_sumo.train.trainer import train

    config.validate()
    algo_config = without_retired(config.algo_config, RETIRED_ALGO_CONFIG, "--algo-set")
    check_typed(ALGORITHMS[config.algo].config_class, algo_config, "--algo-set")
    out = config.run_folder()
    try:
        run_dir = train(config, resume=resume)
    except KeyboardInterrupt:
        print(
            f"interrupted; checkpoint saved. Continue with: python -m sfdpo_sumo train --algo {config.algo} "
            f"--scenario {config.scenario} --out {out} --resume",
            file=sys.stderr,
        )
        return 130
    print(
        f"run folder: {run_dir}\n  progress: {run_dir / 'progress.csv'}\n  checkpoints: "
        f"{run_dir / 'checkpoints'}\n  plots: {run_dir / 'plots'}"
    )
    return 0


def _replay(args: ReplayOptions) -> None:
    import os

    from sfdpo_sumo import make_env
    from sfdpo_sumo.policies import run_episode
    from sfdpo_sumo.train.checkpoint_policy import CheckpointPolicy

    if args.gui and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise UserError(
            "no display for sumo-gui (DISPLAY is not set); run it where there is one (or under xvfb-run), "
            "or replay without --gui: the same seed gives the same episode"
        )
    assert args.checkpoint is not None  # a required option
    policy = CheckpointPolicy(args.checkpoint, seed=args.seed)
    env = make_env(args.scenario, backend="traci", gui=args.gui, **policy.env_options)
    try:
        run_episode(env, policy, args.seed)
        metrics = env.episode_metrics()
    finally:
        env.close()
    keys = ("success_rate", "disparity_ratio", "deadlocks", "collisions", "timeouts")
    print(" ".join(f"{k}={metrics[k]:.3g}" for k in keys))


def main(argv: Sequence[str] | None = None) -> int:
    try:
        return run(argv)
    except UserError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
