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

"""The goal pose: configurations that put the outlet on the goal, feasible and low in Eq. 14.

1. The (improved) PSO minimises Eq. 14 over the joint limits (:mod:`.pso`).  Beyond the paper,
   part of the swarm is warm-started around the current configuration with the slew already
   turned towards the goal (the nearer way round within the slew range; for goals near the truck
   part of the swarm faces away from them, to reach back over the slewing axis) and taken a few
   damped-least-squares steps towards it, so a small jog of the remote controller gives a small
   motion instead of a far-away solution (:meth:`GoalPoseSearch.initial_swarm`).
2. Damped least squares (:mod:`.refine`) takes the best few candidates to the goal (<= 1 mm);
   then every candidate *settles on the goal* (:meth:`GoalPoseSearch.settle`): it slides along
   the goal's redundancy set to lower Eq. 14's sub-objectives and tries leaving the joints that
   barely move where they are (Eq. 8 is an L1 norm).
3. When no candidate reaches the goal feasibly, many random poses are aimed at it and the best
   settle the same way (:meth:`GoalPoseSearch.restart`); the same draw gives the other goal
   poses a plan tries when no candidate has a path (:meth:`GoalPoseSearch.alternatives`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Callable

import numpy as np

from .budget import SearchBudget
from .collision import CollisionModel
from .config import BoomGeometry, PSOSettings
from .kinematics import outlet
from .objectives import Evaluation, Fitness
from .pso import PSOResult, minimise
from .refine import descend_on_goal, hold_small_changes, refine_position

#: A plan succeeds when the outlet ends within this distance of the goal (m).
POSITION_TOLERANCE = 1e-3
#: Candidates closer than this (rad, every joint) count as one.
DUPLICATE_TOLERANCE = 1e-3


@dataclass(frozen=True)
class GoalPoses:
    """Candidate goal configurations ``(k, n_joints)``, their outlet errors (m) and Eq. 14."""

    configurations: np.ndarray
    errors: np.ndarray
    evaluation: Evaluation

    @property
    def reaching(self) -> np.ndarray:
        """Which reach the goal within :data:`POSITION_TOLERANCE`."""
        return self.errors <= POSITION_TOLERANCE

    @property
    def usable(self) -> np.ndarray:
        """Which reach the goal and are feasible (clearances, no crossing, strict rule)."""
        return self.reaching & self.evaluation.feasible

    def joined(self, other: GoalPoses) -> GoalPoses:
        """These poses and ``other``'s, in that order (their evaluations as measured)."""
        return GoalPoses(np.vstack((self.configurations, other.configurations)),
                         np.concatenate((self.errors, other.errors)),
                         Evaluation(*(np.concatenate((getattr(self.evaluation, f.name),
                                                      getattr(other.evaluation, f.name)))
                                      for f in fields(Evaluation))))


