"""The safety shield between the policy and the vehicle (settings.shield, option safety_shield).

An AV that can still stop before the junction may not take a decision after which it could not,
while even full acceleration would meet a vehicle it must give way to less than `shield_pet` s
apart, or while its light is red or amber; it brakes for the line instead. Everything else stays
the learner's. With the shield SUMO also brakes the AVs for red lights and keeps them to a safe
speed behind their leader (speedMode), and may move them to a lane their route goes on from.

A new shield rule goes here: `SafetyShield.hold` decides, per decision, which PET each AV is held
for; the `shield` kernel turns that into the braking that stops it at the line.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sfdpo_sumo.env.kinematics import time_to_cover
from sfdpo_sumo.env.neighbourhood import Neighbourhood
from sfdpo_sumo.env.traffic import TrafficView
from sfdpo_sumo.scenario import Settings
from sfdpo_sumo.sim.kernel import VehicleState
from sfdpo_sumo.sim.sumo_codes import (
    AV_LANE_CHANGE_MODE,
    AV_SPEED_MODE,
    IGNORE_FOES_INSIDE_BIT,
    RED,
    RED_LIGHT_BIT,
    RIGHT_OF_WAY_BIT,
    SAFE_SPEED_BIT,
    SPEED_GAIN_LANE_CHANGE_BIT,
    STRATEGIC_LANE_CHANGE_BIT,
    YELLOW,
)

STOP_LINE_MIN = 0.1  # m: closer to the line than this, braking for it means holding still
# m short of the line where the shield's braking aims: SUMO's steps overshoot a stop by a centimetre or
# so, and aimed at the line itself the AV stood inside the junction, where the shield no longer acts.
SHIELD_STOP_MARGIN = 0.5
# Share of the AV's acceleration at least, for one clearing the junction after its light changed.
CLEARING = 0.5
# lane_yield: within this many m of the junction an AV in a lane its route does not go on from makes
# room for its lane change; a vehicle in the lane it needs is in the way within ALONGSIDE m plus
# LANE_YIELD_HEADWAY s at the faster one's speed (SUMO's lane changer wants a safe gap on both
# sides); the AV falls back at LANE_YIELD_BRAKING of its comfortable deceleration.
LANE_YIELD_RANGE = 100.0
ALONGSIDE = 7.5
LANE_YIELD_HEADWAY = 1.0
LANE_YIELD_BRAKING = 0.5


def av_speed_mode(settings: Settings) -> int:
    """The AVs' SUMO speedMode: physical bounds only, and with the safety shield SUMO's braking for
    red lights and its safe speed behind the leader, and with shield_inside_foes its care for
    vehicles already in the junction."""
    mode = AV_SPEED_MODE
    if settings.shield.enabled:
        mode |= RED_LIGHT_BIT | SAFE_SPEED_BIT
        if settings.shield.inside_foes:
            mode &= ~IGNORE_FOES_INSIDE_BIT
    return mode


def av_lane_change_mode(settings: Settings) -> int:
    """The AVs' SUMO laneChangeMode: the learner's requests only; with the shield's lane choice SUMO's
    strategic changes to a lane the route goes on from, with its speed_gain SUMO's changes for speed."""
    shield = settings.shield
    mode = AV_LANE_CHANGE_MODE
    if shield.enabled and shield.lane_choice:
        mode |= STRATEGIC_LANE_CHANGE_BIT
    if shield.enabled and shield.speed_gain:
        mode |= SPEED_GAIN_LANE_CHANGE_BIT
    return mode


