"""The environment on real SUMO: PettingZoo API, collisions, deadlocks, determinism, input checks."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import constant, episode_metrics_of
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test
from pettingzoo.utils.conversions import parallel_to_aec

from sfdpo_sumo import make_env
from sfdpo_sumo.env.observations import EGO
from sfdpo_sumo.errors import UserError
from sfdpo_sumo.policies import RandomPolicy
from sfdpo_sumo.scenario import FEATURES


def test_pettingzoo_parallel_api(crossing_env):
    parallel_api_test(crossing_env, num_cycles=400)


def test_pettingzoo_aec_api_on_parallel_to_aec(crossing_env):
    api_test(parallel_to_aec(crossing_env), num_cycles=400)


def test_pettingzoo_seed_test_with_two_traci_envs_side_by_side():
    """Two envs stepped in turn in one process: each TraCI env has its own SUMO and connection."""
    parallel_seed_test(lambda: make_env("crossing", seed=0, backend="traci"), num_cycles=400)


def test_possible_agents_are_fixed_at_construction_and_hold_every_agent(crossing_env):
    possible = list(crossing_env.possible_agents)
    assert possible == [f"av_{i}" for i in range(crossing_env.settings.av_count)]
    seen = set()
    for seed in (0, 1):
        crossing_env.reset(seed=seed)
        while crossing_env.agents:
            seen |= set(crossing_env.agents)
            crossing_env.step({a: np.array([0.5, 0.0]) for a in crossing_env.agents})
        assert crossing_env.possible_agents == possible
    assert seen <= set(possible) and len(seen) > 1


def test_a_second_libsumo_env_is_refused_while_the_first_runs(crossing_env):
    crossing_env.reset(seed=0)
    other = make_env("crossing", seed=0)
    try:
        with pytest.raises(UserError, match="one simulation per process.*backend='traci'"):
            other.reset(seed=0)
        crossing_env.close()  # the simulation is free again
        other.reset(seed=0)
        assert other.agents
    finally:
        other.close()


def test_episode_results_before_reset_are_a_clear_error():
    env = make_env("crossing")
    for call in (env.episode_metrics, env.junction_records):
        with pytest.raises(RuntimeError, match="call reset"):
            call()
    with pytest.raises(RuntimeError, match="call reset"):
        env.step_state  # noqa: B018


def test_reset_starts_with_agents_and_episode_ends_with_none(crossing_env):
    observations, infos = crossing_env.reset(seed=5)
    assert crossing_env.agents, "reset must return with the first AVs already in the network"
    assert set(observations) == set(crossing_env.agents) == set(infos)
    assert set(crossing_env.agents) <= set(crossing_env.possible_agents)
    space = crossing_env.observation_space(crossing_env.agents[0])
    outcomes = {}
    while crossing_env.agents:
        for agent, obs in observations.items():
            assert space.contains(obs), f"{agent}: observation outside its space"
        observations, rewards, terminations, truncations, infos = crossing_env.step(
            {a: np.array([0.5, 0.0], np.float32) for a in crossing_env.agents}
        )
        for agent, info in infos.items():
            assert set(info["features"]) == set(FEATURES)
            assert rewards[agent] == pytest.approx(float(info["weights"] @ info["feature_vector"]))
            if terminations[agent] or truncations[agent]:
                outcomes[agent] = info["outcome"]
    assert set(outcomes.values()) <= {"arrived", "collision", "timeout"}
    assert len(outcomes) == crossing_env.episode_metrics()["n_av"]


def test_full_throttle_into_the_junction_collides(crossing_env):
    metrics = [episode_metrics_of(crossing_env, constant((1.0, 0.0)), seed) for seed in (0, 1)]
    assert sum(m["collisions"] for m in metrics) > 0
    assert sum(m["av_collisions"] for m in metrics) > 0
    assert all(m["success_rate"] < 1.0 for m in metrics if m["collisions"])


def test_avs_stopped_inside_the_junction_make_a_counted_deadlock():
    env = make_env("crossing", av_count=2, av_routes=("N_S", "S_N"), av_depart_window=(0.0, 1.0), horizon=60.0)

    def stop_in_junction(observations):
        # Brake hard from 12 m before the entry: at 50 km/h the AV comes to rest inside the junction.
        return {a: np.array([-1.0 if o[EGO["dist_to_entry"]] < 0.12 else 0.3, 0.0]) for a, o in observations.items()}

    try:
        metrics = episode_metrics_of(env, stop_in_junction, seed=1)
        events = env.deadlocks.events
    finally:
        env.close()
    assert metrics["deadlocks"] >= 1
    assert any(v.startswith("av_") for event in events for v in event.vehicles)


def test_two_avs_standing_on_crossing_paths_make_a_standoff_while_traffic_crosses():
    """A probe policy holds two AVs short of the line, one on the major road and one on the minor
    road that gives way to it: a standoff (the one with the right of way stands too), counted once,
    while the other traffic crosses (no deadlock)."""
    env = make_env("crossing", av_count=2, av_routes=("N_S", "W_E"), av_depart_window=(0.0, 1.0), horizon=60.0)

    def hold_before_the_line(observations):
        return {a: np.array([-1.0 if o[EGO["dist_to_entry"]] < 0.4 else 0.0, 0.0]) for a, o in observations.items()}

    try:
        metrics = episode_metrics_of(env, hold_before_the_line, seed=6)
        events = env.junctions.standoffs.events
        routes = {r["vehicle_id"]: (r["from_edge"], r["turn"]) for r in env.vehicle_records() if r["kind"] == "av"}
    finally:
        env.close()
    assert routes == {"av_0": ("W_in", "straight"), "av_1": ("N_in", "straight")}
    assert metrics["standoffs"] == metrics["av_standoffs"] == 1 and metrics["deadlocks"] == 0
    assert sorted(events[0].vehicles) == ["av_0", "av_1"] and events[0].end is None  # it never resolved


def test_sumo_policy_crosses_safely():
    env = make_env("crossing", av_control="sumo")
    try:
        metrics = [episode_metrics_of(env, constant((0.0, 0.0)), seed) for seed in (100, 101, 102)]
    finally:
        env.close()
    assert all(m["collisions"] == 0 for m in metrics)
    assert np.mean([m["success_rate"] for m in metrics]) >= 0.95


def test_same_seed_same_metrics(crossing_env):
    first = episode_metrics_of(crossing_env, RandomPolicy(7).act, seed=42)
    second = episode_metrics_of(crossing_env, RandomPolicy(7).act, seed=42)
    assert first == second
    records = crossing_env.vehicle_records()
    assert {r["kind"] for r in records} == {"av", "hv"}


def test_nan_action_is_a_value_error(crossing_env):
    crossing_env.reset(seed=0)
    agent = crossing_env.agents[0]
    with pytest.raises(ValueError, match="not finite"):
        crossing_env.step({agent: np.array([np.nan, 0.0])})


def test_bad_settings_are_refused():
    from sfdpo_sumo.errors import UserError

    with pytest.raises(UserError, match="horizon"):
        make_env("crossing", horizon=-5)
    with pytest.raises(UserError, match="unknown setting"):
        make_env("crossing", no_such_setting=1)
    with pytest.raises(UserError, match="multiple of step_length"):
        make_env("crossing", decision_interval=0.25, step_length=0.1)


def test_neighbours_are_the_nearest_distinct_vehicles_within_the_radius(crossing_env):
    """Each agent observes min(K, vehicles within the radius) neighbours, no vehicle twice, itself
    never, checked against the positions SUMO reported (also while fewer than K vehicles are in)."""
    from sfdpo_sumo.env.observations import NEIGHBOUR_FIELDS, NEIGHBOURS_START

    k, radius = crossing_env.settings.neighbours, crossing_env.settings.observation_radius
    present_at = [
        NEIGHBOURS_START + slot * len(NEIGHBOUR_FIELDS) + NEIGHBOUR_FIELDS.index("present") for slot in range(k)
    ]
    observations, _ = crossing_env.reset(seed=3)
    checked_sparse = 0
    while crossing_env.agents:
        state = crossing_env.step_state.vehicles
        position = np.stack([state.x, state.y], axis=1)
        for agent in crossing_env.agents:
            ego = state.ids.index(agent)
            others = np.delete(np.linalg.norm(position - position[ego], axis=1), ego)
            expected = min(k, int((others <= radius).sum()))
            assert observations[agent][present_at].sum() == expected, agent
            rows = crossing_env.neighbourhood([agent]).rows[0]
            rows = rows[rows >= 0]
            assert len(set(rows.tolist())) == len(rows) == expected and ego not in rows
            checked_sparse += len(state) <= k
        observations, *_ = crossing_env.step({a: np.array([0.3, 0.0]) for a in crossing_env.agents})
    assert checked_sparse > 0, "the episode never had fewer vehicles than K"


def test_vehicle_records_carry_sumo_time_loss_and_waiting_time(crossing_env):
    episode_metrics_of(crossing_env, constant((0.2, 0.0)), seed=4)
    records = [r for r in crossing_env.vehicle_records() if r["outcome"] == "arrived"]
    assert any(r["time_loss"] > 0 for r in records)
    assert any(r["waiting_time"] > 0 for r in records)
    assert all(0 <= r["waiting_time"] <= r["time_loss"] + 1.0 <= r["travel_time"] + 1.0 for r in records)


def test_gap_acceptance_sees_who_has_the_right_of_way():
    """Minor-road AVs (N->S) see priority traffic they must give way to; major-road straight AVs
    (W->E) give way to nobody; driving on regardless, conflicting AVs are predicted to meet."""
    from sfdpo_sumo.env.observations import NEIGHBOUR_FIELDS, NEIGHBOURS_START

    env = make_env("crossing", av_count=4, av_routes=("N_S", "W_E"), av_depart_window=(0.0, 2.0), horizon=40.0)
    k = env.settings.neighbours
    priority_at = [
        NEIGHBOURS_START + slot * len(NEIGHBOUR_FIELDS) + NEIGHBOUR_FIELDS.index("has_right_of_way")
        for slot in range(k)
    ]
    seen = {"N_in": [], "W_in": []}
    try:
        observations, _ = env.reset(seed=2)
        while env.agents:
            for agent in env.agents:
                first_edge = env.kernel.route_of(agent)[0]
                seen[first_edge].append(observations[agent])
            observations, *_ = env.step({a: np.array([0.6, 0.0]) for a in env.agents})
    finally:
        env.close()
    minor, major = np.array(seen["N_in"]), np.array(seen["W_in"])
    assert len(minor) and len(major), "both roads need an AV for this test (pick another seed)"
    assert (major[:, EGO["yield_time_to_entry"]] == 1.0).all() and (major[:, priority_at] == 0).all()
    assert (minor[:, EGO["yield_time_to_entry"]] < 1.0).any() and (minor[:, priority_at] == 1).any()
    assert (minor[:, EGO["yield_pet"]] < 0).any(), "a minor-road AV driving on meets priority traffic"
    assert (np.concatenate([minor, major])[:, EGO["conflict_pet"]] < 0).any()


def test_time_to_cover_follows_the_kinematics():
    from sfdpo_sumo.env.kinematics import time_to_cover

    assert time_to_cover(10.0, 0.0, 2.6, 13.89) == pytest.approx((2 * 10.0 / 2.6) ** 0.5)  # still ramping up
    assert time_to_cover(50.0, 13.89, 2.6, 13.89) == pytest.approx(50.0 / 13.89)  # at the limit: cruising
    ramp = 13.89 / 2.6  # from standstill, 37.1 m of ramp, then cruising
    assert time_to_cover(100.0, 0.0, 2.6, 13.89) == pytest.approx(ramp + (100.0 - 13.89 * ramp / 2) / 13.89)
    assert time_to_cover(0.0, 5.0, 2.6, 13.89) == 0.0


def test_standing_minor_road_av_sees_that_going_now_would_meet_priority_traffic():
    """At a standstill the constant-speed PET (pace 1 m/s) has the AV block the junction for some
    20 s, so every gap looks closed; the go-now PET (full acceleration from here) is what a gap is
    worth, and the stop margin says the AV can still stop before the line."""
    env = make_env("crossing", av_count=1, av_routes=("N_S",), av_depart_window=(0.0, 0.0), horizon=60.0)
    rows = []
    try:
        observations, _ = env.reset(seed=2)
        while env.agents:
            (agent,) = env.agents
            rows.append(observations[agent])
            observations, *_ = env.step({agent: np.array([-1.0 if rows[-1][EGO["dist_to_entry"]] < 0.2 else 0.3, 0.0])})
    finally:
        env.close()
    standing = np.array([r for r in rows if r[EGO["speed"]] < 0.02 and r[EGO["yield_time_to_entry"]] < 0.3])
    assert len(standing), "the AV must stand at the line with priority traffic due (pick another seed)"
    go, held = standing[:, EGO["yield_go_pet"]], standing[:, EGO["yield_pet"]]
    assert (go >= held).all() and (go > held + 0.1).any()
    assert (go < 0).any(), "some of the gaps are too short even at full acceleration"
    assert (standing[:, EGO["stop_margin"]] >= 0).all()


def test_the_leader_is_seen_however_crowded_and_across_the_junction():
    """SUMO's leader along the route, not a search among the K nearest: with K = 1 the nearest vehicle
    is often not the leader (a car in the other lane, one behind), and the leader may be on the
    junction or beyond it; the observed gap is still the leader's."""
    env = make_env("crossing", neighbours=1)
    seen_beyond_nearest, seen_across = 0, 0
    try:
        observations, _ = env.reset(seed=7000)
        while env.agents:
            observations, *_ = env.step({a: np.array([0.4, 0.0]) for a in env.agents})
            state = env.step_state.vehicles  # what the observations were built from
            near = env.neighbourhood(env.agents)
            for i, agent in enumerate(env.agents):
                row = state.ids.index(agent)
                leader = state.leader[row]
                if leader < 0:
                    assert observations[agent][EGO["leader_gap"]] == 1.0
                    continue
                assert observations[agent][EGO["leader_gap"]] == pytest.approx(
                    min(state.leader_gap[row] / env.settings.observation_radius, 1.0), abs=1e-5
                )
                seen_beyond_nearest += near.rows[i, 0] != leader
                seen_across += state.road[leader] != state.road[row]
    finally:
        env.close()
    assert seen_beyond_nearest > 0 and seen_across > 0


