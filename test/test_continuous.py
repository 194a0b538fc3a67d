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

"""Continuous remote control with the real nodes (issue 15): re-targeting while the boom moves,
the single-lever tip jog, execution feedback.

``planner_node`` and ``boom_sim_node`` (cylinder mode, ``time_scale`` 4, starting from a deployed
pose) run as processes on the session's ROS domain; :class:`ros_probe.Probe` is the remote.
"""

from __future__ import annotations

import math
import subprocess
import time

import fcl
import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from std_msgs.msg import Empty
from visualization_msgs.msg import Marker, MarkerArray

from boom_planner.kinematics import joint_points, outlet
from boom_planner.nodes.planner_node import JOG_STEPS
from boom_planner.trajectory import joint_levers
from ros_probe import (CONFIG, Spinner, at_rest, jog_for, jog_interruptions, log_lines, positions,
                       reference, seconds, start, terminate, values, wait_for)

pytestmark = pytest.mark.ros

TIME_SCALE = 4.0
POSE_DEG = [0.0, 65.0, 140.0, 160.0, 160.0, 165.0]     # deployed, every arm joint off its limits
POSE = np.deg2rad(POSE_DEG)
MAX_ACC = CONFIG.trajectory.max_acceleration
PERIOD = CONFIG.trajectory.sample_period


@pytest.fixture(scope="module")
def probe():
    spinner = Spinner()
    yield spinner.probe
    spinner.close()


def start_sim(name: str = "continuous_sim") -> subprocess.Popen:
    """The module's sim: cylinder mode, TIME_SCALE, from POSE at rest."""
    return start("boom_sim_node", "--ros-args", "-p", f"time_scale:={TIME_SCALE}",
                 "-p", f"initial_pose_deg:={POSE_DEG}", name=name)


@pytest.fixture(scope="module")
def stack(probe):
    procs = [start("planner_node", name="continuous_planner"), start_sim()]
    try:
        probe.ready()
        wait_for(lambda: probe.count("/boom/outlet"), 10, "the sim's outlet")
        yield procs
    finally:
        assert terminate(*procs) == [0, 0]


def restart_sim_at_pose(probe, stack, name: str) -> None:
    """A new sim (``stack[1]``) with the boom at rest at POSE, heard by the planner: the new
    sim's joint states have reached the probe for longer than the planner's state age limit
    (0.5 s) and its timer period, and the planner's state still says OK (not hearing them, it
    would say it waits for fresh joint states).  The old sim is stopped at rest, so the
    planner's last commands have ended."""
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    assert terminate(stack[1]) == [0]
    states = probe.count("/joint_states")
    stack[1] = start_sim(name)

    def heard() -> bool:
        new = probe.since("/joint_states", states)
        return len(new) > 1 and new[-1][0] - new[0][0] >= 0.8 and \
            probe.last("/boom/planner_state").level == DiagnosticStatus.OK
    wait_for(heard, 30, "the planner hearing the restarted sim")
    wait_for(lambda: at_rest(probe), 10, "the restarted sim at rest")


#: Jog streams a velocity test streams at most, for one the planner did not interrupt.
JOG_ATTEMPTS = 3


