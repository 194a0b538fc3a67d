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

"""Tip jog core: commanded outlet velocity kept where nothing binds, stops before every clearance
(checked with python-fcl independently of the jog's own distances), at joint limits and on a
stale or zero command within the acceleration limits, flow limits that keep the direction, and
refused bad input."""

import math

import fcl
import numpy as np
import pytest

from boom_planner.collision import CollisionModel
from boom_planner.config import config_from_params, load_config
from boom_planner.jog import JogController
from boom_planner.jog_command import jog_command
from boom_planner.jog_settings import JOG_PARAMETERS, JogSettings, jog_settings_from_params
from boom_planner.kinematics import centre_of_gravity_radius, joint_points, outlet
from boom_planner.scene import Scene, load_scene, scene_from_mapping
from boom_planner.schema import ConfigError

CONFIG = load_config("config/boom_46m.yaml")
BOOM = CONFIG.boom
FREE = CollisionModel(BOOM, Scene(), CONFIG.collision)
#: A wall in front, a conductor over the boom and the ground (beside the repo's scenes).
OWN_SCENE = {"obstacles": [
    {"name": "wall", "type": "box", "size": [1.0, 30.0, 16.0], "position": [32.0, 0.0, 4.2],
     "clearance": 1.0},
    {"name": "line_overhead", "type": "power_line", "start": [-40.0, 6.0, 26.0],
     "end": [40.0, 6.0, 26.0], "voltage_kv": 20.0},
    {"name": "ground", "type": "ground", "z": -3.8},
]}


def pose(elevations_deg, slew_deg=0.0):
    """Joint vector with the given absolute arm elevations (deg) and slew (deg)."""
    phi = np.deg2rad(elevations_deg)
    return np.concatenate(([math.radians(slew_deg), phi[0]], np.pi + np.diff(phi)))


def scene(name):
    if name == "own":
        return scene_from_mapping(OWN_SCENE, CONFIG.collision.default_clearance,
                                  CONFIG.collision.power_line_rule)
    return load_scene(f"config/scenes/{name}.yaml", CONFIG.collision.default_clearance,
                      CONFIG.collision.power_line_rule)


def run(controller, q, command, dt, seconds, qd=None, now=None, until_rest=False):
    """Integrate the jog: the states (including the start) and the steps; ``until_rest``: end
    once the boom has been halted at rest for five steps."""
    qd = np.zeros_like(q) if qd is None else qd
    states, steps = [(q, qd)], []
    for _ in range(int(round(seconds / dt))):
        step = controller.step(q, qd, command, dt, now)
        q, qd = step.q, step.qd
        states.append((q, qd))
        steps.append(step)
        if until_rest and len(steps) > 5 and all(s.halted and not s.qd.any() for s in steps[-5:]):
            break
    return np.array([s[0] for s in states]), np.array([s[1] for s in states]), steps


def fcl_slack(obstacles, qs):
    """Distance beyond each clearance, boom arms (FCL capsules) to obstacles (FCL shapes), for
    every configuration ``qs (K, n)``, built here from the scene data alone: ``(K, n_obs)``."""
    shapes = []
    for o in obstacles:
        if o.kind == "box":
            shape = fcl.CollisionObject(fcl.Box(*o.size), fcl.Transform(o.rotation, o.position))
        elif o.kind == "sphere":
            shape = fcl.CollisionObject(fcl.Sphere(o.radius), fcl.Transform(o.position))
        elif o.kind == "power_line":
            axis = o.end - o.start
            shape = fcl.CollisionObject(fcl.Capsule(o.radius, float(np.linalg.norm(axis))),
                                        fcl.Transform(_along_z(axis), (o.start + o.end) / 2.0))
        else:
            assert o.kind == "ground"
            shape = fcl.CollisionObject(fcl.Box(2000.0, 2000.0, 2000.0),
                                        fcl.Transform(np.array([0.0, 0.0, o.z - 1000.0])))
        shapes.append((shape, o.clearance))
    request = fcl.DistanceRequest()
    slack = np.empty((len(qs), len(shapes)))
    for i, q in enumerate(qs):
        points = joint_points(BOOM, q)
        arms = [fcl.CollisionObject(fcl.Capsule(BOOM.link_radius, float(length)),
                                    fcl.Transform(_along_z(b - a), (a + b) / 2.0))
                for a, b, length in zip(points[:-1], points[1:], BOOM.arm_lengths)]
        for k, (shape, clearance) in enumerate(shapes):
            slack[i, k] = min(fcl.distance(arm, shape, request, fcl.DistanceResult())
                              for arm in arms) - clearance
    return slack


