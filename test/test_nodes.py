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

"""The nodes over real rclpy and DDS: planner_node, boom_sim_node, remote_controller.

The installed console scripts run as subprocesses, as a user starts them; the test talks to them
from a probe node spun in a background thread.  ``conftest.py`` puts the session on its own
random ROS domain (localhost only).  Two process groups are shared by the module:

* ``stack``: planner_node + boom_sim_node (cylinder mode, time_scale 20, folded transport pose)
  for the closed loop, obstacles and the stop;
* ``iso``: a second planner_node in namespace ``/iso`` without a sim, whose joint states the
  probe publishes, for the refusals, the goal flood and set_parameters.

Every wait has a deadline; nothing sleeps blindly except to observe that nothing happens.
"""

from __future__ import annotations

import math
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import PointStamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Empty  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

from boom_planner.ros.topics import TOPICS  # noqa: E402
from boom_planner.collision import CollisionModel  # noqa: E402
from boom_planner.config import default_config_path, load_config  # noqa: E402
from boom_planner.kinematics import joint_points, outlet  # noqa: E402
from boom_planner.planner import Planner  # noqa: E402
from boom_planner.scene import Obstacle, Scene  # noqa: E402

pytestmark = pytest.mark.ros

CONFIG = load_config(default_config_path())
NAMES = list(CONFIG.boom.joint_names)
PAPER_GOAL = (45.5, 0.0, 1.5)
TIME_SCALE = 20.0
#: A deployed, in-limits pose above the ground for the isolated planner (deg).
ISO_POSE = np.deg2rad([0.0, 40.0, 150.0, 170.0, 170.0, 170.0])


def qos(name: str):
    return TOPICS[name].qos


LOGS: list = []