def seconds_of(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def outlet_velocity(probe, t0: float, t1: float) -> np.ndarray:
    """The sim's outlet velocity (m per simulated second) between wall times t0 and t1: the
    median of its velocity over 0.1 s steps (a late command on a loaded machine dips it once)."""
    samples = [m for t, m in probe.since("/boom/outlet") if t0 <= t <= t1]
    t = np.array([seconds_of(m) for m in samples]) * TIME_SCALE
    p = np.array([[m.point.x, m.point.y, m.point.z] for m in samples])
    step = 5
    return np.median((p[step:] - p[:-step]) / (t[step:] - t[:-step])[:, None], axis=0)


# Speeds the pump delivers at these poses (a faster command is scaled down by the pump's flow,
# which the jog reports; the unconstrained case is what is asserted here).  From the deployed
# POSE_DEG with every arm joint off its limits: elsewhere a joint limit or the pump can rightly
# take part of the command.
@pytest.mark.parametrize("frame, linear, angular, expected", [
    ("boom_base", (0.1, 0.1, 0.0), (0.0, 0.0, 0.0), None),
    ("boom_cylindrical", (0.0, 0.0, 0.15), (0.0, 0.0, 0.0), (0.0, 0.0, 0.15)),
])
def test_jog_moves_the_outlet_as_commanded_and_stops_when_the_stream_ends(
        probe, stack, frame, linear, angular, expected):
    # At speed: the last 3 s of a 6 s stream, from POSE at rest.  A stall of the command stream
    # longer than the jog timeout (a loaded 2-core machine) rightly brakes the boom and ramps it
    # up again; the median of 0.1 s steps looks past such a dip.  A stream the planner
    # interrupted (it logs "jog stopped" or "jog ended" while it ran: joint states or commands
    # late, as CI runs saw while rclpy's MultiThreadedExecutor starved the nodes) is streamed
    # again from POSE, with a new sim, up to JOG_ATTEMPTS times.
    for attempt in range(JOG_ATTEMPTS):
        restart_sim_at_pose(probe, stack, f"continuous_sim_{frame}_{attempt}")
        before = jog_interruptions(stack[0])
        began, ended, _ = jog_for(probe, 6.0, linear, angular, frame)
        if jog_interruptions(stack[0]) == before:
            break
    velocity = outlet_velocity(probe, ended - 3.1, ended - 0.1)
    want = np.array(expected if expected is not None else linear)
    assert abs(np.linalg.norm(velocity) - np.linalg.norm(want)) <= 0.05 * np.linalg.norm(want), \
        f"outlet velocity {velocity}; planner: {log_lines(stack[0], 'jog')}\n" \
        f"sim: {log_lines(stack[1], 'WARN', 'ERROR')}"
    cosine = velocity @ want / np.linalg.norm(velocity) / np.linalg.norm(want)
    assert math.degrees(math.acos(min(1.0, cosine))) <= 3.0, velocity
    # Stream cut: at rest within the braking the acceleration limits give, after the command
    # goes stale (jog.timeout, ROS time) and the steps already streamed (JOG_STEPS periods), at
    # the fastest joint speeds of the stream's last second (a command still fresh at the cut
    # may speed up a boom a late tick had slowed).
    recent = [m for t, m in probe.since("/joint_states") if t >= ended - 1.0]
    cut = recent[-1]
    t = np.array([seconds_of(m) for m in recent]) * TIME_SCALE
    q = np.array([positions(m) for m in recent])
    qd = np.max(np.abs(q[5:] - q[:-5]) / (t[5:] - t[:-5])[:, None], axis=0)
    braking = float(np.max(qd / MAX_ACC))
    coast = (0.3 + (JOG_STEPS + 1) / 20.0) * TIME_SCALE
    reach = float(joint_levers(CONFIG.boom) @ (qd * (coast + braking / 2.0) * 1.2))
    at_cut = outlet(CONFIG.boom, positions(cut))
    wait_for(lambda: at_rest(probe), 10, "the boom at rest after the stream ended")
    rest = outlet(CONFIG.boom, probe.joint_state())
    assert np.linalg.norm(rest - at_cut) <= reach + 0.01, \
        f"outlet at the cut {at_cut}, at rest {rest}, reach {reach:.3f} m; planner: " \
        f"{log_lines(stack[0], 'jog')}"


def test_retarget_while_moving_is_planned_from_the_handover_and_continuous(probe, stack):
    """Goals sent at random moments of a motion are all accepted; each new trajectory starts
    where the old one has the boom at the switch (position and velocity); the boom ends at the
    last goal."""
    rng = np.random.default_rng(7)
    goals = [(-20.0, 25.0, 10.0), (25.0, -20.0, 12.0), (10.0, 30.0, 6.0), (30.0, 8.0, 15.0)]
    wait_for(lambda: at_rest(probe), 30, "the boom at rest")
    first_state = len(probe.since("/joint_states"))
    stamps = []
    for k, goal in enumerate(goals):
        stamps.append(probe.goal(goal))
        status = probe.status(stamps[-1])
        assert status.level == DiagnosticStatus.OK, status.message
        assert values(status)["handover"] == ("rest" if k == 0 else "moving")
        probe.execution(values(status)["trajectory_stamp"], "started", timeout=10)
        if k < len(goals) - 1:
            time.sleep(rng.uniform(0.5, 2.0))          # a random moment of the motion
    plans = [values(probe.status(s)) for s in stamps]
    for old, new in zip(plans, plans[1:]):
        started = values(probe.execution(old["trajectory_stamp"], "started"))
        tau = (seconds(new["trajectory_stamp"]) - seconds(started["starts_at"])) * \
            float(started["time_scale"])
        q_old, v_old = reference(probe.trajectory(old["trajectory_stamp"]), tau)
        first = probe.trajectory(new["trajectory_stamp"]).points[0]
        jump = np.abs(np.asarray(first.positions) - q_old)
        assert np.max(np.rad2deg(jump)) <= 0.5, np.rad2deg(jump)
        step = np.abs(np.asarray(first.velocities) - v_old)
        assert np.all(step <= MAX_ACC * PERIOD + 1e-9), (step, MAX_ACC * PERIOD)
        aborted = values(probe.execution(old["trajectory_stamp"], "aborted"))
        assert aborted["reason"] == "replaced"
    done = values(probe.execution(plans[-1]["trajectory_stamp"], "finished", timeout=120))
    assert float(done["outlet_error_m"]) <= 0.05
    final = np.array([float(v) for v in done["outlet"].split()])
    assert np.linalg.norm(final - np.array(goals[-1])) <= 0.05
    # The measured joints never jumped: no step between this motion's joint states beyond the
    # speed limits.
    states = probe.since("/joint_states", first_state)
    q = np.array([positions(m) for _, m in states])
    t = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for _, m in states])
    speed = np.abs(np.diff(q, axis=0)) / np.maximum(np.diff(t), 1e-3)[:, None] / TIME_SCALE
    limit = CONFIG.trajectory.max_velocity * 1.5 + 1e-3
    k, joint = np.unravel_index(np.argmax(speed / limit), speed.shape)
    assert np.all(speed <= limit), (
        f"joint {joint} at {speed[k, joint]:.4f} rad/s (limit {limit[joint]:.4f}) between "
        f"joint states {k} and {k + 1} of {len(t)}, stamps {t[k]:.3f} and {t[k + 1]:.3f}; "
        f"sim: {log_lines(stack[1], 'WARN', 'ERROR')}")