def _along_z(axis):
    """A rotation whose z axis is ``axis``."""
    z = axis / np.linalg.norm(axis)
    x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross([1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack((x, np.cross(z, x), z))


def outlet_velocity(qs, dt):
    tips = outlet(BOOM, qs)
    return (tips[1:] - tips[:-1]) / dt


def angle_deg(a, b):
    cosine = a @ b / (np.linalg.norm(a) * np.linalg.norm(b))
    return math.degrees(math.acos(min(1.0, max(-1.0, cosine))))


# ---- unconstrained jog --------------------------------------------------------------------
@pytest.mark.parametrize("velocity, start, dt", [
    ((0.25, 0.0, 0.0), [45, 30, 10, -10, -30], 0.02),           # commands at 50 Hz ...
    ((0.0, 0.0, 0.25), [60, 20, -10, -30, -60], 0.05),
    ((-0.15, 0.15, -0.1), [60, 20, -10, -30, -60], 0.05),
    ((0.1, -0.2, 0.1), [70, 40, 10, -30, -70], 0.1),            # ... and at 10 Hz
])
def test_free_jog_in_boom_base_gives_the_commanded_outlet_velocity(velocity, start, dt):
    controller = JogController(CONFIG, FREE)
    qs, _, steps = run(controller, pose(start, 20.0), jog_command("boom_base", velocity), dt, 6.0)
    cruise = slice(int(3.0 / dt), None)        # after the acceleration ramp
    assert all(s.scale == 1.0 and s.reason == "" for s in steps[cruise])
    commanded = np.array(velocity)
    for v in outlet_velocity(qs, dt)[cruise]:
        assert np.linalg.norm(v) == pytest.approx(np.linalg.norm(commanded), rel=0.05)
        assert angle_deg(v, commanded) < 3.0


@pytest.mark.parametrize("radial, vertical, slew", [
    (0.2, 0.0, 0.0), (0.0, -0.2, 0.0), (0.0, 0.0, 0.01), (-0.15, 0.1, -0.008),
])
def test_free_jog_in_boom_cylindrical_gives_radial_vertical_and_slew_rates(radial, vertical,
                                                                           slew):
    controller = JogController(CONFIG, FREE)
    dt = 0.05
    command = jog_command("boom_cylindrical", (radial, 0.0, vertical), (0.0, 0.0, slew))
    qs, _, steps = run(controller, pose([60, 20, -10, -30, -60], -30.0), command, dt, 6.0)
    cruise = range(int(3.0 / dt), len(steps))
    assert all(steps[k].scale == 1.0 for k in cruise)
    velocities = outlet_velocity(qs, dt)
    for k in cruise:
        tip = outlet(BOOM, (qs[k] + qs[k + 1]) / 2.0)
        radius = math.hypot(tip[0], tip[1])
        out = np.array([tip[0], tip[1], 0.0]) / radius
        side = np.array([-tip[1], tip[0], 0.0]) / radius
        commanded = radial * out + vertical * np.array([0.0, 0.0, 1.0]) + slew * radius * side
        assert np.linalg.norm(velocities[k]) == pytest.approx(np.linalg.norm(commanded), rel=0.05)
        assert angle_deg(velocities[k], commanded) < 3.0
    slew_rate = (qs[-1, 0] - qs[int(3.0 / dt), 0]) / (len(qs) - 1 - int(3.0 / dt)) / dt
    assert slew_rate == pytest.approx(slew, abs=1e-4)


def test_all_five_arms_share_the_motion_and_the_null_space_leaves_the_outlet_alone():
    dt = 0.05
    command = jog_command("boom_base", (0.2, 0.0, 0.1))
    start = pose([60, 20, -10, -30, -60])
    with_pull = run(JogController(CONFIG, FREE), start, command, dt, 5.0)
    without = run(JogController(CONFIG, FREE, JogSettings(nullspace_gain=0.0)), start, command,
                  dt, 5.0)
    assert (np.abs(with_pull[1][-1][1:]) > 1e-4).all()         # every arm joint moves
    assert np.allclose(outlet(BOOM, with_pull[0]), outlet(BOOM, without[0]), atol=0.01)

    def objective(q):        # Eq. 11 tilt with the profile's alpha and the joint-range cost
        middle, half = (BOOM.joint_min + BOOM.joint_max) / 2, (BOOM.joint_max - BOOM.joint_min) / 2
        return (CONFIG.weights.tilt * centre_of_gravity_radius(BOOM, q)
                + (((q - middle) / half) ** 2)[1:].mean())

    assert objective(with_pull[0][-1]) < objective(without[0][-1])


# ---- stopping before a clearance ------------------------------------------------------------
STOP_CASES = [
    ("building", [74, 54, 29, 22, -60], 0.0, "boom_base", (0.0, 0.0, -0.4), (0, 0, 0)),
    ("building", [83, 62, 50, -55, -88], 0.0, "boom_base", (0.4, 0.0, 0.0), (0, 0, 0)),
    ("building", [30, 10, 0, -10, -20], 90.0, "boom_cylindrical", (0, 0, 0), (0, 0, -0.03)),
    ("power_line", [58, 35, 29, 11, -25], 90.0, "boom_cylindrical", (0, 0, 0), (0, 0, -0.03)),
    ("power_line", [85, 80, 16, -68, -86], 0.0, "boom_base", (0.3, 0.0, 0.3), (0, 0, 0)),
    ("own", [75, 61, 33, -68, -80], 0.0, "boom_base", (0.4, 0.0, 0.0), (0, 0, 0)),
    ("own", [75, 61, 33, -68, -80], 0.0, "boom_base", (0.3, 0.3, 0.0), (0, 0, 0)),
    ("own", [74, 66, 18, -31, -90], 0.0, "boom_base", (0.0, 0.0, 0.4), (0, 0, 0)),
    ("own", [82, 56, 30, -67, -84], 0.0, "boom_base", (0.0, 0.0, -0.4), (0, 0, 0)),
]


@pytest.mark.parametrize("name, start, slew, frame, linear, angular", STOP_CASES)
def test_jog_at_an_obstacle_stops_outside_its_clearance(name, start, slew, frame, linear,
                                                        angular):
    obstacles = scene(name)
    collision = CollisionModel(BOOM, obstacles, CONFIG.collision)
    controller = JogController(CONFIG, collision)
    q0 = pose(start, slew)
    assert (fcl_slack(obstacles.obstacles, [q0]) > 0.5).all()
    qs, qds, steps = run(controller, q0, jog_command(frame, linear, angular), 0.1, 60.0,
                         until_rest=True)
    slack = fcl_slack(obstacles.obstacles, qs)
    assert slack.min() >= 0.0                                   # every sample keeps them all
    assert np.allclose(qds[-5:], 0.0) and steps[-1].halted       # it stopped ...
    assert slack[-1].min() < 0.15                               # ... close to the clearance
    k = int(np.argmin(slack[-1]))
    assert steps[-1].reason.startswith(f"clearance {obstacles.obstacles[k].name}")
    assert (collision.crossing_depth(qs) == 0.0).all()


def test_jog_into_its_own_arms_stops_before_they_cross():
    controller = JogController(CONFIG, FREE)
    start = pose([65, 53, -24, -142, -100])         # arms 4 and 5 folded back under arms 1-2
    assert FREE.crossing_depth(start[None])[0] == 0.0
    qs, qds, steps = run(controller, start, jog_command("boom_base", (-0.009, 0.0, 0.3)), 0.1,
                         40.0, until_rest=True)
    assert (FREE.crossing_depth(qs) == 0.0).all()
    assert steps[-1].halted and steps[-1].reason == "self collision" and not qds[-1].any()
    assert np.linalg.norm(outlet(BOOM, qs[-1]) - outlet(BOOM, start)) > 2.0     # it did move
    nudge = qs[-1] + 0.05 * (qs[-1] - qs[-20])           # on along the way it came: crossing
    assert FREE.crossing_depth(nudge[None])[0] > 0.0


def test_a_boom_started_inside_a_clearance_may_only_leave_it():
    obstacles = scene("building")
    controller = JogController(CONFIG, CollisionModel(BOOM, obstacles, CONFIG.collision))
    q0 = pose([74, 54, 29, 5, -80])                # the outlet 0.5 m inside the roof's 1 m
    before = fcl_slack(obstacles.obstacles, [q0])[0, 0]
    assert before < 0.0
    down = run(controller, q0, jog_command("boom_base", (0, 0, -0.3)), 0.1, 5.0)[0]
    assert fcl_slack(obstacles.obstacles, down)[:, 0].min() >= before - 1e-6
    up = run(controller, q0, jog_command("boom_base", (0, 0, 0.3)), 0.1, 5.0)[0]
    assert fcl_slack(obstacles.obstacles, up[-1:])[0, 0] > 0.0


def test_the_braking_tail_of_a_horizon_is_clear_too():
    obstacles = scene("building")
    controller = JogController(CONFIG, CollisionModel(BOOM, obstacles, CONFIG.collision))
    q, qd = pose([83, 62, 50, -55, -88]), np.zeros(6)
    command = jog_command("boom_base", (0.4, 0.0, 0.0))
    for _ in range(60):                    # stream horizons, each from the first step of the last
        horizon = controller.horizon(q, qd, command, 0.1, 3)
        trajectory = horizon.trajectory
        assert (trajectory.q[0] == q).all() and (trajectory.qd[0] == qd).all()
        assert trajectory.t[0] == 0.0 and (np.diff(trajectory.t) > 0.0).all()
        accel = np.minimum(CONFIG.trajectory.max_acceleration,
                           CONFIG.hydraulics.joint_acceleration_limits(trajectory.q[:-1]))
        assert (np.abs(np.diff(trajectory.qd, axis=0))
                <= accel * np.diff(trajectory.t)[:, None] * 1.01).all()
        assert np.allclose(trajectory.qd[-1], 0.0)
        assert (fcl_slack(obstacles.obstacles, trajectory.q) >= 0.0).all()
        q, qd = horizon.steps[0].q, horizon.steps[0].qd


# ---- joint limits -----------------------------------------------------------------------------
def test_slewing_into_the_slew_limit_stops_at_it():
    controller = JogController(CONFIG, FREE)
    command = jog_command("boom_cylindrical", (0, 0, 0), (0, 0, 0.2))
    qs, qds, steps = run(controller, pose([30, 20, 10, 5, 0], 255.0), command, 0.1, 20.0)
    assert qs[:, 0].max() <= BOOM.joint_max[0]          # exactly: positions never pass it
    assert qs[-1, 0] == pytest.approx(BOOM.joint_max[0], abs=math.radians(0.5))
    assert np.allclose(qds[-3:], 0.0) and steps[-1].reason == "joint limit slew_joint"


@pytest.mark.parametrize("frame, linear", [
    ("boom_cylindrical", (0.5, 0.0, 0.0)),        # stretching out: arms 2 and 3 end at 180 deg
    ("boom_cylindrical", (0.0, 0.0, -0.5)),       # lowering until arm 1 lies flat
])
def test_jogging_into_the_limits_slows_to_rest_in_the_commanded_direction(frame, linear):
    controller = JogController(CONFIG, FREE)
    dt = 0.1
    command = jog_command(frame, linear)
    qs, qds, steps = run(controller, pose([30, 20, 10, 5, 0]), command, dt, 60.0)
    assert (qs >= BOOM.joint_min).all() and (qs <= BOOM.joint_max).all()
    assert steps[-1].reason.startswith(("joint limit", "singularity"))
    assert steps[-1].scale < 0.01 and np.abs(qds[-1]).max() < math.radians(0.05)
    commanded = np.array(linear)            # slew 0: radial is +x
    for k, v in enumerate(outlet_velocity(qs, dt)):
        if np.linalg.norm(v) > 0.02 and k > 10:
            assert angle_deg(v, commanded) < 3.0


def test_a_joint_near_its_limit_hands_its_share_to_the_others():
    dt = 0.1
    commanded = np.array([0.0, 0.0, -0.3])
    start = pose([2, 0, -10, -30, -60])                   # arm 1 2 deg above its lower limit
    results = []
    for zone in (10.0, 0.1):
        controller = JogController(CONFIG, FREE, JogSettings(limit_slowdown_deg=zone))
        qs, qds, _ = run(controller, start, jog_command("boom_base", commanded), dt, 4.0)
        results.append((qds[-1], outlet_velocity(qs, dt)[-1]))
    (guarded, v_guarded), (plain, v_plain) = results
    assert plain[1] < 0.0 and abs(guarded[1]) < 0.2 * abs(plain[1])
    for v in (v_guarded, v_plain):
        assert angle_deg(v, commanded) < 3.0 and np.linalg.norm(v) == pytest.approx(0.3, rel=0.05)


def test_from_the_folded_transport_pose_only_what_the_folded_arms_allow_moves():
    obstacles = scene("building")                   # the stack rests above the cab
    collision = CollisionModel(BOOM, obstacles, CONFIG.collision)
    controller = JogController(CONFIG, collision)
    folded = BOOM.transport_pose.copy()             # every arm joint at its lower limit
    qs, _, steps = run(controller, folded, jog_command("boom_base", (0.3, 0.0, 0.0)), 0.1, 2.0)
    assert (qs == folded).all() and steps[-1].halted
    assert steps[-1].reason.startswith("joint limit")   # straight out needs folding further
    qs, _, steps = run(controller, folded, jog_command("boom_base", (0.0, 0.0, 0.3)), 0.1, 20.0)
    assert outlet(BOOM, qs[-1])[2] > 2.0                # the arms that can unfold lift it
    assert (qs >= BOOM.joint_min).all() and (collision.crossing_depth(qs) == 0.0).all()
    assert (fcl_slack(obstacles.obstacles, qs) >= 0.0).all()


# ---- stale and zero commands ------------------------------------------------------------------
def cruising(controller, command, dt=0.05, seconds=4.0):
    qs, qds, _ = run(controller, pose([60, 20, -10, -30, -60]), command, dt, seconds)
    return qs[-1], qds[-1]


@pytest.mark.parametrize("cut", ["none", "stale", "zero"])
def test_a_cut_stream_stops_within_the_braking_distance_of_the_acceleration_limits(cut):
    controller = JogController(CONFIG, FREE)
    dt = 0.05
    command = jog_command("boom_base", (0.3, 0.0, 0.2), stamp=0.0)
    q, qd = cruising(controller, command, dt)
    assert np.abs(qd).max() > 0.0
    after = {"none": (None, None), "stale": (command, 0.31),
             "zero": (jog_command("boom_base", (0, 0, 0)), None)}[cut]
    qs, qds, steps = run(controller, q, after[0], dt, 6.0, qd=qd, now=after[1])
    assert steps[0].reason == {"none": "no command", "stale": "stale command",
                               "zero": "zero command"}[cut]
    accel = np.minimum(CONFIG.trajectory.max_acceleration,
                       CONFIG.hydraulics.joint_acceleration_limits(qs))
    assert (np.abs(np.diff(qds, axis=0)) <= accel[:-1] * dt * (1 + 1e-9)).all()
    at_rest = int(np.argmax(np.all(qds == 0.0, axis=1)))
    assert at_rest > 0
    # Braking all joints together from qd takes T = max |qd_i| / a_i; each joint travels
    # |qd_i| T / 2, the least the slowest-braking joint allows, and stops within T + dt (the
    # last period ends at rest, so it adds at most half a period at the last speed).
    braking = float(np.max(np.abs(qd) / accel.min(axis=0)))
    assert at_rest * dt <= braking + dt
    assert (np.abs(qs[-1] - q) <= np.abs(qd) * (braking + dt) / 2.0).all()
    planned = controller.stopping(q, qd)
    assert np.allclose(planned.q[-1], qs[-1], atol=math.radians(0.05))


def test_a_fresh_command_moves_and_a_stale_one_does_not():
    controller = JogController(CONFIG, FREE)
    command = jog_command("boom_base", (0.2, 0.0, 0.0), stamp=10.0)
    q = pose([60, 20, -10, -30, -60])
    assert controller.step(q, np.zeros(6), command, 0.05, now=10.29).scale > 0.0
    stale = controller.step(q, np.zeros(6), command, 0.05, now=10.31)
    assert stale.halted and stale.reason == "stale command" and (stale.q == q).all()


def test_stopping_trajectory_ends_at_rest_on_the_braking_line():
    controller = JogController(CONFIG, FREE)
    q, qd = pose([60, 20, -10, -30, -60]), np.deg2rad([1.0, -0.5, 1.0, 2.0, 2.0, 3.0])
    stop = controller.stopping(q, qd)
    assert np.allclose(stop.qd[-1], 0.0) and np.allclose(stop.q[0], q)
    direction = qd / np.linalg.norm(qd)
    offsets = stop.q - q
    assert np.allclose(offsets - np.outer(offsets @ direction, direction), 0.0, atol=1e-12)
    limits = np.minimum(CONFIG.trajectory.max_acceleration,
                        CONFIG.hydraulics.joint_acceleration_limits(stop.q))
    assert (np.abs(stop.qdd) <= limits * (1 + 1e-9)).all()
    rest = controller.stopping(q, np.zeros(6))
    assert len(rest.t) == 1 and (rest.q[0] == q).all()


# ---- hydraulic limits keep the direction ----------------------------------------------------
def test_the_pump_flow_scales_all_joints_and_the_outlet_keeps_its_direction():
    params = dict(CONFIG.params)
    params["hydraulics.pump_flow_l_min"] = 8.0
    weak = config_from_params(params)
    controller = JogController(weak, CollisionModel(weak.boom, Scene(), weak.collision))
    dt = 0.05
    commanded = np.array([0.3, 0.0, 0.3])
    qs, qds, steps = run(controller, pose([60, 20, -10, -30, -60]),
                         jog_command("boom_base", commanded), dt, 10.0)
    cruise = range(int(4.0 / dt), len(steps))
    assert all(steps[k].reason == "pump flow" and steps[k].scale < 0.8 for k in cruise)
    velocities = outlet_velocity(qs, dt)
    for k in cruise:
        assert angle_deg(velocities[k], commanded) < 3.0
        rods = weak.hydraulics.length_derivative(qs[k + 1, 1:]) * qds[k + 1, 1:]
        flow = np.abs(weak.hydraulics.rod_speed_to_flow(rods)).sum()
        assert flow <= 8.0 * 1.02


def test_a_fast_command_is_capped_at_the_outlet_speed_limit():
    controller = JogController(CONFIG, FREE, JogSettings(max_outlet_speed=0.2))
    dt = 0.05
    qs, _, steps = run(controller, pose([60, 20, -10, -30, -60]),
                       jog_command("boom_base", (0.0, 0.0, 2.0)), dt, 6.0)
    assert steps[-1].reason == "outlet speed limit" and steps[-1].scale == pytest.approx(0.1)
    v = outlet_velocity(qs, dt)[-1]
    assert np.linalg.norm(v) == pytest.approx(0.2, rel=0.05) and angle_deg(v, [0, 0, 1]) < 3.0


# ---- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize("frame, linear, angular, words", [
    ("map", (0.1, 0, 0), (0, 0, 0), "frame 'map'"),
    ("", (0.1, 0, 0), (0, 0, 0), "no frame_id"),
    ("boom_base", (math.nan, 0, 0), (0, 0, 0), "linear.x is nan"),
    ("boom_base", (0, 0, 0), (0, 0, math.inf), "angular.z is inf"),
    ("boom_base", (0.1, 0, 0), (0, 0, 0.1), "angular velocity in boom_base"),
    ("boom_cylindrical", (0.1, 0.2, 0), (0, 0, 0), "linear.y"),
    ("boom_cylindrical", (0.1, 0, 0), (0.3, 0, 0), "angular.x"),
    ("boom_base", (0.1, 0), (0, 0, 0), "linear needs 3 values"),
])
def test_bad_commands_are_refused_with_the_reason(frame, linear, angular, words):
    with pytest.raises(ValueError, match="jog refused") as raised:
        jog_command(frame, linear, angular)
    assert words in str(raised.value)


