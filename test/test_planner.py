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

"""The whole plan: paper cases, warm starts, obstacles and via-points, trajectories, refusals."""

import math
import re
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from boom_planner.budget import LatticeBudget, SearchBudget
from boom_planner.collision import CollisionModel
from boom_planner.config import load_config, parse_yaml
from boom_planner.errors import PlanCancelled
from boom_planner.goal_pose import GoalPoseSearch, arc_poses
from boom_planner.kinematics import in_limits, joint_points, outlet
from boom_planner.path_check import LegCheck
from boom_planner.path_finder import PathOutcome
from boom_planner.path_strategies import NodeLimitReached
from boom_planner.planner import Planner
from boom_planner.scene import load_scene, scene_from_mapping
from boom_planner.trajectory import check_samples, joint_levers

CONFIG46 = load_config("config/boom_46m.yaml")
CONFIG5 = load_config("config/paper_sim.yaml")
SECTION5_START = np.deg2rad([0, 60, 150, 150, 162, 150])
SECTION5_GOAL = np.array([30.0, 0.0, 20.0])
SECTION6_GOAL = np.array([45.5, 0.0, 1.5])


def assert_valid_plan(planner, result, goal):
    """Success means: on the goal, in limits, and every part of the path clear (FCL, fine)."""
    assert result.success, result.message
    assert result.position_error <= 1e-3
    np.testing.assert_allclose(outlet(planner.boom, result.joints), goal, atol=1e-3)
    traj = result.trajectory
    assert in_limits(planner.boom, traj.q).all()
    np.testing.assert_allclose(traj.q[0], result.start, atol=1e-12)
    np.testing.assert_allclose(traj.q[-1], result.joints, atol=1e-12)
    samples = np.vstack([check_samples(planner.boom, a, b, 0.02)
                         for a, b in zip(traj.waypoints[:-1], traj.waypoints[1:])])
    verdict = CollisionModel(planner.boom, planner.scene, planner.config.collision).verify(samples)
    assert verdict.collision_free, verdict.reason


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_section6_from_the_folded_truck_within_a_millimetre(seed):
    planner = Planner(CONFIG46)
    result = planner.plan(CONFIG46.boom.transport_pose, SECTION6_GOAL, seed=seed)
    assert_valid_plan(planner, result, SECTION6_GOAL)


@pytest.mark.parametrize("goal", [(30.0, -12.0, 8.0), (20.0, 10.0, 15.0), (10.0, 10.0, 20.0),
                                  (25.0, -25.0, 5.0)])
def test_unfolds_from_transport_to_curled_goals(goal):
    """Goals whose configurations are curled: unfolding the stack straight into them swings a
    folded arm through another, so the plan must go another way (through the stretched boom)."""
    planner = Planner(CONFIG46)
    goal = np.array(goal)
    for seed in (0, 1):
        result = planner.plan(CONFIG46.boom.transport_pose, goal, seed=seed)
        assert_valid_plan(planner, result, goal)


def test_another_goal_pose_when_the_best_one_has_no_way_out():
    """A benchmark goal near the slewing axis whose refined candidates had no collision-free
    path (the plan failed before other configurations on the goal were tried)."""
    planner = Planner(CONFIG5, load_scene("config/scenes/two_boxes.yaml", 0.5, "industry"))
    start = np.deg2rad([94.612, 73.969, 116.886, 49.084, 147.278, 100.508])
    goal = np.array([-2.5619, -0.7486, 7.3255])
    assert_valid_plan(planner, planner.plan(start, goal, seed=6), goal)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_section5_within_a_millimetre(seed):
    planner = Planner(CONFIG5)
    result = planner.plan(SECTION5_START, SECTION5_GOAL, seed=seed)
    assert_valid_plan(planner, result, SECTION5_GOAL)


def test_same_seed_same_plan():
    planner = Planner(CONFIG5)
    a = planner.plan(SECTION5_START, SECTION5_GOAL, seed=11)
    b = planner.plan(SECTION5_START, SECTION5_GOAL, seed=11)
    assert a.joints.tobytes() == b.joints.tobytes()
    assert a.trajectory.q.tobytes() == b.trajectory.q.tobytes()


def test_a_small_jog_gives_a_small_motion():
    """Warm start: 0.5 m of remote-controller jog must not flip the boom elsewhere."""
    planner = Planner(CONFIG5)
    here = planner.plan(SECTION5_START, SECTION5_GOAL, seed=0).joints
    jog = outlet(planner.boom, here) + np.array([0.3, 0.0, -0.4])
    result = planner.plan(here, jog, seed=1)
    assert_valid_plan(planner, result, jog)
    moved = np.abs(result.joints - here) @ joint_levers(planner.boom)
    assert moved < 6.0          # metres of boom motion bound for a 0.5 m outlet move
    assert np.rad2deg(np.abs(result.joints - here)).max() < 10.0


def test_profiles_trade_energy_against_tilt():
    """Figs. 4-5: the energy profile moves the joints less, the tilt profile keeps the centre of
    gravity nearer the slewing axis (medians over seeds)."""
    def medians(profile):
        planner = Planner(CONFIG5.with_profile(profile))
        results = [planner.plan(SECTION5_START, SECTION5_GOAL, seed=s) for s in range(6)]
        assert all(r.success for r in results)
        return (np.median([r.objectives["energy"] for r in results]),
                np.median([r.objectives["tilt"] for r in results]))
    energy_e, energy_t = medians("energy")
    tilt_e, tilt_t = medians("tilt")
    assert energy_e < tilt_e
    assert tilt_t < energy_t


def test_straight_path_through_obstacles_gets_a_clear_trajectory():
    """Fig. 7's scene: the direct joint-space leg collides; the plan goes around, clear of every
    obstacle by its clearance along the whole finely sampled path."""
    scene = load_scene("config/scenes/two_boxes.yaml", 0.5, "industry")
    planner = Planner(CONFIG5, scene)
    successes = 0
    for seed in range(3):
        result = planner.plan(SECTION5_START, SECTION5_GOAL, seed=seed)
        if not result.success:
            assert "collision-free" in result.message or "clearance" in result.message
            continue
        successes += 1
        assert_valid_plan(planner, result, SECTION5_GOAL)
        assert result.min_clearance >= 1.0
    assert successes >= 2


def test_via_points_when_the_direct_leg_collides():
    """A sphere placed on the sweep of the direct joint-space leg: FCL refuses that leg, the
    path found around it clears the sphere by its clearance."""
    q_a = np.deg2rad([0, 60, 150, 150, 162, 150])
    q_b = np.deg2rad([0, 75, 160, 160, 150, 120])
    middle = joint_points(CONFIG5.boom, (q_a + q_b) / 2)
    centre = (middle[3] + middle[4]) / 2                   # on arm 4, half way
    ball = {"name": "ball", "type": "sphere", "radius": 0.8, "position": centre.tolist(),
            "clearance": 0.5}
    planner = Planner(CONFIG5, scene_from_mapping({"obstacles": [ball]}, 0.5, "industry"))
    ends = planner.collision.verify(np.vstack((q_a, q_b)))
    assert ends.collision_free, "both ends must be clear for this test to mean anything"
    assert not planner.verify_path(np.vstack((q_a, q_b))).collision_free
    found = planner.paths.find(q_a, q_b, np.random.default_rng(0))
    assert found is not None and found.verification.collision_free
    path = found.waypoints
    assert len(path) >= 3
    np.testing.assert_allclose(path[[0, -1]], np.vstack((q_a, q_b)))
    samples = np.vstack([check_samples(planner.boom, a, b, 0.02) for a, b in zip(path, path[1:])])
    assert planner.collision.fcl_distances(samples).min() >= 0.5


def test_a_plan_is_pre_empted_in_its_path_stage():
    """A newer goal must not wait for a via-point search: ``cancelled`` is polled there too."""
    q_a = np.deg2rad([0, 60, 150, 150, 162, 150])
    q_b = np.deg2rad([0, 75, 160, 160, 150, 120])
    middle = joint_points(CONFIG5.boom, (q_a + q_b) / 2)
    ball = {"name": "ball", "type": "sphere", "radius": 0.8,
            "position": ((middle[3] + middle[4]) / 2).tolist(), "clearance": 0.5}
    planner = Planner(CONFIG5, scene_from_mapping({"obstacles": [ball]}, 0.5, "industry"))
    goal = outlet(CONFIG5.boom, q_b)
    in_path_stage = []
    find = planner.paths.find

    def watched(*args, **kwargs):
        in_path_stage.append(True)
        return find(*args, **kwargs)

    planner.paths.find = watched
    # A seed whose goal pose needs a via-point (the direct leg round the ball is not clear):
    seed = next((s for s in range(10)
                 if "via-point" in planner.plan(q_a, goal, seed=s).message), None)
    assert seed is not None, "no seed of 0-9 needs a via-point: the test needs another ball"
    assert in_path_stage
    in_path_stage.clear()
    result = planner.plan(q_a, goal, seed=seed, cancelled=lambda: bool(in_path_stage))
    assert in_path_stage and result.message == "cancelled"
    assert not result.success and result.trajectory is None


def test_trajectory_respects_limits_and_joints_arrive_together():
    planner = Planner(CONFIG46)
    result = planner.plan(np.deg2rad([0, 30, 120, 150, 160, 170]), np.array([25.0, 10.0, 12.0]))
    assert result.success, result.message
    traj = result.trajectory
    settings = CONFIG46.trajectory
    segments = len(traj.waypoints) - 1
    period = max(settings.sample_period, traj.duration / (settings.max_points - 1 - segments))
    assert traj.t.size <= settings.max_points
    assert np.diff(traj.t).max() <= period + 1e-9
    assert np.all(np.diff(traj.t) > 0)
    hydraulic_accel = CONFIG46.hydraulics.joint_acceleration_limits(traj.q)
    assert np.all(np.abs(traj.qd) <= settings.max_velocity + 1e-9)
    assert np.all(np.abs(traj.qdd) <= np.minimum(settings.max_acceleration, hydraulic_accel)
                  + 1e-9)
    np.testing.assert_allclose(traj.qd[[0, -1]], 0.0, atol=1e-12)
    # Joints start and arrive together: each moving joint's progress is the same fraction.
    delta = traj.q[-1] - traj.q[0]
    moving = np.abs(delta) > 1e-6
    progress = (traj.q[:, moving] - traj.q[0, moving]) / delta[moving]
    np.testing.assert_allclose(progress, progress[:, :1].repeat(moving.sum(), axis=1),
                               atol=1e-9)
    # The hydraulics, not the config caps, set the pace: pump flow and rod speeds are kept.
    cyl = CONFIG46.hydraulics.cylinder_trajectory(traj.t, traj.q, traj.qd)
    assert np.abs(cyl.flow).sum(axis=1).max() <= CONFIG46.hydraulics.pump_flow * (1 + 1e-6)


