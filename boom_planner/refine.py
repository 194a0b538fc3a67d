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

"""Local refinement after the swarm: damped least squares on the outlet position error.

The swarm finds the region of a good configuration; it is poor at the last millimetres (the paper
stopped at 0.047 m).  From each candidate, damped least squares (Levenberg-Marquardt on the
3-vector error, the redundant 6-joint boom giving the minimum-norm step)::

    dq = J^T (J J^T + lambda^2 I)^-1 e

moves the outlet onto the goal while changing the joints as little as possible, so the
sub-objectives the swarm chose (energy, tilt, clearances) are kept to first order.  Joints that
reach a limit are frozen (their Jacobian column removed) and the step is recomputed, so the
result stays within the limits.  Vectorised over a batch of candidates, the 3 x 3 system solved
in closed form in the boom plane's basis, where it is block-diagonal (:class:`.PlanarLevers`).

Then :func:`descend_on_goal` slides the candidates along the set of configurations that reach the
goal (the boom's redundancy) to lower the sub-objectives of Eq. 14, and :func:`hold_small_changes`
tries leaving the joints that barely move where they are.
"""

from __future__ import annotations

import itertools
import math
from typing import Callable

import numpy as np

from .config import BoomGeometry
from .kinematics import PlanarLevers, outlet

#: Damping (m) far from the goal: large enough to keep steps sane near singular (stretched-out)
#: poses; it shrinks in proportion to the error below 1 m.
DAMPING = 0.05
#: The least damping (m), so a stretched-out (rank-deficient) Jacobian never makes a wild step.
MIN_DAMPING = 1e-3
MAX_ITERATIONS = 40


