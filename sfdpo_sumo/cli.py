"""Command line: `python -m sfdpo_sumo evaluate|bench|networks|train|...` (the Makefile wraps these).

Bad input ends with one line on stderr that says what is wrong and what to do, and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.train.trainer import TrainConfig


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, not argparse's usage block
        raise UserError(f"{message} (see `python -m sfdpo_sumo {self.prog.split()[-1]} --help`)")


def _option_value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _settings(pairs: Sequence[str]) -> dict[str, Any]:
    options = {}
    for pair in pairs:
        if "=" not in pair:
            raise UserError(f"--set expects KEY=VALUE, got {pair!r}")
        key, value = pair.split("=", 1)
        options[key.strip()] = _option_value(value)
    return options


def _int_at_least(minimum: int) -> Callable[[str], int]:
    """argparse type: a whole number >= minimum, with a message that says so."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{text!r} must be >= {minimum}")
        return value

    return parse


_non_negative_int = _int_at_least(0)
_positive_int = _int_at_least(1)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sfdpo_sumo", description="Socially friendly driving on SUMO: train, evaluate, measure.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    evaluate = commands.add_parser("evaluate", help="run a policy and write its CSVs (episodes, vehicles, ...)")
    evaluate.add_argument("--policy", choices=["sumo", "random"], default="sumo")
    evaluate.add_argument("--checkpoint", type=Path, help="evaluate a trained policy (its mean action) instead")
    evaluate.add_argument("--scenario", default="crossing", help="a name under networks/ or a scenario folder")
    evaluate.add_argument("--episodes", type=_positive_int, default=3)
    evaluate.add_argument("--seed", type=_non_negative_int, default=1000, help="traffic seed of the first episode")
    evaluate.add_argument("--out", type=Path, default=Path("runs/eval"))
    evaluate.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="override scenario settings")
    evaluate.add_argument(
        "--sumo-outputs",
        action="store_true",
        help="also keep SUMO's tripinfo, SSM, fcd, statistic and collision files under OUT/sumo/ "
        "and write conflicts.csv",
    )

    bench = commands.add_parser("bench", help="environment overhead against a bare libsumo loop")
    bench.add_argument("--scenario", default="crossing")
    bench.add_argument("--episodes", type=_positive_int, default=5)
    bench.add_argument("--seed", type=_non_negative_int, default=0)
    bench.add_argument("--out", type=Path, default=Path("runs/bench.json"))
    bench.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE")

    networks = commands.add_parser(
        "networks",
        help="rebuild .net.xml files from their sources (plain XML or OSM) with netconvert, import an "
        "OpenStreetMap extract (--osm), or check every network SUMO ships (--check)",
    )
    networks.add_argument(
        "folders",
        nargs="*",
        type=Path,
        help="scenario folders to rebuild (default: every shipped one); with --check, the networks to "
        "check (default: every network SUMO ships)",
    )
    networks.add_argument("--osm", type=Path, metavar="FILE.osm", help="build a scenario folder (--out) from it")
    networks.add_argument("--out", type=Path, metavar="FOLDER", help="the new scenario folder of --osm")
    networks.add_argument(
        "--check",
        action="store_true",
        help="evaluate SUMO's own driver on each network, one line each (make networks-check)",
    )
    networks.add_argument("--episodes", type=_positive_int, default=1, help="episodes per network with --check")
    networks.add_argument("--seed", type=_non_negative_int, default=1000, help="first traffic seed with --check")

    report = commands.add_parser("report", help="figures and report.md for an evaluation or run folder")
    report.add_argument("folder", type=Path)

    compare = commands.add_parser("compare", help="evaluations side by side on their common traffic seeds")
    compare.add_argument("folders", nargs="+", type=Path)
    compare.add_argument("--out", type=Path, default=Path("runs/compare"))

    replay = commands.add_parser(
        "replay", help="drive a trained policy through SUMO over TraCI, in sumo-gui with --gui"
    )
    replay.add_argument("--checkpoint", type=Path, required=True)
    replay.add_argument("--scenario", default="crossing")
    replay.add_argument("--seed", type=_non_negative_int, default=1000)
    replay.add_argument("--gui", action="store_true", help="show the episode in sumo-gui (needs a display)")

    train = commands.add_parser("train", help="train IPPO, CoPO or SFDPO with parallel SUMO workers")
    train.add_argument("--scenario", default="crossing")
    train.add_argument("--algo", choices=["ippo", "copo", "sfdpo"], default="sfdpo")
    train.add_argument("--seed", type=_non_negative_int, default=0)
    train.add_argument("--steps", type=_positive_int, default=TrainConfig.steps, help="env steps in all")
    train.add_argument("--workers", type=_positive_int, default=2)
    train.add_argument("--steps-per-iteration", type=_positive_int, default=TrainConfig.steps_per_iteration)
    train.add_argument("--out", type=Path, default=None, help="run folder (default runs/<algo>-<scenario>-s<seed>)")
    train.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    train.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="rollout workers as local processes or as Ray actors",
    )
    train.add_argument("--ray-address", default=None, help="join this Ray cluster (default: start a local Ray)")
    train.add_argument(
        "--validation-episodes",
        type=_non_negative_int,
        default=TrainConfig.validation_episodes,
        help="episodes (mean actions, fixed validation seeds) that pick best.pt; 0: best training success",
    )
    train.add_argument(
        "--validate-every",
        type=_positive_int,
        default=TrainConfig.validate_every,
        help="iterations between validations",
    )
    train.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="override scenario settings")
    train.add_argument("--algo-set", nargs="*", default=[], metavar="KEY=VALUE", help="override the method's config")
    return parser