@pytest.mark.parametrize("goal, words", [
    ([80.0, 0.0, 0.0], "beyond"),
    ([float("nan"), 0.0, 0.0], "non-finite"),
    ([20.0, 0.0, -10.0], "below the ground"),
    ([20.0, 0.0, 3.0], "clearance of building"),
])
def test_goals_that_geometry_rules_out_are_refused_fast(goal, words):
    scene = load_scene("config/scenes/building.yaml", 0.5, "industry")
    result = Planner(CONFIG46, scene).plan(CONFIG46.boom.transport_pose, np.array(goal))
    assert not result.success
    assert words in result.message
    assert result.iterations == 0 and result.trajectory is None


def test_start_outside_the_limits_is_refused_naming_the_joint():
    start = CONFIG46.boom.transport_pose.copy()
    start[3] = np.deg2rad(-5)
    with pytest.raises(ValueError, match="arm_3_joint at -5.00 deg"):
        Planner(CONFIG46).plan(start, SECTION6_GOAL)


def test_power_line_clearance_is_kept_over_the_path():
    scene = load_scene("config/scenes/power_line.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    goal = np.array([32.0, 0.0, 2.0])                      # beyond the line, low
    result = planner.plan(np.deg2rad([0, 20, 170, 170, 180, 180]), goal, seed=0)
    assert_valid_plan(planner, result, goal)
    line = planner.scene.names().index("line_20kv")
    distances = planner.collision.fcl_distances(result.trajectory.q)
    assert distances[:, line].min() >= 6.096
    assert result.min_clearance == pytest.approx(distances.min(), abs=0.05)


GROUND = {"name": "ground", "type": "ground", "z": -3.8, "clearance": 0.5}
R46 = CONFIG46.boom.link_radius
_TANK_OUT = np.array([-1.0, 0.0, 0.4]) / np.linalg.norm([-1.0, 0.0, 0.4])


@pytest.mark.parametrize("obstacle, goal", [
    (None, np.array([30.0, 5.0, -3.8 + 0.5 + R46 + 0.001])),
    ({"name": "wall", "type": "box", "size": [1.0, 30.0, 20.0], "position": [30.0, 0.0, 6.2],
      "clearance": 1.0}, np.array([29.5 - 1.0 - R46 - 0.001, 4.0, 8.0])),
    ({"name": "tank", "type": "sphere", "radius": 6.0, "position": [25.0, 15.0, 2.2],
      "clearance": 1.0}, np.array([25.0, 15.0, 2.2]) + _TANK_OUT * (7.0 + R46 + 0.001)),
], ids=["ground", "wall", "tank"])
def test_a_goal_just_beyond_a_clearance_is_reached(obstacle, goal):
    """The outlet 1 mm beyond the ground's, a wall's or a tank's clearance: the goal is legal,
    and the outlet lies on the last arm, so every pose on it keeps at most 1 mm more than that
    clearance.  The swarm demanded 20 mm more of every pose (to let FCL confirm it) and so found
    none: "no configuration reaches the goal feasibly" (a drawn goal of the two-box scene)."""
    obstacles = [GROUND] + ([obstacle] if obstacle else [])
    planner = Planner(CONFIG46, scene_from_mapping({"obstacles": obstacles}, 0.5, "industry"))
    result = planner.plan(CONFIG46.boom.transport_pose, goal, seed=1)
    assert_valid_plan(planner, result, goal)
    k = len(obstacles) - 1                             # the obstacle the goal is next to
    kept = planner.collision.fcl_distances(result.joints[None])[0, k]
    assert obstacles[k]["clearance"] <= kept <= obstacles[k]["clearance"] + 0.001 + 1e-4  # (GJK)


def test_a_goal_behind_the_boom_plane_is_reached_without_slewing_round():
    """A benchmark start whose boom plane points 158 deg away from the goal's azimuth: folding the
    outer arms back over the slewing axis reaches it with a 22 deg slew; the swarm used to face
    every particle at the goal and slewed round (Eq. 8 energy 3.2-3.8 rad on 2 of 4 seeds)."""
    planner = Planner(CONFIG46)
    start = np.deg2rad([-138.286, 52.592, 3.053, 130.224, 107.592, 88.069])
    goal = np.array([9.6176, 3.4964, 6.7586])
    for seed in range(4):
        result = planner.plan(start, goal, seed=seed)
        assert_valid_plan(planner, result, goal)
        assert abs(np.rad2deg(result.joints[0] - start[0])) < 30.0
        assert result.objectives["energy"] < 1.0


def test_a_long_motion_is_sampled_within_max_points_through_every_via_point():
    """Unfolding from transport through the stretched boom takes ~2 min: at 0.1 s that was 1221
    points (~200 KB per message, sent in DDS fragments); it is sampled evenly within max_points,
    and every via-point stays a sample, so interpolation never cuts a corner."""
    planner = Planner(CONFIG46)
    result = planner.plan(CONFIG46.boom.transport_pose, SECTION6_GOAL, seed=0)
    assert_valid_plan(planner, result, SECTION6_GOAL)
    traj = result.trajectory
    assert len(traj.waypoints) > 2 and traj.duration > 60.0
    assert CONFIG46.trajectory.max_points - 10 <= traj.t.size <= CONFIG46.trajectory.max_points
    for waypoint in traj.waypoints:
        assert np.abs(traj.q - waypoint).max(axis=1).min() < 1e-12
    gaps = np.diff(traj.t)
    assert gaps.max() <= traj.duration / (CONFIG46.trajectory.max_points - len(traj.waypoints)) \
        + 1e-9


@pytest.mark.parametrize("config, scene, start_deg, goal", [
    # arm 2 folded back under arm 1, arm 3 under the pivot, arms 4-5 round and back over arm 1
    (CONFIG46, "power_line", (268.22, 43.7, 15.42, 120.67, 80.6, 106.37),
     (-37.006, -1.018, 0.187)),
    # arm 2 folded under arm 1, arm 3 passing 0.2 m under the pivot, arm 5 folded back on arm 4
    (CONFIG5, "two_boxes", (-103.98, 26.37, 16.96, 103.74, 137.08, 37.75), (8.1, 32.7, 7.1)),
])
def test_unwinds_a_boom_wound_round_its_base(config, scene, start_deg, goal):
    """Benchmark starts from which neither the staged, hub and lift paths nor RRT-Connect with
    3-30 times its budget (2 000 extensions; 20 000 for the first) got out to the stretched
    boom: the arm-joint lattice (:mod:`.lattice`) unwinds them."""
    planner = Planner(config, load_scene(f"config/scenes/{scene}.yaml", 0.5, "industry"))
    goal = np.array(goal)
    result = planner.plan(np.deg2rad(start_deg), goal, seed=1)
    assert_valid_plan(planner, result, goal)
    assert len(result.trajectory.waypoints) > 2
    assert result.min_clearance >= 0.5


def test_a_wound_in_start_leaves_the_staged_paths_until_after_the_lattice():
    """From a start no staged motion unfolds to the stretched boom, the staged paths (which
    unfold it the same ways) are left until the lattice has been tried."""
    planner = Planner(CONFIG46, load_scene("config/scenes/power_line.yaml", 0.5, "industry"))
    staged = planner.paths.staged
    start = np.deg2rad((268.22, 43.7, 15.42, 120.67, 80.6, 106.37))
    assert staged.wound_in(start) and staged.wound_in(start, into=True)
    unfolded = np.deg2rad([90, 50, 150, 160, 170, 175])
    assert not staged.wound_in(unfolded) and not staged.wound_in(unfolded, into=True)
    assert not staged.wound_in(CONFIG46.boom.transport_pose)   # it unfolds stage by stage
    goal = np.array((-37.006, -1.018, 0.187))
    result = planner.plan(start, goal, seed=1)
    assert_valid_plan(planner, result, goal)
    fitness = planner.fitness(start, goal)
    poses = planner.goal_poses.settle(fitness, result.joints[None, :], start, goal)
    rng = np.random.default_rng(0)
    tried = [(a.strategy.name, list(a.indices)) for a in planner.paths.attempts(
        start, poses, [0], lambda: planner.goal_poses.alternatives(fitness, start, goal, rng))]
    lattice_at = [name for name, _ in tried].index("lattice")
    assert all(not indices for name, indices in tried[:lattice_at] if name == "staged")
    assert any(indices for name, indices in tried[lattice_at:] if name == "staged")


def test_the_lattice_and_the_sampling_search_skip_a_goal_pose_the_one_before_repeats():
    """The lattice and RRT-Connect run for the best two goal poses; a second pose within half a
    lattice step of the first in every joint (the swarm's candidates often settle so) would
    enter the lattice through the same cell at the same slew and repeat every search, so the
    next distinct pose takes its place."""
    planner = Planner(CONFIG46, load_scene("config/scenes/power_line.yaml", 0.5, "industry"))
    start = np.deg2rad((268.22, 43.7, 15.42, 120.67, 80.6, 106.37))
    goal = np.array((-37.006, -1.018, 0.187))
    fitness = planner.fitness(start, goal)
    pose = np.deg2rad((126.44, 16.07, 178.0, 180.0, 116.34, 6.36))
    step = math.radians(planner.budget.lattice.step_deg)
    nearly = pose + np.array([1e-12, 0.4 * step, -0.4 * step, 0.0, 0.3 * step, 0.0])
    apart = pose + np.array([0.0, 0.0, 0.0, 0.0, 0.6 * step, 0.0])   # (one joint, past half)
    other = pose + np.array([math.pi / 3, 0.0, 0.0, 0.0, 0.0, 0.0])
    configurations = np.vstack((pose, nearly, apart, other))
    poses = planner.goal_poses.settle(fitness, configurations, start, goal)
    poses = replace(poses, configurations=configurations)     # (the four as they are)
    rng = np.random.default_rng(0)
    tried = {a.strategy.name: list(a.indices) for a in planner.paths.attempts(
        start, poses, [0, 1, 2, 3],
        lambda: planner.goal_poses.alternatives(fitness, start, goal, rng))
        if a.poses is poses and a.strategy.name in ("lattice", "sampling")}
    assert tried == {"lattice": [0, 2], "sampling": [0, 2]}
    # (the order decides: pose 2 is within half a step of pose 1 as well)
    assert planner.paths.distinct(poses, [1, 0, 3, 2]) == [1, 3]


def test_a_lattice_path_the_final_check_refuses_is_searched_again_on_verified_legs():
    """Lattice and shortcut legs are first taken on the numpy screen's verdict
    (``LegCheck.SCREENED``) and the path they make is verified; where that fails (here: the
    screened search is made to return a path through the start's own folded arms) the search
    runs again with every leg verified."""
    planner = Planner(CONFIG46, load_scene("config/scenes/power_line.yaml", 0.5, "industry"))
    lattice = planner.paths.lattice
    searched = lattice.path
    modes = []

    def misled_first(start, goal_q, cancelled, check):
        modes.append(check)
        if check is LegCheck.SCREENED:
            return np.vstack((start, goal_q))
        return searched(start, goal_q, cancelled, check)

    lattice.path = misled_first
    goal = np.array((-37.006, -1.018, 0.187))
    start = np.deg2rad((268.22, 43.7, 15.42, 120.67, 80.6, 106.37))
    result = planner.plan(start, goal, seed=1)
    assert_valid_plan(planner, result, goal)
    assert len(result.trajectory.waypoints) > 2
    assert modes[:2] == [LegCheck.SCREENED, LegCheck.VERIFIED]


def test_a_folded_boom_with_no_room_overhead_is_turned_before_it_unfolds():
    """A building face 12 m away with a 20 kV line above its edge (bench/scenes): no lattice
    chain unfolds the transport stack at its own slew under the line's 6.1 m clearance; the
    lattice turns the folded boom first and unfolds it there (this goal failed before)."""
    scene = load_scene("bench/scenes/building_12m.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    lattice = planner.paths.lattice
    start = CONFIG46.boom.transport_pose
    assert lattice.path(start, start, lambda: False, LegCheck.SCREENED) is not None
    assert planner.warm_up()
    goal = np.array([1.5326, 4.975, -0.8023])
    result = planner.plan(start, goal, seed=2)
    assert_valid_plan(planner, result, goal)
    waypoints = result.trajectory.waypoints
    assert abs(waypoints[1, 0] - start[0]) > np.deg2rad(5)     # it turns as it leaves


def test_a_boom_curled_low_beside_a_tank_is_turned_a_little_away_before_it_unfolds():
    """A start curled low beside the tank (bench/scenes/tank_right.yaml, hard case 6): no
    lattice chain leaves it at its own slew, and turning it a quarter or half a turn (or to the
    goal's slew) sweeps the curled arms into the tank or the truck; a 30 deg turn away is clear,
    and from there the lattice unfolds it.  With only the quarter and half turns the plan failed
    (the lattice exhausted every chain, RRT-Connect found none)."""
    scene = load_scene("bench/scenes/tank_right.yaml", 0.5, "industry")
    start = np.deg2rad([62.327, 47.077, 83.065, 60.96, 155.896, 199.864])
    goal = np.array([31.8163, -9.1088, 22.5616])
    planner = Planner(CONFIG46, scene)
    result = planner.plan(start, goal, seed=6)
    assert_valid_plan(planner, result, goal)
    first_turn = result.trajectory.waypoints[1, 0] - start[0]
    assert np.deg2rad(10) < -first_turn < np.deg2rad(45)
    wide = replace(SearchBudget(), lattice=replace(LatticeBudget(),
                                                   turns_deg=(90.0, -90.0, 180.0, -180.0)))
    assert not Planner(CONFIG46, scene, budget=wide).plan(start, goal, seed=6).success


def _count_classified(planner):
    """A function that says how many lattice nodes ``planner``'s searches have classified
    against the scene's obstacles since this call (the verdicts found at every slew)."""
    seen = {}
    verdicts_at = planner.paths.lattice._verdicts_at

    def recording(lattice, slew):
        verdicts = verdicts_at(lattice, slew)
        seen.setdefault(id(verdicts), (verdicts, verdicts.known()))
        return verdicts

    planner.paths.lattice._verdicts_at = recording
    return lambda: sum(verdicts.known() - before for verdicts, before in seen.values())


def _lattice_path_and_classified(scene, budget, start, goal_q, probe=True):
    """The lattice path ``start -> goal_q`` of a fresh planner with ``budget`` and how many
    lattice nodes its searches classified against the scene's obstacles (``probe`` False: every
    side's own slew searched first, as if its obstacle-free chain were clear there)."""
    planner = Planner(CONFIG46, scene, budget=budget)
    if not probe:
        planner.paths.lattice._opens_at = lambda lattice, q, slew: True
    classified = _count_classified(planner)
    path = planner.paths.lattice.path(start, goal_q, lambda: False, LegCheck.SCREENED)
    return planner, path, classified()


#: A goal pose beside a 220 kV line (bench/scenes/line_220kv.yaml, a hard goal from the transport
#: pose) whose lattice chain to the hub at its own slew costs ~29 000 classified nodes (~31 000
#: while the search reopened nodes); turned a quarter away the folded pose unfolds in ~1 600.
LONG_SEARCH_GOAL_Q_DEG = [-39.161, 65.284, 43.176, 71.095, 149.487, 108.885]


def _turned_into_the_goal_folded(planner, path, goal_q):
    assert path is not None
    assert np.array_equal(path[-1], goal_q)
    assert abs(path[-2, 0] - goal_q[0]) > np.deg2rad(45)
    assert np.array_equal(path[-2, 1:], goal_q[1:])
    assert planner.paths.check.is_clear(path, LegCheck.SCREENED)


def test_a_side_whose_search_runs_long_is_turned_away_before_it_is_searched_out():
    """The first pass limits each slew's search (``first_pass_nodes``): searched at its own
    slew first, the goal pose of :data:`LONG_SEARCH_GOAL_Q_DEG` is searched there up to the
    limit and then turned; without the limit the own slew's long search is what the path
    takes."""
    scene = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry")
    goal_q = np.deg2rad(LONG_SEARCH_GOAL_Q_DEG)
    start = np.deg2rad([0.0, 80.0, 180.0, 180.0, 180.0, 180.0])       # the hub at slew 0
    unlimited = replace(SearchBudget(), lattice=replace(LatticeBudget(),
                                                        first_pass_nodes=10 ** 9))
    planner, path, nodes = _lattice_path_and_classified(scene, unlimited, start, goal_q,
                                                        probe=False)
    assert path is not None and nodes > 20_000
    assert path[-2, 0] == pytest.approx(goal_q[0])          # unfolded where it stands
    planner, path, nodes = _lattice_path_and_classified(scene, SearchBudget(), start, goal_q,
                                                        probe=False)
    assert LatticeBudget().first_pass_nodes < nodes < 10_000
    _turned_into_the_goal_folded(planner, path, goal_q)


def test_a_side_is_searched_first_at_a_slew_where_its_obstacle_free_chain_is_clear():
    """The goal pose of :data:`LONG_SEARCH_GOAL_Q_DEG`: the chain its arms would take to the
    hub with no obstacle passes within the line's clearance at its own slew and clears it
    turned a quarter away, so the search goes there first, limit or none: no node limit
    reached at its own slew, a few thousand nodes classified in all."""
    scene = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry")
    goal_q = np.deg2rad(LONG_SEARCH_GOAL_Q_DEG)
    start = np.deg2rad([0.0, 80.0, 180.0, 180.0, 180.0, 180.0])
    for budget in (SearchBudget(), replace(SearchBudget(), lattice=replace(
            LatticeBudget(), first_pass_nodes=10 ** 9))):
        planner, path, nodes = _lattice_path_and_classified(scene, budget, start, goal_q)
        assert nodes < LatticeBudget().first_pass_nodes
        _turned_into_the_goal_folded(planner, path, goal_q)
    lattice = planner.paths.lattice
    assert not lattice._opens_at(lattice.lattice(), goal_q, float(goal_q[0]))
    assert lattice._opens_at(lattice.lattice(), goal_q, float(path[-2, 0]))


def test_a_limited_search_runs_the_same_course_with_the_verdicts_known_beforehand():
    """The node verdicts at a slew are kept for the plan (the probes' and the searches'), but
    a search's node limit counts every node it asks about, known or not: with every verdict a
    long search needs already known, the search limited far below it still stops."""
    scene = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    lattice_path = planner.paths.lattice
    lattice = lattice_path.lattice()
    goal_q = np.deg2rad(LONG_SEARCH_GOAL_Q_DEG)
    never = lambda: False  # noqa: E731
    lattice_path.new_plan()
    with pytest.raises(NodeLimitReached):
        lattice_path._to_hub(lattice, goal_q, never, LegCheck.SCREENED, 2_000)
    lattice_path.new_plan()
    assert lattice_path._to_hub(lattice, goal_q, never, LegCheck.SCREENED) is not None
    known = lattice_path._verdicts_at(lattice, float(goal_q[0])).known()
    assert known > 20_000
    with pytest.raises(NodeLimitReached):
        lattice_path._to_hub(lattice, goal_q, never, LegCheck.SCREENED, 2_000)


def test_searches_the_first_pass_limit_stopped_run_again_without_it():
    """The limit only orders the work: with no turns to try and a limit far below what the
    own slew's chain costs, the second pass still finds that chain."""
    scene = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry")
    goal_q = np.deg2rad([-39.161, 65.284, 43.176, 71.095, 149.487, 108.885])
    start = np.deg2rad([-39.161, 80.0, 180.0, 180.0, 180.0, 180.0])   # the hub at its slew
    tight = replace(SearchBudget(), lattice=replace(LatticeBudget(), first_pass_nodes=200,
                                                    turns_deg=()))
    _, path, nodes = _lattice_path_and_classified(scene, tight, start, goal_q)
    assert path is not None and nodes > 20_000
    assert np.allclose(path[:, 0], goal_q[0])               # at its own slew throughout


def _with_truck(*entries):
    """A scene of the obstacle ``entries`` (scene-file mappings) with the hard scenes' truck and
    ground."""
    truck = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry").obstacles[1:]
    scene = scene_from_mapping({"obstacles": list(entries)}, 0.5, "industry")
    return replace(scene, obstacles=scene.obstacles + truck)


def _line_scene(start, end, kv):
    """A power line (``start``, ``end`` in m, ``kv``) with the hard scenes' truck and ground."""
    return _with_truck({"name": "line", "type": "power_line", "voltage_kv": kv, "start": start,
                        "end": end})


def test_a_turn_the_raised_boom_cannot_make_under_a_line_is_made_upright():
    """A 132 kV line 29 m up passing 8.7 m from the slewing axis (a random scene of the line
    kind, not the bench's): the raised stretched boom (the lattice's hub, arm 1 at 80 deg)
    comes within the line's 6.1 m clearance wherever it faces the line's side, so it cannot
    slew from the transport pose's side (slew 0) round to 240 deg.  Raised upright it keeps
    the 8.7 m and turns there; with that turn the lattice joins a pose at 240 deg to the hub
    at 0, every clearance kept.  Turning at the hub only, it finds no path and says the turn
    stopped it.  (Between given poses, not the poses a plan picks: which turn a plan needs
    depends on the goal pose its swarm settles on, which the last bits of numpy's and
    OpenBLAS's CPU-dispatched code can change from one CPU to another: reproducible.py.)"""
    scene = _line_scene([10.736, 59.675, 29.108], [-27.313, -54.133, 29.108], 132.0)
    planner = Planner(CONFIG46, scene)
    lattice, check = planner.paths.lattice, planner.paths.check
    hub = lattice.lattice().configurations(np.array([lattice.lattice().hub]), 0.0)[0]
    far = hub.copy()
    far[0] = np.deg2rad(240.0)
    goal_q = far.copy()
    goal_q[1] = np.deg2rad(70.0)                     # lowered a little at the far slew
    assert planner.collision.is_clear(np.vstack((hub, far, goal_q))).all()
    assert not check.is_clear(np.vstack((hub, far)), LegCheck.VERIFIED)   # (the plain slew)
    upright = lattice._turn_at_hub(hub, far, LegCheck.VERIFIED)
    assert upright is not None and len(upright) == 2
    assert np.allclose(upright[:, 1], CONFIG46.boom.joint_max[1])
    assert np.allclose(upright[:, 2:], np.pi)                       # stretched, upright
    np.testing.assert_allclose(upright[:, 0], [0.0, far[0]])        # and turned there
    assert (planner.collision.fcl_distances(upright) >= planner.collision.clearances).all()
    found = lattice.find(hub, goal_q, np.random.default_rng(1), lambda: False)
    assert found is not None and found.verification.collision_free
    assert np.isclose(found.waypoints[:, 1], CONFIG46.boom.joint_max[1]).any()
    samples = np.vstack([check_samples(planner.boom, a, b, 0.02)
                         for a, b in zip(found.waypoints[:-1], found.waypoints[1:])])
    assert planner.collision.verify(samples).collision_free

    def at_the_hub_only(a, b, leg_check):
        return np.empty((0, a.size)) if check.is_clear(np.vstack((a, b)), leg_check) else None

    lattice._turn_at_hub = at_the_hub_only
    lattice._turn_folded = lambda *args: None       # (the fallback after both: not this test's)
    lattice.new_plan()
    assert lattice.find(hub, goal_q, np.random.default_rng(1), lambda: False) is None
    assert lattice.blocked == "turn"


def test_a_curled_start_under_a_line_is_lifted_over_before_the_lattice_is_searched(
        monkeypatch):
    """A start no staged motion unfolds (arm 3 folded back, under a 132 kV line 29.5 m up and
    14 m in front: a random scene of the line kind) and a low goal beyond the line: arm 1
    raised to its limit, the rest moves in one leg.  That lift is tried before the lattice
    (which took 7 s to find the same path) and the lattice is not searched at all."""
    scene = _line_scene([14.044, -60.027, 29.504], [14.276, 59.973, 29.504], 132.0)
    start = np.deg2rad([-23.25, 67.26, 148.89, 37.71, 165.61, 29.41])
    goal = np.array([19.115, -4.086, 0.63])
    planner = Planner(CONFIG46, scene)
    assert planner.paths.staged.wound_in(start)
    searched = _lattice_search_starts(monkeypatch, planner)
    result = planner.plan(start, goal, seed=3)
    assert_valid_plan(planner, result, goal)
    assert searched == []
    assert np.isclose(result.trajectory.waypoints[:, 1], CONFIG46.boom.joint_max[1]).any()


def test_the_boom_plane_is_clear_the_farther_out_the_more_it_turns_from_a_line():
    """A 132 kV line along y, 11 m in front of the slewing axis and 26.8 m up (6.1 m
    clearance): facing it, the boom's plane meets the clearance (plus the link radius, 6.45 m)
    5 m out (the 1 m grid's first point past 4.55 m); turned 60 deg, where the plane runs
    obliquely to the line, past 9.1 m; facing away, nothing is in the plane."""
    scene = _line_scene([11.0, -60.0, 26.8], [11.0, 60.0, 26.8], 132.0)
    lattice = Planner(CONFIG46, scene).paths.lattice
    assert lattice._plane_reach(0.0) == pytest.approx(5.0)
    assert lattice._plane_reach(math.radians(60.0)) == pytest.approx(10.0)
    assert lattice._plane_reach(math.pi) == pytest.approx(CONFIG46.boom.reach)


def test_searches_the_first_pass_stopped_run_on_where_the_boom_plane_has_most_room(
        monkeypatch):
    """A curled start facing a 132 kV line 11 m from the axis (a random line scene): every
    slew's first-pass search stops at its limit; run on without it at the start's and the
    goal's slews, facing the line, each search classified ~270 000 nodes and found nothing
    before the slew turned a quarter away found its chain.  Now that slew is searched first,
    and the plan classifies a fraction of the nodes."""
    scene = _line_scene([-34.12, -50.618, 26.765], [50.132, 34.831, 26.765], 132.0)
    start = np.deg2rad([-65.819, 11.787, 11.986, 162.412, 44.179, 145.196])
    goal = np.array([-3.7364, -36.1648, 1.4248])
    planner = Planner(CONFIG46, scene)
    searched = []                       # (slew, node limit) of each search of the start's side
    search = planner.paths.lattice._search_to_hub

    def recording(lattice, q, cancelled, check, limit):
        if np.allclose(q[1:], start[1:]):               # (the start's side)
            searched.append((float(q[0]), limit))
        return search(lattice, q, cancelled, check, limit)

    monkeypatch.setattr(planner.paths.lattice, "_search_to_hub", recording)
    classified = _count_classified(planner)
    result = planner.plan(start, goal, seed=5)
    assert_valid_plan(planner, result, goal)
    lattice = planner.paths.lattice
    budget = LatticeBudget()
    first_pass = [slew for slew, limit in searched if limit == budget.first_pass_nodes]
    rerun = next(slew for slew, limit in searched if limit == budget.rerun_nodes)
    assert len(first_pass) >= 3 and rerun != first_pass[0]
    assert lattice._plane_reach(rerun) == max(lattice._plane_reach(s) for s in first_pass)
    assert 0 < classified() < 100_000


def test_a_line_whose_clearance_holds_the_raised_boom_at_every_slew_is_named_as_the_reason():
    """A 380 kV line (15.24 m clearance) 14.7 m up and 10.8 m from the slewing axis (a random
    line scene): the raised stretched boom, where the lattice's chains meet, is inside the
    line's clearance whichever way it points, and the transport pose reaches only a small
    closed region without entering it (arm 1 no higher than 60 deg, arm 2 opened at most
    10 deg); the failure says that the boom cannot leave its start, and names the line's
    clearance and the cab's that border that region at its own slew (it said only that no chain
    was found, then only that the hub was inside the clearance, then "an obstacle's")."""
    scene = _line_scene([44.525, 41.640, 14.712], [-56.241, -23.523, 14.712], 380.0)
    planner = Planner(CONFIG46, scene)
    hub = np.tile(np.deg2rad([0.0, LatticeBudget().hub_elevation_deg, 180, 180, 180, 180]),
                  (36, 1))
    hub[:, 0] = np.deg2rad(np.arange(-180, 180, 10))
    line_distance = planner.collision.fcl_distances(hub)[:, 0]
    assert (line_distance < scene.obstacles[0].clearance).all()
    result = planner.plan(CONFIG46.boom.transport_pose, np.array([-15.507, -16.28, 0.399]),
                          seed=12)
    assert not result.success
    paths = planner.paths.lattice
    lattice = paths.lattice()
    start = CONFIG46.boom.transport_pose
    corners = lattice.cell_corners(start)
    region = lattice.region(corners, lattice.hub,
                            lambda origin, nodes: paths._classify(lattice, nodes, 0.0), 10_000)
    assert region is not None and region < 200          # closed, and small
    assert ("out of the start: the raised stretched boom is inside the clearance of line "
            "(15.24 m) at the start's slew and at each slew it could turn to, and the lattice "
            "configurations the start reaches there without entering a clearance are a "
            "closed region at each, all visited: the boom cannot leave this start without "
            "entering the clearance of line (15.24 m) or cab (0.30 m))") in result.message
    assert paths.held_by == {"hub": ("line (15.24 m)",),
                             "border": ("line (15.24 m)", "cab (0.30 m)")}


def test_a_lattice_failure_names_each_obstacle_that_held_its_goal_poses_once():
    """The obstacles that held a side are merged over the goal poses the lattice was tried for,
    in the order first met; a side none is known for reads "an obstacle's clearance"."""
    outcome = PathOutcome(tried={"lattice": 3})
    outcome.note_lattice("goal_enclosed", {"hub": ("line (15.24 m)",),
                                           "border": ("line (15.24 m)",)})
    outcome.note_lattice("goal_enclosed", {"hub": ("building (1.00 m)", "line (15.24 m)"),
                                           "border": ("ground (0.50 m)",)})
    outcome.note_lattice("goal_hub", {})
    text = outcome.explanation(300)
    assert ("from the goal pose: the raised stretched boom is inside the clearance of line "
            "(15.24 m) or building (1.00 m) at the pose's slew") in text
    assert "all visited, bordered by the clearance of line (15.24 m) or ground (0.50 m)" in text
    assert ("and from the goal pose: the raised stretched boom itself is inside an obstacle's "
            "clearance at the pose's slew") in text


def test_a_lattice_failure_says_the_stack_was_tried_where_the_lattice_tried_it():
    """The meeting at the stack runs for sides whose every search to the hub was exhausted too
    (``LatticePath._met_off_hub``), and the failure says so for them (it said so only for sides
    whose hub is inside a clearance); not for a side stopped at its node limit.  The meeting at
    a carrier runs for the exhausted sides only, and the failure says so for those."""
    stack = "nor one through the boom folded into the stack on the slewing axis"
    carrier = "nor one through a configuration both reach at their own slews that turns clear"
    for side, at_stack, at_carrier in (("start", True, True), ("goal", True, True),
                                       ("start_hub", True, False),
                                       ("start_capped", False, False),
                                       ("start_walled", False, False)):
        outcome = PathOutcome(tried={"lattice": 1})
        outcome.note_lattice(side, {})
        assert (stack in outcome.explanation(300)) is at_stack, side
        assert (carrier in outcome.explanation(300)) is at_carrier, side


def _assert_clear_path(planner, scene, found, start, goal_q):
    """``found`` runs from ``start`` to ``goal_q`` and keeps every clearance at samples 2 cm of
    boom motion apart (a fresh model's check)."""
    assert found is not None and found.verification.collision_free
    waypoints = found.waypoints
    np.testing.assert_allclose(waypoints[[0, -1]], [start, goal_q], atol=1e-12)
    samples = np.vstack([check_samples(planner.boom, a, b, 0.02)
                         for a, b in zip(waypoints[:-1], waypoints[1:])])
    verdict = CollisionModel(planner.boom, scene, planner.config.collision).verify(samples)
    assert verdict.collision_free, verdict.reason


def _assert_turned_folded(planner, scene, found, start, goal_q):
    """``found`` is a clear path (:func:`_assert_clear_path`) that slews only with arm 1 at its
    upper limit (folded into the stack on the slewing axis)."""
    _assert_clear_path(planner, scene, found, start, goal_q)
    waypoints = found.waypoints
    # the turn is made folded: wherever the slew moves, arm 1 stands at its upper limit
    turning = np.flatnonzero(np.abs(np.diff(waypoints[:, 0])) > 1e-9)
    assert turning.size
    assert np.allclose(waypoints[turning][:, 1], CONFIG46.boom.joint_max[1])
    assert np.allclose(waypoints[turning + 1][:, 1], CONFIG46.boom.joint_max[1])


def test_sides_the_line_keeps_off_the_hub_and_out_of_one_plane_meet_at_the_stack(monkeypatch):
    """A 380 kV line (15.24 m clearance) 24 m up and 8.7 m from the slewing axis (random line
    scene seed 16's ``rline_3``): the raised stretched boom is inside its clearance at every
    slew, and an opened start at -240 deg cannot meet its goal pose at 50 deg in one plane
    (turning either at the other's arms sweeps the line).  The start folds into the stack on
    the slewing axis, the stack slews, and the goal pose unfolds out of it: the path keeps
    every clearance (it was a failure).  Between given poses (see the test above of the
    upright turn)."""
    scene = _line_scene([-59.844, 9.742, 24.054], [54.585, -26.397, 24.054], 380.0)
    planner = Planner(CONFIG46, scene)
    paths = planner.paths.lattice
    start = np.deg2rad([-240.301, 79.402, 114.562, 159.02, 152.345, 69.026])
    goal_q = np.deg2rad([50.104, 79.402, 125.254, 165.491, 165.866, 70.486])
    assert planner.collision.verify(np.vstack((start, goal_q))).collision_free
    met_in_plane = []
    in_plane = paths._met_in_plane

    def recording(*args):
        met_in_plane.append(in_plane(*args))
        return met_in_plane[-1]

    monkeypatch.setattr(paths, "_met_in_plane", recording)
    found = paths.find(start, goal_q, np.random.default_rng(0), lambda: False)
    assert met_in_plane and all(met is None for met in met_in_plane)
    lattice = paths.lattice()
    hub = lattice.configurations(np.full(36, lattice.hub), 0.0)
    hub[:, 0] = np.deg2rad(np.arange(-180, 180, 10))
    assert (planner.collision.fcl_distances(hub)[:, 0] < scene.obstacles[0].clearance).all()
    _assert_turned_folded(planner, scene, found, start, goal_q)


def test_a_start_whose_every_search_to_the_hub_is_exhausted_meets_its_goal_at_the_stack(
        monkeypatch):
    """A 132 kV line (6.1 m clearance) 16 m up and 7 m from the slewing axis (random line scene
    seed 18's ``rline_0``): the raised stretched boom keeps its clearance only pointing away
    from the line, and an opened start at -151 deg, across the line from its goal pose at
    15 deg, has no chain to it at any slew it turns to, every search exhausted (not the hub
    inside the clearance at every slew, for which the stack was tried until then), nor a
    meeting in one plane.  It folds into the stack, slews folded, and unfolds on the goal's
    side; the path keeps every clearance (it was a failure)."""
    scene = _line_scene([-15.371, 58.417, 16.041], [1.539, -60.386, 16.041], 132.0)
    planner = Planner(CONFIG46, scene)
    paths = planner.paths.lattice
    start = np.deg2rad([-151.026, 62.151, 131.969, 174.889, 168.656, 160.578])
    goal_q = np.deg2rad([14.553, 82.889, 131.969, 152.075, 136.815, 133.885])
    blocked = []
    at_stack = paths._met_at_stack

    def recording(*args):
        blocked.append(paths.blocked)
        return at_stack(*args)

    monkeypatch.setattr(paths, "_met_at_stack", recording)
    found = paths.find(start, goal_q, np.random.default_rng(0), lambda: False)
    assert blocked == ["start"]
    _assert_turned_folded(planner, scene, found, start, goal_q)


@pytest.mark.parametrize("start_deg, goal_deg", [
    ([-163.088, 29.2, 176.952, 11.013, 164.784, 145.998],
     [28.15, 36.596, 172.798, 21.362, 153.466, 145.998]),
    ([-123.962, 22.749, 171.594, 170.25, 199.306, 5.693],
     [-33.728, 52.409, 171.594, 109.892, 99.788, 105.92])])
def test_a_start_held_under_a_low_line_meets_its_goal_at_a_pose_of_its_own_that_turns_clear(
        monkeypatch, start_deg, goal_deg):
    """A 110 kV line (6.1 m clearance) 12.3 m up and 6.2 m from the slewing axis (random line
    scene seed 21's ``rline_3``): its clearance reaches down to 6.2 m above the truck.  Starts
    opened curled under it, across the axis from goal poses low near the truck, have no chain
    to the raised stretched boom at any slew they turn to (every search exhausted), no meeting
    in one plane, and no way into the stack on the slewing axis.  A configuration of the
    start's own region turns clear under the line to the goal's slew, and both sides reach
    it: the path keeps every clearance at 2 cm of boom motion (a fresh model's check), and
    the meeting slews once, from the start's slew to the goal's, moving no other joint, at a
    pose that is neither the hub nor the stack (both were failures)."""
    scene = _line_scene([-39.222, 45.830, 12.326], [28.977, -52.907, 12.326], 110.0)
    planner = Planner(CONFIG46, scene)
    paths = planner.paths.lattice
    start, goal_q = np.deg2rad(start_deg), np.deg2rad(goal_deg)
    tried = []
    for name in ("_met_in_plane", "_met_at_stack", "_met_at_carrier"):
        def recording(*args, _meet=getattr(paths, name), _name=name):
            tried.append((_name, paths.blocked, _meet(*args)))
            return tried[-1][2]
        monkeypatch.setattr(paths, name, recording)
    found = paths.find(start, goal_q, np.random.default_rng(0), lambda: False)
    assert [(name, side) for name, side, _ in tried] == [("_met_in_plane", "start"),
                                                         ("_met_at_stack", "start"),
                                                         ("_met_at_carrier", "start")]
    assert tried[0][2] is None and tried[1][2] is None
    _assert_clear_path(planner, scene, found, start, goal_q)
    met = tried[2][2]          # (before the shortcut, which may turn and fold at once)
    turning = np.flatnonzero(np.abs(np.diff(met[:, 0])) > 1e-9)
    assert turning.size == 1
    before, after = met[turning[0]], met[turning[0] + 1]
    np.testing.assert_allclose(before[1:], after[1:], atol=1e-12)
    np.testing.assert_allclose([before[0], after[0]], [start[0], goal_q[0]], atol=1e-12)
    lattice = paths.lattice()
    assert lattice.nearest(before) not in (lattice.hub, paths._stack(lattice))


@pytest.mark.parametrize("goal_deg", [[31.523, 54.1, 97.428, 58.317, 148.368, 7.164],
                                      [92.54, 72.367, 22.9, 83.651, 136.11, 138.085]])
def test_a_meeting_whose_repairs_meet_one_family_of_crossings_goes_round_it_at_once(
        monkeypatch, goal_deg):
    """A 380 kV line (15.24 m clearance) 24.4 m up and 10.8 m from the slewing axis (random
    line scene seed 24's ``rline_1``) keeps the raised boom off the transport pose's way at
    every slew; the transport pose unfolds into the goal pose's arms at its own slew only
    round one family of arm crossings (arm 3 opening its first step off arm 2 while arm 2
    lies folded on arm 1, at every posture of arm 1 and arm 5).  The repairs crept through it
    one node a search until every search gave up (1.2-3.3 s, no path); told which joints a
    crossing depends on, the search leaves the family out at once: the path keeps every
    clearance at 2 cm of boom motion (a fresh model's check), and every leg of each family it
    was told of crosses (sampled), as the leg found blocked did."""
    scene = _line_scene([42.308, 43.887, 24.373], [-54.935, -26.424, 24.373], 380.0)
    planner = Planner(CONFIG46, scene)
    paths = planner.paths.lattice
    start, goal_q = planner.boom.transport_pose, np.deg2rad(goal_deg)
    families = []
    crossing_joints = paths._crossing_joints

    def recording(leg):
        families.append((leg, crossing_joints(leg)))
        return families[-1][1]

    monkeypatch.setattr(paths, "_crossing_joints", recording)
    found = paths.find(start, goal_q, np.random.default_rng(0), lambda: False)
    _assert_clear_path(planner, scene, found, start, goal_q)
    # every leg of each family named crosses as the blocked one did (40 of each, both ends free)
    lattice, collision, rng = paths.lattice(), planner.collision, np.random.default_rng(1)
    named = [(leg, joints) for leg, joints in families if joints is not None]
    assert named
    for leg, joints in named:
        a, b = lattice.nearest(leg[0]), lattice.nearest(leg[1])
        members = lattice.alike(a, joints)
        members = members[lattice.free[members] & lattice.free[members + b - a]]
        for origin in rng.choice(members, min(40, members.size), replace=False):
            ends = lattice.configurations(np.array([origin, origin + b - a]), leg[0][0])
            samples = collision.plane_samples(ends[0], ends[1], paths.check.check_step)
            assert collision.self_collisions(samples).any()


def test_a_second_goal_pose_is_not_searched_to_the_node_limit_where_the_first_stopped_at_it():
    """A building face 10.8 m from the slewing axis with a 20 kV line along it (random building
    scene seed 9's ``rbuilding_2``): the goal's two best poses, at the same slew, 8 deg apart in
    arm 1, lie where no chain reaches the hub within the first pass; the first pose's second
    pass stops at its node limit, and the second pose's would too (0.42 s each at 100 000
    nodes, before a staged path to a pose at another slew was found in 20 ms).  The second
    pose gets its first pass only, and says the search was not exhausted."""
    scene = _with_truck(
        {"name": "building", "type": "box", "size": [40.0, 20.0, 13.939],
         "position": [0.0, 20.82, 3.169], "clearance": 1.0},
        {"name": "line", "type": "power_line", "voltage_kv": 20.0,
         "start": [-40.0, 8.447, 14.352], "end": [40.0, 8.447, 14.352]})
    budget = LatticeBudget(rerun_nodes=20_000)
    planner = Planner(CONFIG46, scene, budget=SearchBudget(lattice=budget))
    paths = planner.paths.lattice
    start = np.deg2rad([-116.247, 44.627, 36.917, 84.917, 73.275, 161.852])
    poses = np.deg2rad([[24.264, 55.881, 68.786, 64.719, 148.372, 171.29],
                        [24.264, 47.643, 70.164, 62.555, 155.429, 174.658]])
    limits = []                         # (pose, node limit) of each goal side search
    search = paths._search_to_hub

    def recording(lattice, q, cancelled, check, limit):
        limits.extend((k, limit) for k, pose in enumerate(poses) if np.allclose(q[1:], pose[1:]))
        return search(lattice, q, cancelled, check, limit)

    paths._search_to_hub = recording
    paths.new_plan()
    for pose in poses:
        assert paths.path(start, pose, lambda: False, LegCheck.SCREENED) is None
        assert paths.blocked == "goal_capped"
    assert (0, budget.rerun_nodes) in limits and (1, budget.first_pass_nodes) in limits
    assert (1, budget.rerun_nodes) not in limits


def test_a_second_pass_asks_its_share_of_nodes_over_all_its_slews_together():
    """A goal 17 m above the truck under a 380 kV line 15.4 m up (random line scene seed 9's
    ``rline_0``): the goal pose's first pass stops at its node limit at two turned slews; the
    second pass exhausted the first after 87 000 nodes and ran the next to its own 98 000
    (0.85 s, before a staged path to another pose took 51 ms).  Now the passes' searches
    together ask about at most the pass's share (a search stops within a batch of nodes past
    its limit: ~2 000 at most here)."""
    scene = _line_scene([47.975, -39.982, 15.408], [-19.281, 59.4, 15.408], 380.0)
    budget = LatticeBudget()
    planner = Planner(CONFIG46, scene)
    paths = planner.paths.lattice
    pose = np.deg2rad([67.786, 71.683, 18.823, 86.489, 107.131, 126.979])
    second_pass = []                    # nodes asked by each of the second pass's searches
    search = paths._search_to_hub

    def recording(lattice, q, cancelled, check, limit):
        asked = paths._asked_nodes
        try:
            return search(lattice, q, cancelled, check, limit)
        finally:
            if limit != budget.first_pass_nodes:
                second_pass.append(paths._asked_nodes - asked)

    paths._search_to_hub = recording
    paths.new_plan()
    lattice = paths.lattice()
    assert paths._chain_to_hub(lattice, pose, 0.0, lambda: False, LegCheck.SCREENED) is None
    assert len(second_pass) >= 2 and sum(second_pass) < budget.rerun_nodes + 3_000
    assert paths._side_blocked("goal", lattice, pose, 0.0) == "goal_capped"


#: A 132 kV line (6.1 m clearance) 16.3 m up, passing 6.3 m from the slewing axis (a random
#: line scene): the raised stretched boom is inside its clearance at the slews facing it.
LINE_NEAR_THE_AXIS = ([18.710, 57.353, 16.251], [-30.174, -52.239, 16.251], 132.0)


@pytest.mark.parametrize("start_deg, goal, seed", [
    ([153.333, 46.331, 168.546, 119.314, 169.81, 231.302], [11.8562, -20.4761, -1.2729], 5),
    ([-190.766, 37.431, 5.104, 4.532, 162.29, 201.769], [17.0348, 0.1267, 4.6446], 15)])
def test_a_start_opened_under_a_line_meets_the_goal_pose_in_its_own_plane(
        start_deg, goal, seed):
    """Starts opened towards a line near the slewing axis, goals low on the other side: at the
    start's slew the raised boom is inside the line's clearance, and turning the opened boom
    sweeps it through the line, so no chain reaches the hub; the lattice search from the start
    into the goal pose's arms at the start's slew, then the slew at those arms, is clear.  The
    plan keeps every clearance, and the path does not pass the hub (both failed before)."""
    scene = _line_scene(*LINE_NEAR_THE_AXIS)
    planner = Planner(CONFIG46, scene)
    result = planner.plan(np.deg2rad(start_deg), np.array(goal), seed=seed)
    assert_valid_plan(planner, result, np.array(goal))
    raised = np.deg2rad(LatticeBudget().hub_elevation_deg)
    stretched = (result.trajectory.waypoints[:, 1] >= raised - 1e-6) & (
        result.trajectory.waypoints[:, 2:] >= np.pi - 1e-6).all(axis=1)
    assert not stretched.any()


def test_the_lattice_tries_a_goal_pose_at_another_slew_when_none_leads_into_its_candidates():
    """A goal 18 m out on the far side of the slewing axis from :data:`LINE_NEAR_THE_AXIS`:
    the swarm's best poses all point at the line and fold back over the truck; no chain leads
    from them to the hub and their arms cannot slew clear.  The lattice is tried for the best
    other goal pose at another slew (the boom pointing at the goal) and the plan keeps every
    clearance (it failed, the lattice tried for the two candidates only)."""
    scene = _line_scene(*LINE_NEAR_THE_AXIS)
    planner = Planner(CONFIG46, scene)
    goal = np.array([11.7878, -13.5176, 12.4541])
    result = planner.plan(np.deg2rad([-96.699, 2.146, 0.237, 122.729, 96.196, 201.108]), goal,
                          seed=23)
    assert_valid_plan(planner, result, goal)
    aim = math.atan2(goal[1], goal[0])
    assert abs(math.remainder(result.joints[0] - aim, 2 * math.pi)) < math.radians(10)


def test_a_side_the_line_cuts_off_stops_at_the_second_pass_node_limit_and_says_so():
    """A start under a 132 kV line 9.3 m from the slewing axis, 16.8 m up (a random line
    scene), whose clear region at its slew and the next turn is large and holds no chain to
    the raised boom: the second pass searched both slews out (177 000 and 217 000 nodes, 4 s
    of a failed plan, once more for the second goal pose).  It now stops once it has
    classified :attr:`.LatticeBudget.rerun_nodes` for the side, for the plan, and the failure
    says the search stopped at its node limit instead of claiming it was exhausted.

    No RRT-Connect search follows: its extensions would explore a few hundred configurations
    of that region (on random seeds 11-18 it ran after such starts four times, found nothing
    and cost 0.3-0.5 s of each failure), and the message does not claim it was tried."""
    scene = _line_scene([58.727, 15.366, 16.814], [-60.631, 2.972, 16.814], 132.0)
    planner = Planner(CONFIG46, scene)
    planner.warm_up()
    classified = _count_classified(planner)
    sampled = []
    find = planner.paths.sampling.find
    planner.paths.sampling.find = lambda *args: sampled.append(args) or find(*args)
    start = np.deg2rad([-225.26, 9.146, 7.128, 156.875, 140.689, 48.357])
    result = planner.plan(start, np.array([-0.2858, -2.1166, 0.1915]), seed=7)
    assert not result.success
    assert LatticeBudget().rerun_nodes <= classified() < 2 * LatticeBudget().rerun_nodes
    assert "the search stopped at its node limit, not exhausted" in result.message
    assert sampled == [] and "RRT-Connect" not in result.message


def test_the_other_slew_pose_is_the_best_alternative_far_enough_from_every_candidate():
    """:meth:`.PathFinder.other_slews`: of the alternatives in their order, the first whose
    slew is at least :attr:`.SearchBudget.other_slew_deg` from each lattice candidate's."""
    finder = Planner(CONFIG46).paths

    def poses(slews_deg):
        q = np.zeros((len(slews_deg), 6))
        q[:, 0] = np.deg2rad(slews_deg)
        return SimpleNamespace(configurations=q)

    candidates, others = poses([-229.0, -200.0, 40.0]), poses([-215.0, -175.0, -49.0, 100.0])
    assert finder.other_slews(candidates, [0, 1], others, [0, 1, 2, 3]) == [2]
    assert finder.other_slews(candidates, [0, 1], others, [0, 1]) == []
    assert finder.other_slews(candidates, [0, 2], others, [3, 2]) == [3]
    assert finder.other_slews(candidates, [], others, [1, 3]) == [1]


def test_a_turn_only_the_folded_stack_can_make_past_a_line_is_made_folded():
    """A 380 kV line 19.3 m up and 15.3 m from the slewing axis (a random line scene): its
    15.24 m clearance reaches the axis above 16.6 m.  From a start slewed to -257 deg to a goal
    pose at 25 deg the slewing limit (-270 deg) leaves only the way past the line, and the
    stretched boom, raised or upright, is inside the clearance there.  Folded into the stack
    standing on the axis it turns clear; the plan keeps every clearance (it failed: no chain
    "whose slew at the raised stretched boom, or raised upright, is clear"), and the turn past
    the line is made low: the boom, its outer arms folded, stays below the 16.6 m where the
    clearance reaches the axis (turning there folded, or unfolding arm 2 on the way)."""
    scene = _line_scene([-39.336, 47.816, 19.268], [11.660, -60.809, 19.268], 380.0)
    planner = Planner(CONFIG46, scene)
    start = np.deg2rad([-256.822, 85.743, 105.124, 172.09, 158.294, 169.793])
    goal = np.array([5.9533, 2.8143, 22.4956])
    result = planner.plan(start, goal, seed=17)
    assert_valid_plan(planner, result, goal)
    waypoints = result.trajectory.waypoints
    line_side = math.atan2(-6.5, -13.8) % (2 * math.pi)       # where the line is nearest
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        if a[0] < line_side - 2 * math.pi < b[0]:             # this leg slews past the line
            assert max(a[3:].max(), b[3:].max()) < math.radians(100)     # outer arms folded
            turning = joint_points(planner.boom, check_samples(planner.boom, a, b, 0.05))
            assert turning[..., 2].max() < 16.6
            break
    else:
        raise AssertionError("no leg slews past the line")


#: A start walled in by the planar model's arm crossings (bench/scenes/line_220kv.yaml, hard case
#: 7): arm 4 folded 8 deg onto arm 3, arm 5 lying over arm 2 as a layer of that fold, so that
#: opening the fold past the stack angle crosses them; every exit deepens a crossing.
WALLED_IN_START_DEG = [201.035, 84.932, 122.572, 147.203, 8.025, 29.984]
WALLED_IN_GOAL = [-17.4014, 25.0386, 21.5673]


def _walled_in_seed(planner: Planner) -> int:
    """The first seed (1-10) whose plan from :data:`WALLED_IN_START_DEG` to
    :data:`WALLED_IN_GOAL` tries the lattice for at least two goal poses, as the tests of how
    often the start is searched need (how many poses a seed's swarm gives is not what they
    test)."""
    for seed in range(1, 11):
        result = planner.plan(np.deg2rad(WALLED_IN_START_DEG), np.array(WALLED_IN_GOAL),
                              seed=seed)
        if _lattice_poses(result.message) >= 2:
            return seed
    pytest.skip("no seed of 1-10 tries the lattice for two goal poses from the walled-in start")


def _lattice_poses(message: str) -> int:
    """How many goal poses a failed plan's message says the lattice was tried for (0: none)."""
    tried = re.search(r"the arm-joint lattice to (\d+) pose\(s\)", message)
    return 0 if tried is None else int(tried.group(1))


def test_a_failed_path_says_what_every_strategy_was_tried_on():
    """A start from which the lattice finds no chain (a goal that has a safe pose): the message
    names each strategy, how many goal poses it was tried for and where the lattice ran out,
    not just the direct motion's collision."""
    scene = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    start = np.deg2rad(WALLED_IN_START_DEG)
    result = planner.plan(start, np.array(WALLED_IN_GOAL), seed=7)
    if result.success:
        pytest.skip("planned now: the explanation needs another unreachable case")
    for words in ("direct legs to", "staged, hub and lift paths to", "arm-joint lattice to",
                  "out of the start", "RRT-Connect"):
        assert words in result.message


def _low_380kv_line():
    """The bench's 380 kV line scene (its truck: cab, outriggers, ground) with the line moved to
    random seed 16's ``rline_3``: 24 m up, crossing the work area 8.7 m from the slewing axis."""
    mapping = parse_yaml(Path("bench/scenes/line_380kv.yaml").read_text())
    line = mapping["obstacles"][0]
    assert line["type"] == "power_line" and line["voltage_kv"] == 380.0
    line["start"], line["end"] = [-59.8444, 9.7421, 24.0535], [54.5845, -26.3968, 24.0535]
    return scene_from_mapping(mapping, 0.5, "industry")


@pytest.mark.parametrize("seed, goal", [(10, (7.9305, 2.0526, 0.2570)),
                                        (22, (1.3888, -6.0669, 4.3378))])
def test_a_goal_beside_the_truck_under_a_380_kv_line_is_planned_from_the_transport_pose(
        seed, goal):
    """The line's 15.24 m clearance holds the raised stretched boom (the lattice's hub) at every
    slew, so the boom unfolds from the transport pose into the goal pose's arms in one plane: a
    search that creeps along a wall of arm crossings, one node a repair.  With 12 repairs both
    goals failed (after 1.2-1.6 s); with :attr:`.LatticeBudget.repairs` (24) they are
    planned."""
    planner = Planner(CONFIG46, _low_380kv_line())
    assert planner.collision.clearances[0] == pytest.approx(15.24)
    result = planner.plan(CONFIG46.boom.transport_pose, np.array(goal), seed=seed)
    assert_valid_plan(planner, result, np.array(goal))


@pytest.mark.parametrize("asked", [LatticeBudget().mend_after_nodes - 1,
                                   LatticeBudget().mend_after_nodes])
def test_a_screened_lattice_path_grazing_a_clearance_is_mended_after_a_costly_search(asked):
    """A lattice path on screened legs that the verification refuses on one leg (the stretched
    boom slewing low over a block, 0.2 m inside its 1 m clearance midway): searched again on
    verified legs after a search that asked about fewer than ``mend_after_nodes`` nodes (here
    the same leg again: no path), mended round that leg after a costlier one."""
    block = {"name": "block", "type": "box", "size": [10.0, 10.0, 8.0],
             "position": [25.0 * math.cos(math.pi / 4), 25.0 * math.sin(math.pi / 4), 0.0],
             "clearance": 1.0}
    planner = Planner(CONFIG46, scene_from_mapping({"obstacles": [block]}, 0.5, "industry"))
    lattice = planner.paths.lattice
    start = np.array([math.radians(20.0), math.radians(16.0), *[math.pi] * 4])
    goal_q = start.copy()
    goal_q[0] = math.radians(70.0)
    assert not planner.verify_path(np.vstack((start, goal_q))).collision_free
    searched = []

    def path(start, goal_q, cancelled, check):      # (a search that asked about ``asked``)
        searched.append(check)
        lattice._asked_nodes += asked
        return np.vstack((start, goal_q))
    lattice.path = path
    found = lattice.find(start, goal_q, np.random.default_rng(0), lambda: False)
    if asked < LatticeBudget().mend_after_nodes:
        assert searched == [LegCheck.SCREENED, LegCheck.VERIFIED]
        assert found is None and lattice.blocked == "verification"
        return
    assert searched == [LegCheck.SCREENED]
    assert found is not None and found.verification.collision_free and lattice.blocked == ""
    assert len(found.waypoints) == 3 and found.waypoints[1, 1] > start[1]
    assert planner.verify_path(found.waypoints).collision_free


def test_a_walled_in_start_is_searched_by_rrt_connect_once_not_per_goal_pose():
    """The start of :data:`WALLED_IN_START_DEG` is walled in: the lattice exhausts every chain
    out of it, whatever the goal pose.  RRT-Connect then runs once, towards the best goal pose,
    not once for each of the lattice's poses; the plan still fails and says so."""
    scene = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    rrt = planner.paths.sampling.search
    searched = []
    search = rrt.search

    def counting(start, goal, *args, **kwargs):
        searched.append(goal.copy())
        return search(start, goal, *args, **kwargs)

    seed = _walled_in_seed(planner)
    rrt.search = counting
    result = planner.plan(np.deg2rad(WALLED_IN_START_DEG), np.array(WALLED_IN_GOAL), seed=seed)
    assert not result.success
    assert "out of the start" in result.message
    assert _lattice_poses(result.message) >= 2
    assert len(searched) == 1
    extensions = CONFIG46.trajectory.path_search_extensions
    assert f"RRT-Connect ({extensions} extensions each) to 1 pose(s) blocked" in result.message


def _lattice_search_starts(monkeypatch, planner):
    """The configurations every lattice search of ``planner`` against the scene's obstacles
    starts from, as they come."""
    starts = []
    search = planner.paths.lattice._search_to_hub

    def recording(lattice, q, *args):
        starts.append(np.array(q))
        return search(lattice, q, *args)

    monkeypatch.setattr(planner.paths.lattice, "_search_to_hub", recording)
    return starts


def test_a_plan_searches_the_lattice_from_one_configuration_at_one_limit_once(monkeypatch):
    """The lattice is tried for two goal poses from the walled-in start of
    :data:`WALLED_IN_START_DEG`; the start's side (every slew it turns to, with the check that
    its arms wall it in left out so that it is turned) is searched for the first and its
    answers kept for the second, not searched again."""
    scene = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    monkeypatch.setattr(planner.paths.lattice, "held_by_its_arms", lambda lattice, q, stop: "")
    seed = _walled_in_seed(planner)
    starts = _lattice_search_starts(monkeypatch, planner)
    result = planner.plan(np.deg2rad(WALLED_IN_START_DEG), np.array(WALLED_IN_GOAL), seed=seed)
    assert not result.success and _lattice_poses(result.message) >= 2
    searched = [q.tobytes() for q in starts]
    assert len(searched) >= 4                       # its own slew and the turns, at least
    assert len(set(searched)) == len(searched)


def test_a_start_its_own_arms_wall_in_is_not_turned_to_every_slew_first(monkeypatch):
    """The start of :data:`WALLED_IN_START_DEG` is walled in by arm crossings, which no slew
    changes: once no chain leaves it at its own slew even with every obstacle ignored, the
    lattice does not search it again at each slew it could turn to, and the message says the
    arms wall it in.  The start beside the tank, walled in by the tank at its own slew, is
    still turned (``test_a_boom_curled_low_beside_a_tank_...``)."""
    scene = load_scene("bench/scenes/line_220kv.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    starts = _lattice_search_starts(monkeypatch, planner)
    start = np.deg2rad(WALLED_IN_START_DEG)
    result = planner.plan(start, np.array(WALLED_IN_GOAL), seed=7)
    assert not result.success
    assert ("out of the start, whose own arms wall it in (every lattice configuration it "
            "reaches without two arms crossing was visited") in result.message
    assert {round(float(q[0]), 9) for q in starts} == {round(float(start[0]), 9)}
    assert planner.paths.lattice.held_by_its_arms(planner.paths.lattice.lattice(),
                                                  start) == "walled"


def test_a_start_no_search_leaves_but_whose_arms_do_not_wall_it_in_is_not_said_walled_in():
    """A shipped two-box start (a fresh draw's; arm 3 folded 9 deg onto arm 2) that the lattice
    search without obstacles does not leave within its repairs, but from which more than
    :attr:`.LatticeBudget.arms_region_nodes` configurations are reachable without two arms
    crossing (the hub among them, ~350 000 on: not checked here): the message says the search
    gave up, not that the arms wall it in (it did before)."""
    scene = load_scene("config/scenes/two_boxes.yaml", 0.5, "industry")
    planner = Planner(CONFIG5, scene)
    start = np.deg2rad([-247.93, 46.708, 88.308, 8.993, 95.657, 112.654])
    result = planner.plan(start, np.array([-0.4545, 33.8858, 20.4362]), seed=38)
    assert not result.success
    assert ("out of the start, which even with every obstacle ignored no search left for the "
            "raised stretched boom within its repairs") in result.message
    assert "wall it in" not in result.message
    lattice = planner.paths.lattice
    assert lattice.held_by_its_arms(lattice.lattice(), start) == "tangled"


#: Starts walled in at the lattice's resolution that a move of a degree or two frees (fresh
#: draws of bench/scenes_bench.py): arm 3 folded 1 deg onto arm 2 with arm 4 7 cm over the joint
#: of arms 1 and 2 (46 m boom under the 20 kV line), and arm 5 curled under the pivot 0.2 m above
#: the lattice's ground margin (the paper's boom between the two boxes).  Start (deg), goal (m).
FINELY_WALLED = {
    "folded_onto_arm_2": (CONFIG46, "config/scenes/power_line.yaml",
                          [81.77, 43.933, 122.882, 1.015, 167.805, 20.733],
                          [0.71, -0.2042, 14.6962]),
    "curled_over_the_ground": (CONFIG5, "config/scenes/two_boxes.yaml",
                               [-189.49, 19.021, 169.934, 44.514, 103.57, 226.714],
                               [1.6129, -23.6431, -2.142]),
}


@pytest.mark.parametrize("case", sorted(FINELY_WALLED))
def test_a_start_walled_in_at_the_lattice_resolution_escapes_in_degree_steps(case):
    """Every lattice configuration such a start reaches without two arms crossing was visited
    and none is the hub; the fine escape (:mod:`boom_planner.fine_escape`) moves it a few
    degrees, one arm joint at a time, to where the lattice leads out, and the goal is planned
    and verified.  Without the escape the plan fails, saying the arms wall the start in."""
    config, scene_path, start_deg, goal = FINELY_WALLED[case]
    scene = load_scene(scene_path, 0.5, "industry")
    start, goal = np.deg2rad(start_deg), np.array(goal)
    without = replace(SearchBudget(), lattice=replace(LatticeBudget(), escape_expansions=0))
    planner = Planner(config, scene, budget=without)
    failed = planner.plan(start, goal, seed=1)
    assert not failed.success
    assert "whose own arms wall it in" in failed.message
    planner = Planner(config, scene)
    result = planner.plan(start, goal, seed=1)
    assert_valid_plan(planner, result, goal)
    lattice = planner.paths.lattice
    assert lattice.held_by_its_arms(lattice.lattice(), start) == "walled"
    escape = lattice._escape(lattice.lattice(), start, None)
    steps = np.diff(escape, axis=0)
    assert 1 <= len(steps) <= 5
    assert np.allclose(steps[:, 0], 0.0)
    assert np.allclose(np.abs(steps).sum(axis=1), np.deg2rad(LatticeBudget().escape_step_deg))
    assert lattice.held_by_its_arms(lattice.lattice(), escape[-1]) == ""


def test_a_cancelled_arms_check_stops_and_keeps_no_verdict():
    """The arms check of a tangled start takes ~0.25 s (its search, then the breadth-first
    region); a goal that replaces the plan meanwhile stops it at its next leg check, and the
    verdict is not kept, so the next plan asks again."""
    scene = load_scene("config/scenes/two_boxes.yaml", 0.5, "industry")
    lattice_path = Planner(CONFIG5, scene).paths.lattice
    start = np.deg2rad([-247.93, 46.708, 88.308, 8.993, 95.657, 112.654])
    polls = [0]

    def cancelled_after_a_few_polls():
        polls[0] += 1
        return polls[0] > 5

    with pytest.raises(PlanCancelled):
        lattice_path.held_by_its_arms(lattice_path.lattice(), start, cancelled_after_a_few_polls)
    assert polls[0] == 6
    assert lattice_path.held_by_its_arms(lattice_path.lattice(), start) == "tangled"


def test_a_goal_no_first_random_pose_reaches_is_aimed_at_again():
    """A goal 28 m up and 17.5 m from the slewing axis over a building face with a 20 kV line
    above its edge (a random building scene): only a nearly stretched boom, arm 1 at 74-88 deg
    and the last arm folded, reaches it.  None of the restart's first 256 random poses does
    (the plan failed with "best outlet error 24.3 m" although such a pose keeps every
    clearance); when none does, a second, larger batch is aimed at it, and among those some
    reach it feasibly."""
    building = {"name": "building", "type": "box", "size": [40.0, 20.0, 15.769],
                "position": [0.0, -33.765, 4.085], "clearance": 1.0}
    line = {"name": "line_20kv", "type": "power_line", "voltage_kv": 20.0,
            "start": [-40.0, -21.899, 17.108], "end": [40.0, -21.899, 17.108]}
    scene = _with_truck(building, line)
    goal, start = np.array([-8.933, -15.077, 28.1965]), CONFIG46.boom.transport_pose
    planner = Planner(CONFIG46, scene)
    fitness = planner.fitness(start, goal)
    once = GoalPoseSearch(planner.boom, planner.collision, CONFIG46.pso,
                          replace(SearchBudget(), restart_more_seeds=0))
    once.restart(fitness, start, goal, np.random.default_rng(11))
    assert len(once.last_restart.errors) == 256 and not once.last_restart.reaching.any()
    search = planner.goal_poses
    settled = search.restart(fitness, start, goal, np.random.default_rng(11))
    poses = search.last_restart
    assert len(poses.errors) == 256 + SearchBudget().restart_more_seeds
    usable = poses.configurations[poses.usable]
    assert len(usable) and (np.rad2deg(usable[:, 1]) > 70.0).all()
    assert settled.usable.any()
    assert planner.collision.verify(usable[:1]).collision_free


def test_a_goal_only_crossed_arms_reach_is_refused_with_what_was_measured():
    """A benchmark goal at the arm-1 pivot: random poses reach it, but only with arms crossing
    or within the goal-pose rule's 0.3 m of crossing; the message says so instead of quoting
    the outlet error of the best feasible candidate alone."""
    start = np.deg2rad([146.176, 84.02, 165.553, 66.673, 78.46, 31.008])
    result = Planner(CONFIG5).plan(start, np.array([0.0985, 0.1969, -0.1663]), seed=170)
    assert not result.success and result.trajectory is None
    budget = SearchBudget()
    drawn = budget.restart_seeds + budget.restart_more_seeds   # (none usable: the second batch)
    assert f"of {drawn} random poses aimed at it" in result.message
    reached = int(result.message.split(", ")[1].split(" reached")[0])
    assert reached > 0 and f"{reached} with arms crossing" in result.message


def test_a_goal_most_poses_reach_only_near_crossing_is_still_planned():
    """A hard-scene goal 24 m above the truck beside a tank (bench/scenes/tank_left.yaml) that
    has a pose 0.1 m beyond every clearance: 144 of the restart's 256 random poses reach it,
    all with arms near crossing, and the best three settle no better; the next rounds of the
    restart find its feasible pose (it failed with "best outlet error 17.4 m" before)."""
    scene = load_scene("bench/scenes/tank_left.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    start = np.deg2rad([90.364, 2.724, 15.64, 118.864, 139.587, 130.497])
    goal = np.array([8.1112, 2.9896, 24.2697])
    assert_valid_plan(planner, planner.plan(start, goal, seed=18), goal)


def test_a_goal_the_first_random_poses_reach_only_with_arms_crossing_is_planned():
    """A goal 25 m up and 6.8 m from the slewing axis beside a tank (a random tank scene): the
    swarm's candidates do not reach it feasibly, and 132 of the restart's first 256 random
    poses reach it, every one with two arms crossing or nearly; the second batch of random
    poses, drawn when none of the first is usable (it was drawn only when none reached the
    goal at all), finds a feasible pose, and the plan keeps every clearance (it failed with
    "no configuration reaching the goal keeps the clearances")."""
    tank = {"name": "tank", "type": "sphere", "radius": 7.2152, "clearance": 1.0,
            "position": [4.3096, 12.8533, 3.4152]}
    planner = Planner(CONFIG46, _with_truck(tank))
    start = np.deg2rad([-245.171, 65.748, 170.972, 94.049, 77.6, 38.15])
    goal = np.array([-5.0861, 4.5748, 25.2653])
    assert_valid_plan(planner, planner.plan(start, goal, seed=15), goal)


def test_a_goal_near_the_edge_of_the_reach_behind_a_tank_is_planned():
    """38 m out and 27 m up beside a tank (bench/scenes/tank_behind.yaml, hard case 5): the
    boom must be nearly stretched, which random poses aimed at the goal seldom reach; the
    evenly bent arcs among them do (this goal failed with "best outlet error 40.6 m")."""
    scene = load_scene("bench/scenes/tank_behind.yaml", 0.5, "industry")
    planner = Planner(CONFIG46, scene)
    start = np.deg2rad([96.13, 10.43, 0.97, 130.76, 138.0, 169.88])
    goal = np.array([-18.863, 18.576, 26.726])
    result = planner.plan(start, goal, seed=5)
    assert_valid_plan(planner, result, goal)


@pytest.mark.parametrize("goal", [[40.0, 0.0, 5.0], [30.0, 10.0, -2.0], [-20.0, -25.0, 10.0]])
def test_arc_poses_point_the_bent_boom_at_the_goal(goal):
    goal = np.array(goal)
    slew = float(np.arctan2(goal[1], goal[0]))
    down, up = arc_poses(CONFIG46.boom, goal, slew)
    assert np.linalg.norm(outlet(CONFIG46.boom, down) - goal) < 0.05    # within the limits
    assert in_limits(CONFIG46.boom, np.vstack((down, up))).all()
    assert len(arc_poses(CONFIG46.boom, np.array([47.0, 0.0, 0.0]), 0.0)) == 0


def test_the_lattice_classifies_the_nodes_one_step_ahead_in_the_same_call():
    """``LatticeBudget.lookahead``: the nodes one step beyond those the lattice search asks
    about are classified against the obstacles in the same numpy call (a call costs ~150 us
    however few nodes it holds); the chain is the same as without, in fewer calls."""
    scene = load_scene("config/scenes/power_line.yaml", 0.5, "industry")
    start = np.deg2rad((268.22, 43.7, 15.42, 120.67, 80.6, 106.37))
    chains, calls = [], []
    for lookahead in (0, LatticeBudget().lookahead):
        budget = replace(SearchBudget(), lattice=replace(LatticeBudget(), lookahead=lookahead))
        planner = Planner(CONFIG46, scene, budget=budget)
        lattice = planner.paths.lattice
        counted = []
        measure = planner.collision.segment_distances

        def segment_distances(start, end, *args, **kwargs):
            counted.append(len(start))
            return measure(start, end, *args, **kwargs)

        planner.collision.segment_distances = segment_distances
        chains.append(lattice.path(start, start, lambda: False, LegCheck.SCREENED))
        calls.append(len(counted))
    assert chains[0] is not None and len(chains[0]) > 10
    np.testing.assert_array_equal(chains[0], chains[1])
    assert calls[1] < 0.7 * calls[0]             # (68 against 108 here)
