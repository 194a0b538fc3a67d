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

"""A way out, in steps of a degree, of a configuration the lattice finds held by its own arms.

The lattice (:mod:`.lattice`) joins a configuration to the corners of its 10 deg cell by straight
legs.  From some configurations every such leg crosses two arms, although a move of a degree or
two would not: an arm folded flat onto its neighbour with the next arm passing a few centimetres
over a joint (legal only by the stack's layer tolerance, :mod:`.collision`), or a boom curled a
hand's breadth above the ground.  :meth:`.LatticePath.held_by_its_arms` then calls the start
walled in at the lattice's resolution.  Measured on the fresh draws of ``bench/scenes_bench.py``:
of the three such starts, a 2 deg move of arm 4's joint freed one (arm 3 folded 1 deg onto arm 2,
arm 4 7 cm over the joint of arms 1 and 2) and a 1 deg move of arm 2's joint another (arm 5 curled
under the pivot 0.2 m above the ground); from there each goal was planned in 0.1-0.2 s.

:func:`fine_escape` is a best-first search over steps of one arm joint by ``step`` (the slew is
left alone: nothing a crossing depends on turns with it), on legs the caller's ``passable``
admits (the path rule's crossings, the joint limits, the obstacles' clearances), ordered first by
how deep the configuration's arms still cross beyond the stack's parallel layers
(``leaning``: 0 once no shallow crossing across a fold is needed any more), then by when it
was found.  A configuration that leans on nothing is asked whether the lattice leaves from it
(``leaves``, the costly test).  Everything is bounded: the search stops after ``expansions``
configurations or when ``leaves`` was asked ``exits`` times, and its answer is a chain of
configurations one step apart or None.
"""

from __future__ import annotations

import heapq
from typing import Callable

import numpy as np

from .errors import PlanCancelled

#: Legs ``origin (n,) -> reached (K, n)``: whether each may be taken, ``(K,)`` bool.
Passable = Callable[[np.ndarray, np.ndarray], np.ndarray]


def fine_escape(start: np.ndarray, step: float, expansions: int, exits: int,
                passable: Passable, leaning: Callable[[np.ndarray], np.ndarray],
                leaves: Callable[[np.ndarray], bool],
                cancelled: Callable[[], bool] = lambda: False) -> np.ndarray | None:
    """The configurations ``(k, n)`` from ``start`` to the first one found that ``leaves``, each
    one arm joint ``step`` (rad) from the one before and reached on a leg ``passable`` admits;
    None when none is found within ``expansions`` configurations expanded or ``exits`` calls of
    ``leaves``.  ``leaning(q (K, n)) -> (K,)``: how deep arms cross beyond the stack's parallel
    layers (:meth:`.CollisionModel.crossing_depth` without the layer tolerance); only where it is
    0 is ``leaves`` asked.  Raises :class:`.PlanCancelled` as soon as ``cancelled()`` is true
    (polled once per configuration expanded).
    """
    start = np.asarray(start, dtype=float)
    n_arm_joints = start.size - 1
    moves = np.vstack((np.eye(n_arm_joints, dtype=np.int64),
                       -np.eye(n_arm_joints, dtype=np.int64)))
    origin = (0,) * n_arm_joints
    parents: dict[tuple[int, ...], tuple[int, ...] | None] = {origin: None}
    found = 0                                   # the tie-break: first found, first expanded
    frontier = [(float(leaning(start[None, :])[0]), found, origin)]
    asked = 0
    for _ in range(expansions):
        if not frontier:
            return None
        if cancelled():
            raise PlanCancelled
        lean, _, offsets = heapq.heappop(frontier)
        q = _at(start, offsets, step)
        if lean <= 0.0:
            if asked == exits:
                return None
            asked += 1
            if leaves(q):
                return _chain(start, step, offsets, parents)
        neighbours = np.asarray(offsets, dtype=np.int64) + moves
        fresh = np.array([tuple(row) not in parents for row in neighbours.tolist()])
        neighbours = neighbours[fresh]
        if not neighbours.size:
            continue
        reached = np.repeat(start[None, :], len(neighbours), axis=0)
        reached[:, 1:] += neighbours * step
        admitted = passable(q, reached)
        if not admitted.any():
            continue
        for row, lean_there in zip(neighbours[admitted].tolist(),
                                   leaning(reached[admitted]).tolist()):
            key = tuple(row)
            parents[key] = offsets
            found += 1
            heapq.heappush(frontier, (float(lean_there), found, key))
    return None


def _at(start: np.ndarray, offsets: tuple[int, ...], step: float) -> np.ndarray:
    q = start.copy()
    q[1:] += np.asarray(offsets, dtype=float) * step
    return q


def _chain(start: np.ndarray, step: float, offsets: tuple[int, ...],
           parents: dict[tuple[int, ...], tuple[int, ...] | None]) -> np.ndarray:
    keys: list[tuple[int, ...]] = []
    key: tuple[int, ...] | None = offsets
    while key is not None:
        keys.append(key)
        key = parents[key]
    return np.vstack([_at(start, k, step) for k in reversed(keys)])
