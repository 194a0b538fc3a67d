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

"""A lattice of the arm joints: the untangling motions out of curled, wound-in poses.

Some configurations are wound round the boom's own base: arm 2 folded back under arm 1, arm 3
passing under the pivot, the outer arms round the far side and back over arm 1.  Getting out of
one is a long sequence of small coordinated moves between arm crossings and the ground, through
passages so narrow that RRT-Connect (:mod:`.rrt_connect`) with 20 000 extensions (34 s) found no
path from such a start to the stretched boom, while a breadth-first search on a 10 deg lattice
of the arm joints found one of 53 moves that FCL verified.  In the obstacle scenes of ``bench/``,
18 of the 19 failed goals had a start or goal configuration from which RRT-Connect (2 000
extensions) did not reach the stretched boom; with the lattice, 149 of 150 goals are planned.

The lattice covers the arm joints (arm 1's elevation and the interior angles; the slew is left out)
at :attr:`.LatticeBudget.step_deg`.  A node is free when it meets the two constraints that do not
depend on the slew: no two arms cross (the path rule of :mod:`.collision`) and every arm keeps its
clearance above the ground, with :attr:`.LatticeBudget.margin` to spare.  Neighbours differ by one
step of one joint.  The lattice's edges are not checked (one step of an inner joint sweeps the
outer arms metres and can pass a thin crossing) and obstacles that depend on the slew are not in
it, so the caller checks every leg of a chain, and the search goes round the node a blocked leg led
to (:meth:`PlanarLattice.search`).  The search is A* on the lattice's own step distances to the hub
(one breadth-first pass, kept), expanding its first nodes one at a time in plain Python and the
rest in numpy batches that grow with the search.  On the
scenes' wound-in goals a plan's two queries took 0.3-1.5 s as plain breadth-first waves, 60-900 ms
as A* one node at a time with each leg verified by FCL, and take 20-130 ms so, with the legs
screened in one batch per chain (the two-box goal walled in by both boxes: 1.4 -> 0.35 s).

The *hub* is the boom stretched and raised (:attr:`.LatticeBudget.hub_elevation_deg`): from there
it slews above what the scene holds near the truck and unfolds into most goals.  Built once per
boom and ground (:meth:`.LatticeStore.get`, ~0.3 s and 2 MB for a five-arm boom, with 8 MB of
distances to the hub, 19 MB of the steps to free neighbours and 17 MB for a search's steps,
parents and marks; each arm more multiplies all by ~20) and kept by the store
(:mod:`.lattice_cache`, in memory and on disk) for later plans.  Where the hub is out of reach
for the obstacles, a search may go to another node (a goal pose's arms:
:meth:`.LatticePath._met_in_plane`); its distances are computed then and the last few kept.
"""

from __future__ import annotations

import heapq
import math
import threading
from typing import Callable, Sequence

import numpy as np

from .budget import LatticeBudget
from .collision import CROSSING_TOLERANCE, STACK_LAYER_DEPTH, CollisionModel
from .config import BoomGeometry, CollisionSettings
from .scene import Scene

#: More than any node's step distance (the keys of :meth:`PlanarLattice._guided`'s groups).
KEY_SPAN = 1 << 20
#: Legs of one family (:meth:`PlanarLattice.search`'s ``held_by``) blocked before the search
#: leaves out the whole family.  At 3 a random seed-23 plan under a 380 kV line failed after
#: 2.5 s (at 2 planned in 0.7 s) and seed 24's creeping plans took up to 1.8 s (0.8 s): see
#: ``bench/TUNING.md``.
FAMILY_BLOCKED_LEGS = 2
#: Steps of a node no search has reached.
UNREACHED = np.iinfo(np.int32).max


