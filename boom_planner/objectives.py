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

"""Fitness of Eq. 8-14, vectorised over the swarm, with clearances as hard constraints.

``F = P_error + a1 f1 + a2 f2 + a3 f3 + a4 f4`` (Eq. 14, one alpha per sub-goal), where

* ``P_error`` (Eq. 13): outlet distance to the goal (m).
* ``f1`` energy (Eq. 8): ``sum_i |theta_i^goal - theta_i^ini| / (i + 1)`` over all joints, radians,
  so the slew and the big arm, which move the most mass, weigh the most.  Optionally the oil
  volume the cylinders move (the hydraulics model), see :class:`EnergyMeasure`.
* ``f2`` flexibility (Eq. 9-10): ``sum_i lambda_i (delta theta_i)^2`` over the arm joints.  Eq. 10
  sets ``lambda_i = t^(1/2)`` when neighbouring angles change "against" each other and 1
  otherwise; ``t`` there is a sampling index that a point-to-point plan does not have.  The
  reading implemented: ``lambda_i = discord_factor`` (config, > 1) when joint i's change has the
  opposite sign of a neighbour's, so motions in which adjacent arms unfold together are preferred,
  which is what "the variation orientation ... should be concurrent" asks for.
* ``f3`` tilt (Eq. 11): the printed ``max(theta_1)`` (the slew angle) says nothing about tipping.
  The physical quantity is used: the horizontal distance of the boom's centre of gravity from
  the slewing axis (m), from the per-arm masses; it is what the outrigger moment grows with.
* ``f4`` obstacles (Eq. 12): the paper maximises the distance to obstacles.  As a cost that falls
  to zero once the boom is far enough: ``sum_obstacles (1 - (d - c)/h)^2`` for distances ``d``
  within ``c + h`` (clearance ``c``, influence distance ``h``).  A distance below the clearance,
  or two arms crossing or within ``collision.self_clearance`` of it (folded stacks included: a goal
  is never a stacked pose), makes a configuration *infeasible*: its fitness gets
  :data:`INFEASIBLE_PENALTY` plus the violation, so every feasible configuration beats every
  infeasible one (not just a cost to trade against the others).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .collision import CollisionModel
from .config import BoomGeometry, Weights
from .kinematics import centre_of_gravity_radius, planar_points, to_base_frame

#: Added to the fitness of a configuration that breaks a clearance or crosses two arms.
INFEASIBLE_PENALTY = 1.0e3
#: The swarm keeps this much more than the clearance, so FCL's exact check confirms its result
#: (less near a goal that stands closer to a clearance: :attr:`Fitness.margins`).
SWARM_CLEARANCE_MARGIN = 0.02

#: Alternative f1: callable (q_start (n,), q (N, n)) -> (N,) energy-like cost, e.g. oil litres.
EnergyMeasure = Callable[[np.ndarray, np.ndarray], np.ndarray]


def energy_eq8(q_start: np.ndarray, q: np.ndarray) -> np.ndarray:
    """f1 of Eq. 8: joint changes weighted 1/(i+1), i = 0 for the slew (radians)."""
    weights = 1.0 / np.arange(1, q.shape[-1] + 1)
    return np.abs(q - q_start) @ weights


def flexibility(q_start: np.ndarray, q: np.ndarray, discord_factor: float) -> np.ndarray:
    """f2 of Eq. 9-10 over the arm joints: squared changes, heavier where neighbours disagree."""
    delta = (q - q_start)[..., 1:]
    discord = np.zeros(delta.shape, dtype=bool)
    against = delta[..., 1:] * delta[..., :-1] < 0.0
    discord[..., 1:] |= against
    discord[..., :-1] |= against
    lam = np.where(discord, discord_factor, 1.0)
    return (lam * delta * delta).sum(axis=-1)


def obstacle_cost(distances: np.ndarray, clearances: np.ndarray, influence: float) -> np.ndarray:
    """f4: zero beyond ``clearance + influence``, rising quadratically to 1 at the clearance."""
    if distances.shape[-1] == 0:
        return np.zeros(distances.shape[:-1])
    closeness = (1.0 - (distances - clearances) / influence).clip(0.0, 1.0)
    return (closeness * closeness).sum(axis=-1)


@dataclass(frozen=True)
class Evaluation:
    """Fitness and its parts for each configuration of a batch."""

    fitness: np.ndarray
    position_error: np.ndarray
    energy: np.ndarray
    flexibility: np.ndarray
    tilt: np.ndarray
    obstacle: np.ndarray
    violation: np.ndarray       # m below the clearances plus crossing depth (0 when feasible)

    @property
    def feasible(self) -> np.ndarray:
        return self.violation <= 0.0

    def at(self, index: int) -> dict[str, float]:
        """Sub-objectives of one configuration, for reports."""
        return {"energy": float(self.energy[index]), "flexibility": float(self.flexibility[index]),
                "tilt": float(self.tilt[index]), "obstacle": float(self.obstacle[index])}


class Fitness:
    """``F(q)`` of Eq. 14 for one start configuration and one goal, over batches ``(N, n)``."""

    def __init__(self, boom: BoomGeometry, collision: CollisionModel, weights: Weights,
                 q_start: np.ndarray, goal: np.ndarray,
                 energy_measure: EnergyMeasure = energy_eq8) -> None:
        self.boom = boom
        self.collision = collision
        self.weights = weights
        self.q_start = np.asarray(q_start, dtype=float)
        self.goal = np.asarray(goal, dtype=float)
        self.energy_measure = energy_measure
        self.evaluations = 0
        #: How much more than each clearance a feasible configuration keeps (m, per obstacle):
        #: :data:`SWARM_CLEARANCE_MARGIN`, but at most half of what the goal itself keeps.  The
        #: outlet lies on the last arm, so no configuration on the goal keeps more of an
        #: obstacle than the goal does; with the full margin a goal 1 mm beyond the ground's
        #: clearance (a drawn goal of the two-box scene) had no feasible pose at all.
        if collision.has_obstacles:
            room = (collision.point_distances(self.goal) - boom.link_radius
                    - collision.clearances)
            self.margins = np.clip(room / 2.0, 0.0, SWARM_CLEARANCE_MARGIN)
        else:
            self.margins = np.zeros(0)

    def evaluate(self, q: np.ndarray) -> Evaluation:
        q = np.atleast_2d(q)
        self.evaluations += q.shape[0]
        planar = planar_points(self.boom, q)        # one forward kinematics for every term
        points = to_base_frame(q, planar)
        offset = points[:, -1, :] - self.goal
        error = np.sqrt((offset * offset).sum(axis=-1))
        f1 = self.energy_measure(self.q_start, q)
        f2 = flexibility(self.q_start, q, self.weights.discord_factor)
        f3 = centre_of_gravity_radius(self.boom, q, planar)
        violation = self.collision.crossing_depth(q, strict=True, planar=planar)
        if self.collision.has_obstacles:
            distances = self.collision.obstacle_distances(q, points=points)
            clearances = self.collision.clearances
            f4 = obstacle_cost(distances, clearances,
                               self.collision.settings.influence_distance)
            shortfall = clearances + self.margins - distances
            violation = violation + np.maximum(shortfall, 0.0).sum(axis=-1)
        else:
            f4 = np.zeros(q.shape[0])
        w = self.weights
        fitness = error + w.energy * f1 + w.flexibility * f2 + w.tilt * f3 + w.obstacle * f4
        fitness = np.where(violation > 0.0, fitness + INFEASIBLE_PENALTY + violation, fitness)
        return Evaluation(fitness, error, f1, f2, f3, f4, violation)

    def __call__(self, q: np.ndarray) -> np.ndarray:
        return self.evaluate(q).fitness
