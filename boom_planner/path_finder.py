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

"""The path to a goal pose: which strategy (:mod:`.path_strategies`) for which goal pose, in order.

A plan has a few goal poses (the refined swarm candidates FCL confirmed, best Eq. 14 first) and,
drawn only when they are needed, other poses on the goal (:meth:`.GoalPoseSearch.alternatives`).
:meth:`PathFinder.attempts` lists (poses, which of them, strategy) in the order they are tried,
cheap before costly:

1. the candidates with a direct leg (then, from a wound-in start whose chain out the warm-up
   prepared, e.g. the transport pose among the truck's cab and outriggers, step 4 at once: all
   48 such plans of the hard scenes took the lattice, after 10-15 ms of alternatives);
2. the candidates with staged, hub and lift paths, unless the start is wound in
   (:meth:`.StagedPaths.wound_in`) or the candidate is wound in from the stretched boom: those
   paths unfold (fold) it the same ways and all failed on the scene goals that needed the
   lattice; from a wound-in start (not prepared) the lift paths alone
   (:class:`.LiftPaths`), which unfold nothing joint by joint;
3. the alternative poses with a direct leg, then the best :attr:`.SearchBudget.alternative_cheap`
   of them with staged paths (same rule);
4. the best :attr:`.SearchBudget.via_candidates` candidates with the lattice (of those more
   than half a lattice step apart: :meth:`PathFinder.distinct`);
5. staged paths for the candidates and alternatives left out in 2 and 3;
6. the lattice for the best alternative pose at another slew than the candidates'
   (:meth:`PathFinder.other_slews`), when no chain led into those;
7. the best :attr:`.SearchBudget.via_candidates` candidates with the sampling search (the best
   one alone when the lattice found the start walled in, none when its searches out of the
   start found no chain and stopped at their node limit: :meth:`PathFinder.to_goal`).

The first path found wins.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Callable, Iterator, Sequence

import numpy as np

from .budget import SearchBudget
from .collision import CollisionModel
from .config import PlannerConfig
from .goal_pose import GoalPoses
from .lattice_cache import LatticeStore
from .path_check import Found, PathChecker
from .path_strategies import (CARRIER_MEETING_SIDES, STACK_MEETING_SIDES, DirectLeg,
                              LatticePath, LiftPaths, PathStrategy, SamplingPath, StagedPaths)
from .scene import Scene


@dataclass(frozen=True)
class Attempt:
    """Try ``strategy`` towards ``poses.configurations[i]`` for each ``i`` of ``indices``."""

    poses: GoalPoses
    indices: list[int]
    strategy: PathStrategy


@dataclass(frozen=True)
class PathToGoal:
    """The path found, the goal poses it ends in and which of them."""

    poses: GoalPoses
    index: int
    found: Found


@dataclass
class PathOutcome:
    """What :meth:`PathFinder.to_goal` found, or what it tried: goal poses per strategy, and
    for the lattice where its exhaustive search found no chain (``LatticePath.blocked``)."""

    path: PathToGoal | None = None
    tried: dict[str, int] = field(default_factory=dict)
    lattice_blocked: list[str] = field(default_factory=list)
    #: For each side of :attr:`lattice_blocked`, the obstacles that held it
    #: (``LatticePath.held_by``), merged over the goal poses tried.
    lattice_held_by: dict[str, dict[str, list[str]]] = field(default_factory=dict)

    def note_lattice(self, side: str, held_by: dict[str, tuple[str, ...]]) -> None:
        """Record that the lattice stopped at ``side``, held by ``held_by``'s obstacles."""
        self.lattice_blocked.append(side)
        merged = self.lattice_held_by.setdefault(side, {})
        for part, names in held_by.items():
            known = merged.setdefault(part, [])
            known.extend(name for name in names if name not in known)

    def explanation(self, extensions: int) -> str:
        """The failure in words: each strategy, how many goal poses it was tried for, and what
        stopped it."""
        parts = []
        for name, text in (("direct", "direct legs"), ("lift", "lift-over paths"),
                           ("staged", "staged, hub and lift paths"),
                           ("lattice", "the arm-joint lattice"),
                           ("sampling", f"RRT-Connect ({extensions} extensions each)")):
            if not self.tried.get(name):
                continue
            part = f"{text} to {self.tried[name]} pose(s) blocked"
            if name == "lattice" and self.lattice_blocked:
                sides = sorted(set(self.lattice_blocked))
                part += (" (its search found no chain " +
                         " and ".join(self._side_text(side) for side in sides) + ")")
                if set(sides) & IN_PLANE_TRIED:
                    part += (", nor one from the start into the goal pose's arms at the start's "
                             "or the pose's slew")
                if set(sides) & STACK_MEETING_SIDES:
                    part += ", nor one through the boom folded into the stack on the slewing axis"
                if set(sides) & CARRIER_MEETING_SIDES:
                    part += (", nor one through a configuration both reach at their own slews "
                             "that turns clear between them")
            parts.append(part)
        return "; ".join(parts) or "no goal pose had a leg the screen let through"

    def _side_text(self, side: str) -> str:
        """:data:`LATTICE_SIDES`' text for ``side``, with the obstacles that held it named."""
        held = self.lattice_held_by.get(side, {})
        return LATTICE_SIDES[side].format(**{part: _clearances_of(held.get(part, []))
                                             for part in ("hub", "border")})


