"""OpenStreetMap in one command: an extract becomes a scenario folder that evaluates as it is."""

from __future__ import annotations

import pandas as pd
import pytest
from conftest import cli

# A small town centre: a primary road west-east with a signalised crossing of a residential street
# and, further east, a T-junction; a footway (no cars) and a street far away, joined to nothing.
NODES = {
    1: (52.5210, 13.4000),
    2: (52.5210, 13.4040),  # traffic signals
    3: (52.5210, 13.4080),
    4: (52.5210, 13.4120),
    5: (52.5228, 13.4040),
    6: (52.5192, 13.4040),
    7: (52.5192, 13.4080),
    8: (52.5200, 13.4010),
    9: (52.5222, 13.4070),
    10: (52.5300, 13.4200),
    11: (52.5300, 13.4240),
}
WAYS = {
    100: ([1, 2, 3, 4], {"highway": "primary", "name": "Hauptstrasse", "maxspeed": "50"}),
    101: ([5, 2, 6], {"highway": "residential", "name": "Querweg"}),
    102: ([3, 7], {"highway": "residential", "name": "Seitenweg"}),
    103: ([8, 9], {"highway": "footway"}),
    200: ([10, 11], {"highway": "residential", "name": "Einsam"}),
}


def write_osm(path):
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', '<osm version="0.6" generator="sfdpo-sumo tests">']
    lines.append('  <bounds minlat="52.518" minlon="13.399" maxlat="52.531" maxlon="13.425"/>')
    for node_id, (lat, lon) in NODES.items():
        tag = '<tag k="highway" v="traffic_signals"/>' if node_id == 2 else ""
        lines.append(f'  <node id="{node_id}" version="1" lat="{lat}" lon="{lon}">{tag}</node>')
    for way_id, (refs, tags) in WAYS.items():
        lines.append(f'  <way id="{way_id}" version="1">')
        lines += [f'    <nd ref="{ref}"/>' for ref in refs]
        lines += [f'    <tag k="{k}" v="{v}"/>' for k, v in tags.items()]
        lines.append("  </way>")
    lines.append("</osm>")
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.slow  # netconvert, then an evaluation: the refusal test below keeps osm.py in the fast tier
def test_osm_extract_becomes_a_scenario_that_evaluates(tmp_path):
    import sumolib

    osm = write_osm(tmp_path / "town.osm")
    folder = tmp_path / "networks" / "town"
    done = cli("networks", "--osm", str(osm), "--out", str(folder))
    assert done.returncode == 0, done.stderr
    assert "built" in done.stdout and "make eval SCENARIO=" in done.stdout
    assert sorted(p.name for p in folder.iterdir()) == ["scenario.toml", "town.net.xml", "town.osm"]

    net_file = folder / "town.net.xml"
    header = net_file.read_text()[:4000]  # netconvert writes its configuration at the top
    for option in ("junctions.join", "tls.guess-signals", "ramps.guess", "remove-edges.isolated", "tls.join"):
        assert f'<{option} value="true"/>' in header, option
    assert "osmNetconvert.typ.xml" in header and '<keep-edges.by-vclass value="passenger"/>' in header

    net = sumolib.net.readNet(str(net_file))
    ways = {edge.getID().lstrip("-").split("#")[0] for edge in net.getEdges()}
    assert {"100", "101", "102"} <= ways
    assert "103" not in ways  # the footway: no cars
    assert "200" not in ways  # the isolated street
    assert net.getTrafficLights(), "the signal node became a traffic light"

    evaluation = tmp_path / "eval"
    done = cli("evaluate", "--policy", "sumo", "--scenario", str(folder), "--episodes", "1", "--out", str(evaluation))
    assert done.returncode == 0, done.stderr
    vehicles = pd.read_csv(evaluation / "vehicles.csv")
    avs = vehicles[vehicles["kind"] == "av"]
    assert len(avs) == 8 and (avs["outcome"] == "arrived").all(), avs["outcome"].tolist()

    rebuilt = cli("networks", str(folder))  # the folder keeps its source: it rebuilds from it
    assert rebuilt.returncode == 0 and "built" in rebuilt.stdout, rebuilt.stderr


def test_osm_needs_a_new_folder_and_an_osm_file(tmp_path):
    osm = write_osm(tmp_path / "town.osm")
    occupied = tmp_path / "occupied"
    occupied.mkdir()
    (occupied / "keep.txt").write_text("mine")
    for args, fragment in (
        (["--osm", str(osm), "--out", str(occupied)], "not an empty folder"),
        (["--osm", str(tmp_path / "missing.osm"), "--out", str(tmp_path / "x")], "no OSM file"),
        (["--osm", str(osm)], "go together"),
    ):
        done = cli("networks", *args)
        assert done.returncode == 2, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and fragment in lines[0], done.stderr
    assert (occupied / "keep.txt").read_text() == "mine"
