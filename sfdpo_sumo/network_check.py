"""`python -m sfdpo_sumo networks --check` (`make networks-check`): every road network that SUMO itself
ships, evaluated with SUMO's own driver, one line each.

The networks are the eclipse-sumo package's `tools/game/*` and `tools/sumolib/scenario/scenarios/*`
(`.net.xml` and `.net.xml.gz`): city grids, OpenStreetMap imports, motorway ramps, the RiLSA
examples, rail and racing nets. Each runs as a new user would run it, `python -m sfdpo_sumo
evaluate --policy sumo --episodes N --scenario <file>` in its own process, with nothing but the
defaults (generated demand, limits from the routes). It either evaluates, and its line says how its
AVs ended (arrived, timed out, crashed), or it is refused with the one-line reason the command
gives. A traceback, a crash of the process or timeouts in more than 5 % of the AVs' trips fail the
check.
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import sfdpo_sumo

NETWORK_FOLDERS = ("tools/game", "tools/sumolib/scenario/scenarios")
MAX_TIMEOUT_SHARE = 0.05  # of the AVs' trips, on each network that evaluates
WALL_LIMIT_S = 1800  # per network


def sumo_home() -> Path:
    import sumo

    return Path(sumo.SUMO_HOME)


def sumo_networks() -> list[Path]:
    """The road networks the installed eclipse-sumo package ships, sorted by path."""
    home = sumo_home()
    found: list[Path] = []
    for folder in NETWORK_FOLDERS:
        root = home / folder
        if root.is_dir():
            found += [p for p in root.rglob("*") if p.name.endswith((".net.xml", ".net.xml.gz")) and p.is_file()]
    return sorted(found)


@dataclass
class NetworkCheck:
    network: Path
    status: str  # "ok", "refused", "timeouts" (more than MAX_TIMEOUT_SHARE), "failed"
    message: str = ""  # refused / failed: why, in one line
    avs: int = 0
    arrived: int = 0
    timeouts: int = 0
    collisions: int = 0  # AVs whose trip ended in a collision
    wall_s: float = 0.0

    @property
    def passed(self) -> bool:
        return self.status in ("ok", "refused")

    def line(self, width: int = 68) -> str:
        name = _short(self.network)
        if self.status in ("refused", "failed"):
            return f"{self.status:<9}{name:<{width}} {self.message.replace(str(self.network), name)}"
        share = self.timeouts / self.avs if self.avs else 0.0
        over = f" > {MAX_TIMEOUT_SHARE:.0%}" if self.status == "timeouts" else ""
        return (
            f"{self.status:<9}{name:<{width}} {self.avs:3d} AVs: {self.arrived:3d} arrived, "
            f"{self.timeouts:2d} timed out ({share:4.0%}{over}), {self.collisions:2d} crashed  [{self.wall_s:.0f} s]"
        )


def _short(network: Path) -> str:
    try:
        return str(network.relative_to(sumo_home() / "tools"))
    except ValueError:
        return str(network)


def check_network(network: Path, episodes: int = 1, seed: int = 1000, timeout_s: float = WALL_LIMIT_S) -> NetworkCheck:
    """Evaluate SUMO's own driver on a network in a child process, as the command line would."""
    # The child imports this very package (a checkout or an installed copy), whatever its cwd.
    package_root = str(Path(sfdpo_sumo.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (package_root, os.environ.get("PYTHONPATH")) if p)}
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="sfdpo-netcheck-") as out:
        command = [sys.executable, "-m", "sfdpo_sumo", "evaluate", "--policy", "sumo", "--episodes", str(episodes)]
        command += ["--seed", str(seed), "--scenario", str(network), "--out", out]
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=timeout_s, env=env)
        except subprocess.TimeoutExpired:
            return NetworkCheck(network, "failed", f"took longer than {timeout_s:g} s", wall_s=timeout_s)
        wall = time.perf_counter() - start
        errors = [line for line in done.stderr.splitlines() if line.startswith("error: ")]
        if done.returncode == 2 and errors and "Traceback" not in done.stderr:
            return NetworkCheck(network, "refused", errors[-1].removeprefix("error: "), wall_s=wall)
        if done.returncode != 0:
            lines = [line for line in done.stderr.splitlines() if line.strip()]
            last = lines[-1].strip() if lines else f"exit code {done.returncode}"
            return NetworkCheck(network, "failed", f"exit code {done.returncode}: {last}", wall_s=wall)
        with open(Path(out) / "vehicles.csv", newline="") as handle:
            outcomes = [row["outcome"] for row in csv.DictReader(handle) if row["kind"] == "av"]
    result = NetworkCheck(
        network,
        "ok",
        avs=len(outcomes),
        arrived=outcomes.count("arrived"),
        timeouts=outcomes.count("timeout"),
        collisions=outcomes.count("collision"),
        wall_s=wall,
    )
    if result.avs and result.timeouts > MAX_TIMEOUT_SHARE * result.avs:
        result.status = "timeouts"
    return result


def check_networks(
    networks: Iterable[Path], episodes: int = 1, seed: int = 1000, report: Callable[[str], None] = print
) -> list[NetworkCheck]:
    """Check each network in turn, reporting its line as soon as it is done, then a summary line."""
    results = []
    for network in networks:
        result = check_network(Path(network), episodes, seed)
        report(result.line())
        results.append(result)
    report(summary(results))
    return results


def summary(results: list[NetworkCheck]) -> str:
    evaluated = [r for r in results if r.status in ("ok", "timeouts")]
    avs, timeouts = sum(r.avs for r in evaluated), sum(r.timeouts for r in evaluated)
    counts = {status: sum(r.status == status for r in results) for status in ("ok", "refused", "timeouts", "failed")}
    return (
        f"{len(results)} networks: {len(evaluated)} evaluated ({counts['timeouts']} with more than "
        f"{MAX_TIMEOUT_SHARE:.0%} timeouts; {timeouts} of {avs} AV trips timed out in all), "
        f"{counts['refused']} refused in one line, {counts['failed']} failed"
    )
