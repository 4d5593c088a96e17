"""An episode's results, read from the environment after (or during) an episode: its metrics
(episodes.csv), per-vehicle records (vehicles.csv), per-junction records (junctions.csv) and SUMO's
own output files. A new column: a key of `episode_metrics` (metrics/episode.py) or of the records
`Traffic.records` makes (env/traffic.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sfdpo_sumo.env.av_roster import AvRoster
from sfdpo_sumo.env.junction_statistics import JunctionTally
from sfdpo_sumo.env.shield import SafetyShield
from sfdpo_sumo.env.traffic import Traffic
from sfdpo_sumo.metrics.episode import episode_metrics
from sfdpo_sumo.sim.deadlock import DeadlockDetector
from sfdpo_sumo.sim.kernel import Collision, SumoKernel


class EpisodeOutputs:
    """The results half of SumoDrivingEnv (a mixin: the env sets these attributes)."""

    episode_seed: int | None
    kernel: SumoKernel
    traffic: Traffic
    deadlocks: DeadlockDetector
    junctions: JunctionTally
    shield: SafetyShield
    roster: AvRoster
    _collisions: list[Collision]
    _tripinfo: dict[str, dict] | None

    def episode_metrics(self) -> dict[str, float]:
        self._require_episode("episode_metrics()")
        return episode_metrics(
            self.vehicle_records(),
            self.deadlocks.count,
            len(self._collisions_pairs()),
            self.kernel.time,
            self.shield.interventions,
            self.junctions.standoffs.count,
            self.junctions.standoffs.av_count,
        )

    def _require_episode(self, what: str) -> None:
        if self.episode_seed is None:
            raise RuntimeError(f"{what} before any episode: call reset() and step through an episode first")

    def vehicle_records(self) -> list[dict]:
        """One record per vehicle. After finish_outputs(), travel_time, time_loss, waiting_time,
        route_length and arrival are SUMO's tripinfo values (the same accounting)."""
        records = self.traffic.records(self.kernel.time)
        if self._tripinfo:
            for record in records:
                trip = self._tripinfo.get(record["vehicle_id"])
                if trip is not None:
                    record.update(
                        travel_time=trip["duration"],
                        time_loss=trip["timeLoss"],
                        waiting_time=trip["waitingTime"],
                        route_length=trip["routeLength"],
                    )
                    if record["outcome"] != "arrived" and not np.isnan(record["arrival"]):
                        record["arrival"] = record["depart"] + trip["duration"]  # removal or episode end
                    distance = record["distance"]
                    record["mean_speed"] = distance / trip["duration"] if trip["duration"] > 0 else 0.0
        for record in records:
            # The AV's persona (empty for HVs); travel time over the route's free-flow time, arrived only.
            record["persona"] = self.roster.persona.get(record["vehicle_id"], "")
            arrived = record["outcome"] == "arrived" and record["free_flow_time"] > 0
            record["travel_time_index"] = record["travel_time"] / record["free_flow_time"] if arrived else float("nan")
        return records

    def junction_records(self) -> list[dict]:
        """Per junction of this episode: throughput, mean delay standing near it, longest queue, deadlocks."""
        self._require_episode("junction_records()")
        return self.junctions.records(self.kernel.time)

    def finish_outputs(self) -> dict[str, Path]:
        """Close SUMO so that this episode's output files are complete (the next reset starts it
        again), and read tripinfo, if written, for the vehicle records. Returns the episode's files."""
        from sfdpo_sumo.metrics.sumo_outputs import read_tripinfo

        self._require_episode("finish_outputs()")
        files = self.kernel.output_files(f"seed{self.episode_seed}")
        self.kernel.close()
        if "tripinfo" in files:
            self._tripinfo = read_tripinfo(files["tripinfo"])
        return files

    def vehicle_movements(self) -> dict[str, list[int]]:
        """Each vehicle of this episode: its movements (indices into network.movements) along its route."""
        plans, plan = self.traffic.plans, self.traffic.plan
        return {
            vehicle_id: plans.movement[plan[slot], : plans.n_crossings[plan[slot]]].tolist()
            for vehicle_id, slot in self.traffic.slot_of.items()
        }

    def _collisions_pairs(self) -> set[frozenset]:
        return {frozenset(c[:2]) for c in self._collisions}