def refine_position(boom: BoomGeometry, q: np.ndarray, goal: np.ndarray,
                    tolerance: float = 1e-4, iterations: int = MAX_ITERATIONS,
                    held: np.ndarray | None = None,
                    stalled: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Refine configurations ``(M, n)`` towards ``goal``; return them and their errors (m).

    ``held`` (``(M, n)`` bool) marks joints that keep their angle, as joints at a limit do.
    A configuration leaves the batch once it is within ``tolerance``, or once a step moved none
    of its joints by ``stalled`` (rad) or more (its free joints at their limits: it would
    repeat that step), so the later steps work on the few that still move.
    """
    q = np.array(np.atleast_2d(q), dtype=float)
    movable = np.ones(q.shape, dtype=bool) if held is None else ~np.asarray(held, dtype=bool)
    goal = np.asarray(goal, dtype=float)
    lower, upper = boom.joint_min, boom.joint_max
    errors = np.empty(q.shape[0])
    rows = np.arange(q.shape[0])                            # those still moving
    still = np.zeros(q.shape[0], dtype=bool)
    for _ in range(iterations):
        x = q[rows]
        levers = PlanarLevers.of(boom, x)
        error = levers.goal_error(boom, goal)
        norm = np.sqrt((error * error).sum(axis=-1))
        moving = (norm > tolerance) & ~still
        if not moving.all():
            errors[rows[~moving]] = norm[~moving]
            rows, x, error, norm = rows[moving], x[moving], error[moving], norm[moving]
            levers = levers.rows(moving)
            if not rows.size:
                return q, errors
        # Damping fades with the error: robust far away, Gauss-Newton speed near the goal.
        damping = (DAMPING * norm).clip(MIN_DAMPING, DAMPING)
        free = movable[rows]                                # (M, n)
        for _pass in range(q.shape[1]):
            step = levers.damped_step(error, damping * damping, free)
            target = x + step
            blocked = free & (((target < lower) & (step < 0)) | ((target > upper) & (step > 0)))
            if not blocked.any():
                break
            free &= ~blocked
        moved = target.clip(lower, upper)
        still = np.abs(moved - x).max(axis=1) < stalled
        q[rows] = moved
    errors[rows] = np.linalg.norm(goal - outlet(boom, q[rows]), axis=-1)
    return q, errors


#: Finite-difference step (rad) of the secondary-objective gradient.
GRADIENT_STEP = 1e-4
#: Trial step lengths (rad, largest joint change) of the null-space line search, and ...
NULL_SPACE_STEPS = (0.48, 0.16, 0.04, 0.01)
#: ... its iterations after the position is reached.  A fitness batch costs the same however
#: few rows it holds, so a longer first trial is nearly free, and with it the descent gets as
#: far in 6 iterations as (0.16, 0.04, 0.01) did in 12 (a third of the descents ran all 12):
#: on 208 hard-scene plans, interleaved, median 51.5 -> 45.4 ms and the settled Eq. 14 lower
#: (26 plans better by over 1 %, one worse; ``bench/TUNING.md``).
NULL_SPACE_ITERATIONS = 6
#: A null-space step must lower the cost by this much (Eq. 14 units) to be taken; smaller gains
#: end the descent (1e-9 -> 1e-4: 1 ms less per plan, the same median Eq. 8 on 400 goals;
#: 1e-4 -> 1e-3, a plan's Eq. 14 being ~1.4: hard-scene median -3 %, free-space -6.6 %, the
#: settled Eq. 14 within 1 % on all but 2 of 388 plans; 1e-2 was 15 plans worse).
DESCENT_GAIN = 1e-3
#: DLS steps that pull a null-space trial back onto the goal.  Of 6 852 trials (103 hard-scene
#: plans) 6 634 were on it (<= 1 mm) after 4 steps and 12 more after 8; the steps after the
#: fourth run on the few that never get there (a batch's step costs the same however few rows
#: it holds).
TRIAL_ITERATIONS = 5


def descend_on_goal(boom: BoomGeometry, cost: Callable[[np.ndarray], np.ndarray],
                    q: np.ndarray, goal: np.ndarray, tolerance: float = 1e-4,
                    iterations: int = NULL_SPACE_ITERATIONS) -> np.ndarray:
    """Lower ``cost`` (Eq. 14) while the outlet stays on ``goal``: redundancy resolution.

    The swarm places a candidate near the goal and DLS puts it on the goal, but neither moves it
    along the three-dimensional set of configurations that reach the goal (the boom is
    redundant), where the paper's sub-objectives trade against each other.  Each iteration takes
    the cost gradient (central differences, batched), projects it into the null space of the
    outlet Jacobian, ``dq = -(I - J^+ J) grad``, tries a few step lengths, pulls each trial back
    onto the goal with DLS and keeps the best trial that lowers the cost.  ``q`` is ``(M, n)``;
    infeasible trials (cost ``inf`` or penalised) are never taken since they cost more.

    A candidate none of whose trials lowers its cost is done (from the same configuration it
    would try the same trials again) and leaves the batch; the candidates' own cost is taken in
    the probes' first batch.  A fitness batch costs ~0.3 ms on a hard scene however few rows
    it holds (~5 us a row), so batches, not rows, are what the descent counts.
    """
    q = np.array(np.atleast_2d(q), dtype=float)
    n = q.shape[1]
    lower, upper = boom.joint_min, boom.joint_max
    offsets = np.concatenate((np.eye(n), -np.eye(n))) * GRADIENT_STEP
    steps = np.array(NULL_SPACE_STEPS)
    # The candidates still descending: one whose best trial does not lower its cost would
    # compute the same trials again (the step depends on its configuration only), so it stops.
    rows = np.arange(q.shape[0])
    current = None
    for _ in range(iterations):
        x = q[rows]
        m = rows.size
        probes = (x[:, None, :] + offsets[None]).clip(lower, upper).reshape(-1, n)
        if current is None:                     # the candidates' own cost in the same batch
            values = cost(np.concatenate((x, probes)))
            current, values = values[:m], values[m:]
        else:
            values = cost(probes)
        values = values.reshape(m, 2, n)
        grad = (values[:, 0] - values[:, 1]) / (2 * GRADIENT_STEP)
        grad = np.where(np.isfinite(grad), grad, 0.0)
        levers = PlanarLevers.of(boom, x)
        direction = levers.damped_step(levers.jacobian_times(grad), DAMPING ** 2) - grad
        at_bound = ((x <= lower) & (direction < 0)) | ((x >= upper) & (direction > 0))
        direction[at_bound] = 0.0
        size = np.abs(direction).max(axis=1, keepdims=True)
        if not (size > 1e-9).any():
            break
        unit = direction / np.maximum(size, 1e-12)
        trials = (x[:, None, :] + steps[None, :, None] * unit[:, None, :]).clip(
            lower, upper).reshape(-1, n)
        trials, _ = refine_position(boom, trials, goal, tolerance, iterations=TRIAL_ITERATIONS)
        trial_cost = cost(trials).reshape(m, steps.size)
        best = trial_cost.argmin(axis=1)
        best_cost = trial_cost[np.arange(m), best]
        better = best_cost < current - DESCENT_GAIN
        if not better.any():
            break
        q[rows[better]] = trials.reshape(m, steps.size, n)[np.arange(m), best][better]
        rows, current = rows[better], best_cost[better]
    return q


#: Joint changes below this (rad) are tried at zero by :func:`hold_small_changes`.
HOLD_THRESHOLD = math.radians(20.0)
#: Joints :func:`hold_small_changes` leaves free: the outlet position has three coordinates.
FREE_JOINTS = 3
#: :func:`hold_small_changes`' DLS stops a variant whose step moves no joint by this much (rad):
#: with joints held, half of its calls ran all 40 steps on variants whose free joints sat at
#: their limits short of the goal.  On the 858 DLS batches of 88 plans it saved 56 % of the
#: variant steps, every variant ending as without it (to 1e-9 rad); 1e-10 and more let three
#: stop that crept, then moved on.
HOLD_STALLED = 1e-12
#: ... and after this many steps it gives up on a variant: of 3 875 held variants (103
#: hard-scene plans) 2 546 were on the goal after 5 steps, 2 556 after 10 and 2 557 after 40;
#: the third that never gets there (the held joints keep the goal out of reach, yet every step
#: moves a little) made the batch run all 40.
HOLD_ITERATIONS = 10


def hold_small_changes(boom: BoomGeometry, cost: Callable[[np.ndarray], np.ndarray],
                       q: np.ndarray, q_start: np.ndarray, goal: np.ndarray,
                       tolerance: float = 1e-4) -> np.ndarray:
    """Try each candidate with some of its small joint changes undone; keep what lowers ``cost``.

    Eq. 8's energy is a weighted L1 norm of the joint changes, so on the goal set its minima lie
    where some joints do not move at all (a kink that finite-difference descent only circles
    around), and a joint whose valve stays shut is what an operator would choose too.  For
    every subset of the joints that change by less than :data:`HOLD_THRESHOLD` (leaving at least
    :data:`FREE_JOINTS` free), those joints are put back at their start angles and held while
    DLS brings the outlet back onto the goal with the others; the variant with the lowest cost
    (Eq. 14, infeasible variants included at their penalty) replaces the candidate if it is
    lower and on the goal.  ``q`` is ``(M, n)``.
    """
    q = np.array(np.atleast_2d(q), dtype=float)
    m, n = q.shape
    owners, masks = [], []
    for i, row in enumerate(q):
        small = np.flatnonzero(np.abs(row - q_start) < HOLD_THRESHOLD)
        for size in range(1, min(small.size, n - FREE_JOINTS) + 1):
            for subset in itertools.combinations(small, size):
                mask = np.zeros(n, dtype=bool)
                mask[list(subset)] = True
                owners.append(i)
                masks.append(mask)
    if not masks:
        return q
    owner, held = np.array(owners), np.array(masks)
    trials = np.where(held, q_start, q[owner])
    trials, errors = refine_position(boom, trials, goal, tolerance, held=held,
                                     iterations=HOLD_ITERATIONS, stalled=HOLD_STALLED)
    values = cost(np.concatenate((trials, q)))              # one batch: the trials and q
    trial_cost = np.where(errors <= tolerance * 10.0, values[:len(trials)], np.inf)
    current = values[len(trials):]
    for i in range(m):
        mine = np.flatnonzero(owner == i)
        if mine.size:
            best = mine[np.argmin(trial_cost[mine])]
            if trial_cost[best] < current[i] - 1e-9:
                q[i] = trials[best]
    return q
