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

"""Random scenes of issue 16's four kinds, drawn from a seed: scenes the planner was not tuned on.

The bench's 16 hard scenes (``bench/scenes``) are fixed; an independent check builds its own.
These are drawn anew for each seed, with the truck's cab, outriggers and ground of the hard
scenes, and written as scene files (:func:`write_scenes`); ``bench/scenes_bench.py
--random-scenes SEED`` draws the hard sets' goals on them (:func:`goals.hard_sets`).  The ranges:

* ``rboxes``: two blocks 4-10 m wide, 5-12 m deep and 6-22 m tall, 12-24 m from the slewing
  axis, 5-10 m apart, in front of, beside or behind the truck (the boom works between them);
* ``rtank``: a spherical tank of 5-12 m radius standing on the ground, its surface 5-14 m from
  the axis, in any direction;
* ``rline``: a 110, 132, 220 or 380 kV line (industry clearance), 12-30 m up, passing 6-25 m
  from the axis in any direction;
* ``rbuilding``: a building face 10-25 m away, 8-25 m tall, in front of, beside or behind the
  truck, with a 20 kV line 5-10 m above its edge and up to 3 m in front of it.

A scene whose transport pose is not clear (a block or tank over the folded boom) is drawn again.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

#: The arm-1 pivot stands this high above the ground (m; the hard scenes' ground).
PIVOT_HEIGHT = 3.8
#: The truck in every hard scene: cab and outriggers (the folded boom rests above them), ground.
TRUCK: list[dict[str, Any]] = [
    {"name": "cab", "type": "box", "size": [2.4, 2.5, 3.0], "position": [7.5, 0.0, -2.3],
     "clearance": 0.3},
    {"name": "outrigger_front_left", "type": "box", "size": [0.6, 6.0, 0.8],
     "position": [1.5, 3.5, -3.4], "clearance": 0.3},
    {"name": "outrigger_front_right", "type": "box", "size": [0.6, 6.0, 0.8],
     "position": [1.5, -3.5, -3.4], "clearance": 0.3},
    {"name": "ground", "type": "ground", "z": -PIVOT_HEIGHT},
]
#: Unit directions of the axis-aligned kinds (boxes, buildings): front, left, behind, right.
SIDES = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))
#: Scenes drawn per kind.
SCENES_PER_KIND = 4


def _blocks(rng: np.random.Generator) -> list[dict[str, Any]]:
    ux, uy = SIDES[rng.integers(4)]
    distance, gap = rng.uniform(12.0, 24.0), rng.uniform(5.0, 10.0)
    blocks = []
    for k, side in enumerate((1.0, -1.0)):
        width, depth, height = rng.uniform(4.0, 10.0), rng.uniform(5.0, 12.0), rng.uniform(6, 22)
        along, across = distance + depth / 2, side * (gap + width) / 2
        x, y = (ux * along, across) if ux else (across, uy * along)
        size = [depth, width, height] if ux else [width, depth, height]
        blocks.append({"name": f"block_{k}", "type": "box", "size": size,
                       "position": [x, y, height / 2 - PIVOT_HEIGHT], "clearance": 1.0})
    return blocks


def _tank(rng: np.random.Generator) -> list[dict[str, Any]]:
    radius = rng.uniform(5.0, 12.0)
    distance, azimuth = radius + rng.uniform(5.0, 14.0), rng.uniform(-math.pi, math.pi)
    return [{"name": "tank", "type": "sphere", "radius": radius, "clearance": 1.0,
             "position": [distance * math.cos(azimuth), distance * math.sin(azimuth),
                          radius - PIVOT_HEIGHT]}]


def _line(rng: np.random.Generator) -> list[dict[str, Any]]:
    kv = float(rng.choice([110.0, 132.0, 220.0, 380.0]))
    height, offset = rng.uniform(12.0, 30.0), rng.uniform(6.0, 25.0)
    azimuth = rng.uniform(-math.pi, math.pi)
    normal = np.array([math.cos(azimuth), math.sin(azimuth)])
    along = np.array([-normal[1], normal[0]])
    ends = [offset * normal + s * 60.0 * along for s in (-1.0, 1.0)]
    return [{"name": f"line_{int(kv)}kv", "type": "power_line", "voltage_kv": kv,
             "start": [*map(float, ends[0]), height], "end": [*map(float, ends[1]), height]}]


def _building(rng: np.random.Generator) -> list[dict[str, Any]]:
    face, height, depth = rng.uniform(10.0, 25.0), rng.uniform(8.0, 25.0), 20.0
    ux, uy = SIDES[rng.integers(4)]
    over, ahead = rng.uniform(5.0, 10.0), rng.uniform(0.0, 3.0)
    tall = height + PIVOT_HEIGHT
    size = [depth, 40.0, tall] if ux else [40.0, depth, tall]
    centre = [ux * (face + depth / 2), uy * (face + depth / 2), tall / 2 - PIVOT_HEIGHT]
    at = face - ahead
    ends = ([[ux * at, -40.0], [ux * at, 40.0]] if ux else [[-40.0, uy * at], [40.0, uy * at]])
    z = height + over - PIVOT_HEIGHT
    return [{"name": "building", "type": "box", "size": size, "position": centre,
             "clearance": 1.0},
            {"name": "line_20kv", "type": "power_line", "voltage_kv": 20.0,
             "start": [*ends[0], z], "end": [*ends[1], z]}]


#: Each kind's obstacles besides the truck.
KINDS: dict[str, tuple[str, Callable[[np.random.Generator], list[dict[str, Any]]]]] = {
    "rboxes": ("two random blocks the boom works between", _blocks),
    "rtank": ("a random spherical tank beside the truck", _tank),
    "rline": ("a random 110-380 kV line crossing the work area (industry clearance)", _line),
    "rbuilding": ("a random building face 10-25 m away with a line above its edge", _building),
}


def write_scenes(seed: int, directory: Path, transport_clear: Callable[[Path], bool]
                 ) -> dict[str, tuple[str, tuple[str, ...]]]:
    """Draw :data:`SCENES_PER_KIND` scenes of each kind from ``seed`` into ``directory`` (one
    YAML file each, ``<kind>_<k>``) and return them as :data:`goals.HARD_KINDS` does: kind ->
    (description, scene names).  ``transport_clear(path)``: whether the transport pose is clear
    in that scene file (else it is drawn again)."""
    rng = np.random.default_rng(seed)
    directory.mkdir(parents=True, exist_ok=True)
    kinds = {}
    for kind, (description, draw) in KINDS.items():
        names: list[str] = []
        while len(names) < SCENES_PER_KIND:
            path = directory / f"{kind}_{len(names)}.yaml"
            path.write_text(yaml.safe_dump({"obstacles": draw(rng) + TRUCK}, sort_keys=False))
            if transport_clear(path):
                names.append(path.stem)
        kinds[kind] = (description, tuple(names))
    return kinds