def start(*cmd: str, log: bool = False) -> subprocess.Popen:
    """A node process; long-lived ones log to a file (a full pipe would block them)."""
    if log:
        out = open(Path(os.environ.get("TMPDIR", "/tmp")) / f"test_nodes_{os.getpid()}_"
                   f"{len(LOGS)}.log", "w+")
        LOGS.append(out)
        return subprocess.Popen(list(cmd), stdout=out, stderr=subprocess.STDOUT, text=True)
    return subprocess.Popen(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def terminate(processes: list[subprocess.Popen]) -> None:
    for p in processes:
        if p.poll() is None:
            p.send_signal(2)
    for p in processes:
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def wait_for(condition, timeout: float, what: str):
    """The condition's first truthy value, within ``timeout`` s."""
    end = time.monotonic() + timeout
    while not (value := condition()):
        if time.monotonic() > end:
            raise AssertionError(f"timeout after {timeout} s waiting for {what}")
        time.sleep(0.01)
    return value


class Probe(Node):
    """Records what the nodes publish; publishes goals, stops, obstacles, fake joint states."""

    def __init__(self) -> None:
        super().__init__("test_probe")
        self.lock = threading.Lock()
        self.rx: dict[str, list] = {}
        self.subs: dict[str, object] = {}
        for ns in ("", "/iso"):
            self._record(ns + "/boom/plan_status", DiagnosticStatus)
            self._record(ns + "/boom/joint_trajectory", JointTrajectory)
            self._record(ns + "/boom/cylinder_commands", JointTrajectory)
            self._record(ns + "/boom/markers", MarkerArray)
            self._record(ns + "/boom/planner_state", DiagnosticStatus)
        self._record("/joint_states", JointState)
        self._record("/boom/outlet", PointStamped)
        self.pubs = {}
        for ns in ("", "/iso"):
            for name, kind in (("/boom/goal", PointStamped), ("/boom/stop", Empty),
                               ("/boom/resume", Empty), ("/boom/obstacles", MarkerArray)):
                self.pubs[ns + name] = self.create_publisher(kind, ns + name, qos(name))
        self.pubs["/iso/joint_states"] = self.create_publisher(
            JointState, "/iso/joint_states", qos("/joint_states"))
        self.iso_state: JointState | None = None     # published at 50 Hz when set
        self.create_timer(0.02, self._publish_iso_state)

    def _record(self, name: str, kind) -> None:
        spec = TOPICS[name.replace("/iso", "")]
        self.rx[name] = []

        def store(msg, name=name):
            with self.lock:
                self.rx[name].append((time.monotonic(), msg))
        self.subs[name] = self.create_subscription(kind, name, store, spec.qos)

    def _publish_iso_state(self) -> None:
        if self.iso_state is not None:
            self.iso_state.header.stamp = self.get_clock().now().to_msg()
            self.pubs["/iso/joint_states"].publish(self.iso_state)

    def count(self, name: str) -> int:
        with self.lock:
            return len(self.rx[name])

    def answering(self, ns: str) -> bool:
        """Whether goals reach the planner under ``ns`` and its plan statuses reach this probe.

        Each endpoint pair matches on its own, and each side of a pair on its own: a status
        published before the planner's writer matched this reader is lost (volatile).  This
        side's counts say what this probe matched; a latched planner state having arrived says
        the planner has matched this probe's readers too (their announcements come together).
        Without it a goal sent 13 ms after the planner started got its answer published and
        never delivered."""
        return (self.pubs[ns + "/boom/goal"].get_subscription_count() > 0
                and self.subs[ns + "/boom/plan_status"].get_publisher_count() > 0
                and self.count(ns + "/boom/planner_state") > 0)

    def since(self, name: str, index: int) -> list:
        with self.lock:
            return list(self.rx[name][index:])

    def goal(self, xyz, ns: str = "", frame: str = "boom_base") -> str:
        msg = PointStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = frame
        msg.point.x, msg.point.y, msg.point.z = (float(v) for v in xyz)
        self.pubs[ns + "/boom/goal"].publish(msg)
        return f"{msg.header.stamp.sec}.{msg.header.stamp.nanosec:09d}"

    def status(self, stamp: str, ns: str = "", timeout: float = 20.0) -> DiagnosticStatus:
        def find():
            with self.lock:
                for _, s in reversed(self.rx[ns + "/boom/plan_status"]):
                    if any(v.key == "goal_stamp" and v.value == stamp for v in s.values):
                        return s
            return None
        wait_for(lambda: find() is not None, timeout, f"plan status of goal {stamp}")
        return find()

    def joint_state(self) -> np.ndarray:
        wait_for(lambda: self.count("/joint_states") > 0, 10, "joint states")
        with self.lock:
            msg = self.rx["/joint_states"][-1][1]
        return np.array([msg.position[list(msg.name).index(n)] for n in NAMES])


def values(status: DiagnosticStatus) -> dict[str, str]:
    return {v.key: v.value for v in status.values}


def state_msg(q, names=None) -> JointState:
    msg = JointState()
    msg.name = list(names or NAMES)
    msg.position = [float(v) for v in q]
    return msg


@pytest.fixture(scope="module")
def probe():
    rclpy.init()
    node = Probe()
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        yield node
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
        thread.join(timeout=2)


def test_the_remote_is_not_ready_while_the_boom_is_stopped(probe):
    """After a resume the planner's latched state can say ready before ``boom/stopped`` says
    false; a goal sent then found the stop still latched in the remote and was given up as
    "stopped" at once.  Ready now waits for the stop to clear too."""
    from boom_planner.nodes.remote_controller import RemoteController
    remote = RemoteController("remote_ready_test")
    try:
        remote._goal_listeners_matched = lambda: True
        remote._answers_matched = lambda need_execution: True
        remote.planner_state = DiagnosticStatus(level=DiagnosticStatus.OK, message="ready")
        remote.outlets.append((time.monotonic(), np.zeros(3)))
        remote.stopped = True
        assert "the boom is stopped" in remote.wait_ready(timeout=0.2)
        remote.stopped = False
        assert remote.wait_ready(timeout=0.2) == ""
    finally:
        remote.destroy_node()


def test_the_remote_is_not_ready_before_the_answers_reach_it(probe):
    """A planner that says ready and reads goals, whose plan-status writer has not matched the
    remote's reader yet, would answer a goal sent now into the void (volatile): the remote
    waited for that goal's status in vain (the probe of ``test_joint_state_refusals_then_a_valid_
    plan`` did, 20 s).  No planner or sim runs yet in this module: neither writer is matched."""
    from boom_planner.nodes.remote_controller import RemoteController
    remote = RemoteController("remote_answers_test")
    try:
        remote._goal_listeners_matched = lambda: True
        remote.planner_state = DiagnosticStatus(level=DiagnosticStatus.OK, message="ready")
        remote.outlets.append((time.monotonic(), np.zeros(3)))
        missing = remote.wait_ready(timeout=0.2)
        assert "the planner's boom/plan_status has not reached this remote" in missing
        assert "the sim's boom/execution has not reached this remote" in missing
        assert "execution" not in remote.wait_ready(timeout=0.2, need_outlet=False)
    finally:
        remote.destroy_node()


@pytest.fixture(scope="module")
def stack(probe):
    procs = [start("planner_node", log=True),
             start("boom_sim_node", "--ros-args", "-p", f"time_scale:={TIME_SCALE}",
                   log=True)]
    try:
        wait_for(lambda: probe.answering("")
                 and probe.count("/joint_states") > 0
                 and any(any(m.ns == "boom" for m in msg.markers)
                         for _, msg in probe.since("/boom/markers", 0)),
                 30, "planner and sim")
        yield procs
    finally:
        terminate(procs)


@pytest.fixture(scope="module")
def iso(probe):
    proc = start("planner_node", "--ros-args", "-r", "__ns:=/iso", "-p", "max_state_age:=0.3",
                 log=True)
    try:
        wait_for(lambda: probe.answering("/iso"), 30, "the /iso planner")
        yield proc
    finally:
        probe.iso_state = None
        terminate([proc])


def remote(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run(["remote_controller", *args], capture_output=True, text=True,
                          timeout=timeout)


def check_limits(states: list) -> None:
    lo, hi = CONFIG.boom.joint_min - 1e-6, CONFIG.boom.joint_max + 1e-6
    for _, msg in states:
        q = np.array([msg.position[list(msg.name).index(n)] for n in NAMES])
        assert np.all(q >= lo) and np.all(q <= hi), np.rad2deg(q)


# ---- the closed loop ----------------------------------------------------------------------------
def test_loop_from_transport_to_paper_goal(probe, stack):
    states0, traj0, cyl0 = (probe.count("/joint_states"), probe.count("/boom/joint_trajectory"),
                            probe.count("/boom/cylinder_commands"))
    began = time.monotonic()
    done = remote("--goal", *map(str, PAPER_GOAL), "--timeout", "60")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "reached" in done.stdout
    trajectories = probe.since("/boom/joint_trajectory", traj0)
    cylinders = probe.since("/boom/cylinder_commands", cyl0)
    assert len(trajectories) == 1 and len(cylinders) == 1
    traj, cyl = trajectories[0][1], cylinders[0][1]
    assert list(traj.joint_names) == NAMES and len(traj.points) > 100
    assert list(cyl.joint_names) == [f"cylinder_{i}" for i in range(1, 6)]
    assert len(cyl.points[len(cyl.points) // 2].effort) == 5
    # The ~2 min unfolding stays within one 64 KB datagram per message (trajectory.max_points):
    # Fast DDS repairs a lost fragment only at its next heartbeat, seconds later.
    assert max(len(serialize_message(m)) for m in (traj, cyl)) < 64_000
    tip = probe.since("/boom/outlet", 0)[-1][1].point
    error = math.dist((tip.x, tip.y, tip.z), PAPER_GOAL)
    assert error < 0.05
    check_limits(probe.since("/joint_states", states0))
    print(f"\ntransport -> {PAPER_GOAL}: outlet error {error * 1000:.1f} mm, "
          f"{time.monotonic() - began:.1f} s wall; {done.stdout.strip()}")


def test_loop_short_move(probe, stack):
    states0 = probe.count("/joint_states")
    goal = (40.0, 6.0, 5.0)
    done = remote("--goal", *map(str, goal), "--timeout", "60")
    assert done.returncode == 0, done.stdout + done.stderr
    tip = probe.since("/boom/outlet", 0)[-1][1].point
    assert math.dist((tip.x, tip.y, tip.z), goal) < 0.05
    check_limits(probe.since("/joint_states", states0))


def test_remote_refusal_and_bad_arguments(stack):
    refused = remote("--goal", "100", "0", "0", "--timeout", "20")
    assert refused.returncode == 1, refused.stdout + refused.stderr
    assert "beyond" in refused.stderr and "reach" in refused.stderr
    bad = remote("--goal", "1", "2")
    assert bad.returncode == 2
    assert len(bad.stderr.strip().splitlines()) == 1


# ---- obstacles ----------------------------------------------------------------------------------
def sphere_marker(mid: int, centre, radius: float, clearance: float) -> Marker:
    m = Marker(ns="test", id=mid, type=Marker.SPHERE, action=Marker.ADD)
    m.header.frame_id = "boom_base"
    m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in centre)
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = m.scale.z = 2.0 * radius
    m.text = f"clearance={clearance}"
    return m


def test_obstacle_marker_changes_next_plan(probe, stack):
    q_now = probe.joint_state()
    goal = np.array([30.0, -12.0, 8.0])
    free = Planner(CONFIG).plan(q_now, goal, seed=0)
    assert free.success
    # An obstacle on the path the obstacle-free plan would take (an arm point halfway through),
    # away from the start and the goal configurations.
    mid = free.trajectory.q[len(free.trajectory.q) // 2]
    centre = joint_points(CONFIG.boom, mid)[3]
    radius, clearance = 0.6, 1.0
    obstacle = Obstacle("marker/test/1", "sphere", clearance, position=centre, radius=radius)
    model = CollisionModel(CONFIG.boom, Scene((obstacle,)), CONFIG.collision)
    assert not model.verify(free.trajectory.q).collision_free
    assert model.verify(q_now).collision_free and model.verify(free.joints).collision_free

    markers0 = probe.count("/boom/markers")
    probe.pubs["/boom/obstacles"].publish(MarkerArray(markers=[sphere_marker(1, centre, radius,
                                                                             clearance)]))
    wait_for(lambda: any(any(m.ns == "obstacles" for m in msg.markers)
                         for _, msg in probe.since("/boom/markers", markers0)), 10,
             "the obstacle in boom/markers")
    traj0 = probe.count("/boom/joint_trajectory")
    try:
        status = probe.status(probe.goal(goal))
        assert status.level == DiagnosticStatus.OK, status.message
        wait_for(lambda: probe.count("/boom/joint_trajectory") > traj0, 5, "the trajectory")
        msg = probe.since("/boom/joint_trajectory", traj0)[-1][1]
        order = [list(msg.joint_names).index(n) for n in NAMES]
        q = np.array([[p.positions[i] for i in order] for p in msg.points])
        check = model.verify(q)
        assert check.collision_free, check.reason
        assert check.min_clearance >= clearance
        assert np.linalg.norm(outlet(CONFIG.boom, q[-1]) - goal) < 0.01
        print(f"\nobstacle: plan changed ({len(free.trajectory.q)} -> {len(q)} samples), "
              f"min clearance {check.min_clearance:.2f} m >= {clearance} m; "
              f"{status.message}")
        wait_for(lambda: np.linalg.norm(
            np.array([probe.since("/boom/outlet", 0)[-1][1].point.x,
                      probe.since("/boom/outlet", 0)[-1][1].point.y,
                      probe.since("/boom/outlet", 0)[-1][1].point.z]) - goal) < 0.05,
                 60, "the outlet at the goal")
    finally:
        probe.pubs["/boom/obstacles"].publish(MarkerArray(markers=[Marker(
            action=Marker.DELETEALL)]))


def test_refusals_on_the_live_stack_publish_no_motion(probe, stack):
    clear = Obstacle("x", "sphere", 1.0, position=np.array([20.0, -20.0, 10.0]), radius=1.0)
    probe.pubs["/boom/obstacles"].publish(MarkerArray(markers=[sphere_marker(
        7, clear.position, 1.0, 1.0)]))
    wait_for(lambda: drawn(probe, "marker/test/7"), 10, "the planner drawing the obstacle")
    traj0 = probe.count("/boom/joint_trajectory")
    cases = [
        ((30.0, 0.0, 5.0), "map", "frame"),
        ((math.nan, 0.0, 5.0), "boom_base", "non-finite"),
        ((100.0, 0.0, 0.0), "boom_base", "reach"),
        ((20.0, -20.0, 11.5), "boom_base", "clearance"),
    ]
    try:
        for xyz, frame, words in cases:
            status = probe.status(probe.goal(xyz, frame=frame))
            assert status.level == DiagnosticStatus.ERROR
            assert words in status.message, status.message
    finally:
        probe.pubs["/boom/obstacles"].publish(MarkerArray(markers=[Marker(
            ns="test", id=7, action=Marker.DELETE)]))
    # Commands keep their order: the trajectory of a goal planned after the refusals (where the
    # outlet already is: no motion) is the first one published since, so none of the refused
    # goals moved the boom.
    wait_for(lambda: not drawn(probe, "marker/test/7"), 10, "the obstacle gone")
    planned = probe.status(probe.goal(tuple(outlet(CONFIG.boom, probe.joint_state()))))
    assert planned.level == DiagnosticStatus.OK, planned.message
    wait_for(lambda: probe.count("/boom/joint_trajectory") > traj0, 10, "its trajectory")
    (_, first), = probe.since("/boom/joint_trajectory", traj0)[:1]
    assert f"{first.header.stamp.sec}.{first.header.stamp.nanosec:09d}" == \
        values(planned)["trajectory_stamp"]


def drawn(probe, name: str) -> bool:
    """Whether the planner's latest markers draw the obstacle ``name``."""
    latest = probe.since("/boom/markers", 0)[-1:]
    return any(m.text.startswith(name + " ") for _, msg in latest for m in msg.markers)


def test_sim_refuses_a_trajectory_older_than_max_command_age(probe, stack):
    """The dead-man rule at its default (5 s): a joint trajectory stamped 6 s ago, starting
    where the boom is, is refused with a log line, and the boom holds."""
    sim_log = next(f for f in LOGS if "[boom_sim_node]: simulating" in Path(f.name).read_text())
    publisher = probe.create_publisher(JointTrajectory, "/boom/joint_trajectory",
                                       TOPICS["/boom/joint_trajectory"].qos)
    try:
        wait_for(lambda: publisher.get_subscription_count() >= 2, 10, "the sim's subscription")
        here = probe.joint_state()
        target = here.copy()
        target[0] += math.radians(20.0)
        refusal = "joint trajectory refused: header.stamp is"
        before = Path(sim_log.name).read_text().count(refusal)
        states0 = probe.count("/joint_states")
        # Published until refused: the sim's reader can match the probe's writer after the
        # writer matched it, and a volatile sample sent before that is not delivered.
        deadline = time.monotonic() + 10.0
        while Path(sim_log.name).read_text().count(refusal) == before:
            assert time.monotonic() < deadline, "timeout waiting for the sim's refusal"
            msg = JointTrajectory(joint_names=NAMES)
            msg.header.stamp = (probe.get_clock().now() - Duration(seconds=6.0)).to_msg()
            msg.points = [JointTrajectoryPoint(positions=list(here)),
                          JointTrajectoryPoint(positions=list(target))]
            msg.points[1].time_from_start.sec = 4
            publisher.publish(msg)
            time.sleep(0.3)
        wait_for(lambda: probe.count("/joint_states") >= states0 + 10, 10, "joint states")
        assert np.abs(probe.joint_state() - here).max() < 1e-9
    finally:
        probe.destroy_publisher(publisher)


# ---- the isolated planner: bad joint states, flood, parameters -----------------------------
def test_joint_state_refusals_then_a_valid_plan(probe, iso):
    traj0 = probe.count("/iso/boom/joint_trajectory")
    goal = (35.0, 5.0, 6.0)

    def answer(level: int, words: str) -> None:
        """Goals until the planner answers with ``level`` and ``words``: a joint state the probe
        just set reaches the planner within a few 20 ms ticks, later on a loaded machine."""
        deadline = time.monotonic() + 5.0
        while True:
            status = probe.status(probe.goal(goal, ns="/iso"), ns="/iso")
            if (status.level == level and words in status.message) or \
                    time.monotonic() > deadline:
                break
            time.sleep(0.05)
        assert status.level == level and words in status.message, status.message

    def refused(words: str) -> None:
        answer(DiagnosticStatus.ERROR, words)

    refused("no joint states")
    markers0 = probe.count("/iso/boom/markers")
    probe.iso_state = state_msg(ISO_POSE)
    # The planner draws the boom (every 0.5 s) only from a fresh state: then it has one.
    wait_for(lambda: any(m.ns == "boom" and m.action == m.ADD
                         for _, msg in probe.since("/iso/boom/markers", markers0)
                         for m in msg.markers), 5, "the planner drawing the joint state")
    probe.iso_state = None
    # max_state_age of this planner is 0.3 s; it dates a state by its arrival in the callback, so
    # wait well beyond that: a state the planner took in late once made a goal here plannable.
    time.sleep(1.0)
    refused("stale")
    bad = ISO_POSE.copy()
    bad[2] = math.radians(200.0)         # arm_2 limit 180 deg
    probe.iso_state = state_msg(bad)
    refused("outside")
    short = state_msg(ISO_POSE)
    short.position = short.position[:5]
    probe.iso_state = short
    refused("names but")
    probe.iso_state = state_msg(ISO_POSE[:5], NAMES[:5])
    refused("lacks arm_5_joint")
    assert probe.count("/iso/boom/joint_trajectory") == traj0
    # Extra names and another order are fine.
    probe.iso_state = state_msg(list(ISO_POSE[::-1]) + [0.3], NAMES[::-1] + ["pump_joint"])
    answer(DiagnosticStatus.OK, "")
    wait_for(lambda: probe.count("/iso/boom/joint_trajectory") == traj0 + 1, 5, "a trajectory")


def test_flood_of_goals_latest_wins(probe, iso):
    probe.iso_state = state_msg(ISO_POSE)
    wait_for(lambda: probe.status(probe.goal((30.0, 0.0, 5.0), ns="/iso"),
                                  ns="/iso").level == DiagnosticStatus.OK, 10, "a first plan")
    traj0 = probe.count("/iso/boom/joint_trajectory")
    began = time.monotonic()
    stamps = []
    for k in range(200):
        angle = math.radians(-40.0 + 0.4 * k)
        stamps.append(probe.goal((34.0 * math.cos(angle), 34.0 * math.sin(angle),
                                  4.0 + 0.01 * k), ns="/iso"))
        time.sleep(max(0.0, began + (k + 1) / 200.0 - time.monotonic()))
    sent = time.monotonic() - began
    last = probe.status(stamps[-1], ns="/iso", timeout=10)
    answered = time.monotonic() - began - sent
    assert last.level == DiagnosticStatus.OK, last.message
    assert values(last)["goal_stamp"] == stamps[-1]
    ok = [s for _, s in probe.since("/iso/boom/plan_status", 0)
          if s.level == DiagnosticStatus.OK and values(s)["goal_stamp"] in stamps]
    assert values(ok[-1])["goal_stamp"] == stamps[-1]    # the last OK status is the last goal
    published = probe.count("/iso/boom/joint_trajectory") - traj0
    assert published <= 60                               # pre-empted, not queued
    # Still responsive.
    status = probe.status(probe.goal((30.0, 5.0, 5.0), ns="/iso"), ns="/iso", timeout=5)
    assert status.level == DiagnosticStatus.OK
    print(f"\nflood: 200 goals in {sent:.2f} s, last answered {answered:.2f} s later, "
          f"{published} trajectories published")


def test_set_parameters_refused_with_reason(probe, iso):
    client = AsyncParameterClient(probe, "/iso/planner_node")
    assert client.wait_for_services(timeout_sec=10)

    def set_one(name, value):
        future = client.set_parameters([Parameter(name, value=value)])
        wait_for(future.done, 10, f"set {name}")
        return future.result().results[0]

    result = set_one("weights.energy", [1.0, 2.0])
    assert not result.successful and "weights.energy" in result.reason
    result = set_one("pso.particles", 1)
    assert not result.successful and "pso.particles" in result.reason
    result = set_one("boom.arm_lengths", [9.0, 9.0, 8.0, 10.0, 11.0])
    assert not result.successful and "read-only" in result.reason
    result = set_one("obstacles_file", "/nonexistent/scene.yaml")
    assert not result.successful and "cannot read" in result.reason
    future = client.get_parameters(["weights.energy", "pso.particles"])
    wait_for(future.done, 10, "get")
    got = future.result().values
    assert list(got[0].double_array_value) == [0.5, 0.02, 0.002, 0.5]
    assert got[1].integer_value == 40
    assert set_one("pso.particles", 30).successful


# ---- stop ---------------------------------------------------------------------------------------
def test_stop_during_motion_and_resume(probe, stack):
    sim_client = AsyncParameterClient(probe, "/boom_sim_node")
    assert sim_client.wait_for_services(timeout_sec=10)
    future = sim_client.set_parameters([Parameter("time_scale", value=2.0)])
    wait_for(future.done, 10, "time_scale")
    status = probe.status(probe.goal((25.0, 15.0, 12.0)))
    assert status.level == DiagnosticStatus.OK, status.message
    first = probe.joint_state()
    wait_for(lambda: np.abs(probe.joint_state() - first).max() > math.radians(1.0), 20,
             "the boom moving")
    states0 = probe.count("/joint_states")
    stop_sent = time.monotonic()
    probe.pubs["/boom/stop"].publish(Empty())
    time.sleep(0.5)                       # watch the sim for a while after the stop ...
    wait_for(lambda: probe.count("/joint_states") >= states0 + 10, 10,
             "joint states after the stop")   # ... over at least 10 of its (best-effort) states
    after = probe.since("/joint_states", states0)
    held = np.array(after[-1][1].position)
    moving = [t for t, m in after if np.abs(np.array(m.position) - held).max() > 1e-12]
    latency = (max(moving) - stop_sent) if moving else 0.0
    print(f"\nstop: last changing joint state received {latency * 1000:.0f} ms after the stop")
    # The boom holds: the last states before the watch ended are one pose (the latency above is
    # a measurement, printed: on this shared machine its delivery time is not the sim's).
    assert len(after) - len(moving) >= 5
    refused = probe.status(probe.goal((30.0, 0.0, 5.0)))
    assert refused.level == DiagnosticStatus.ERROR and "stopped" in refused.message
    probe.pubs["/boom/resume"].publish(Empty())
    time.sleep(0.5)
    assert np.abs(probe.joint_state() - held).max() < 1e-12     # resume alone moves nothing
    future = sim_client.set_parameters([Parameter("time_scale", value=TIME_SCALE)])
    wait_for(future.done, 10, "time_scale")
    status = probe.status(probe.goal((30.0, 0.0, 5.0)))
    assert status.level == DiagnosticStatus.OK, status.message
    wait_for(lambda: np.abs(probe.joint_state() - held).max() > math.radians(0.5), 20,
             "motion after resume")


# ---- parameter file errors ----------------------------------------------------------------------
BAD_FILES = {
    "pso.particles": "pso:\n      particles: 1\n",
    "pso.w0": "pso:\n      w0: 1\n",
    "weights.energy": "weights:\n      energy: [0.5, 0.02, 0.002]\n",
    "collision.power_line_rule": "collision:\n      power_line_rule: nearest\n",
    "max_state_age": "max_state_age: -1.0\n",
}


def test_parameter_file_errors_exit_non_zero_naming_the_parameter(tmp_path):
    procs = {}
    for name, body in BAD_FILES.items():
        path = tmp_path / f"{name}.yaml"
        path.write_text("/**:\n  ros__parameters:\n    " + body)
        procs[name] = start("planner_node", "--ros-args", "--params-file", str(path))
    bad_pose = tmp_path / "pose.yaml"
    bad_pose.write_text("/**:\n  ros__parameters:\n    initial_pose_deg: [0.0, 0.0]\n")
    procs["initial_pose_deg"] = start("boom_sim_node", "--ros-args", "--params-file",
                                      str(bad_pose))
    try:
        for name, proc in procs.items():
            out, _ = proc.communicate(timeout=30)
            assert proc.returncode == 2, (name, out)
            assert name in out and "Traceback" not in out, out
    finally:
        terminate(list(procs.values()))
