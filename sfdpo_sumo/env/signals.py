"""Every movement's traffic light at one read: go or stop, priority or not, and when it next switches.

The kernel gives each light's state string, its phase in the running program and when that phase
ends (SUMO's next switch). A movement's light is the character of its link in that string:
- its code, GREEN / YELLOW / RED (sim/kernel.py SIGNAL_STATES; -1: no light),
- priority: "G", a green whose vehicles give way to no one approaching; at any other go state ("g"
  a permissive turn, "o"/"O" a light off) the junction's own right of way holds,
- switch_in: s until the link next changes between go and stop (amber counts as stop): what is left
  of the phase, plus the later phases of the running program over which the link stays as it is.
  An actuated program's phases are taken at their nominal duration.

All per-read work is array gathers: the lights' strings are joined into one byte string once per read.
"""

from __future__ import annotations

import numpy as np

from sfdpo_sumo.scenario.road_model import Phase, RoadNetwork
from sfdpo_sumo.scenario.signals import STOPPED
from sfdpo_sumo.sim.sumo_codes import RED, SIGNAL_STATES

NEVER = 1e9  # s: a link that stays as it is for the whole cycle


class MovementSignals:
    def __init__(self, network: RoadNetwork, running: dict[str, tuple[Phase, ...]]) -> None:
        movements = network.movements
        self.controlled = np.array([m.signal >= 0 for m in movements], dtype=bool)
        light = np.array([max(m.signal, 0) for m in movements], dtype=np.int64)
        link = np.array([max(m.signal_link, 0) for m in movements], dtype=np.int64)
        self._light = light
        # Each light's links, as many as its programs' state strings hold (the movements' links at least).
        widths = []
        for index, tls_id in enumerate(network.signal_ids):
            width = max((len(p.state) for p in running.get(tls_id, ())), default=0)
            widths.append(max(width, int(link[light == index].max(initial=0)) + 1))
        self._widths = widths
        offsets = np.concatenate([[0], np.cumsum(widths)]).astype(np.int64)
        self._character = offsets[light] + link  # index into the joined state strings
        self._code_of = np.full(256, RED, dtype=np.int64)  # an unknown character reads as red
        for character, code in SIGNAL_STATES.items():
            self._code_of[ord(character)] = code
        # Per light: [phase, link] s after the phase ends until the link changes between go and stop.
        tables = [_after_phase(running.get(tls_id, ()), width) for tls_id, width in zip(network.signal_ids, widths)]
        self._n_phases = np.array([t.shape[0] for t in tables], dtype=np.int64)
        self._table_start = np.concatenate([[0], np.cumsum([t.size for t in tables])]).astype(np.int64)
        self._tables = np.concatenate([t.ravel() for t in tables]) if tables else np.zeros(0)
        self._link = link
        self._movement_width = np.array(widths, dtype=np.int64)[light] if widths else np.zeros(len(movements), np.int64)

    def read(self, states: list[tuple[str, int, float]], time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(code, priority, switch_in) per movement from the kernel's signal_states() at `time`."""
        joined = "".join(state.ljust(width, "r")[:width] for (state, _, _), width in zip(states, self._widths))
        characters = np.frombuffer(joined.encode("latin-1"), dtype=np.uint8)[self._character]
        code = np.where(self.controlled, self._code_of[characters], -1)
        priority = self.controlled & (characters == ord("G"))
        phase = np.array([p for _, p, _ in states], dtype=np.int64)
        left = np.array([max(end - time, 0.0) for _, _, end in states])
        movement_phase = phase[self._light]
        known = (movement_phase >= 0) & (movement_phase < self._n_phases[self._light])
        where = self._table_start[self._light] + np.where(known, movement_phase, 0) * self._movement_width + self._link
        after = np.where(known, self._tables[np.minimum(where, max(self._tables.size - 1, 0))], 0.0)
        switch_in = np.where(self.controlled, left[self._light] + after, np.inf)
        return code, priority, switch_in


def _after_phase(phases: tuple[Phase, ...], width: int) -> np.ndarray:
    """[phase, link] s from the end of each phase until the link next changes between go and stop."""
    n = len(phases)
    table = np.zeros((max(n, 1), width))
    if n == 0:
        return table
    stop = np.array([[link < len(p.state) and p.state[link] in STOPPED for link in range(width)] for p in phases])
    duration = np.array([p.duration for p in phases])
    for p in range(n):
        for link in range(width):
            total = 0.0
            for step in range(1, n):
                q = (p + step) % n
                if stop[q, link] != stop[p, link]:
                    break
                total += duration[q]
            else:  # the same all round the cycle (or a one-phase program): it never switches
                total = NEVER
            table[p, link] = total
    return table
