"""The road network as the environment needs it, read once with sumolib from a `.net.xml`.

Movements are (incoming edge, outgoing edge) pairs through a junction; two movements conflict when
any of their lane connections are foes in SUMO's own right-of-way matrix (the `<request foes=...>`
of the junction), so conflicts come from the network file, never from scenario-specific code.

A junction of type `unregulated` has no such matrix: SUMO writes no `<request>` for it, because its
drivers pass it without braking for anyone (and SUMO checks no collisions inside it). There nobody
has to give way, and two movements conflict where their paths through the junction cross (by the
internal lanes' shapes) or end on the same edge.

Where in the junction two conflicting movements meet comes from the same shapes: each pair's
*conflict zone* is the stretch of one path within CONFLICT_WIDTH of the other's, so a vehicle that
has driven past it, or stands short of it, is told apart from one that blocks it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sfdpo_sumo.errors import ScenarioError, one_line

# Junction types vehicles do not negotiate (fringe ends and SUMO's internal helpers).
NON_CROSSING_TYPES = {"dead_end", "internal"}
# m between two paths' centre lines below which two cars on them may touch: two half widths of SUMO's
# default passenger car (1.8 m) and a margin for their corners where paths meet at an angle.
CONFLICT_WIDTH = 3.0
ZONE_SAMPLING = 0.5  # m between the points of a path that are tested against the other path
DIRECTIONS = {"l": 0, "L": 0, "t": 0, "s": 1, "r": 2, "R": 2}  # left / straight / right


@dataclass
class Movement:
    index: int
    from_edge: str
    to_edge: str
    junction: int  # index into RoadNetwork.junction_ids
    direction: int  # 0 left (incl. U-turn), 1 straight, 2 right
    internal_length: float  # length of the path through the junction (m)
    internal_time: float  # s to drive that path at its internal lanes' speed limits
    from_lanes: int  # bitmask of the incoming lanes that connect to to_edge
    link_indices: list[int] = field(default_factory=list)
    signal: int = -1  # index into RoadNetwork.signal_ids, -1 if no traffic light controls it
    signal_link: int = -1  # its link index in that light's state string
    signal_links: list[int] = field(default_factory=list)  # every lane connection's link index there


@dataclass(frozen=True)
class Phase:
    duration: float  # s
    state: str  # one signal character per link index
    max_duration: float = -1.0  # s, actuated programs' maxDur (-1: none)


@dataclass(frozen=True)
class Program:
    program_id: str
    type: str  # static, actuated, delay_based, ...
    offset: float
    phases: tuple[Phase, ...]


@dataclass
class _Geometry:
    """Per movement, while a network is read: its junction node (SUMO's foes), its first connection's
    internal lanes (a left turn's two pieces, its waiting point between), each connection's path
    through the junction and that path's points with their metres along it."""

    nodes: list = field(default_factory=list)
    chains: list[list[str]] = field(default_factory=list)
    paths: list[list[list[tuple[float, float]]]] = field(default_factory=list)
    samples: list[list[tuple[np.ndarray, np.ndarray]]] = field(default_factory=list)


class RoadNetwork:
    def __init__(self, net_file: Path) -> None:
        import sumolib

        self.net_file = Path(net_file)
        try:
            net = sumolib.net.readNet(str(net_file), withInternal=True, withPrograms=True)
        except Exception as error:  # sumolib raises SAX and value errors alike
            raise ScenarioError(
                f"cannot read network {net_file}: {one_line(error)}; "
                "check the file is a SUMO .net.xml (netconvert output)"
            ) from None
        self._read_edges(net)
        geometry = self._read_movements(net)
        # Every traffic light's programs in file order (SUMO runs the last one loaded), as plain data.
        self.programs: dict[str, list[Program]] = {
            tls.getID(): [
                Program(
                    program_id,
                    str(program.getType()),
                    float(program.getOffset()),
                    tuple(Phase(float(ph.duration), ph.state, float(ph.maxDur)) for ph in program.getPhases()),
                )
                for program_id, program in tls.getPrograms().items()
            ]
            for tls in net.getTrafficLights()
        }
        self.conflicts = self._conflict_matrix(geometry.nodes, geometry.paths)
        self.must_yield = self._yield_matrix(geometry.nodes)
        self.path_length, self.zone_entry, self.zone_exit = self._conflict_zones(geometry.samples, geometry.paths)
        self.wait_point, self.waits_inside = self._waiting_points(net, geometry.chains)
        # m/s: the speed a path through its junction is driven at when free (its lanes' limits).
        self.path_speed = np.full(len(self.movements) + 1, np.inf)
        # A movement without internal lanes (netconvert --no-internal-links) has no limit of its own.
        self.path_speed[:-1] = [
            m.internal_length / m.internal_time if m.internal_time > 0 else np.inf for m in self.movements
        ]
        self.max_lanes = max(self.edge_lanes.values())

    def _read_edges(self, net) -> None:
        """The edges cars may drive on: length, lanes, speed limit."""
        self.edge_length: dict[str, float] = {}
        self.edge_lanes: dict[str, int] = {}
        self.edge_speed: dict[str, float] = {}
        for edge in net.getEdges(withInternal=False):
            if edge.getFunction() == "internal" or not edge.allows("passenger"):
                continue  # only what cars may drive on
            self.edge_length[edge.getID()] = float(edge.getLength())
            self.edge_lanes[edge.getID()] = len(edge.getLanes())
            self.edge_speed[edge.getID()] = float(edge.getSpeed())
        if not self.edge_length:
            raise ScenarioError(
                f"network {self.net_file} has no drivable edges (none allows passenger cars); "
                "give it roads with netedit or netconvert"
            )

    def _read_movements(self, net) -> _Geometry:
        """The junctions and the movements through them (edge to edge), with their lights."""
        self.signal_ids: list[str] = []
        self.junction_ids: list[str] = []
        self.junction_xy: list[tuple[float, float]] = []
        self.movements: list[Movement] = []
        self._movement_index: dict[tuple[str, str], int] = {}
        # Internal lane id -> junction index. Walked along each connection's via chain: the first
        # piece of a left turn (before SUMO's internal waiting junction) is not in the junction's intLanes.
        self.internal_junction: dict[str, int] = {}
        self.unregulated: list[str] = []  # junction ids without a right-of-way matrix (type unregulated)
        geometry = _Geometry()
        for node in net.getNodes():
            if node.getType() in NON_CROSSING_TYPES or not node.getConnections():
                continue
            junction = len(self.junction_ids)
            self.junction_ids.append(node.getID())
            self.junction_xy.append(tuple(node.getCoord()[:2]))
            if not node._foes:
                self.unregulated.append(node.getID())
            for connection in node.getConnections():
                for lane_id in _via_chain(net, connection):
                    self.internal_junction[lane_id] = junction
                key = (connection.getFrom().getID(), connection.getTo().getID())
                if key[0] in self.edge_length and key[1] in self.edge_length:
                    self._add_connection(net, node, junction, connection, geometry)
        if not self.movements:
            raise ScenarioError(
                f"network {self.net_file} has no junction to cross (only dead ends); "
                "add an intersection with netedit or netconvert"
            )
        return geometry

    def _add_connection(self, net, node, junction: int, connection, geometry: _Geometry) -> None:
        """One lane connection, into its movement (the first of a movement's makes it)."""
        key = (connection.getFrom().getID(), connection.getTo().getID())
        index = self._movement_index.get(key)
        if index is None:
            index = len(self.movements)
            self._movement_index[key] = index
            self.movements.append(
                Movement(
                    index=index,
                    from_edge=key[0],
                    to_edge=key[1],
                    junction=junction,
                    direction=DIRECTIONS.get(connection.getDirection(), 1),
                    internal_length=_internal_length(net, connection),
                    internal_time=_internal_time(net, connection),
                    from_lanes=0,
                )
            )
            geometry.nodes.append(node)
            geometry.chains.append(_via_chain(net, connection))
            geometry.paths.append([])
            geometry.samples.append([])
        movement = self.movements[index]
        movement.from_lanes |= 1 << connection.getFromLane().getIndex()
        light = connection.getTLSID()
        if light and movement.signal < 0:
            if light not in self.signal_ids:
                self.signal_ids.append(light)
            movement.signal = self.signal_ids.index(light)
            movement.signal_link = connection.getTLLinkIndex()
        if light and self.signal_ids[movement.signal] == light:
            movement.signal_links.append(connection.getTLLinkIndex())
        if connection.getJunctionIndex() >= 0:
            movement.link_indices.append(connection.getJunctionIndex())
        geometry.paths[index].append(_via_shape(net, connection))
        geometry.samples[index].append(_path_samples(net, connection))

    def _conflict_matrix(self, node_of_movement: list, paths: list) -> np.ndarray:
        """conflicts[a, b]: movements a and b cross or merge at the same junction (SUMO foes; at an
        unregulated junction, which has none, paths through it that cross).

        One extra last row and column, all False, stand for "no movement" (index -1): a vehicle with
        no junction ahead conflicts with nobody, and lookups need no masking. Movements at different
        junctions never conflict, so a conflict also means "the same next junction".
        """
        n = len(self.movements)
        conflicts = np.zeros((n + 1, n + 1), dtype=bool)
        for a in range(n):
            for b in range(a + 1, n):
                ma, mb = self.movements[a], self.movements[b]
                if ma.junction != mb.junction:
                    continue
                node = node_of_movement[a]
                if node._foes:
                    foe = any(_foes(node, i, j) or _foes(node, j, i) for i in ma.link_indices for j in mb.link_indices)
                else:  # unregulated: no matrix, so where the paths cross
                    foe = ma.from_edge != mb.from_edge and any(_paths_cross(p, q) for p in paths[a] for q in paths[b])
                # Two movements into the same edge merge there even where SUMO marks no foe.
                conflicts[a, b] = conflicts[b, a] = foe or ma.to_edge == mb.to_edge
        return conflicts

    def _conflict_zones(self, samples: list, paths: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """path_length[a]: metres through the junction on movement a; zone_entry[a, b], zone_exit[a, b]:
        where along a's path (from the junction's entry) it comes within CONFLICT_WIDTH of b's path
        and where it leaves that, over all their lane connections (the union, to be safe). A pair of
        conflicting movements whose paths never come that close (they merge beyond the junction, or
        shapes are missing) gets a's whole path. Padded like `conflicts`."""
        n = len(self.movements)
        path_length = np.zeros(n + 1)
        path_length[:n] = [m.internal_length for m in self.movements]
        zone_entry = np.zeros((n + 1, n + 1))
        zone_exit = np.tile(path_length[:, None], (1, n + 1))
        for a, b in zip(*np.nonzero(self.conflicts)):
            stretches = []
            for points, along in samples[a]:
                if not len(along):
                    continue
                # In the movement's metres (its first lane's, as route plans count), whatever this lane's length.
                scale = path_length[a] / along[-1] if along[-1] > 0 else 1.0
                for q in paths[b]:
                    zone = _conflict_zone(points, along, np.asarray(q, dtype=float))
                    if zone is not None:
                        stretches.append((zone[0] * scale, zone[1] * scale))
            if stretches:
                zone_entry[a, b] = min(min(zone[0] for zone in stretches), path_length[a])
                zone_exit[a, b] = min(max(zone[1] for zone in stretches), path_length[a])
        return path_length, zone_entry, zone_exit

    def _waiting_points(self, net, chains: list[list[str]]) -> tuple[np.ndarray, np.ndarray]:
        """wait_point[a]: metres along movement a's path to SUMO's waiting point inside the junction
        (an internal junction: where a left-turner that has entered on its green waits for oncoming
        traffic), inf where it has none; waits_inside[a, b]: a vehicle on a gives way to one on b
        there, not at the stop line (b comes from an approach that internal junction yields to).
        Padded like `conflicts`."""
        n = len(self.movements)
        wait_point = np.full(n + 1, np.inf)
        waits_inside = np.zeros((n + 1, n + 1), dtype=bool)
        approaches = _internal_junction_approaches(self.net_file)
        for a, chain in enumerate(chains):
            if len(chain) < 2 or chain[1] not in approaches:
                continue
            wait_point[a] = float(net.getLane(chain[0]).getLength())
            for b in np.flatnonzero(self.conflicts[a, :n]):
                waits_inside[a, b] = self.movements[b].from_edge in approaches[chain[1]]
        return wait_point, waits_inside

    def _yield_matrix(self, node_of_movement: list) -> np.ndarray:
        """must_yield[a, b]: a vehicle on movement a has to give way to one on movement b, by SUMO's
        right-of-way matrix (`<request response=...>`: priority roads, right-before-left, a turn
        across oncoming traffic under a permissive green). Padded like `conflicts`."""
        n = len(self.movements)
        must_yield = np.zeros((n + 1, n + 1), dtype=bool)
        for a in range(n):
            for b in range(n):
                ma, mb = self.movements[a], self.movements[b]
                if a == b or ma.junction != mb.junction:
                    continue
                node = node_of_movement[a]
                must_yield[a, b] = any(_response(node, i, j) for i in ma.link_indices for j in mb.link_indices)
        return must_yield & self.conflicts

    def movement(self, from_edge: str, to_edge: str) -> Movement | None:
        index = self._movement_index.get((from_edge, to_edge))
        return None if index is None else self.movements[index]

    def has_edge(self, edge_id: str) -> bool:
        return edge_id in self.edge_length

    def free_flow_time(self, edges: tuple[str, ...] | list[str]) -> float:
        """Seconds to drive a route alone at every speed limit: its edges end to end and the paths
        through its junctions (at their internal lanes' limits, which SUMO lowers for turns)."""
        time = sum(self.edge_length[e] / max(self.edge_speed[e], 0.1) for e in edges)
        for a, b in zip(edges[:-1], edges[1:]):
            movement = self.movement(a, b)
            if movement is not None:
                time += movement.internal_time
        return time


def _bit(table: dict[int, str], link: int, foe_link: int) -> bool:
    """Bit `foe_link` of a `<request>` string of `link`, counted from the right as SUMO writes them;
    False where the junction has no such entry (an unregulated junction has none at all)."""
    row = table.get(link, "")
    return 0 <= foe_link < len(row) and row[-(foe_link + 1)] == "1"


def _foes(node, link: int, foe_link: int) -> bool:
    """Whether two links of this node are foes (`<request foes=...>`). sumolib's Node.areFoes
    indexes its table unchecked: a KeyError at a junction without requests (unregulated) and a
    wrapped-around negative index for a link number beyond the string."""
    return _bit(node._foes, link, foe_link)


def _response(node, link: int, foe_link: int) -> bool:
    """Whether `link` must yield to `foe_link` at this node: bit `foe_link` of the link's response
    string (SUMO's net.xml `<request response=...>`; sumolib keeps the strings but only answers the
    question for connection objects)."""
    return _bit(node._prohibits, link, foe_link)


def _internal_junction_approaches(net_file: Path) -> dict[str, set[str]]:
    """Internal junction id (SUMO names it after the internal lane that starts there) -> the edges
    whose vehicles one waiting there gives way to (its incoming lanes that are not internal)."""
    import sumolib

    approaches: dict[str, set[str]] = {}
    for junction in sumolib.xml.parse(str(net_file), "junction"):
        if junction.type == "internal":
            lanes = (junction.incLanes or "").split()
            approaches[junction.id] = {lane.rsplit("_", 1)[0] for lane in lanes if not lane.startswith(":")}
    return approaches


def _via_shape(net, connection) -> list[tuple[float, float]]:
    """The polyline a connection drives through the junction (its internal lanes' shapes)."""
    shape: list[tuple[float, float]] = []
    for lane_id in _via_chain(net, connection):
        shape += [(float(x), float(y)) for x, y, *_ in net.getLane(lane_id).getShape()]
    return shape


def _path_samples(net, connection) -> tuple[np.ndarray, np.ndarray]:
    """Points every ZONE_SAMPLING m along a connection's path through the junction, and how far
    along it each lies in SUMO's lane lengths (a lane's length may differ from its shape's)."""
    points, along, start = [], [], 0.0
    for lane_id in _via_chain(net, connection):
        lane = net.getLane(lane_id)
        shape = np.array([(float(x), float(y)) for x, y, *_ in lane.getShape()])
        length = float(lane.getLength())
        if len(shape) < 2:
            start += length
            continue
        cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(shape, axis=0), axis=1))])
        geometric = cumulative[-1] if cumulative[-1] > 0 else 1.0
        at = np.linspace(0.0, geometric, max(int(np.ceil(geometric / ZONE_SAMPLING)), 1) + 1)
        points.append(np.stack([np.interp(at, cumulative, shape[:, 0]), np.interp(at, cumulative, shape[:, 1])], 1))
        along.append(start + at * (length / geometric))
        start += length
    if not points:
        return np.zeros((0, 2)), np.zeros(0)
    return np.concatenate(points), np.concatenate(along)


