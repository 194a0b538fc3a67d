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

"""The boom's workspace: which obstacles of a scene a plan can be affected by at all.

Every point of the boom lies within ``reach + link_radius`` of the arm-1 pivot
``(0, 0, base_height)``, whatever the joints.  An obstacle whose bounding sphere stays farther
from the pivot than that plus its clearance and the f4 influence distance (Eq. 12: beyond it the
obstacle term is zero) can neither be hit nor change a fitness, so a site model may send
thousands of far obstacles without slowing a plan down.  The ground (unbounded) is always kept.
"""

from __future__ import annotations

import numpy as np

from .config import BoomGeometry, CollisionSettings
from .scene import Obstacle, Scene


def within_reach(obstacle: Obstacle, boom: BoomGeometry, settings: CollisionSettings) -> bool:
    """Whether ``obstacle`` can touch the boom or its Eq. 12 term (see the module docstring)."""
    if not np.isfinite(obstacle.bounding_radius):
        return True
    pivot = np.array([0.0, 0.0, boom.base_height])
    gap = float(np.linalg.norm(obstacle.position - pivot)) - obstacle.bounding_radius
    return gap <= boom.reach + boom.link_radius + obstacle.clearance + settings.influence_distance


def reachable_scene(scene: Scene, boom: BoomGeometry, settings: CollisionSettings) -> Scene:
    """The obstacles of ``scene`` that are :func:`within_reach`, in their order."""
    return Scene(tuple(o for o in scene.obstacles if within_reach(o, boom, settings)))


def with_ground(scene: Scene, boom: BoomGeometry, clearance: float) -> Scene:
    """``scene`` standing on the ground ``boom.ground_depth`` below boom_base (with
    ``clearance``), unless it has a ground of its own: a truck stands on the ground."""
    if any(o.kind == "ground" for o in scene.obstacles):
        return scene
    return scene.merged([Obstacle("ground", "ground", clearance, z=-boom.ground_depth)])