def capsule_distance(q: np.ndarray, obstacle: fcl.CollisionObject) -> float:
    """Independent check: python-fcl distance from the arm capsules to ``obstacle``."""
    points = joint_points(CONFIG.boom, q)[1:]
    best = math.inf
    for a, b in zip(points[:-1], points[1:]):
        axis = b - a
        length = float(np.linalg.norm(axis))
        z = np.array([0.0, 0.0, 1.0])
        v = np.cross(z, axis / length)
        s, c = np.linalg.norm(v), float(z @ axis / length)
        if s < 1e-9:
            rot = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
        else:
            k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
            rot = np.eye(3) + k + k @ k * ((1 - c) / s ** 2)
        arm = fcl.CollisionObject(fcl.Capsule(CONFIG.boom.link_radius, length),
                                  fcl.Transform(rot, (a + b) / 2))
        result = fcl.DistanceResult()
        best = min(best, fcl.distance(arm, obstacle, fcl.DistanceRequest(), result))
    return best


def test_jog_straight_at_a_box_stops_with_its_clearance_kept(probe, stack):
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    tip = outlet(CONFIG.boom, probe.joint_state())
    centre, size, clearance = tip + np.array([0.0, 0.0, -6.0]), np.array([4.0, 4.0, 2.0]), 1.0
    marker = Marker(ns="jog", id=1, type=Marker.CUBE, action=Marker.ADD,
                    text=f"clearance={clearance}")
    marker.header.frame_id = "boom_base"
    marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = centre
    marker.pose.orientation.w = 1.0
    marker.scale.x, marker.scale.y, marker.scale.z = size
    probe.pubs["/boom/obstacles"].publish(MarkerArray(markers=[marker]))
    box = fcl.CollisionObject(fcl.Box(*size), fcl.Transform(centre))
    wait_for(lambda: any(m.text.startswith("marker/jog/1") for _, msg in
                         probe.since("/boom/markers")[-1:] for m in msg.markers),
             5, "the planner drawing the box")
    traj0, states0 = probe.count("/boom/joint_trajectory"), probe.count("/joint_states")
    jog_for(probe, 6.0, (0.0, 0.0, -0.5))           # straight down at the box
    wait_for(lambda: at_rest(probe), 10, "the boom at rest")
    samples = [np.asarray(p.positions) for _, m in probe.since("/boom/joint_trajectory", traj0)
               for p in m.points]
    assert samples, "the jog published no commands"
    assert min(capsule_distance(q, box) for q in samples[::3]) >= clearance - 1e-3
    measured = [positions(m) for _, m in probe.since("/joint_states", states0)[::5]]
    assert min(capsule_distance(q, box) for q in measured) >= clearance - 0.02
    final = outlet(CONFIG.boom, probe.joint_state())
    assert final[2] < tip[2] - 1.0           # it did move down towards the box
    probe.pubs["/boom/obstacles"].publish(MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))


