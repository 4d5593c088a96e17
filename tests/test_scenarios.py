"""Any SUMO network: shipped scenarios, bare .net.xml files from outside the project (signalised,
unsignalised, grids), a .sumocfg, generated demand, signals in observations and metrics, bad input."""

from __future__ import annotations

import subprocess

import numpy as np
import pandas as pd
import pytest
from conftest import cli, cli_in_process, constant, crossing_copy, episode_metrics_of
from test_cli import _one_line_error

from sfdpo_sumo import make_env
from sfdpo_sumo.env.observations import EGO
from sfdpo_sumo.scenario import load_scenario
from sfdpo_sumo.sim.backend import sumo_binary


@pytest.fixture(autouse=True)
def demand_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SFDPO_SUMO_CACHE", str(tmp_path / "cache"))


def _netconvert(folder, nodes: str, edges: str, name: str = "net") -> str:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.nod.xml").write_text(f"<nodes>{nodes}</nodes>")
    (folder / f"{name}.edg.xml").write_text(f"<edges>{edges}</edges>")
    subprocess.run(
        [sumo_binary("netconvert"), "-n", f"{name}.nod.xml", "-e", f"{name}.edg.xml", "-o", f"{name}.net.xml"],
        cwd=folder,
        check=True,
        capture_output=True,
    )
    return str(folder / f"{name}.net.xml")


def _signalised_crossing(folder) -> str:
    nodes = '<node id="C" x="0" y="0" type="traffic_light"/>' + "".join(
        f'<node id="{n}" x="{x}" y="{y}"/>'
        for n, x, y in (("N", 0, 120), ("S", 0, -120), ("E", 120, 0), ("W", -120, 0))
    )
    edges = "".join(
        f'<edge id="{a}{b}" from="{a}" to="{b}" numLanes="1" speed="13.9"/>'
        for n in "NSEW"
        for a, b in ((n, "C"), ("C", n))
    )
    return _netconvert(folder, nodes, edges, "signals")


def _unsignalised_junction(folder) -> str:
    nodes = '<node id="C" x="0" y="0" type="priority"/>' + "".join(
        f'<node id="{n}" x="{x}" y="{y}"/>' for n, x, y in (("S", 0, -120), ("E", 120, 0), ("W", -120, 0))
    )
    edges = "".join(
        f'<edge id="{a}{b}" from="{a}" to="{b}" numLanes="1" speed="13.9" priority="{2 if "S" not in a + b else 1}"/>'
        for n in "SEW"
        for a, b in ((n, "C"), ("C", n))
    )
    return _netconvert(folder, nodes, edges, "tee")


