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

"""Collision model: FCL distances against hand-computed values, the numpy layer against FCL,
the self-collision rule, scene validation and power-line clearances."""

import subprocess
import sys

import fcl
import numpy as np
import pytest

from boom_planner.collision import (COARSE_STEP_FACTOR, STACK_LAYER_DEPTH, CollisionModel,
                                    _arm_rotations, segment_distance, segment_gap,
                                    signed_distance)
from boom_planner.config import ConfigError, load_config
from boom_planner.kinematics import joint_points
from boom_planner.scene import (Obstacle, Scene, load_scene, power_line_clearance, rpy_to_matrix,
                                scene_from_mapping)
from boom_planner.trajectory import (arm_levers, check_samples, joint_levers,
                                     unit_fractions)

CONFIG = load_config("config/boom_46m.yaml")
BOOM = CONFIG.boom
R = BOOM.link_radius
#: The boom stretched out horizontally along +x: arms cover x in [0, 46] at z = 0.
STRAIGHT = np.array([0.0, 0.0, np.pi, np.pi, np.pi, np.pi])


def model(*entries):
    scene = scene_from_mapping({"obstacles": list(entries)}, 0.5, "industry")
    return CollisionModel(BOOM, scene, CONFIG.collision)


BOX_ABOVE = {"name": "slab", "type": "box", "size": [4.0, 4.0, 2.0], "position": [20, 0, 6]}
SPHERE_BESIDE = {"name": "ball", "type": "sphere", "radius": 1.0, "position": [30, 5, 0]}
LINE_ABOVE = {"name": "line", "type": "power_line", "start": [0, -20, 8], "end": [60, -20, 8],
              "voltage_kv": 20.0}
GROUND = {"name": "ground", "type": "ground", "z": -4.0}
POLE = {"name": "pole", "type": "cylinder", "radius": 0.5, "length": 10.0,
        "position": [10, 3, 0], "rpy": [0.0, 0.0, 0.0]}


@pytest.mark.parametrize("entry, expected", [
    (BOX_ABOVE, 6.0 - 1.0 - R),                        # box bottom at z = 5
    (SPHERE_BESIDE, 5.0 - 1.0 - R),
    (LINE_ABOVE, np.hypot(20.0, 8.0) - 0.02 - R),        # parallel conductor
    (GROUND, 4.0 - R),
    (POLE, 3.0 - 0.5 - R),                             # vertical pole beside the boom
])
def test_fcl_distances_match_hand_computed_values(entry, expected):
    collision = model(entry)
    assert collision.fcl_distances(STRAIGHT, margin=100.0)[0, 0] == pytest.approx(expected,
                                                                                  abs=1e-3)
    # (exact within the horizon beyond the clearance: the line lies 21 m off, beyond 3 m)
    assert collision.obstacle_distances(STRAIGHT, horizon=100.0)[0, 0] == pytest.approx(
        expected, abs=5e-3)


def test_fcl_reports_penetration_as_negative_distance():
    collision = model({"name": "wall", "type": "box", "size": [1, 10, 10],
                       "position": [20, 0, 0]})
    assert collision.fcl_distances(STRAIGHT)[0, 0] < 0
    verdict = collision.verify(STRAIGHT[None, :])
    assert not verdict.collision_free and "wall" in verdict.reason


DEGENERATE_CONTACT = """
import numpy as np
from boom_planner.collision import CollisionModel
from boom_planner.config import load_config
from boom_planner.kinematics import joint_points
from boom_planner.scene import Obstacle, Scene
config = load_config("config/boom_46m.yaml")
q = np.deg2rad([0.0, 40.0, 120.0, 160.0, 170.0, 170.0])
pin = joint_points(config.boom, q)[3]
model = CollisionModel(config.boom, Scene((Obstacle("pin", "sphere", 1.0, position=pin,
                                                    radius=0.6),)), config.collision)
print(float(model.fcl_distances(q)[0, 0]), model.verify(q).collision_free)
"""