def test_time_cost_charges_every_second_standing_included():
    rewards = {}
    for cost in (0.0, 0.05):
        env = make_env(
            "crossing", av_count=1, av_routes=("W_E",), av_depart_window=(0.0, 0.0), horizon=30.0, time_cost=cost
        )
        try:
            observations, _ = env.reset(seed=0)
            progress = []
            while env.agents:
                observations, _, _, _, infos = env.step({a: np.array([-1.0, 0.0]) for a in env.agents})
                progress += [i["features"]["progress"] for i in infos.values()]
        finally:
            env.close()
        rewards[cost] = np.array(progress)
    assert len(rewards[0.0]) == len(rewards[0.05]) > 5
    np.testing.assert_allclose(rewards[0.05], rewards[0.0] - 0.05 * 1.0, atol=1e-9)  # 1 s decisions
    assert (rewards[0.05][-3:] < 0).all(), "standing still now costs"


def observe_rollout(steps: int, **options) -> np.ndarray:
    """Every agent's observation over `steps` decisions of the same actions on traffic seed 7000 (a
    seed with leaders and conflicts in range), so that two settings see the same traffic."""
    env = make_env("crossing", seed=0, **options)
    obs, _ = env.reset(seed=7000)
    rows = []
    for _ in range(steps):
        obs, *_ = env.step({a: np.array([0.3, 0.0]) for a in env.agents})
        rows += [obs[a] for a in sorted(env.agents)]
    env.close()
    return np.array(rows)


