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

"""RRT-Connect's leg check: its probe of every few samples refuses exactly what the whole check
refuses."""

import numpy as np
import pytest

from boom_planner.collision import CollisionModel
from boom_planner.config import load_config
from boom_planner.rrt_connect import EDGE_MARGIN, EXTEND_STEP, PROBE_EVERY, RRTConnect
from boom_planner.scene import load_scene
from boom_planner.trajectory import check_samples, joint_levers

CONFIG = load_config("config/boom_46m.yaml")
BOOM = CONFIG.boom


def whole_check(collision: CollisionModel, a: np.ndarray, b: np.ndarray) -> bool:
    """The leg check without the probe: every sample's crossing, then its clearances."""
    samples = check_samples(BOOM, a, b, CONFIG.trajectory.check_step)
    if (collision.crossing_depth(samples) > 0).any():
        return False
    distances = collision.obstacle_distances(samples, horizon=EDGE_MARGIN)
    if (distances >= collision.clearances + EDGE_MARGIN).all():
        return True
    if (distances < collision.clearances).any():
        return False
    return collision.verify(samples).collision_free


@pytest.mark.parametrize("scene_file", ["power_line.yaml", "building.yaml", "two_boxes.yaml"])
def test_the_probe_refuses_only_legs_the_whole_check_refuses(scene_file):
    scene = load_scene(f"config/scenes/{scene_file}", 0.5, "industry")
    collision = CollisionModel(BOOM, scene, CONFIG.collision)
    search = RRTConnect(BOOM, collision, CONFIG.trajectory.check_step)
    rng = np.random.default_rng(3)
    low, high = BOOM.joint_min, BOOM.joint_max
    levers = joint_levers(BOOM)
    probed = 0
    for _ in range(120):
        a = low + rng.random(BOOM.n_joints) * (high - low)
        b = low + rng.random(BOOM.n_joints) * (high - low)
        b = a + (b - a) * min(1.0, EXTEND_STEP / float(np.abs(b - a) @ levers))  # one extension
        samples = check_samples(BOOM, a, b, CONFIG.trajectory.check_step)
        probed += search._refused_at(samples[::PROBE_EVERY])
        assert search.edge_free(a, b) == whole_check(collision, a, b)
    assert probed > 10          # the probe decided many of the legs (most random legs are refused)