def test_obstacle_centred_on_a_joint_pin_is_answered_not_hung():
    """FCL's signed distance (EPA) never returned for this contact; a node would hang."""
    done = subprocess.run([sys.executable, "-c", DEGENERATE_CONTACT], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    distance, free = done.stdout.split()
    # The sphere's centre is on the arm centre line: depth = sphere radius + arm radius.
    assert float(distance) == pytest.approx(-(0.6 + R), abs=5e-3)
    assert free == "False"


def test_numpy_layer_agrees_with_fcl_near_obstacles():
    collision = model(BOX_ABOVE, SPHERE_BESIDE, POLE,
                      {"name": "tilted", "type": "box", "size": [3, 1, 6], "position": [25, 0, 10],
                       "rpy": [0.3, 0.5, 0.2]},
                      {"name": "drum", "type": "cylinder", "radius": 1.5, "length": 3.0,
                       "position": [15, 0, 12], "rpy": [1.2, 0.0, 0.4]})
    q = np.random.default_rng(5).uniform(BOOM.joint_min, BOOM.joint_max, (300, 6))
    q[:, 0] = np.random.default_rng(6).uniform(-0.3, 0.3, 300)
    fast = collision.obstacle_distances(q, horizon=1e6)
    exact = collision.fcl_distances(q, margin=1e6)
    outside = exact > 0                      # in contact, both are the centre-line estimate
    np.testing.assert_allclose(fast[outside], exact[outside], atol=5e-3)
    assert (fast[~outside] <= 1e-3).all()


def test_batch_verdicts_are_each_configurations_own_verification():
    """``clear`` decides a batch at once; each verdict must be what ``verify`` says of that
    configuration alone (numpy screen, then FCL, crossings), both ways round."""
    collision = model(BOX_ABOVE, SPHERE_BESIDE, LINE_ABOVE, GROUND, POLE)
    q = np.random.default_rng(7).uniform(BOOM.joint_min, BOOM.joint_max, (300, 6))
    q[:, 0] = np.random.default_rng(8).uniform(-0.8, 0.8, 300)
    batch = collision.is_clear(q)
    alone = np.array([collision.verify(row[None, :]).collision_free for row in q])
    np.testing.assert_array_equal(batch, alone)
    assert 0.05 < batch.mean() < 0.95                # both verdicts occur


def test_transport_pose_and_unfolding_are_free_of_self_collision():
    collision = model()
    assert not collision.self_collisions(BOOM.transport_pose)[0]
    goal = np.deg2rad([0, 14, 175, 172, 175, 175])
    # Unfold joint by joint, inner first, as an operator does.
    waypoints = [BOOM.transport_pose.copy()]
    for joints in ([0, 1], [2], [3], [4], [5]):
        q = waypoints[-1].copy()
        q[joints] = goal[joints]
        waypoints.append(q)
    samples = np.vstack([check_samples(BOOM, a, b, 0.05) for a, b in zip(waypoints,
                                                                         waypoints[1:])])
    assert not collision.self_collisions(samples).any()


def test_unfolding_an_arm_from_the_stack_next_to_the_stack_angle_is_free():
    """Arm 4 (with arm 5 on it) unfolds from arm 3 while arm 3 stands 10.1 deg off straight from
    arm 2, just beyond the stack angle: a plan's leg that once crossed arm 2 by 16 mm during the
    first 0.1 deg only (no crossing before or after), between two 0.05 m samples."""
    collision = model()
    a = np.deg2rad([45, 90, 160.6, 169.9, 0, 0])
    b = np.deg2rad([45, 90, 160.6, 169.9, 152.8, 0])
    assert not collision.self_collisions(check_samples(BOOM, a, b, 0.002)).any()


def test_without_the_layer_tolerance_only_parallel_stacks_pass():
    """Arm 3 folded 1 deg onto arm 2 puts arm 4 5 cm across arm 2 near their joint: a layer of
    the fold by the path rule, a crossing without its tolerance (what the fine escape orders
    by).  The transport pose, every arm parallel, passes both ways, and so does the same start
    with arm 4's joint 2 deg further open, where arm 4 no longer reaches across arm 2."""
    collision = model()
    folded = np.deg2rad([81.77, 43.933, 122.882, 1.015, 167.805, 20.733])
    assert collision.crossing_depth(folded)[0] == 0.0
    assert 0.03 < collision.crossing_depth(folded, layer_tolerance=False)[0] < STACK_LAYER_DEPTH
    opened = folded + np.deg2rad([0, 0, 0, 0, 2, 0])
    for q in (BOOM.transport_pose, opened):
        assert collision.crossing_depth(q)[0] == 0.0
        assert collision.crossing_depth(q, layer_tolerance=False)[0] == 0.0


def test_an_arm_swung_through_another_is_caught():
    collision = model()
    # Arm 1 horizontal, arm 2 folded back and down, arm 3 pointing straight up through arm 1
    # (arms 4 and 5 folded onto arm 3).
    through = np.deg2rad([0, 0, 30, 60, 0, 0])
    assert collision.self_collisions(through)[0]
    assert collision.crossing_depth(through)[0] > 0.5
    verdict = collision.verify(through[None, :])
    assert not verdict.collision_free and "cross" in verdict.reason
    # Between a free pose and that one, the sampled swing is caught on the way.
    free = np.deg2rad([0, 0, 30, 0, 0, 0])
    assert not collision.self_collisions(free)[0]
    assert collision.self_collisions(check_samples(BOOM, free, through, 0.05)).any()
    # Crossings are sampled by the arms' motion in the boom plane: a slew adds no samples, and
    # a swing through an arm and out during half a turn of the slew is caught all the same.
    turned = np.deg2rad([180, 0, 30, 90, 0, 0])      # arm 3 through arm 1 and out again
    assert not collision.self_collisions(turned)[0]
    assert len(collision.plane_samples(free, free + [np.pi, 0, 0, 0, 0, 0], 0.05)) == 2
    swing = collision.plane_samples(free, turned, 0.05)
    assert len(swing) < len(check_samples(BOOM, free, turned, 0.05)) / 3
    np.testing.assert_allclose(np.diff(swing, axis=0), np.broadcast_to(
        (turned - free) / (len(swing) - 1), (len(swing) - 1, 6)), atol=1e-12)
    verdict = collision.verify_legs(np.vstack((free, turned)), 0.05)
    assert not verdict.collision_free and "cross" in verdict.reason


def test_each_arms_levers_bound_its_motion_and_the_outlet_arms_are_the_booms():
    """Along a straight joint-space leg no point of arm ``a`` travels further than ``|dq| @
    arm_levers[a]`` (the per-arm advancement rests on it); the outlet's arm has the whole boom's
    levers (:func:`joint_levers`), the arms nearer the pivot smaller ones."""
    levers = arm_levers(BOOM)
    np.testing.assert_allclose(levers[-1], joint_levers(BOOM))
    assert (levers[:-1] < levers[-1]).all(axis=1).any() and (levers <= levers[-1]).all()
    rng = np.random.default_rng(3)
    along = np.linspace(0.0, 1.0, 11)[:, None, None]          # points along each arm
    for _ in range(200):
        a = rng.uniform(BOOM.joint_min, BOOM.joint_max)
        b = np.clip(a + rng.normal(0.0, 0.4, 6), BOOM.joint_min, BOOM.joint_max)
        points = joint_points(BOOM, a + unit_fractions(400)[:, None] * (b - a))
        arms = points[:, None, :-1] + along * (points[:, 1:] - points[:, :-1])[:, None]
        travelled = np.linalg.norm(np.diff(arms, axis=0), axis=-1).sum(axis=0).max(axis=0)
        assert (travelled <= np.abs(b - a) @ levers.T + 1e-9).all()


#: Obstacles of several kinds round the boom's working space, for the advancement's checks.
CLUTTER = (BOX_ABOVE, SPHERE_BESIDE, LINE_ABOVE, GROUND, POLE,
           {"name": "wall", "type": "box", "size": [1.0, 30.0, 20.0], "position": [-25, 0, 5],
            "rpy": [0.0, 0.0, 0.3]})


def test_verify_legs_agrees_with_fcl_at_every_check_step():
    """What conservative advancement proves clear is clear at samples ``check_step`` apart to
    within half a step (the stretches it accepts unproven are no longer than one), and what it
    refuses is inside a clearance there: on legs of every reach round obstacles of each kind."""
    collision = model(*CLUTTER)
    rng = np.random.default_rng(21)
    starts = rng.uniform(BOOM.joint_min, BOOM.joint_max, (2000, 6))
    starts = starts[collision.is_clear(starts)][:150]
    step, verdicts = 0.05, []
    for a in starts:
        b = np.clip(a + rng.normal(0.0, 0.3, 6), BOOM.joint_min, BOOM.joint_max)
        samples = check_samples(BOOM, a, b, step)
        if collision.self_collisions(samples).any():
            continue
        slack = (collision.fcl_distances(samples) - collision.clearances).min()
        verdict = collision.verify_legs(np.vstack((a, b)), step)
        verdicts.append(verdict.collision_free)
        assert slack >= -step / 2.0 if verdict.collision_free else slack < step / 2.0
    assert 20 < sum(verdicts) < len(verdicts) - 20            # both verdicts occur, often


def test_an_arm_that_does_not_move_is_not_measured_again_along_a_leg(monkeypatch):
    """A leg that moves the last arm alone, arm 1 near a box: arm 1 stays where it is, so its
    distance is measured at the leg's first samples only, however small its slack (one bound
    for the whole boom halved the leg down to ``check_step`` for it, measuring every arm at
    every sample)."""
    near = {"name": "slab", "type": "box", "size": [4.0, 4.0, 2.0], "position": [5, 0, 1.9]}
    collision = model(near)
    a = np.deg2rad([0.0, 0.0, 180.0, 180.0, 180.0, 90.0])
    b = np.deg2rad([0.0, 0.0, 180.0, 180.0, 180.0, 270.0])
    assert collision.fcl_distances(a)[0, 0] - collision.clearances[0] < 0.1
    measured, distance = [], fcl.distance
    arms = {id(arm): k for k, arm in enumerate(collision._fcl_arms)}

    def counted(arm, *args):
        measured.append(arms[id(arm)])
        return distance(arm, *args)

    monkeypatch.setattr(fcl, "distance", counted)
    verdict = collision.verify_legs(np.vstack((a, b)), 0.05)
    assert verdict.collision_free
    assert measured.count(0) <= 9                             # ADVANCE_START_SAMPLES
    assert len(measured) < 30


def test_power_line_clearance_rules():
    assert power_line_clearance(20.0, "industry") == pytest.approx(6.096)
    assert power_line_clearance(500.0, "industry") == pytest.approx(15.24)
    assert power_line_clearance(40.0, "osha") == pytest.approx(3.048)
    assert power_line_clearance(400.0, "osha") == pytest.approx(7.62)
    assert power_line_clearance(None, "industry") == pytest.approx(6.096)
    with pytest.raises(ConfigError):
        power_line_clearance(1200.0, "osha")
    scene = scene_from_mapping({"obstacles": [LINE_ABOVE]}, 0.5, "industry")
    assert scene.obstacles[0].clearance == pytest.approx(6.096)


@pytest.mark.parametrize("entry, key", [
    ({"name": "b", "type": "box", "position": [0, 0, 0]}, "obstacles[0].size"),
    ({"name": "b", "type": "box", "size": [1, -1, 1], "position": [0, 0, 0]},
     "obstacles[0].size"),
    ({"name": "s", "type": "sphere", "radius": 1.0, "position": [0, float("nan"), 0]},
     "obstacles[0].position"),
    ({"name": "x", "type": "pyramid"}, "obstacles[0].type"),
    ({"type": "sphere", "radius": 1.0, "position": [0, 0, 0]}, "obstacles[0].name"),
    ({"name": "l", "type": "power_line", "start": [0, 0, 0], "end": [0, 0, 0]},
     "obstacles[0].end"),
])
def test_bad_scene_entries_are_refused_with_their_key(entry, key):
    with pytest.raises(ConfigError) as info:
        scene_from_mapping({"obstacles": [entry]}, 0.5, "industry")
    assert info.value.key == key


def test_shipped_scenes_load(tmp_path):
    for path in sorted(__import__("pathlib").Path("config/scenes").glob("*.yaml")):
        scene = load_scene(path, 0.5, "industry")
        assert len(scene) >= 1
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles: [1, 2")
    with pytest.raises(ConfigError, match="bad.yaml"):
        load_scene(bad, 0.5, "industry")
    assert len(Scene()) == 0


def test_segment_gap_is_the_distance_between_two_segments():
    """The power line's exact distance against densely sampled points of both segments."""
    rng = np.random.default_rng(5)
    start = rng.normal(size=(60, 3)) * 5.0
    end = start + rng.normal(size=(60, 3)) * 5.0
    other = np.array([1.0, 2.0, 3.0]), np.array([4.0, -3.0, 8.0])
    s = np.linspace(0.0, 1.0, 401)
    points = start[:, None, :] + s[None, :, None] * (end - start)[:, None, :]
    line = other[0] + s[:, None] * (other[1] - other[0])
    sampled = np.linalg.norm(points[:, :, None, :] - line[None, None], axis=-1).min(axis=(1, 2))
    gap = segment_gap(start, end, *other)
    assert (gap <= sampled + 1e-9).all()
    np.testing.assert_allclose(gap, sampled, atol=2e-3 * 10.0)
    # parallel segments: the gap across, or to the nearer end when they do not overlap
    parallel = segment_gap(np.zeros((2, 3)), np.array([[1.0, 0, 0], [10.0, 0, 0]]),
                           np.array([2.0, 1.0, 0.0]), np.array([5.0, 1.0, 0.0]))
    np.testing.assert_allclose(parallel, [np.sqrt(2.0), 1.0])


def _sampled_minimum(box: Obstacle, start: np.ndarray, step: np.ndarray) -> np.ndarray:
    """The smallest signed distance to ``box`` sampled along each segment ``start + s step``:
    2 001 samples, then 2 001 more between the neighbours of the smallest (the signed distance to
    a convex body is convex along a line, so its minimum lies there)."""
    s = np.linspace(0.0, 1.0, 2001)
    coarse = signed_distance(box, start[:, None, :] + s[None, :, None] * step[:, None, :])
    centre = s[coarse.argmin(axis=1)]
    fine = np.clip(centre[:, None] + np.linspace(-1e-3, 1e-3, 2001)[None, :], 0.0, 1.0)
    points = start[:, None, :] + fine[:, :, None] * step[:, None, :]
    return signed_distance(box, points).min(axis=1)


def test_box_distance_is_the_smallest_signed_distance_along_the_segment():
    """Tilted boxes against densely sampled segments: outside, crossing a face, from inside,
    running parallel to a face; and the box's lower bound (its frame's bounding-box gap) never
    above the surface distance of a capsule outside the box."""
    rng = np.random.default_rng(8)
    worst = 0.0
    for trial in range(30):
        half = rng.uniform(0.3, 6.0, 3)
        box = Obstacle("box", "box", 0.5, position=rng.uniform(-3, 3, 3),
                       rotation=rpy_to_matrix(rng.uniform(-3, 3, 3)), size=2.0 * half)
        start = rng.uniform(-12, 12, (40, 3))
        step = rng.uniform(-14, 14, (40, 3))
        if trial % 3 == 0:                   # parallel to one of the box's faces
            step -= np.outer(step @ box.rotation[:, 0], box.rotation[:, 0])
        end = start + step
        sampled = _sampled_minimum(box, start, step)
        exact = segment_distance(box, start, end)
        assert (exact <= sampled + 1e-9).all()
        worst = max(worst, float((sampled - exact).max()))
        bounds = CollisionModel(BOOM, Scene((box,)), CONFIG.collision).lower_bounds(start, end)
        assert (bounds[:, 0] <= np.maximum(exact, 0.0) - R + 1e-9).all()   # depth: not bounded
    assert worst < 1e-4          # the fine samples lie 42 um apart at most
    inside = segment_distance(Obstacle("b", "box", 0.5, size=np.array([4.0, 2.0, 6.0])),
                              np.array([[-5.0, 0.5, 0.0]]), np.array([[5.0, 0.5, 0.0]]))
    assert inside[0] == pytest.approx(-0.5)      # through the box, 0.5 m below its y face


def test_paths_refused_on_the_coarse_pass_match_verify_legs():
    """The batch screen of the staged and hub paths refuses exactly the paths whose own check
    refuses them on numpy evidence, also when every path is refused by a crossing."""
    config = load_config("config/boom_46m.yaml")
    scene = load_scene("config/scenes/power_line.yaml", 0.5, "industry")
    model = CollisionModel(config.boom, scene, config.collision)
    rng = np.random.default_rng(11)
    low, high = config.boom.joint_min, config.boom.joint_max
    starts = low + rng.random((60, 6)) * (high - low)
    paths = [np.clip(np.vstack((q, q + np.deg2rad(rng.normal(0.0, 4.0, 6)))), low, high)
             for q in starts]
    refused = model.coarsely_refused(paths, 0.05)
    assert 0 < refused.sum() < len(paths)
    for path, verdict in zip(paths, refused):
        if verdict:
            assert not model.verify_legs(path, 0.05).collision_free
        else:                # every coarse sample of what it lets through is clear in numpy
            coarse = check_samples(config.boom, path[0], path[1], 0.05 * COARSE_STEP_FACTOR)
            assert not model.self_collisions(coarse).any()
            assert (model.obstacle_distances(coarse, horizon=0.0) >= model.clearances).all()
    # Legs are screened once and their verdicts kept: legs sharing an end with ones seen
    # before, and paths seen before in another batch, get the verdicts a fresh model gives.
    fans = [np.vstack((p[0], q[1])) for p, q in zip(paths, paths[1:])] + paths[::-3]
    alone = [CollisionModel(config.boom, scene, config.collision).coarsely_refused([p], 0.05)[0]
             for p in fans]
    assert [model.coarsely_refused([p], 0.05)[0] for p in fans[:5]] == alone[:5]
    assert model.coarsely_refused(fans, 0.05).tolist() == alone
    crossed = starts[model.self_collisions(starts)][:3]
    assert len(crossed) == 3
    crossing = [np.vstack((q, q)) for q in crossed]         # nothing left for the distances
    assert model.coarsely_refused(crossing, 0.05).tolist() == [True] * 3


def test_pinned_legs_give_the_verdicts_of_a_full_check():
    """Legs kept as verified (``pin``) are not checked again, and a later path through them gets
    the verdict, smallest clearance and violation index that checking every leg gives, also
    after :meth:`forget`."""
    config = load_config("config/boom_46m.yaml")
    line = load_scene("config/scenes/power_line.yaml", 0.5, "industry")
    raised = np.deg2rad([[0, 70, 180, 180, 180, 180], [10, 70, 170, 180, 180, 180],
                         [20, 65, 160, 175, 180, 180]])
    free = np.deg2rad([[-30, 0, 30, 0, 0, 0], [0, 0, 30, 0, 0, 0]])
    for scene, out, ends in (
            (line, raised, ([20, 60, 165, 175, 180, 180],       # clear
                            [20, 65, 160, 175, 30, 180])),      # the line's clearance
            (Scene(), free, ([180, 0, 30, 90, 0, 0],)),         # arm 3 through arm 1
    ):
        fresh = CollisionModel(config.boom, scene, config.collision)
        pinned = CollisionModel(config.boom, scene, config.collision)
        assert pinned.verify_legs(out, 0.05, pin=True).collision_free
        pinned.forget()
        for last in ends:
            path = np.vstack((out, np.deg2rad(last)))
            expected, got = fresh.verify_legs(path, 0.05), pinned.verify_legs(path, 0.05)
            assert got.collision_free == expected.collision_free
            assert got.first_violation == expected.first_violation
            assert got.reason == expected.reason
            if expected.min_clearance is not None:
                assert got.min_clearance == pytest.approx(expected.min_clearance)


def test_a_power_lines_bound_is_below_its_distance_which_is_exact_within_the_horizon(
        rng=np.random.default_rng(11)):
    """A conductor's lower bound is the arm midpoint's distance less half the arm (never above
    the exact distance); the distances within a clearance and the horizon are the exact ones
    (the objective and the screen see what they saw when every arm's distance to the line was
    exact), those beyond stay beyond."""
    scene = load_scene("bench/scenes/line_220kv.yaml", CONFIG.collision.default_clearance,
                       CONFIG.collision.power_line_rule)
    model = CollisionModel(BOOM, scene, CONFIG.collision)
    line = next(k for k, o in enumerate(scene.obstacles) if o.kind == "power_line")
    q = rng.uniform(BOOM.joint_min, BOOM.joint_max, (4000, BOOM.n_joints))
    points = joint_points(BOOM, q)
    start, end = points[:, :-1].reshape(-1, 3), points[:, 1:].reshape(-1, 3)
    exact = segment_distance(scene.obstacles[line], start, end) - R
    bound = model.lower_bounds(start, end)[:, line]
    assert (bound <= exact + 1e-12).all() and (bound < exact - 1.0).any()
    nearest = exact.reshape(len(q), -1).min(axis=1)
    for horizon in (0.0, CONFIG.collision.influence_distance):
        limit = model.clearances[line] + horizon
        measured = model.obstacle_distances(q, horizon=horizon)[:, line]
        inside = nearest < limit
        assert 0 < inside.sum() < len(q)
        np.testing.assert_array_equal(measured[inside], nearest[inside])
        assert (measured[~inside] >= limit).all()


@pytest.mark.parametrize("scene_file", ["bench/scenes/boxes_gap.yaml",
                                        "bench/scenes/tank_pair.yaml"])
def test_box_distances_are_exact_within_the_horizon_and_beyond_it_when_not(
        scene_file, rng=np.random.default_rng(12)):
    """Boxes alone (blocks, cab, outriggers) and boxes beside spheres: whether or not the
    enclosing spheres take part in the bounds, every distance within a clearance and the horizon
    is the exact one, and those beyond stay beyond; the public lower bound stays below."""
    scene = load_scene(scene_file, CONFIG.collision.default_clearance,
                       CONFIG.collision.power_line_rule)
    model = CollisionModel(BOOM, scene, CONFIG.collision)
    q = rng.uniform(BOOM.joint_min, BOOM.joint_max, (3000, BOOM.n_joints))
    points = joint_points(BOOM, q)
    start, end = points[:, :-1].reshape(-1, 3), points[:, 1:].reshape(-1, 3)
    exact = np.stack([segment_distance(o, start, end) - R for o in scene.obstacles], axis=1)
    boxes = [k for k, o in enumerate(scene.obstacles) if o.kind == "box"]
    assert (model.lower_bounds(start, end)[:, boxes] <= np.maximum(exact[:, boxes], -R)
            + 1e-9).all()
    nearest = exact.reshape(len(q), BOOM.n_arms, -1).min(axis=1)
    for horizon in (0.0, CONFIG.collision.influence_distance):
        limit = model.clearances + horizon
        measured = model.obstacle_distances(q, horizon=horizon)[:, boxes]
        inside = nearest[:, boxes] < limit[boxes]
        assert 0 < inside.sum() < inside.size
        np.testing.assert_allclose(measured[inside], nearest[:, boxes][inside], rtol=0, atol=1e-9)
        assert (measured[~inside] >= np.broadcast_to(limit[boxes], inside.shape)[~inside]).all()


def test_arm_rotations_are_proper_and_point_local_z_along_each_arm():
    """The FCL capsule of an arm lies along its frame's z axis: every rotation is orthonormal
    with determinant +1 and its third column the arm's direction, for arms in every direction,
    straight up and straight down among them (where the side axis falls back to y)."""
    rng = np.random.default_rng(11)
    start = rng.normal(size=(60, 3)) * 10.0
    end = start + rng.normal(size=(60, 3)) * 5.0
    end[0] = start[0] + (0.0, 0.0, 8.0)
    end[1] = start[1] - (0.0, 0.0, 2.0)
    rotation = _arm_rotations(start, end)
    axis = (end - start) / np.linalg.norm(end - start, axis=1, keepdims=True)
    assert np.allclose(rotation.transpose(0, 2, 1) @ rotation, np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(rotation), 1.0)
    assert np.allclose(rotation[:, :, 2], axis)
    assert np.allclose(rotation[:2, :, 1], (0.0, 1.0, 0.0))
    assert np.allclose(rotation[2:, 2, 1], 0.0)              # the side axis stays horizontal


def test_unit_fractions_are_linspace_bit_for_bit():
    """The path checks' sample fractions replace ``np.linspace(0, 1, n)`` for speed; a leg's
    verdict must not change, so they must be the same numbers exactly."""
    for count in range(2, 3000):
        assert np.array_equal(unit_fractions(count), np.linspace(0.0, 1.0, count))