def _clearances_of(obstacles: list[str]) -> str:
    """The clearances of ``obstacles`` in words: "the clearance of a (x m)", "... of a (x m)
    or b (y m)"; "an obstacle's clearance" when none is known."""
    return ("the clearance of " + " or ".join(obstacles)) if obstacles else \
        "an obstacle's clearance"


#: The sides after which the lattice tried the meeting in one plane
#: (:meth:`.LatticePath._met_in_plane`).
IN_PLANE_TRIED = {"start", "start_hub", "start_capped", "goal", "goal_hub", "goal_capped"}
#: What a lattice failure side means, for :meth:`PathOutcome.explanation` ("{hub}", "{border}":
#: the clearances of the obstacles that held it, :attr:`.LatticePath.held_by`).
LATTICE_SIDES = {"start": "out of the start to the raised stretched boom, at the start's slew "
                          "and at each slew it could turn to",
                 "start_walled": "out of the start, whose own arms wall it in (every lattice "
                                 "configuration it reaches without two arms crossing was "
                                 "visited, with every obstacle ignored: none is the raised "
                                 "stretched boom, so no lattice motion leads into it either, "
                                 "nor did a finer search round the start find a way out to "
                                 "one that does; check the joint-angle readings)",
                 "start_tangled": "out of the start, which even with every obstacle ignored "
                                  "no search left for the raised stretched boom within its "
                                  "repairs of legs where two arms cross",
                 "start_hub": "out of the start: the raised stretched boom itself is inside "
                              "{hub} at the start's slew and at each slew it could turn to",
                 "start_enclosed": "out of the start: the raised stretched boom is inside "
                                   "{hub} at the start's slew and at each slew it could turn "
                                   "to, and the lattice configurations the start reaches there "
                                   "without entering a clearance are a closed region at each, "
                                   "all visited: the boom cannot leave this start without "
                                   "entering {border}",
                 "start_capped": "out of the start to the raised stretched boom, at the "
                                 "start's slew and at each slew it could turn to (at some of "
                                 "them the search stopped at its node limit, not exhausted)",
                 "goal": "from the goal pose to the raised stretched boom",
                 "goal_capped": "from the goal pose to the raised stretched boom (at some slews "
                                "the search stopped at its node limit, not exhausted)",
                 "goal_hub": "from the goal pose: the raised stretched boom itself is inside "
                             "{hub} at the pose's slew and at each slew it could turn to",
                 "goal_enclosed": "from the goal pose: the raised stretched boom is inside "
                                  "{hub} at the pose's slew and at each slew it could turn to, "
                                  "and the lattice configurations the pose reaches there "
                                  "without entering a clearance are a closed region at each, "
                                  "all visited, bordered by {border}",
                 "goal_walled": "from the goal pose, whose own arms wall it in",
                 "goal_tangled": "from the goal pose, which even with every obstacle ignored "
                                 "no search left within its repairs",
                 "turn": "whose slew at the raised stretched boom, raised upright or folded "
                         "into the stack on the slewing axis, is clear",
                 "verification": "whose legs pass the verification"}


