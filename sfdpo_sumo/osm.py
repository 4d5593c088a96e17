"""OpenStreetMap in one command: `python -m sfdpo_sumo networks --osm FILE.osm --out networks/NAME`.

netconvert turns the OSM extract into a scenario folder with SUMO's recommended import options
(sumo.dlr.de/docs/Networks/Import/OpenStreetMap.html, "Recommended netconvert Options"), for cars:

- SUMO's type map for OSM roads (`data/typemap/osmNetconvert.typ.xml`: lanes, speed limits and
  who may drive on each `highway=*` tag), keeping only edges that passenger cars may use;
- junctions that OSM draws as clusters of nodes joined into one (`--junctions.join`), geometry-only
  nodes removed, roundabouts and motorway on/off-ramps guessed;
- traffic lights from OSM's signal nodes, joined per junction (`--tls.guess-signals`,
  `--tls.join`, `--tls.discard-simple`), actuated as SUMO recommends;
- isolated edges (unconnected to the rest) removed, so that every route generated stays on one
  connected network.

The folder gets the network, a copy of the OSM file (its source: `python -m sfdpo_sumo networks
FOLDER` rebuilds from it) and a scenario.toml that sets nothing yet; demand is generated from the
network on first use and limits follow the routes (docs/networks.md).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from sfdpo_sumo.errors import ScenarioError, UserError
from sfdpo_sumo.sim.backend import sumo_binary

OSM_SUFFIXES = (".osm", ".osm.xml", ".osm.gz", ".osm.xml.gz")


def osm_options(typemap: Path) -> list[str]:
    """SUMO's recommended netconvert options for an OSM import, for a network of cars."""
    return [
        "--type-files",
        str(typemap),
        "--keep-edges.by-vclass",
        "passenger",
        "--remove-edges.isolated",
        "--geometry.remove",
        "--roundabouts.guess",
        "--ramps.guess",
        "--junctions.join",
        "--junctions.corner-detail",
        "5",
        "--tls.guess-signals",
        "--tls.discard-simple",
        "--tls.join",
        "--tls.default-type",
        "actuated",
        "--output.street-names",
        "--output.original-names",
    ]


def typemap() -> Path:
    import sumo

    path = Path(sumo.SUMO_HOME) / "data" / "typemap" / "osmNetconvert.typ.xml"
    if not path.is_file():
        raise UserError(f"SUMO's OSM type map is missing ({path}); reinstall eclipse-sumo (make install)")
    return path


def osm_source(folder: Path) -> Path | None:
    """The OSM file a scenario folder was built from, if any."""
    found = sorted(p for p in Path(folder).iterdir() if p.name.endswith(OSM_SUFFIXES))
    return found[0] if found else None


def convert(osm_file: Path, output: Path) -> Path:
    """netconvert osm_file into output (a .net.xml), run in the output's folder with relative names."""
    command = [sumo_binary("netconvert"), "--osm-files", osm_file.name, *osm_options(typemap())]
    command += ["--output-file", output.name]
    done = subprocess.run(command, capture_output=True, text=True, cwd=output.parent)
    if done.returncode != 0 or not output.is_file():
        message = " ".join((done.stderr or done.stdout).split())[:300]
        raise ScenarioError(f"netconvert could not import {osm_file.name}: {message}")
    return output


SCENARIO_TOML = """\
# Built from {source} by `python -m sfdpo_sumo networks --osm` (netconvert, SUMO's recommended OSM
# options for cars). Every setting is optional and defaults as in sfdpo_sumo/scenario/settings.py
# (Settings); `--set KEY=VALUE` overrides any of them. Demand is generated from the network (routes
# through its junctions, 1000 HV/h); each AV's time limit and the episode's horizon follow its route's
# free-flow travel time (docs/networks.md). For example:
# av_count = 8
# vehicles_per_hour = 1000.0
# horizon = 300.0
"""


def build_osm_scenario(osm_file: Path, out: Path) -> Path:
    """A scenario folder at `out` from an OSM extract: network, source copy, scenario.toml; returns
    the network. The folder must be new or empty, so that nothing of another scenario is mixed in."""
    osm_file, out = Path(osm_file), Path(out)
    if not osm_file.is_file():
        raise UserError(f"no OSM file at {osm_file}")
    if not osm_file.name.endswith(OSM_SUFFIXES):
        raise UserError(f"{osm_file} is not an OSM extract (expected a name ending in {', '.join(OSM_SUFFIXES)})")
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UserError(f"{out} exists and is not an empty folder; give --out a new folder, e.g. networks/<name>")
    name = out.name
    out.mkdir(parents=True, exist_ok=True)
    suffix = next(s for s in sorted(OSM_SUFFIXES, key=len, reverse=True) if osm_file.name.endswith(s))
    source = out / f"{name}{suffix}"
    try:
        shutil.copyfile(osm_file, source)
        net_file = convert(source, out / f"{name}.net.xml")
        (out / "scenario.toml").write_text(SCENARIO_TOML.format(source=osm_file.name))
    except BaseException:
        shutil.rmtree(out, ignore_errors=True)  # no half-built scenario left behind
        raise
    return net_file
