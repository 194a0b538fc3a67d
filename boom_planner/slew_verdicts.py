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

"""Which lattice nodes keep every obstacle's clearance at one slew, found arm by arm.

Arm k of a lattice node lies where the node's first k arm joints put it (Eq. 1-3: each arm's
elevation is the sum of the joint angles up to its own), so every node sharing those joints
shares that arm's clearances, and a node is clear when each of its arms is.  A lattice search
asks about a node's neighbours, most of them one step of one joint away, and a step of the last
joint moves the last arm alone.  :class:`SlewVerdicts` keeps, for each arm but the last, the
verdict of every joint prefix asked about, and measures an arm only where its prefix is new.
Measured on a random line scene's second-pass search (100 000 nodes, ~125 a call): the
classification 638 -> 425 ms, the same verdicts; interleaved over random seed 9's 400 plans,
the 12 over 0.3 s 7 % faster in all, no path differs (``bench/TUNING.md``).  What is left is
mostly each call's fixed cost (~150 us of numpy calls, whatever the rows).
"""

from __future__ import annotations

import numpy as np

from .collision import CollisionModel
from .kinematics import joint_points
from .lattice import PlanarLattice, run_starts, sorted_unique

#: A verdict not yet found, clear, not clear (int8 arrays over nodes and joint prefixes).
UNKNOWN, CLEAR, BLOCKED = 0, 1, -1


class SlewVerdicts:
    """The lattice nodes' verdicts against the scene's obstacles at one slew, kept as found."""

    def __init__(self, lattice: PlanarLattice, collision: CollisionModel, slew: float) -> None:
        self.lattice = lattice
        self.collision = collision
        self.slew = slew
        strides = lattice.strides
        # A node's prefix of its first a + 1 joints, arm a's (row-major: node // stride).
        self._strides = strides[:-1]
        self._prefixes = [np.zeros(int(np.prod(lattice.shape[:a + 1])), dtype=np.int8)
                          for a in range(len(strides) - 1)]
        self._nodes = np.zeros(lattice.size, dtype=np.int8)

    def clear(self, nodes: np.ndarray) -> np.ndarray:
        """Whether each of ``nodes`` keeps every obstacle's clearance at this slew: the kept
        verdicts, those not yet known found now in one numpy call (:meth:`_classify`)."""
        unknown = nodes[self._nodes[nodes] == UNKNOWN]
        if unknown.size:
            self._classify(sorted_unique(unknown))
        return self._nodes[nodes] == CLEAR

    def known(self) -> int:
        """How many nodes' verdicts are found so far."""
        return int(np.count_nonzero(self._nodes))

    def _classify(self, nodes: np.ndarray) -> None:
        """Find the verdicts of ``nodes`` (distinct, ascending): the last arm's of every node
        not already refused by a known prefix, each other arm's once per new prefix, in one
        :meth:`.CollisionModel.segment_distances` call.  Exactly the node verdicts of the
        whole boom's distances (:meth:`.CollisionModel.obstacle_distances` at horizon 0): the
        same segment ends (a cumulative sum's first terms do not depend on the later ones)
        and the same distance per segment."""
        prefixes = [nodes // stride for stride in self._strides]
        known = [level[prefix] for level, prefix in zip(self._prefixes, prefixes)]
        open_ = np.ones(nodes.size, dtype=bool)
        for verdict in known:
            open_ &= verdict != BLOCKED
        rows = np.flatnonzero(open_)
        self._nodes[nodes[~open_]] = BLOCKED
        if not rows.size:
            return
        points = joint_points(self.collision.boom,
                              self.lattice.configurations(nodes[rows], self.slew))
        arm_rows, arms, new = [], [], []
        for arm, (prefix, verdict) in enumerate(zip(prefixes, known)):
            asked = np.flatnonzero(verdict[rows] == UNKNOWN)     # (ascending prefixes)
            asked = asked[run_starts(prefix[rows[asked]])]
            arm_rows.append(asked)
            arms.append(np.full(asked.size, arm))
            new.append(prefix[rows[asked]])
        last = len(self._prefixes)
        arm_rows.append(np.arange(rows.size))
        arms.append(np.full(rows.size, last))
        arm_rows, arms = np.concatenate(arm_rows), np.concatenate(arms)
        distances = self.collision.segment_distances(points[arm_rows, arms],
                                                     points[arm_rows, arms + 1], horizon=0.0)
        ok = np.where((distances >= self.collision.clearances).all(axis=1), CLEAR, BLOCKED)
        at = 0
        for level, values in zip(self._prefixes, new):
            level[values] = ok[at:at + values.size]
            at += values.size
        clear = ok[at:] == CLEAR
        for level, prefix in zip(self._prefixes, prefixes):
            clear &= level[prefix[rows]] == CLEAR
        self._nodes[nodes[rows]] = np.where(clear, CLEAR, BLOCKED)