class PlanarLattice:
    """Free nodes of the arm-joint lattice and fewest-step chains between them."""

    def __init__(self, axes: list[np.ndarray], free: np.ndarray,
                 budget: LatticeBudget = LatticeBudget(),
                 distances: dict[int, np.ndarray] | None = None) -> None:
        self.axes = axes
        self.budget = budget
        self.shape = tuple(len(a) for a in axes)
        self.strides = np.array([int(np.prod(self.shape[d + 1:])) for d in range(len(axes))])
        self._offsets = np.concatenate((self.strides, -self.strides))   # one step up, down
        self.free = free
        # Steps to a target from every node (:meth:`distances_to`), given when already known:
        # the hub's and those given kept, of the others the last :attr:`.LatticeBudget.
        # kept_maps`.
        self._distances: dict[int, np.ndarray] = dict(distances or {})
        self._kept = set(self._distances)
        self._maps_lock = threading.Lock()
        # Steps and parents of a search, UNREACHED again after each (allocating them took
        # ~4 ms a search); one search at a time.
        self._steps = np.full(free.size, UNREACHED, dtype=np.int32)
        self._parent = np.zeros(free.size, dtype=np.int32)
        self._closed = np.zeros(free.size, dtype=bool)
        self._scratch_lock = threading.Lock()
        self._movable: np.ndarray | None = None     # (:meth:`movable`, made on first use)
        hub = np.full(len(axes) + 1, math.pi)
        hub[1] = math.radians(budget.hub_elevation_deg)
        self.hub = self.nearest(hub)
        self._kept.add(self.hub)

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
               first_blocked: Callable[[list[tuple[int, int]]], int | None] | None = None,
               repairs: int | None = None,
               cancelled: Callable[[], bool] | None = None,
               held_by: Callable[[tuple[int, int]], Sequence[int] | None] | None = None
               ) -> np.ndarray | None:
        """A chain of free nodes from one of ``sources`` to ``target`` (both ends included),
        not through ``avoid`` and only through nodes ``admissible(nodes)`` (a mask: the caller's
        obstacles at its slew) accepts, of the fewest steps unless a leg was blocked; None when
        there is none.  ``admissible`` is asked about each node once per call.

        ``first_blocked(legs)``, when given, checks a chain's legs (the lattice's own edges are not
        checked, see the module docstring): it gets the legs ``(a, b)`` not yet found clear, in
        chain order (in one call, so that it can screen them as one batch), and says which is the
        first that is not clear (None: all are).  A chain with a blocked leg ``(a, b)`` keeps its
        part up to ``a`` and is searched on from ``a`` without ``b`` (from all ``sources`` again
        when nothing is found from ``a``); when a second leg out of ``a`` is blocked, ``a`` is left
        out too and the search goes on from the node before it.  After ``repairs`` (default
        :attr:`.LatticeBudget.repairs`) such repairs, as many more from all ``sources`` without
        every node left out so far.  ``cancelled()`` is polled between expansions (None then).
        A repaired chain's check gets only the legs not already found
        clear.  On the power-line goals nearly all blocked legs were arm crossings mid-step;
        searching each repair from the sources took ~14 ms, as long as the first search.  Walled in
        by two boxes, the repairs from ``a`` crept along the side of one, one step each, and only
        searches from the sources got out.

        ``held_by(leg)``, when given, names the lattice joints a blocked leg's verdict depends on
        alone (None: on every joint, and the slew): for two arms crossing, the interior angles
        between them, which the leg's other joints, arm 1's elevation among them, only move
        as a whole.  The same step of the same joint from any node with those joints' indices
        is then blocked too (a *family* of legs): once :data:`FAMILY_BLOCKED_LEGS` legs of one
        family were blocked, the search leaves out every step of the family at once
        (:meth:`alike`, :class:`RefusedSteps`), besides the one node each repair leaves out.
        Found under 380 kV lines (random seeds 16 and 24): a meeting's repairs crept through
        one family, arm 3 opening its first step off arm 2 with arm 2 folded onto arm 1, at
        ~200 postures of arm 1 and arm 5; every search ran all its 49 rounds (1.0-1.4 s) and
        ended with nothing.  A family blocked once is left as before (a node a repair), so
        that a chain that needed one repair there is the same.
        """
        repairs = self.budget.repairs if repairs is None else repairs
        sources = np.asarray(sources, dtype=np.int64)
        sources = sorted_unique(sources[self.free[sources] & (
            self.distances_to(target)[sources] >= 0)])
        verdict = np.zeros(self.size, dtype=np.int8)    # admissible 1, refused or avoided -1
        verdict[np.array(sorted(avoid), dtype=np.int64)] = -1
        if not sources.size or verdict[target] < 0 or (
                admissible is not None and not admissible(np.array([target]))[0]):
            return None         # (an inadmissible target would be found so only after all)
        proven: set[tuple[int, int]] = set()     # legs found clear
        kept: list[int] = []                     # the chain up to the blocked leg
        stuck: set[int] = set()                  # nodes a blocked leg started from
        families: dict[tuple[int, tuple[int, ...], tuple[int, ...]], int] = {}  # legs blocked
        refused = RefusedSteps()                 # the steps of families blocked often enough
        for repair in range(2 * repairs + 1):
            found = None
            if kept:
                found = self._guided(np.array(kept[-1:]), target, verdict, admissible,
                                     cancelled, refused)
            if found is None:
                kept, found = [], self._guided(sources, target, verdict, admissible, cancelled,
                                               refused)
            if found is None:
                return None
            chain = _without_loops(kept[:-1] + found.tolist())
            if first_blocked is None:
                return chain
            legs = list(zip(chain[:-1].tolist(), chain[1:].tolist()))
            todo = [k for k, leg in enumerate(legs) if leg not in proven]
            hit = first_blocked([legs[k] for k in todo]) if todo else None
            proven.update(legs[k] for k in todo[:len(todo) if hit is None else hit])
            if hit is None:
                return chain
            k = todo[hit]
            at, blocked = legs[k]
            if blocked == target:
                return None
            verdict[blocked] = -1
            joints = None if held_by is None else held_by(legs[k])
            if joints is not None:
                index = self.indices(at)
                family = (blocked - at, tuple(joints), tuple(int(index[d]) for d in joints))
                families[family] = families.get(family, 0) + 1
                if families[family] == FAMILY_BLOCKED_LEGS:
                    refused.add(blocked - at, self.alike(at, joints))
            kept = chain[:k + 1].tolist() if repair < repairs else []
            if at in stuck:               # a second leg out of it blocked: back off from it
                verdict[at] = -1
                kept = kept[:-1]
            stuck.add(at)
        return None

    def _guided(self, sources: np.ndarray, target: int, verdict: np.ndarray,
                admissible: Callable[[np.ndarray], np.ndarray] | None,
                cancelled: Callable[[], bool] | None = None,
                refused: RefusedSteps | None = None) -> np.ndarray | None:
        """A* from ``sources`` to ``target`` over nodes whose ``verdict`` is not -1 (0: ask
        ``admissible``, the answer kept in ``verdict``) and steps not ``refused``, node by node
        at first (:meth:`_expand_singly`), then in batches of nodes.

        The heuristic is the lattice's own step distance to ``target`` (:meth:`distances_to`: exact
        where nothing is refused, never too long where something is; consistent, so a node's steps
        are fewest when it is expanded and the first chain that reaches ``target`` is a fewest-step
        one).  Open nodes are grouped by (steps + distance, distance); of the least steps +
        distance, those nearest the target are expanded first, so an unobstructed search dives
        straight at it, one more node at a time for every :attr:`.LatticeBudget.batch_growth`
        expanded so far: an unobstructed chain costs about its own length in expansions, and where
        obstacles wall off much of the lattice (thousands of expansions) the expansions go in numpy
        batches, as breadth-first waves would (one node at a time, a walled-in search took 0.4 s of
        the 0.55 s its ``admissible`` calls cost, 0.35 ms each). ``admissible`` is asked about the
        nodes to expand, not about every node reached (each expansion reaches up to ten): the seven
        slowest scene goals' queries, 0.82 -> 0.70 s.  That is A* at :attr:`.LatticeBudget.greed`
        1; above it the distance weighs ``greed`` times (steps + greed x distance), which expands
        far fewer nodes where the scene's obstacles make the distance an underestimate and may
        return a chain a few steps longer than the fewest.

        Each node is expanded once (weighted A* without reopening: a node reached later by
        fewer steps keeps the chain it was expanded with), and once :attr:`.LatticeBudget.
        wide_after` nodes were expanded a batch takes the open nodes up to :attr:`.LatticeBudget.
        wide_window` beyond the least key too.  A wide search's least key holds ~3 nodes and
        reopened nodes were expanded again and again: a random line start's second pass that
        stopped at its node limit, 100 344 nodes, took 7 471 rounds and 191 056 expansions, now
        854 and 68 910 (1.00 -> 0.51 s; three such searches 0.51-0.77 of their time,
        ``bench/TUNING.md``).  The same nodes are reached, so a search exhausts as before; past
        ``wide_after`` even a greed-1 search's chain may be a step or two longer than the fewest.
        """
        distance = self.distances_to(target)
        sources = sources[verdict[sources] >= 0]
        verdict[sources] = 1                # (the caller's: it checks the legs to them)
        if (sources == target).any():
            return np.array([target], dtype=np.int64)
        with self._scratch_lock:
            steps, parent, closed = self._steps, self._parent, self._closed
            touched = [sources]
            steps[sources] = 0
            groups: dict[tuple[int, int], list[np.ndarray]] = {}
            heap: list[tuple[int, int]] = []

            greed = self.budget.greed

            def push(nodes: np.ndarray) -> None:
                h = distance[nodes].astype(np.int64)
                keys = (steps[nodes] + greed * h) * KEY_SPAN + h
                codes = _distinct(keys)
                for code in codes:
                    key = divmod(code, KEY_SPAN)
                    if key not in groups:
                        groups[key] = []
                        heapq.heappush(heap, key)
                    groups[key].append(nodes if len(codes) == 1 else nodes[keys == code])

            try:
                chain, expanded, frontier = self._expand_singly(
                    sources, target, distance, verdict, admissible, cancelled, touched, refused)
                if chain is not None or frontier is None:
                    return chain
                push(frontier)
                while heap:
                    if cancelled is not None and cancelled():
                        return None
                    upto = heap[0][0]                # the largest key this round takes
                    if expanded >= self.budget.wide_after:
                        upto += self.budget.wide_window
                    batch = 1 + expanded // self.budget.batch_growth
                    parts: list[np.ndarray] = []
                    while heap and heap[0][0] <= upto and sum(map(len, parts)) < batch:
                        key = heapq.heappop(heap)
                        nodes = _joined(groups.pop(key))
                        parts.append(nodes[steps[nodes] == key[0] - greed * key[1]])  # (fresh)
                    nodes = _joined(parts)
                    if nodes.size > batch:            # the rest of the last group waits
                        groups[key] = [nodes[batch:]]
                        heapq.heappush(heap, key)
                        nodes = nodes[:batch]
                    nodes = nodes[~closed[nodes]]
                    if admissible is not None:      # asked about when expanded, not reached
                        unknown = nodes[verdict[nodes] == 0]
                        if unknown.size:
                            verdict[unknown] = np.where(admissible(unknown), 1, -1)
                        nodes = nodes[verdict[nodes] > 0]
                    closed[nodes] = True
                    expanded += nodes.size
                    reached, origin = self._step(nodes)
                    if refused:
                        passable = refused.passable(origin, reached)
                        reached, origin = reached[passable], origin[passable]
                    depth = steps[origin] + 1
                    new = (distance[reached] >= 0) & (verdict[reached] >= 0) & (
                        steps[reached] > depth) & ~closed[reached]
                    order = np.lexsort((depth[new], reached[new]))   # fewest steps first
                    reached, origin, depth = (reached[new][order], origin[new][order],
                                              depth[new][order])
                    first = run_starts(reached)                  # each node's fewest steps
                    reached, origin, depth = reached[first], origin[first], depth[first]
                    steps[reached] = depth
                    parent[reached] = origin
                    touched.append(reached)
                    if steps[target] != UNREACHED:
                        return _traced(target, steps, parent)
                    if reached.size:
                        push(reached)
                return None
            finally:
                touched = np.concatenate(touched)
                steps[touched] = UNREACHED
                closed[touched] = False

    def _expand_singly(self, sources: np.ndarray, target: int, distance: np.ndarray,
                       verdict: np.ndarray,
                       admissible: Callable[[np.ndarray], np.ndarray] | None,
                       cancelled: Callable[[], bool] | None, touched: list[np.ndarray],
                       refused: RefusedSteps | None = None
                       ) -> tuple[np.ndarray | None, int, np.ndarray | None]:
        """:meth:`_guided`'s first :attr:`.LatticeBudget.single_expansions` expansions, one node
        at a time in plain Python (the scratch arrays through memoryviews), fewer when more than
        :attr:`.LatticeBudget.single_detour` of them brought the search no nearer the target (a
        wide search, which numpy batches serve better): the chain when one is found then, else
        the expansions made and the open nodes to go on from in numpy batches (None: nothing
        left open, or ``cancelled``).

        The same search (keys steps + greed x distance, then distance, first in first out;
        ``admissible`` asked about a node when it is expanded), ~15 us an expansion where a
        numpy round costs ~0.5 ms and takes one node at first: most searches are a dive of a
        chain's length, and a chain repaired round a blocked leg is searched again from where
        the leg began, a dozen or two times a search past a power line (12-20 ms each there).
        The nodes reached go to ``touched``.
        """
        greed = self.budget.greed
        steps, parent = memoryview(self._steps), memoryview(self._parent)
        closed = memoryview(self._closed)
        free, known, ruled = memoryview(self.free), memoryview(distance), memoryview(verdict)
        axes = [(int(stride), size - 1) for stride, size in zip(self.strides, self.shape)]
        heap = [(greed * known[node], known[node], order, node)
                for order, node in enumerate(sources.tolist())]
        heapq.heapify(heap)
        counter, expanded, reached = len(heap), 0, []
        nearest = start = min((entry[1] for entry in heap), default=0)
        try:
            while heap:
                if (expanded >= self.budget.single_expansions
                        or expanded - (start - nearest) > self.budget.single_detour):
                    open_ = [entry[3] for entry in heap if not closed[entry[3]]]
                    return None, expanded, sorted_unique(np.array(open_, dtype=np.int64))
                if cancelled is not None and cancelled():
                    return None, expanded, None
                key, h, _, node = heapq.heappop(heap)
                if closed[node] or steps[node] + greed * h != key:
                    continue                                # (reached again by fewer steps)
                if ruled[node] == 0 and admissible is not None:   # with open nodes up next
                    asked = sorted_unique(np.array(
                        [node] + [entry[3] for entry in heap[:SINGLE_ASKED]
                                  if ruled[entry[3]] == 0], dtype=np.int64))
                    verdict[asked] = np.where(admissible(asked), 1, -1)
                if ruled[node] < 0:
                    continue
                closed[node] = True
                expanded += 1
                nearest = min(nearest, h)
                depth = steps[node] + 1
                for near in self._moves_of(node, axes):
                    if (free[near] and known[near] >= 0 and ruled[near] >= 0
                            and not closed[near] and steps[near] > depth
                            and not (refused and refused.holds(node, near))):
                        steps[near] = depth
                        parent[near] = node
                        reached.append(near)
                        if near == target:
                            return _traced(target, steps, parent), expanded, None
                        heapq.heappush(heap, (depth + greed * known[near], known[near],
                                              counter, near))
                        counter += 1
            return None, expanded, None
        finally:
            touched.append(np.array(reached, dtype=np.int64))

    @staticmethod
    def _moves_of(node: int, axes: list[tuple[int, int]]) -> list[int]:
        """The nodes one step of one joint from ``node`` (free or not), in :meth:`_moves`' order:
        up a step of each joint, then down; ``axes`` holds each joint's stride and last
        index."""
        return ([node + stride for stride, last in axes if node // stride % (last + 1) < last]
                + [node - stride for stride, last in axes if node // stride % (last + 1)])

    def indices(self, nodes: np.ndarray | int) -> np.ndarray:
        """Each node's index along every lattice axis, ``(..., joints)``."""
        return (np.asarray(nodes)[..., None] // self.strides) % self.shape

    def alike(self, node: int, joints: Sequence[int]) -> np.ndarray:
        """The nodes (free or not) whose indices at ``joints`` (lattice axes) are ``node``'s,
        with every other joint at any of its values, ascending."""
        index = self.indices(node)
        nodes = np.zeros(1, dtype=np.int64)
        for d, (stride, size) in enumerate(zip(self.strides, self.shape)):
            values = np.array([index[d]]) if d in joints else np.arange(size)
            nodes = (nodes[:, None] + values * stride).ravel()
        return nodes

    def descent(self, sources: np.ndarray, target: int) -> np.ndarray | None:
        """A fewest-step chain over free nodes from the one of ``sources`` nearest ``target``
        to it (both ends included), each step to the first neighbour one step nearer
        (:meth:`distances_to`); None when no source is connected to ``target``.  No obstacle,
        no leg checked: a search's likely course (~1 ms where :meth:`search` takes several)."""
        distance = self.distances_to(target)
        sources = np.asarray(sources, dtype=np.int64)
        sources = sources[self.free[sources] & (distance[sources] >= 0)]
        if not sources.size:
            return None
        chain = [int(sources[np.argmin(distance[sources])])]
        while chain[-1] != target:
            reached = self._moves(np.array(chain[-1:]))[0]
            chain.append(int(reached[np.argmax(distance[reached] == distance[chain[-1]] - 1)]))
        return np.array(chain, dtype=np.int64)

    def region(self, sources: np.ndarray, target: int,
               passable: Callable[[np.ndarray, np.ndarray], np.ndarray],
               limit: int) -> int | None:
        """How many free nodes are reachable from ``sources`` by steps ``passable(origins,
        nodes)`` lets through (a mask over the step pairs; each step checked, not each node),
        breadth-first, when that region is closed without ``target``; None when it holds
        ``target``, or is still open past ``limit`` nodes (a wave that closes it may carry the
        count past ``limit``: the region is closed all the same)."""
        flood = self._flood(sources, target, passable, limit)
        return None if flood is None else flood[1]

    def closed_region(self, sources: np.ndarray, target: int,
                      passable: Callable[[np.ndarray, np.ndarray], np.ndarray],
                      limit: int, cancelled: Callable[[], bool] | None = None
                      ) -> np.ndarray | None:
        """The nodes of the region :meth:`region` counts (ascending), when it is closed without
        ``target``; None where :meth:`region` gives None, or when ``cancelled()`` stopped the
        pass (asked once a wave)."""
        flood = self._flood(sources, target, passable, limit, cancelled)
        return None if flood is None else np.flatnonzero(flood[0])

    def _flood(self, sources: np.ndarray, target: int,
               passable: Callable[[np.ndarray, np.ndarray], np.ndarray],
               limit: int, cancelled: Callable[[], bool] | None = None
               ) -> tuple[np.ndarray, int] | None:
        """:meth:`region`'s breadth-first pass: the mask of the closed region's nodes and
        their count, or None."""
        seen = np.zeros(self.size, dtype=bool)
        sources = np.asarray(sources, dtype=np.int64)
        frontier = sorted_unique(sources[self.free[sources]])
        seen[frontier] = True
        count = frontier.size
        while frontier.size:
            if seen[target] or count > limit or (cancelled is not None and cancelled()):
                return None
            reached, origin = self._step(frontier)
            fresh = ~seen[reached]
            reached, origin = reached[fresh], origin[fresh]
            frontier = (sorted_unique(reached[passable(origin, reached)]) if reached.size
                        else reached)
            seen[frontier] = True
            count += frontier.size
        return None if seen[target] else (seen, count)

    def neighbours(self, nodes: np.ndarray) -> np.ndarray:
        """The free nodes one step of one joint from ``nodes``, each once, in node order."""
        return sorted_unique(self._moves(np.asarray(nodes, dtype=np.int64))[0])

    def _step(self, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The free nodes one step of one joint from ``nodes``, and the node each came from."""
        reached, rows = self._moves(nodes)
        return reached, nodes[rows]

    def _moves(self, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The free nodes one step of one joint from ``nodes`` (each node's in turn) and the
        index into ``nodes`` of the node each came from."""
        rows, moves = np.nonzero(self.movable()[nodes])     # (row-major: each node's in turn)
        return nodes[rows] + self._offsets[moves], rows

    def movable(self) -> np.ndarray:
        """Which steps lead from each node to a free node, ``(size, 2 x joints)`` (a step up
        each joint, then down, the order of ``_offsets``), made on first use from :attr:`free`
        (fixed from then on) by shifted views of the lattice, ~20 ms and 19 MB on the five-arm
        boom.  Read where the search used to compute each node's joint indices (five integer
        divisions and remainders a node) and the free ones among its neighbours: a step of
        a thousand nodes 207 -> 96 us, a search's first single node 10.5 -> 3.8 us."""
        if self._movable is None:       # (two threads may both make it: the same table)
            joints = len(self.shape)
            free = self.free.reshape(self.shape)
            table = np.zeros(self.shape + (2 * joints,), dtype=bool)
            for d in range(joints):
                below, above = [slice(None)] * joints, [slice(None)] * joints
                below[d], above[d] = slice(0, -1), slice(1, None)
                table[tuple(below) + (d,)] = free[tuple(above)]
                table[tuple(above) + (joints + d,)] = free[tuple(below)]
            self._movable = table.reshape(self.size, 2 * joints)
        return self._movable

    def keep(self, target: int) -> None:
        """Keep ``target``'s distances for good once computed, as the hub's
        (:meth:`distances_to`)."""
        with self._maps_lock:
            self._kept.add(target)

    def forget_maps(self) -> None:
        """Drop the distances to targets not kept for good (the meetings'): a benchmark times
        each plan from the same state, not with the maps its last run built."""
        with self._maps_lock:
            for target in [node for node in self._distances if node not in self._kept]:
                del self._distances[target]

    def distances_to(self, target: int) -> np.ndarray:
        """Steps from every free node to ``target`` over free nodes (-1: not connected),
        computed on first use (one breadth-first pass, ~0.15 s) and kept: for good the hub's
        (and those given), of other targets the last :attr:`.LatticeBudget.kept_maps`."""
        with self._maps_lock:       # (planners sharing a lattice may ask from two threads)
            if target in self._kept and target in self._distances:
                return self._distances[target]
            distances = self._distances.pop(target, None)   # (re-inserted: asked for last)
            if distances is None:
                distances = self.waves(np.array([target], dtype=np.int64), self.free)
                others = [node for node in self._distances if node not in self._kept]
                for node in others[:max(len(others) + 1 - self.budget.kept_maps, 0)]:
                    del self._distances[node]
            self._distances[target] = distances
            return distances

    def waves(self, sources: np.ndarray, usable: np.ndarray) -> np.ndarray:
        """Breadth-first steps from ``sources`` to every ``usable`` node (-1: not reached), one
        numpy wave per step.  A wave's nodes are made distinct by marks, not sorted: its depths
        do not depend on their order (the hub's map on the five-arm boom, 104 -> 66-86 ms with
        :meth:`movable`).  Each wave steps its frontier one direction at a time, through a
        column of :meth:`movable` (a strided view): one compress a direction instead of one
        ``np.nonzero`` over the frontier's rows, whose two index arrays took half a wave
        (maps to random targets 63-74 -> 33-39 ms, the same depths)."""
        depth = np.full(self.size, -1, dtype=np.int32)
        mark = np.zeros(self.size, dtype=np.int32)
        open_ = usable.copy()                   # (usable and not reached yet)
        movable = self.movable()
        steps = [(movable[:, d], offset) for d, offset in enumerate(self._offsets)]
        frontier = sorted_unique(sources)
        depth[frontier] = 0
        open_[frontier] = False
        step = 0
        while frontier.size:
            step += 1
            reached = np.concatenate([frontier[can[frontier]] + offset for can, offset in steps])
            reached = reached[open_[reached]]
            order = np.arange(reached.size, dtype=np.int32)
            mark[reached] = order                   # (the last of a node's copies kept)
            frontier = reached[mark[reached] == order]
            depth[frontier] = step
            open_[frontier] = False
        return depth


class RefusedSteps:
    """Lattice steps a search leaves out, by their offset (the step of one joint, up or down)
    and the nodes they start from: the families of blocked legs of :meth:`PlanarLattice.search`.
    """

    def __init__(self) -> None:
        self._origins: dict[int, np.ndarray] = {}       # (ascending)
        self._lookup: dict[int, set[int]] = {}

    def __bool__(self) -> bool:
        return bool(self._origins)

    def add(self, offset: int, origins: np.ndarray) -> None:
        """Leave out the steps by ``offset`` from each of ``origins``."""
        known = self._origins.get(offset, np.zeros(0, dtype=np.int64))
        self._origins[offset] = sorted_unique(np.concatenate((known, origins)))
        self._lookup[offset] = set(self._origins[offset].tolist())

    def holds(self, origin: int, reached: int) -> bool:
        """Whether the step ``origin -> reached`` is left out."""
        return origin in self._lookup.get(reached - origin, ())

    def passable(self, origins: np.ndarray, reached: np.ndarray) -> np.ndarray:
        """Which steps ``origins -> reached`` are not left out (a mask)."""
        keep = np.ones(origins.size, dtype=bool)
        offsets = reached - origins
        for offset, starts in self._origins.items():
            at = np.flatnonzero(offsets == offset)
            where = np.minimum(np.searchsorted(starts, origins[at]), starts.size - 1)
            keep[at[starts[where] == origins[at]]] = False      # (np.isin: 30x the time)
        return keep


#: Open nodes at the top of the heap (the next to be expanded, mostly) that
#: :meth:`PlanarLattice._expand_singly` asks ``admissible`` about with the node it expands: a
#: call costs ~150 us however few nodes it holds, ~5 us a node more (asked one node at a time, a
#: shipped power-line goal's searches made 2 200 calls instead of 700, 0.42 instead of 0.31 s).
SINGLE_ASKED = 32
#: Below this many keys :func:`_distinct` sorts a Python set, above it the array.
SMALL_BATCH = 64


def sorted_unique(values: np.ndarray) -> np.ndarray:
    """``np.unique(values)`` of a 1-D array, by a sort: numpy 2.4's ``np.unique`` goes through
    a hash table first, 3x slower for the hundred nodes of a search's batch and 12x for the
    tens of thousands of a wide wave (measured on int64 nodes), and ``np.union1d`` twice that."""
    ordered = np.sort(values)
    return ordered[run_starts(ordered)]


def run_starts(ordered: np.ndarray) -> np.ndarray:
    """Where each run of equal values of the sorted 1-D ``ordered`` begins (a mask): the first
    occurrence of each value, and of the rows sorted with it."""
    first = np.ones(ordered.size, dtype=bool)
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    return first


def _distinct(keys: np.ndarray) -> list[int]:
    """The distinct values of ``keys`` in ascending order (``np.unique(keys).tolist()``; most
    of the search's batches hold a few nodes, where sorting a set costs less than the call)."""
    return (sorted(set(keys.tolist())) if keys.size <= SMALL_BATCH
            else sorted_unique(keys).tolist())


def _traced(target: int, steps: Sequence[int], parent: Sequence[int]) -> np.ndarray:
    """The chain a search reached ``target`` by, from its source (0 steps) on, following
    ``parent`` (the scratch arrays or their memoryviews)."""
    chain = [target]
    while steps[chain[-1]] > 0:
        chain.append(int(parent[chain[-1]]))
    return np.array(chain[::-1], dtype=np.int64)


def _joined(parts: list[np.ndarray]) -> np.ndarray:
    """``np.concatenate(parts)``, without the copy of a single part."""
    return parts[0] if len(parts) == 1 else np.concatenate(parts)


def _without_loops(chain: list[int]) -> np.ndarray:
    """``chain`` with every stretch that returns to a node it passed cut out."""
    out: list[int] = []
    seen: dict[int, int] = {}
    for node in chain:
        if node in seen:
            for dropped in out[seen[node] + 1:]:
                del seen[dropped]
            del out[seen[node] + 1:]
        else:
            seen[node] = len(out)
            out.append(node)
    return np.array(out, dtype=np.int64)


#: Bump when the rule for free nodes changes, so that lattices cached on disk are rebuilt.
RULE_VERSION = 1


def lattice_key(boom: BoomGeometry, settings: CollisionSettings, floor: float,
                budget: LatticeBudget) -> tuple:
    """Everything a lattice's free nodes and hub depend on: the boom's geometry and limits, the
    crossing rule (its version, stack angle and tolerances), the highest ground (with its
    clearance) and the lattice's spacing, margin and hub."""
    return (RULE_VERSION, tuple(float(v) for v in boom.arm_lengths),
            tuple(float(v) for v in boom.joint_min), tuple(float(v) for v in boom.joint_max),
            float(boom.base_height), float(boom.link_radius), float(settings.stack_angle_deg),
            CROSSING_TOLERANCE, STACK_LAYER_DEPTH, float(floor), float(budget.step_deg),
            float(budget.margin), float(budget.hub_elevation_deg))


def ground_floor(scene: Scene) -> float:
    """The highest ground of ``scene`` plus its clearance (-inf without a ground)."""
    return max((float(o.z + o.clearance) for o in scene.obstacles if o.kind == "ground"),
               default=-math.inf)


def lattice_axes(boom: BoomGeometry, budget: LatticeBudget) -> list[np.ndarray]:
    """The lattice's values of every arm joint (arm 1's elevation, the interior angles)."""
    step = math.radians(budget.step_deg)
    return [np.arange(boom.joint_min[j], boom.joint_max[j] + 1e-9, step)
            for j in range(1, boom.n_joints)]


def build_lattice(boom: BoomGeometry, settings: CollisionSettings, floor: float,
                  budget: LatticeBudget = LatticeBudget(),
                  cancelled: Callable[[], bool] | None = None) -> PlanarLattice | None:
    """Classify every node of the lattice: free when no two arms cross and every arm keeps
    ``floor`` plus :attr:`.LatticeBudget.margin`; None when ``cancelled()`` (polled between
    batches of :attr:`.LatticeBudget.build_batch` nodes).

    Joint by joint: both constraints are conjunctions of terms that each depend on the joints up
    to some arm (a joint point's height on the joints before it, a pair's crossing on the joints
    up to the outer arm's end), so the prefixes of the first ``m`` arm joints that already break
    a term are dropped before the next joint's values extend them, and each level checks only
    the terms its joint completes (the joints not yet fixed are set straight; no checked term
    depends on them).  Every node left is free and every node dropped is not: the same nodes as
    classifying whole configurations (checked node for node on the 46 m boom), in 0.32 instead
    of 2.3 s with the scenes' ground and 0.75 instead of 2.5 s without one.  The prefixes' joint
    points are carried from level to level, so each level computes its own joint's point only
    (the same sums in the same order as :func:`.planar_points`, so the same nodes, bit for bit):
    0.48 -> 0.37 s with the scenes' ground, 1.15 -> 0.86 s without one (interleaved runs).
    """
    axes = lattice_axes(boom, budget)
    crossings = CollisionModel(boom, Scene(), settings)
    lattice = PlanarLattice(axes, np.zeros(int(np.prod([len(a) for a in axes])), bool), budget)
    lowest = floor + budget.margin + boom.link_radius
    outer = crossings.arm_pairs()[:, 1]
    prefixes = np.zeros((1, 0), dtype=np.int64)       # lattice indices of the joints so far
    # The prefixes' joint points 0 .. level - 1 before the pivot's height is added (the running
    # sums :func:`.planar_points` takes) and the running sum of their bends.
    sums, bent = np.zeros((1, 1, 2)), np.zeros(1)
    for level, axis in enumerate(axes, start=1):      # q[level] is fixed from here on
        pairs = np.flatnonzero(outer + 1 == level)    # pairs whose outer arm ends at point level
        points = [0, level] if level == 1 else [level]
        extended = np.hstack((np.repeat(prefixes, len(axis), axis=0),
                              np.tile(np.arange(len(axis)), len(prefixes))[:, None]))
        keep = np.zeros(len(extended), dtype=bool)
        ends = np.empty((len(extended), 2))           # point ``level`` of each extended prefix
        bends = np.empty(len(extended))
        for begin in range(0, len(extended), budget.build_batch):
            if cancelled is not None and cancelled():
                return None
            rows = extended[begin:begin + budget.build_batch]
            parent = np.arange(begin, begin + len(rows)) // len(axis)
            q = np.full((len(rows), boom.n_joints), math.pi)
            q[:, 0] = 0.0
            for d in range(level):
                q[:, d + 1] = axes[d][rows[:, d]]
            # planar_points(boom, q)[:, :level + 1], the same sums in the same order, from the
            # prefix's points and this joint's arm alone
            if level == 1:
                bend = np.zeros(len(rows))
                phi = q[:, 1]
            else:
                bend = q[:, level] - math.pi
                if level > 2:
                    bend = bent[parent] + bend
                phi = q[:, 1] + bend
            planar = np.empty((len(rows), level + 1, 2))
            planar[:, :level] = sums[parent]
            arm = boom.arm_lengths[level - 1]
            planar[:, level, 0] = planar[:, level - 1, 0] + arm * np.cos(phi)
            planar[:, level, 1] = planar[:, level - 1, 1] + arm * np.sin(phi)
            ends[begin:begin + len(rows)] = planar[:, level]
            bends[begin:begin + len(rows)] = bend
            planar[..., 1] += boom.base_height
            ok = planar[:, points, 1].min(axis=1) >= lowest
            if pairs.size:
                ok &= crossings.crossing_depth(q, planar=planar, pairs=pairs) <= 0.0
            keep[begin:begin + len(rows)] = ok
        kept = np.flatnonzero(keep)
        parent = kept // len(axis)
        sums = np.concatenate((sums[parent], ends[kept][:, None, :]), axis=1)
        bent = bends[kept]
        prefixes = extended[kept]
    lattice.free[prefixes @ lattice.strides] = True
    return lattice
