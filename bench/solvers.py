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

"""The solvers under test: our planner (three PSO variants) and three peers on the same goals.

Every solver maps ``(planner, case) -> Record``.  Success is judged the same way for all: outlet
error <= 1 mm, joints within limits, whole path collision-free.  Our planner verifies its own
path (FCL along the trajectory, via-points where needed); a peer only returns a configuration, so
its path is the straight joint-space leg from the start, checked by ``planner.verify_path``.

Peers (settings from the issue):

* ``pyswarms`` GlobalBestPSO at the paper's settings (N = 40, 150 iterations, w = 0.729,
  c1 = c2 = 1.49) on the same Eq. 14 fitness (obstacle penalty included), bounds = joint limits;
  seeded through numpy's global seed (it has no seed argument).
* ``scipy`` SLSQP: Eq. 8 energy minimised, outlet position as an equality constraint, obstacle
  clearances as inequality constraints, bounds = joint limits; starts tried in order (the start
  configuration, the start slewed towards the goal, then random ones) until one succeeds.
* ``ikpy``: position-only IK on a chain built for this boom (:func:`ikpy_chain`) from the start
  configuration; it cannot take obstacles, so its collision rate is what it shows.

Peer times are the solve alone; ours is the whole plan (swarm, refinement, trajectory, FCL).
"""

from __future__ import annotations

import logging
import math
import time
import warnings
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from boom_planner.config import BoomGeometry, PlannerConfig
from boom_planner.kinematics import in_limits, outlet, outlet_jacobian
from boom_planner.objectives import energy_eq8
from boom_planner.planner import POSITION_TOLERANCE, Planner

from goals import Case

#: SLSQP starts: start configuration, start slewed to the goal, then this many random ones.
SLSQP_RANDOM_STARTS = 2
SLSQP_MAX_ITERATIONS = 100
#: Paper's swarm settings (Section 5) for the pyswarms peer.
PYSWARMS_OPTIONS = {"c1": 1.49, "c2": 1.49, "w": 0.729}
PYSWARMS_PARTICLES = 40
PYSWARMS_ITERATIONS = 150


@dataclass
class Record:
    """Outcome of one solver on one case."""

    solver: str
    set_name: str
    seed: int
    success: bool
    error: float
    in_limits: bool
    collision_free: bool
    time: float
    energy: float
    oil_litres: float
    min_clearance: float | None
    message: str
    joints: list[float]
    first_time: float = math.nan    # the first timed run's (``time`` is the fastest run's)


def _record(solver: str, planner: Planner, case: Case, q: np.ndarray | None, elapsed: float,
            collision_free: bool, min_clearance: float | None, message: str) -> Record:
    """Score a solution ``q`` (None: no answer) of ``case`` the same way for every solver."""
    if q is None:
        return Record(solver, case.set_name, case.seed, False, math.inf, False, False, elapsed,
                      math.nan, math.nan, None, message, [])
    boom = planner.boom
    error = float(np.linalg.norm(outlet(boom, q) - case.goal))
    limits = bool(in_limits(boom, q, tol=1e-6))
    energy = float(energy_eq8(case.start, q[None, :])[0])
    oil = (float(planner.hydraulics.oil_volume_between(case.start, q[None, :])[0])
           if planner.hydraulics is not None else math.nan)
    success = error <= POSITION_TOLERANCE and limits and collision_free
    return Record(solver, case.set_name, case.seed, success, error, limits, collision_free,
                  elapsed, energy, oil, min_clearance, message, [float(v) for v in q])


def _straight_path(solver: str, planner: Planner, case: Case, q: np.ndarray, elapsed: float,
                   message: str) -> Record:
    """Record of a peer's configuration, its path the straight leg from the start."""
    q = np.clip(q, planner.boom.joint_min - 1e-6, planner.boom.joint_max + 1e-6)
    check = planner.verify_path(np.vstack((case.start, q)))
    return _record(solver, planner, case, q, elapsed, check.collision_free,
                   check.min_clearance, message or check.reason)


