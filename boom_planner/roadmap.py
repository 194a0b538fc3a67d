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
in it, so a caller verifies every leg of a path and searches again without the node a failed
leg led to (:meth:`PlanarLattice.search` takes the nodes to avoid).

The *hub* is the boom stretched and raised (:data:`HUB_ELEVATION_DEG`): from there it slews
above what the scene holds near the truck and unfolds into most goals.  Built once per boom and
ground (:func:`planar_lattice`, ~4 s and 2 MB for a five-arm boom; each arm more multiplies both
by ~20) and kept for later plans.
"""

from __future__ import annotations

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
#: Lattice nodes checked per batch while building.
BUILD_BATCH = 200_000

_CACHE: dict[tuple, "PlanarLattice"] = {}


class PlanarLattice:
    """Free nodes of the arm-joint lattice and breadth-first paths between them."""

    def __init__(self, axes: list[np.ndarray], free: np.ndarray) -> None:
        self.axes = axes
        self.shape = tuple(len(a) for a in axes)
        self.strides = np.array([int(np.prod(self.shape[d + 1:])) for d in range(len(axes))])
        self.free = free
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
               admissible: Callable[[np.ndarray], np.ndarray] | None = None
               ) -> np.ndarray | None:
        """Fewest-step chain of free nodes from one of ``sources`` to ``target`` (both ends
        included), not through ``avoid``; None when they are not connected.

        Breadth-first, one numpy wave per step: the frontier's neighbours along each joint, both
        ways, that are free, not avoided and not yet reached.  ``admissible(nodes)`` (a mask),
        when given, screens every node the search reaches (the caller's obstacles at its slew):
        only nodes the search touches pay for it.
        """
        usable = self.free.copy()
        if avoid:
            usable[np.fromiter(avoid, dtype=np.int64)] = False
        sources = np.asarray(sources, dtype=np.int64)
        sources = sources[usable[sources]]
        if not sources.size or not usable[target] or (
                admissible is not None and not admissible(np.array([target]))[0]):
            return None         # (an inadmissible target would be found so only after all)
        parent = np.full(self.size, -2, dtype=np.int64)      # -2: not reached, -1: a source
        parent[sources] = -1
        frontier = np.unique(sources)
        while frontier.size and parent[target] == -2:
            reached, origins = [], []
            for d, stride in enumerate(self.strides):
                coordinate = (frontier // stride) % self.shape[d]
                for step in (1, -1):
                    inside = (coordinate + step >= 0) & (coordinate + step < self.shape[d])
                    neighbour = frontier[inside] + step * stride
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
        if parent[target] == -2:
            return None
        chain = [target]
        while parent[chain[-1]] >= 0:
            chain.append(int(parent[chain[-1]]))
        return np.array(chain[::-1], dtype=np.int64)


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
