"""The planner: from the current configuration and an outlet goal to a verified trajectory.

Section 4's procedure (Fig. 3) with what a real boom needs around it:

1. Geometry rules out what no swarm can reach, fast: non-finite goals, goals beyond the reach,
   below the ground, or inside an obstacle's clearance (the outlet is on the last arm, so within
   ``clearance + link_radius`` of an obstacle is refused).
2. The (improved) PSO minimises Eq. 14 over the joint limits.  Beyond the paper, part of the swarm
   is warm-started around the current configuration with the slew already turned towards the goal
   (the nearer way round within the slew range; for goals near the truck part of the swarm faces
   away from them, to reach back over the slewing axis) and taken a few damped-least-squares steps
   towards it, so a small jog of the remote controller gives a small motion instead of a
   far-away solution.
3. Damped least squares (:mod:`.refine`) takes the best few candidates to the goal (<= 1 mm),
   slides them along the goal's redundancy set to lower Eq. 14's sub-objectives and tries
   leaving the joints that barely move where they are (Eq. 8 is an L1 norm); the best
   feasible one wins, and FCL confirms its clearances.
4. :mod:`.trajectory` times the motion; the whole path is checked with FCL at steps of at most
   ``check_step`` of boom motion.  Where the direct path collides, the staged unfolding an
   operator would use is tried, then a lattice path of the arm joints out to the raised
   stretched boom and in again (:mod:`.roadmap`, for booms wound round their own base), then a
   sampling search for via-points, or the plan fails with the reason.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator

import numpy as np

from .collision import CollisionModel, Verification
from .config import PlannerConfig
from .kinematics import outlet, potential_energy
from .objectives import Evaluation, Fitness, energy_eq8
from .path_search import PathSearch
from .pso import PSOResult, minimise
from .refine import descend_on_goal, hold_small_changes, refine_position
from .roadmap import PlanarLattice, planar_lattice
from .scene import Scene
from .trajectory import Trajectory, check_samples, time_parameterise

#: A plan succeeds when the outlet ends within this distance of the goal (m).
POSITION_TOLERANCE = 1e-3
#: Joint angles this far (rad) outside a limit still count as on it (sensor rounding).
LIMIT_TOLERANCE = 1e-6
#: Damped-least-squares steps that move the whole initial swarm towards the goal.
SEED_PROJECTION_STEPS = 4
#: Every this many particles (and random poses) one points away from the goal (a goal near the
#: truck is often reached with less motion by folding back over the slewing axis) ...
BEHIND_EVERY = 4
#: ... when the goal lies within this share of the folded-back reach.  Half the swarm behind cost
#: the far low goal beyond the power line (test_power_line_clearance_is_kept_over_the_path) its
#: feasible poses: 16 of 128 forward random poses reach it, one of them clear of the line.
BEHIND_REACH_SHARE = 0.8
#: Candidates (best personal bests) refined after the swarm, besides the best.  6 -> 3 cost no
#: success on 400 random goals or the three scenes (50 goals each) and 2-3 ms per plan.
REFINED_CANDIDATES = 3
#: Random poses refined when no swarm candidate reaches the goal feasibly ...
RESTART_SEEDS = 256
#: ... in this many damped-least-squares steps.  On 20 power-line goals 40 steps brought 135
#: of the 256 onto the goal in 22 ms, 15 steps 127 in 9 ms (the rest make no headway).
RESTART_ITERATIONS = 15
#: Candidates closer than this (rad, every joint) count as one.
DUPLICATE_TOLERANCE = 1e-3
#: Elevations of arm 1 (deg) of the stretched boom when the goal's own elevation does not do.
HUB_ELEVATIONS = (45.0, 70.0)
#: Elevations of arm 1 (share of its range) tried for the lift-over path.
LIFT_ELEVATIONS = (0.6, 0.8, 1.0)
#: Other goal configurations tried with a direct leg when no candidate has a path ...
ALTERNATIVE_CANDIDATES = 12
#: ... and the best of them with cheap paths (~8 ms each on the 46 m boom).  12 -> 4 cost none
#: of the 150 scene goals; those that then need the lattice: ~300 -> ~240 ms.
ALTERNATIVE_CHEAP = 4
#: Goal configurations for which the (costlier) sampling search is tried.
VIA_CANDIDATES = 2
#: Configurations whose joints all differ by at most this (rad) are one waypoint.
SAME_POSE = 1e-9
#: Hub and lift paths screened together (numpy) before their full checks, in order.
SCREEN_BATCH = 8
#: Arm crossings of the legs :meth:`Planner.first_blocked` screens without ``exact`` are
#: checked this many ``check_step`` apart.  At the coarse screen's 20, lattice legs let
#: crossings midway through; at 10 and 4 none of the 3 800 legs that passed on the scene goals
#: crossed, and 4 costs a quarter of 1 (which took half the time of a screened leg).
SCREEN_CROSSING_STEPS = 4
#: The ways :meth:`Planner.find_path` looks for a path, in its order.
PATH_WAYS = ("direct", "cheap", "lattice", "sampling")


class GoalRejected(ValueError):
    """A goal that geometry alone rules out; the message says why."""


class PlanCancelled(Exception):
    """The caller's ``cancelled()`` said stop (a newer goal, an emergency stop)."""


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
    """Plans outlet goals for one boom in one scene."""

    def __init__(self, config: PlannerConfig, scene: Scene | None = None) -> None:
        self.config = config
        self.boom = config.boom
        self.scene = scene or Scene()
        self.collision = CollisionModel(self.boom, self.scene, config.collision)
        self.hydraulics = getattr(config, "hydraulics", None)
        # Which joints stand at the goal after each stage of :meth:`staged_path` (the start's
        # row first), outwards and inwards: slew and arm 1 together, then one arm joint each.
        arms = list(range(2, self.boom.n_joints))
        self._stages = []
        for order in (arms, arms[::-1]):
            stages = np.zeros((len(order) + 2, self.boom.n_joints), dtype=bool)
            stages[1:, :2] = True
            for row, joint in enumerate(order, start=2):
                stages[row:, joint] = True
            self._stages.append(stages)

    def with_scene(self, scene: Scene) -> "Planner":
        return Planner(self.config, scene)

    def warm_up(self, cancelled: Callable[[], bool] | None = None) -> bool:
        """Build now what the first plan out of a wound-in pose would otherwise wait for: the
        arm-joint lattice of this boom and ground and its distances to the hub
        (:mod:`.roadmap`, ~3 s, kept for every later planner of the same boom and ground).
        False when ``cancelled()`` stopped it (a goal came first; that plan builds it if it
        needs it)."""
        lattice = planar_lattice(self.boom, self.config.collision, self.scene, cancelled)
        if lattice is None:
            return False
        lattice.distances_to(lattice.hub)
        return True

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
        swarm = minimise(fitness, self.boom.joint_min, self.boom.joint_max, self.config.pso, rng,
                         initial=self.initial_swarm(start, goal, rng), cancelled=cancelled)
        try:
            if swarm.message == "cancelled":
                raise PlanCancelled
            result = self._finish(start, goal, fitness, swarm, rng, cancelled)
        except PlanCancelled:
            return PlanResult(False, "cancelled", start, goal, iterations=swarm.nit,
                              plan_time=time.perf_counter() - began)
        result.plan_time = time.perf_counter() - began
        return result

    def fitness(self, start: np.ndarray, goal: np.ndarray) -> Fitness:
        measure = energy_eq8
        if self.hydraulics is not None and self.config.params.get(
                "weights.energy_measure") == "oil_volume":
            measure = self.hydraulics.oil_volume_between
        return Fitness(self.boom, self.collision, self.config.weights, start, goal, measure)

    def goal_slew(self, start: np.ndarray, goal: np.ndarray, behind: bool = False) -> float:
        """Slew angle that points the boom plane at the goal, the shorter way within limits.

        ``behind``: the opposite azimuth, the boom plane pointing away from the goal, which the
        outer arms reach by folding back over the slewing axis.  For goals
        near the truck that is often the smaller motion: measured on 25 random 46 m goals, SLSQP
        (energy alone) found a solution behind in 8, with Eq. 8 energy 0.6-1.7 rad against
        3.2-4.8 rad in front.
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

        Away only when the goal is within :data:`BEHIND_REACH_SHARE` of what the arms after arm 1
        reach from its top (arm 1 stands at most vertical; a goal behind is reached by folding
        the later arms back over the slewing axis).  Then the first ``warm`` slews (the swarm's
        share around the start) take whichever side is nearer the start's slew, so the start's
        own neighbourhood is what they sample, and every :data:`BEHIND_EVERY`-th of the others
        points away.
        """
        ahead = self.goal_slew(start, goal)
        slews = np.full(count, ahead)
        top = np.array([0.0, 0.0, self.boom.base_height + self.boom.arm_lengths[0]])
        folded_reach = float(np.sum(self.boom.arm_lengths[1:]))
        if np.linalg.norm(goal - top) > BEHIND_REACH_SHARE * folded_reach:
            return slews
        behind = self.goal_slew(start, goal, behind=True)
        if abs(behind - start[0]) < abs(ahead - start[0]):
            slews[:warm] = behind
        slews[warm + BEHIND_EVERY - 1::BEHIND_EVERY] = behind
        return slews

    def initial_swarm(self, start: np.ndarray, goal: np.ndarray,
                      rng: np.random.Generator) -> np.ndarray:
        """Warm start: a share of the swarm around the start, the rest spread over the limits.

        Every particle starts with a slew that points the boom plane at the goal or directly away
        from it (:meth:`goal_slews`; the goal's azimuth fixes the plane, the arms are what the
        swarm optimises), so the swarm weighs reaching forward against folding back over the
        axis.  The warm share (its first particle the start's arms) samples around the current
        arm angles; the others are drawn uniformly (one of them is the boom stretched out towards
        the goal).  All are moved a few damped-least-squares steps towards the goal: the warm
        ones become the smallest motions that reach it (DLS steps are minimum-norm), and even a
        goal at the edge of the reach, seen from the folded transport pose, starts the swarm
        near configurations that reach it.
        """
        settings = self.config.pso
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
        swarm, _ = refine_position(self.boom, swarm, goal, iterations=SEED_PROJECTION_STEPS)
        return swarm

    def stretched_towards(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The boom straight (interior angles 180 deg) with arm 1 pointing at the goal."""
        q = np.full(self.boom.n_joints, math.pi)
        q[0] = self.goal_slew(start, goal)
        q[1] = math.atan2(goal[2] - self.boom.base_height, math.hypot(goal[0], goal[1]))
        return np.clip(q, self.boom.joint_min, self.boom.joint_max)

    def _finish(self, start: np.ndarray, goal: np.ndarray, fitness: Fitness, swarm: PSOResult,
                rng: np.random.Generator,
                cancelled: Callable[[], bool] | None = None) -> PlanResult:
        order = np.argsort(swarm.personal_best_fitness)[:REFINED_CANDIDATES]
        candidates = np.vstack((swarm.x[None, :], swarm.personal_best[order]))
        refined, errors = refine_position(self.boom, candidates, goal,
                                          tolerance=POSITION_TOLERANCE / 10.0)
        refined = descend_on_goal(self.boom, fitness, refined, goal,
                                  tolerance=POSITION_TOLERANCE / 10.0)
        refined = hold_small_changes(self.boom, fitness, refined, start, goal,
                                     tolerance=POSITION_TOLERANCE / 10.0)
        errors = np.linalg.norm(outlet(self.boom, refined) - goal, axis=-1)
        evaluation = fitness.evaluate(refined)
        ok = (errors <= POSITION_TOLERANCE) & evaluation.feasible
        if not ok.any():
            refined, errors, evaluation = self._restart(start, goal, fitness, rng)
            ok = (errors <= POSITION_TOLERANCE) & evaluation.feasible
        base = PlanResult(False, "", start, goal, iterations=swarm.nit,
                          history=swarm.history)
        base.evaluations = fitness.evaluations
        if not ok.any():
            best = int(np.argmin(evaluation.fitness))
            self._describe(base, refined[best], evaluation, best, errors[best])
            if (errors <= POSITION_TOLERANCE).any():
                base.message = ("no configuration reaching the goal keeps the clearances "
                                "(or keeps the arms from crossing)")
            else:
                base.message = (f"no configuration reaches the goal: best outlet error "
                                f"{errors.min():.3f} m within the joint limits")
            return base
        ranked = np.flatnonzero(ok)[np.argsort(evaluation.fitness[ok])]
        goals: list[int] = []
        reason = ""
        for index in ranked:
            if any(np.abs(refined[index] - refined[g]).max() < DUPLICATE_TOLERANCE for g in goals):
                continue
            final = self.collision.verify(refined[index][None, :])
            if final.collision_free:
                goals.append(int(index))
            else:
                reason = final.reason
        if not goals:
            self._describe(base, refined[ranked[0]], evaluation, int(ranked[0]),
                           errors[ranked[0]])
            base.message = f"no configuration passed the FCL check ({reason})"
            return base
        # Direct legs to every candidate, then cheap paths (staged, hub, lift), then the same
        # to other configurations on the goal (a candidate can sit where no motion gets out,
        # e.g. an arm just above the ground), then via-point searches to the best candidates.
        for configurations, distances, scores, choices, ways in self._path_attempts(
                start, goal, fitness, rng, refined, errors, evaluation, goals):
            if ways == ("direct",):     # the direct legs screened in one numpy batch first
                choices = list(choices)
                refused = self.collision.coarsely_refused(
                    [np.vstack((start, configurations[i])) for i in choices],
                    self.config.trajectory.check_step)
                choices = [i for i, out in zip(choices, refused) if not out]
            for index in choices:
                path, verification = self.find_path(start, configurations[index], rng, ways,
                                                    cancelled)
                if path is None:
                    continue
                self._describe(base, configurations[index], scores, index, distances[index])
                base.evaluations = fitness.evaluations
                base.trajectory = time_parameterise(path, self.config.trajectory,
                                                    self.hydraulics)
                base.success = True
                base.collision_free = True
                base.min_clearance = verification.min_clearance
                base.message = ("reached" if len(path) == 2 else
                                f"reached through {len(path) - 2} via-point(s)")
                return base
        self._describe(base, refined[goals[0]], evaluation, goals[0], errors[goals[0]])
        base.evaluations = fitness.evaluations
        verification = self.verify_path(np.vstack((start, refined[goals[0]])))
        base.message = (f"no collision-free path to the goal (the direct motion to the best "
                        f"configuration: {verification.reason})")
        base.min_clearance = verification.min_clearance
        return base

    def _random_goal_poses(self, start: np.ndarray, goal: np.ndarray, fitness: Fitness,
                           rng: np.random.Generator
                           ) -> tuple[np.ndarray, np.ndarray, Evaluation]:
        """:data:`RESTART_SEEDS` random poses (slew at or away from the goal), DLS onto it."""
        lower, upper = self.boom.joint_min, self.boom.joint_max
        seeds = lower + rng.random((RESTART_SEEDS, self.boom.n_joints)) * (upper - lower)
        seeds[:, 0] = self.goal_slews(start, goal, RESTART_SEEDS)
        refined, errors = refine_position(self.boom, seeds, goal,
                                          tolerance=POSITION_TOLERANCE / 10.0,
                                          iterations=RESTART_ITERATIONS)
        return refined, errors, fitness.evaluate(refined)

    def _restart(self, start: np.ndarray, goal: np.ndarray, fitness: Fitness,
                 rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, Evaluation]:
        """When no swarm candidate reaches the goal feasibly: DLS from many random poses.

        Goals that need an unusual pose (near the slewing axis, tightly folded) can lie outside
        what a warm-started swarm explores; a broad batch of random configurations, aimed at the
        goal and refined, finds them (vectorised, a few milliseconds), and the best few are slid
        along the goal's redundancy set as the swarm's candidates are.
        """
        refined, _, evaluation = self._random_goal_poses(start, goal, fitness, rng)
        best = np.argsort(evaluation.fitness)[:REFINED_CANDIDATES]
        refined = descend_on_goal(self.boom, fitness, refined[best], goal,
                                  tolerance=POSITION_TOLERANCE / 10.0)
        refined = hold_small_changes(self.boom, fitness, refined, start, goal,
                                     tolerance=POSITION_TOLERANCE / 10.0)
        errors = np.linalg.norm(outlet(self.boom, refined) - goal, axis=-1)
        return refined, errors, fitness.evaluate(refined)

    def _path_attempts(self, start: np.ndarray, goal: np.ndarray, fitness: Fitness,
                       rng: np.random.Generator, refined: np.ndarray, errors: np.ndarray,
                       evaluation: Evaluation, goals: list[int]
                       ) -> Iterator[tuple[np.ndarray, np.ndarray, Evaluation, Iterator[int],
                                           tuple[str, ...]]]:
        """(configurations, errors, evaluation, indices to try, ways to try) in order.

        The refined candidates with a direct leg, then with cheap paths (the staged, hub and
        lift paths of one candidate are ~70 path checks, ~8 ms on the 46 m boom with the legs
        they share screened once, a direct leg one); then up to :data:`ALTERNATIVE_CANDIDATES`
        other poses on the goal (random poses refined onto it, feasible and FCL-clear, best
        Eq. 14 first; drawn only when reached, so plans that need none cost nothing more) the
        same way, the best :data:`ALTERNATIVE_CHEAP` of them with cheap paths; then the best
        :data:`VIA_CANDIDATES` candidates with the lattice; then cheap paths for the
        candidates left out before; then the sampling search.  Measured on the 13 of 50
        two-box goals that failed: 5 of the first 8 found by the alternatives.  Cheap paths
        are left until after the lattice when the start is :meth:`wound_in`, or the candidate
        ``wound_in(into=True)``: they unfold (fold) it the same ways and all failed on the
        scene goals that needed the lattice (~50-80 ms of them a plan).
        """
        direct, cheap = ("direct",), ("cheap",)
        yield refined, errors, evaluation, iter(goals), direct
        wound = self.wound_in(start)

        def promising(configurations: np.ndarray, indices: list[int]) -> list[int]:
            if wound or not indices:
                return []
            return list(itertools.compress(indices, ~self.wound_in(configurations[indices],
                                                                   into=True)))

        hopeful = promising(refined, goals)
        yield refined, errors, evaluation, iter(hopeful), cheap
        poses, distances, scores = self._random_goal_poses(start, goal, fitness, rng)
        usable = np.flatnonzero((distances <= POSITION_TOLERANCE) & scores.feasible)
        ranked = usable[np.argsort(scores.fitness[usable])]
        best = ranked[:ALTERNATIVE_CANDIDATES]
        clear = [int(i) for i in best[self.collision.clear(poses[best])]]
        yield poses, distances, scores, iter(clear), direct
        others = clear[:ALTERNATIVE_CHEAP]
        hopeful_others = promising(poses, others)
        yield poses, distances, scores, iter(hopeful_others), cheap
        yield refined, errors, evaluation, iter(goals[:VIA_CANDIDATES]), ("lattice",)
        yield refined, errors, evaluation, iter(i for i in goals if i not in hopeful), cheap
        yield poses, distances, scores, iter(i for i in others if i not in hopeful_others), cheap
        yield refined, errors, evaluation, iter(goals[:VIA_CANDIDATES]), ("sampling",)

    def _describe(self, result: PlanResult, q: np.ndarray, evaluation: Evaluation, index: int,
                  error: float) -> None:
        result.joints = q.copy()
        result.outlet = outlet(self.boom, q)
        result.position_error = float(error)
        result.objectives = evaluation.at(index)
        result.potential_energy_change = float(potential_energy(self.boom, q)
                                               - potential_energy(self.boom, result.start))

    # ---- path --------------------------------------------------------------------------------
    def verify_path(self, waypoints: np.ndarray) -> Verification:
        """The straight legs through ``waypoints`` checked as one path
        (:meth:`.CollisionModel.verify_legs`: crossings at ``check_step``, obstacles by FCL with
        conservative advancement)."""
        return self.collision.verify_legs(waypoints, self.config.trajectory.check_step)

    def first_blocked(self, paths: list[np.ndarray], exact: bool = True) -> int | None:
        """Index of the first of ``paths`` (waypoints each) that is not clear, None when all are.

        All are screened in one numpy batch (:meth:`.CollisionModel.coarsely_refused`; a path
        it refuses costs no explanation); with ``exact`` each path the screen lets through is
        then verified (:meth:`verify_path`), in order, up to the first that fails.  Without it
        the screen's verdict stands, with arm crossings checked at
        :data:`SCREEN_CROSSING_STEPS` (:meth:`.CollisionModel.crossing_paths`, one batch: the
        coarse samples let crossings midway along a lattice step through).  The lattice and
        shortcut legs ask this hundreds of times per plan, ~1.3 ms a leg verified; on the
        benchmark's 150 scene goals the verification refused 1 of the 3 800 legs the screen let
        through, and their callers verify the path they end with and ask again with ``exact``
        when that fails (:meth:`find_path`, :meth:`shortened`).
        """
        refused = (self.collision.coarsely_refused(paths, self.config.trajectory.check_step)
                   if exact else self.screened(paths))
        for k, path in enumerate(paths):
            if refused[k] or (exact and not self.verify_path(path).collision_free):
                return k
        return None

    def screened(self, paths: list[np.ndarray]) -> np.ndarray:
        """Which ``paths`` the coarse screen refuses or whose arms cross at
        :data:`SCREEN_CROSSING_STEPS` (see :meth:`first_blocked`), in one batch each."""
        step = self.config.trajectory.check_step
        refused = self.collision.coarsely_refused(paths, step)
        standing = np.flatnonzero(~refused)
        if standing.size:
            refused[standing] = self.collision.crossing_paths(
                [paths[i] for i in standing], SCREEN_CROSSING_STEPS * step)
        return refused

    def path_clear(self, waypoints: np.ndarray, exact: bool = True) -> bool:
        """Whether one path is clear (:meth:`first_blocked`)."""
        return self.first_blocked([waypoints], exact) is None

    def find_path(self, start: np.ndarray, goal_q: np.ndarray, rng: np.random.Generator,
                  ways: tuple[str, ...] = PATH_WAYS, cancelled: Callable[[], bool] | None = None
                  ) -> tuple[np.ndarray | None, Verification | None]:
        """Waypoints from ``start`` to ``goal_q`` whose legs are collision-free and their
        verification, or (None, None).

        Tried in this order, as far as ``ways`` (of :data:`PATH_WAYS`) has them: ``direct``, the
        direct leg; ``cheap``, the staged motions an operator uses to unfold (slew and arm 1
        first, then one joint after the other, outwards or inwards), the same through the
        stretched boom (:meth:`hub_paths`), and the lift over (arm 1 raised, then the slew and
        the other joints, then arm 1 lowered), with every waypoint that is not needed cut out
        again; ``lattice``, the lattice path through the raised stretched boom
        (:meth:`lattice_path`), and ``sampling``, via-points found by a sampling search
        (:mod:`.path_search`), each shortcut the same way.  Raises :class:`PlanCancelled` as
        soon as ``cancelled()`` is true.  A direct leg the coarse screen refuses is not
        explained (~1.7 ms a candidate, for a reason the plan reports only when every candidate
        fails).
        """
        stop = cancelled or (lambda: False)
        step = self.config.trajectory.check_step
        if "direct" in ways:
            direct = np.vstack((start, goal_q))
            if not self.collision.coarsely_refused([direct], step)[0]:
                verification = self.verify_path(direct)
                if verification.collision_free:
                    return direct, verification
        if "cheap" in ways:
            staged = [self.staged_path(start, goal_q, outwards) for outwards in (True, False)]
            # The staged paths first (what most plans take), then the few dozen hub and lift
            # paths, each batch screened in one numpy pass
            # (:meth:`.CollisionModel.coarsely_refused`).
            others = itertools.chain(self.hub_paths(start, goal_q),
                                     self.lift_paths(start, goal_q))
            for batch in itertools.chain([staged], iter(lambda: list(itertools.islice(
                    others, SCREEN_BATCH)), [])):
                refused = self.collision.coarsely_refused(batch, step)
                for candidate in itertools.compress(batch, ~refused):
                    if stop():
                        raise PlanCancelled
                    if self.verify_path(candidate).collision_free:    # (screened just above)
                        return self.shortened(candidate)
        if "lattice" in ways:
            for exact in (False, True):     # legs on the screen's verdict, verified if it misled
                wound = self.lattice_path(start, goal_q, stop, exact)
                if wound is None:
                    break
                path, check = self.shortened(wound)
                if check.collision_free:
                    return path, check
        if "sampling" in ways:
            settings = self.config.trajectory
            found = PathSearch(self.boom, self.collision, step).search(
                start, goal_q, rng, settings.path_search_extensions, stop)
            if stop():
                raise PlanCancelled
            if found is not None:
                path, check = self.shortened(found)
                if check.collision_free:
                    return path, check
        return None, None

    def wound_in(self, q: np.ndarray, into: bool = False) -> np.ndarray | bool:
        """Whether no staged motion (:meth:`staged_path`, outwards or inwards) takes each of
        the configurations ``q`` (``(n_joints,)`` or ``(k, n_joints)``) to the stretched boom
        at its own slew (``into``: from there into it), arm 1 at its elevation or at any of
        :data:`HUB_ELEVATIONS`: what every hub path (:meth:`hub_paths`) that turns at the hub
        starts (ends) with.  On the coarse screen's verdict alone (all paths in one batch,
        :meth:`.CollisionModel.coarsely_refused`): it orders the attempts of
        :meth:`_path_attempts` and proves nothing, and checking the crossings of the paths the
        screen passed at :data:`SCREEN_CROSSING_STEPS` cost ~14 ms a plan on the Section 6
        unfolding.  Of the 58 starts wound in so among the 150 scene goals, 2 had been planned
        by cheap paths, 18 by the lattice and the rest by direct legs while cheap paths still
        came first for them.
        """
        rows = np.atleast_2d(q)
        paths, owner = [], []
        for k, row in enumerate(rows):
            for elevation in (row[1],) + tuple(np.deg2rad(HUB_ELEVATIONS)):
                hub = self.stretched(row[0], elevation)
                for outwards in (True, False):
                    paths.append(self.staged_path(hub, row, outwards) if into else
                                 self.staged_path(row, hub, outwards))
                    owner.append(k)
        refused = self.collision.coarsely_refused(paths, self.config.trajectory.check_step)
        clear = np.bincount(np.array(owner)[~refused], minlength=len(rows)) > 0
        return ~clear if np.ndim(q) == 2 else not clear[0]

    def lattice_path(self, start: np.ndarray, goal_q: np.ndarray,
                     cancelled: Callable[[], bool], exact: bool = True) -> np.ndarray | None:
        """Out of ``start`` to the hub on the arm-joint lattice (:mod:`.roadmap`), slew there,
        and in to ``goal_q`` the same way; None when a side has no clear lattice path or the
        turn at the hub collides (legs checked by :meth:`first_blocked` with ``exact``).
        Raises :class:`PlanCancelled` when ``cancelled()``."""
        lattice = planar_lattice(self.boom, self.config.collision, self.scene, cancelled)
        if lattice is None:
            raise PlanCancelled
        out = self._to_hub(lattice, start, cancelled, exact)
        into = None if out is None else self._to_hub(lattice, goal_q, cancelled, exact)
        if into is None:
            return None
        if not self.path_clear(np.vstack((out[-1], into[-1])), exact):
            return None
        return np.vstack((out, into[::-1]))

    def _to_hub(self, lattice: PlanarLattice, q: np.ndarray, cancelled: Callable[[], bool],
                exact: bool) -> np.ndarray | None:
        """Clear waypoints from ``q`` over lattice nodes (at ``q``'s slew) to the hub.

        The search starts from the free corners of ``q``'s cell that the coarse screen lets a
        straight leg reach (the leg to the corner a chain starts at is then checked, and the
        search repeated without that corner when it fails) and only enters nodes clear of the
        scene's obstacles at that slew (numpy layer, each node checked once); the chain's legs
        are checked here, those of a chain in one batch (:meth:`first_blocked` with ``exact``;
        :meth:`.PlanarLattice.search` searches again round the node a blocked leg led to).
        Verifying the legs to all 32 corners of a five-arm cell first took ~35 ms per side.
        """
        slew = float(q[0])
        corners = lattice.cell_corners(q)
        into_cell = [np.vstack((q, node)) for node in lattice.configurations(corners, slew)]
        sources = corners[~self.collision.coarsely_refused(into_cell,
                                                           self.config.trajectory.check_step)]
        clear = np.zeros(lattice.size, dtype=np.int8)    # 1 clear, -1 not, 0 not yet known

        def clear_of_obstacles(nodes: np.ndarray) -> np.ndarray:
            unknown = nodes[clear[nodes] == 0]
            if unknown.size:
                distances = self.collision.obstacle_distances(
                    lattice.configurations(unknown, slew), horizon=0.0)
                clear[unknown] = np.where(
                    (distances >= self.collision.clearances).all(axis=1), 1, -1)
            return clear[nodes] > 0

        def first_blocked(legs: list[tuple[int, int]]) -> int | None:
            if cancelled():
                raise PlanCancelled
            return self.first_blocked([lattice.configurations(leg, slew) for leg in legs],
                                      exact)

        while sources.size:     # the leg into the cell checked for the corner a chain takes
            chain = lattice.search(sources, lattice.hub, admissible=clear_of_obstacles
                                   if self.collision.has_obstacles else None,
                                   first_blocked=first_blocked)
            if chain is None:
                return None
            path = np.vstack((q, lattice.configurations(chain, slew)))
            if self.path_clear(path[:2], exact):
                return path
            sources = sources[sources != chain[0]]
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
        another, and a stretched boom slews above what a curled one sweeps through.  Measured
        from the transport pose, 5 goals x 4 seeds: 5 -> 20 of 20 planned.  Arm 1 of the
        stretched boom at the goal's elevation, the start's, then :data:`HUB_ELEVATIONS`; the
        boom stretched at the start's slew and turned there, or turned first; staged outwards and
        inwards on each side.
        """
        for elevation in (goal_q[1], start[1]) + tuple(np.deg2rad(HUB_ELEVATIONS)):
            at_start = self.stretched(start[0], elevation)
            at_goal = at_start.copy()
            at_goal[0] = goal_q[0]
            turn = [] if _same_pose(at_start, at_goal) else [at_goal]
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
        Lifted to each of :data:`LIFT_ELEVATIONS` of arm 1's range above the higher of the two.
        """
        low, high = self.boom.joint_min[1], self.boom.joint_max[1]
        floor = max(start[1], goal_q[1])
        paths = []
        for share in LIFT_ELEVATIONS:
            lift = low + share * (high - low)
            if lift <= floor + 1e-6:
                continue
            up, over = start.copy(), goal_q.copy()
            up[1] = over[1] = lift
            paths.append(np.vstack((start, up, over, goal_q)))
        return paths

    def shortened(self, path: np.ndarray) -> tuple[np.ndarray, Verification]:
        """``path`` shortcut on the screen's verdicts (:meth:`shortcut`) and verified; shortcut
        on verified legs when that fails (clear then if ``path`` was)."""
        short = self.shortcut(path, exact=False)
        check = self.verify_path(short)
        if not check.collision_free:
            short = self.shortcut(path)
            check = self.verify_path(short)
        return short, check

    def shortcut(self, path: np.ndarray, exact: bool = True) -> np.ndarray:
        """Drop via-points whose neighbours can be joined by one clear leg (checked by
        :meth:`first_blocked` with ``exact``).

        From each kept point: straight to the end when that leg is free, else the farthest
        point a bisection over the rest finds joinable (a lattice path has dozens of points;
        trying every one from the end was quadratic in them).
        """
        def joinable(i: int, j: int) -> bool:
            return j == i + 1 or self.path_clear(np.vstack((path[i], path[j])), exact)

        kept = [path[0]]
        i, last = 0, len(path) - 1
        while i < last:
            if joinable(i, last):
                j = last
            else:
                low, high = i + 1, last - 1
                while low < high:
                    middle = (low + high + 1) // 2
                    low, high = (middle, high) if joinable(i, middle) else (low, middle - 1)
                j = low
            kept.append(path[j])
            i = j
        return np.vstack(kept)


def _same_pose(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two configurations are one waypoint (every joint within :data:`SAME_POSE`); the
    hub paths of a plan ask this thousands of times, where ``np.allclose`` took 30 us."""
    return float(np.max(np.abs(a - b))) <= SAME_POSE
