"""A lattice roadmap of the boom plane: the untangling motions out of curled, wound-in poses.

Some configurations are wound round the boom's own base: arm 2 folded back under arm 1, arm 3
passing under the pivot, the outer arms round the far side and back over arm 1.  Getting out of
one is a long sequence of small coordinated moves between arm crossings and the ground, through
passages so narrow that RRT-Connect (:mod:`.path_search`) with 20 000 extensions (34 s) found no
path from such a start to the stretched boom, while a breadth-first search on a 10 deg lattice
of the arm joints found one of 53 moves that FCL verified.  In the obstacle scenes of ``bench/``,
18 of the 19 failed goals had a start or goal configuration from which RRT-Connect (2 000
extensions) did not reach the stretched boom; with the lattice, 149 of 150 goals are planned.

The lattice covers the arm joints (arm 1's elevation and the interior angles; the slew is left
out) at :data:`LATTICE_STEP_DEG`.  A node is free when it meets the two constraints that do not
depend on the slew: no two arms cross (the path rule of :mod:`.collision`) and every arm keeps
its clearance above the ground, with :data:`LATTICE_MARGIN` to spare.  Neighbours differ by one
step of one joint.  The lattice's edges are not checked (one step of an inner joint sweeps the
outer arms metres and can pass a thin crossing) and obstacles that depend on the slew are not
in it, so the caller's check verifies every leg of a chain, and the search goes round the node a
failed leg led to (:meth:`PlanarLattice.search`).  The search is A* on the lattice's own step
distances to the hub (one breadth-first pass, kept); on the scenes' wound-in goals a query
took 0.3-1.5 s as plain breadth-first waves, 60-300 ms so, legs verified included (one two-box
goal, walled in by both boxes, still takes 1.5 s).

The *hub* is the boom stretched and raised (:data:`HUB_ELEVATION_DEG`): from there it slews
above what the scene holds near the truck and unfolds into most goals.  Built once per boom and
ground (:func:`planar_lattice`, ~3 s and 2 MB for a five-arm boom, with 8 MB of distances to the
hub; each arm more multiplies all by ~20) and kept for later plans.
"""

from __future__ import annotations

import heapq
import math
from typing import Callable

import numpy as np

from .collision import CollisionModel
from .config import BoomGeometry, CollisionSettings
from .kinematics import planar_points
from .scene import Scene

#: Lattice spacing (deg) of every arm joint.  7.5 deg (7.2 M nodes, 17 s to build) solved the
#: same wound-in starts as 10 deg (1.9 M nodes, 4 s).
LATTICE_STEP_DEG = 10.0
#: Ground clearance (m) a lattice node keeps beyond the obstacle's own, so that the straight
#: legs between neighbours mostly pass the verification too.
LATTICE_MARGIN = 0.1
#: Arm 1 elevation (deg) of the hub, the boom stretched (every interior angle 180 deg).
HUB_ELEVATION_DEG = 80.0
#: Expansions of the guided search (:meth:`PlanarLattice.search`) before the breadth-first
#: waves take over; an unobstructed chain of 50 steps takes 50.  1 000 sent a power-line goal
#: with 1 000-4 000 to the waves: 0.7 -> 2.0 s.
GUIDED_EXPANSIONS = 4000
#: Times a chain is searched again without the node a failed leg led to.
REPAIRS = 12
#: Lattice nodes checked per batch while building (``cancelled`` is polled between batches).
#: 200 000 took 4.2 s and up to 1 s between polls, which a goal arriving during
#: ``Planner.warm_up`` waited for; 10 000 took 2.8 s, 16 ms between polls.
BUILD_BATCH = 10_000

_CACHE: dict[tuple, "PlanarLattice"] = {}


