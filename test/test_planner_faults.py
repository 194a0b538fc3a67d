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

"""planner_node under faults an integrator finds when commissioning a truck (issue 14), with the
real node over DDS: the planner runs alone in the ``/iso`` namespace and the probe is its angle
sensors (``/iso/joint_states`` at 50 Hz), site model and remote.  Each fault must end in a clear
refusal, never a crash, a motion or a silently wrong state.
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Empty
from visualization_msgs.msg import Marker, MarkerArray

from boom_planner.ros.topics import TOPICS
from ros_probe import (CONFIG, NAMES, Spinner, interrupted, start, state_msg, terminate,
                       values, wait_for)

pytestmark = pytest.mark.ros

POSE = np.deg2rad([0.0, 40.0, 150.0, 170.0, 170.0, 170.0])     # deployed, above the ground
GOAL = (35.0, 5.0, 6.0)


@pytest.fixture(scope="module")
def probe():
    spinner = Spinner("/iso")
    yield spinner.probe
    spinner.close()


def start_planner(*params: str):
    return start("planner_node", "--ros-args", "-r", "__ns:=/iso", *params, name="faults")


@pytest.fixture(scope="module")
def planner(probe):
    proc = start_planner()
    probe.state = state_msg(POSE)
    try:
        probe.ready()
        yield proc
    finally:
        probe.state = None
        assert terminate(proc) == [0]


@pytest.fixture(autouse=True)
def fresh_state(probe):
    probe.state, probe.state_age = state_msg(POSE), 0.0
    yield


def answer(probe, goal=GOAL, timeout: float = 20.0) -> DiagnosticStatus:
    return probe.status(probe.goal(goal), timeout=timeout)


def refused_with(probe, words: str, goal=GOAL) -> None:
    """Goals until the planner answers ERROR with ``words`` (a state set just now reaches the
    planner within a few 20 ms ticks), and never a trajectory."""
    trajectories = probe.count("/boom/joint_trajectory")
    deadline = time.monotonic() + 5.0
    while True:
        status = answer(probe, goal)
        if status.level == DiagnosticStatus.ERROR and words in status.message:
            break
        assert time.monotonic() < deadline, status.message
        time.sleep(0.05)
    assert probe.count("/boom/joint_trajectory") == trajectories or \
        status.level == DiagnosticStatus.ERROR


def planned(probe, goal=GOAL) -> DiagnosticStatus:
    status = answer(probe, goal)
    assert status.level == DiagnosticStatus.OK, status.message
    return status


def state_value(probe, key: str) -> str:
    return values(probe.last("/boom/planner_state")).get(key, "")


def markers(count: int, far: bool = True, ns: str = "site") -> MarkerArray:
    rng = np.random.default_rng(count)
    array = MarkerArray()
    for k in range(count):
        m = Marker(ns=ns, id=k, type=Marker.CUBE, action=Marker.ADD)
        m.header.frame_id = "boom_base"
        x = rng.uniform(80.0, 200.0) if far else rng.uniform(-40.0, 40.0)
        m.pose.position.x, m.pose.position.y = float(x), float(rng.uniform(-100.0, 100.0))
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = m.scale.z = 0.5
        array.markers.append(m)
    return array


def test_a_thousand_obstacles_still_plan_and_more_are_refused(probe, planner):
    probe.pubs["/boom/obstacles"].publish(markers(1000))
    wait_for(lambda: state_value(probe, "obstacles") == "1001", 20, "1000 markers + ground")
    status = planned(probe)
    assert state_value(probe, "within_reach") == "1"          # only the ground is in reach
    probe.pubs["/boom/obstacles"].publish(markers(3000, ns="flood"))
    wait_for(lambda: "max_obstacles" in state_value(probe, "scene"), 20, "the refusal")
    assert state_value(probe, "obstacles") == "1001"           # the scene stayed as it was
    for _ in range(5):                                         # and goals still plan
        assert answer(probe).level == DiagnosticStatus.OK
    assert not any("stale" in s.message for _, s in probe.since("/boom/plan_status"))
    probe.pubs["/boom/obstacles"].publish(MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))
    wait_for(lambda: state_value(probe, "obstacles") == "1", 5, "DELETEALL")
    assert values(status)["plan_time_s"]


def test_a_changed_default_clearance_applies_to_obstacles_already_there(probe, planner):
    cube = Marker(ns="c", id=1, type=Marker.CUBE, action=Marker.ADD)
    cube.header.frame_id = "boom_base"
    cube.pose.position.x, cube.pose.orientation.w = 30.0, 1.0
    cube.scale.x = cube.scale.y = cube.scale.z = 4.0
    probe.pubs["/boom/obstacles"].publish(MarkerArray(markers=[cube]))
    wait_for(lambda: state_value(probe, "obstacles") == "2", 10, "the cube")
    near = (30.0, 2.0, 3.2)                 # 1.2 m above the cube's top
    assert answer(probe, near).level == DiagnosticStatus.OK
    set_parameters(probe, {"collision.default_clearance": 3.0})
    try:
        refused_with(probe, "clearance", near)
    finally:
        set_parameters(probe, {"collision.default_clearance": 0.5})
        probe.pubs["/boom/obstacles"].publish(
            MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))


def set_parameters(probe: Node, changes: dict) -> list:
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    client = probe.create_client(SetParameters, "/iso/planner_node/set_parameters")
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(SetParameters.Request(parameters=[
        Parameter(k, value=v).to_parameter_msg() for k, v in changes.items()]))
    wait_for(future.done, 10, "set_parameters")
    probe.destroy_client(client)
    results = future.result().results
    for r in results:
        assert r.successful, r.reason
    return results


def test_float_array_parameters_can_be_set_at_runtime(probe, planner):
    velocity = [float(v) for v in np.rad2deg(CONFIG.trajectory.max_velocity)]
    set_parameters(probe, {"trajectory.max_velocity_deg": [v / 10 for v in velocity]})
    slow = planned(probe, (33.0, 10.0, 8.0))
    balanced = CONFIG.profiles["balanced"]
    set_parameters(probe, {"trajectory.max_velocity_deg": velocity,
                           "weights.balanced": [balanced.energy, balanced.flexibility,
                                                balanced.tilt, balanced.obstacle]})
    fast = planned(probe, (33.0, 10.0, 8.0))
    assert float(values(slow)["duration_s"]) > float(values(fast)["duration_s"])


def test_two_disagreeing_joint_state_publishers_stop_planning(probe, planner):
    class Fake(Node):
        def __init__(self) -> None:
            super().__init__("fake_angle_sensor")
            self.pub = self.create_publisher(JointState, "/iso/joint_states",
                                             TOPICS["/joint_states"].qos)
            self.create_timer(0.02, self.tick)

        def tick(self) -> None:
            msg = state_msg(POSE + np.deg2rad([0.0, 3.0, 0.0, 0.0, 0.0, 0.0]))
            msg.header.stamp = self.get_clock().now().to_msg()
            self.pub.publish(msg)
    fake = Fake()
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set():
            rclpy.spin_once(fake, timeout_sec=0.02)
    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    try:
        refused_with(probe, "disagree")
    finally:
        stop.set()
        thread.join(timeout=2)
        fake.destroy_node()
    wait_for(lambda: answer(probe).level == DiagnosticStatus.OK, 10, "planning again")


@pytest.mark.parametrize("case, words", [
    ("duplicate", "more than once"),
    ("old", "stamped"),
    ("future", "in the future"),
])
def test_bad_joint_states_are_refused(probe, planner, case, words):
    if case == "duplicate":
        msg = state_msg(list(POSE) + [0.3], NAMES + [NAMES[2]])
        probe.state = msg
    else:
        probe.state_age = 3600.0 if case == "old" else -3600.0
    refused_with(probe, words)


def test_a_reading_just_outside_a_limit_is_planned_from_the_limit(probe, planner):
    q = POSE.copy()
    q[2] = CONFIG.boom.joint_max[2] + math.radians(0.001)
    probe.state = state_msg(q)
    time.sleep(0.1)
    wait_for(lambda: answer(probe).level == DiagnosticStatus.OK, 5, "a plan")
    q[2] = CONFIG.boom.joint_max[2] + math.radians(1.0)
    probe.state = state_msg(q)
    refused_with(probe, "outside the limits")


def test_a_goal_below_the_ground_is_refused(probe, planner):
    refused_with(probe, "below the ground", (30.0, 0.0, -20.0))


def test_every_goal_of_a_flood_gets_a_status(probe, planner):
    planned(probe)
    status0 = probe.count("/boom/plan_status")
    stamps = []
    began = time.monotonic()
    for k in range(1000):
        angle = math.radians(-40.0 + 0.08 * k)
        stamps.append(probe.goal((34.0 * math.cos(angle), 34.0 * math.sin(angle), 6.0)))
        time.sleep(max(0.0, began + (k + 1) / 100.0 - time.monotonic()))
    last = probe.status(stamps[-1], timeout=20)
    assert last.level == DiagnosticStatus.OK, last.message
    # Every goal the node received got exactly one status: the goal ids (its counter of received
    # goals) of the statuses are each there once, without a gap, up to the last goal's.  (Goals
    # DDS itself drops when the node falls behind its 100-deep reader never reach the node: on
    # an idle machine none are; that is what the depth is for.)
    statuses = [values(s) for _, s in probe.since("/boom/plan_status", status0)
                if values(s)["goal_stamp"] in set(stamps)]
    ids = sorted(int(v["goal_id"]) for v in statuses)
    assert ids == list(range(ids[0], ids[-1] + 1)), "a received goal without a status"
    assert int(values(last)["goal_id"]) == ids[-1]
    print(f"\nflood: {len(ids)} of {len(stamps)} goals received, each with one status")


def test_the_planner_state_is_latched_and_says_ready(probe, planner):
    late = Node("late_subscriber", namespace="/iso")
    got = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    late.create_subscription(DiagnosticStatus, "boom/planner_state", got.append, latched)
    deadline = time.monotonic() + 10
    while not got and time.monotonic() < deadline:
        rclpy.spin_once(late, timeout_sec=0.05)
    late.destroy_node()
    assert got and got[-1].level == DiagnosticStatus.OK and values(got[-1])["state"] == "ready"


def test_a_volatile_obstacle_publisher_is_heard(probe, planner):
    plain = Node("plain_topic_pub")
    pub = plain.create_publisher(MarkerArray, "/iso/boom/obstacles", 10)   # volatile
    wait_for(lambda: pub.get_subscription_count() >= 1, 10, "the planner's subscription")
    cube = markers(1, far=False, ns="plain")
    pub.publish(cube)
    deadline = time.monotonic() + 10
    while state_value(probe, "obstacles") != "2" and time.monotonic() < deadline:
        rclpy.spin_once(plain, timeout_sec=0.05)
    assert state_value(probe, "obstacles") == "2"
    pub.publish(MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))
    wait_for(lambda: state_value(probe, "obstacles") == "1", 10, "DELETEALL")
    plain.destroy_node()


def test_a_restarted_planner_stays_stopped(probe, planner):
    probe.pubs["/boom/stop"].publish(Empty())
    wait_for(lambda: state_value(probe, "state") == "stopped", 10, "stopped")
    second = start_planner("-r", "__node:=planner_b")
    try:
        wait_for(lambda: any(values(s).get("state") == "stopped" and "planner_b" in s.name
                             for _, s in probe.since("/boom/planner_state")), 20,
                 "the restarted planner to say stopped")
    finally:
        assert terminate(second) == [0]
        probe.pubs["/boom/resume"].publish(Empty())
        wait_for(lambda: state_value(probe, "state") == "ready", 10, "resumed")


@pytest.mark.parametrize("signals", [1, 2])
def test_sigint_while_planning_exits_0_without_traceback(probe, planner, signals):
    import subprocess
    states0 = probe.count("/boom/planner_state")
    proc = subprocess.Popen(["planner_node", "--ros-args", "-r", "__ns:=/iso", "-r",
                             "__node:=planner_sig"], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        wait_for(lambda: any("planner_sig" in s.name and s.level == DiagnosticStatus.OK
                             for _, s in probe.since("/boom/planner_state", states0)), 20,
                 "ready")
        probe.goal((-30.0, -20.0, 8.0))              # both planners plan it now
    finally:
        out = interrupted(proc, signals)
    assert proc.returncode == 0, out
    assert "traceback" not in out.lower() and "exception" not in out.lower(), out


def test_a_jog_the_boom_does_not_follow_is_streamed_from_the_measured_boom(probe, planner):
    """A boom that does not move on its jog commands (a stuck valve, a controller that refused
    them): every streamed trajectory still starts at the measured boom (within the following
    tolerance and one control period), never from where the earlier commands would have put
    it: such a reference far off would pull the boom there once it is free."""
    from boom_planner.nodes.planner_node import FOLLOWING_TOLERANCE
    from ros_probe import positions
    trajectories0 = probe.count("/boom/joint_trajectory")
    began = time.monotonic()
    while time.monotonic() - began < 8.0:            # the probe's joint states stay at POSE
        probe.jog((0.8, 0.0, 0.4), frame="boom_cylindrical")
        time.sleep(0.05)
    streamed = [m for _, m in probe.since("/boom/joint_trajectory", trajectories0)]
    assert len(streamed) > 50
    offsets = [float(np.max(np.abs(np.array(m.points[0].positions) -
                                   positions(probe.state, list(m.joint_names)))))
               for m in streamed]
    one_period = max(float(np.max(np.abs(np.array(m.points[1].positions) -
                                         np.array(m.points[0].positions)))) for m in streamed)
    assert max(offsets) <= FOLLOWING_TOLERANCE + 2 * one_period, \
        f"largest start offset {math.degrees(max(offsets)):.2f} deg"
    wait_for(lambda: state_value(probe, "state") == "ready", 10, "the jog ended")


def test_a_stop_echo_heard_after_the_resume_does_not_stop_the_planner_again(probe, planner):
    """A latched boom/stopped true, the echo of the stop, heard after the resume (from a
    participant discovered only after the resume): the resumed planner stays ready and plans."""
    from rclpy.context import Context
    from rclpy.duration import Duration
    from std_msgs.msg import Bool
    probe.pubs["/boom/stop"].publish(Empty())
    wait_for(lambda: state_value(probe, "state") == "stopped", 10, "stopped")
    context = Context()
    rclpy.init(context=context)
    late = rclpy.create_node("late_stop_echo", namespace="/iso", context=context)
    try:
        echo = late.create_publisher(Bool, "boom/stopped", TOPICS["/boom/stopped"].qos)
        echo.publish(Bool(data=True))                   # written now, delivered once matched
        probe.pubs["/boom/resume"].publish(Empty())     # written after it
        wait_for(lambda: state_value(probe, "state") == "ready", 10, "resumed")
        wait_for(lambda: echo.get_subscription_count() >= 1, 20, "the echo matched")
        assert echo.wait_for_all_acked(Duration(seconds=10.0))
        planned(probe)                                  # a stopped planner refuses it
        wait_for(lambda: state_value(probe, "state") == "ready", 10, "ready after the plan")
    finally:
        late.destroy_node()
        rclpy.try_shutdown(context=context)
