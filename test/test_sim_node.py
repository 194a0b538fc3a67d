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

"""boom_sim_node over real rclpy and DDS: bounds, replacement, execution events, dead-man, stop
state, QoS, shutdown.

The installed ``boom_sim_node`` runs as a subprocess on the session's random ROS domain
(``conftest.py``); a probe node spun in a background thread (its own rclpy context) commands it
and records what it publishes.  Commands that must come from another process (a publisher to kill
with ``kill -9``, a 100 000-point trajectory that would stall the probe while it is built) are
published by a child Python process (``PUBLISHER``).  Every wait has a deadline.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import PointStamped  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Bool, Empty  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from boom_planner.config import default_config_path, load_config  # noqa: E402
from boom_planner.kinematics import outlet  # noqa: E402
from boom_planner.nodes.boom_sim_node import MAX_TICK, peek_trajectory  # noqa: E402
from boom_planner.ros.messages import cylinder_names, stamp_text, to_duration  # noqa: E402
from boom_planner.ros.topics import TOPICS  # noqa: E402
from ros_probe import interrupted  # noqa: E402

pytestmark = pytest.mark.ros

CONFIG = load_config(default_config_path())
NAMES = list(CONFIG.boom.joint_names)
CYLINDERS = cylinder_names(CONFIG.boom.n_arms)
TIME_SCALE = 10.0
POSE_DEG = [0.0, 60.0, 150.0, 170.0, 180.0, 180.0]     # deployed, outlet 22 m up
POSE = np.deg2rad(POSE_DEG)
DEAD_MAN_TIMEOUT = 1.0

#: A command publisher in a process of its own.  stdin: one JSON object {"topics": {topic:
#: {"names", "t", "positions", "velocities", "effort"}}, "stamp_ahead": s, "lease": s or null,
#: "subscribers": n}; it waits for n matched subscriptions per topic, publishes every topic with
#: one header stamp (now + stamp_ahead), prints "sent <sec.nanosec>" and stays alive.
PUBLISHER = r"""
import json, sys, time
import rclpy
from rclpy.duration import Duration
from rclpy.qos import LivelinessPolicy, QoSProfile, ReliabilityPolicy
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
spec = json.loads(sys.stdin.readline())
rclpy.init()
node = rclpy.create_node("test_command_source")
qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
if spec["lease"] is not None:
    qos.liveliness = LivelinessPolicy.AUTOMATIC
    qos.liveliness_lease_duration = Duration(seconds=spec["lease"])
pubs = {topic: node.create_publisher(JointTrajectory, topic, qos) for topic in spec["topics"]}
end = time.monotonic() + 30
while any(p.get_subscription_count() < spec["subscribers"] for p in pubs.values()):
    assert time.monotonic() < end, "no subscriber"
    time.sleep(0.01)
stamp = (node.get_clock().now() + Duration(seconds=spec["stamp_ahead"])).to_msg()
for topic, half in spec["topics"].items():
    msg = JointTrajectory(joint_names=half["names"])
    msg.header.stamp = stamp
    n = len(half["t"])
    for k in range(n):
        p = JointTrajectoryPoint(positions=half["positions"][k])
        if half.get("velocities"):
            p.velocities = half["velocities"][k]
        if half.get("effort"):
            p.effort = half["effort"][k]
        sec = int(half["t"][k])
        p.time_from_start.sec, p.time_from_start.nanosec = sec, int((half["t"][k] - sec) * 1e9)
        msg.points.append(p)
    pubs[topic].publish(msg)
print(f"sent {stamp.sec}.{stamp.nanosec:09d}", flush=True)
while True:
    time.sleep(1.0)
