# Copyright 2026 boom_planner maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Sampling-based search for via-points: bidirectional RRT (RRT-Connect) in joint space.

Used when neither the direct leg nor the staged unfolding from start to goal configuration is
collision-free.  Two trees grow from the start and the goal configuration: one takes a step towards
a random configuration (every other sample is the other tree's newest node, which pulls them
together), then the other tree *connects*: it steps greedily towards the new node until it reaches
it (a path) or an edge is blocked (Kuffner & LaValle's RRT-Connect).  A single join attempt per
extension, tried first, needed far more than the budget on a 46 m boom, whose slewing half a turn
is ~70 steps of boom motion.  An edge is accepted when every configuration along it, at the same
``check_step`` of boom motion as the final verification (a coarser step misses the thin crossings
two curled booms pass through), keeps the arms from crossing and every obstacle beyond its
clearance.  The numpy layer of :class:`CollisionModel` accepts an edge that keeps
:data:`EDGE_MARGIN` beyond the clearances (more than its grid error) and rejects one that breaks
them; an edge in between is decided by FCL.  Without that band a start or goal configuration within
the margin of an obstacle (a boom parked 0.55 m above the ground with a 0.5 m clearance) could
never grow its tree, and the search failed after its whole budget.  FCL then verifies the path. The
result is shortcut by the caller.  All randomness comes from the generator passed in.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .collision import CollisionModel
from .config import BoomGeometry
from .trajectory import check_samples, joint_levers

#: Extra clearance (m) an edge keeps, so FCL's fine check confirms it.
EDGE_MARGIN = 0.1
#: Largest boom motion (m) of one extension of a tree.
EXTEND_STEP = 4.0
#: :meth:`RRTConnect.edge_free` looks at every this many samples first (0.4 m of boom motion
#: apart at the shipped ``check_step``).
PROBE_EVERY = 8


class RRTConnect:
    """RRT-Connect for one boom in one scene."""

    def __init__(self, boom: BoomGeometry, collision: CollisionModel, check_step: float) -> None:
        self.boom = boom
        self.collision = collision
        self.check_step = check_step
        self.levers = joint_levers(boom)

    def edge_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """True when the straight leg a -> b passes the coarse check.

        Every :data:`PROBE_EVERY`-th sample is looked at first: a crossing or a clearance
        broken there refuses the leg as the whole check would (it looks at those samples too),
        for a fraction of its cost; most legs of a search that fails are refused so.
        """
        samples = check_samples(self.boom, a, b, self.check_step)
        if self._refused_at(samples[::PROBE_EVERY]):
            return False
        if (self.collision.crossing_depth(samples) > 0).any():
            return False
        if not self.collision.has_obstacles:
            return True
        clearances = self.collision.clearances
        distances = self.collision.obstacle_distances(samples, horizon=EDGE_MARGIN)
        if (distances >= clearances + EDGE_MARGIN).all():
            return True
        if (distances < clearances).any():
            return False
        return self.collision.verify(samples).collision_free

    def _refused_at(self, samples: np.ndarray) -> bool:
        """Whether two arms cross at one of ``samples`` or one breaks an obstacle's clearance
        (numpy layer)."""
        if (self.collision.crossing_depth(samples) > 0).any():
            return True
        return self.collision.has_obstacles and bool(
            (self.collision.obstacle_distances(samples, horizon=0.0)
             < self.collision.clearances).any())

    def _steer(self, tree: np.ndarray, target: np.ndarray) -> tuple[int, np.ndarray]:
        """Nearest node of ``tree`` to ``target`` (boom-motion metric) and the step towards it."""
        gaps = np.abs(tree - target) @ self.levers
        nearest = int(np.argmin(gaps))
        fraction = min(1.0, EXTEND_STEP / max(float(gaps[nearest]), 1e-12))
        return nearest, tree[nearest] + fraction * (target - tree[nearest])

    def search(self, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator,
               extensions: int, cancelled: Callable[[], bool] | None = None
               ) -> np.ndarray | None:
        """Waypoints ``(m, n)`` from ``start`` to ``goal`` with free legs, or None after
        ``extensions`` attempts to grow a tree (or as soon as ``cancelled()`` is true)."""
        lower, upper = self.boom.joint_min, self.boom.joint_max
        trees = [[start.copy()], [goal.copy()]]
        parents: list[list[int]] = [[-1], [-1]]
        for k in range(extensions):
            if cancelled is not None and cancelled():
                return None
            grow, other = k % 2, 1 - k % 2
            nodes = np.asarray(trees[grow])
            target = (trees[other][-1] if rng.random() < 0.5 else
                      lower + rng.random(lower.size) * (upper - lower))
            nearest, new = self._steer(nodes, target)
            if not self.edge_free(nodes[nearest], new):
                continue
            trees[grow].append(new)
            parents[grow].append(nearest)
            join = self._connect(trees[other], parents[other], new)
            if join is not None:
                halves = [self._branch(trees[grow], parents[grow], len(trees[grow]) - 1),
                          self._branch(trees[other], parents[other], join)]
                from_start = halves[0] if grow == 0 else halves[1]
                from_goal = halves[1] if grow == 0 else halves[0]
                return np.vstack((from_start[::-1], from_goal))
        return None

    def _connect(self, nodes: list[np.ndarray], parents: list[int],
                 target: np.ndarray) -> int | None:
        """Grow ``nodes`` towards ``target`` step by step; the index of the node that reached
        it (``target`` itself is not added), or None when an edge is blocked first."""
        nearest, _ = self._steer(np.asarray(nodes), target)
        while True:
            node = nodes[nearest]
            gap = float(np.abs(target - node) @ self.levers)
            reaches = gap <= EXTEND_STEP
            step = target if reaches else node + (EXTEND_STEP / gap) * (target - node)
            if not self.edge_free(node, step):
                return None
            if reaches:
                return nearest
            nodes.append(step)
            parents.append(nearest)
            nearest = len(nodes) - 1

    @staticmethod
    def _branch(nodes: list[np.ndarray], parents: list[int], index: int) -> np.ndarray:
        """Nodes from ``index`` back to the tree's root."""
        branch = []
        while index >= 0:
            branch.append(nodes[index])
            index = parents[index]
        return np.vstack(branch)
