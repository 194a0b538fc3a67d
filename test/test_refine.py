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

"""Refinement after the swarm: DLS onto the goal with held joints, and undoing small changes."""

import numpy as np

from boom_planner.config import load_config
from boom_planner.kinematics import in_limits, outlet
from boom_planner.objectives import energy_eq8
from boom_planner import refine
from boom_planner.refine import descend_on_goal, hold_small_changes, refine_position

BOOM = load_config("config/boom_46m.yaml").boom
START = np.deg2rad([10, 40, 120, 160, 170, 170])
#: A motion of the slew, arm 2 and arm 3 only; its outlet is the goal.
TARGET = START + np.deg2rad([20, 0, -25, 15, 0, 0])
GOAL = outlet(BOOM, TARGET)


def test_held_joints_keep_their_angle_while_the_others_reach_the_goal():
    held = np.array([[False, True, False, False, True, True]])
    q, error = refine_position(BOOM, START[None, :], GOAL, tolerance=1e-5, held=held)
    assert error[0] <= 1e-5
    np.testing.assert_array_equal(q[0, held[0]], START[held[0]])
    assert not np.allclose(q[0, ~held[0]], START[~held[0]])


def test_small_changes_are_undone_when_that_saves_energy():
    # Every joint a little off the motion that defines the goal, then DLS back onto the goal:
    # all six joints move, as a swarm candidate's do.
    nudged = TARGET + np.deg2rad([0, 4, 0, 0, -3, 5])
    candidate, error = refine_position(BOOM, nudged[None, :], GOAL, tolerance=1e-5)
    assert error[0] <= 1e-5
    assert (np.abs(candidate[0] - START) > 1e-3).sum() == 6

    def cost(q):
        return energy_eq8(START, q)
    held = hold_small_changes(BOOM, cost, candidate, START, GOAL, tolerance=1e-5)[0]
    assert np.linalg.norm(outlet(BOOM, held) - GOAL) <= 1e-4
    assert in_limits(BOOM, held)
    still = np.abs(held - START) < 1e-12
    assert still.sum() >= 2                      # joints whose valves stay shut
    assert cost(held[None])[0] < cost(candidate)[0] - 1e-3
    assert cost(held[None])[0] <= cost(TARGET[None])[0] + 1e-6


def test_nothing_changes_when_no_small_change_helps():
    def cost(q):
        return -energy_eq8(START, q)             # rewards motion: holding never helps
    candidate, _ = refine_position(BOOM, (TARGET + 0.05)[None, :], GOAL, tolerance=1e-5)
    np.testing.assert_array_equal(
        hold_small_changes(BOOM, cost, candidate, START, GOAL, tolerance=1e-5), candidate)


def test_a_configuration_whose_free_joints_are_at_their_limits_stops_stepping(monkeypatch):
    # Only arm 1 free, at its upper limit, with the goal beyond it: every step is the same
    # clipped zero step, so with ``stalled`` the DLS stops after one instead of running all.
    q = START.copy()
    q[1] = BOOM.joint_max[1]
    held = np.ones((1, BOOM.n_joints), dtype=bool)
    held[0, 1] = False
    goal = outlet(BOOM, q) + np.array([0.0, 0.0, 5.0])
    steps = []
    original = refine.PlanarLevers.of
    monkeypatch.setattr(refine.PlanarLevers, "of", classmethod(
        lambda cls, boom, x: steps.append(len(x)) or original(boom, x)))
    stopped, error = refine_position(BOOM, q[None, :], goal, held=held, stalled=1e-12)
    assert len(steps) == 2                       # the step, then the check that it moved nothing
    steps.clear()
    ran, ran_error = refine_position(BOOM, q[None, :], goal, held=held)
    assert len(steps) == refine.MAX_ITERATIONS
    np.testing.assert_array_equal(stopped, ran)
    np.testing.assert_allclose(error, ran_error, atol=1e-12)


def test_a_batch_refines_each_configuration_as_alone():
    rng = np.random.default_rng(3)
    q = BOOM.joint_min + rng.random((30, BOOM.n_joints)) * (BOOM.joint_max - BOOM.joint_min)
    held = rng.random(q.shape) < 0.3
    batch, errors = refine_position(BOOM, q, GOAL, held=held, stalled=1e-12)
    for i in range(len(q)):
        alone, error = refine_position(BOOM, q[i:i + 1], GOAL, held=held[i:i + 1],
                                       stalled=1e-12)
        np.testing.assert_array_equal(batch[i], alone[0])
        assert abs(errors[i] - error[0]) <= 1e-12


def test_descent_lowers_the_cost_on_the_goal_and_drops_candidates_that_stop():
    # Two candidates on the goal; the cost is flat around the first (its arm 5 a radian
    # below), so it stops after one iteration and only the second is evaluated after that.
    flat = TARGET.copy()
    flat[5] -= 1.0
    held = np.zeros((1, BOOM.n_joints), dtype=bool)
    held[0, 5] = True
    flat_goal_q, _ = refine_position(BOOM, flat[None, :], GOAL, tolerance=1e-5, held=held)
    nudged, _ = refine_position(BOOM, (TARGET + np.deg2rad([0, 4, 0, 0, -3, 5]))[None, :],
                                GOAL, tolerance=1e-5)
    q = np.vstack((flat_goal_q, nudged))
    batches = []

    def cost(x):
        batches.append(len(x))
        return np.where(x[:, 5] < TARGET[5] - 0.6, 0.0, energy_eq8(START, x))
    descended = descend_on_goal(BOOM, cost, q, GOAL, tolerance=1e-5)
    sizes = list(batches)
    np.testing.assert_array_equal(descended[0], q[0])
    assert cost(descended[1:])[0] < cost(q[1:])[0] - 1e-3
    assert np.linalg.norm(outlet(BOOM, descended) - GOAL, axis=-1).max() <= 1e-4
    n, trials = BOOM.n_joints, len(refine.NULL_SPACE_STEPS)
    assert sizes[:2] == [2 + 2 * 2 * n, 2 * trials]     # both, with their own cost first
    assert len(sizes) > 4 and set(sizes[2:]) <= {2 * n, trials}   # then the second only
    alone = descend_on_goal(BOOM, cost, q[1:], GOAL, tolerance=1e-5)
    np.testing.assert_array_equal(descended[1], alone[0])