# ---- ours ---------------------------------------------------------------------------------------
def variant(config: PlannerConfig, algorithm: str, schedule: str = "half_cosine",
            profile: str = "balanced") -> PlannerConfig:
    """``config`` with the PSO ``algorithm``, (for the improved one) Eq. 5 reading and weight
    ``profile``."""
    cfg = config.with_profile(profile).with_algorithm(algorithm)
    return replace(cfg, pso=replace(cfg.pso, inertia_schedule=schedule))


def ours(name: str) -> Callable[[Planner, Case], Record]:
    """Our planner as configured in ``planner`` (the caller builds one per variant)."""
    def solve(planner: Planner, case: Case) -> Record:
        result = planner.plan(case.start, case.goal, seed=case.seed)
        return _record(name, planner, case, result.joints, result.plan_time,
                       result.success and result.collision_free, result.min_clearance,
                       result.message)
    return solve


# ---- pyswarms -----------------------------------------------------------------------------------
def pyswarms_solve(planner: Planner, case: Case) -> Record:
    """GlobalBestPSO on Eq. 14 (same fitness as ours), paper settings, numpy-global seed."""
    from pyswarms.single import GlobalBestPSO
    boom = planner.boom
    fitness = planner.fitness(case.start, case.goal)
    began = time.perf_counter()
    np.random.seed(case.seed)
    optimiser = GlobalBestPSO(PYSWARMS_PARTICLES, boom.n_joints, PYSWARMS_OPTIONS,
                              bounds=(boom.joint_min, boom.joint_max))
    _, q = optimiser.optimize(fitness, iters=PYSWARMS_ITERATIONS, verbose=False)
    elapsed = time.perf_counter() - began
    return _straight_path("pyswarms", planner, case, np.asarray(q, dtype=float), elapsed, "")


def quiet_pyswarms() -> None:
    """pyswarms logs every run at INFO; the benchmark wants only warnings."""
    logging.getLogger("pyswarms").setLevel(logging.WARNING)
    for name in list(logging.root.manager.loggerDict):
        if name.startswith("pyswarms"):
            logging.getLogger(name).setLevel(logging.WARNING)


# ---- SLSQP --------------------------------------------------------------------------------------
def slsqp_starts(planner: Planner, case: Case) -> np.ndarray:
    """Start configuration, start with the slew pointing at the goal, random in-limit ones."""
    boom = planner.boom
    slewed = case.start.copy()
    slewed[0] = np.clip(math.atan2(case.goal[1], case.goal[0]), boom.joint_min[0],
                        boom.joint_max[0])
    rng = np.random.default_rng(case.seed)
    random = boom.joint_min + rng.random((SLSQP_RANDOM_STARTS, boom.n_joints)) * (
        boom.joint_max - boom.joint_min)
    return np.vstack((case.start, slewed, random))


def slsqp_solve(planner: Planner, case: Case) -> Record:
    """Eq. 8 energy s.t. outlet = goal and clearances, multi-start until one is feasible."""
    from scipy.optimize import minimize
    boom = planner.boom
    weights = 1.0 / np.arange(1, boom.n_joints + 1)
    collision = planner.collision
    constraints = [{"type": "eq", "fun": lambda q: outlet(boom, q) - case.goal,
                    "jac": lambda q: outlet_jacobian(boom, q)}]
    if collision.has_obstacles:
        constraints.append({"type": "ineq", "fun": lambda q: collision.obstacle_distances(
            q[None, :])[0] - collision.clearances})
    bounds = list(zip(boom.joint_min, boom.joint_max))
    began = time.perf_counter()
    best = None
    for x0 in slsqp_starts(planner, case):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(lambda q: float(energy_eq8(case.start, q[None, :])[0]), x0,
                           jac=lambda q: np.sign(q - case.start) * weights, method="SLSQP",
                           bounds=bounds, constraints=constraints,
                           options={"maxiter": SLSQP_MAX_ITERATIONS, "ftol": 1e-10})
        q = np.clip(res.x, boom.joint_min, boom.joint_max)
        feasible = (np.linalg.norm(outlet(boom, q) - case.goal) <= POSITION_TOLERANCE and (
            not collision.has_obstacles or bool(np.all(
                collision.obstacle_distances(q[None, :])[0] >= collision.clearances))))
        if best is None or feasible:
            best = q
        if feasible:
            break
    elapsed = time.perf_counter() - began
    return _straight_path("slsqp", planner, case, best, elapsed, "")