class PlanarLattice:
    """Free nodes of the arm-joint lattice and fewest-step chains between them."""

    def __init__(self, axes: list[np.ndarray], free: np.ndarray) -> None:
        self.axes = axes
        self.shape = tuple(len(a) for a in axes)
        self.strides = np.array([int(np.prod(self.shape[d + 1:])) for d in range(len(axes))])
        self.free = free
        self._distances: dict[int, np.ndarray] = {}
        hub = np.full(len(axes) + 1, math.pi)
        hub[1] = math.radians(HUB_ELEVATION_DEG)
        self.hub = self.nearest(hub)

    @property
    def size(self) -> int:
        return int(self.free.size)

    def configurations(self, nodes: np.ndarray, slew: float) -> np.ndarray:
        """Joint vectors ``(k, n_joints)`` of lattice ``nodes`` at the given ``slew``."""
        nodes = np.asarray(nodes, dtype=np.int64)
        q = np.empty((nodes.size, len(self.axes) + 1))
        q[:, 0] = slew
        for d, axis in enumerate(self.axes):
            q[:, d + 1] = axis[(nodes // self.strides[d]) % self.shape[d]]
        return q

    def nearest(self, q: np.ndarray) -> int:
        """The lattice node nearest to ``q``'s arm joints."""
        index = [int(np.argmin(np.abs(axis - q[d + 1]))) for d, axis in enumerate(self.axes)]
        return int(np.dot(index, self.strides))

    def cell_corners(self, q: np.ndarray) -> np.ndarray:
        """The free corners of the lattice cell that holds ``q``, nearest first."""
        low = [int(np.clip(np.searchsorted(axis, q[d + 1], side="right") - 1, 0,
                           len(axis) - 2)) for d, axis in enumerate(self.axes)]
        nodes = []
        for corner in range(2 ** len(self.axes)):
            index = [low[d] + ((corner >> d) & 1) for d in range(len(self.axes))]
            nodes.append(int(np.dot(index, self.strides)))
        nodes = np.array(sorted(set(nodes)), dtype=np.int64)
        nodes = nodes[self.free[nodes]]
        gaps = np.abs(self.configurations(nodes, q[0])[:, 1:] - q[1:]).sum(axis=1)
        return nodes[np.argsort(gaps, kind="stable")]

    def search(self, sources: np.ndarray, target: int,
               avoid: set[int] | frozenset[int] = frozenset(),
               admissible: Callable[[np.ndarray], np.ndarray] | None = None,
               leg_clear: Callable[[int, int], bool] | None = None) -> np.ndarray | None:
        """Fewest-step chain of free nodes from one of ``sources`` to ``target`` (both ends
        included), not through ``avoid`` and only through nodes ``admissible(nodes)`` (a mask:
        the caller's obstacles at its slew) accepts; None when there is none.

        ``leg_clear(a, b)``, when given, verifies the chain's legs (the lattice's own edges are
        not checked, see the module docstring): a chain with a failed leg is searched again
        without the node that leg led to, up to :data:`REPAIRS` times; each leg is verified
        once, so a repaired chain pays only for its new legs.

        Each search is A* guided by the lattice's own step distances to ``target``
        (:meth:`distances_to`: exact where ``avoid`` and ``admissible`` take nothing away,
        never too long where they do), deeper nodes first among equals, so an unobstructed
        chain costs its own length in expansions and ``admissible`` is asked only about the
        neighbours of expanded nodes.  Past :data:`GUIDED_EXPANSIONS` expansions (obstacles
        wall off much of the lattice) the breadth-first waves of :meth:`_waves`, which pay per
        step rather than per node, take over for this and every repaired search.
        """
        sources = np.asarray(sources, dtype=np.int64)
        sources = sources[self.free[sources] & (self.distances_to(target)[sources] >= 0)]
        avoid = set(avoid)
        if not sources.size or target in avoid or (
                admissible is not None and not admissible(np.array([target]))[0]):
            return None         # (an inadmissible target would be found so only after all)
        known: dict[int, bool] = {}              # admissible or not, per node asked about
        legs: dict[tuple[int, int], bool] = {}
        guided = True
        for _ in range(REPAIRS + 1):
            chain = None
            if guided:
                chain, guided = self._guided(sources, target, avoid, admissible, known)
                if guided and chain is None:
                    return None                  # searched to the end: not connected
            if not guided:
                chain = self._breadth_first(sources, target, avoid, admissible, known)
                if chain is None:
                    return None
            if leg_clear is None:
                return chain
            failed = None
            for k, leg in enumerate(zip(chain[:-1].tolist(), chain[1:].tolist())):
                if leg not in legs:
                    legs[leg] = leg_clear(*leg)
                if not legs[leg]:
                    failed = k
                    break
            if failed is None:
                return chain
            blocked = int(chain[failed + 1])
            if blocked == target:
                return None
            avoid.add(blocked)
        return None

    def _guided(self, sources: np.ndarray, target: int, avoid: set[int],
                admissible: Callable[[np.ndarray], np.ndarray] | None,
                known: dict[int, bool]) -> tuple[np.ndarray | None, bool]:
        """A* towards ``target`` (see :meth:`search`): (chain or None, whether it finished
        within :data:`GUIDED_EXPANSIONS`); ``known`` keeps the admissibility answers."""
        distance = self.distances_to(target)
        sources = [int(n) for n in sources if int(n) not in avoid]
        steps = {n: 0 for n in sources}
        parent: dict[int, int] = {}
        heap = [(int(distance[n]), 0, n) for n in sources]
        heapq.heapify(heap)
        for _ in range(GUIDED_EXPANSIONS):
            if not heap:
                return None, True
            _, depth, node = heapq.heappop(heap)
            depth = -depth
            if depth > steps[node]:
                continue                                     # a stale entry
            if node == target:
                chain = [node]
                while chain[-1] in parent:
                    chain.append(parent[chain[-1]])
                return np.array(chain[::-1], dtype=np.int64), True
            candidates = [n for n in self.neighbours(node) if distance[n] >= 0
                          and n not in avoid and depth + 1 < steps.get(n, 1 << 30)]
            unknown = [n for n in candidates if n not in known]
            if unknown:
                verdicts = (admissible(np.array(unknown, dtype=np.int64)) if admissible
                            else np.ones(len(unknown), dtype=bool))
                known.update(zip(unknown, (bool(v) for v in verdicts)))
            for n in candidates:
                if known[n]:
                    steps[n] = depth + 1
                    parent[n] = node
                    heapq.heappush(heap, (depth + 1 + int(distance[n]), -(depth + 1), n))
        return None, False

    def _breadth_first(self, sources: np.ndarray, target: int, avoid: set[int],
                       admissible: Callable[[np.ndarray], np.ndarray] | None,
                       known: dict[int, bool]) -> np.ndarray | None:
        """The waves of :meth:`_waves` from ``sources`` to ``target`` (see :meth:`search`)."""
        usable = self.free.copy()
        refused = [n for n, ok in known.items() if not ok] + list(avoid)
        if refused:
            usable[np.array(refused, dtype=np.int64)] = False
        parent, _ = self._waves(sources[usable[sources]], usable, target, admissible)
        if parent[target] == -2:
            return None
        chain = [target]
        while parent[chain[-1]] >= 0:
            chain.append(int(parent[chain[-1]]))
        return np.array(chain[::-1], dtype=np.int64)

    def neighbours(self, node: int) -> list[int]:
        """The nodes one step of one joint away from ``node`` that are free."""
        out = []
        for d, stride in enumerate(self.strides):
            coordinate = (node // int(stride)) % self.shape[d]
            if coordinate > 0 and self.free[node - stride]:
                out.append(node - int(stride))
            if coordinate + 1 < self.shape[d] and self.free[node + stride]:
                out.append(node + int(stride))
        return out

    def distances_to(self, target: int) -> np.ndarray:
        """Steps from every free node to ``target`` over free nodes (-1: not connected),
        computed on first use (one breadth-first pass, ~0.1 s) and kept."""
        if target not in self._distances:
            _, depth = self._waves(np.array([target], dtype=np.int64), self.free)
            self._distances[target] = depth
        return self._distances[target]

    def _waves(self, sources: np.ndarray, usable: np.ndarray, target: int | None = None,
               admissible: Callable[[np.ndarray], np.ndarray] | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """Breadth-first from ``sources`` over ``usable`` nodes, one numpy wave per step: the
        frontier's neighbours along each joint, both ways, that are usable and not yet reached
        (and ``admissible``, when given), until ``target`` is reached or nothing is left.
        Parents (-1: a source, -2: not reached) and steps (-1: not reached) of every node;
        ``usable`` loses the nodes ``admissible`` refuses."""
        parent = np.full(self.size, -2, dtype=np.int64)
        depth = np.full(self.size, -1, dtype=np.int32)
        frontier = np.unique(sources)
        parent[frontier] = -1
        depth[frontier] = 0
        step = 0
        while frontier.size and (target is None or parent[target] == -2):
            step += 1
            reached, origins = [], []
            for d, stride in enumerate(self.strides):
                coordinate = (frontier // stride) % self.shape[d]
                for sign in (1, -1):
                    inside = (coordinate + sign >= 0) & (coordinate + sign < self.shape[d])
                    neighbour = frontier[inside] + sign * stride
                    new = usable[neighbour] & (parent[neighbour] == -2)
                    reached.append(neighbour[new])
                    origins.append(frontier[inside][new])
            frontier, first = np.unique(np.concatenate(reached), return_index=True)
            origin = np.concatenate(origins)[first]
            if admissible is not None and frontier.size:
                keep = admissible(frontier)
                usable[frontier[~keep]] = False
                frontier, origin = frontier[keep], origin[keep]
            parent[frontier] = origin
            depth[frontier] = step
        return parent, depth


def planar_lattice(boom: BoomGeometry, settings: CollisionSettings, scene: Scene,
                   cancelled: Callable[[], bool] | None = None) -> PlanarLattice | None:
    """The lattice of ``boom`` above ``scene``'s ground, built on first use and then kept
    (per boom geometry, stack angle and ground); None when ``cancelled()`` stopped the build."""
    floors = tuple(sorted(float(o.z + o.clearance) for o in scene.obstacles
                          if o.kind == "ground"))
    key = (tuple(boom.arm_lengths), tuple(boom.joint_min), tuple(boom.joint_max),
           float(boom.base_height), float(boom.link_radius), float(settings.stack_angle_deg),
           floors)
    if key not in _CACHE:
        lattice = _build(boom, settings, max(floors, default=-math.inf), cancelled)
        if lattice is None:
            return None
        _CACHE[key] = lattice
    return _CACHE[key]


def _build(boom: BoomGeometry, settings: CollisionSettings, floor: float,
           cancelled: Callable[[], bool] | None) -> PlanarLattice | None:
    step = math.radians(LATTICE_STEP_DEG)
    axes = [np.arange(boom.joint_min[j], boom.joint_max[j] + 1e-9, step)
            for j in range(1, boom.n_joints)]
    crossings = CollisionModel(boom, Scene(), settings)
    lattice = PlanarLattice(axes, np.zeros(int(np.prod([len(a) for a in axes])), bool))
    lowest = floor + LATTICE_MARGIN + boom.link_radius
    for begin in range(0, lattice.size, BUILD_BATCH):
        if cancelled is not None and cancelled():
            return None
        nodes = np.arange(begin, min(lattice.size, begin + BUILD_BATCH))
        q = lattice.configurations(nodes, 0.0)
        above = planar_points(boom, q)[..., 1].min(axis=1) >= lowest
        lattice.free[nodes] = above & (crossings.crossing_depth(q) <= 0.0)
    return lattice
