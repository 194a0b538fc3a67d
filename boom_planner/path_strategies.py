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

"""The ways to a goal configuration: each a :class:`PathStrategy` with one interface.

:class:`.PathFinder` tries them in this order (cheapest first, the costly searches last):

1. :class:`DirectLeg`, the straight joint-space leg;
2. :class:`StagedPaths`, the motions an operator uses to unfold: slew and arm 1 first, then one
   joint after the other, outwards or inwards; the same through the stretched boom
   (:meth:`StagedPaths.hub_paths`); and the lift over (arm 1 raised, then the slew and the other
   joints, then arm 1 lowered);
3. :class:`LatticePath`, a lattice path of the arm joints out to the raised stretched boom and in
   again (:mod:`.lattice`), for booms wound round their own base;
4. :class:`SamplingPath`, via-points found by RRT-Connect (:mod:`.rrt_connect`).

Each returns a verified :class:`.Found` (every waypoint that is not needed cut out again) or
None, and raises :class:`.PlanCancelled` as soon as ``cancelled()`` is true.
"""

from __future__ import annotations

import itertools
import math
from typing import Callable, Iterator, Protocol

import numpy as np

from .budget import SearchBudget
from .collision import CollisionModel, signed_distance
from .config import BoomGeometry, CollisionSettings
from .errors import PlanCancelled
from .fine_escape import fine_escape
from .kinematics import planar_points
from .lattice import PlanarLattice, sorted_unique
from .lattice_cache import LatticeStore
from .path_check import Found, LegCheck, PathChecker
from .rrt_connect import RRTConnect
from .scene import Scene
from .slew_verdicts import SlewVerdicts

#: Configurations whose joints all differ by at most this (rad) are one waypoint.
SAME_POSE = 1e-9

Cancelled = Callable[[], bool]


class NodeLimitReached(Exception):
    """A lattice search classified its limit of nodes (:attr:`.LatticeBudget.first_pass_nodes`,
    :attr:`.LatticeBudget.rerun_nodes`) before it found a chain or exhausted the lattice."""


#: The :attr:`LatticePath.blocked` sides after which the lattice meets at the stack on the
#: slewing axis when the meeting in one plane found nothing (:meth:`LatticePath._met_off_hub`):
#: the hub inside a clearance at every slew the side could turn to, or every search to it
#: exhausted.
STACK_MEETING_SIDES = frozenset({"start", "goal", "start_hub", "goal_hub"})
#: The sides after which the lattice meets at a carrier found in the held side's closed region
#: (:meth:`LatticePath._met_at_carrier`): those whose every search to the hub was exhausted.
CARRIER_MEETING_SIDES = frozenset({"start", "goal"})
#: The carriers nearest to both sides whose slew :meth:`LatticePath._met_at_carrier` checks ...
CARRIER_CANDIDATES = 64
#: ... and how many of those that turn clear it searches for.
CARRIER_TRIES = 2


class PathStrategy(Protocol):
    """One way to find a path from a start to a goal configuration."""

    name: str

    def shortlist(self, start: np.ndarray, configurations: np.ndarray,
                  indices: list[int]) -> list[int]:
        """Those of ``configurations[indices]`` worth a :meth:`find`, in order."""
        ...

    def find(self, start: np.ndarray, goal_q: np.ndarray, rng: np.random.Generator,
             cancelled: Cancelled) -> Found | None:
        """A verified path ``start -> goal_q``, or None."""
        ...


class DirectLeg:
    """The straight joint-space leg."""

    name = "direct"

    def __init__(self, check: PathChecker) -> None:
        self.check = check

    def shortlist(self, start: np.ndarray, configurations: np.ndarray,
                  indices: list[int]) -> list[int]:
        """The candidates whose direct legs the coarse screen passes (one numpy batch): a leg
        it refuses is not explained (~1.7 ms a candidate, for a reason the plan reports only
        when every candidate fails)."""
        refused = self.check.refused([np.vstack((start, configurations[i])) for i in indices])
        return [i for i, out in zip(indices, refused) if not out]

    def find(self, start: np.ndarray, goal_q: np.ndarray, rng: np.random.Generator,
             cancelled: Cancelled) -> Found | None:
        direct = np.vstack((start, goal_q))
        if self.check.refused([direct])[0]:
            return None
        verification = self.check.verify(direct)
        return Found(direct, verification) if verification.collision_free else None


class StagedPaths:
    """Staged unfolding, the same through the stretched boom, and the lift over."""

    name = "staged"

    def __init__(self, boom: BoomGeometry, check: PathChecker, budget: SearchBudget) -> None:
        self.boom = boom
        self.check = check
        self.budget = budget
        # Which joints stand at the goal after each stage of :meth:`staged_path` (the start's
        # row first), outwards and inwards: slew and arm 1 together, then one arm joint each.
        arms = list(range(2, boom.n_joints))
        self._stages = []
        for order in (arms, arms[::-1]):
            stages = np.zeros((len(order) + 2, boom.n_joints), dtype=bool)
            stages[1:, :2] = True
            for row, joint in enumerate(order, start=2):
                stages[row:, joint] = True
            self._stages.append(stages)

    def shortlist(self, start: np.ndarray, configurations: np.ndarray,
                  indices: list[int]) -> list[int]:
        return list(indices)

    def find(self, start: np.ndarray, goal_q: np.ndarray, rng: np.random.Generator,
             cancelled: Cancelled) -> Found | None:
        """The staged paths first (what most plans take), then the few dozen hub and lift
        paths, each batch (:attr:`.SearchBudget.screen_batch`) screened in one numpy pass."""
        staged = [self.staged_path(start, goal_q, outwards) for outwards in (True, False)]
        others = itertools.chain(self.hub_paths(start, goal_q), self.lift_paths(start, goal_q))
        size = self.budget.screen_batch
        for batch in itertools.chain([staged], iter(lambda: list(itertools.islice(
                others, size)), [])):
            found = self.first_clear(batch, cancelled)
            if found is not None:
                return found
        return None

    def first_clear(self, batch: list[np.ndarray], cancelled: Cancelled) -> Found | None:
        """The first of ``batch`` (paths) that is clear, shortened; the batch screened in one
        numpy pass, then verified in order."""
        refused = self.check.refused(batch)
        for candidate in itertools.compress(batch, ~refused):
            if cancelled():
                raise PlanCancelled
            if self.check.verify(candidate).collision_free:    # (screened just above)
                return self.check.shortened(candidate)
        return None

    def staged_path(self, start: np.ndarray, goal_q: np.ndarray, outwards: bool) -> np.ndarray:
        """One joint group at a time: slew + arm 1, then the arm joints outwards or inwards
        (waypoints that would not move dropped)."""
        order = self._stages[0 if outwards else 1]
        waypoints = np.where(order, goal_q, start)
        moves = np.abs(np.diff(waypoints, axis=0)).max(axis=1) > SAME_POSE
        return np.vstack((start, waypoints[1:][moves]))

    def stretched(self, slew: float, elevation: float) -> np.ndarray:
        """The stretched boom (every interior angle 180 deg, within limits) at ``slew``, arm 1
        at ``elevation`` (clipped to its limits)."""
        q = np.clip(np.full(self.boom.n_joints, math.pi), self.boom.joint_min,
                    self.boom.joint_max)
        q[0] = slew
        q[1] = np.clip(elevation, self.boom.joint_min[1], self.boom.joint_max[1])
        return q

    def hub_paths(self, start: np.ndarray, goal_q: np.ndarray) -> Iterator[np.ndarray]:
        """Unfold to the stretched boom (interior angles 180 deg), slew it, fold into the goal.

        Unfolding the transport stack joint by joint straight into a curled goal swings a long
        folded arm's tail across an arm behind it (a 10 m arm 4 folded on the 8 m arm 3 reaches
        back over arm 2); from the stretched boom every arm folds into place without meeting
        another, and a stretched boom slews above what a curled one sweeps through.  Arm 1 of
        the stretched boom at the goal's elevation, the start's, then
        :attr:`.SearchBudget.hub_elevations_deg`; the boom stretched at the start's slew and
        turned there, or turned first; staged outwards and inwards on each side.
        """
        for elevation in (goal_q[1], start[1]) + tuple(np.deg2rad(self.budget.hub_elevations_deg)):
            at_start = self.stretched(start[0], elevation)
            at_goal = at_start.copy()
            at_goal[0] = goal_q[0]
            turn = [] if same_pose(at_start, at_goal) else [at_goal]
            for out_first, out_second in itertools.product((True, False), repeat=2):
                folding = self.staged_path(at_goal, goal_q, out_second)[1:]
                if turn:
                    yield np.vstack([self.staged_path(start, at_start, out_first), *turn,
                                     folding])
                yield np.vstack((self.staged_path(start, at_goal, out_first), folding))

    def lift_paths(self, start: np.ndarray, goal_q: np.ndarray) -> list[np.ndarray]:
        """Raise arm 1, move the other joints (the slew among them) up there, lower arm 1.

        What an operator does to swing a boom low over the ground or a building to the other
        side; a joint-space line between two low poses passes through whatever lies between.
        Lifted to each of :attr:`.SearchBudget.lift_elevations` of arm 1's range above the
        higher of the two.
        """
        low, high = self.boom.joint_min[1], self.boom.joint_max[1]
        floor = max(start[1], goal_q[1])
        paths = []
        for share in self.budget.lift_elevations:
            lift = low + share * (high - low)
            if lift <= floor + 1e-6:
                continue
            up, over = start.copy(), goal_q.copy()
            up[1] = over[1] = lift
            paths.append(np.vstack((start, up, over, goal_q)))
        return paths

    def wound_in(self, q: np.ndarray, into: bool = False) -> np.ndarray | bool:
        """Whether no staged motion (outwards or inwards) takes each of the configurations
        ``q`` (``(n_joints,)`` or ``(k, n_joints)``) to the stretched boom at its own slew
        (``into``: from there into it), arm 1 at its elevation or at any of
        :attr:`.SearchBudget.hub_elevations_deg`: what every hub path that turns at the hub
        starts (ends) with.  On the coarse screen's verdict alone (all paths in one batch): it
        orders the attempts of :meth:`.PathFinder.attempts` and proves nothing.
        """
        rows = np.atleast_2d(q)
        paths, owner = [], []
        for k, row in enumerate(rows):
            for elevation in (row[1],) + tuple(np.deg2rad(self.budget.hub_elevations_deg)):
                hub = self.stretched(row[0], elevation)
                for outwards in (True, False):
                    paths.append(self.staged_path(hub, row, outwards) if into else
                                 self.staged_path(row, hub, outwards))
                    owner.append(k)
        refused = self.check.refused(paths)
        clear = np.bincount(np.array(owner)[~refused], minlength=len(rows)) > 0
        return ~clear if np.ndim(q) == 2 else not clear[0]


