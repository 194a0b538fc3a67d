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

"""The shortcut of :class:`.PathChecker`: which via-points it keeps, and how many screens; the leg
verdicts its verification keeps."""

import math

import numpy as np
import pytest

from boom_planner.budget import SearchBudget
from boom_planner.collision import CollisionModel
from boom_planner.config import load_config
from boom_planner.path_check import SHORTCUT_PROBES, LegCheck, PathChecker
from boom_planner.scene import scene_from_mapping

CONFIG46 = load_config("config/boom_46m.yaml")
#: A block 20-30 m out at 45 deg of slew, 8 m high: in the way of the low boom slewing from 0 to
#: 90 deg, far below it raised.
BLOCK = scene_from_mapping({"obstacles": [
    {"name": "block", "type": "box", "size": [10.0, 10.0, 8.0],
     "position": [25.0 * math.cos(math.pi / 4), 25.0 * math.sin(math.pi / 4), 0.0],
     "clearance": 1.0},
    {"name": "ground", "type": "ground", "z": -3.8}]}, 0.5, "industry")


def _detour(points: int) -> np.ndarray:
    """The stretched boom low at slew 0, raised to 80 deg, slewed to 90 deg and lowered again:
    ``points`` waypoints a stretch, evenly spaced (a dense path, as a lattice chain is)."""
    low, high = math.radians(12.0), math.radians(80.0)
    corners = np.array([[0.0, low], [0.0, high], [math.pi / 2, high], [math.pi / 2, low]])
    stretches = [a + np.linspace(0.0, 1.0, points, endpoint=False)[:, None] * (b - a)
                 for a, b in zip(corners[:-1], corners[1:])]
    slew_and_arm_1 = np.vstack(stretches + [corners[-1:]])
    return np.hstack((slew_and_arm_1, np.full((len(slew_and_arm_1), 4), math.pi)))


@pytest.fixture
def checker():
    collision = CollisionModel(CONFIG46.boom, BLOCK, CONFIG46.collision)
    return PathChecker(collision, CONFIG46.trajectory.check_step, SearchBudget())


@pytest.mark.parametrize("check", [LegCheck.SCREENED, LegCheck.VERIFIED])
def test_the_shortcut_keeps_points_of_the_path_joined_by_clear_legs(checker, check):
    path = _detour(15)
    assert not checker.is_clear(path[[0, -1]], check)       # (straight through the block)
    short = checker.shortcut(path, check)
    kept = [int(np.flatnonzero((path == row).all(axis=1))[0]) for row in short]
    assert kept[0] == 0 and kept[-1] == len(path) - 1 and kept == sorted(kept)
    assert 2 < len(short) < len(path) // 3
    for a, b in zip(short[:-1], short[1:]):
        assert checker.is_clear(np.vstack((a, b)), check)
    assert checker.verify(short).collision_free


def test_the_shortcut_screens_several_legs_a_round(checker):
    """From the start the farthest joinable point is narrowed down four legs a round, in one
    screen each: at most log4 of the path's points rounds (bisection took 1 + log2: 9 rounds
    here), then the end is joined from that point in one more."""
    path = _detour(30)
    batches = []
    refused = checker.refused

    def counted(paths):
        batches.append(len(paths))
        return refused(paths)
    checker.refused = counted
    short = checker.shortcut(path, LegCheck.SCREENED)
    assert len(short) == 3
    assert len(batches) <= math.ceil(math.log(len(path), SHORTCUT_PROBES)) + 1
    assert max(batches) == SHORTCUT_PROBES


def _over_the_block(elevation_deg: float) -> np.ndarray:
    """The stretched boom at ``elevation_deg`` slewing from 20 to 70 deg: beside the block at
    both ends, over it (at 16 deg: 0.2 m inside its 1 m clearance) midway."""
    a = np.array([math.radians(20.0), math.radians(elevation_deg), *[math.pi] * 4])
    b = a.copy()
    b[0] = math.radians(70.0)
    return np.vstack((a, b))