def test_the_shield_brakes_for_the_line_only_when_a_decision_would_commit_to_an_unsafe_gap():
    from sfdpo_sumo.env.shield import shield

    decel, dt = 4.5, 1.0
    # speed, distance to the entry, go-now PET with priority traffic, requested acceleration
    cases = np.array(
        [
            [10.0, 30.0, -1.0, 4.0],  # can stop now, could not after a second of this: braked
            [10.0, 30.0, 3.0, 4.0],  # the same with a safe gap: kept
            [10.0, 60.0, -1.0, 4.0],  # still far enough to stop after this decision: kept
            [14.0, 10.0, -1.0, 4.0],  # committed already (needs 21.8 m to stop): kept
            [0.0, 0.05, -1.0, 1.0],  # standing at the line: held still
        ]
    )
    speed, dist, go_pet, acceleration = (cases[:, i].copy() for i in range(4))
    rows = np.arange(len(cases))
    vetoed = shield(acceleration, rows, speed, dist, go_pet, 1.0, decel, dt, 0.0)
    assert vetoed.tolist() == [True, False, False, False, True]
    assert acceleration[0] == pytest.approx(-(10.0**2) / (2 * 30.0))  # stops exactly at the line
    assert acceleration[1:4].tolist() == [4.0, 4.0, 4.0] and acceleration[4] == 0.0
    # With a margin the stop aims that far short of the line; an AV inside the margin, short of the
    # line and able to stop before it, is still held rather than taken for committed.
    speed, dist, go_pet = np.array([10.0, 1.0]), np.array([30.0, 0.3]), np.array([-1.0, -1.0])
    acceleration = np.array([4.0, 1.0])
    assert shield(acceleration, np.arange(2), speed, dist, go_pet, 1.0, decel, dt, 0.5).all()
    assert acceleration[0] == pytest.approx(-(10.0**2) / (2 * 29.5)) and acceleration[1] == pytest.approx(-1.0)


