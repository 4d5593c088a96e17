"""The road networks SUMO itself ships: each evaluates with SUMO's own driver (few timeouts, limits
that follow the routes) or is refused in one line. One network per kind here; `make
networks-check` runs all 28."""

from __future__ import annotations

import pytest

from sfdpo_sumo.network_check import MAX_TIMEOUT_SHARE, check_network, sumo_home, sumo_networks

REPRESENTATIVE = {
    "signalised city grid (and unregulated junctions)": "tools/game/grid6/grid6.net.xml",
    "OSM-derived, with hand-switched signals": "tools/game/A10KW/osm.net.xml",
    "motorway ramp": "tools/game/ramp/ramp.net.xml",
    "RiLSA real-world": "tools/sumolib/scenario/scenarios/RealWorld/RiLSA_example1/net.net.xml",
    "gzipped city": "tools/game/fkk_in/ingolstadt.net.xml.gz",
}


def test_the_sumo_package_ships_the_28_networks():
    names = [str(p.relative_to(sumo_home())) for p in sumo_networks()]
    assert len(names) == 28, names
    assert set(REPRESENTATIVE.values()) <= set(names)


# The grid runs in the fast tier (it has the unregulated junctions); the other kinds take 4-5 s each.
FAST_KIND = "signalised city grid (and unregulated junctions)"


@pytest.mark.parametrize(
    "kind", [k if k == FAST_KIND else pytest.param(k, marks=pytest.mark.slow) for k in sorted(REPRESENTATIVE)]
)
def test_a_network_of_each_kind_evaluates_with_few_timeouts(kind):
    result = check_network(sumo_home() / REPRESENTATIVE[kind], episodes=1)
    assert result.status == "ok", result.line()
    assert result.avs == 8 and result.timeouts <= MAX_TIMEOUT_SHARE * result.avs, result.line()
    assert "arrived" in result.line()


def test_a_rail_network_is_refused_in_one_line():
    result = check_network(sumo_home() / "tools/game/rail/net.net.xml")
    assert result.status == "refused", result.line()
    assert "no drivable edges" in result.message and "\n" not in result.line()


def test_unregulated_junctions_have_no_right_of_way_but_crossing_paths_conflict():
    """grid6's fringe junctions are `unregulated`: SUMO writes no right-of-way matrix for them
    (sumolib's Node.areFoes raised KeyError there). Nobody yields; paths that cross conflict."""
    from sfdpo_sumo.scenario import RoadNetwork

    network = RoadNetwork(sumo_home() / "tools/game/grid6/grid6.net.xml")
    assert network.unregulated == ["gneJ10", "gneJ12", "gneJ14", "gneJ17"]
    junction = network.junction_ids.index("gneJ14")
    at = [m for m in network.movements if m.junction == junction]
    indices = [m.index for m in at]
    assert not network.must_yield[indices][:, indices].any()

    def conflict(a, b):
        (ma,) = [m for m in at if (m.from_edge, m.to_edge) == a]
        (mb,) = [m for m in at if (m.from_edge, m.to_edge) == b]
        return bool(network.conflicts[ma.index, mb.index])

    assert conflict(("gneE29", "bottom_out"), ("gneE30", "bottom_out"))  # merge into one edge
    assert conflict(("bottom_in", "gneE27"), ("gneE29", "bottom_out"))  # paths that cross
    assert not conflict(("bottom_in", "gneE31"), ("gneE26", "bottom_out"))  # apart


def test_hand_switched_signals_run_one_timed_program_real_ones_stay():
    """SUMO's game nets hold phases for 1,000-10,000 s (a player switches them); bs3d has one
    program per approach. They run as one timed program in which every link gets green."""
    import xml.etree.ElementTree as ElementTree

    from sfdpo_sumo.scenario import load_scenario

    bs3d = load_scenario(sumo_home() / "tools/game/bs3d/bs.net.xml")
    assert len(bs3d.signals.replaced) == 1 and bs3d.additional_files
    programs = ElementTree.parse(bs3d.additional_files[0]).getroot().findall("tlLogic")
    assert {p.get("id") for p in programs} == set(bs3d.signals.replaced)
    for program in programs:
        phases = program.findall("phase")
        assert len(phases) == 12  # its 4 programs of 3 phases, in a row
        assert max(float(p.get("duration")) for p in phases) <= bs3d.settings.max_phase_duration
        states = [p.get("state") for p in phases]
        assert all(any(s[link] in "Gg" for s in states) for link in range(len(states[0]))), program.get("id")
    ingolstadt = load_scenario(sumo_home() / "tools/game/fkk_in/ingolstadt.net.xml.gz")
    assert ingolstadt.network.signal_ids and not ingolstadt.signals.replaced and not ingolstadt.additional_files


def test_limits_follow_the_routes_where_the_scenario_sets_none():
    from sfdpo_sumo.scenario import load_scenario

    crossing = load_scenario("crossing")  # its scenario.toml sets both: unchanged
    assert crossing.horizon == 120.0 and set(crossing.time_limits.values()) == {90.0}
    assert load_scenario("crossing", horizon=300.0).horizon == 300.0

    rilsa = load_scenario(sumo_home() / "tools/sumolib/scenario/scenarios/RealWorld/RiLSA_example1/net.net.xml")
    s, network = rilsa.settings, rilsa.network
    for route_id in rilsa.av_routes:
        edges = rilsa.routes[route_id]
        free_flow = network.free_flow_time(edges)
        assert free_flow > sum(network.edge_length[e] for e in edges) / max(network.edge_speed.values())
        # a multiple of the free-flow time, a margin, and the signals' longest reds on the way
        assert rilsa.time_limits[route_id] > s.time_limit.factor * free_flow + s.time_limit.margin
    assert rilsa.horizon == pytest.approx(s.av_depart_window[1] + max(rilsa.time_limits.values()), abs=1.0)
    fixed = load_scenario(rilsa.net_file, max_time_in_network=200.0)
    assert set(fixed.time_limits.values()) == {200.0} and fixed.horizon == s.av_depart_window[1] + 200.0