"""


def wait_for(condition, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timeout after {timeout} s waiting for {what}")
        time.sleep(0.01)


def rss_kib(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError("no VmRSS")


def values(status: DiagnosticStatus) -> dict[str, str]:
    return {v.key: v.value for v in status.values}


def stamp_seconds(text: str) -> float:
    sec, nanosec = text.split(".")
    return int(sec) + int(nanosec) * 1e-9


class Probe(Node):
    """Records joint states (a default-QoS subscription), outlet, execution events, stop state."""

    def __init__(self, context: Context) -> None:
        super().__init__("test_sim_probe", context=context)
        self.lock = threading.Lock()
        self.states: list[tuple[float, JointState]] = []
        self.events: list[DiagnosticStatus] = []
        self.stopped: list[bool] = []
        self.outlets: list[PointStamped] = []
        # Created the usual way (reliable, depth 10), as an integrator would (REP 2003).
        self.create_subscription(JointState, "joint_states", self._state, 10)
        # For gaps: deep enough that no state is lost while the test process is busy.
        self.stamps: list[float] = []
        self.create_subscription(JointState, "joint_states", self._stamp, QoSProfile(
            depth=2000, reliability=ReliabilityPolicy.RELIABLE))
        self.create_subscription(PointStamped, "boom/outlet", self._outlet, 10)
        self.create_subscription(DiagnosticStatus, "boom/execution", self._event,
                                 TOPICS["/boom/execution"].subscribe)
        self.create_subscription(Bool, "boom/stopped", self._stopped,
                                 TOPICS["/boom/stopped"].subscribe)
        self.traj = self.create_publisher(JointTrajectory, "boom/joint_trajectory",
                                          TOPICS["/boom/joint_trajectory"].qos)
        self.cyl = self.create_publisher(JointTrajectory, "boom/cylinder_commands",
                                         TOPICS["/boom/cylinder_commands"].qos)
        self.stop = self.create_publisher(Empty, "boom/stop", TOPICS["/boom/stop"].qos)
        self.resume = self.create_publisher(Empty, "boom/resume", TOPICS["/boom/resume"].qos)
        self.stopped_pub = self.create_publisher(Bool, "boom/stopped", TOPICS["/boom/stopped"].qos)

    def _state(self, msg: JointState) -> None:
        with self.lock:
            self.states.append((time.monotonic(), msg))

    def _stamp(self, msg: JointState) -> None:
        with self.lock:
            self.stamps.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)

    def _outlet(self, msg: PointStamped) -> None:
        with self.lock:
            self.outlets.append(msg)

    def _event(self, msg: DiagnosticStatus) -> None:
        with self.lock:
            self.events.append(msg)

    def _stopped(self, msg: Bool) -> None:
        with self.lock:
            self.stopped.append(msg.data)

    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def q(self) -> np.ndarray:
        wait_for(lambda: len(self.states) > 0, 20, "joint states")
        with self.lock:
            msg = self.states[-1][1]
        return np.array([msg.position[list(msg.name).index(n)] for n in NAMES])

    def states_since(self, index: int) -> list[tuple[float, JointState]]:
        with self.lock:
            return list(self.states[index:])

    def events_of(self, key: str) -> list[DiagnosticStatus]:
        with self.lock:
            return [e for e in self.events if values(e)["trajectory_stamp"] == key]

    def event(self, key: str, kind: str, timeout: float = 20.0) -> DiagnosticStatus:
        def find():
            return next((e for e in self.events_of(key) if values(e)["event"] == kind), None)
        wait_for(lambda: find() is not None, timeout, f"{kind} of trajectory {key}")
        return find()

    def send(self, t: np.ndarray, q: np.ndarray, stamp: float | None = None,
             cylinders: bool = True) -> str:
        """Publish a trajectory (both halves in cylinder mode); its key."""
        qd = np.gradient(q, t, axis=0) if t.size > 1 else np.zeros_like(q)
        header_stamp = self.get_clock().now().to_msg() if stamp is None else \
            rclpy.time.Time(nanoseconds=int(stamp * 1e9)).to_msg()
        joints = trajectory(NAMES, t, q, qd)
        joints.header.stamp = header_stamp
        if cylinders:
            half = cylinder_half(t, q, qd)
            half.header.stamp = header_stamp
            self.cyl.publish(half)
        self.traj.publish(joints)
        return stamp_text(header_stamp)


def trajectory(names, t, positions, velocities=None, effort=None) -> JointTrajectory:
    msg = JointTrajectory(joint_names=list(names))
    for k in range(len(t)):
        p = JointTrajectoryPoint(positions=[float(v) for v in positions[k]],
                                 time_from_start=to_duration(float(t[k])))
        if velocities is not None:
            p.velocities = [float(v) for v in velocities[k]]
        if effort is not None:
            p.effort = [float(v) for v in effort[k]]
        msg.points.append(p)
    return msg


def cylinder_half(t, q, qd) -> JointTrajectory:
    cyl = CONFIG.hydraulics.cylinder_trajectory(t, q, qd)
    return trajectory(CYLINDERS, t, cyl.stroke, cyl.rod_speed, cyl.valve_current)


def ramp(q_from, q_to, duration: float, n: int = 101) -> tuple[np.ndarray, np.ndarray]:
    """Times and positions of a straight joint move with a cosine speed profile."""
    t = np.linspace(0.0, duration, n)
    s = 0.5 - 0.5 * np.cos(np.pi * t / duration)
    return t, np.asarray(q_from) + np.outer(s, np.asarray(q_to) - np.asarray(q_from))


def hermite(q_from, v_from, q_to, duration: float, n: int = 201) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    """Times and positions of a cubic from ``q_from`` at velocity ``v_from`` to rest at
    ``q_to``."""
    t = np.linspace(0.0, duration, n)
    s = (t / duration)[:, None]
    return t, ((2 * s ** 3 - 3 * s ** 2 + 1) * q_from + (s ** 3 - 2 * s ** 2 + s) * duration
               * v_from + (-2 * s ** 3 + 3 * s ** 2) * q_to)


def reference_at(t: np.ndarray, q: np.ndarray, tau: float) -> np.ndarray:
    return np.array([np.interp(tau, t, q[:, j]) for j in range(q.shape[1])])


def positions(msg: JointState) -> np.ndarray:
    return np.array([msg.position[list(msg.name).index(n)] for n in NAMES])


def start_sim(*params: str, log: Path | None = None) -> subprocess.Popen:
    args = ["boom_sim_node", "--ros-args", "-p", f"time_scale:={TIME_SCALE}",
            "-p", f"initial_pose_deg:={POSE_DEG}", "-p", f"dead_man_timeout:={DEAD_MAN_TIMEOUT}"]
    for p in params:
        args += ["-p", p]
    out = open(log, "w+") if log is not None else subprocess.PIPE
    proc = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, text=True)
    proc.log_path = log
    return proc


def terminate(proc: subprocess.Popen) -> int:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def wait_sim_ready(probe: Probe, proc: subprocess.Popen, cylinders: bool = True) -> None:
    """The sim publishes states and events, and hears the probe's commands."""
    n0 = len(probe.states)
    wait_for(lambda: proc.poll() is not None or (
        len(probe.states) > n0 + 2
        and probe.traj.get_subscription_count() >= 1
        and (not cylinders or probe.cyl.get_subscription_count() >= 1)
        and probe.count_publishers("boom/execution") >= 1), 30, "the sim")
    assert proc.poll() is None, "the sim exited"


