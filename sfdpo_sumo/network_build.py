"""Rebuild each scenario's .net.xml from its plain-XML sources (.nod.xml, .edg.xml, .con.xml) with
SUMO's netconvert, from the installed eclipse-sumo package."""

from __future__ import annotations

import subprocess
from pathlib import Path

from sfdpo_sumo.errors import ScenarioError
from sfdpo_sumo.scenario.scenario import REPO_NETWORKS
from sfdpo_sumo.sim.backend import sumo_binary


def build_network(folder: Path) -> Path | None:
    """netconvert the folder's sources into <name>.net.xml: its plain XML, or else the OpenStreetMap
    file it was built from (sfdpo_sumo/osm.py); None if it has neither."""
    from sfdpo_sumo.osm import convert, osm_source

    folder = Path(folder)
    if not folder.is_dir():
        raise ScenarioError(f"no folder {folder}")
    nodes = sorted(folder.glob("*.nod.xml"))
    edges = sorted(folder.glob("*.edg.xml"))
    existing = sorted(folder.glob("*.net.xml"))
    output = existing[0] if len(existing) == 1 else folder / f"{folder.name}.net.xml"
    if not nodes or not edges:
        source = osm_source(folder)
        return convert(source, output) if source else None
    # Relative names, run inside the folder: the header netconvert writes stays machine-independent.
    command = [
        sumo_binary("netconvert"),
        "--node-files",
        ",".join(p.name for p in nodes),
        "--edge-files",
        ",".join(p.name for p in edges),
        "--output-file",
        output.name,
        "--no-turnarounds",
        "true",
    ]
    connections = sorted(folder.glob("*.con.xml"))
    if connections:
        command += ["--connection-files", ",".join(p.name for p in connections)]
    done = subprocess.run(command, capture_output=True, text=True, cwd=folder)
    if done.returncode != 0:
        message = " ".join((done.stderr or done.stdout).split())[:300]
        raise ScenarioError(f"netconvert failed for {folder}: {message}")
    return output


def build_all(root: Path = REPO_NETWORKS) -> list[Path | None]:
    """Rebuild every scenario folder under root (the checkout's networks/) that has sources."""
    if not root.is_dir():
        raise ScenarioError(f"no folder {root} to rebuild; name the scenario folders to rebuild")
    return [p for p in (build_network(folder) for folder in sorted(root.iterdir()) if folder.is_dir()) if p]


def generated_grid(folder: Path, size: int = 5, length: float = 150.0) -> Path:
    """A size x size two-lane grid from SUMO's netgenerate (for scaling measurements); built once."""
    output = Path(folder) / f"grid{size}x{size}.net.xml"
    if not output.exists():
        output.parent.mkdir(parents=True, exist_ok=True)
        done = subprocess.run(
            [
                sumo_binary("netgenerate"),
                "--grid",
                "--grid.number",
                str(size),
                "--grid.length",
                f"{length:g}",
                "--grid.attach-length",
                "100",
                "--default.lanenumber",
                "2",
                "--no-turnarounds",
                "true",
                "-o",
                output.name,
            ],
            capture_output=True,
            text=True,
            cwd=output.parent,
        )
        if done.returncode != 0:
            raise ScenarioError(f"netgenerate failed: {' '.join(done.stderr.split())[:300]}")
    return output