class GoalPoseSearch:
    """Goal configurations for one boom in one scene."""

    def __init__(self, boom: BoomGeometry, collision: CollisionModel, pso: PSOSettings,
                 budget: SearchBudget) -> None:
        self.boom = boom
        self.collision = collision
        self.pso = pso
        self.budget = budget
        #: The random poses of the last :meth:`restart` (None before one).
        self.last_restart: GoalPoses | None = None

    def swarm(self, fitness: Fitness, start: np.ndarray, goal: np.ndarray,
              rng: np.random.Generator, cancelled: Callable[[], bool] | None) -> PSOResult:
        """The swarm over the joint limits from :meth:`initial_swarm`."""
        return minimise(fitness, self.boom.joint_min, self.boom.joint_max, self.pso, rng,
                        initial=self.initial_swarm(start, goal, rng), cancelled=cancelled)

    def candidates(self, fitness: Fitness, swarm: PSOResult, start: np.ndarray,
                   goal: np.ndarray, rng: np.random.Generator) -> GoalPoses:
        """The swarm's best and its :attr:`.SearchBudget.refined_candidates` best personal
        bests, refined onto the goal and settled; from :meth:`restart` when none of them
        reaches the goal feasibly."""
        order = np.argsort(swarm.personal_best_fitness)[:self.budget.refined_candidates]
        candidates = np.vstack((swarm.x[None, :], swarm.personal_best[order]))
        refined, _ = refine_position(self.boom, candidates, goal,
                                     tolerance=POSITION_TOLERANCE / 10.0)
        poses = self.settle(fitness, refined, start, goal)
        if not poses.usable.any():
            poses = self.restart(fitness, start, goal, rng)
        return poses

    def settle(self, fitness: Fitness, q: np.ndarray, start: np.ndarray,
               goal: np.ndarray) -> GoalPoses:
        """Settle configurations already on (or near) the goal: descend along the goal's
        redundancy set (:func:`.descend_on_goal`), hold the joints that barely move
        (:func:`.hold_small_changes`), and measure the result."""
        tolerance = POSITION_TOLERANCE / 10.0
        q = descend_on_goal(self.boom, fitness, q, goal, tolerance=tolerance)
        q = hold_small_changes(self.boom, fitness, q, start, goal, tolerance=tolerance)
        errors = np.linalg.norm(outlet(self.boom, q) - goal, axis=-1)
        return GoalPoses(q, errors, fitness.evaluate(q))

    def random_poses(self, fitness: Fitness, start: np.ndarray, goal: np.ndarray,
                     rng: np.random.Generator, count: int | None = None,
                     arcs: bool = True) -> GoalPoses:
        """``count`` (default :attr:`.SearchBudget.restart_seeds`) random poses (slew at or
        away from the goal; the first ones the evenly bent arcs of :func:`arc_poses` unless not
        ``arcs``), :attr:`.SearchBudget.restart_iterations` damped-least-squares steps onto
        it."""
        lower, upper = self.boom.joint_min, self.boom.joint_max
        count = self.budget.restart_seeds if count is None else count
        seeds = lower + rng.random((count, self.boom.n_joints)) * (upper - lower)
        seeds[:, 0] = self.goal_slews(start, goal, count)
        if arcs:
            bent = arc_poses(self.boom, goal, self.goal_slew(start, goal))
            seeds[:len(bent)] = bent[:count]
        refined, errors = refine_position(self.boom, seeds, goal,
                                          tolerance=POSITION_TOLERANCE / 10.0,
                                          iterations=self.budget.restart_iterations)
        return GoalPoses(refined, errors, fitness.evaluate(refined))

    def restart(self, fitness: Fitness, start: np.ndarray, goal: np.ndarray,
                rng: np.random.Generator) -> GoalPoses:
        """When no swarm candidate reaches the goal feasibly: random poses aimed at the goal.

        Goals that need an unusual pose (near the slewing axis, tightly folded) can lie outside
        what a warm-started swarm explores; a broad batch of random configurations, aimed at the
        goal and refined (vectorised), finds them, and the best few settle on the goal; the
        next few when none of them does, for up to :attr:`.SearchBudget.restart_rounds` rounds
        (a goal high above the truck that most poses reach only with arms near crossing).
        When none of them reaches the goal feasibly, :attr:`.SearchBudget.restart_more_seeds`
        more are aimed at it first: a goal 28 m up and 17.5 m from the slewing axis (a random
        building scene) is reached only with arm 1 at 74-88 deg, the boom nearly stretched and
        the last arm folded; 16 of 8 192 random poses reach it, none of the first 256, and the
        plan failed with "best outlet error 24.3 m" although such a pose keeps every clearance.
        A goal 25 m up and 6.8 m from the slewing axis (a random tank scene): 132 of the first
        256 reached it, every one with two arms crossing or nearly, and the plan failed.  Not
        for :meth:`alternatives`: the plan has goal poses there already, only no path to them.
        """
        poses = self.random_poses(fitness, start, goal, rng)
        if not poses.usable.any() and self.budget.restart_more_seeds:
            poses = poses.joined(self.random_poses(fitness, start, goal, rng,
                                                   self.budget.restart_more_seeds, arcs=False))
        self.last_restart = poses
        order = np.argsort(poses.evaluation.fitness)
        size = self.budget.refined_candidates
        for begin in range(0, size * self.budget.restart_rounds, size):
            settled = self.settle(fitness, poses.configurations[order[begin:begin + size]],
                                  start, goal)
            if settled.usable.any():
                break
        return settled

    def why_unreached(self) -> str:
        """What the last :meth:`restart`'s random poses measured, for a plan whose goal no
        candidate reaches feasibly: how many reached the goal at all, and what kept those from
        being goal poses (arms crossing or within ``collision.self_clearance`` of crossing, the
        goal-pose rule; an obstacle's clearance)."""
        poses = self.last_restart
        if poses is None:
            return ""
        reached = np.flatnonzero(poses.reaching)
        text = (f"of {len(poses.errors)} random poses aimed at it, {len(reached)} reached it "
                f"within {POSITION_TOLERANCE * 1e3:g} mm")
        if not reached.size:
            return text
        q = poses.configurations[reached]
        crossing = self.collision.crossing_depth(q, strict=True) > 0.0
        inside = ~crossing & ~poses.evaluation.feasible[reached]
        return (text + f": {int(crossing.sum())} with arms crossing or within "
                f"{self.collision.settings.self_clearance:g} m of crossing, {int(inside.sum())} "
                "inside an obstacle's clearance")

    def alternatives(self, fitness: Fitness, start: np.ndarray, goal: np.ndarray,
                     rng: np.random.Generator) -> tuple[GoalPoses, list[int]]:
        """Other goal poses for a plan whose candidates have no path: random poses refined onto
        the goal, usable and FCL-clear, the best :attr:`.SearchBudget.alternative_candidates`
        in Eq. 14 order (indices into the returned poses)."""
        poses = self.random_poses(fitness, start, goal, rng)
        usable = np.flatnonzero(poses.usable)
        ranked = usable[np.argsort(poses.evaluation.fitness[usable])]
        best = ranked[:self.budget.alternative_candidates]
        clear = [int(i) for i in best[self.collision.is_clear(poses.configurations[best])]]
        return poses, clear

    def verified(self, poses: GoalPoses) -> tuple[list[int], str]:
        """The usable poses, best Eq. 14 first, without near-duplicates
        (:data:`DUPLICATE_TOLERANCE`), that FCL confirms clear; and the reason of the last
        one it refused ("" when none)."""
        ok = poses.usable
        ranked = np.flatnonzero(ok)[np.argsort(poses.evaluation.fitness[ok])]
        goals: list[int] = []
        reason = ""
        q = poses.configurations
        clear = self.collision.is_clear(q[ranked]) if ranked.size else np.zeros(0, bool)
        for index, passed in zip(ranked, clear):   # (verify's rules, all in one batch)
            if any(np.abs(q[index] - q[g]).max() < DUPLICATE_TOLERANCE for g in goals):
                continue
            if passed:
                goals.append(int(index))
            else:
                reason = self.collision.verify(q[index][None, :]).reason
        return goals, reason

    def goal_slew(self, start: np.ndarray, goal: np.ndarray, behind: bool = False) -> float:
        """Slew angle that points the boom plane at the goal, the shorter way within limits.

        ``behind``: the opposite azimuth, the boom plane pointing away from the goal, which the
        outer arms reach by folding back over the slewing axis (for goals near the truck often
        the smaller motion).
        """
        if math.hypot(goal[0], goal[1]) < 1e-6:
            return float(start[0])
        azimuth = math.atan2(goal[1], goal[0]) + (math.pi if behind else 0.0)
        lo, hi = self.boom.joint_min[0], self.boom.joint_max[0]
        options = [azimuth + k * 2.0 * math.pi for k in range(-2, 3)]
        options = [a for a in options if lo <= a <= hi] or [float(np.clip(azimuth, lo, hi))]
        return min(options, key=lambda a: abs(a - start[0]))

    def goal_slews(self, start: np.ndarray, goal: np.ndarray, count: int,
                   warm: int = 0) -> np.ndarray:
        """``count`` slews pointing the boom plane at the goal or away from it (:meth:`goal_slew`).

        Away only when the goal is within :attr:`.SearchBudget.behind_reach_share` of what the
        arms after arm 1 reach from its top (arm 1 stands at most vertical; a goal behind is
        reached by folding the later arms back over the slewing axis).  Then the first ``warm``
        slews (the swarm's share around the start) take whichever side is nearer the start's
        slew, so the start's own neighbourhood is what they sample, and every
        :attr:`.SearchBudget.behind_every`-th of the others points away.
        """
        ahead = self.goal_slew(start, goal)
        slews = np.full(count, ahead)
        top = np.array([0.0, 0.0, self.boom.base_height + self.boom.arm_lengths[0]])
        folded_reach = float(np.sum(self.boom.arm_lengths[1:]))
        if np.linalg.norm(goal - top) > self.budget.behind_reach_share * folded_reach:
            return slews
        behind = self.goal_slew(start, goal, behind=True)
        if abs(behind - start[0]) < abs(ahead - start[0]):
            slews[:warm] = behind
        every = self.budget.behind_every
        slews[warm + every - 1::every] = behind
        return slews

    def initial_swarm(self, start: np.ndarray, goal: np.ndarray,
                      rng: np.random.Generator) -> np.ndarray:
        """Warm start: a share of the swarm around the start, the rest spread over the limits.

        Every particle starts with a slew that points the boom plane at the goal or directly away
        from it (:meth:`goal_slews`; the goal's azimuth fixes the plane, the arms are what the
        swarm optimises), so the swarm weighs reaching forward against folding back over the
        axis.  The warm share (its first particle the start's arms) samples around the current
        arm angles; the others are drawn uniformly (one of them is the boom stretched out towards
        the goal).  All are moved :attr:`.SearchBudget.seed_projection_steps` damped-least-squares
        steps towards the goal: the warm ones become the smallest motions that reach it (DLS
        steps are minimum-norm), and even a goal at the edge of the reach, seen from the folded
        transport pose, starts the swarm near configurations that reach it.
        """
        settings = self.pso
        n, dim = settings.particles, self.boom.n_joints
        lower, upper = self.boom.joint_min, self.boom.joint_max
        swarm = lower + rng.random((n, dim)) * (upper - lower)
        warm = int(round(settings.warm_start_fraction * n))
        if warm:
            spread = math.radians(settings.warm_start_spread_deg)
            swarm[:warm] = start + rng.normal(0.0, spread, (warm, dim))
            swarm[0] = start
        swarm[:, 0] = self.goal_slews(start, goal, n, warm)
        if warm < n:
            swarm[warm] = self.stretched_towards(start, goal)
        swarm = np.clip(swarm, lower, upper)
        swarm, _ = refine_position(self.boom, swarm, goal,
                                   iterations=self.budget.seed_projection_steps)
        return swarm

    def stretched_towards(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The boom straight (interior angles 180 deg) with arm 1 pointing at the goal."""
        q = np.full(self.boom.n_joints, math.pi)
        q[0] = self.goal_slew(start, goal)
        q[1] = math.atan2(goal[2] - self.boom.base_height, math.hypot(goal[0], goal[1]))
        return np.clip(q, self.boom.joint_min, self.boom.joint_max)


#: Bends (rad, per interior joint) :func:`arc_poses` scans for the one whose chord fits.
ARC_BENDS = np.linspace(0.0, math.radians(60.0), 121)


def arc_poses(boom: BoomGeometry, goal: np.ndarray, slew: float) -> np.ndarray:
    """Poses whose arms bend evenly, by the same angle at every interior joint, so that the
    chord from the arm-1 pivot to the outlet has the goal's length and points at it: bent
    downwards (interior angles below 180 deg) and upwards, clipped to the limits; none for a
    goal beyond the stretched boom or nearer than the most bent arc of :data:`ARC_BENDS`.

    A goal near the edge of the reach needs the boom almost stretched, where damped least
    squares from random poses mostly stalls: a hard tank goal 38 m out and 27 m up
    (``tank_behind``, case 5) was reached by 5 of 256 random poses with any slew and by none of
    the 256 the restart aims at it, so its plan failed with "best outlet error 40.6 m".  An
    arc within the limits ends within centimetres of the goal (the scan's 0.5 deg steps,
    interpolated), one clipped to them metres off (that goal: 4.6 m, arm 1 at 90 deg); the
    restart's steps take it the rest of the way (that goal is planned).
    """
    height = float(goal[2]) - boom.base_height
    radius = math.hypot(float(goal[0]), float(goal[1]))
    reach = math.hypot(radius, height)
    lengths = np.asarray(boom.arm_lengths, dtype=float)
    turns = np.arange(len(lengths))
    chords = (lengths * np.exp(-1j * np.outer(ARC_BENDS, turns))).sum(axis=1)   # complex (R, z)
    fits = np.flatnonzero(np.abs(chords) <= reach)
    if reach >= np.abs(chords[0]) or not fits.size:
        return np.zeros((0, boom.n_joints))
    k = int(fits[0])                       # >= 1: between the bends k - 1 and k, linearly
    longer, shorter = np.abs(chords[k - 1]), np.abs(chords[k])
    bend = ARC_BENDS[k - 1] + (ARC_BENDS[k] - ARC_BENDS[k - 1]) * (longer - reach) / (
        longer - shorter)
    poses = []
    for sign in (1.0, -1.0):
        chord = (lengths * np.exp(-1j * sign * bend * turns)).sum()
        q = np.empty(boom.n_joints)
        q[0] = slew
        q[1] = math.atan2(height, radius) - float(np.angle(chord))
        q[2:] = math.pi - sign * bend
        poses.append(np.clip(q, boom.joint_min, boom.joint_max))
    return np.array(poses)