def test_with_the_shield_minor_road_avs_at_full_throttle_give_way():
    """Full throttle from the minor road runs into the priority traffic; with the shield the AVs
    brake for the line while the gap is unsafe, and SUMO's safe speed keeps them off their leaders."""
    results = {}
    for shielded in (False, True):
        env = make_env("crossing", av_routes=("N_S", "S_N"), safety_shield=shielded)
        try:
            results[shielded] = [episode_metrics_of(env, constant((1.0, 0.0)), seed) for seed in range(6)]
        finally:
            env.close()
    crashes = {k: sum(m["av_collisions"] for m in v) for k, v in results.items()}
    assert crashes[False] >= 6 and crashes[True] <= crashes[False] // 2, crashes  # 8 and 2 when written
    assert all(m["shield_interventions"] > 0 for m in results[True])
    assert all(m["shield_interventions"] == 0 for m in results[False])


def test_the_shield_holds_avs_before_the_line_not_just_past_it(monkeypatch):
    """Braking aimed at the line itself overshot it by a centimetre, so AVs it held stood inside the
    junction, where it no longer acts (18 such decisions here with a margin of 0, when written)."""
    from sfdpo_sumo.env import shield

    for margin, may_stand_inside in ((0.0, True), (shield.SHIELD_STOP_MARGIN, False)):
        monkeypatch.setattr(shield, "SHIELD_STOP_MARGIN", margin)
        env = make_env("crossing", av_routes=("N_S", "S_N"), safety_shield=True)
        standing_inside = standing_before = interventions = 0
        try:
            for seed in range(6):
                env.reset(seed=seed)
                vehicle = env.kernel.connection.vehicle
                while env.agents:
                    for agent in env.agents:
                        if vehicle.getSpeed(agent) < 0.1:
                            if not vehicle.getLaneID(agent).startswith(":"):
                                standing_before += 1
                            elif vehicle.getLanePosition(agent) < 0.5:
                                standing_inside += 1
                    env.step(constant((1.0, 0.0))(env.agents))
                interventions += env.shield.interventions
        finally:
            env.close()
        assert interventions > 0 and standing_before > 0  # held for priority traffic, at full throttle
        assert (standing_inside > 0) == may_stand_inside, (margin, standing_inside)


