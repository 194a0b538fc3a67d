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

"""Goal sets of the benchmark: the paper's two cases, random reachable goals, obstacle scenes.

Every set is a list of :class:`Case` drawn from a fixed seed, so a run is reproducible.  Random
goals are the outlet (FK) of random in-limit configurations, so each has at least one solution:

* ``random_*``: configurations free of self-collision (arms not crossing), starts likewise;
* scenes: configurations that pass ``collision.verify`` (FCL clearances and self-collision) and
  whose outlet the planner does not refuse (outside every obstacle's clearance), starts likewise.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from boom_planner.config import PlannerConfig, load_config
from boom_planner.kinematics import outlet
from boom_planner.refine import refine_position
from boom_planner.planner import GoalRejected, Planner
from boom_planner.scene import Scene, load_scene

ROOT = Path(__file__).resolve().parent.parent
PAPER_SIM = ROOT / "config" / "paper_sim.yaml"
BOOM_46M = ROOT / "config" / "boom_46m.yaml"
SCENES = ROOT / "config" / "scenes"

#: Section 5 start (deg) and goal (ROS frame, m); Section 6 goal (from the transport pose).
SECTION5_START_DEG = (0.0, 60.0, 150.0, 150.0, 162.0, 150.0)
SECTION5_GOAL = (30.0, 0.0, 20.0)
SECTION6_GOAL = (45.5, 0.0, 1.5)
#: Seed of every random draw of goals and starts (one offset per set).
GOAL_SEED = 20130


@dataclass(frozen=True)
class Case:
    """One planning problem: boom, scene, start (rad), goal (m) and the planner's seed."""

    set_name: str
    config_path: Path
    scene_path: Path | None
    start: np.ndarray
    goal: np.ndarray
    seed: int


@dataclass(frozen=True)
class GoalSet:
    """A named list of cases on one boom and one scene."""

    name: str
    description: str
    config_path: Path
    scene_path: Path | None
    cases: list[Case]


def load(config_path: Path, scene_path: Path | None) -> tuple[PlannerConfig, Scene]:
    """The configuration and (possibly empty) scene of a set."""
    config = load_config(config_path)
    scene = (load_scene(scene_path, config.collision.default_clearance,
                        config.collision.power_line_rule) if scene_path else Scene())
    return config, scene


def paper_case(name: str, seeds: int) -> GoalSet:
    """Section 5 (paper_sim, no obstacles) or Section 6 (46 m boom from transport), many seeds."""
    if name == "paper_s5":
        config_path, start = PAPER_SIM, np.deg2rad(SECTION5_START_DEG)
        goal, text = np.array(
            SECTION5_GOAL), "Section 5: paper_sim, start [0,60,150,150,162,150] deg"
    else:
        config_path = BOOM_46M
        start = load_config(BOOM_46M).boom.transport_pose
        goal, text = np.array(SECTION6_GOAL), "Section 6: 46 m boom, transport pose"
    cases = [Case(name, config_path, None, start, goal, seed) for seed in range(seeds)]
    where = ", ".join(f"{v:g}" for v in goal)
    return GoalSet(name, f"{text} -> goal ({where}) m", config_path, None, cases)


def _draw(planner: Planner, rng: np.random.Generator, count: int,
          with_scene: bool) -> np.ndarray:
    """``count`` random in-limit configurations that are free of collision.

    Without a scene "free" means no crossing arms; with one it means ``collision.verify`` passes
    and the planner accepts the outlet as a goal (outside every clearance).  Drawn in batches.
    """
    boom = planner.boom
    kept: list[np.ndarray] = []
    while len(kept) < count:
        q = boom.joint_min + rng.random((256, boom.n_joints)) * (boom.joint_max - boom.joint_min)
        q = q[~planner.collision.self_collisions(q)]
        for row in q:
            if with_scene:
                if not planner.collision.verify(row[None, :]).collision_free:
                    continue
                try:
                    planner.check_goal(outlet(boom, row))
                except GoalRejected:
                    continue
            kept.append(row)
            if len(kept) == count:
                break
    return np.vstack(kept)


def random_set(name: str, config_path: Path, scene_path: Path | None, count: int,
               offset: int, goal_seed: int = GOAL_SEED) -> GoalSet:
    """``count`` random reachable goals with random collision-free starts on one boom/scene
    (drawn from ``goal_seed + offset``)."""
    config, scene = load(config_path, scene_path)
    planner = Planner(config, scene)
    rng = np.random.default_rng(goal_seed + offset)
    with_scene = scene_path is not None
    targets = _draw(planner, rng, count, with_scene)
    starts = _draw(planner, rng, count, with_scene)
    goals = outlet(config.boom, targets)
    cases = [Case(name, config_path, scene_path, s, g, seed)
             for seed, (s, g) in enumerate(zip(starts, goals))]
    where = f"scene {scene_path.name}" if scene_path else "no obstacles"
    text = (f"{count} random reachable goals, {config_path.name}, {where}; starts random "
            + ("collision-free (FCL)" if with_scene else "without crossing arms"))
    return GoalSet(name, text, config_path, scene_path, cases)