def run(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "evaluate":
        from sfdpo_sumo.evaluate import CSV_FILES, evaluate, summary_table
        from sfdpo_sumo.policies import REFERENCE_POLICIES

        options = _settings(args.set)
        if args.checkpoint:
            from sfdpo_sumo.train.policy import CheckpointPolicy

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
        written = ", ".join(name for name in CSV_FILES if (args.out / name).exists())
        print(
            f"wrote {written} in {args.out}"
            + (f" and SUMO's files in {args.out / 'sumo'}" if args.sumo_outputs else "")
        )
    elif args.command == "bench":
        from sfdpo_sumo.bench import run_bench

        result = run_bench(args.scenario, episodes=args.episodes, seed=args.seed, **_settings(args.set))
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n")
        print(json.dumps(result, indent=2))
    elif args.command == "train":
        from sfdpo_sumo.train.trainer import train

        out = args.out or Path("runs") / f"{args.algo}-{Path(args.scenario).name}-s{args.seed}"
        config = TrainConfig(
            scenario=args.scenario,
            algo=args.algo,
            seed=args.seed,
            steps=args.steps,
            workers=args.workers,
            out=str(out),
            steps_per_iteration=args.steps_per_iteration,
            env_options=_settings(args.set),
            algo_config=_settings(args.algo_set),
            backend=args.backend,
            ray_address=args.ray_address,
            validation_episodes=args.validation_episodes,
            validate_every=args.validate_every,
        )
        try:
            run_dir = train(config, resume=args.resume)
        except KeyboardInterrupt:
            print(
                f"interrupted; checkpoint saved. Continue with: python -m sfdpo_sumo train --algo {args.algo} "
                f"--scenario {args.scenario} --out {out} --resume",
                file=sys.stderr,
            )
            return 130
        print(
            f"run folder: {run_dir}\n  progress: {run_dir / 'progress.csv'}\n  checkpoints: "
            f"{run_dir / 'checkpoints'}\n  plots: {run_dir / 'plots'}"
        )
    elif args.command == "report":
        from sfdpo_sumo.metrics.report import build_report

        print(f"wrote {build_report(args.folder)}")
    elif args.command == "compare":
        from sfdpo_sumo.metrics.compare import compare

        for path in compare(args.folders, args.out):
            print(f"wrote {path}")
    elif args.command == "replay":
        _replay(args)
    elif args.command == "networks":
        return _networks(args)
    return 0


def _networks(args: argparse.Namespace) -> int:
    if args.check:
        from sfdpo_sumo.netcheck import check_networks, sumo_networks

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
    from sfdpo_sumo.networks import build_all, build_network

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


def _replay(args: argparse.Namespace) -> None:
    import os

    from sfdpo_sumo import make_env
    from sfdpo_sumo.train.policy import CheckpointPolicy

    if args.gui and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise UserError(
            "no display for sumo-gui (DISPLAY is not set); run it where there is one (or under xvfb-run), "
            "or replay without --gui: the same seed gives the same episode"
        )
    policy = CheckpointPolicy(args.checkpoint, seed=args.seed)
    env = make_env(args.scenario, backend="traci", gui=args.gui, **policy.env_options)
    try:
        observations, _ = env.reset(seed=args.seed)
        policy.begin_episode(args.seed)
        while env.agents:
            observations, *_ = env.step(policy.act({a: observations[a] for a in env.agents}))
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