# ---- ikpy ---------------------------------------------------------------------------------------
def ikpy_chain(boom: BoomGeometry):
    """An ikpy chain of the boom: slew about z, then 5 revolute joints about the horizontal axis.

    Our interior angles theta (pi = straight on) become ikpy's relative bends ``theta - pi``
    about -y (a positive angle lifts the arm); arm 1's elevation is its angle as it is.  The
    origin and the outlet tip are fixed links.  :func:`check_ikpy_chain` compares it with
    :func:`outlet`.
    """
    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink
    axis = np.array([0.0, -1.0, 0.0])
    zero = np.zeros(3)
    lo, hi = boom.joint_min, boom.joint_max
    links = [OriginLink(),
             URDFLink("slew", np.array([0.0, 0.0, boom.base_height]), zero,
                      rotation=np.array([0.0, 0.0, 1.0]), bounds=(lo[0], hi[0])),
             URDFLink("arm_1", zero, zero, rotation=axis, bounds=(lo[1], hi[1]))]
    for k in range(2, boom.n_joints):
        links.append(URDFLink(f"arm_{k}", np.array([boom.arm_lengths[k - 2], 0.0, 0.0]), zero,
                              rotation=axis, bounds=(lo[k] - math.pi, hi[k] - math.pi)))
    links.append(URDFLink("outlet", np.array([boom.arm_lengths[-1], 0.0, 0.0]), zero,
                          joint_type="fixed"))
    mask = [False] + [True] * boom.n_joints + [False]
    return Chain(links, active_links_mask=mask, name="boom")


def to_ikpy(q: np.ndarray) -> np.ndarray:
    """Our joints -> ikpy's full link vector (origin and tip links included)."""
    ik = np.zeros(q.size + 2)
    ik[1:3] = q[:2]
    ik[3:-1] = q[2:] - math.pi
    return ik


def from_ikpy(ik: np.ndarray) -> np.ndarray:
    """ikpy's link vector -> our joints (interior angles)."""
    q = np.asarray(ik[1:-1], dtype=float).copy()
    q[2:] += math.pi
    return q


def check_ikpy_chain(boom: BoomGeometry, chain, samples: int = 200) -> float:
    """Largest outlet difference (m) between the ikpy chain and :func:`outlet`; raise if > 1 um."""
    rng = np.random.default_rng(0)
    q = boom.joint_min + rng.random((samples, boom.n_joints)) * (boom.joint_max - boom.joint_min)
    ours_xyz = outlet(boom, q)
    theirs = np.array([chain.forward_kinematics(to_ikpy(row))[:3, 3] for row in q])
    worst = float(np.abs(theirs - ours_xyz).max())
    if worst > 1e-6:
        raise AssertionError(f"ikpy chain disagrees with outlet() by {worst:.3g} m")
    return worst


def ikpy_solver(boom: BoomGeometry) -> Callable[[Planner, Case], Record]:
    """ikpy position-only IK from the start configuration, its chain checked first."""
    chain = ikpy_chain(boom)
    check_ikpy_chain(boom, chain)

    def solve(planner: Planner, case: Case) -> Record:
        began = time.perf_counter()
        initial = to_ikpy(np.clip(case.start, boom.joint_min + 1e-6, boom.joint_max - 1e-6))
        ik = chain.inverse_kinematics(target_position=case.goal, initial_position=initial)
        elapsed = time.perf_counter() - began
        return _straight_path("ikpy", planner, case, from_ikpy(np.asarray(ik)), elapsed, "")
    return solve
