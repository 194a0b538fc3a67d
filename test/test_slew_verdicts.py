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

"""Lattice node verdicts found arm by arm are the whole boom's verdicts."""

import numpy as np
import pytest

from boom_planner.collision import CollisionModel
from boom_planner.config import load_config
from boom_planner.lattice_cache import LatticeStore
from boom_planner.scene import load_scene
from boom_planner.slew_verdicts import SlewVerdicts

CONFIG46 = load_config("config/boom_46m.yaml")
STORE = LatticeStore()
SCENES = ("config/scenes/power_line.yaml", "config/scenes/two_boxes.yaml",
          "config/scenes/building.yaml", "bench/scenes/line_220kv.yaml",
          "bench/scenes/tank_left.yaml", "bench/scenes/building_12m.yaml")


def search_like_batches(lattice, rng, count=60):
    """Batches as a lattice search asks them: a few nodes and the free nodes one step beyond
    them (most of which share all but one joint with a node before them)."""
    free = np.flatnonzero(lattice.free)
    batches = []
    for _ in range(count):
        seeds = rng.choice(free, int(rng.integers(1, 12)))
        batches.append(np.concatenate((seeds, lattice.neighbours(seeds))))
    return batches


def counting(collision):
    """``collision`` with its segment distances counted: the rows of each call, appended."""
    rows = []
    measured = collision.segment_distances

    def counted(start, end, horizon=None):
        rows.append(start.shape[0])
        return measured(start, end, horizon)

    collision.segment_distances = counted
    return rows


def obstacle_slews(scene):
    """The slews facing each obstacle but the ground (a power line: its conductor's middle),
    where a random lattice node's verdict can go either way."""
    middles = [(o.start + o.end) / 2.0 if o.kind == "power_line" else o.position
               for o in scene.obstacles if o.kind != "ground"]
    return [float(np.arctan2(m[1], m[0])) for m in middles]


def whole_boom_clear(collision, lattice, nodes, slew):
    distances = collision.obstacle_distances(lattice.configurations(nodes, slew), horizon=0.0)
    return (distances >= collision.clearances).all(axis=1)


@pytest.mark.parametrize("path", SCENES)
def test_verdicts_found_arm_by_arm_are_the_whole_booms(path, rng=np.random.default_rng(16)):
    scene = load_scene(path, 0.5, "industry")
    collision = CollisionModel(CONFIG46.boom, scene, CONFIG46.collision)
    lattice = STORE.get(CONFIG46.boom, CONFIG46.collision, scene)
    tested = []
    for slew in obstacle_slews(scene):
        verdicts = SlewVerdicts(lattice, collision, slew)
        batches = search_like_batches(lattice, rng)
        found = [verdicts.clear(batch) for batch in batches]
        nodes = np.concatenate(batches)
        expected = whole_boom_clear(collision, lattice, nodes, slew)
        assert np.array_equal(np.concatenate(found), expected)
        assert np.array_equal(verdicts.clear(nodes[::-1]), expected[::-1])   # (kept)
        tested.append(expected)
    tested = np.concatenate(tested)
    assert tested.sum() > 100 and (~tested).sum() > 100     # (both verdicts are tested)


def test_inner_arms_are_measured_once_per_joint_prefix(rng=np.random.default_rng(5)):
    """Nodes that differ in the last joint alone share four arms: the first batch of them
    measures those four and each node's last arm, a second batch its nodes' last arms alone,
    or nothing when the four are not clear (every node of it refused)."""
    scene = load_scene("config/scenes/power_line.yaml", 0.5, "industry")
    collision = CollisionModel(CONFIG46.boom, scene, CONFIG46.collision)
    lattice = STORE.get(CONFIG46.boom, CONFIG46.collision, scene)
    rows = counting(collision)
    last = lattice.shape[-1]
    prefixes = np.flatnonzero(lattice.free.reshape(-1, last).sum(axis=1) >= 6)
    refused_inner = 0
    for prefix in rng.choice(prefixes, 40, replace=False):
        slew = float(rng.uniform(-np.pi, np.pi))
        verdicts = SlewVerdicts(lattice, collision, slew)
        nodes = prefix * last + np.arange(last)
        nodes = nodes[lattice.free[nodes]]
        first, second = nodes[::2], nodes[1::2]
        rows.clear()
        first_clear = verdicts.clear(first)
        assert rows == [4 + first.size]
        rows.clear()
        second_clear = verdicts.clear(second)
        assert rows == ([second.size] if first_clear.any() else [])
        assert np.array_equal(first_clear, whole_boom_clear(collision, lattice, first, slew))
        assert np.array_equal(second_clear, whole_boom_clear(collision, lattice, second, slew))
        refused_inner += not first_clear.any()
    assert 0 < refused_inner < 40      # (both cases are tested)
