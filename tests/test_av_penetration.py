"""av_penetration: a share of the demand's own vehicles become AVs as SUMO inserts them, drawn per
vehicle from the episode's seed; and crossing-allav, the crossing with every vehicle an AV."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import cli, constant, crossing_copy, episode_metrics_of
from pettingzoo.test import parallel_api_test

from sfdpo_sumo import make_env
from sfdpo_sumo.env.observations import EGO
from sfdpo_sumo.errors import UserError
from sfdpo_sumo.policies import RandomPolicy
from sfdpo_sumo.scenario import load_scenario
from sfdpo_sumo.sim.sumo_codes import AV_SPEED_MODE

# The crossing's demand with AVs drawn among the vehicles of the first 119 s of a 120 s episode.
WHOLE_EPISODE = {"av_depart_window": (0.0, 119.0)}


def _kinds(env) -> dict[str, str]:
    return {r["vehicle_id"]: r["kind"] for r in env.vehicle_records()}


def test_the_same_seed_makes_the_same_vehicles_avs_whichever_policy_drives():
    env = make_env("crossing", av_penetration=0.5, **WHOLE_EPISODE)
    try:
        episode_metrics_of(env, constant((0.3, 0.0)), seed=5)
        first = _kinds(env)
        episode_metrics_of(env, constant((0.3, 0.0)), seed=5)
        again = _kinds(env)
        episode_metrics_of(env, RandomPolicy(3).act, seed=5)  # other driving, so other insertions
        other_policy = _kinds(env)
        episode_metrics_of(env, constant((0.3, 0.0)), seed=6)
        other_seed = _kinds(env)
    finally:
        env.close()
    assert first == again
    assert {"av", "hv"} == set(first.values())
    # A vehicle both episodes have (the flows' ids: hv_W_E.0, ...) has the same draw in both.
    common = first.keys() & other_policy.keys()
    assert len(common) > 20 and all(first[v] == other_policy[v] for v in common)
    avs = {v for v, kind in first.items() if kind == "av"}
    assert avs != {v for v, kind in other_seed.items() if kind == "av"}


@pytest.mark.parametrize("share", [0.25, 0.75])
def test_about_the_share_of_vehicles_become_avs(share):
    env = make_env("crossing", av_penetration=share, av_control="sumo", **WHOLE_EPISODE)
    kinds = []
    try:
        for seed in range(200, 206):
            episode_metrics_of(env, constant((0.0, 0.0)), seed)
            kinds += [r["kind"] for r in env.vehicle_records() if r["depart"] <= 119.0]
            assert env.kernel.time == pytest.approx(120.0)  # every episode runs to its horizon
    finally:
        env.close()
    # About 200 vehicles: the binomial's standard deviation is about 3 points of share.
    assert len(kinds) > 150
    assert np.mean([k == "av" for k in kinds]) == pytest.approx(share, abs=0.1)


def test_converted_avs_drive_as_avs_and_time_out_at_their_limit():
    env = make_env("crossing", av_penetration=1.0, av_depart_window=(0.0, 5.0), max_time_in_network=8.0, horizon=40.0)
    try:
        observations, _ = env.reset(seed=3)
        agents = list(env.agents)
        assert agents and all(not a.startswith("av_") for a in agents)  # the demand's own vehicles
        sumo = env.kernel.connection
        for agent in agents:  # the AV vType, and SUMO's right of way off as for every AV
            assert sumo.vehicle.getTypeID(agent) == "av"
            assert sumo.vehicle.getSpeedMode(agent) == AV_SPEED_MODE
            assert sumo.vehicle.getSpeedFactor(agent) == pytest.approx(1.0)
        outcomes = {}
        while env.agents:  # standing still: every AV times out at its 8 s
            observations, _, _, truncations, infos = env.step({a: np.array([-1.0, 0.0]) for a in env.agents})
            outcomes.update({a: info["outcome"] for a, info in infos.items() if "outcome" in info})
        metrics = env.episode_metrics()
        records = [r for r in env.vehicle_records() if r["kind"] == "av"]
    finally:
        env.close()
    assert set(outcomes.values()) == {"timeout"} and set(outcomes) == set(env.possible_agents)
    assert metrics["timeouts"] == metrics["n_av"] == len(records) > 0
    assert metrics["success_rate"] == 0.0
    assert all(r["travel_time"] == pytest.approx(8.0, abs=1.0) for r in records)
    assert all(r["vtype"] == "av" for r in records)


def test_converted_avs_stopped_in_the_junction_make_a_counted_deadlock():
    env = make_env("crossing-allav", av_depart_window=(0.0, 15.0), horizon=60.0)

    def stop_in_junction(observations):
        return {a: np.array([-1.0 if o[EGO["dist_to_entry"]] < 0.12 else 0.3, 0.0]) for a, o in observations.items()}

    try:
        metrics = episode_metrics_of(env, stop_in_junction, seed=1)
        events = env.deadlocks.events
        avs = set(env.possible_agents)
    finally:
        env.close()
    assert metrics["deadlocks"] >= 1
    assert any(v in avs for event in events for v in event.vehicles)


def test_no_share_means_no_agents_and_sumo_alone_runs_to_the_horizon():
    env = make_env("crossing", av_penetration=0.0)
    try:
        observations, infos = env.reset(seed=1)
        assert observations == {} and env.agents == [] and env.possible_agents == []
        metrics = env.episode_metrics()
    finally:
        env.close()
    assert env.kernel.time == pytest.approx(120.0)
    assert metrics["n_av"] == 0 and metrics["n_hv"] > 20
    assert np.isnan(metrics["success_rate"]) and np.isnan(metrics["mean_time_loss_av"])
    assert metrics["throughput_veh_h"] > 0 and not np.isnan(metrics["mean_time_loss_hv"])


def test_pettingzoo_parallel_api_with_agents_drawn_from_the_demand():
    env = make_env("crossing", av_penetration=0.5, horizon=60.0)
    try:
        parallel_api_test(env, num_cycles=200)
    finally:
        env.close()


def test_av_count_and_av_penetration_from_one_source_are_refused(tmp_path):
    with pytest.raises(UserError, match="av_count and av_penetration are both set in options; give one"):
        load_scenario("crossing", av_count=4, av_penetration=0.5)
    folder = crossing_copy(tmp_path, "both")
    toml = folder / "scenario.toml"
    toml.write_text(toml.read_text().replace("av_count = 8", "av_count = 8\nav_penetration = 0.5"))
    with pytest.raises(UserError, match="both set in scenario.toml"):
        load_scenario(folder)
    done = cli("evaluate", "--set", "av_count=4", "av_penetration=0.5", "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "give one" in done.stderr
    # An option replaces the scenario.toml's choice: the crossing sets av_count, allav av_penetration.
    assert load_scenario("crossing", av_penetration=0.5).settings.av_penetration == 0.5
    allav = load_scenario("crossing-allav", av_count=4).settings
    assert allav.av_count == 4 and allav.av_penetration is None
    with pytest.raises(UserError, match="av_penetration=1.5 must be a number from 0 to 1"):
        load_scenario("crossing", av_penetration=1.5)


def test_crossing_allav_reuses_the_crossings_files_and_has_30_to_45_agents():
    scenario = load_scenario("crossing-allav")
    crossing = load_scenario("crossing")
    assert scenario.name == "crossing-allav"
    assert scenario.net_file == crossing.net_file and scenario.route_files == crossing.route_files
    env = make_env(scenario, av_control="sumo")
    counts = []
    try:
        for seed in (1000, 1001, 1002):
            metrics = episode_metrics_of(env, constant((0.0, 0.0)), seed)
            records = env.vehicle_records()
            # Every vehicle of the first 120 s is an AV.
            assert all(r["kind"] == "av" for r in records if r["depart"] <= 120.0)
            counts.append(metrics["n_av"])
    finally:
        env.close()
    assert all(25 <= n <= 50 for n in counts) and 30 <= np.mean(counts) <= 45, counts


def test_scenario_toml_files_must_exist_and_not_double_the_folders_own(tmp_path):
    folder = tmp_path / "variant"
    folder.mkdir()
    (folder / "scenario.toml").write_text('[files]\nnetwork = "missing.net.xml"\n')
    with pytest.raises(UserError, match="network names missing.net.xml, which is not a file"):
        load_scenario(folder)
    crossing = crossing_copy(tmp_path, "own")
    toml = crossing / "scenario.toml"
    toml.write_text('[files]\nnetwork = "crossing.net.xml"\n' + toml.read_text())
    with pytest.raises(UserError, match="names a network and .* holds crossing.net.xml too"):
        load_scenario(crossing)


@pytest.mark.parametrize("scenario", ["tjunction", "corridor"])
def test_generated_demand_and_route_time_limits(scenario):
    """Scenarios without a .rou.xml: the generated HV flows' vehicles become AVs, each with its
    route's limit (the T-junction's follow the routes, the corridor's are fixed)."""
    env = make_env(scenario, av_penetration=0.5, av_control="sumo")
    try:
        episode_metrics_of(env, constant((0.0, 0.0)), seed=2)
        kinds = set(_kinds(env).values())
        limits = dict(env.roster.time_limit)
    finally:
        env.close()
    assert kinds == {"av", "hv"} and limits
    for vehicle_id, limit in limits.items():  # generated flows: vehicle hv_r3.0 on route r3
        route_id = vehicle_id.split(".")[0].removeprefix("hv_")
        assert limit == env.scenario.time_limits[route_id]
    if scenario == "tjunction":
        assert len(set(env.scenario.time_limits.values())) > 1


def test_crossing_allav_travels_to_a_ray_actor_with_its_settings():
    """The Ray backend sends the scenario's files as bytes; crossing-allav's scenario.toml names the
    crossing's files by relative path, so they travel at those paths (no Ray needed to check it)."""
    from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE
    from sfdpo_sumo.train.ray_workers import _RolloutActor, scenario_files
    from sfdpo_sumo.train.worker_tasks import WorkerSpec

    files = scenario_files("crossing-allav", {})
    assert set(files) == {"scenario.toml", "../crossing/crossing.net.xml", "../crossing/crossing.rou.xml"}
    obs_dim = make_env("crossing-allav").obs_size
    spec = WorkerSpec("crossing-allav", {}, "ippo", {}, obs_dim, len(FEATURES), N_OBJECTIVE)
    actor = _RolloutActor(0, spec, files)
    try:
        scenario = actor.env.scenario
        assert scenario.name == "crossing-allav" and scenario.settings.av_penetration == 1.0
        assert (
            scenario.settings.horizon == 210.0
            and scenario.net_file.read_bytes() == files["../crossing/crossing.net.xml"]
        )
    finally:
        actor.env.close()