def _grid(folder) -> str:
    folder.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [
            sumo_binary("netgenerate"),
            "--grid",
            "--grid.number",
            "3",
            "--grid.length",
            "120",
            "--default-junction-type",
            "right_before_left",
            "-o",
            "grid.net.xml",
        ],
        cwd=folder,
        check=True,
        capture_output=True,
    )
    return str(folder / "grid.net.xml")


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["crossing", "tjunction", "corridor", "grid"])
def test_shipped_scenario_trains_and_evaluates(tmp_path, scenario):
    out = tmp_path / "run"
    done = cli(
        "train",
        "--scenario",
        scenario,
        "--algo",
        "sfdpo",
        "--steps",
        "400",
        "--workers",
        "1",
        "--steps-per-iteration",
        "400",
        "--validation-episodes",
        "2",
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr[-1500:]
    for policy_args, folder in (
        (["--checkpoint", str(out / "checkpoints" / "latest.pt")], "learned"),
        (["--policy", "sumo"], "sumo"),
    ):
        done = cli_in_process(
            "evaluate", *policy_args, "--scenario", scenario, "--episodes", "1", "--out", str(tmp_path / folder)
        )
        assert done.returncode == 0, done.stderr[-1500:]
        vehicles = pd.read_csv(tmp_path / folder / "vehicles.csv")
        assert set(vehicles["kind"]) == {"av", "hv"}


@pytest.mark.parametrize(
    "make_net",
    [_signalised_crossing, _unsignalised_junction, _grid],
    ids=["signalised-crossing", "unsignalised-t", "grid"],
)
@pytest.mark.slow
def test_bare_network_from_outside_trains_2000_steps_and_evaluates(tmp_path, make_net):
    net = make_net(tmp_path / "elsewhere")
    out = tmp_path / "run"
    done = cli(
        "train",
        "--scenario",
        net,
        "--algo",
        "ippo",
        "--steps",
        "2000",
        "--workers",
        "2",
        "--steps-per-iteration",
        "1000",
        "--validation-episodes",
        "2",
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr[-1500:]
    assert pd.read_csv(out / "progress.csv")["env_steps"].iloc[-1] >= 2000
    done = cli_in_process(
        "evaluate", "--policy", "sumo", "--scenario", net, "--episodes", "2", "--out", str(tmp_path / "eval")
    )
    assert done.returncode == 0, done.stderr[-1500:]
    episodes = pd.read_csv(tmp_path / "eval" / "episodes.csv")
    assert (episodes["n_av"] > 0).all() and (episodes["n_hv"] > 0).all()
    assert (episodes["collisions"] == 0).all()


def test_a_grid_without_dead_end_fringe_gets_demand(tmp_path):
    # netgenerate's random networks have no dead-end fringe in general: any edge may start a route.
    folder = tmp_path / "random"
    folder.mkdir()
    subprocess.run(
        [
            sumo_binary("netgenerate"),
            "--rand",
            "--rand.iterations",
            "30",
            "--seed",
            "3",
            "--no-turnarounds",
            "true",
            "-o",
            "rand.net.xml",
        ],
        cwd=folder,
        check=True,
        capture_output=True,
    )
    env = make_env(str(folder / "rand.net.xml"), av_count=4, horizon=80.0, av_control="sumo")
    try:
        metrics = episode_metrics_of(env, constant((0.0, 0.0)), seed=0)
    finally:
        env.close()
    assert metrics["n_av"] > 0 and metrics["n_hv"] > 0


def test_signals_are_observed_and_red_light_running_counts(tmp_path):
    env = make_env("corridor", av_count=8)
    seen_red = False
    try:
        violations = 0
        for seed in (0, 1):
            observations, _ = env.reset(seed=seed)
            while env.agents:
                seen_red |= any(o[EGO["signal_stop"]] > 0 for o in observations.values())
                observations, *_ = env.step(constant((1.0, 0.0))(observations))
            violations += env.episode_metrics()["red_light_violations"]
    finally:
        env.close()
    assert seen_red, "a red light ahead must show in the observation"
    assert violations > 0, "AVs at full throttle through signalised crossings must run reds"
    env = make_env("corridor", av_control="sumo")
    try:
        assert episode_metrics_of(env, constant((0.0, 0.0)), seed=0)["red_light_violations"] == 0
    finally:
        env.close()


def test_the_shield_holds_full_throttle_avs_at_red_and_amber():
    """With the safety shield, AVs that ask for full throttle all the way still stop for every red
    and for every amber they can stop for: none enters against red."""
    env = make_env("corridor", safety_shield=True)
    try:
        for seed in (0, 1):
            metrics = episode_metrics_of(env, constant((1.0, 0.0)), seed=seed)
            assert metrics["red_light_violations"] == 0, seed
            assert metrics["n_av"] == 8
    finally:
        env.close()


def test_the_corridors_left_turns_wait_inside_the_junction_for_the_oncoming_approach():
    """SUMO's internal junctions: each left turn of the corridor waits at the end of its first
    internal lane, for the vehicles of the opposite approach (every movement from it it conflicts
    with), and nothing else has a waiting point."""
    network = load_scenario("corridor").network
    opposite = {"J2_J1": "W_J1", "W_J1": "J2_J1", "N1_J1": "S1_J1", "S1_J1": "N1_J1"}
    opposite |= {"J1_J2": "E_J2", "E_J2": "J1_J2", "N2_J2": "S2_J2", "S2_J2": "N2_J2"}
    waiting = [m for m in network.movements if np.isfinite(network.wait_point[m.index])]
    assert sorted(m.direction for m in waiting) == [0] * 8  # the eight left turns
    for m in waiting:
        assert 0 < network.wait_point[m.index] < network.path_length[m.index]
        waited_for = {network.movements[b].from_edge for b in np.flatnonzero(network.waits_inside[m.index])}
        assert waited_for == {opposite[m.from_edge]}, m


def test_permissive_turns_hand_the_left_turns_to_sumos_right_of_way_safely():
    """With shield_permissive_turns (and shield_red_timing) AVs at full throttle all the way still
    cross the corridor without a crash or a red run; left-turners get SUMO's right of way on the
    way and lose it once through."""
    env = make_env(
        "corridor", safety_shield=True, shield_inside_foes=True, shield_permissive_turns=True, shield_red_timing=True
    )
    try:
        given = set()
        original = env.shield.speed_mode_changes

        def recorded(live):
            changes = original(live)
            given.update(agent for agent, mode in changes.items() if mode & 0b1000)
            return changes

        env.shield.speed_mode_changes = recorded
        for seed in (0, 1):
            metrics = episode_metrics_of(env, constant((1.0, 0.0)), seed=seed)
            assert metrics["red_light_violations"] == 0 and metrics["collisions"] == 0, seed
            assert metrics["success_rate"] > 0.5, seed
            assert not env.shield.given_right_of_way - set(env.possible_agents), seed
        assert given  # some AV turned left at a permissive green
    finally:
        env.close()


@pytest.mark.slow
def test_speed_gain_hands_the_avs_sumos_lane_changes_for_speed_safely():
    """shield_speed_gain: SUMO may change an AV's lane for speed as well as to follow its route
    (laneChangeMode 256 + 1 + 16); AVs at full throttle that never ask for a lane cross the corridor
    without a crash or a red run, and change lanes within an edge where without it they do not.
    Without the shield it is refused."""
    import libsumo

    from sfdpo_sumo.errors import UserError

    changes = {}
    for speed_gain in (True, False):
        env = make_env("corridor", safety_shield=True, shield_inside_foes=True, shield_speed_gain=speed_gain)
        try:
            modes, changed = set(), 0
            for seed in (0, 2):
                observations, _ = env.reset(seed=seed)
                lanes: dict[str, str] = {}
                while env.agents:
                    for agent in env.agents:
                        modes.add(libsumo.vehicle.getLaneChangeMode(agent))
                        lane = libsumo.vehicle.getLaneID(agent)
                        before = lanes.get(agent, lane)
                        same_edge = before.rsplit("_", 1)[0] == lane.rsplit("_", 1)[0]
                        changed += not lane.startswith(":") and before != lane and same_edge
                        lanes[agent] = lane
                    observations, *_ = env.step(constant((1.0, 0.0))({a: observations[a] for a in env.agents}))
                metrics = env.episode_metrics()
                assert metrics["collisions"] == 0 and metrics["red_light_violations"] == 0, (speed_gain, seed)
        finally:
            env.close()
        assert modes == {256 | 1 | (16 if speed_gain else 0)}
        changes[speed_gain] = changed
    assert changes[True] > changes[False] == 0
    with pytest.raises(UserError, match="shield_speed_gain=true is part of the safety shield"):
        load_scenario("corridor", shield_speed_gain=True)


def test_a_queue_behind_a_red_light_is_no_standoff():
    """SUMO's drivers on the corridor queue at every red, some for longer than a standoff's 10 s, on
    paths that conflict with the cross traffic's queue: none of it is a standoff (a wait at red
    starts no standstill clock)."""
    env = make_env("corridor", av_control="sumo")
    try:
        metrics = episode_metrics_of(env, constant((0.0, 0.0)), seed=0)
        records = env.vehicle_records()
        queues = [j["max_queue"] for j in env.junction_records()]
    finally:
        env.close()
    assert max(r["waiting_time"] for r in records) >= 10.0 and max(queues) >= 3
    assert metrics["standoffs"] == 0


def test_a_red_run_counts_once_per_light():
    """A bare AV at full throttle counts each light it enters against red once: never more runs
    than lights on its route, and as many as the reads show (red before the line, red inside)."""
    env = make_env("corridor", av_count=8)
    try:
        episode_metrics_of(env, constant((1.0, 0.0)), seed=1)
        lights_on_route = {
            vehicle: sum(env.network.movements[m].signal >= 0 for m in movements)
            for vehicle, movements in env.vehicle_movements().items()
        }
        for record in env.vehicle_records():
            assert record["red_light_violations"] <= lights_on_route[record["vehicle_id"]]
    finally:
        env.close()


def test_sumocfg_is_a_scenario(tmp_path):
    folder = crossing_copy(tmp_path, "cfg")
    (folder / "run.sumocfg").write_text(
        '<configuration><input><net-file value="crossing.net.xml"/>'
        '<route-files value="crossing.rou.xml"/></input></configuration>'
    )
    env = make_env(str(folder / "run.sumocfg"))
    assert env.scenario.route_files[0].name == "crossing.rou.xml"
    env.close()


def test_network_without_drivable_edges(tmp_path):
    net = _netconvert(
        tmp_path / "walk",
        '<node id="a" x="0" y="0"/><node id="b" x="100" y="0"/><node id="c" x="100" y="100"/>',
        '<edge id="ab" from="a" to="b" allow="pedestrian"/><edge id="bc" from="b" to="c" allow="pedestrian"/>',
    )
    _one_line_error(cli("evaluate", "--scenario", net), "no drivable edges")


def test_demand_that_leaves_no_av(tmp_path):
    folder = crossing_copy(tmp_path, "nocross")
    demand = folder / "crossing.rou.xml"
    text = demand.read_text()
    for route in ("W_E", "W_N", "W_S", "E_W", "E_S", "E_N", "N_S", "N_E", "N_W", "S_N", "S_W", "S_E"):
        text = text.replace(f'<route id="{route}" edges="', f'<route id="{route}" edges="X ')
    demand.write_text(
        text.replace('edges="X ', 'edges="')
        .replace(' E_out"/>', '"/>')
        .replace(' N_out"/>', '"/>')
        .replace(' S_out"/>', '"/>')
        .replace(' W_out"/>', '"/>')
    )
    _one_line_error(cli("evaluate", "--scenario", str(folder)), "no AV")


def test_unreadable_demand(tmp_path):
    folder = crossing_copy(tmp_path, "badxml")
    (folder / "crossing.rou.xml").write_text("<routes><route id=")
    _one_line_error(cli("evaluate", "--scenario", str(folder)), "cannot read demand")


@pytest.mark.slow  # netconvert and an evaluation, the README's walk-through
def test_add_an_intersection_as_the_readme_says(tmp_path):
    """README "Add an intersection": copy a scenario, add a fifth arm to the crossing's plain XML,
    rebuild with `networks FOLDER`, drop the old demand so it is generated, evaluate, read the CSV,
    sweep the AV share."""
    folder = crossing_copy(tmp_path, "fivearm")
    nodes = folder / "crossing.nod.xml"
    nodes.write_text(
        nodes.read_text().replace("</nodes>", '    <node id="NE" x="110" y="110" type="dead_end"/>\n</nodes>')
    )
    edges = folder / "crossing.edg.xml"
    edges.write_text(
        edges.read_text().replace(
            "</edges>",
            '    <edge id="NE_in" from="NE" to="C" numLanes="1" speed="13.89"/>\n'
            '    <edge id="NE_out" from="C" to="NE" numLanes="1" speed="13.89"/>\n</edges>',
        )
    )
    assert cli("networks", str(folder)).returncode == 0
    (folder / "crossing.rou.xml").unlink()
    done = cli_in_process(
        "evaluate", "--policy", "sumo", "--scenario", str(folder), "--episodes", "1", "--out", str(tmp_path / "eval")
    )
    assert done.returncode == 0, done.stderr[-1500:]
    vehicles = pd.read_csv(tmp_path / "eval" / "vehicles.csv")
    assert vehicles["vehicle_id"].str.startswith("hv_").any()
    assert "NE_in" in (folder / "crossing.net.xml").read_text()
    # Step 5: the AV share swept, on the generated demand.
    out = tmp_path / "sweep"
    grid = ("--grid", "av_penetration=0,1", "--grid", "demand_scale=0.5,1")
    done = cli("sweep", "--scenario", str(folder), *grid, "--episodes", "1", "--out", str(out))
    assert done.returncode == 0, done.stderr[-1500:]
    table = pd.read_csv(out / "sweep.csv")
    assert len(table) == 4 and (out / "sweep.png").is_file()
    assert list(table["n_av"] > 0) == [False, False, True, True]


def test_right_of_way_follows_the_priority_road():
    """On the crossing (E-W the priority road, N-S minor), minor-road traffic gives way to straight
    major-road traffic and never the other way round; the observation carries it."""
    from sfdpo_sumo.env.observations import NEIGHBOUR_FIELDS
    from sfdpo_sumo.scenario import load_scenario

    network = load_scenario("crossing").network
    move = {(m.from_edge, m.to_edge): m.index for m in network.movements}
    minor, major = move["N_in", "S_out"], move["W_in", "E_out"]
    assert network.conflicts[minor, major]
    assert network.must_yield[minor, major] and not network.must_yield[major, minor]
    assert not network.must_yield[move["W_in", "S_out"], :].any(), "a major-road right turn yields to nobody"
    assert (network.must_yield <= network.conflicts).all()
    assert "has_right_of_way" in NEIGHBOUR_FIELDS and "yield_time_to_entry" in EGO


def test_a_left_turn_is_one_movement_through_both_of_its_internal_pieces():
    """SUMO splits a major-road left turn at an internal waiting point (:C_15_0, then :C_17_0). The
    vehicle on the second piece is still crossing, and every AV must still see it there as a foe:
    its movement holds and its exit lies ahead until it leaves the junction."""
    env = make_env("crossing", seed=3, av_routes=("W_N",), av_count=2, av_control="sumo")
    move = {(m.from_edge, m.to_edge): m for m in env.network.movements}
    left = move["W_in", "N_out"]
    assert left.internal_length == pytest.approx(5.01 + 14.34)  # the two lanes' lengths in crossing.net.xml
    roads_seen: set[str] = set()
    env.reset(seed=3)
    while env.agents:
        now = env.step_state
        for agent in env.agents:
            r = now.rows[agent]
            if now.vehicles.road[r].startswith(":"):
                roads_seen.add(now.vehicles.road[r])
                assert now.view.next_movement[r] == left.index, now.vehicles.road[r]
                assert 0.0 < now.view.dist_to_exit[r] <= left.internal_length
        env.step({a: np.zeros(2, np.float32) for a in env.agents})
    env.close()
    assert {":C_15", ":C_17"} <= roads_seen


def test_conflict_zones_are_where_two_paths_meet():
    """Two crossing paths meet over a few metres inside the junction, not over all of it; the
    major-road left-turner waiting at its internal stop point (5.0 m in, the end of :C_15_0) stands
    in the path of the minor-road left turn S->W, the crash that forensics found behind most
    shielded AVs' collisions, and clear of the paths it has not reached yet."""
    from sfdpo_sumo.env.neighbourhood import VEHICLE_LENGTH
    from sfdpo_sumo.scenario import load_scenario

    network = load_scenario("crossing").network
    move = {(m.from_edge[0], m.to_edge[0]): m.index for m in network.movements}
    length, entry, exit_ = network.path_length, network.zone_entry, network.zone_exit
    a, b = np.nonzero(network.conflicts)
    assert ((0.0 <= entry[a, b]) & (entry[a, b] < exit_[a, b]) & (exit_[a, b] <= length[a])).all()
    through, crossing = move["S", "N"], move["W", "E"]
    assert 0.0 < entry[through, crossing] and exit_[through, crossing] < length[through]
    assert exit_[through, crossing] - entry[through, crossing] < 0.5 * length[through]
    waiting_front = 5.0
    left, minor_left = move["W", "N"], move["S", "W"]
    assert entry[left, minor_left] < waiting_front < exit_[left, minor_left] + VEHICLE_LENGTH
    assert entry[left, move["S", "N"]] > waiting_front, "the minor-road through lane lies beyond the waiting point"


def test_a_scenario_mix_drives_each_episode_on_one_of_its_networks():
    """A mix, "crossing+corridor": each episode's network is drawn from its traffic seed (the same
    draw every time), both appear, and an episode runs end to end, one observation size on both."""
    from sfdpo_sumo.env.scenario_mix import scenario_of_episode

    env = make_env("crossing+corridor", safety_shield=True)
    try:
        seen = {}
        for seed in range(6):
            observations, _ = env.reset(seed=seed)
            seen[seed] = env.scenario.name
            assert {o.shape for o in observations.values()} == {(env.obs_size,)}
            if seed < 2:
                while env.agents:
                    observations, *_ = env.step(constant((0.5, 0.0))(observations))
                assert env.episode_metrics()["n_av"] == 8
        assert set(seen.values()) == {"crossing", "corridor"}
        assert all(seen[s] == ("crossing", "corridor")[scenario_of_episode(s, 2)] for s in seen)
    finally:
        env.close()


def test_a_queue_waiting_at_red_is_not_standing_still_for_the_deadlock_detector():
    """On the corridor with SUMO's driver, a vehicle held by its red or amber has a standstill clock of
    0, and once its light turns green the clock counts from then: a queue that waited through a
    45 s red is not a 40 s standstill (nor a deadlock) the moment it gets green."""
    env = make_env("corridor", av_control="sumo")
    try:
        deadlocks = held = 0
        for seed in (0, 1):
            env.reset(seed=seed)
            last_stopped: dict[str, float] = {}
            while env.agents:
                env.step({})
                now = env.step_state
                view = now.view
                for row, vehicle in enumerate(now.vehicles.ids):
                    if view.signal_state[row] >= 1 and not view.in_junction[row]:
                        assert view.standing_for[row] == 0.0, vehicle
                        last_stopped[vehicle] = now.time
                        held += now.vehicles.speed[row] < 0.1
                    elif vehicle in last_stopped:
                        assert view.standing_for[row] <= now.time - last_stopped[vehicle] + 1e-9, vehicle
            deadlocks += env.episode_metrics()["deadlocks"]
    finally:
        env.close()
    assert held > 50, "the corridor's lights must hold vehicles for this test to mean anything"
    assert deadlocks == 0


def test_each_movement_reads_its_light_and_when_it_next_switches():
    """The corridor's lights (netconvert's: 42 s green, 3 s amber per approach, from t = 0): a movement
    green in the first phase switches to stop at 42 s; one red in it goes at 45 s, after the other
    approach's amber; "G" is a priority green, "g" (a left turn) a permissive one."""
    from sfdpo_sumo.sim.sumo_codes import GREEN, RED

    env = make_env("corridor", av_control="sumo")
    try:
        env.reset(seed=0)
        time = env.kernel.time
        code, priority, switch_in = env._signals.read(env.kernel.signal_states(), time)
        first = env.scenario.signals.running["J1"][0].state
        for m, movement in enumerate(env.network.movements):
            if env.network.signal_ids[movement.signal] != "J1":
                continue
            character = first[movement.signal_link]
            if character in "Gg":
                assert code[m] == GREEN and priority[m] == (character == "G")
                assert switch_in[m] == pytest.approx(42.0 - time, abs=1e-6)
            else:
                assert code[m] == RED and not priority[m]
                assert switch_in[m] == pytest.approx(45.0 - time, abs=1e-6)
    finally:
        env.close()


def test_lane_yield_lets_the_av_behind_fall_back_for_two_avs_each_in_the_others_lane():
    """shield_lane_yield, on a real read of the corridor staged by its arrays: two AVs on J1_J2, one in
    the left lane turning right (its route goes on from the right lane only), one in the right lane
    turning left, 14 m apart at 13.9 m/s (too close for SUMO's lane changer, whose lane changes the
    AVs' commanded speed would not let it make room for). The one behind brakes, the one ahead keeps its
    action; level, the one further right brakes; out of range, or in a lane it may go on from, neither.
    Off unless asked for, and refused without the shield."""
    from dataclasses import replace

    from sfdpo_sumo.env.shield import LANE_YIELD_BRAKING, lane_yield
    from sfdpo_sumo.errors import UserError

    env = make_env("corridor", safety_shield=True, shield_lane_yield=True)
    try:
        observations, _ = env.reset(seed=0)
        while len(env.agents) < 2:
            observations, *_ = env.step(constant((1.0, 0.0))({a: observations[a] for a in env.agents}))
        now = env.step_state
        decel = env.observer.decel
    finally:
        env.close()
    rows = np.array([now.rows[a] for a in env.agents[:2]])
    state, view = now.vehicles, now.view

    def staged(pos_right_turner: float, pos_left_turner: float, dist: float = 50.0, right_mask: int = 0b01):
        road, lane, lane_pos = list(state.road), state.lane_index.copy(), state.lane_pos.copy()
        mask, speed, entry = view.lane_mask.copy(), state.speed.copy(), view.dist_to_entry.copy()
        for row, (lane_now, needed, pos) in zip(rows, ((1, right_mask, pos_right_turner), (0, 0b10, pos_left_turner))):
            road[row], lane[row], lane_pos[row], mask[row], speed[row] = "J1_J2", lane_now, pos, needed, 13.9
            entry[row] = dist + (pos_left_turner - pos)
        in_junction, is_av = view.in_junction.copy(), view.is_av.copy()
        in_junction[rows], is_av[rows] = False, True
        # The view's road codes follow: J1_J2's code where a vehicle is on it, else one no road has.
        road_code, on_it = view.road_code.copy(), view.road_code[np.array(state.road) == "J1_J2"]
        road_code[rows] = on_it[0] if len(on_it) else view.road_code.max() + 1
        staged_state = replace(state, road=road, lane_index=lane, lane_pos=lane_pos, speed=speed)
        staged_view = view._replace(
            road_code=road_code, lane_mask=mask, dist_to_entry=entry, in_junction=in_junction, is_av=is_av
        )
        acceleration = np.array([1.0, 1.0])
        braked = lane_yield(acceleration, rows, staged_state, staged_view, LANE_YIELD_BRAKING * decel)
        return acceleration.tolist(), braked

    brake = -LANE_YIELD_BRAKING * decel
    assert staged(100.0, 114.0) == ([brake, 1.0], 1)  # the right-turner is behind: it falls back
    assert staged(114.0, 100.0) == ([1.0, brake], 1)
    assert staged(100.0, 100.0) == ([1.0, brake], 1)  # level: the one in the right lane
    assert staged(100.0, 140.0) == ([1.0, 1.0], 0)  # 40 m apart: room for both lane changes
    assert staged(100.0, 114.0, dist=150.0) == ([1.0, 1.0], 0)  # far from the junction
    assert staged(100.0, 114.0, right_mask=0b11)[0][0] == 1.0  # its lane goes on: it keeps its action
    assert load_scenario("corridor", safety_shield=True).settings.shield.lane_yield is False
    with pytest.raises(UserError, match="shield_lane_yield=true is part of the safety shield"):
        load_scenario("corridor", shield_lane_yield=True)