class LiftPaths:
    """The lift over alone (:meth:`StagedPaths.lift_paths`), for a start that no staged motion
    unfolds (:meth:`StagedPaths.wound_in`): raising arm 1 moves no arm against another, and
    from up there the rest may move in one leg where no joint-by-joint unfolding passes.  Found
    on random line scenes (a 132 kV line 29.5 m up, 14 m in front of the truck): a curled
    start under the line, lifted to arm 1's limit, reaches a low goal beyond it in one more leg,
    while the lattice, tried first, took 7 s to find that path."""

    name = "lift"

    def __init__(self, staged: StagedPaths) -> None:
        self.staged = staged

    def shortlist(self, start: np.ndarray, configurations: np.ndarray,
                  indices: list[int]) -> list[int]:
        return list(indices)

    def find(self, start: np.ndarray, goal_q: np.ndarray, rng: np.random.Generator,
             cancelled: Cancelled) -> Found | None:
        return self.staged.first_clear(self.staged.lift_paths(start, goal_q), cancelled)


class LatticePath:
    """Out of the start to the hub on the arm-joint lattice, slew there, and in to the goal (a
    side that a straight or staged motion takes to the hub needs no lattice search); where a
    side has no chain to the hub, the start's arms into the goal pose's in one plane
    (:meth:`_met_in_plane`) or, where the hub is inside a clearance or every search to it was
    exhausted, both sides folded into the stack on the slewing axis (:meth:`_met_at_stack`),
    or, for an exhausted side, met at a configuration of its own region that turns clear
    (:meth:`_met_at_carrier`); and where the hub cannot slew, the turn folded
    (:meth:`_turn_folded`)."""

    name = "lattice"

    def __init__(self, boom: BoomGeometry, collision: CollisionModel,
                 settings: CollisionSettings, scene: Scene, check: PathChecker,
                 budget: SearchBudget, lattices: LatticeStore, staged: StagedPaths) -> None:
        self.boom = boom
        self.collision = collision
        self.settings = settings
        self.scene = scene
        self.check = check
        self.budget = budget
        self.lattices = lattices
        self.staged = staged
        # Screened chains to the hub prepared ahead (:meth:`prepare`), by configuration.
        self._prepared: dict[tuple[bytes, LegCheck], np.ndarray | None] = {}
        # This plan's searches by (configuration, leg check, node limit): what each found, or
        # NodeLimitReached (:meth:`_to_hub`; emptied by :meth:`new_plan`).
        self._searched: dict[tuple[bytes, LegCheck, int | None],
                             np.ndarray | None | type[NodeLimitReached]] = {}
        # This plan's verdicts of :meth:`held_by_its_arms`, by configuration.
        self._arms_hold: dict[bytes, str] = {}
        # This plan's node verdicts against the obstacles, by slew (:meth:`_verdicts_at`).
        self._verdicts: dict[float, SlewVerdicts] = {}
        # This plan's obstacle-free chains to the hub, by arm joints (:meth:`_opens_at`).
        self._free_chains: dict[bytes, np.ndarray | None] = {}
        # This plan's fine escapes out of configurations their arms hold (:meth:`_escape`).
        self._escapes: dict[bytes, np.ndarray | None] = {}
        # This plan's configurations whose second pass stopped at its node limit somewhere.
        self._capped: set[bytes] = set()
        # This plan's closed regions of exhausted sides at their slews, by configuration
        # (:meth:`_met_at_carrier`; None: not closed within its limit).
        self._regions: dict[bytes, np.ndarray | None] = {}
        # The slews at which a search of this plan's second pass stopped at its node limit.
        self._capped_slews: list[float] = []
        # Nodes the lattice searches asked about so far (counted as their node limits count).
        self._asked_nodes = 0
        # How far the boom's plane is clear at each slew (:meth:`_plane_reach`; the scene's).
        self._reaches: dict[float, float] = {}
        #: Where the last :meth:`find` that found nothing was stopped: "start" or "goal" (no
        #: chain from that side to the hub; "start_walled", "start_tangled", "goal_walled",
        #: "goal_tangled" when that side's own arms hold it, :meth:`held_by_its_arms`;
        #: "start_hub", "goal_hub" when the hub is inside a clearance, "start_enclosed",
        #: "goal_enclosed" when that side cannot leave its neighbourhood, "start_capped",
        #: "goal_capped" when a search stopped at its node limit: :meth:`_side_blocked`),
        #: "turn" (the slew at the hub), "verification".
        self.blocked = ""
        #: With :attr:`blocked` "*_hub" or "*_enclosed", the obstacles whose clearances hold
        #: that side (:meth:`_side_blocked`): "hub", those the raised stretched boom enters at
        #: the side's slews; "border", those the configurations bordering its closed regions
        #: enter (enclosed only); each "name (clearance m)", the most configurations first.
        self.held_by: dict[str, tuple[str, ...]] = {}

    def shortlist(self, start: np.ndarray, configurations: np.ndarray,
                  indices: list[int]) -> list[int]:
        return list(indices)

    def prepare(self, q: np.ndarray, cancelled: Cancelled | None = None) -> bool:
        """Search the lattice chain out of ``q`` to the hub now and keep it shortcut and
        verified (on screened legs first, on verified legs when that fails), for a start every
        session begins from (the transport pose: its chain is the same for every goal, and the
        longest, ~80 lattice steps; turned first when no chain unfolds it where it stands, as
        :meth:`path` would for every goal: the transport starts below a building's edge line,
        ``bench/scenes/building_12m.yaml``), its legs pinned as verified
        (:meth:`.CollisionModel.verify_legs`) and the legs screened meanwhile kept
        (:meth:`.CollisionModel.pin_screened`); False when ``cancelled()`` stopped it."""
        stop = cancelled or (lambda: False)
        lattice = self.lattice(stop)
        if lattice is None:
            return False
        q = np.asarray(q, dtype=float)

        def out(check: LegCheck) -> np.ndarray | None:     # at its slew, else turned first
            chain = self._to_hub(lattice, q, stop, check)
            return chain if chain is not None else self._slewed_to_hub(
                lattice, q, self._turn_slews(q, float(q[0])), stop, check)
        try:
            chain = out(LegCheck.SCREENED)
            if chain is not None:
                chain = self.check.shortcut(chain, LegCheck.SCREENED)   # (a handful of points)
                if not self.check.verify(chain, pin=True).collision_free:
                    chain = out(LegCheck.VERIFIED)
                    if chain is not None:
                        chain = self.check.shortened(chain).waypoints
                        self.check.verify(chain, pin=True)
        except PlanCancelled:
            return False
        for check in LegCheck:
            self._prepared[(q.tobytes(), check)] = chain
        self.collision.pin_screened()
        return True

    def new_plan(self) -> None:
        """Forget the last plan's searches (:meth:`_to_hub`, :meth:`held_by_its_arms`,
        :meth:`_verdicts_at`, :meth:`_met_at_carrier`'s regions)."""
        self._searched.clear()
        self._arms_hold.clear()
        self._verdicts.clear()
        self._free_chains.clear()
        self._escapes.clear()
        self._capped.clear()
        self._capped_slews.clear()
        self._regions.clear()

    def _verdicts_at(self, lattice: PlanarLattice, slew: float) -> SlewVerdicts:
        """This plan's verdicts of the lattice nodes against the scene's obstacles at ``slew``,
        shared by every search at that slew: a search the node limit stopped runs on in the
        next pass (:meth:`_chain_to_hub`) without classifying its nodes again, and the start
        turned to the goal's slew meets the goal side's nodes."""
        if slew not in self._verdicts:
            self._verdicts[slew] = SlewVerdicts(lattice, self.collision, slew)
        return self._verdicts[slew]

    def prepared(self, q: np.ndarray) -> bool:
        """Whether :meth:`prepare` found the chain out of ``q``."""
        return self._prepared.get((np.asarray(q, dtype=float).tobytes(),
                                   LegCheck.SCREENED)) is not None

    def lattice(self, cancelled: Cancelled | None = None) -> PlanarLattice | None:
        """This boom's lattice above this scene's ground (built now if the store has none)."""
        return self.lattices.get(self.boom, self.settings, self.scene, self.budget.lattice,
                                 cancelled)

    def find(self, start: np.ndarray, goal_q: np.ndarray, rng: np.random.Generator,
             cancelled: Cancelled) -> Found | None:
        """Legs on the screen's verdict first, all of them verified if that path fails.

        The verified pass searches the lattice again at about the screened pass's cost in
        nodes, for a chain of legs that keep the clearances, whose path mostly takes less time
        than the screened one with the refused legs mended (:meth:`.PathChecker.mended`): of
        five such plans on the bench's and random scenes, three 4-20 % more motion mended (up
        to 10 s), one 5 % less.  Where the screened pass asked about
        :attr:`.LatticeBudget.mend_after_nodes` or more, its path is mended instead (and
        shortcut again where that verifies): a random building goal (seed 13, ``rbuilding_2``
        6) whose screened pass asked about 20 000, 1.22 -> 0.76 s, its motion 179 -> 189 s
        (``bench/TUNING.md``).
        """
        self.blocked = ""
        self.held_by = {}
        for check in (LegCheck.SCREENED, LegCheck.VERIFIED):
            asked = self._asked_nodes
            wound = self.path(start, goal_q, cancelled, check)
            if wound is None:
                return None
            found = self.check.shortened(wound)
            if (not found.verification.collision_free
                    and self._asked_nodes - asked >= self.budget.lattice.mend_after_nodes):
                found = self._mended(found)
            if found.verification.collision_free:
                self.blocked = ""
                return found
            self.blocked = "verification"
        return None

    def _mended(self, found: Found) -> Found:
        """``found`` (refused by the verification) mended (:meth:`.PathChecker.mended`) and
        shortcut on screened legs where that verifies; ``found`` when it cannot be mended."""
        mended = self.check.mended(found.waypoints)
        if mended is None:
            return found
        short = self.check.shortcut(mended.waypoints, LegCheck.SCREENED)
        if len(short) < len(mended.waypoints):
            verification = self.check.verify(short)
            if verification.collision_free:
                return Found(short, verification)
        return mended

    def path(self, start: np.ndarray, goal_q: np.ndarray, cancelled: Cancelled,
             check: LegCheck) -> np.ndarray | None:
        """Out of ``start`` to the hub on the lattice, slew there, and in to ``goal_q`` the
        same way; None when a side has no clear lattice path or the turn at the hub collides
        (legs checked with ``check``).  Raises :class:`.PlanCancelled` when ``cancelled()``."""
        lattice = self.lattice(cancelled)
        if lattice is None:
            raise PlanCancelled
        key = (start.tobytes(), check)
        if key in self._prepared:           # (its own slew searched already when None)
            out = self._prepared[key]
            if out is None:
                out = self._chain_to_hub(lattice, start, goal_q[0], cancelled, check,
                                         own_slew=False)
        else:
            out = self._chain_to_hub(lattice, start, goal_q[0], cancelled, check)
        if out is None:
            self.blocked = self._side_blocked("start", lattice, start, float(goal_q[0]))
            return self._met_off_hub(lattice, start, goal_q, cancelled, check)
        into = self._chain_to_hub(lattice, goal_q, start[0], cancelled, check)
        if into is None:
            self.blocked = self._side_blocked("goal", lattice, goal_q, float(start[0]))
            return self._met_off_hub(lattice, start, goal_q, cancelled, check)
        turn = self._turn_at_hub(out[-1], into[-1], check)
        if turn is None:
            turn = self._turn_folded(lattice, out[-1], into[-1], cancelled, check)
        if turn is None:
            self.blocked = "turn"
            return None
        return np.vstack((out, turn, into[::-1]))

    def _turn_folded(self, lattice: PlanarLattice, a: np.ndarray, b: np.ndarray,
                     cancelled: Cancelled, check: LegCheck) -> np.ndarray | None:
        """The via-points between the hub at one slew ``a`` and at another ``b`` when neither
        the raised nor the upright stretched boom slews clear (:meth:`_turn_at_hub`): the boom
        folded over the lattice into the stack standing on the slewing axis (arm 1 at its upper
        limit, every interior angle at its lower), turned, and unfolded; None when a search
        finds no chain (at most :attr:`.LatticeBudget.meeting_nodes` classified) or the turn is
        not clear.  The stack stays within ~1 m of the axis and below arm 1's length: found on a
        random line scene, a 380 kV line 19 m up and 15.3 m from the axis (its clearance reaches
        the axis above 16.6 m), that the stretched boom, raised or upright, must face on the
        only way the slewing limits leave from one side to the other."""
        node = self._stack(lattice)
        if node is None:
            return None
        ends = lattice.configurations(np.array([node, node]), 0.0)
        ends[:, 0] = a[0], b[0]
        if not self.check.is_clear(ends, check):
            return None
        # (searched from the stack, to the hub: the hub's distances serve)
        chains = self._meeting_chains(lattice, ends, lattice.hub, cancelled, check)
        if chains is None:
            return None
        return _without_repeats(np.vstack((chains[0][::-1][1:], chains[1][:-1])))

    def _meeting_chains(self, lattice: PlanarLattice, configurations: np.ndarray, target: int,
                        cancelled: Cancelled, check: LegCheck) -> list[np.ndarray] | None:
        """Each of ``configurations``' chain to the node ``target`` at its own slew (at most
        :attr:`.LatticeBudget.meeting_nodes` classified a search), or None when one has none."""
        chains = []
        for q in configurations:
            try:
                chain = self._search_chain(lattice, q, target, cancelled, check,
                                           self.budget.lattice.meeting_nodes)
            except NodeLimitReached:
                return None
            if chain is None:
                return None
            chains.append(chain)
        return chains

    def _stack(self, lattice: PlanarLattice) -> int | None:
        """The lattice node of the stack standing on the slewing axis (arm 1 at its upper
        limit, every interior angle at its lower), its distances kept for good; None when it
        is not a free node."""
        folded = np.array(self.boom.joint_min)
        folded[1] = self.boom.joint_max[1]
        node = lattice.nearest(folded)
        if not lattice.free[node]:
            return None
        lattice.keep(node)
        return node

    def _met_off_hub(self, lattice: PlanarLattice, start: np.ndarray, goal_q: np.ndarray,
                     cancelled: Cancelled, check: LegCheck) -> np.ndarray | None:
        """Where a side has no chain to the hub (:attr:`blocked`): the meeting in one plane
        (:meth:`_met_in_plane`), else, where the hub itself is inside a clearance or every
        search to it was exhausted, the meeting at the stack (:meth:`_met_at_stack`), else,
        where every search was exhausted, the meeting at a carrier (:meth:`_met_at_carrier`)."""
        met = self._met_in_plane(lattice, start, goal_q, cancelled, check)
        if met is None and self.blocked in STACK_MEETING_SIDES:
            met = self._met_at_stack(lattice, start, goal_q, cancelled, check)
        if met is None and self.blocked in CARRIER_MEETING_SIDES:
            met = self._met_at_carrier(lattice, start, goal_q, cancelled, check)
        return met

    def _met_at_stack(self, lattice: PlanarLattice, start: np.ndarray, goal_q: np.ndarray,
                      cancelled: Cancelled, check: LegCheck) -> np.ndarray | None:
        """The start folded over the lattice into the stack on the slewing axis at its own
        slew, turned there, and unfolded into the goal pose at the pose's slew: the waypoints,
        or None (a search found no chain within :attr:`.LatticeBudget.meeting_nodes`, or the
        folded turn is not clear).  For sides whose hub is inside a clearance at every slew
        they could turn to (``*_hub``), or whose every search to the hub was exhausted there
        (``start``, ``goal``), where the meeting in one plane found nothing; not where a search
        stopped at its node limit (``*_capped``: measured, it cost more than it planned).

        Found on a random line scene (seed 16's ``rline_3``): a 380 kV line 24 m up, 8.7 m from
        the slewing axis, whose 15.2 m clearance holds the raised boom at every slew.  An opened
        start at -240 deg has no meeting with its goal pose (turning either at the other's arms
        sweeps the line), but folds into the stack in 60 lattice steps; the stack slews clear,
        and the goal pose unfolds out of it in 64 (the searches ~0.2 s, the stack's distances
        kept).  And on one (seed 18's ``rline_0``): a 132 kV line 16 m up, 7 m from the axis,
        6.1 m clearance, the raised boom clear of it only pointing away; two starts across the
        line from their goals with no chain to the hub at any slew they turn to, every search
        exhausted, fold into the stack and unfold on the goal's side (0.30 and 0.48 s)."""
        node = self._stack(lattice)
        if node is None:
            return None
        # (both to the stack: its distances serve either side)
        chains = self._meeting_chains(lattice, np.vstack((start, goal_q)), node, cancelled, check)
        if chains is None or not self._slew_clear(chains[0][-1], chains[1][-1], check):
            return None
        return _without_repeats(np.vstack((chains[0], chains[1][::-1])))

    def _met_at_carrier(self, lattice: PlanarLattice, start: np.ndarray, goal_q: np.ndarray,
                        cancelled: Cancelled, check: LegCheck) -> np.ndarray | None:
        """Where a side's every search to the hub was exhausted (:attr:`blocked` "start" or
        "goal", the side *held*) and neither the meeting in one plane nor the one at the stack
        was found: a *carrier*, a lattice node of the held side's closed region at its own slew
        (:meth:`.PlanarLattice.closed_region`) that stays clear of every obstacle over the whole
        slew to the other side's, met by both sides at their own slews and turned between them;
        the waypoints, or None.  The hub and the stack are two such carriers, fixed ahead; this
        one is found in the region the held side was searched out.

        The candidates are the region's nodes clear at the other side's slew, the nearest to
        both sides' cells first (steps of the lattice, as the searches count them), each kept
        while it is clear at every half lattice step of the slew between (the first
        :data:`CARRIER_CANDIDATES` of them, every slew in one numpy call); the first
        :data:`CARRIER_TRIES` whose turn is clear are searched for, the other side's chain
        first (at most :attr:`.LatticeBudget.first_pass_nodes` classified: the chains found
        classified 7-911; the held side's, inside its region, at most
        :attr:`.LatticeBudget.meeting_nodes`), skipped where that side's clear region closes
        without the carrier (:meth:`_closed_without`).

        Found on random line scenes (seed 21's ``rline_3``): a 110 kV line 12.3 m up, 6.2 m
        from the slewing axis, its 6.1 m clearance reaching down to 6.2 m above the truck.
        Starts opened curled under it, on the far side of the axis from goals low near the
        truck: no chain to the raised boom at any slew they turn to (every search exhausted,
        1 200-16 000 nodes), no meeting in one plane (turning the start's arms or the goal
        pose's sweeps the line) nor at the stack; but 270-4 200 nodes of each start's region
        turn clear under the line to the goal's slew, reached from both sides.  RRT-Connect
        planned two of the four with 600 and >2 500 extensions, none of the other two with
        20 000."""
        held_is_start = self.blocked == "start"
        held, other = (start, goal_q) if held_is_start else (goal_q, start)
        held_slew, other_slew = float(held[0]), float(other[0])
        key = held.tobytes()
        if key not in self._regions:        # (the start's: the same for every goal pose)
            region = lattice.closed_region(self._entry_corners(lattice, held), lattice.hub,
                                           self._clear_steps(lattice, held_slew),
                                           self.budget.lattice.rerun_nodes, cancelled)
            if region is None and cancelled():
                raise PlanCancelled
            self._regions[key] = region
        region = self._regions[key]
        if region is None:
            return None
        region = region[self._classify(lattice, region, other_slew)]
        if not region.size:
            return None
        index = lattice.indices(region)
        gap = sum(np.abs(index - lattice.indices(lattice.nearest(end))).sum(axis=1)
                  for end in (held, other))
        carriers = region[np.argsort(gap, kind="stable")[:CARRIER_CANDIDATES]]
        turns = max(2, math.ceil(abs(other_slew - held_slew)
                                 / math.radians(self.budget.lattice.step_deg / 2.0)) + 1)
        slews = np.linspace(held_slew, other_slew, turns)[1:-1]
        if slews.size:              # (the node verdicts' rule, every carrier at every slew)
            turning = lattice.configurations(np.repeat(carriers, slews.size), 0.0)
            turning[:, 0] = np.tile(slews, carriers.size)
            clear = (self.collision.obstacle_distances(turning, horizon=0.0)
                     >= self.collision.clearances).all(axis=1)
            carriers = carriers[clear.reshape(carriers.size, slews.size).all(axis=1)]
        tries = 0
        for node in carriers:
            if tries == CARRIER_TRIES:
                break
            at_held, at_other = lattice.configurations(np.array([node, node]), held_slew)
            at_other[0] = other_slew
            if not self._slew_clear(at_held, at_other, check):
                continue
            tries += 1
            if self._closed_without(lattice, other, int(node)):
                continue
            try:
                into = self._search_chain(lattice, other, int(node), cancelled, check,
                                          self.budget.lattice.first_pass_nodes)
                out = (None if into is None else
                       self._search_chain(lattice, held, int(node), cancelled, check,
                                          self.budget.lattice.meeting_nodes))
            except NodeLimitReached:
                continue
            if out is None:
                continue
            first, second = (out, into) if held_is_start else (into, out)
            return _without_repeats(np.vstack((first, second[::-1])))
        return None

    def _met_in_plane(self, lattice: PlanarLattice, start: np.ndarray, goal_q: np.ndarray,
                      cancelled: Cancelled, check: LegCheck) -> np.ndarray | None:
        """Where one side has no chain to the hub for the obstacles (not for its own arms,
        :attr:`blocked`): the start's arms moved over the lattice to the goal pose's at one
        slew, the start's (searched first, then slewed at the goal pose's arms) or the goal's
        (slewed at the start's arms first, then searched); the waypoints, or None (at most
        :attr:`.LatticeBudget.meeting_nodes` classified a search).

        Found on random line scenes, lines 6.3 m from the slewing axis, 16 m up, with the
        industry's 6.1 m clearance: a start opened under the line and a goal low on the other
        side have no chain to the raised boom at the start's slew (it stands in the clearance
        there) nor at any it could turn to (turning the opened boom sweeps it through the
        line), but the boom folds over the lattice into the goal's arms at the start's slew
        (2 915 and 8 591 nodes classified, 0.21 and 0.24 s with the breadth-first pass to that
        target, ~0.15 s) and turns low."""
        if self.blocked.endswith(("_walled", "_tangled")):     # (its own arms hold it)
            return None
        for slew in dict.fromkeys((float(start[0]), float(goal_q[0]))):
            turned_start, turned_goal = start.copy(), goal_q.copy()
            turned_start[0] = turned_goal[0] = slew
            if not (self._slew_clear(start, turned_start, check)
                    and self._slew_clear(turned_goal, goal_q, check)):
                continue
            for target in self._entry_corners(lattice, turned_goal)[:1]:
                if self._closed_without(lattice, turned_start, int(target)):
                    continue
                try:
                    chain = self._search_chain(lattice, turned_start, int(target), cancelled,
                                               check, self.budget.lattice.meeting_nodes)
                except NodeLimitReached:
                    continue
                if chain is not None and self.check.is_clear(
                        np.vstack((chain[-1], turned_goal)), check):
                    return _without_repeats(np.vstack((start, chain, turned_goal, goal_q)))
        return None

    def _closed_without(self, lattice: PlanarLattice, q: np.ndarray, target: int) -> bool:
        """Whether the lattice nodes clear of the obstacles that steps from ``q``'s cell reach at
        ``q``'s slew are fewer than :attr:`.LatticeBudget.first_pass_nodes` and ``target`` is not
        among them (breadth-first, :meth:`.PlanarLattice.region`): then no search there needs
        a breadth-first pass to ``target`` (the transport pose under a 380 kV line: 98 nodes,
        ~5 ms)."""
        return lattice.region(self._entry_corners(lattice, q), target,
                              self._clear_steps(lattice, float(q[0])),
                              self.budget.lattice.first_pass_nodes) is not None

    def _clear_steps(self, lattice: PlanarLattice, slew: float
                     ) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        """The steps into lattice nodes clear of the obstacles at ``slew``, as
        :meth:`.PlanarLattice.region` asks (a mask over the nodes reached)."""
        return lambda origin, nodes: self._classify(lattice, nodes, slew)

    def _inside_clearances(self, configurations: np.ndarray) -> tuple[str, ...]:
        """The obstacles whose clearances some of ``configurations`` enter, "name (clearance
        m)", those that most of them enter first."""
        inside = (self.collision.obstacle_distances(configurations, horizon=0.0)
                  < self.collision.clearances).sum(axis=0)
        return tuple(f"{self.scene.obstacles[k].name} ({self.scene.obstacles[k].clearance:.2f} m)"
                     for k in np.argsort(-inside, kind="stable") if inside[k])

    def _entry_corners(self, lattice: PlanarLattice, q: np.ndarray) -> np.ndarray:
        """The free corners of ``q``'s lattice cell (nearest first) whose straight leg from
        ``q`` the coarse screen lets through: where a search out of (or into) ``q`` starts."""
        corners, into_cell = _into_cell(lattice, q)
        return corners[~self.check.refused(into_cell)]

    def _slew_clear(self, a: np.ndarray, b: np.ndarray, check: LegCheck) -> bool:
        """Whether the leg ``a -> b`` (a slew) is no motion at all or clear by ``check``."""
        return same_pose(a, b) or self.check.is_clear(np.vstack((a, b)), check)

    def _turn_at_hub(self, a: np.ndarray, b: np.ndarray, check: LegCheck) -> np.ndarray | None:
        """The via-points between the hub at one slew ``a`` and at another ``b``: none when the
        slew there is clear, else the boom raised upright first (arm 1 at its upper limit: at
        90 deg the stretched boom stands on the slewing axis, which a slew moves no point of),
        turned, and lowered; None
        when neither is clear.  A line overhead near the truck (random line scenes, 132 kV
        lines 7-10 m from the slewing axis, 25-29 m up) leaves the raised boom no clear slew
        across its side, while the upright boom keeps its horizontal distance to the line."""
        if self.check.is_clear(np.vstack((a, b)), check):
            return np.empty((0, a.size))
        upright = np.vstack((a, b))
        upright[:, 1] = self.boom.joint_max[1]
        if self.check.is_clear(np.vstack((a, upright, b)), check):
            return upright
        return None

    def _chain_to_hub(self, lattice: PlanarLattice, q: np.ndarray, other_slew: float,
                      cancelled: Cancelled, check: LegCheck,
                      own_slew: bool = True) -> np.ndarray | None:
        """A chain from ``q`` to the hub: a straight or staged motion at ``q``'s own slew
        (:meth:`_to_hub_directly`), else a lattice search there (:meth:`_to_hub`) and at the
        slews it could turn to first (:meth:`_slewed_to_hub`, :meth:`_turn_slews`); None when
        there is none at any of these slews.  ``own_slew`` False: the own slew was searched
        already (:meth:`prepare`), only the turns are.

        The order: the own slew, then the turns, unless the chain ``q``'s arms would take with no
        obstacle is blocked at the own slew (:meth:`_opens_at`): then the slews where it is clear
        come first, those with the least slewing on the way to ``other_slew`` (the other end's)
        first.  On the slowest plans of a fresh draw most searches the node limit stopped were at
        slews where that chain was blocked, and the search at a slew where it was clear found a
        chain in 5-25 ms.  Against the order before (550 hard and shipped plans, interleaved,
        ``bench/results.md``): fresh draw 7001 p95 174 -> 146 ms, slowest 1.26 -> 0.69 s; 7002
        161 -> 162 ms; the bench's draw 149 -> 152 ms; 35-50 paths changed per draw, the total
        motion time +0.1 to +0.7 %.

        Each search is limited to :attr:`.LatticeBudget.first_pass_nodes` in a first pass over
        the slews; when that finds no chain, the searches the limit stopped (and only those: the
        others were exhausted) run again, together asking about at most
        :attr:`.LatticeBudget.rerun_nodes` (each search limited to what those before it left:
        random seed 9's ``rline_0`` 11 exhausted 87 000 nodes at one slew and then searched
        98 000 at the next, 1.37 -> 0.93 s; no second pass in a later call for the
        same ``q`` in this plan, nor within half a lattice step of a slew where one of this
        plan's second-pass searches stopped at the limit: :meth:`_capped_near`), on the node
        verdicts of the first (:meth:`_verdicts_at`), the slews with the most room in the boom's
        plane first (:meth:`_plane_reach`).  (Random seed 9's ``rbuilding_2`` 5: the goal's two
        best poses share their slew and each second pass stopped at 100 000 nodes, 0.42 s
        each, before a pose at another slew was reached in 20 ms; 1.32 -> 0.87 s, and seed 11's
        ``rline_0`` 5 1.06 -> 0.82 s, interleaved on seeds 9, 11 and 16 with no path changed.)
        Among the hard scenes' slowest plans a goal side's search at its own slew classified
        8 000-70 000 nodes (100-410 ms, one of them to find no chain) where the folded pose
        turned a quarter or half a turn needed 100-2 600 (1-30 ms): a pose under a line or
        beside a building, turned away from it, unfolds in the open.
        """
        if own_slew:
            direct = self._to_hub_directly(lattice, q, check)
            if direct is not None:
                return direct
        slews = self._turn_slews(q, other_slew)
        order: list[float | None] = ([None] if own_slew else []) + slews    # None: q's own
        if not (own_slew and self._opens_at(lattice, q, float(q[0]))):
            opened = sorted((slew for slew in slews if self._opens_at(lattice, q, slew)),
                            key=lambda slew: abs(slew - q[0]) + abs(other_slew - slew))
            order = opened + [slew for slew in order if slew not in opened]
        for second in (False, True):
            stopped: list[float | None] = []
            began = self._asked_nodes
            limit = self.budget.lattice.rerun_nodes if second else \
                self.budget.lattice.first_pass_nodes
            for slew in order:
                at = float(q[0]) if slew is None else slew
                share = limit - (self._asked_nodes - began) if second else limit
                if second and (share <= 0 or self._capped_near(at)):   # (the pass's share)
                    stopped.append(slew)
                    continue
                were_stopped = len(stopped)
                if slew is not None:
                    chain = self._slewed_to_hub(lattice, q, [slew], cancelled, check, share,
                                                stopped)
                else:
                    try:
                        chain = self._to_hub(lattice, q, cancelled, check, share)
                    except NodeLimitReached:
                        chain = None
                        stopped.append(None)
                    else:
                        if chain is None and self.held_by_its_arms(lattice, q, cancelled):
                            # (no turn changes what the arms allow)
                            return self._escaped_to_hub(lattice, q, other_slew, cancelled,
                                                        check)
                if chain is not None:
                    return chain
                if second and len(stopped) > were_stopped:
                    self._capped_slews.append(at)
                if stopped and self.held_by_its_arms(lattice, q, cancelled):
                    # (asked once a search runs long: kept)
                    return self._escaped_to_hub(lattice, q, other_slew, cancelled, check)
            if not stopped or q.tobytes() in self._capped:
                return None     # (exhausted; or this plan's second pass spent its share here)
            order = sorted(stopped, key=lambda slew: -self._plane_reach(
                float(q[0]) if slew is None else slew))
        self._capped.add(q.tobytes())
        return None

    def _capped_near(self, slew: float) -> bool:
        """Whether a search of this plan's second pass stopped at its node limit within half a
        lattice step of ``slew`` (:meth:`_chain_to_hub` runs none there again)."""
        half = math.radians(self.budget.lattice.step_deg) / 2.0
        return any(abs(slew - capped) < half for capped in self._capped_slews)

    def held_by_its_arms(self, lattice: PlanarLattice, q: np.ndarray,
                         cancelled: Cancelled | None = None) -> str:
        """What ``q``'s own arms make of its way to the hub with every obstacle ignored (the
        path rule's crossings, at the screen's crossing samples): "" when a lattice search finds
        a chain out; else "walled" when its arms wall it in, shown exhaustively: every lattice
        configuration reachable from it by steps on which no two arms cross (at most
        :attr:`.LatticeBudget.arms_region_nodes`, breadth-first, :meth:`.PlanarLattice.region`)
        was visited and the hub is not among them; else "tangled": the search gave up within
        its repairs of legs where arms cross, and that region is larger (not shown closed).

        A slew moves nothing a crossing depends on, so turning such a configuration cannot
        help: :meth:`_chain_to_hub` asks when the search at its own slew found nothing, or
        when a search was stopped by the node limit, and stops there unless it is "" (for
        "walled", after the fine escape, :meth:`_escaped_to_hub`).  The
        descent to the hub on the lattice distances (:meth:`.PlanarLattice.descent`) is tried
        first: when no arms cross on its legs (most often) it answers in ~1 ms.  A
        start with an arm folded flat onto its neighbour, searched at 5-8 slews, took 1.8-2.5 s
        to fail (``bench/results.md``, fresh draws); the search without obstacles takes ~5 ms
        when a chain leaves, ~120 ms when none does.  Found on fresh draws: of five starts this
        search could not leave, three were walled in (regions of 0-6 configurations) and two
        were not (a breadth-first search without a bound reached the hub past ~290 000 and
        ~350 000 configurations, in 50-70 s).  Kept for the plan.  Raises
        :class:`.PlanCancelled` as soon as ``cancelled()`` is true (polled between the search's
        leg checks and the breadth-first waves: the two take up to ~120 ms each).
        """
        key = q.tobytes()
        if key not in self._arms_hold:
            sources, first_blocked, passable = self._arm_steps(lattice, q, cancelled)
            if self._leaves(lattice, sources, first_blocked):
                self._arms_hold[key] = ""
            else:
                closed = lattice.region(sources, lattice.hub, passable,
                                        self.budget.lattice.arms_region_nodes)
                self._arms_hold[key] = "tangled" if closed is None else "walled"
        return self._arms_hold[key]

    def _arm_steps(self, lattice: PlanarLattice, q: np.ndarray, cancelled: Cancelled | None
                   ) -> tuple[np.ndarray, Callable[[list[tuple[int, int]]], int | None],
                              Callable[[np.ndarray, np.ndarray], np.ndarray]]:
        """The lattice out of ``q`` with every obstacle ignored: the corners of its cell that
        a leg reaches without two arms crossing, and two tests of steps between nodes at
        ``q``'s slew (the path rule's crossings at the screen's crossing samples): the first
        of some legs on which arms cross (None: on none), and whether arms do not cross on
        each step ``origin[k] -> reached[k]``.  Raises :class:`.PlanCancelled` as soon as
        ``cancelled()`` is true (polled before each batch of steps)."""
        stop = cancelled or (lambda: False)
        step = self.budget.screen_crossing_steps * self.check.check_step
        slew = float(q[0])
        corners, into_cell = _into_cell(lattice, q)
        sources = corners[~self.collision.crossing_paths(into_cell, step)] if len(
            into_cell) else corners

        def crossing(origin: np.ndarray, reached: np.ndarray) -> np.ndarray:
            if stop():
                raise PlanCancelled
            return self.collision.crossing_paths(
                [np.vstack(leg) for leg in zip(lattice.configurations(origin, slew),
                                               lattice.configurations(reached, slew))],
                step)

        def first_blocked(legs: list[tuple[int, int]]) -> int | None:
            crosses = crossing(*np.array(legs, dtype=np.int64).reshape(-1, 2).T)
            return int(np.argmax(crosses)) if crosses.any() else None

        def passable(origin: np.ndarray, reached: np.ndarray) -> np.ndarray:
            return ~crossing(origin, reached)

        return sources, first_blocked, passable

    @staticmethod
    def _leaves(lattice: PlanarLattice, sources: np.ndarray,
                first_blocked: Callable[[list[tuple[int, int]]], int | None]) -> bool:
        """Whether a lattice chain with no arms crossing leads from ``sources`` to the hub:
        the descent on the lattice distances when no arms cross on its legs (most often,
        ~1 ms), else a search round the legs where they do."""
        descent = lattice.descent(sources, lattice.hub)
        if descent is not None and (len(descent) == 1 or first_blocked(
                list(zip(descent[:-1].tolist(), descent[1:].tolist()))) is None):
            return True
        return bool(sources.size) and lattice.search(
            sources, lattice.hub, first_blocked=first_blocked) is not None

    def _escape(self, lattice: PlanarLattice, q: np.ndarray,
                cancelled: Cancelled | None) -> np.ndarray | None:
        """A way out of ``q`` in steps of :attr:`.LatticeBudget.escape_step_deg`
        (:func:`.fine_escape`) to a configuration the lattice leaves with every obstacle
        ignored (whose verdict of :meth:`held_by_its_arms` is then ""), on legs the screen
        admits (:meth:`.PathChecker.screened`) within the joint limits; None when none is found
        within the budget.
        Kept for the plan."""
        key = q.tobytes()
        if key not in self._escapes:
            budget = self.budget.lattice
            low, high = self.boom.joint_min, self.boom.joint_max

            def passable(origin: np.ndarray, reached: np.ndarray) -> np.ndarray:
                admitted = ((reached >= low) & (reached <= high)).all(axis=1)
                inside = np.flatnonzero(admitted)
                if inside.size:
                    admitted[inside] = ~self.check.screened(
                        [np.vstack((origin, end)) for end in reached[inside]])
                return admitted

            def leaning(configurations: np.ndarray) -> np.ndarray:
                return self.collision.crossing_depth(configurations, layer_tolerance=False)

            def leaves(candidate: np.ndarray) -> bool:
                sources, first_blocked, _ = self._arm_steps(lattice, candidate, cancelled)
                if not self._leaves(lattice, sources, first_blocked):
                    return False
                self._arms_hold[candidate.tobytes()] = ""
                return True

            self._escapes[key] = fine_escape(q, math.radians(budget.escape_step_deg),
                                             budget.escape_expansions, budget.escape_exits,
                                             passable, leaning, leaves,
                                             cancelled or (lambda: False))
        return self._escapes[key]

    def _escaped_to_hub(self, lattice: PlanarLattice, q: np.ndarray, other_slew: float,
                        cancelled: Cancelled, check: LegCheck) -> np.ndarray | None:
        """For ``q`` walled in by its own arms at the lattice's resolution: its fine escape
        (:meth:`_escape`, its legs checked with ``check``) followed by the chain from there
        (:meth:`_chain_to_hub`), or None.
        Not for a tangled ``q`` (the search gave up within its repairs, the region is not
        closed): there each of the escape's questions is such a search (measured on the three
        tangled fresh-draw starts: 0.2 s each, plans that failed in 0.5-0.7 s took 1.2-2.3 s),
        and a best-first search of 600 configurations in 1 deg steps found none that the
        lattice leaves."""
        if self._arms_hold.get(q.tobytes()) != "walled":
            return None
        escape = self._escape(lattice, q, cancelled)
        if escape is None or not self.check.is_clear(escape, check):
            return None
        chain = self._chain_to_hub(lattice, escape[-1], other_slew, cancelled, check)
        return None if chain is None else np.vstack((escape[:-1], chain))

    def _plane_reach(self, slew: float) -> float:
        """How far from the slewing axis (m) the boom's vertical plane at ``slew`` is clear,
        above the arm-1 pivot and within the boom's reach: the nearest point of a 1 m grid
        there that lies within an obstacle's clearance plus the link radius (the reach when
        none does; the ground left out).  Kept: it depends on the scene alone.

        The passes after the first search the slews the limit stopped in this order, most
        room first.  Found on random line scenes (a line 11 m from the axis, 27 m up): at the
        start's and the goal's slew, facing the line, the raised boom's region above it and the
        curled boom's below are joined only through the line's clearance, and each search
        there classified 270 000 nodes (1.5 s) to find none, while the slew turned a quarter
        away, where the line crosses the plane 31 m out, found its chain in 470."""
        if slew not in self._reaches:
            reach = self.boom.reach
            grid = np.arange(0.0, reach + 0.5, 1.0)
            radius, height = (a.ravel() for a in np.meshgrid(grid, grid + self.boom.base_height))
            points = np.stack((radius * math.cos(slew), radius * math.sin(slew), height), axis=1)
            near = np.zeros(len(points), dtype=bool)
            for obstacle in self.scene.obstacles:
                if obstacle.kind != "ground":
                    near |= signed_distance(obstacle, points) < (obstacle.clearance
                                                                 + self.boom.link_radius)
            self._reaches[slew] = float(radius[near].min()) if near.any() else reach
        return self._reaches[slew]

    def _side_blocked(self, side: str, lattice: PlanarLattice, q: np.ndarray,
                      other_slew: float) -> str:
        """:attr:`blocked` for a ``side`` ("start", "goal") with no chain out of ``q``: with
        "_walled" or "_tangled" when its own arms hold it (this plan's verdict of
        :meth:`held_by_its_arms`, unless its fine escape left: then the obstacles blocked the
        way on), else "_hub" when the hub itself is inside an obstacle's clearance at ``q``'s
        slew and at every slew :meth:`_chain_to_hub` turns ``q`` to (no search there can end;
        found on a random line scene: a 380 kV line, 15.2 m clearance, 14.7 m up and 10.8 m
        from the slewing axis holds the raised boom's whole reach above the truck), "_enclosed"
        when moreover the nodes clear of the obstacles that ``q`` reaches are a closed region
        at each of those slews that ``q`` turns to clear (:meth:`.PlanarLattice.closed_region`,
        as :meth:`_closed_without`): the boom cannot leave ``q``'s neighbourhood without
        entering a clearance, those of the obstacles the nodes bordering the regions enter
        (:attr:`held_by`; that scene's transport pose: 98 nodes, arm 1 at most 60 deg and arm
        2 at most 10 deg open, at every slew, bordered by the line's clearance and at its own
        slew also the cab's; RRT-Connect with 10 000 extensions found no path either);
        "_capped" when the hub is clear somewhere and a search of the second pass stopped at
        :attr:`.LatticeBudget.rerun_nodes` (not shown exhaustively)."""
        self.held_by = {}
        key = q.tobytes()
        held = "" if self._escapes.get(key) is not None else self._arms_hold.get(key, "")
        if held:
            return f"{side}_{held}"
        slews = [float(q[0])] + self._turn_slews(q, other_slew)
        hub = np.array([lattice.hub])
        if any(self._classify(lattice, hub, slew)[0] for slew in slews):
            return f"{side}_capped" if key in self._capped else side
        turned = np.tile(q, (len(slews), 1))
        turned[:, 0] = slews
        raised = lattice.configurations(np.repeat(lattice.hub, len(slews)), 0.0)
        raised[:, 0] = slews
        self.held_by = {"hub": self._inside_clearances(raised)}
        reached = [t for t in turned if self._slew_clear(q, t, LegCheck.SCREENED)]
        borders = []
        for t in reached:
            nodes = lattice.closed_region(self._entry_corners(lattice, t), lattice.hub,
                                          self._clear_steps(lattice, float(t[0])),
                                          self.budget.lattice.first_pass_nodes)
            if nodes is None:
                return f"{side}_hub"
            beyond = lattice.neighbours(nodes)
            borders.append(lattice.configurations(beyond[~np.isin(beyond, nodes)], float(t[0])))
        self.held_by["border"] = self._inside_clearances(np.vstack(borders))
        return f"{side}_enclosed"

    def _opens_at(self, lattice: PlanarLattice, q: np.ndarray, slew: float) -> bool:
        """Whether the chain ``q``'s arms would take to the hub with no obstacle in the scene
        (:meth:`.PlanarLattice.descent`, the same at every slew) is clear of the obstacles at
        ``slew``: where it is, the search there mostly follows it, for a few dozen nodes.

        :meth:`_chain_to_hub` searches such slews first.  Measured on the slowest plans of a
        fresh draw (``bench/results.md``): of the searches the node limit stopped, most had
        under 90 % of that chain clear; of those that found a chain in 5-25 ms, most had all of
        it clear.  Its nodes' verdicts are the search's own there (:meth:`_verdicts_at`).
        """
        key = q[1:].tobytes()
        if key not in self._free_chains:
            self._free_chains[key] = lattice.descent(lattice.cell_corners(q), lattice.hub)
        chain = self._free_chains[key]
        return chain is not None and bool(self._classify(lattice, chain, slew).all())

    def _classify(self, lattice: PlanarLattice, nodes: np.ndarray, slew: float) -> np.ndarray:
        """Whether each of ``nodes`` keeps every obstacle's clearance at ``slew``: the verdicts
        of :meth:`_verdicts_at`, those not yet known found now in one numpy call."""
        return self._verdicts_at(lattice, slew).clear(nodes)

    def _to_hub_directly(self, lattice: PlanarLattice, q: np.ndarray,
                         check: LegCheck) -> np.ndarray | None:
        """Waypoints from ``q`` to the hub at ``q``'s slew without the lattice: one straight leg,
        else staged (:meth:`.StagedPaths.staged_path`, arm group by arm group, outwards or
        inwards, unfolding from ``q`` or folding from the hub), the first that is clear; None
        when none is.  A goal in the open is reached so from the raised stretched boom, for a
        few leg checks instead of a lattice search (the transport starts of the hard scenes,
        whose chain out is prepared: see ``bench/TUNING.md``)."""
        hub = lattice.configurations(np.array([lattice.hub]), float(q[0]))[0]
        if self.check.is_clear(np.vstack((q, hub)), check):
            return np.vstack((q, hub))
        for outwards in (True, False):
            for path in (self.staged.staged_path(q, hub, outwards),
                         self.staged.staged_path(hub, q, outwards)[::-1]):
                if self.check.is_clear(path, check):
                    return path
        return None

    def _turn_slews(self, q: np.ndarray, other_slew: float) -> list[float]:
        """The slews :meth:`_slewed_to_hub` turns ``q`` to, in order: ``other_slew`` (the other
        end's), then :attr:`.LatticeBudget.turns_deg` from ``q``'s, within the limits, each at
        least a lattice step from ``q``'s slew and from those before it."""
        lo, hi = self.boom.joint_min[0], self.boom.joint_max[0]
        tried, slews = [float(q[0])], []
        for slew in [other_slew] + [q[0] + turn for turn in
                                    np.deg2rad(self.budget.lattice.turns_deg)]:
            slew = float(np.clip(slew, lo, hi))
            if min(abs(slew - t) for t in tried) >= math.radians(self.budget.lattice.step_deg):
                tried.append(slew)
                slews.append(slew)
        return slews

    def _slewed_to_hub(self, lattice: PlanarLattice, q: np.ndarray, slews: list[float],
                       cancelled: Cancelled, check: LegCheck, limit: int | None = None,
                       stopped: list[float] | None = None) -> np.ndarray | None:
        """When no chain leaves ``q`` at its own slew: slew ``q`` first, to each of ``slews``
        in turn (:meth:`_turn_slews`), and search the chain there; the waypoints from ``q``, or
        None.  Each search of at most ``limit`` nodes (:meth:`_to_hub`); the slews whose search
        the limit stopped are appended to ``stopped``.

        What an operator does when something overhead (a line above a building's edge) leaves no
        room to unfold where the boom stands: turn the folded boom away, unfold there.
        """
        for slew in slews:
            if cancelled():
                raise PlanCancelled
            turned = q.copy()
            turned[0] = slew
            if not self.check.is_clear(np.vstack((q, turned)), check):
                continue
            try:
                chain = self._to_hub(lattice, turned, cancelled, check, limit)
            except NodeLimitReached:
                if stopped is not None:
                    stopped.append(slew)
                continue
            if chain is not None:
                return np.vstack((q, chain))
        return None

    def _to_hub(self, lattice: PlanarLattice, q: np.ndarray, cancelled: Cancelled,
                check: LegCheck, limit: int | None = None) -> np.ndarray | None:
        """Clear waypoints from ``q`` over lattice nodes (at ``q``'s slew) to the hub.

        The search starts from the free corners of ``q``'s cell that the coarse screen lets a
        straight leg reach (the leg to the corner a chain starts at is then checked, and the
        search repeated without that corner when it fails) and only enters nodes clear of the
        scene's obstacles at that slew (numpy layer, each node checked once, together with up
        to :attr:`.LatticeBudget.lookahead` of the nodes one step beyond: 46 slow hard-scene
        plans, see ``bench/TUNING.md``); the chain's legs
        are checked here, those of a chain in one batch (:meth:`.PlanarLattice.search`
        searches again round the node a blocked leg led to).  :class:`NodeLimitReached` when
        ``limit`` nodes were classified before a chain was found or the search exhausted.

        A plan asks again for what it searched already when the lattice is tried for a second
        goal pose: the start's side is the same (a walled-in start's searches at every slew, a
        second time: 1.5 of a failed plan's 3 s); those answers are kept for the plan.
        """
        key = (q.tobytes(), check, limit)
        if key in self._searched:
            known = self._searched[key]
            if known is NodeLimitReached:
                raise NodeLimitReached
            return None if known is None else known.copy()
        try:
            chain = self._search_to_hub(lattice, q, cancelled, check, limit)
        except NodeLimitReached:
            self._searched[key] = NodeLimitReached
            raise
        self._searched[key] = None if chain is None else chain.copy()
        return chain

    def _search_to_hub(self, lattice: PlanarLattice, q: np.ndarray, cancelled: Cancelled,
                       check: LegCheck, limit: int | None) -> np.ndarray | None:
        """:meth:`_to_hub`'s search itself."""
        return self._search_chain(lattice, q, lattice.hub, cancelled, check, limit)

    def _search_chain(self, lattice: PlanarLattice, q: np.ndarray, target: int,
                      cancelled: Cancelled, check: LegCheck,
                      limit: int | None) -> np.ndarray | None:
        """Clear waypoints from ``q`` over lattice nodes at ``q``'s slew to the node ``target``
        (the hub's search, :meth:`_to_hub`; the meeting's, :meth:`_met_in_plane`)."""
        slew = float(q[0])
        sources = self._entry_corners(lattice, q)
        classified = [0]
        asked = np.zeros(lattice.size, dtype=bool)

        def clear_of_obstacles(nodes: np.ndarray) -> np.ndarray:
            # The node limit counts what this search asks about, with the nodes one step beyond
            # (see LatticeBudget.lookahead), known to the plan or not: a search runs the same
            # course with a probe's or an earlier search's verdicts at hand, only sooner.
            new = nodes[~asked[nodes]]
            if new.size:
                ahead = lattice.neighbours(new)
                new = sorted_unique(np.concatenate(
                    (new, ahead[~asked[ahead]][:self.budget.lattice.lookahead])))
                asked[new] = True
                classified[0] += new.size
                self._asked_nodes += new.size
                self._classify(lattice, new, slew)
            return self._classify(lattice, nodes, slew)

        def over_limit() -> bool:
            return limit is not None and classified[0] >= limit

        def stopped() -> bool:
            return cancelled() or over_limit()

        def first_blocked(legs: list[tuple[int, int]]) -> int | None:
            if cancelled():
                raise PlanCancelled
            return self.check.first_blocked([lattice.configurations(leg, slew) for leg in legs],
                                            check)

        def crossing_joints(leg: tuple[int, int]) -> tuple[int, ...] | None:
            return self._crossing_joints(lattice.configurations(leg, slew))

        while sources.size:     # the leg into the cell checked for the corner a chain takes
            chain = lattice.search(sources, target, admissible=clear_of_obstacles
                                   if self.collision.has_obstacles else None,
                                   first_blocked=first_blocked, cancelled=stopped,
                                   held_by=crossing_joints)
            if chain is None:
                if cancelled():
                    raise PlanCancelled
                if over_limit():
                    raise NodeLimitReached
                return None
            path = np.vstack((q, lattice.configurations(chain, slew)))
            if self.check.is_clear(path[:2], check):
                return path
            sources = sources[sources != chain[0]]
        return None

    def _crossing_joints(self, leg: np.ndarray) -> tuple[int, ...] | None:
        """The lattice joints between the two arms that cross along ``leg`` (two
        configurations) at the verification's samples (:meth:`.CollisionModel.plane_samples`),
        for the pair with the fewest; None when no two arms cross there.  A crossing depends on
        the interior angles between its two arms alone (:mod:`.collision`: the straddles are
        distances in the boom plane, the stack's rule asks the folds between them), and a
        step's samples on the joint it moves and how far: every leg of that step with those
        joints' indices crosses the same (:meth:`.PlanarLattice.search`)."""
        samples = self.collision.plane_samples(leg[0], leg[1], self.check.check_step)
        planar = planar_points(self.boom, samples)          # (once for every pair)
        crossing = [(j - i, k) for k, (i, j) in enumerate(self.collision.arm_pairs())
                    if self.collision.crossing_depth(samples, planar=planar,
                                                     pairs=np.array([k])).any()]
        if not crossing:
            return None
        i, j = self.collision.arm_pairs()[min(crossing)[1]]
        return tuple(range(int(i) + 1, int(j) + 1))      # (lattice axis = joint index - 1)