def test_a_goal_ends_a_jog_and_is_planned_from_its_motion(probe, stack):
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    jog_for(probe, 1.0, (0.0, 0.4, 0.0))
    stamp = probe.goal((30.0, 10.0, 12.0))
    status = probe.status(stamp)
    assert status.level == DiagnosticStatus.OK, status.message
    done = values(probe.execution(values(status)["trajectory_stamp"], "finished", timeout=120))
    assert float(done["outlet_error_m"]) <= 0.05


def set_planner_parameter(probe, name: str, value) -> None:
    """Set one planner_node parameter through its service, as ``ros2 param set`` does."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    client = probe.create_client(SetParameters, "/planner_node/set_parameters")
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(SetParameters.Request(
        parameters=[Parameter(name, value=value).to_parameter_msg()]))
    wait_for(future.done, 10, f"setting {name}")
    (result,) = future.result().results
    assert result.successful, result.reason
    probe.destroy_client(client)


def test_jog_towards_a_power_line_stops_with_its_clearance_kept(probe, stack, tmp_path):
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    tip = outlet(CONFIG.boom, probe.joint_state())
    a, b = tip + np.array([9.0, -30.0, -2.0]), tip + np.array([9.0, 30.0, -2.0])
    scene = tmp_path / "line.yaml"
    scene.write_text(f"obstacles:\n  - name: line_20kv\n    type: power_line\n"
                     f"    start: {a.tolist()}\n    end: {b.tolist()}\n    voltage_kv: 20.0\n")
    set_planner_parameter(probe, "obstacles_file", str(scene))
    clearance = 6.1                                   # 20 ft, industry rule up to 350 kV
    axis = (b - a) / np.linalg.norm(b - a)
    v = np.cross([0.0, 0.0, 1.0], axis)
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    rot = np.eye(3) + k + k @ k / (1 + axis[2])
    line = fcl.CollisionObject(fcl.Cylinder(0.02, 60.0), fcl.Transform(rot, (a + b) / 2))
    try:
        wait_for(lambda: any(m.type == Marker.LINE_LIST and m.points and
                             abs(m.points[0].x - a[0]) < 1e-6 for _, msg in
                             probe.since("/boom/markers")[-1:] for m in msg.markers),
                 5, "the planner drawing the line")
        traj0 = probe.count("/boom/joint_trajectory")
        jog_for(probe, 6.0, (0.5, 0.0, 0.0))          # straight out towards the line
        wait_for(lambda: at_rest(probe), 10, "the boom at rest")
        samples = [np.asarray(p.positions) for _, m in
                   probe.since("/boom/joint_trajectory", traj0) for p in m.points]
        assert samples, "the jog published no commands"
        assert min(capsule_distance(q, line) for q in samples[::3]) >= clearance - 1e-3
        final = outlet(CONFIG.boom, probe.joint_state())
        assert final[0] > tip[0] + 1.0               # it did move out towards the line
    finally:
        set_planner_parameter(probe, "obstacles_file", "")


def test_the_remote_reports_a_stop_at_once_and_a_refusal_without_a_trajectory(probe, stack):
    import subprocess
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    events0 = probe.count("/boom/execution")
    remote = subprocess.Popen(["remote_controller", "--goal", "-25.0", "-20.0", "10.0",
                               "--timeout", "120"], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
    try:
        wait_for(lambda: any(values(s).get("event") == "started"
                             for _, s in probe.since("/boom/execution", events0)), 30, "motion")
        probe.pubs["/boom/stop"].publish(Empty())
        began = time.monotonic()
        out, _ = remote.communicate(timeout=10)
        assert time.monotonic() - began < 5.0          # at once, not after its timeout
        assert remote.returncode == 3 and "stop" in out, out
    finally:
        if remote.poll() is None:
            remote.kill()
        probe.pubs["/boom/resume"].publish(Empty())
    wait_for(lambda: at_rest(probe), 30, "the boom at rest")
    refused = subprocess.run(["remote_controller", "--goal", "90.0", "0.0", "0.0"],
                             capture_output=True, text=True, timeout=60)
    assert refused.returncode == 1 and "beyond" in refused.stderr, refused.stderr
    assert "through DDS" not in refused.stderr


def test_a_killed_planner_stops_the_boom_and_a_restarted_one_takes_over(probe, stack):
    import signal
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    status = probe.status(probe.goal((-20.0, 25.0, 10.0)))
    assert status.level == DiagnosticStatus.OK, status.message
    stamp = values(status)["trajectory_stamp"]
    probe.execution(stamp, "started", timeout=10)
    time.sleep(0.5)
    stack[0].send_signal(signal.SIGKILL)
    killed = time.monotonic()
    aborted = values(probe.execution(stamp, "aborted", timeout=10))
    assert aborted["reason"] == "dead_man"
    wait_for(lambda: at_rest(probe), 10, "the boom at rest")
    assert time.monotonic() - killed <= 1.0 + 3.0      # dead_man_timeout + settling, wall
    states0 = probe.count("/boom/planner_state")
    stack[0] = start("planner_node", name="continuous_planner_2")
    wait_for(lambda: any(s.level == DiagnosticStatus.OK and values(s).get("state") == "ready"
                         for _, s in probe.since("/boom/planner_state", states0)), 30,
             "the restarted planner ready")
    probe.answering()
    status = probe.status(probe.goal((30.0, 10.0, 12.0)))
    assert status.level == DiagnosticStatus.OK, status.message
    assert values(status)["handover"] == "rest"
    done = values(probe.execution(values(status)["trajectory_stamp"], "finished", timeout=120))
    assert float(done["outlet_error_m"]) <= 0.05


def test_the_sim_declares_only_the_parameters_it_uses(probe, stack):
    from rcl_interfaces.srv import ListParameters
    client = probe.create_client(ListParameters, "/boom_sim_node/list_parameters")
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(ListParameters.Request())
    wait_for(future.done, 10, "list_parameters")
    names = future.result().result.names
    probe.destroy_client(client)
    assert "boom.ground_depth" in names and "hydraulics.pump_flow_lpm" in names or \
        any(n.startswith("hydraulics.") for n in names)
    assert not [n for n in names if n.split(".")[0] in ("pso", "weights", "jog")], names


def moving_on_a_first_goal(probe) -> DiagnosticStatus:
    """A first goal's plan status, once its motion has run 0.5 s (a re-target comes next)."""
    first = probe.status(probe.goal((-20.0, 25.0, 10.0)))
    assert first.level == DiagnosticStatus.OK, first.message
    probe.execution(values(first)["trajectory_stamp"], "started", timeout=10)
    time.sleep(0.5)
    return first


