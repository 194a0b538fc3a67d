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

"""The planner: from the current configuration and an outlet goal to a verified trajectory.

Section 4's procedure (Fig. 3) with what a real boom needs around it, as one orchestrator
(:meth:`Planner.plan`) over four steps:

1. **Checks.**  Geometry rules out what no swarm can reach, fast: non-finite goals, goals beyond
   the reach, below the ground, or inside an obstacle's clearance (the outlet is on the last arm,
   so within ``clearance + link_radius`` of an obstacle is refused).
2. **Goal pose** (:mod:`.goal_pose`): the (improved) PSO of Eq. 14, warm-started around the
   start, damped least squares to <= 1 mm, settled along the goal's redundancy set; FCL confirms
   the clearances of the candidates.
3. **Path** (:mod:`.path_finder`): the direct leg, the staged unfolding an operator would use,
   a lattice path of the arm joints (:mod:`.lattice`), RRT-Connect (:mod:`.rrt_connect`), tried
   in a documented order; the whole path is checked with FCL at steps of at most
   ``check_step`` of boom motion.
4. **Timing** (:mod:`.trajectory`) and the result, or the reason there is none.

Search budgets are a :class:`.SearchBudget` passed in; the lattice comes from a
:class:`.LatticeStore` (by default the one the process shares).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .budget import SearchBudget
from .collision import CollisionModel, Verification
from .config import PlannerConfig
from .errors import GoalRejected, PlanCancelled
from .goal_pose import POSITION_TOLERANCE, GoalPoses, GoalPoseSearch
from .kinematics import outlet, potential_energy
from .lattice_cache import LatticeStore, shared_store
from .objectives import Fitness
from .path_finder import PathFinder
from .scene import Scene
from .trajectory import Trajectory, time_parameterise

__all__ = ["GoalRejected", "LIMIT_TOLERANCE", "POSITION_TOLERANCE", "PlanCancelled",
           "PlanResult", "Planner"]

#: Joint angles this far (rad) outside a limit still count as on it (sensor rounding).
LIMIT_TOLERANCE = 1e-6


@dataclass
class PlanResult:
    """Everything a caller needs to act on a plan, or to know why there is none."""

    success: bool
    message: str
    start: np.ndarray
    goal: np.ndarray
    joints: np.ndarray | None = None
    outlet: np.ndarray | None = None
    position_error: float | None = None
    min_clearance: float | None = None
    collision_free: bool = False
    plan_time: float = 0.0
    iterations: int = 0
    evaluations: int = 0
    objectives: dict[str, float] = field(default_factory=dict)
    potential_energy_change: float | None = None
    trajectory: Trajectory | None = None
    history: np.ndarray = field(default_factory=lambda: np.zeros(0))
    extras: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of ``boom-plan`` (angles in degrees, lengths in metres)."""
        def vec(a: np.ndarray | None, deg: bool = False) -> list[float] | None:
            if a is None:
                return None
            return [float(v) for v in (np.rad2deg(a) if deg else a)]
        traj = None
        if self.trajectory is not None:
            traj = {"t": vec(self.trajectory.t),
                    "joints_deg": [vec(row, deg=True) for row in self.trajectory.q]}
        return {
            "success": self.success,
            "message": self.message,
            "start_deg": vec(self.start, deg=True),
            "goal": vec(self.goal),
            "joints_deg": vec(self.joints, deg=True),
            "outlet": vec(self.outlet),
            "position_error_m": self.position_error,
            "min_clearance_m": self.min_clearance,
            "collision_free": self.collision_free,
            "plan_time_s": self.plan_time,
            "iterations": self.iterations,
            "evaluations": self.evaluations,
            "objectives": dict(self.objectives),
            "potential_energy_change_j": self.potential_energy_change,
            "duration_s": None if self.trajectory is None else self.trajectory.duration,
            "trajectory": traj,
            **self.extras,
        }