class SamplingPath:
    """Via-points found by RRT-Connect (:mod:`.rrt_connect`), shortcut."""

    name = "sampling"

    def __init__(self, boom: BoomGeometry, collision: CollisionModel, check: PathChecker,
                 extensions: int) -> None:
        self.search = RRTConnect(boom, collision, check.check_step)
        self.check = check
        self.extensions = extensions

    def shortlist(self, start: np.ndarray, configurations: np.ndarray,
                  indices: list[int]) -> list[int]:
        return list(indices)

    def find(self, start: np.ndarray, goal_q: np.ndarray, rng: np.random.Generator,
             cancelled: Cancelled) -> Found | None:
        found = self.search.search(start, goal_q, rng, self.extensions, cancelled)
        if cancelled():
            raise PlanCancelled
        if found is None:
            return None
        short = self.check.shortened(found)
        return short if short.verification.collision_free else None


def _into_cell(lattice: PlanarLattice, q: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """The free corners of ``q``'s lattice cell (nearest first) and the straight leg from ``q``
    to each, at ``q``'s slew: where a lattice search out of ``q`` may start."""
    corners = lattice.cell_corners(q)
    return corners, [np.vstack((q, node)) for node in lattice.configurations(corners, q[0])]


def _without_repeats(waypoints: np.ndarray) -> np.ndarray:
    """``waypoints`` without those that are the same pose as the one before (:func:`same_pose`:
    a search from a lattice node starts with it twice)."""
    keep = [0] + [k for k in range(1, len(waypoints))
                  if not same_pose(waypoints[k], waypoints[k - 1])]
    return waypoints[keep]


def same_pose(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two configurations are one waypoint (every joint within :data:`SAME_POSE`); the
    hub paths of a plan ask this thousands of times, where ``np.allclose`` took 30 us."""
    return float(np.max(np.abs(a - b))) <= SAME_POSE
