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

"""What the scenes leave out of the truck: its chassis and the turret under the arm-1 pivot.

    .venv/bin/python bench/truck_body.py [--goals 10] [--plans 3]

The scene files model the cab and the outriggers, not the chassis behind the cab nor the
slewing gear (turret) under the pivot.  Three measurements on issue 16's hard scenes
(``goals.hard_sets``):

1. how many of the random opened-boom starts pass an arm through an envelope of the chassis
   (:data:`CHASSIS`) and turret (:data:`TURRET`), FCL with their 0.3 m clearance;
2. how deep below the pivot the planned motions out of the transport pose take an arm centre
   line within :data:`AXIS_RADIUS` of the slewing axis (where every truck has its turret);
3. whether plans out of the transport pose exist at all once a turret envelope, wide or slim,
   is part of the scene.

The planar model stacks the folded arms exactly in the pivot's plane, so arm 4 (10 m) folded
onto arm 3 (8 m) reaches 2 m past the pivot; unfolding swings that end under the pivot.  A real
boom's pin offsets and layer heights keep it clear; the model has none, which is why the turret
stays out of the shipped scenes (see the README, "What is simulated, honestly").
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from boom_planner.kinematics import joint_points  # noqa: E402
from boom_planner.planner import Planner  # noqa: E402
from boom_planner.scene import Scene, load_scene  # noqa: E402
from boom_planner.trajectory import check_samples  # noqa: E402

import goals  # noqa: E402

#: Frame, pump and hopper behind the cab (boom_base frame, the pivot 3.8 m above the ground).
CHASSIS = """  - name: chassis
    type: box
    size: [10.8, 2.5, 1.8]
    position: [0.9, 0.0, -2.9]
    clearance: 0.3
"""
#: The slewing gear under the pivot: radius (m) and top below the pivot (m), wide and slim.
TURRETS = ((1.1, 1.0), (0.8, 1.5), (0.6, 2.0))
TURRET = """  - name: turret
    type: cylinder
    radius: {radius}
    length: 1.0
    position: [0.0, 0.0, {centre}]
    clearance: 0.3
"""
#: Arm points this close (m) to the slewing axis are where a turret stands.
AXIS_RADIUS = 1.5


def with_obstacles(scene_path: Path, extra: str, directory: Path) -> Scene:
    """The scene of ``scene_path`` with ``extra`` obstacles (YAML list items) added."""
    text = scene_path.read_text().replace("obstacles:\n", "obstacles:\n" + extra, 1)
    path = directory / scene_path.name
    path.write_text(text)
    return load_scene(path, 0.5, "industry")


def lowest_near_axis(planner: Planner, waypoints: np.ndarray) -> float:
    """The lowest arm centre-line point (m, pivot = 0) within :data:`AXIS_RADIUS` of the
    slewing axis along the path, at the planner's check step."""
    boom = planner.boom
    samples = np.vstack([check_samples(boom, a, b, planner.config.trajectory.check_step)
                         for a, b in zip(waypoints[:-1], waypoints[1:])])
    points = joint_points(boom, samples)
    t = np.linspace(0.0, 1.0, 21)[None, None, :, None]
    along = points[:, :-1, None, :] + (points[:, 1:, None, :] - points[:, :-1, None, :]) * t
    near = np.hypot(along[..., 0], along[..., 1]) < AXIS_RADIUS
    return float(np.where(near, along[..., 2], np.inf).min())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=25, help="cases per hard scene")
    parser.add_argument("--plans", type=int, default=3,
                        help="transport-start plans per scene for measurements 2 and 3")
    args = parser.parse_args(argv)
    sets = goals.hard_sets(args.goals)
    through, opened, dips, refused, planned = 0, 0, [], {t: 0 for t in TURRETS}, 0
    with tempfile.TemporaryDirectory() as directory:
        for goal_set in sets:
            config, scene = goals.load(goal_set.config_path, goal_set.scene_path)
            transport = config.boom.transport_pose
            body = (CHASSIS + TURRET.format(radius=TURRETS[0][0],
                                            centre=-TURRETS[0][1] - 0.5))
            body_model = Planner(config, with_obstacles(goal_set.scene_path, body,
                                                        Path(directory))).collision
            for case in goal_set.cases:
                if np.array_equal(case.start, transport):
                    continue
                opened += 1
                through += not body_model.verify(case.start[None, :]).collision_free
            from_transport = [c for c in goal_set.cases
                              if np.array_equal(c.start, transport)][:args.plans]
            planner = Planner(config, scene)
            planner.warm_up()
            for case in from_transport:
                result = planner.plan(case.start, case.goal, seed=case.seed)
                if result.success:
                    dips.append(lowest_near_axis(planner, result.trajectory.waypoints))
            for radius, top in TURRETS:
                turret = TURRET.format(radius=radius, centre=-top - 0.5)
                with_turret = Planner(config, with_obstacles(goal_set.scene_path, turret,
                                                             Path(directory)))
                for case in from_transport:
                    result = with_turret.plan(case.start, case.goal, seed=case.seed)
                    refused[(radius, top)] += not result.success
            planned += len(from_transport)
            print(f"{goal_set.name:30s} done", flush=True)
    dips = np.array(dips)
    print(f"\n1. opened-boom starts through the chassis or turret envelope: {through} of {opened}")
    print(f"2. {len(dips)} plans out of the transport pose: the lowest arm centre line within "
          f"{AXIS_RADIUS:g} m of the slewing axis lies {-np.median(dips):.2f} m below the pivot "
          f"(median; {-dips.max():.2f}-{-dips.min():.2f} m)")
    for (radius, top), count in refused.items():
        print(f"3. turret r {radius:g} m, top {top:g} m below the pivot: {count} of {planned} "
              "plans out of the transport pose fail")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