def goal_sets(paper_seeds: int, random_goals: int, scene_goals: int,
              goal_seed: int = GOAL_SEED) -> list[GoalSet]:
    """All sets of a run: both paper cases, random goals per boom, three obstacle scenes (the
    random ones drawn from ``goal_seed``)."""
    return [
        paper_case("paper_s5", paper_seeds),
        paper_case("paper_s6", paper_seeds),
        random_set("random_paper_sim", PAPER_SIM, None, random_goals, 1, goal_seed),
        random_set("random_46m", BOOM_46M, None, random_goals, 2, goal_seed),
        random_set("scene_two_boxes", PAPER_SIM, SCENES / "two_boxes.yaml", scene_goals, 3,
                   goal_seed),
        random_set("scene_power_line", BOOM_46M, SCENES / "power_line.yaml", scene_goals, 4,
                   goal_seed),
        random_set("scene_building", BOOM_46M, SCENES / "building.yaml", scene_goals, 5,
                   goal_seed),
    ]


#: The hard-scene kinds of issue 16 and their scene files (``bench/scenes``), 46 m boom.
HARD_SCENES = Path(__file__).resolve().parent / "scenes"
HARD_KINDS = {
    "hard_boxes": ("two boxes the boom works between",
                   ("boxes_front", "boxes_side", "boxes_gap", "boxes_behind")),
    "hard_tank": ("a large spherical tank beside the truck",
                  ("tank_left", "tank_right", "tank_behind", "tank_pair")),
    "hard_line": ("a 110-380 kV line crossing the work area (industry clearance)",
                  ("line_110kv", "line_220kv", "line_380kv", "line_132kv_side")),
    "hard_building": ("a building face 10-25 m away with a power line above its edge",
                      ("building_12m", "building_20m", "building_side", "building_25m")),
}
#: A hard-scene goal pose keeps this much (m) beyond every clearance.
GOAL_POSE_MARGIN = 0.1
#: Share of the hard-scene cases whose start is the transport pose ...
TRANSPORT_SHARE = 0.3
#: ... and of those whose position-only IK from the start collides ("hard").
HARD_SHARE = 0.6


def _safe_goal_poses(planner: Planner, rng: np.random.Generator) -> np.ndarray:
    """Random in-limit configurations that keep :data:`GOAL_POSE_MARGIN` beyond every
    clearance (FCL) and have no arms crossing or near crossing (the strict goal rule)."""
    boom, collision = planner.boom, planner.collision
    q = boom.joint_min + rng.random((256, boom.n_joints)) * (boom.joint_max - boom.joint_min)
    q = q[collision.crossing_depth(q, strict=True) <= 0.0]
    margin = collision.clearances + GOAL_POSE_MARGIN
    q = q[(collision.obstacle_distances(q, horizon=GOAL_POSE_MARGIN) >= margin).all(axis=1)]
    return q[(collision.fcl_distances(q) >= margin).all(axis=1)] if len(q) else q


def ik_collides(planner: Planner, start: np.ndarray, goal: np.ndarray) -> bool:
    """Whether position-only IK (damped least squares from ``start``) misses the goal or ends
    in a configuration that is not clear: what makes a goal "hard"."""
    q, error = refine_position(planner.boom, start[None, :], goal, tolerance=1e-4)
    return bool(error[0] > 1e-3 or not planner.collision.is_clear(q)[0])


def hard_set(name: str, description: str, scene_names: tuple[str, ...], count: int,
             offset: int, goal_seed: int = GOAL_SEED,
             scenes_dir: Path | None = None) -> list[GoalSet]:
    """``count`` cases per scene of one kind (scene files in ``scenes_dir``, default
    :data:`HARD_SCENES`): each goal the outlet of a configuration that is safe by
    :data:`GOAL_POSE_MARGIN` (so a safe pose exists), :data:`TRANSPORT_SHARE` of the starts the
    transport pose and the rest random collision-free opened booms, :data:`HARD_SHARE` of the
    goals such that position-only IK from the start collides (drawn from ``goal_seed``)."""
    out = []
    for k, scene_name in enumerate(scene_names):
        scene_path = (scenes_dir or HARD_SCENES) / f"{scene_name}.yaml"
        config, scene = load(BOOM_46M, scene_path)
        planner = Planner(config, scene)
        rng = np.random.default_rng(goal_seed + offset + 17 * k)
        transport = config.boom.transport_pose
        if not planner.collision.verify(transport[None, :]).collision_free:
            raise ValueError(f"{scene_path}: the transport pose is not clear")
        pool: list[np.ndarray] = []
        cases = []
        for index in range(count):
            if index % 10 < round(10 * TRANSPORT_SHARE):
                start = transport
            else:
                start = _draw(planner, rng, 1, True)[0]
            want_hard = index % 5 < round(5 * HARD_SHARE)
            while True:
                if not pool:
                    pool = list(_safe_goal_poses(planner, rng))
                    continue
                goal = outlet(config.boom, pool.pop())
                try:
                    planner.check_goal(goal)
                except GoalRejected:
                    continue
                if ik_collides(planner, start, goal) == want_hard:
                    break
            cases.append(Case(f"{name}/{scene_name}", BOOM_46M, scene_path, start, goal,
                              index))
        out.append(GoalSet(f"{name}/{scene_name}", f"{description}: {scene_name}", BOOM_46M,
                           scene_path, cases))
    return out


def hard_sets(count: int, goal_seed: int = GOAL_SEED,
              kinds: dict[str, tuple[str, tuple[str, ...]]] | None = None,
              scenes_dir: Path | None = None) -> list[GoalSet]:
    """Every hard-scene kind (``kinds``, default :data:`HARD_KINDS`, scene files in
    ``scenes_dir``), ``count`` cases per scene (see :func:`hard_set`)."""
    kinds = HARD_KINDS if kinds is None else kinds
    return [s for offset, (name, (text, scenes)) in enumerate(kinds.items(), start=10)
            for s in hard_set(name, text, scenes, count, 100 * offset, goal_seed, scenes_dir)]
