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

"""Checking joint paths (straight legs between waypoints) and cutting out the waypoints not needed.

Two strengths of check, named by :class:`LegCheck`:

* ``VERIFIED``: the whole path as the final verification sees it
  (:meth:`.CollisionModel.verify_legs`: crossings at ``check_step``, obstacles by FCL with
  conservative advancement), after the coarse numpy screen
  (:meth:`.CollisionModel.coarsely_refused`) has refused what it can for free.
* ``SCREENED``: the coarse screen's verdict alone, with arm crossings checked at
  :attr:`.SearchBudget.screen_crossing_steps` ``check_step`` apart
  (:meth:`.CollisionModel.crossing_paths`: the coarse samples let crossings midway along a
  lattice step through).  The lattice and shortcut legs ask hundreds of times per plan; their
  callers verify the path they end with and ask again with ``VERIFIED`` when that fails.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from .budget import SearchBudget
from .collision import CollisionModel, Verification
from .kinematics import in_limits


class LegCheck(enum.Enum):
    """How thoroughly a leg is checked (see the module docstring)."""

    SCREENED = "screened"
    VERIFIED = "verified"


@dataclass(frozen=True)
class Found:
    """A path (waypoints ``(m, n_joints)``, start and goal configuration included) and its
    verification."""

    waypoints: np.ndarray
    verification: Verification


class PathChecker:
    """Path checks of one collision model at one ``check_step``."""

    def __init__(self, collision: CollisionModel, check_step: float,
                 budget: SearchBudget) -> None:
        self.collision = collision
        self.check_step = check_step
        self.budget = budget

    def verify(self, waypoints: np.ndarray, pin: bool = False) -> Verification:
        """The straight legs through ``waypoints`` checked as one path
        (:meth:`.CollisionModel.verify_legs`; ``pin``: keep its legs as verified)."""
        return self.collision.verify_legs(waypoints, self.check_step, pin)

    def refused(self, paths: list[np.ndarray]) -> np.ndarray:
        """Which ``paths`` the coarse numpy screen refuses, in one batch (``(len(paths),)``)."""
        return self.collision.coarsely_refused(paths, self.check_step)

    def first_blocked(self, paths: list[np.ndarray], check: LegCheck) -> int | None:
        """Index of the first of ``paths`` (waypoints each) that is not clear, None when all are.

        All are screened in one numpy batch; with :attr:`LegCheck.VERIFIED` each path the screen
        lets through is then verified, in order, up to the first that fails.
        """
        verified = check is LegCheck.VERIFIED
        refused = self._screen_for(paths, check)
        for k, path in enumerate(paths):
            if refused[k] or (verified and not self.verify(path).collision_free):
                return k
        return None

    def _screen_for(self, paths: list[np.ndarray], check: LegCheck) -> np.ndarray:
        """The numpy pass before ``check``: the coarse screen alone where FCL verifies what it
        lets through (:attr:`LegCheck.VERIFIED`), with the arm crossings otherwise
        (:meth:`screened`)."""
        return self.refused(paths) if check is LegCheck.VERIFIED else self.screened(paths)

    def screened(self, paths: list[np.ndarray]) -> np.ndarray:
        """Which ``paths`` the coarse screen refuses or whose arms cross at
        :attr:`.SearchBudget.screen_crossing_steps`, in one batch each."""
        refused = self.refused(paths)
        standing = np.flatnonzero(~refused)
        if standing.size:
            refused[standing] = self.collision.crossing_paths(
                [paths[i] for i in standing],
                self.budget.screen_crossing_steps * self.check_step)
        return refused

    def is_clear(self, waypoints: np.ndarray, check: LegCheck) -> bool:
        """Whether one path is clear (:meth:`first_blocked`)."""
        return self.first_blocked([waypoints], check) is None

    def shortened(self, path: np.ndarray) -> Found:
        """``path`` shortcut on screened legs (:meth:`shortcut`) and verified; shortcut on
        verified legs when that fails (clear then if ``path`` was)."""
        short = self.shortcut(path, LegCheck.SCREENED)
        check = self.verify(short)
        if not check.collision_free:
            short = self.shortcut(path, LegCheck.VERIFIED)
            check = self.verify(short)
        return Found(short, check)

    def mended(self, path: np.ndarray) -> Found | None:
        """``path`` with each leg the verification refuses replaced by two legs through the
        leg's midpoint moved one way or the other in one arm joint, verified; None when some
        refused leg has no such detour.

        A lattice path on screened legs that fails the verification mostly fails on a leg or
        two that graze a clearance: a random building scene's path failed on three lattice
        steps 1-5 cm inside (a 20 kV line's 6.1 m, the cab's 0.3 m; their nodes keep
        :attr:`.LatticeBudget.margin` beyond).  The midpoints are tried the smallest move of
        :attr:`.SearchBudget.detour_deg` first (the least swerve of the boom), among equal
        moves by their numpy slack (the least distance less clearance), most first; those
        inside a clearance, beyond a joint limit or with arms crossing left out, the first
        :data:`DETOUR_TRIES` verified.  Each leg is verified alone and a path's verification
        is its legs' (:meth:`.CollisionModel.verify_legs`), so the verdict is composed from
        theirs.
        """
        kept, smallest = [path[0]], []
        for a, b in zip(path[:-1], path[1:]):
            leg = self.verify(np.vstack((a, b)))
            if not leg.collision_free:
                detour = self._detour(a, b)
                if detour is None:
                    return None
                middle, leg = detour
                kept.append(middle)
            if leg.min_clearance is not None:
                smallest.append(leg.min_clearance)
            kept.append(b)
        return Found(np.vstack(kept),
                     Verification(True, min(smallest) if smallest else None, None, ""))

    def _detour(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, Verification] | None:
        """The midpoint of :meth:`mended`'s detour round the leg ``a -> b`` and the detour's
        verification, or None."""
        boom = self.collision.boom
        joints = np.arange(1, a.size)
        moves = []
        for offset in np.radians(self.budget.detour_deg):
            for sign in (1.0, -1.0):
                move = np.zeros((joints.size, a.size))
                move[joints - 1, joints] = sign * offset
                moves.append(move)
        middles = (a + b) / 2.0 + np.vstack(moves)
        slack = (self.collision.obstacle_distances(middles, horizon=0.0)
                 - self.collision.clearances).min(axis=1, initial=np.inf)
        level = np.repeat(np.arange(len(self.budget.detour_deg)), 2 * joints.size)
        usable = (in_limits(boom, middles) & ~self.collision.self_collisions(middles)
                  & (slack > 0.0))
        order = np.lexsort((-slack, level))
        middles = middles[order[usable[order]]][:DETOUR_TRIES]
        detours = [np.vstack((a, middle, b)) for middle in middles]
        for middle, detour, refused in zip(middles, detours, self.refused(detours)):
            if not refused:
                verification = self.verify(detour)
                if verification.collision_free:
                    return middle, verification
        return None

    def shortcut(self, path: np.ndarray, check: LegCheck) -> np.ndarray:
        """Drop via-points whose neighbours can be joined by one clear leg.

        From each kept point: straight to the end when that leg is clear, else the farthest
        point a search over the rest finds joinable (a lattice path has dozens of points;
        trying every one from the end was quadratic in them).  The search narrows the stretch
        between the farthest point found joinable and the nearest found not by
        :data:`SHORTCUT_PROBES` legs a round, evenly spaced up to the nearest refused one and
        screened in one numpy batch.  Joinability along a path is not monotone (a path that
        bends round an obstacle comes back into view), and four probes a round land on a
        farther joinable point more often than bisection did: on the 220 paths the bench's
        hard plans shorten, the shortcut paths' durations 1.6 % shorter in as much screening
        time (in fewer, larger batches); the 550 hard and shipped plans' motion 1.35 % less.
        With ``VERIFIED`` a round's screened legs are verified from the farthest down to the
        first clear one.
        """
        kept = [path[0]]
        i, last = 0, len(path) - 1
        while i < last:
            low, high = i + 1, last             # low is joinable (a neighbour); j in [low, high]
            while low < high:
                probes = sorted({low + math.ceil((high - low) * k / SHORTCUT_PROBES)
                                 for k in range(1, SHORTCUT_PROBES + 1)})
                clear = self._joinable(path, i, probes, check)
                joined = [j for j, ok in zip(probes, clear) if ok]
                if joined:
                    low = joined[-1]
                refused = [j for j in probes if j > low]
                high = refused[0] - 1 if refused else high
            kept.append(path[low])
            i = low
        return np.vstack(kept)

    def _joinable(self, path: np.ndarray, i: int, targets: list[int],
                  check: LegCheck) -> list[bool]:
        """Whether the leg from ``path[i]`` to each of ``targets`` (ascending) is clear, screened
        in one batch; with ``VERIFIED`` the farthest screened-clear leg is verified first and
        the nearer ones only until one passes (nothing nearer matters to :meth:`shortcut`)."""
        legs = [np.vstack((path[i], path[j])) for j in targets]
        clear = [not r for r in self._screen_for(legs, check).tolist()]
        if check is LegCheck.VERIFIED:
            for k in reversed(range(len(legs))):
                if clear[k]:
                    if self.verify(legs[k]).collision_free:
                        break
                    clear[k] = False
        return clear


#: Detours round a refused leg :meth:`PathChecker.mended` verifies at most.
DETOUR_TRIES = 6
#: Legs :meth:`PathChecker.shortcut` screens a round when it narrows down the farthest joinable
#: point (the first round's farthest is the path's end).
SHORTCUT_PROBES = 4
