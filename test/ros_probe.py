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

"""A test client for the real nodes: records topics, publishes inputs, starts node processes.

Used by the integration tests (``pytest.mark.ros``) that drive ``planner_node`` and
``boom_sim_node`` as a remote controller or a site model would; every wait has a deadline and
waits on messages, never on a blind sleep.
"""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped, TwistStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from boom_planner.config import default_config_path, load_config
from boom_planner.ros.topics import TOPICS

CONFIG = load_config(default_config_path())
NAMES = list(CONFIG.boom.joint_names)
RECORDED = {"/boom/plan_status": DiagnosticStatus, "/boom/execution": DiagnosticStatus,
            "/boom/planner_state": DiagnosticStatus, "/boom/joint_trajectory": JointTrajectory,
            "/boom/cylinder_commands": JointTrajectory, "/joint_states": JointState,
            "/boom/outlet": PointStamped, "/boom/stopped": Bool, "/boom/markers": MarkerArray}
PUBLISHED = {"/boom/goal": PointStamped, "/boom/jog": TwistStamped, "/boom/stop": Empty,
             "/boom/resume": Empty, "/boom/obstacles": MarkerArray, "/joint_states": JointState}


def wait_for(condition: Callable[[], Any], timeout: float, what: str) -> Any:
    end = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > end:
            raise AssertionError(f"timeout after {timeout} s waiting for {what}")
        time.sleep(0.01)


def values(status: DiagnosticStatus) -> dict[str, str]:
    return {v.key: v.value for v in status.values}


def seconds(text: str) -> float:
    sec, _, nanosec = text.partition(".")
    return int(sec) + int(nanosec) * 1e-9


def state_msg(q: Any, names: list[str] | None = None) -> JointState:
    msg = JointState()
    msg.name = list(names or NAMES)
    msg.position = [float(v) for v in q]
    return msg


def reference(msg: JointTrajectory, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity of a JointTrajectory message at its time ``tau``."""
    t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
    q = np.array([p.positions for p in msg.points])
    qd = np.array([p.velocities for p in msg.points])
    return (np.array([np.interp(tau, t, q[:, j]) for j in range(q.shape[1])]),
            np.array([np.interp(tau, t, qd[:, j]) for j in range(q.shape[1])]))


def positions(msg: JointState, names: list[str] = NAMES) -> np.ndarray:
    return np.array([msg.position[list(msg.name).index(n)] for n in names])


class Probe(Node):
    """Records :data:`RECORDED` (with arrival times) under a namespace and publishes inputs."""

    def __init__(self, ns: str = "", name: str = "test_probe") -> None:
        super().__init__(name)
        self.ns = ns
        self.lock = threading.Lock()
        self.rx: dict[str, list[tuple[float, Any]]] = {}
        self.subs: dict[str, Any] = {}
        for topic, kind in RECORDED.items():
            self.rx[topic] = []

            def store(msg: Any, topic: str = topic) -> None:
                with self.lock:
                    self.rx[topic].append((time.monotonic(), msg))
            # A reliable subscription where the table allows it, so that nothing is lost.
            spec = TOPICS[topic]
            qos = spec.qos if spec.qos.durability == spec.subscribe.durability else spec.subscribe
            self.subs[topic] = self.create_subscription(kind, ns + topic, store, qos)
        self.pubs = {topic: self.create_publisher(kind, ns + topic, TOPICS[topic].qos)
                     for topic, kind in PUBLISHED.items()}
        #: Published on ``joint_states`` at 50 Hz when set, stamped now unless ``state_age``
        #: (s, negative: from the future) dates it.
        self.state: JointState | None = None
        self.state_age = 0.0
        self.create_timer(0.02, self._publish_state)

    def _publish_state(self) -> None:
        state = self.state
        if state is not None:
            now = self.get_clock().now().nanoseconds * 1e-9 - self.state_age
            state.header.stamp.sec = int(now)
            state.header.stamp.nanosec = int((now - int(now)) * 1e9)
            self.pubs["/joint_states"].publish(state)

    def count(self, topic: str) -> int:
        with self.lock:
            return len(self.rx[topic])

    def since(self, topic: str, index: int = 0) -> list[tuple[float, Any]]:
        with self.lock:
            return list(self.rx[topic][index:])

    def last(self, topic: str) -> Any:
        with self.lock:
            return self.rx[topic][-1][1] if self.rx[topic] else None

    def now_msg(self) -> Any:
        return self.get_clock().now().to_msg()

    def goal(self, xyz: Any, frame: str = "boom_base") -> str:
        msg = PointStamped()
        msg.header.stamp = self.now_msg()
        msg.header.frame_id = frame
        msg.point.x, msg.point.y, msg.point.z = (float(v) for v in xyz)
        self.pubs["/boom/goal"].publish(msg)
        return f"{msg.header.stamp.sec}.{msg.header.stamp.nanosec:09d}"

    def jog(self, linear: Any, angular: Any = (0.0, 0.0, 0.0), frame: str = "boom_base") -> None:
        msg = TwistStamped()
        msg.header.stamp = self.now_msg()
        msg.header.frame_id = frame
        msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = (float(v) for v in linear)
        msg.twist.angular.x, msg.twist.angular.y, msg.twist.angular.z = (float(v)
                                                                         for v in angular)
        self.pubs["/boom/jog"].publish(msg)

    def status(self, stamp: str, timeout: float = 20.0) -> DiagnosticStatus:
        def find() -> DiagnosticStatus | None:
            for _, s in reversed(self.since("/boom/plan_status")):
                if values(s).get("goal_stamp") == stamp:
                    return s
            return None
        return wait_for(find, timeout, f"plan status of goal {stamp}")

    def execution(self, trajectory_stamp: str, event: str, timeout: float = 30.0
                  ) -> DiagnosticStatus:
        def find() -> DiagnosticStatus | None:
            for _, s in self.since("/boom/execution"):
                v = values(s)
                if v.get("trajectory_stamp") == trajectory_stamp and v.get("event") == event:
                    return s
            return None
        return wait_for(find, timeout, f"execution event {event} of {trajectory_stamp}")

    def trajectory(self, stamp: str) -> JointTrajectory:
        def find() -> JointTrajectory | None:
            for _, m in self.since("/boom/joint_trajectory"):
                if f"{m.header.stamp.sec}.{m.header.stamp.nanosec:09d}" == stamp:
                    return m
            return None
        return wait_for(find, 10.0, f"the joint trajectory stamped {stamp}")

    def joint_state(self) -> np.ndarray:
        wait_for(lambda: self.count("/joint_states"), 10, "joint states")
        return positions(self.last("/joint_states"))

    def ready(self, timeout: float = 30.0) -> None:
        """Until the planner's latched state says ready and it is :meth:`answering`."""
        wait_for(lambda: any(s.level == DiagnosticStatus.OK
                             for _, s in self.since("/boom/planner_state")[-1:]),
                 timeout, "the planner's state to be ready")
        self.answering(timeout)

    def answering(self, timeout: float = 10.0) -> None:
        """Until this probe's goals reach a planner and its plan statuses reach this probe.

        Each endpoint pair matches on its own: the latched state can arrive while this probe's
        plan-status reader has not matched the planner's (volatile) writer yet, and a status
        published then is lost.  (That the planner's side has matched this probe's readers is
        shown by its latched state having arrived: :meth:`ready` waits for it first.)
        """
        wait_for(lambda: self.pubs["/boom/goal"].get_subscription_count() > 0
                 and self.subs["/boom/plan_status"].get_publisher_count() > 0,
                 timeout, "the planner's goal subscription and plan-status publisher")


class Spinner:
    """rclpy initialised once per test module, with a :class:`Probe` spun in a thread."""

    def __init__(self, ns: str = "") -> None:
        rclpy.init()
        self.probe = Probe(ns)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.probe)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def close(self) -> None:
        self.executor.shutdown()
        self.probe.destroy_node()
        rclpy.try_shutdown()
        self.thread.join(timeout=2)