def command_source(spec: dict) -> tuple[subprocess.Popen, str]:
    """A child process publishing ``spec`` (see PUBLISHER); (process, key)."""
    proc = subprocess.Popen([sys.executable, "-c", PUBLISHER], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdin.write(json.dumps(spec) + "\n")
    proc.stdin.flush()
    line = proc.stdout.readline()
    assert line.startswith("sent "), line + proc.stderr.read() if proc.poll() is not None else line
    return proc, line.split()[1]


def halves(t, q) -> dict:
    qd = np.gradient(q, t, axis=0)
    cyl = CONFIG.hydraulics.cylinder_trajectory(t, q, qd)
    return {
        "boom/joint_trajectory": {"names": NAMES, "t": t.tolist(), "positions": q.tolist(),
                                  "velocities": qd.tolist()},
        "boom/cylinder_commands": {"names": CYLINDERS, "t": t.tolist(),
                                   "positions": cyl.stroke.tolist(),
                                   "velocities": cyl.rod_speed.tolist(),
                                   "effort": cyl.valve_current.tolist()},
    }


@pytest.fixture(scope="module")
def probe():
    context = Context()
    rclpy.init(context=context)
    node = Probe(context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        yield node
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        thread.join(timeout=2)


@pytest.fixture(scope="module")
def sim(probe, tmp_path_factory):
    """A cylinder-mode sim shared by the module; every test leaves it at rest and resumed."""
    log = tmp_path_factory.mktemp("sim") / "boom_sim_node.log"
    proc = start_sim(log=log)
    try:
        wait_sim_ready(probe, proc)
        yield proc
    finally:
        terminate(proc)


def moving_start(probe: Probe, delta_deg, duration: float = 40.0) -> tuple[str, np.ndarray,
                                                                           np.ndarray]:
    """Send a move from the boom's pose by ``delta_deg``; (key, t, q) once it started."""
    here = probe.q()
    t, q = ramp(here, here + np.deg2rad(delta_deg), duration)
    key = probe.send(t, q)
    started = probe.event(key, "started")
    assert started.level == DiagnosticStatus.OK
    return key, t, q


def at_rest(probe: Probe, since: int, count: int = 10) -> bool:
    states = probe.states_since(since)
    if len(states) < count:
        return False
    q = np.array([positions(m) for _, m in states[-count:]])
    return bool(np.abs(np.diff(q, axis=0)).max() < 1e-9)


# ---- QoS and bounds ---------------------------------------------------------------------------
def test_default_qos_subscriber_receives_joint_states(probe, sim):
    n0 = len(probe.states)
    wait_for(lambda: len(probe.states) >= n0 + 10, 10, "joint states on a depth-10 subscription")
    assert list(probe.states[-1][1].name) == NAMES


def test_peek_reads_stamp_and_point_count_from_the_cdr_bytes():
    msg = trajectory(NAMES, np.arange(7) * 0.1, np.zeros((7, 6)))
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1797410000, 123456789
    msg.header.frame_id = "odd"
    assert peek_trajectory(serialize_message(msg)) == (1797410000, 123456789, 7)
    assert peek_trajectory(serialize_message(JointTrajectory())) == (0, 0, 0)
    with pytest.raises(ValueError):
        peek_trajectory(serialize_message(msg)[:20])


def test_empty_trajectory_holds_and_the_sim_lives_on(probe, sim):
    old, _, _ = moving_start(probe, [20.0, 5.0, 0.0, 0.0, 0.0, 0.0])
    moving = len(probe.states)
    wait_for(lambda: np.abs(positions(probe.states[-1][1])
                            - positions(probe.states[moving - 1][1])).max() > math.radians(0.3),
             10, "the boom moving")
    for publisher, names in ((probe.cyl, CYLINDERS), (probe.traj, NAMES)):
        msg = JointTrajectory(joint_names=names)
        msg.header.stamp = probe.get_clock().now().to_msg()
        publisher.publish(msg)
        key = stamp_text(msg.header.stamp)
        finished = probe.event(key, "finished")
        assert [values(e)["event"] for e in probe.events_of(key)] == \
            ["accepted", "started", "finished"]
        assert finished.level == DiagnosticStatus.OK
    assert values(probe.event(old, "aborted"))["reason"] == "replaced"
    n0 = len(probe.states)
    wait_for(lambda: at_rest(probe, n0), 10, "the boom at rest")
    assert sim.poll() is None


def test_a_stalled_sim_says_how_much_simulated_motion_it_lost(probe, sim):
    """A sim process held longer than one tick may integrate (``MAX_TICK``) while a trajectory
    runs, as a loaded machine's scheduler can hold it (here SIGSTOP), loses the excess of
    simulated time, and its boom is then behind the time-aligned reference and catches up; it
    says so, with how long it stalled and how much motion was lost (time_scale x the excess)."""
    def stalls() -> list[str]:
        return [line for line in sim.log_path.read_text(errors="replace").splitlines()
                if "control loop stalled" in line]

    key, _, _ = moving_start(probe, [10.0, 0.0, 0.0, 0.0, 0.0, 0.0], duration=20.0)
    before = len(stalls())                  # (a loaded machine may have stalled it already)
    held = MAX_TICK + 1.0
    sim.send_signal(signal.SIGSTOP)
    try:
        time.sleep(held)
    finally:
        sim.send_signal(signal.SIGCONT)
    wait_for(lambda: len(stalls()) > before, 10, "the stall warning")
    line = stalls()[before]
    stalled = float(re.search(r"stalled ([0-9.]+) s", line).group(1))
    lost = float(re.search(r"([0-9.]+) s of simulated motion lost", line).group(1))
    assert held - 0.05 <= stalled <= held + 2.0, line
    assert lost == pytest.approx((stalled - MAX_TICK) * TIME_SCALE, abs=0.11), line
    wait_for(lambda: {values(e)["event"] for e in probe.events_of(key)} &
             {"finished", "aborted"}, 60, "the move's end")
    n0 = len(probe.states)
    wait_for(lambda: at_rest(probe, n0), 20, "the boom at rest")


def test_huge_trajectory_refused_without_stalling_joint_states(probe, sim):
    here = probe.q()
    n = 100_000
    t = np.arange(n) * 0.01
    q = np.tile(here, (n, 1))
    spec = {"topics": {"boom/joint_trajectory": {
        "names": NAMES, "t": t.tolist(), "positions": q.tolist()}}, "stamp_ahead": 0.0,
        "lease": None, "subscribers": 1}
    rss_before = rss_kib(sim.pid)
    n0, s0 = len(probe.states), len(probe.stamps)
    source, key = command_source(spec)
    try:
        refused = probe.event(key, "refused", timeout=60)
        assert values(refused)["reason"] == "too_long" and "100000 points" in refused.message
        assert refused.level == DiagnosticStatus.ERROR
        wait_for(lambda: len(probe.states) >= n0 + 25, 10, "joint states after it")
        with probe.lock:
            stamps = probe.stamps[s0:]
        gap = float(np.diff(stamps).max())
        rss_after = rss_kib(sim.pid)
        print(f"\n100 000 points: refused, largest joint-state gap {gap * 1000:.0f} ms, "
              f"sim RSS {rss_before} -> {rss_after} KiB")
        # 20 ms nominally, 40-420 ms measured on the shared 2-core machine while the child
        # builds and sends 7 MB; before, the sim parsed the message for 4-5 s.
        assert gap < 1.0
        assert rss_after - rss_before < 50_000
    finally:
        source.kill()
        source.wait()


def test_out_of_limit_command_is_refused_whole_never_clipped(probe, sim):
    here = probe.q()
    target = here.copy()
    target[0] = math.radians(300.0)
    t, q = ramp(here, target, 60.0)
    n0 = len(probe.states)
    key = probe.send(t, q)
    refused = probe.event(key, "refused")
    assert values(refused)["reason"] == "limits"
    assert "slew_joint" in refused.message and "300.00 deg" in refused.message
    wait_for(lambda: len(probe.states) >= n0 + 25, 10, "joint states")
    assert not [e for e in probe.events_of(key) if values(e)["event"] == "started"]
    assert np.abs(probe.q() - here).max() < 1e-9


# ---- execution events -------------------------------------------------------------------------
def test_execution_events_in_order_with_their_values(probe, sim):
    here = probe.q()
    target = here + np.deg2rad([6.0, 2.0, -3.0, 0.0, 0.0, 0.0])
    t, q = ramp(here, target, 8.0, n=41)
    key = probe.send(t, q)
    finished = probe.event(key, "finished")
    events = probe.events_of(key)
    assert [values(e)["event"] for e in events] == ["accepted", "started", "finished"]
    accepted, started = values(events[0]), values(events[1])
    assert accepted["source"] == "cylinders" and accepted["time_scale"] == "10"
    assert float(accepted["duration_s"]) == pytest.approx(8.0)
    assert stamp_seconds(started["starts_at"]) >= stamp_seconds(key)
    assert events[0].name == f"boom_sim_node: trajectory {key}"
    assert events[0].hardware_id == "boom_base"
    v = values(finished)
    measured = np.array([float(x) for x in v["outlet"].split()])
    error = np.linalg.norm(measured - outlet(CONFIG.boom, target))
    assert float(v["outlet_error_m"]) == pytest.approx(error, abs=1e-3)
    assert float(v["outlet_error_m"]) < 0.05
    assert float(v["joint_error_deg"]) < 0.2
    n_outlets = len(probe.outlets)
    wait_for(lambda: len(probe.outlets) >= n_outlets + 2, 10, "the outlet at rest")
    tip = probe.outlets[-1].point
    assert np.linalg.norm(measured - (tip.x, tip.y, tip.z)) < 1e-3

    stale = probe.send(t[:2], np.tile(target, (2, 1)), stamp=probe.now() - 10.0)
    assert values(probe.event(stale, "refused"))["reason"] == "stale"
    far = target + np.deg2rad([0.0, 10.0, 0.0, 0.0, 0.0, 0.0])
    offset = probe.send(t, np.tile(far, (t.size, 1)))
    refused = probe.event(offset, "refused")
    assert values(refused)["reason"] == "start_offset" and "arm_1_joint" in refused.message


def test_stop_aborts_then_stopped_is_refused_until_resume(probe, sim):
    key, _, _ = moving_start(probe, [-15.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    stopped0 = len(probe.stopped)
    probe.stop.publish(Empty())
    aborted = probe.event(key, "aborted")
    assert values(aborted)["reason"] == "stop" and aborted.level == DiagnosticStatus.WARN
    wait_for(lambda: True in probe.stopped[stopped0:], 10, "boom/stopped true")
    here = probe.q()
    t, q = ramp(here, here, 5.0, n=11)
    refused = probe.event(probe.send(t, q), "refused")
    assert values(refused)["reason"] == "stopped"
    probe.resume.publish(Empty())
    wait_for(lambda: False in probe.stopped[stopped0:], 10, "boom/stopped false")
    assert probe.event(probe.send(t, q), "finished").level == DiagnosticStatus.OK


def test_a_stop_echo_heard_after_the_resume_does_not_stop_the_sim_again(probe, sim):
    """Another node's boom/stopped true, the echo of the stop, heard after the operator's
    resume (a busy node's late echo, written after the resume) leaves the resumed sim running:
    the command decides.  (It stopped the sim again, which then refused the planner's plans
    while the planner said ready.)  The echo's node is matched before the resume: discovering
    a new participant took over 3 s (the echo window) in a loaded CI run, and an echo heard
    that long after the last command is a state report the sim rightly stops on."""
    stopped0 = len(probe.stopped)
    probe.stop.publish(Empty())
    wait_for(lambda: True in probe.stopped[stopped0:], 10, "boom/stopped true")
    context = Context()
    rclpy.init(context=context)
    late = rclpy.create_node("late_stop_echo", context=context)
    try:
        echo = late.create_publisher(Bool, "boom/stopped", TOPICS["/boom/stopped"].qos)
        wait_for(lambda: echo.get_subscription_count() >= 2, 20, "the echo's publisher matched")
        probe.resume.publish(Empty())
        wait_for(lambda: False in probe.stopped[stopped0:], 10, "the sim's boom/stopped false")
        echo.publish(Bool(data=True))                   # the late echo of the stop
        assert echo.wait_for_all_acked(Duration(seconds=10.0))   # the sim has heard it
        here = probe.q()
        t, q = ramp(here, here, 5.0, n=11)
        key = probe.send(t, q)
        wait_for(lambda: {values(e)["event"] for e in probe.events_of(key)} &
                 {"finished", "refused"}, 30, "the sim's answer")
        refused = [e for e in probe.events_of(key) if values(e)["event"] == "refused"]
        assert not refused, refused[0].message
    finally:
        late.destroy_node()
        rclpy.try_shutdown(context=context)
        probe.resume.publish(Empty())       # (a failure here leaves no stopped sim behind)


# ---- dead-man ---------------------------------------------------------------------------------
def test_dead_man_kill9_of_the_command_source_stops_the_boom_in_time(probe, sim):
    here = probe.q()
    t, q = ramp(here, here + np.deg2rad([40.0, 10.0, 0.0, 0.0, 0.0, 0.0]), 60.0, n=241)
    # The sim has two matched subscriptions per topic for a publisher with a lease (data and
    # watch).
    source, key = command_source({"topics": halves(t, q), "stamp_ahead": 0.0, "lease": 0.5,
                                  "subscribers": 2})
    try:
        print(f"\ndead-man coverage at acceptance: "
              f"{values(probe.event(key, 'accepted'))['dead_man']}")
        probe.event(key, "started")
        moving = len(probe.states)
        wait_for(lambda: np.abs(positions(probe.states[-1][1])
                                - positions(probe.states[moving - 1][1])).max()
                 > math.radians(0.5), 10, "the boom moving")
        killed = time.monotonic()
        os.kill(source.pid, signal.SIGKILL)
        source.wait()
        n0 = len(probe.states)
        aborted = probe.event(key, "aborted", timeout=10)
        assert values(aborted)["reason"] == "dead_man"
        assert aborted.level == DiagnosticStatus.ERROR
        wait_for(lambda: at_rest(probe, n0, 25), 10, "the boom at rest")
        states = probe.states_since(n0)
        q_rest = positions(states[-1][1])
        changing = [at for at, m in states if np.abs(positions(m) - q_rest).max() > 1e-9]
        rest_after = (max(changing) if changing else killed) - killed
        print(f"\ndead-man: aborted {len(probe.events_of(key))} events, at rest "
              f"{rest_after * 1000:.0f} ms after kill -9 (dead_man_timeout "
              f"{DEAD_MAN_TIMEOUT} s)")
        assert rest_after < DEAD_MAN_TIMEOUT + 0.1      # + one DDS delivery of the last state
        assert np.abs(q_rest - q[-1]).max() > math.radians(5.0)    # stopped on the way
    finally:
        if source.poll() is None:
            source.kill()
            source.wait()
    # A restarted source takes over the boom at rest.
    here = probe.q()
    t, q = ramp(here, here + np.deg2rad([3.0, 0.0, 0.0, 0.0, 0.0, 0.0]), 6.0, n=31)
    source, key = command_source({"topics": halves(t, q), "stamp_ahead": 0.0, "lease": 0.5,
                                  "subscribers": 2})
    try:
        assert probe.event(key, "finished").level == DiagnosticStatus.OK
    finally:
        source.kill()
        source.wait()


# ---- replacement (joints mode: the positions are the reference's) -----------------------------
def test_future_stamp_replaces_at_the_stamp_with_continuous_positions(probe, sim, tmp_path):
    terminate(sim)          # two sims would both answer: the shared one ends here
    proc = start_sim("command_source:=joints", log=tmp_path / "joints.log")
    try:
        wait_sim_ready(probe, proc, cylinders=False)
        here = probe.q()
        t1, q1 = ramp(here, here + np.deg2rad([30.0, 8.0, 0.0, 0.0, 0.0, 0.0]), 30.0)
        first = probe.send(t1, q1, cylinders=False)
        starts1 = stamp_seconds(values(probe.event(first, "started"))["starts_at"])
        handover = probe.now() + 0.6
        # The new trajectory starts where the old reference is at the handover, with its
        # velocity (as the planner plans it).
        tau_h = (handover - starts1) * TIME_SCALE
        q_h = reference_at(t1, q1, tau_h)
        v_h = np.gradient(q1, t1, axis=0)[int(round(tau_h / (t1[1] - t1[0])))]
        t2, q2 = hermite(q_h, v_h, here + np.deg2rad([-5.0, 12.0, 0.0, 0.0, 0.0, 0.0]), 20.0)
        n0 = len(probe.states)
        second = probe.send(t2, q2, stamp=handover, cylinders=False)
        accepted = values(probe.event(second, "accepted"))
        assert stamp_seconds(accepted["starts_at"]) == pytest.approx(handover, abs=1e-6)
        started = probe.event(second, "started", timeout=10)
        switched = stamp_seconds(values(started)["starts_at"])
        assert handover <= switched < handover + 0.05
        assert values(probe.event(first, "aborted"))["reason"] == "replaced"
        wait_for(lambda: len(probe.states) > n0 + 40, 10, "joint states after the switch")
        # Each joint state is stamped with the time it is the state of: until the switch the
        # boom is where the first reference is, after it where the second one is.  Both agree
        # at the handover, so no deviation here means no jump at the switch.
        errors = []
        for _, m in probe.states_since(n0):
            at = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            expected = reference_at(t1, q1, (at - starts1) * TIME_SCALE) if at < switched \
                else reference_at(t2, q2, (at - handover) * TIME_SCALE)
            errors.append(np.abs(positions(m) - expected).max())
        print(f"\nreplacement: largest deviation from the references over "
              f"{len(errors)} joint states around the switch: "
              f"{math.degrees(max(errors)):.4f} deg")
        assert max(errors) < math.radians(0.05)
        assert probe.event(second, "finished", timeout=30).level == DiagnosticStatus.OK
    finally:
        assert terminate(proc) == 0


# ---- stop state and shutdown ------------------------------------------------------------------
def test_latched_stop_state_survives_a_sim_restart(probe, sim, tmp_path):
    terminate(sim)
    first = start_sim(log=tmp_path / "first.log")
    try:
        wait_sim_ready(probe, first)
        stopped0 = len(probe.stopped)
        probe.stopped_pub.publish(Bool(data=True))      # what the planner latches on a stop
        probe.stop.publish(Empty())
        wait_for(lambda: True in probe.stopped[stopped0:], 10, "the sim's boom/stopped true")
    finally:
        assert terminate(first) == 0
    stopped0 = len(probe.stopped)
    second = start_sim(log=tmp_path / "second.log")
    try:
        wait_sim_ready(probe, second)
        # It reads the latched true and says so (main's sim came up un-stopped, silent).
        wait_for(lambda: True in probe.stopped[stopped0:], 10, "the new sim's boom/stopped true")
        here = probe.q()
        t, q = ramp(here, here, 5.0, n=11)
        refused = probe.event(probe.send(t, q), "refused")
        assert values(refused)["reason"] == "stopped"
        probe.stopped_pub.publish(Bool(data=False))
        probe.resume.publish(Empty())
        wait_for(lambda: False in probe.stopped[stopped0:], 10, "boom/stopped false")
        assert probe.event(probe.send(t, q), "finished").level == DiagnosticStatus.OK
    finally:
        assert terminate(second) == 0


@pytest.mark.parametrize("signals", [1, 2])
def test_sigint_exits_0_without_traceback(probe, sim, signals):
    terminate(sim)
    proc = start_sim()
    try:
        wait_sim_ready(probe, proc)
        here = probe.q()
        t, q = ramp(here, here + np.deg2rad([10.0, 0, 0, 0, 0, 0]), 30.0)
        probe.event(probe.send(t, q), "started")        # interrupted mid-motion
    finally:
        out = interrupted(proc, signals)
    assert proc.returncode == 0, out
    assert "traceback" not in out.lower() and "exception" not in out.lower(), out