def test_a_plan_slower_than_the_handover_lead_is_planned_again_for_a_longer_one(probe, stack):
    """With a handover lead no plan meets (0.02 s, all of it publishing margin), a re-target
    overruns once and is planned again for twice that plan's time: it takes over from the
    moving boom, continuous, instead of braking it."""
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    set_planner_parameter(probe, "handover_lead_s", 0.02)
    try:
        first = moving_on_a_first_goal(probe)
        second = probe.status(probe.goal((25.0, -20.0, 12.0)), timeout=60)
        assert second.level == DiagnosticStatus.OK, second.message
        assert values(second)["handover"] == "moving"
        old = probe.trajectory(values(first)["trajectory_stamp"])
        new = probe.trajectory(values(second)["trajectory_stamp"])
        started = values(probe.execution(values(first)["trajectory_stamp"], "started"))
        tau = (seconds(values(second)["trajectory_stamp"]) - seconds(started["starts_at"])) * \
            float(started["time_scale"])
        q_old, v_old = reference(old, tau)
        assert np.max(np.abs(np.array(new.points[0].positions) - q_old)) <= math.radians(0.5)
        assert np.all(np.abs(np.array(new.points[0].velocities) - v_old) <= MAX_ACC * PERIOD)
        done = values(probe.execution(values(second)["trajectory_stamp"], "finished",
                                      timeout=120))
        assert float(done["outlet_error_m"]) <= 0.05
    finally:
        set_planner_parameter(probe, "handover_lead_s", 0.3)