def _conflict_zone(points: np.ndarray, along: np.ndarray, other: np.ndarray) -> tuple[float, float] | None:
    """(first, last) metres along a path whose points lie within CONFLICT_WIDTH of the polyline
    `other`; None when none does."""
    if len(points) == 0 or len(other) < 2:
        return None
    start, end = other[:-1], other[1:]
    segment = end - start
    squared = np.maximum((segment**2).sum(axis=1), 1e-12)
    # Each point's projection onto each segment, clamped to the segment, then the nearest distance.
    t = np.clip(((points[:, None, :] - start[None]) * segment[None]).sum(axis=2) / squared, 0.0, 1.0)
    nearest = start[None] + t[..., None] * segment[None]
    close = np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1) < CONFLICT_WIDTH
    if not close.any():
        return None
    inside = along[close]
    return float(inside.min()), float(inside.max())


def _paths_cross(p: list[tuple[float, float]], q: list[tuple[float, float]]) -> bool:
    """Whether two polylines properly cross (touching end points, as paths from one lane share, do not count)."""
    for (ax, ay), (bx, by) in zip(p[:-1], p[1:]):
        for (cx, cy), (dx, dy) in zip(q[:-1], q[1:]):
            d1 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
            d2 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
            d3 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
            d4 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
            if d1 * d2 < 0 and d3 * d4 < 0:
                return True
    return False


def _via_chain(net, connection) -> list[str]:
    """The internal lanes a connection drives through, in order (left turns have two pieces).

    A piece that ends at an internal junction (a left turn's waiting point) leads on by a connection
    to the outgoing edge whose *via* is the next piece; its to-lane is already the outgoing lane.
    """
    lane_id = connection.getViaLaneID()
    chain: list[str] = []
    while lane_id and lane_id.startswith(":") and lane_id not in chain:
        chain.append(lane_id)
        outgoing = net.getLane(lane_id).getOutgoing()
        lane_id = (outgoing[0].getViaLaneID() or outgoing[0].getToLane().getID()) if outgoing else ""
    return chain


def _internal_time(net, connection) -> float:
    lanes = [net.getLane(lane_id) for lane_id in _via_chain(net, connection)]
    return sum(float(lane.getLength()) / max(float(lane.getSpeed()), 0.1) for lane in lanes)


def _internal_length(net, connection) -> float:
    """Length of the path through the junction: the connection's chain of internal lanes."""
    return sum(float(net.getLane(lane_id).getLength()) for lane_id in _via_chain(net, connection))