class Planner:
    """Plans outlet goals for one boom in one scene.

    ``budget`` bounds the searches (default :class:`.SearchBudget`); ``lattices`` is where the
    arm-joint lattice is kept (default: the store the process shares, so that every planner of
    the same boom and ground, e.g. one per obstacle update, builds it once).
    """

    def __init__(self, config: PlannerConfig, scene: Scene | None = None, *,
                 budget: SearchBudget | None = None,
                 lattices: LatticeStore | None = None) -> None:
        self.config = config
        self.boom = config.boom
        self.scene = scene or Scene()
        self.budget = budget or SearchBudget()
        self.lattices = lattices or shared_store()
        #: The collision model every check of this planner uses (clearances, crossings, FCL).
        self.collision = CollisionModel(self.boom, self.scene, config.collision)
        self.hydraulics = getattr(config, "hydraulics", None)
        self.goal_poses = GoalPoseSearch(self.boom, self.collision, config.pso, self.budget)
        self.paths = PathFinder(config, self.scene, self.collision, self.budget, self.lattices)

    def with_scene(self, scene: Scene) -> "Planner":
        """The same planner (config, budget, lattice store) in another scene."""
        return Planner(self.config, scene, budget=self.budget, lattices=self.lattices)

    def warm_up(self, cancelled: Callable[[], bool] | None = None) -> bool:
        """Build now what the first plan out of a wound-in pose would otherwise wait for: the
        arm-joint lattice of this boom and ground and its distances to the hub
        (:mod:`.lattice`, kept by the store for every later planner of the same boom and ground;
        loaded from the disk cache when it has it), and the lattice chain out of the transport
        pose in this scene (:meth:`.LatticePath.prepare`).  False when ``cancelled()`` stopped
        it (a goal came first; that plan builds it if it needs it)."""
        lattice = self.paths.lattice.lattice(cancelled)
        if lattice is None:
            return False
        lattice.distances_to(lattice.hub)
        return self.paths.lattice.prepare(self.boom.transport_pose, cancelled)

    def forget(self) -> None:
        """Drop what earlier plans left that a later plan may use: the leg verdicts
        (:meth:`.CollisionModel.forget`) and the distances to meeting targets of every lattice
        the store holds in memory (:meth:`.PlanarLattice.forget_maps`); the warm-up's pinned
        verdicts and chain and the maps kept for good stay.  For benchmarks, which time each
        plan from the same state: planning never needs it."""
        self.collision.forget()
        self.lattices.forget_maps()

    def fitness(self, start: np.ndarray, goal: np.ndarray) -> Fitness:
        """Eq. 14 from ``start`` to ``goal`` for this boom in this scene (Eq. 8 energy)."""
        return Fitness(self.boom, self.collision, self.config.weights, start, goal)

    def verify_path(self, waypoints: np.ndarray) -> Verification:
        """The straight joint legs through ``waypoints`` (``(m, n_joints)``) checked as one path
        by the rules every plan's path passes (:meth:`.CollisionModel.verify_legs`: arm
        crossings at ``trajectory.check_step``, obstacle clearances by FCL)."""
        return self.paths.check.verify(np.atleast_2d(np.asarray(waypoints, dtype=float)))

    # ---- checks ------------------------------------------------------------------------------
    def check_start(self, start: np.ndarray) -> np.ndarray:
        """The start as a float array; ValueError naming the joint when it is unusable."""
        start = np.asarray(start, dtype=float)
        if start.shape != (self.boom.n_joints,):
            raise ValueError(f"start has {start.size} joints; the boom has {self.boom.n_joints}")
        if not np.all(np.isfinite(start)):
            raise ValueError("start has a non-finite joint angle")
        outside = np.flatnonzero((start < self.boom.joint_min - LIMIT_TOLERANCE)
                                 | (start > self.boom.joint_max + LIMIT_TOLERANCE))
        if outside.size:
            i = int(outside[0])
            raise ValueError(f"start joint {self.boom.joint_names[i]} at "
                             f"{math.degrees(start[i]):.2f} deg is outside its limits "
                             f"[{math.degrees(self.boom.joint_min[i]):.1f}, "
                             f"{math.degrees(self.boom.joint_max[i]):.1f}]")
        return np.clip(start, self.boom.joint_min, self.boom.joint_max)

    def check_goal(self, goal: np.ndarray) -> np.ndarray:
        """Raise :class:`GoalRejected` for goals that geometry alone rules out."""
        goal = np.asarray(goal, dtype=float)
        if goal.shape != (3,):
            raise GoalRejected(f"a goal has 3 coordinates, got {goal.size}")
        if not np.all(np.isfinite(goal)):
            raise GoalRejected("goal has a non-finite coordinate")
        offset = goal - np.array([0.0, 0.0, self.boom.base_height])
        distance = float(np.linalg.norm(offset))
        if distance > self.boom.reach - 1e-6:
            raise GoalRejected(f"goal is {distance:.2f} m from the boom pivot, beyond the "
                               f"{self.boom.reach:.2f} m reach")
        radius = self.boom.link_radius
        for obstacle, d in zip(self.scene.obstacles, self.collision.point_distances(goal)):
            if obstacle.kind == "ground" and d < radius:
                raise GoalRejected(f"goal is {-(d - radius):.2f} m below the ground "
                                   f"({obstacle.name})" if d < 0 else
                                   f"goal is too close to the ground ({obstacle.name})")
            if d < obstacle.clearance + radius:
                raise GoalRejected(f"goal is inside the {obstacle.clearance:.2f} m clearance of "
                                   f"{obstacle.name} ({max(d - radius, 0.0):.2f} m from it)")
        return goal

    # ---- planning ----------------------------------------------------------------------------
    def plan(self, start: np.ndarray, goal: np.ndarray, seed: int = 0,
             cancelled: Callable[[], bool] | None = None) -> PlanResult:
        """Plan from ``start`` (rad, ``(n_joints,)``) to the outlet ``goal`` (m, boom_base).

        ``cancelled`` (polled every swarm iteration, before every candidate path and every
        extension of the via-point search) lets a caller pre-empt the plan, e.g. when a newer
        goal arrives; the result then says ``cancelled`` and carries no trajectory.
        """
        began = time.perf_counter()
        start = self.check_start(start)
        goal_in = np.asarray(goal, dtype=float)
        try:
            goal = self.check_goal(goal_in)
        except GoalRejected as exc:
            return PlanResult(False, str(exc), start, goal_in.copy(),
                              plan_time=time.perf_counter() - began)
        rng = np.random.default_rng(seed)
        fitness = self.fitness(start, goal)
        swarm = self.goal_poses.swarm(fitness, start, goal, rng, cancelled)
        result = PlanResult(False, "", start, goal, iterations=swarm.nit, history=swarm.history)
        try:
            if swarm.message == "cancelled":
                raise PlanCancelled
            self._finish(result, fitness, swarm, rng, cancelled)
        except PlanCancelled:
            result = PlanResult(False, "cancelled", start, goal, iterations=swarm.nit)
        result.plan_time = time.perf_counter() - began
        return result

    def _finish(self, result: PlanResult, fitness: Fitness, swarm: Any,
                rng: np.random.Generator, cancelled: Callable[[], bool] | None) -> None:
        """Goal pose, path and timing into ``result`` (or the reason there is none)."""
        start, goal = result.start, result.goal
        self.goal_poses.last_restart = None
        poses = self.goal_poses.candidates(fitness, swarm, start, goal, rng)
        result.evaluations = fitness.evaluations
        usable = poses.usable
        if not usable.any():
            best = int(np.argmin(poses.evaluation.fitness))
            self._describe(result, poses, best)
            measured = self.goal_poses.why_unreached()
            if poses.reaching.any():
                result.message = ("no configuration reaching the goal keeps the clearances "
                                  f"(or keeps the arms from crossing): {measured}")
            else:
                result.message = (f"no configuration reaches the goal feasibly: {measured}; "
                                  f"the best feasible candidate's outlet ends "
                                  f"{poses.errors.min():.3f} m from it")
            return
        goals, reason = self.goal_poses.verified(poses)
        if not goals:
            ranked = np.flatnonzero(usable)[np.argsort(poses.evaluation.fitness[usable])]
            self._describe(result, poses, int(ranked[0]))
            result.message = f"no configuration passed the FCL check ({reason})"
            return
        outcome = self.paths.to_goal(
            start, poses, goals, lambda: self.goal_poses.alternatives(fitness, start, goal, rng),
            rng, cancelled)
        result.evaluations = fitness.evaluations
        path = outcome.path
        if path is None:
            self._describe(result, poses, goals[0])
            verification = self.verify_path(np.vstack((start, poses.configurations[goals[0]])))
            tried = outcome.explanation(self.config.trajectory.path_search_extensions)
            result.message = (f"no collision-free path to the goal: {tried} (the direct motion "
                              f"to the best configuration: {verification.reason})")
            result.min_clearance = verification.min_clearance
            return
        waypoints = path.found.waypoints
        self._describe(result, path.poses, path.index)
        result.trajectory = time_parameterise(waypoints, self.config.trajectory, self.hydraulics)
        result.success = True
        result.collision_free = True
        result.min_clearance = path.found.verification.min_clearance
        result.message = ("reached" if len(waypoints) == 2 else
                          f"reached through {len(waypoints) - 2} via-point(s)")

    def _describe(self, result: PlanResult, poses: GoalPoses, index: int) -> None:
        q = poses.configurations[index]
        result.joints = q.copy()
        result.outlet = outlet(self.boom, q)
        result.position_error = float(poses.errors[index])
        result.objectives = poses.evaluation.at(index)
        result.potential_energy_change = float(potential_energy(self.boom, q)
                                               - potential_energy(self.boom, result.start))
