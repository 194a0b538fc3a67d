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
from boom_planner.refine import hold_small_changes, refine_position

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