def test_a_plan_that_cannot_keep_up_brakes_the_boom_and_plans_from_rest(probe, stack):
    """With a handover lead no plan can meet even when lengthened (0.02 s, all of it publishing
    margin, and at most 0.02 s), a re-target overruns three times: the boom is braked to rest
    along its path and the goal planned from there, never refused because the boom was moving."""
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    set_planner_parameter(probe, "handover_lead_s", 0.02)
    set_planner_parameter(probe, "handover_max_lead_s", 0.02)
    try:
        moving_on_a_first_goal(probe)
        traj0 = probe.count("/boom/joint_trajectory")
        second = probe.status(probe.goal((25.0, -20.0, 12.0)), timeout=60)
        assert second.level == DiagnosticStatus.OK, second.message
        assert values(second)["handover"] == "rest"
        published = probe.since("/boom/joint_trajectory", traj0)
        assert len(published) >= 2                      # the braking, then the plan
        brake = published[0][1]
        assert np.max(np.abs(brake.points[-1].velocities)) == 0.0
        done = values(probe.execution(values(second)["trajectory_stamp"], "finished",
                                      timeout=120))
        assert float(done["outlet_error_m"]) <= 0.05
    finally:
        set_planner_parameter(probe, "handover_lead_s", 0.3)
        set_planner_parameter(probe, "handover_max_lead_s", 2.0)


def test_a_jog_before_a_handover_takes_over_starts_where_the_boom_is(probe, stack):
    """A jog that starts after a re-target was published but before its handover stamp (the
    boom still on the old trajectory) streams from the old trajectory's state, not from the
    handover's first point still ahead; the sim accepts every tick."""
    wait_for(lambda: at_rest(probe), 60, "the boom at rest")
    set_planner_parameter(probe, "handover_lead_s", 2.0)
    try:
        first = moving_on_a_first_goal(probe)
        old_stamp = values(first)["trajectory_stamp"]
        started = values(probe.execution(old_stamp, "started"))
        second = probe.status(probe.goal((25.0, -20.0, 12.0)), timeout=30)
        assert values(second)["handover"] == "moving", second.message
        assert probe.get_clock().now().nanoseconds * 1e-9 < \
            seconds(values(second)["trajectory_stamp"]) - 0.5      # the handover still ahead
        jogs0, events0 = probe.count("/boom/joint_trajectory"), probe.count("/boom/execution")
        jog_for(probe, 0.4, (0.0, 0.0, 0.2), frame="boom_cylindrical")
    finally:
        set_planner_parameter(probe, "handover_lead_s", 0.3)
    ticks = [m for _, m in probe.since("/boom/joint_trajectory", jogs0)]
    assert ticks
    old = probe.trajectory(old_stamp)
    tick = ticks[0]
    tau = (seconds_of(tick) - seconds(started["starts_at"])) * float(started["time_scale"])
    q_old, _ = reference(old, tau)
    assert np.max(np.abs(np.array(tick.points[0].positions) - q_old)) <= math.radians(0.5)
    wait_for(lambda: at_rest(probe), 60, "the boom at rest after the jog")
    refused = [s for _, s in probe.since("/boom/execution", events0)
               if values(s).get("event") == "refused"]
    assert not refused, refused[0].message