def test_legs_verified_since_forget_are_not_advanced_again_and_give_a_full_checks_verdicts(
        checker):
    """A leg's verdict is kept once verified, in a clear path or in one refused at it: paths
    through known legs take no FCL advancement and get the verdict, violation index, reason
    and smallest clearance that a fresh model finds; :meth:`.CollisionModel.forget` drops the
    verdicts."""
    collision = checker.collision
    raised = _over_the_block(30.0)
    grazing = [_over_the_block(elevation) for elevation in (16.4, 16.5, 16.6, 16.7)]
    clear = [_over_the_block(elevation) for elevation in (17.0, 20.0, 25.0)]
    crossed = np.deg2rad([[0, 60, 30, 90, 0, 0], [0, 60, 40, 40, 180, 180]])  # arm 4 through 1
    paths = ([np.vstack((raised[::-1], leg[::-1])) for leg in grazing]   # refused at leg 2
             + [np.vstack((leg, raised[::-1])) for leg in clear] + [crossed])
    first = [collision.verify_legs(path, 0.05) for path in paths]
    assert [v.collision_free for v in first] == [False] * 4 + [True] * 3 + [False]
    assert not any(collision.coarsely_refused(paths[:4], 0.05))    # (refused on FCL's word)
    assert all(v.first_violation > 0 and v.reason.startswith("block") for v in first[:4])
    assert first[-1].reason == "two arms cross each other"
    advanced = []
    advance = collision._advance

    def counted(*args):
        advanced.append(args)
        return advance(*args)
    collision._advance = counted
    fresh = CollisionModel(CONFIG46.boom, BLOCK, CONFIG46.collision)
    for path in paths + [path[:2] for path in paths[:7]] + [path[1:] for path in paths[4:7]]:
        expected, got = fresh.verify_legs(path, 0.05), collision.verify_legs(path, 0.05)
        assert (got.collision_free, got.first_violation, got.reason) == (
            expected.collision_free, expected.first_violation, expected.reason)
        assert got.min_clearance == pytest.approx(expected.min_clearance)
    assert not advanced
    collision.forget()
    assert collision.verify_legs(paths[0], 0.05) == first[0] and advanced


def test_a_leg_that_grazes_a_clearance_is_mended_through_a_midpoint_moved_in_one_arm_joint(
        checker):
    leg = _over_the_block(16.0)
    assert checker.verify(leg[:1]).collision_free and checker.verify(leg[1:]).collision_free
    assert not checker.verify(leg).collision_free
    mended = checker.mended(leg)
    assert mended is not None and len(mended.waypoints) == 3
    np.testing.assert_array_equal(mended.waypoints[[0, -1]], leg)
    moved = mended.waypoints[1] - leg.mean(axis=0)
    assert np.count_nonzero(np.abs(moved) > 1e-12) == 1
    # Arm 1 raised by the least move (of the least moves, the one most clear of the block):
    assert moved[1] == pytest.approx(math.radians(min(checker.budget.detour_deg)))
    whole = checker.verify(mended.waypoints)
    assert mended.verification.collision_free and whole.collision_free
    assert mended.verification.min_clearance == pytest.approx(whole.min_clearance)
    assert whole.min_clearance > BLOCK.obstacles[0].clearance


def test_only_the_refused_legs_of_a_path_are_mended(checker):
    leg = _over_the_block(16.0)
    before, after = leg[0].copy(), leg[1].copy()
    before[1] = after[1] = math.radians(40.0)           # (raised well above the block)
    path = np.vstack((before, leg, after))
    assert checker.verify(path[:2]).collision_free and checker.verify(path[2:]).collision_free
    mended = checker.mended(path)
    assert mended is not None and mended.verification.collision_free
    np.testing.assert_array_equal(mended.waypoints[[0, 1, 3, 4]], path)
    assert checker.verify(mended.waypoints).collision_free


def test_a_leg_deep_in_an_obstacle_is_not_mended(checker):
    """Midway 1 m inside the block: a midpoint moved up to 5 deg in any arm joint is still in
    its clearance."""
    leg = _over_the_block(10.0)
    assert checker.mended(leg) is None