def test_shield_inside_foes_lets_sumo_mind_the_vehicles_already_in_the_junction():
    """speedMode: the shield adds SUMO's braking for red lights (bit 4) and its safe speed (bit 0);
    shield_inside_foes clears bit 5, so SUMO keeps an AV from driving into a vehicle already inside
    the junction, while foes still approaching stay the learner's (bit 3 off throughout)."""
    from sfdpo_sumo.errors import UserError
    from sfdpo_sumo.sim.sumo_codes import AV_SPEED_MODE

    expected = {(False, False): 0b100110, (True, False): 0b110111, (True, True): 0b010111}
    assert AV_SPEED_MODE == expected[False, False]
    for (shielded, inside), mode in expected.items():
        env = make_env("crossing", safety_shield=shielded, shield_inside_foes=inside)
        try:
            env.reset(seed=0)
            assert env.agents and {env.kernel.connection.vehicle.getSpeedMode(a) for a in env.agents} == {mode}
        finally:
            env.close()
    with pytest.raises(UserError, match="safety_shield=true"):
        make_env("crossing", shield_inside_foes=True)
    with pytest.raises(UserError, match="true or false"):
        make_env("crossing", safety_shield=True, shield_inside_foes="False")


def test_with_shield_inside_foes_major_road_avs_are_held_for_vehicles_already_in_the_junction():
    """Straight on the major road an AV gives way to nobody, so the plain shield never acts on it;
    with shield_inside_foes it holds one at the line for a vehicle that has entered the junction."""
    interventions = {}
    for inside in (False, True):
        env = make_env("crossing", av_routes=("W_E", "E_W"), safety_shield=True, shield_inside_foes=inside)
        try:
            interventions[inside] = [
                episode_metrics_of(env, constant((1.0, 0.0)), seed)["shield_interventions"] for seed in range(4)
            ]
        finally:
            env.close()
    assert sum(interventions[False]) == 0 and sum(interventions[True]) > 0, interventions