def test_bad_states_are_refused_and_nothing_moves():
    controller = JogController(CONFIG, FREE)
    command = jog_command("boom_base", (0.1, 0, 0))
    q = pose([60, 20, -10, -30, -60])
    for bad_q, bad_qd, dt in ((q[:5], np.zeros(6), 0.05), (q, np.full(6, np.nan), 0.05),
                              (q, np.zeros(6), 0.0), (q, np.zeros(6), math.nan)):
        with pytest.raises(ValueError, match="jog"):
            controller.step(bad_q, bad_qd, command, dt)
    with pytest.raises(ValueError, match="at least one step"):
        controller.horizon(q, np.zeros(6), command, 0.05, 0)


def test_jog_settings_from_parameters_and_their_refusals():
    assert jog_settings_from_params({}) == JogSettings()
    assert [p.name for p in JOG_PARAMETERS] == [f"jog.{f}" for f in
                                                JogSettings.__dataclass_fields__]
    settings = jog_settings_from_params({"jog.timeout": 0.5, "boom.x": 1,
                                         "jog.max_check_samples": 20})
    assert settings.timeout == 0.5 and settings.max_check_samples == 20
    for params, key in (({"jog.timeout": -1.0}, "jog.timeout"),
                        ({"jog.timeout": "fast"}, "jog.timeout"),
                        ({"jog.damping": math.nan}, "jog.damping"),
                        ({"jog.max_check_samples": 2.5}, "jog.max_check_samples"),
                        ({"jog.speed": 1.0}, "jog.speed"),
                        ({"jog.singular_value_stop": 5.0}, "jog.singular_value_stop"),
                        ({"jog.stop_margin": 0.5, "jog.slowdown_distance": 0.4},
                         "jog.stop_margin")):
        with pytest.raises(ConfigError) as raised:
            jog_settings_from_params(params)
        assert raised.value.key == key and isinstance(raised.value, ValueError)