def start(*cmd: str, name: str) -> subprocess.Popen:
    """A node process logging to a file in the temp dir (a full pipe would block it); the
    file's path is the process's ``log_path`` (see :func:`log_lines`)."""
    path = Path(os.environ.get("TMPDIR", "/tmp")) / f"{name}_{os.getpid()}.log"
    proc = subprocess.Popen(list(cmd), stdout=open(path, "w+"), stderr=subprocess.STDOUT,
                            text=True)
    proc.log_path = path
    return proc


def log_lines(proc: subprocess.Popen, *containing: str, last: int = 20) -> str:
    """The last ``last`` lines of a :func:`start` ed node's log that contain any of
    ``containing`` (every line when none is given): what an assertion message shows of the
    node's side of a failure."""
    lines = [line for line in proc.log_path.read_text(errors="replace").splitlines()
             if not containing or any(text in line for text in containing)]
    return "\n".join(lines[-last:])


def at_rest(probe: Probe, window: int = 10) -> bool:
    """The last ``window`` joint states the probe received all have every joint still."""
    states = probe.since("/joint_states")[-window:]
    return len(states) == window and all(np.max(np.abs(m.velocity)) < 1e-4 for _, m in states)


def jog_for(probe: Probe, seconds_: float, linear: Any, angular: Any = (0.0, 0.0, 0.0),
            frame: str = "boom_base", rate: float = 20.0) -> tuple[float, float, list[float]]:
    """Stream one jog command for ``seconds_`` at ``rate``, as a held lever does; (monotonic
    time of the first command, of the last, the gaps between consecutive commands)."""
    began = last = time.monotonic()
    gaps = []
    while time.monotonic() - began < seconds_:
        probe.jog(linear, angular, frame)
        time.sleep(1.0 / rate)
        now = time.monotonic()
        gaps.append(now - last)
        last = now
    return began, last, gaps


def jog_interruptions(planner: subprocess.Popen) -> int:
    """How many jogs a :func:`start` ed planner's log says it stopped or ended so far."""
    return len(log_lines(planner, "jog stopped", "jog ended", last=10 ** 6).splitlines())


def interrupted(proc: subprocess.Popen, signals: int) -> str:
    """Send ``signals`` SIGINTs 50 ms apart (two Ctrl-C, ``timeout -s INT`` and launch both
    sending) and return the node's output once it exited (killed after 15 s)."""
    try:
        for _ in range(signals):
            proc.send_signal(signal.SIGINT)
            time.sleep(0.05)
        out, _ = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return out


def terminate(*processes: subprocess.Popen) -> list[int]:
    """SIGINT, then wait (kill after 10 s); the exit codes.  A process that had to be killed
    has its log's end printed (with the stacks it wrote 5 s after the signal: where it hung)."""
    for p in processes:
        if p.poll() is None:
            p.send_signal(2)
    codes = []
    for p in processes:
        try:
            codes.append(p.wait(timeout=10))
        except subprocess.TimeoutExpired:
            p.kill()
            codes.append(p.wait())
            print(f"{p.args[0]} was killed 10 s after SIGINT; its log ends:\n"
                  + log_lines(p, last=80))
    return codes