def test_shield_coordination_holds_an_av_for_an_av_with_the_right_of_way_that_sets_off_with_it():
    """Every vehicle an AV at full throttle: the shield alone held pairs of AVs at their lines for
    other traffic and released them in the same decision, and they met (4 AVs in 2 crashes over these
    30 episodes when written); reading the AVs' decisions together, it holds the one that gives way."""
    from sfdpo_sumo.errors import UserError

    results = {}
    for coordinated in (False, True):
        env = make_env(
            "crossing-allav",
            safety_shield=True,
            conflict_zones=True,
            shield_inside_foes=True,
            shield_coordination=coordinated,
        )
        try:
            results[coordinated] = [episode_metrics_of(env, constant((1.0, 0.0)), seed) for seed in range(30)]
        finally:
            env.close()
    crashes = {k: sum(m["av_collisions"] for m in v) for k, v in results.items()}
    assert crashes[False] > 0 and crashes[True] == 0, crashes
    held = {k: sum(m["shield_interventions"] for m in v) for k, v in results.items()}
    assert held[True] > held[False], held
    with pytest.raises(UserError, match="safety_shield=true"):
        make_env("crossing", shield_coordination=True)


def test_conflict_zones_change_only_the_gap_acceptance_fields():
    """With conflict zones the junction's times and PETs are taken where paths meet: they change
    (and some foes, past their zone, drop out), while every other field of the observation stays."""
    from sfdpo_sumo.env import observations as layout

    whole, zoned = observe_rollout(40, conflict_zones=False), observe_rollout(40, conflict_zones=True)
    assert whole.shape == zoned.shape
    gap_fields = {
        "conflict_time_to_entry",
        "conflict_in_junction",
        "yield_time_to_entry",
        "yield_in_junction",
        "conflict_pet",
        "yield_pet",
        "conflict_go_pet",
        "yield_go_pet",
    }
    changed = {name for c, name in enumerate(layout.EGO_FIELDS) if not np.array_equal(whole[:, c], zoned[:, c])}
    assert changed and changed <= gap_fields
    assert {"conflict_pet", "yield_go_pet"} <= changed
    neighbour_pet = [
        layout.NEIGHBOURS_START + slot * len(layout.NEIGHBOUR_FIELDS) + layout.NEIGHBOUR_FIELDS.index("pet")
        for slot in range(6)
    ]
    beyond_ego = [c for c in range(len(layout.EGO_FIELDS), whole.shape[1]) if c not in neighbour_pet]
    np.testing.assert_array_equal(whole[:, beyond_ego], zoned[:, beyond_ego])


def test_a_retired_setting_is_read_at_its_retired_value_and_refused_at_any_other():
    """Old checkpoints carry retired knobs: at the value that today's code reproduces they are
    dropped; any other value is refused in one line that names the commit that still has the knob."""
    from sfdpo_sumo.retired import LAST_COMMIT

    env = make_env("crossing", shield_cost=0.0, shield_safe_speed=True)
    env.close()
    with pytest.raises(UserError, match=f"shield_cost=0.5 was retired.*{LAST_COMMIT}"):
        make_env("crossing", shield_cost=0.5)
    with pytest.raises(UserError, match="shield_safe_speed=False was retired"):
        make_env("crossing", shield_safe_speed=False)
    make_env("crossing", gap_encoding="tanh", shield_stop_margin=0.5).close()
    with pytest.raises(UserError, match="gap_encoding='linear' was retired"):
        make_env("crossing", gap_encoding="linear")
