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

"""The fine escape's search on a plane of two arm joints (and a slew it must leave alone)."""

import math

import numpy as np
import pytest

from boom_planner.errors import PlanCancelled
from boom_planner.fine_escape import fine_escape

STEP = math.radians(1.0)
START = np.array([0.7, 0.0, 0.0])        # slew, two arm joints (rad)


def wall_at(column: float):
    """Legs are passable unless they end at arm joint 1 >= ``column`` with arm joint 2 below
    3 steps: a wall with a gap above it.  Records every leg asked about."""
    legs = []

    def passable(origin, reached):
        legs.extend((origin.copy(), end.copy()) for end in reached)
        return ~((reached[:, 1] >= column - 1e-9) & (reached[:, 2] < 3 * STEP - 1e-9))
    return passable, legs


def beyond(column: float):
    asked = []

    def leaves(q):
        asked.append(q.copy())
        return bool(q[1] >= column + 1e-9)
    return leaves, asked


def no_lean(q):
    return np.zeros(len(q))


def test_the_escape_steps_one_arm_joint_one_step_on_passable_legs_to_where_it_leaves():
    passable, legs = wall_at(2 * STEP)
    leaves, _ = beyond(2 * STEP)
    chain = fine_escape(START, STEP, expansions=200, exits=200, passable=passable,
                        leaning=no_lean, leaves=leaves)
    assert chain is not None
    assert np.array_equal(chain[0], START)
    assert chain[-1][1] > 2 * STEP and chain[-1][2] >= 3 * STEP - 1e-9   # over the wall
    steps = np.diff(chain, axis=0)
    assert np.allclose(steps[:, 0], 0.0)                                # the slew stays
    assert np.allclose(np.abs(steps[:, 1:]).sum(axis=1), STEP)          # one joint, one step
    asked = {(a.tobytes(), b.tobytes()) for a, b in legs}
    for a, b in zip(chain[:-1], chain[1:]):
        assert (a.tobytes(), b.tobytes()) in asked
        assert passable(a, b[None, :])[0]


def test_leaves_is_asked_only_where_nothing_leans_on_the_layer_tolerance():
    """Arm joint 2 below 2 steps leans (a crossing the stack's tolerance admits): the search
    goes there last, and never asks the costly question in such a configuration."""
    passable, _ = wall_at(math.inf)
    leaves, asked = beyond(1 * STEP)

    def leaning(q):
        return np.maximum(2 * STEP - q[:, 2], 0.0)
    chain = fine_escape(START, STEP, expansions=200, exits=200, passable=passable,
                        leaning=leaning, leaves=leaves)
    assert chain is not None
    assert asked and all(q[2] >= 2 * STEP - 1e-9 for q in asked)
    assert leaning(chain[-1:])[0] == 0.0


def test_a_start_with_no_passable_leg_gets_none_after_asking_about_its_neighbours():
    def passable(origin, reached):
        legs.append(len(reached))
        return np.zeros(len(reached), dtype=bool)
    legs = []
    leaves, asked = beyond(math.inf)
    assert fine_escape(START, STEP, expansions=50, exits=50, passable=passable,
                       leaning=no_lean, leaves=leaves) is None
    assert len(asked) == 1 and np.array_equal(asked[0], START)
    assert legs == [4]                               # its four neighbours, once


def test_leaves_is_asked_at_most_exits_times_and_the_search_ends_there():
    passable, legs = wall_at(math.inf)
    leaves, asked = beyond(math.inf)
    assert fine_escape(START, STEP, expansions=100, exits=3, passable=passable,
                       leaning=no_lean, leaves=leaves) is None
    assert len(asked) == 3
    assert len(legs) == 4 + 3 + 2     # the start's neighbours, then the unseen ones of two more


def test_a_cancelled_escape_raises():
    passable, _ = wall_at(math.inf)
    polls = [0]

    def cancelled():
        polls[0] += 1
        return polls[0] > 4

    with pytest.raises(PlanCancelled):
        fine_escape(START, STEP, expansions=100, exits=100, passable=passable, leaning=no_lean,
                    leaves=beyond(math.inf)[0], cancelled=cancelled)
    assert polls[0] == 5