class PathFinder:
    """Paths for one boom in one scene."""

    def __init__(self, config: PlannerConfig, scene: Scene, collision: CollisionModel,
                 budget: SearchBudget, lattices: LatticeStore) -> None:
        boom = config.boom
        self.check = PathChecker(collision, config.trajectory.check_step, budget)
        self.budget = budget
        self.direct = DirectLeg(self.check)
        self.staged = StagedPaths(boom, self.check, budget)
        self.lift = LiftPaths(self.staged)
        self.lattice = LatticePath(boom, collision, config.collision, scene, self.check,
                                   budget, lattices, self.staged)
        self.sampling = SamplingPath(boom, collision, self.check,
                                     config.trajectory.path_search_extensions)
        #: Every strategy, in the order :meth:`find` tries them (the staged paths include
        #: :attr:`lift`'s, which :meth:`attempts` tries alone for a wound-in start).
        self.strategies: tuple[PathStrategy, ...] = (self.direct, self.staged, self.lattice,
                                                     self.sampling)

    def find(self, start: np.ndarray, goal_q: np.ndarray, rng: np.random.Generator,
             strategies: Sequence[PathStrategy] | None = None,
             cancelled: Callable[[], bool] | None = None) -> Found | None:
        """A verified path from ``start`` to ``goal_q`` by the first of ``strategies`` (default
        :attr:`strategies`) that finds one, or None.  Raises :class:`.PlanCancelled` as soon as
        ``cancelled()`` is true."""
        stop = cancelled or (lambda: False)
        for strategy in self.strategies if strategies is None else strategies:
            found = strategy.find(start, goal_q, rng, stop)
            if found is not None:
                return found
        return None

    def to_goal(self, start: np.ndarray, candidates: GoalPoses, goals: list[int],
                alternatives: Callable[[], tuple[GoalPoses, list[int]]],
                rng: np.random.Generator, cancelled: Callable[[], bool] | None = None
                ) -> PathOutcome:
        """The first path :meth:`attempts` finds, or what was tried when every attempt failed.

        Once the lattice found no way out of the start for every goal pose it tried (its search
        found no chain out of the start, at the start's slew, at the pose's and at the turns, or
        the start's own arms hold it: a ``"start..."`` side for each in
        :attr:`PathOutcome.lattice_blocked`), the sampling search
        is tried towards one goal pose, not each: from a walled-in start it is the check at a
        finer resolution than the lattice's, which one search makes.  Measured: no path of the
        550 hard and shipped scene plans came from RRT-Connect; on the two walled-in starts
        among them the second search cost 110-190 ms of a plan that failed either way (timed
        alone: 490 -> 380 ms and 840 -> 660 ms).

        Once the lattice found no way out of the start for every goal pose it tried with a
        search that stopped at its node limit (each side ``"start_capped"``: the hub clear at
        some slew, no chain to it at the start's slew or the turns nor into the goal pose's
        arms, and the start's clear region at one of those slews larger than
        :attr:`.LatticeBudget.rerun_nodes` configurations), the sampling search is not tried:
        its extensions explore a few hundred configurations of that region.  Measured
        on random seeds 11-18 (3 200 plans): it ran after such starts in four plans, found
        nothing and cost 0.31-0.51 s of failures of 0.85-1.8 s; the three paths it found came
        after a start walled in by its own arms and after a search exhausted below its limit.
        """
        outcome = PathOutcome()
        self.lattice.new_plan()
        for attempt in self.attempts(start, candidates, goals, alternatives):
            configurations = attempt.poses.configurations
            name = attempt.strategy.name
            indices = attempt.indices
            sides = set(outcome.lattice_blocked)
            if attempt.strategy is self.sampling and sides and all(
                    side.startswith("start") for side in sides):     # (no way out of the start)
                if sides == {"start_capped"}:
                    continue
                indices = indices[:1]
            if attempt.strategy is self.lattice and attempt.poses is not candidates and not any(
                    side.startswith("goal") for side in sides):
                continue        # (only where the candidates' goal side stopped the lattice)
            if indices:
                outcome.tried[name] = outcome.tried.get(name, 0) + len(indices)
            for index in attempt.strategy.shortlist(start, configurations, indices):
                found = self.find(start, configurations[index], rng, (attempt.strategy,),
                                  cancelled)
                if found is not None:
                    outcome.path = PathToGoal(attempt.poses, index, found)
                    return outcome
                if attempt.strategy is self.lattice and self.lattice.blocked:
                    outcome.note_lattice(self.lattice.blocked, self.lattice.held_by)
        return outcome

    def attempts(self, start: np.ndarray, candidates: GoalPoses, goals: list[int],
                 alternatives: Callable[[], tuple[GoalPoses, list[int]]]) -> Iterator[Attempt]:
        """The attempts in the module docstring's order; ``alternatives()`` is called when the
        third is reached (so plans that need no other poses draw none)."""
        yield Attempt(candidates, goals, self.direct)
        wound = self.staged.wound_in(start)
        via = self.distinct(candidates, goals)[:self.budget.via_candidates]
        early = bool(wound) and self.lattice.prepared(start)
        if early:
            yield Attempt(candidates, via, self.lattice)
        elif wound:
            yield Attempt(candidates, goals, self.lift)

        def promising(poses: GoalPoses, indices: list[int]) -> list[int]:
            if wound or not indices:
                return []
            unwound = ~self.staged.wound_in(poses.configurations[indices], into=True)
            return list(itertools.compress(indices, unwound))

        hopeful = promising(candidates, goals)
        yield Attempt(candidates, hopeful, self.staged)
        others_poses, clear = alternatives()
        yield Attempt(others_poses, clear, self.direct)
        others = clear[:self.budget.alternative_cheap]
        hopeful_others = promising(others_poses, others)
        yield Attempt(others_poses, hopeful_others, self.staged)
        if not early:
            yield Attempt(candidates, via, self.lattice)
        yield Attempt(candidates, [i for i in goals if i not in hopeful], self.staged)
        yield Attempt(others_poses, [i for i in others if i not in hopeful_others], self.staged)
        yield Attempt(others_poses, self.other_slews(candidates, via, others_poses, clear),
                      self.lattice)
        yield Attempt(candidates, via, self.sampling)

    def distinct(self, poses: GoalPoses, indices: list[int]) -> list[int]:
        """``indices`` without the poses within half a lattice step
        (:attr:`.LatticeBudget.step_deg`) in every joint, slew included, of one before them:
        the poses the lattice and the sampling search are tried for.  Two such poses enter the
        lattice through the same cell at the same slew, and its searches for the second repeat
        the first's (a random line scene: the two best candidates of a goal 0.14 deg apart,
        each goal side searched at three slews to the second pass's node limit, 1.0 s each,
        before the lattice found a chain for a pose 180 deg away)."""
        apart = math.radians(self.budget.lattice.step_deg) / 2.0
        kept: list[int] = []
        for i in indices:
            gaps = np.abs(poses.configurations[kept] - poses.configurations[i])
            if not (gaps < apart).all(axis=1).any():
                kept.append(i)
        return kept

    def other_slews(self, candidates: GoalPoses, via: list[int], others: GoalPoses,
                    clear: list[int]) -> list[int]:
        """The best of the alternative poses ``clear`` whose slew is at least
        :attr:`.SearchBudget.other_slew_deg` from every lattice candidate's (``via``), for the
        lattice after its candidates' goal side found no chain (:meth:`to_goal`): a goal 18 m
        out on the far side of the slewing axis from a 132 kV line whose best poses all pointed
        at the line and folded back over the truck (no chain from them to the hub, nor a clear
        slew at their arms) was planned from the pose pointing at it (a random line scene)."""
        slews = candidates.configurations[via, 0]
        apart = math.radians(self.budget.other_slew_deg)
        return [i for i in clear
                if np.abs(others.configurations[i, 0] - slews).min(initial=math.inf) >= apart][:1]