class SafetyShield:
    """The shield's state over an episode: what each AV is held for, as its latest observation saw it."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.reset()

    def reset(self) -> None:
        self.interventions = 0  # decisions the shield changed in this episode
        # per agent at its latest observation: the go-now PET the shield holds it for
        self.go_pet: dict[str, float] = {}
        # with permissive_turns, per agent: the go-now PET it is held for at the line, where SUMO's
        # right of way drives its turn (a waiting point ahead: RoadNetwork.wait_point)
        self.line_go_pet: dict[str, float] = {}
        self.turning: set[str] = set()
        self.given_right_of_way: set[str] = set()  # the agents SUMO holds to its right of way now
        # per agent: the other agents it gives way to, and its go-now PET with each should it go too
        self.start_pet: dict[str, dict[str, float]] = {}

    def remember(self, ids: list[str], near: Neighbourhood) -> None:
        """Keep what the observation of these agents (`near`, in the same order) says they are held for."""
        s = self.settings
        held_for = np.minimum(near.yield_go_pet, near.inside_go_pet) if s.shield.inside_foes else near.yield_go_pet
        self.go_pet.update(zip(ids, held_for.tolist()))
        if s.shield.permissive_turns:
            line = near.line_yield_go_pet
            line = np.minimum(line, near.line_inside_go_pet) if s.shield.inside_foes else line
            self.line_go_pet.update(zip(ids, line.tolist()))
            turning = np.isfinite(near.wait_room)
            self.turning.difference_update(a for a, t in zip(ids, turning) if not t)
            self.turning.update(a for a, t in zip(ids, turning) if t)
        if s.shield.coordination:
            for i, agent in enumerate(ids):
                finite = np.flatnonzero(np.isfinite(near.agent_yield_start_pet[i]))
                self.start_pet[agent] = {ids[k]: float(near.agent_yield_start_pet[i, k]) for k in finite}

    def hold(
        self,
        acceleration: np.ndarray,
        live: list[str],
        rows: np.ndarray,
        state: VehicleState,
        view: TrafficView,
        decel: float,
        accel_max: float,
    ) -> None:
        """Brake, in place, the accelerations of the agents `live` (at `rows` of the read) that would
        commit them to a gap too tight or against a red or amber light."""
        s = self.settings
        go_pet = np.array([self.go_pet.get(a, np.inf) for a in live])
        # To the line: inside the junction, braking for one vehicle left AVs standing in the paths
        # of others (gridlock).
        room = np.where(view.in_junction[rows], np.inf, view.dist_to_entry[rows])
        dt, margin = float(s.decision_interval), SHIELD_STOP_MARGIN
        if s.shield.permissive_turns:
            # SUMO drives the turn (its right of way holds the AV at the line or the waiting point, its
            # safe speed behind the leader): the learner's throttle becomes full throttle, as the
            # learner's TTC costs would keep it standing at the line while the oncoming stream flows.
            for i, agent in enumerate(live):
                if agent in self.turning:
                    go_pet[i] = self.line_go_pet.get(agent, np.inf)
                    self.interventions += bool(acceleration[i] < accel_max)
                    acceleration[i] = accel_max
            # Inside the junction once its light has turned amber or red, and past any waiting point:
            # clear it, as SUMO's drivers do (the crossing traffic waits for it; SUMO's safe speed
            # and care for the vehicles inside still slow it).
            inside = view.in_junction[rows] & (view.signal_state[rows] >= YELLOW)
            clearing = inside & np.array([a not in self.turning for a in live]) & (acceleration < CLEARING * accel_max)
            acceleration[clearing] = CLEARING * accel_max
            self.interventions += int(clearing.sum())
        if s.shield.lane_yield:
            self.interventions += lane_yield(acceleration, rows, state, view, LANE_YIELD_BRAKING * decel)
        # A red or amber light holds an AV that can still stop before it, as a gap too tight does.
        stop = (view.signal_state[rows] >= YELLOW) & ~view.in_junction[rows]
        if s.shield.red_timing:
            # A red only while the AV could reach the line before it turns green, even at full
            # acceleration: SUMO's red-light braking (speedMode) stops it should the light stay red.
            for k in np.flatnonzero(stop & (view.signal_state[rows] == RED)).tolist():
                r = rows[k]
                reach = time_to_cover(max(room[k] - margin, 0.0), state.speed[r], accel_max, view.speed_limit[r])
                stop[k] = reach < view.signal_switch[r]
        go_pet[stop] = -np.inf
        if s.shield.coordination:
            # Two AVs held at their lines for each other's traffic, released in the same decision,
            # met: each had taken the other, standing, for a car creeping. So an AV also gives way
            # to each AV with the right of way whose own shielded decision is to speed up, as to
            # one setting off now at full acceleration.
            first = acceleration.copy()
            shield(first, rows, state.speed, room, go_pet, float(s.shield.pet), decel, dt, margin)
            going = {a for a, accel in zip(live, first) if accel > 0.0}
            for i, agent in enumerate(live):
                foes = self.start_pet.get(agent, {})
                go_pet[i] = min([go_pet[i], *(pet for foe, pet in foes.items() if foe in going)])
        vetoed = shield(acceleration, rows, state.speed, room, go_pet, float(s.shield.pet), decel, dt, margin)
        self.interventions += int(vetoed.sum())

    def speed_mode_changes(self, live: list[str]) -> dict[str, int]:
        """The speedModes to set for these agents: SUMO's right of way on for those turning where they
        give way inside the junction (permissive_turns), off again once they are through."""
        if not self.settings.shield.permissive_turns:
            return {}
        base = av_speed_mode(self.settings)
        changes = {}
        for agent in live:
            turning = agent in self.turning
            if turning != (agent in self.given_right_of_way):
                changes[agent] = base | RIGHT_OF_WAY_BIT if turning else base
                (self.given_right_of_way.add if turning else self.given_right_of_way.discard)(agent)
        return changes


def lane_yield(
    acceleration: np.ndarray, rows: np.ndarray, state: VehicleState, view: TrafficView, braking: float
) -> int:
    """Brake, in place, the AVs (at `rows`) in a lane their route does not go on from, near the
    junction, with a vehicle in the lane they must change to too close for a lane change: SUMO's
    strategic lane change then finds the gap behind it. Of two AVs each in the other's lane, the one
    behind (on a tie, the one further right) falls back, the other keeps its action. Returns how many
    it braked."""
    mask, lane = view.lane_mask[rows], state.lane_index[rows]
    off_route = (mask > 0) & (((mask >> np.maximum(lane, 0)) & 1) == 0) & ~view.in_junction[rows]
    off_route &= view.dist_to_entry[rows] < LANE_YIELD_RANGE
    braked = 0
    for i in np.flatnonzero(off_route).tolist():
        r, own_lane = rows[i], int(lane[i])
        target = _next_lane(int(mask[i]), own_lane)
        here = view.road_code == view.road_code[r]  # the same edge (or internal lane) this step
        window = ALONGSIDE + LANE_YIELD_HEADWAY * np.maximum(state.speed, state.speed[r])
        in_the_way = here & (state.lane_index == target) & (np.abs(state.lane_pos - state.lane_pos[r]) < window)
        others = np.flatnonzero(in_the_way).tolist()
        if any(_falls_back_for(r, j, own_lane, target, state, view) for j in others) and acceleration[i] > -braking:
            acceleration[i] = -braking
            braked += 1
    return braked


def _falls_back_for(r: int, j: int, own_lane: int, target: int, state: VehicleState, view: TrafficView) -> bool:
    """Whether the AV at row r, in `own_lane` and needing `target`, makes room for the vehicle at row j
    in `target`: always, but for an AV that needs r's lane as r needs j's, only where r is behind it
    (level: where r is the one further right)."""
    mask = int(view.lane_mask[j])
    if not (view.is_av[j] and not (mask >> target) & 1 and _next_lane(mask, target) == own_lane):
        return True  # an HV, or an AV that may go on where it is: only r can make room
    ahead = state.lane_pos[r] - state.lane_pos[j]
    return bool(ahead < -1e-6 or (abs(ahead) <= 1e-6 and own_lane < target))


def _next_lane(mask: int, lane: int) -> int:
    """The lane next to `lane` towards the nearest one in `mask` (the lanes the route goes on from)."""
    below = [k for k in range(lane) if (mask >> k) & 1]
    above = [k for k in range(lane + 1, mask.bit_length()) if (mask >> k) & 1]
    if below and (not above or lane - below[-1] <= above[0] - lane):
        return lane - 1
    return lane + 1


@njit(cache=True)
def shield(acceleration, rows, speed, room, yield_go_pet, min_pet, decel, dt, margin):
    """Veto, in place, the accelerations that would commit an AV to an unsafe gap; returns which
    (a boolean per agent).

    room[i]: metres agent i may still drive and stop short of the vehicles it must give way to (to
    the junction's entry; inf: no limit, as inside the junction). An AV is committed once it
    can no longer stop within its room at its comfortable decel. A decision that would leave it
    unable to stop `margin` m short of the end of its room at the next decision, while even full
    acceleration would meet that vehicle less than `min_pet` s apart, becomes the constant braking
    that stops it there (SUMO's steps overshoot a stop by a centimetre or so; the margin keeps that
    outside the junction). AVs already committed keep their action: braking then would leave them
    standing in the other's way; one inside the margin, not yet past the line, is still held.
    """
    vetoed = np.zeros(rows.size, np.bool_)
    for i in range(rows.size):
        r = rows[i]
        v, d, a = speed[r], room[i], acceleration[i]
        if not yield_go_pet[i] < min_pet or not math.isfinite(d):
            continue
        if d - v * v / (2.0 * decel) < 0.0:
            continue  # committed already
        aim = max(d - margin, 0.0)
        # Where this decision leaves it: speed and distance after dt at `a` (stopping on the way).
        if a < 0.0 and v + a * dt <= 0.0:
            v_next, travelled = 0.0, v * v / (-2.0 * a)
        else:
            v_next = v + a * dt
            travelled = 0.5 * (v + v_next) * dt
        if aim - travelled - v_next * v_next / (2.0 * decel) >= 0.0:
            continue  # it could still stop short of the aim at the next decision
        stop = -v * v / (2.0 * aim) if aim > STOP_LINE_MIN else -v / dt
        acceleration[i] = max(min(a, stop), -decel)
        vetoed[i] = True
    return vetoed
