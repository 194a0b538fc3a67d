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

"""remote_controller: the operator's remote as a command line.

::

    remote_controller --goal X Y Z [--frame boom_base] [--timeout S] [--tolerance M]
    remote_controller --script goals.yaml
    remote_controller --jog VX VY VZ [--duration S] [--frame boom_base|boom_cylindrical]
    remote_controller --keyboard
    remote_controller --stop | --resume

``--goal`` waits until the planner says it is ready (its latched ``boom/planner_state``: fresh
joint states, not stopped) and the sim's outlet is heard, publishes the goal (header stamp =
now: the key the plan status is matched on), waits for that goal's ``boom/plan_status``, then
for the executor's report on the planned trajectory (``boom/execution``: ``finished``, or
``refused`` / ``aborted`` with the reason, said at once) and for the outlet to settle (slower
than ``--settle-speed``, 1 cm/s, for ``--settle-time`` 1 s, within ``--tolerance`` 0.05 m of the
goal).  A stop (``boom/stopped``) ends the wait at once.  It prints the real outlet's error
against the goal, the plan time and the motion time.

``--script FILE.yaml``: goals one after the other, stopping at the first that fails::

    goals:
      - goal: [40.0, 5.0, 3.0]
      - goal: [30.0, -10.0, 8.0]
        frame: boom_base       # optional, default --frame
        timeout: 60.0          # optional, default --timeout
        tolerance: 0.1         # optional, default --tolerance

(a bare list of such entries works too).

``--jog VX VY VZ`` streams one tip-jog command (``boom/jog``, ``--rate`` 20 Hz) for
``--duration`` s, then a zero one, and prints where the outlet went: in ``boom_base`` the outlet
velocity (m/s); in ``boom_cylindrical`` radial (m/s, out from the slewing axis), slew (deg/s)
and vertical (m/s).  ``--keyboard`` jogs interactively (see :data:`KEYBOARD_HELP`).

Exit codes: 0 reached; 1 refused by the planner (its status message is printed); 2 bad
arguments; 3 not executed (the boom refused or aborted it), stopped, superseded, no status, the
outlet did not settle at the goal, or timeout.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped, TwistStamped
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import remove_ros_args
from std_msgs.msg import Bool, Empty

from boom_planner.ros.messages import stamp_text
from boom_planner.ros.topics import publisher, relative, subscription

NODE_NAME = "remote_controller"
EXIT_OK, EXIT_REFUSED, EXIT_USAGE, EXIT_FAILED = 0, 1, 2, 3
#: Frames of a jog command (``boom_cylindrical``: radial linear.x, vertical linear.z, slew
#: angular.z about the slewing axis).
CYLINDRICAL = "boom_cylindrical"
JOG_FRAMES = ("boom_base", CYLINDRICAL)
#: s a one-shot remote keeps offering its goal after sending it (see RemoteController.linger).
GOAL_LINGER = 4.0
#: Nodes that must hear a stop.
STOP_LISTENERS = ("planner_node", "boom_sim_node")


class UsageError(Exception):
    """Bad command-line arguments or script (one line, exit 2)."""


@dataclass
class Outcome:
    """What became of a goal or jog: exit code, message and what was measured."""

    code: int
    message: str
    status: dict[str, str] = field(default_factory=dict)
    outlet: np.ndarray | None = None
    error: float | None = None
    motion_time: float | None = None
    latency: float | None = None

    def describe(self) -> str:
        lines = [self.message]
        if self.outlet is not None:
            lines.append(f"outlet at ({self.outlet[0]:.3f}, {self.outlet[1]:.3f}, "
                         f"{self.outlet[2]:.3f}) m, {self.error:.3f} m from the goal")
        if "plan_time_s" in self.status:
            lines.append(f"plan time {float(self.status['plan_time_s']):.3f} s")
        if "trajectory_stamp" in self.status and self.latency is not None:
            lines.append(f"goal to trajectory {self.latency:.3f} s through DDS")
        if self.motion_time is not None:
            lines.append(f"motion time {self.motion_time:.1f} s (wall, until settled)")
        return "; ".join(lines)


class RemoteController(Node):
    """Goal / jog / stop / resume publisher with the waits a remote needs (usable from tests)."""

    def __init__(self, name: str = NODE_NAME) -> None:
        super().__init__(name)
        self._goal_pub = publisher(self, PointStamped, "/boom/goal")
        self._jog_pub = publisher(self, TwistStamped, "/boom/jog")
        self._stop_pub = publisher(self, Empty, "/boom/stop")
        self._resume_pub = publisher(self, Empty, "/boom/resume")
        self.statuses: list[DiagnosticStatus] = []
        self.executions: list[DiagnosticStatus] = []
        self.outlets: list[tuple[float, np.ndarray]] = []
        self.planner_state: DiagnosticStatus | None = None
        self.stopped = False
        self._last_goal: float | None = None
        self._status_sub = subscription(self, DiagnosticStatus, "/boom/plan_status",
                                        self.statuses.append)
        self._execution_sub = subscription(self, DiagnosticStatus, "/boom/execution",
                                           self.executions.append)
        subscription(self, DiagnosticStatus, "/boom/planner_state", self._on_state)
        subscription(self, Bool, "/boom/stopped", self._on_stopped)
        subscription(self, PointStamped, "/boom/outlet", self._on_outlet)

    def _on_outlet(self, msg: PointStamped) -> None:
        self.outlets.append((time.monotonic(), np.array([msg.point.x, msg.point.y,
                                                         msg.point.z])))
        del self.outlets[:-500]

    def _on_state(self, msg: DiagnosticStatus) -> None:
        self.planner_state = msg

    def _on_stopped(self, msg: Bool) -> None:
        self.stopped = msg.data

    @property
    def planner_ready(self) -> bool:
        return self.planner_state is not None and self.planner_state.level == DiagnosticStatus.OK

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(self, timeout_sec=min(0.02, max(0.0, end - time.monotonic())))

    def spin_until(self, condition: Any, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > end:
                return False
            rclpy.spin_once(self, timeout_sec=0.02)
        return True

    def wait_ready(self, timeout: float = 30.0, need_outlet: bool = True) -> str:
        """'' when the planner says it is ready (its latched ``boom/planner_state``), the boom
        is not stopped (the latched ``boom/stopped``) and the sim is heard, else what is not.

        Stopped is asked of its own topic: after a resume the planner's state can say ready
        before ``boom/stopped`` says false, and a goal sent then found the stop still latched
        here and was given up as stopped (the shipped bad_inputs session, re-recorded after a
        resume).  This remote's readers of the answers must have matched their writers too
        (each endpoint pair matches on its own, and a volatile status published before the pair
        matched is lost: a goal sent then would wait for its plan status in vain); that the
        planner has matched this remote's readers is shown by its latched state having arrived."""
        ok = self.spin_until(lambda: self._goal_listeners_matched() and self.planner_ready
                             and not self.stopped and self._answers_matched(need_outlet)
                             and (self.outlets or not need_outlet),
                             timeout)
        if ok:
            return ""
        missing = []
        if not self._goal_listeners_matched():
            missing.append("no planner subscribed to boom/goal")
        elif self.planner_state is None:
            missing.append("no boom/planner_state from the planner")
        elif not self.planner_ready:
            missing.append(f"the planner is not ready: {self.planner_state.message}")
        elif self._status_sub.get_publisher_count() == 0:
            missing.append("the planner's boom/plan_status has not reached this remote")
        if self.stopped:
            missing.append("the boom is stopped (boom/stopped): send boom/resume")
        if need_outlet and not self.outlets:
            missing.append("no boom/outlet heard (is boom_sim_node running?)")
        elif need_outlet and self._execution_sub.get_publisher_count() == 0:
            missing.append("the sim's boom/execution has not reached this remote")
        return "; ".join(missing)

    def _answers_matched(self, need_execution: bool) -> bool:
        """The planner's plan-status writer (and the sim's execution writer) matched here."""
        return (self._status_sub.get_publisher_count() > 0
                and (not need_execution or self._execution_sub.get_publisher_count() > 0))

    def _goal_listeners_matched(self) -> bool:
        """Every subscriber of ``boom/goal`` on the graph is matched with the goal publisher
        (a recorder's alone is not enough: a goal sent before the planner's reader matched
        would be lost to it, the planner subscribes volatile)."""
        on_graph = self.get_subscriptions_info_by_topic(
            self.resolve_topic_name(relative("/boom/goal")))
        return len(on_graph) > 0 and self._goal_pub.get_subscription_count() >= len(on_graph)

    def _wait_listeners(self, publisher: Any, topic_name: str, timeout: float) -> list[str]:
        """Wait until the planner and the sim subscribe to ``topic_name``; who does."""
        def listeners() -> list[str]:
            return [i.node_name for i in self.get_subscriptions_info_by_topic(
                self.resolve_topic_name(topic_name))]
        self.spin_until(lambda: all(n in listeners() for n in STOP_LISTENERS), timeout)
        return listeners()

    def send_empty(self, which: str, timeout: float = 5.0) -> list[str]:
        """Publish stop or resume to whoever listens (waits for planner and sim); who heard."""
        publisher = self._stop_pub if which == "stop" else self._resume_pub
        name = relative(f"/boom/{which}")
        heard = self._wait_listeners(publisher, name, timeout)
        publisher.publish(Empty())
        publisher.wait_for_all_acked(Duration(seconds=2.0))
        return heard

    def linger(self) -> None:
        """Keep offering the goals sent (latched) until :data:`GOAL_LINGER` s after the last:
        Fast DDS may discover a new participant only at its next announcement (~3 s), so a
        recorder that was already running can match a one-shot remote late; it then still
        receives the goal from the publisher's history."""
        if self._last_goal is None:
            return
        self.spin_for(max(0.0, self._last_goal + GOAL_LINGER - time.monotonic()))
        self._goal_pub.wait_for_all_acked(Duration(seconds=2.0))

    def publish_goal(self, xyz: Sequence[float], frame: str = "boom_base") -> str:
        """Publish one goal now; returns its stamp key (``sec.nanosec``)."""
        self._last_goal = time.monotonic()
        msg = PointStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = frame
        msg.point.x, msg.point.y, msg.point.z = (float(v) for v in xyz)
        self._goal_pub.publish(msg)
        return stamp_text(msg.header.stamp)

    def publish_jog(self, linear: Sequence[float], angular: Sequence[float],
                    frame: str) -> None:
        msg = TwistStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = frame
        msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = (float(v) for v in linear)
        msg.twist.angular.x, msg.twist.angular.y, msg.twist.angular.z = (float(v)
                                                                         for v in angular)
        self._jog_pub.publish(msg)

    def status_of(self, stamp: str) -> DiagnosticStatus | None:
        for status in reversed(self.statuses):
            if any(v.key == "goal_stamp" and v.value == stamp for v in status.values):
                return status
        return None

    def execution_of(self, trajectory_stamp: str) -> DiagnosticStatus | None:
        """The latest execution event of the trajectory stamped ``trajectory_stamp``."""
        for event in reversed(self.executions):
            if any(v.key == "trajectory_stamp" and v.value == trajectory_stamp
                   for v in event.values):
                return event
        return None

    def go(self, xyz: Sequence[float], frame: str = "boom_base", timeout: float = 300.0,
           tolerance: float = 0.05, settle_speed: float = 0.01, settle_time: float = 1.0,
           ready_timeout: float = 30.0) -> Outcome:
        """Send a goal; wait for its plan status, then for the executor's word on its
        trajectory (``boom/execution``: finished, refused or aborted) and the settled outlet.

        Without an executor that reports (no publisher of ``boom/execution``), the settled
        outlet alone says reached.  A stop ends the wait at once.
        """
        began = time.monotonic()
        missing = self.wait_ready(ready_timeout)
        if missing:
            return Outcome(EXIT_FAILED, f"not ready: {missing}")
        goal = np.asarray(xyz, dtype=float)
        sent = time.monotonic()
        stamp = self.publish_goal(goal, frame)
        if not self.spin_until(lambda: self.status_of(stamp) is not None or self.stopped,
                               max(1.0, timeout - (sent - began))):
            return Outcome(EXIT_FAILED, "timeout: no plan status for the goal")
        status = self.status_of(stamp)
        if status is None:
            return Outcome(EXIT_FAILED, "stopped: the boom was stopped (boom/stopped)")
        values = {v.key: v.value for v in status.values}
        latency = time.monotonic() - sent
        if status.level == DiagnosticStatus.ERROR:
            return Outcome(EXIT_REFUSED, f"refused: {status.message}", values)
        if status.level != DiagnosticStatus.OK:
            return Outcome(EXIT_FAILED, f"not executed: {status.message}", values)
        planned = time.monotonic()
        trajectory = values.get("trajectory_stamp", "")
        reported = self.count_publishers(relative("/boom/execution")) > 0
        window = settle_time

        def outcome_event() -> DiagnosticStatus | None:
            event = self.execution_of(trajectory) if reported else None
            if event is None:
                return None
            kind = {v.key: v.value for v in event.values}.get("event")
            return event if kind in ("refused", "aborted", "finished") else None

        def settled() -> bool:
            if not self.outlets or self.outlets[-1][0] - planned < window:
                return False
            recent = [p for t, p in self.outlets if t >= self.outlets[-1][0] - window]
            moved = float(np.linalg.norm(recent[-1] - recent[0]))
            return moved < settle_speed * window and \
                float(np.linalg.norm(recent[-1] - goal)) <= tolerance

        def over() -> bool:
            if self.stopped:
                return True
            event = outcome_event()
            if event is not None and {v.key: v.value for v in event.values}.get(
                    "event") != "finished":
                return True
            return (event is not None or not reported) and settled()

        ok = self.spin_until(over, max(1.0, timeout - (planned - began)))
        position = self.outlets[-1][1] if self.outlets else None
        error = None if position is None else float(np.linalg.norm(position - goal))
        motion = time.monotonic() - planned
        event = outcome_event()
        kind = "" if event is None else {v.key: v.value for v in event.values}.get("event")
        if self.stopped:
            return Outcome(EXIT_FAILED, "stopped: the boom was stopped during the motion",
                           values, position, error, motion, latency)
        if kind == "refused":
            return Outcome(EXIT_FAILED, f"not executed: the boom refused the trajectory: "
                           f"{event.message}", values, position, error, latency=latency)
        if kind == "aborted":
            return Outcome(EXIT_FAILED, f"aborted: {event.message}", values, position, error,
                           motion, latency)
        if not ok:
            return Outcome(EXIT_FAILED, f"timeout: the outlet did not settle within "
                           f"{tolerance:g} m of the goal", values, position, error, motion,
                           latency)
        how = "" if reported else " (outlet settled; the executor reports no execution)"
        return Outcome(EXIT_OK, f"reached goal {values.get('goal_id', '?')}{how}", values,
                       position, error, max(0.0, motion - window), latency)

    def jog(self, linear: Sequence[float], angular: Sequence[float], frame: str,
            duration: float, rate: float = 20.0, ready_timeout: float = 30.0) -> Outcome:
        """Stream one jog command for ``duration`` s, then a zero twist; wait for rest."""
        missing = self.wait_ready(ready_timeout)
        if missing:
            return Outcome(EXIT_FAILED, f"not ready: {missing}")
        start = self.outlets[-1][1]
        began = time.monotonic()
        refused = len(self.statuses)
        while time.monotonic() - began < duration and not self.stopped:
            self.publish_jog(linear, angular, frame)
            self.spin_for(1.0 / rate)
            errors = [s for s in self.statuses[refused:] if s.level == DiagnosticStatus.ERROR]
            if errors:
                return Outcome(EXIT_REFUSED, errors[-1].message)
        self.publish_jog((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), frame)

        def resting() -> bool:
            recent = [p for t, p in self.outlets if t >= time.monotonic() - 0.5]
            return len(recent) > 2 and float(np.linalg.norm(recent[-1] - recent[0])) < 0.005
        self.spin_until(resting, 30.0)
        end = self.outlets[-1][1]
        moved = end - start
        return Outcome(EXIT_OK if not self.stopped else EXIT_FAILED,
                       f"jogged {float(np.linalg.norm(moved)):.3f} m: outlet from "
                       f"({start[0]:.3f}, {start[1]:.3f}, {start[2]:.3f}) to "
                       f"({end[0]:.3f}, {end[1]:.3f}, {end[2]:.3f}) m"
                       + (" (stopped)" if self.stopped else ""))


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:   # one line, exit 2
        raise UsageError(message)


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = _Parser(prog=NODE_NAME, description="Send outlet goals, stop or resume the boom.")
    action = parser.add_mutually_exclusive_group(required=True)
    action.add_argument("--goal", nargs=3, type=float, metavar=("X", "Y", "Z"),
                        help="outlet goal (m) in --frame")
    action.add_argument("--script", type=Path, help="YAML file with a list of goals")
    action.add_argument("--jog", nargs=3, type=float, metavar=("VX", "VY", "VZ"),
                        help="tip jog for --duration s: in boom_base the outlet velocity (m/s); "
                             "with --frame boom_cylindrical radial (m/s), slew (deg/s), "
                             "vertical (m/s)")
    action.add_argument("--keyboard", action="store_true",
                        help="interactive tip jog from the keyboard (needs a terminal)")
    action.add_argument("--stop", action="store_true", help="emergency stop")
    action.add_argument("--resume", action="store_true", help="resume after a stop")
    parser.add_argument("--frame", default="boom_base",
                        help="goal or jog frame (default boom_base; jog also boom_cylindrical)")
    parser.add_argument("--duration", type=float, default=2.0,
                        help="seconds of --jog (default 2)")
    parser.add_argument("--rate", type=float, default=20.0,
                        help="jog commands per second (default 20)")
    parser.add_argument("--timeout", type=float, default=300.0,
                        help="seconds per goal until settled (default 300)")
    parser.add_argument("--tolerance", type=float, default=0.05,
                        help="outlet within this of the goal counts as reached (m, 0.05)")
    parser.add_argument("--settle-speed", type=float, default=0.01,
                        help="settled below this outlet speed (m/s, 0.01)")
    parser.add_argument("--settle-time", type=float, default=1.0,
                        help="... for this long (s, 1.0)")
    args = parser.parse_args(argv)
    for name in ("timeout", "tolerance", "settle_speed", "settle_time", "duration", "rate"):
        value = getattr(args, name)
        if not math.isfinite(value) or value <= 0:
            raise UsageError(f"--{name.replace('_', '-')} must be a positive number")
    if args.goal is not None and not all(math.isfinite(v) for v in args.goal):
        raise UsageError("--goal needs three finite numbers")
    if args.jog is not None and not all(math.isfinite(v) for v in args.jog):
        raise UsageError("--jog needs three finite numbers")
    if (args.jog is not None or args.keyboard) and args.frame not in JOG_FRAMES:
        raise UsageError(f"--frame of a jog must be one of {', '.join(JOG_FRAMES)}")
    return args


def jog_twist(values: Sequence[float], frame: str) -> tuple[tuple[float, ...],
                                                            tuple[float, ...]]:
    """(linear, angular) of ``--jog VX VY VZ`` in ``frame`` (see ``--help``)."""
    vx, vy, vz = (float(v) for v in values)
    if frame == CYLINDRICAL:
        return (vx, 0.0, vz), (0.0, 0.0, math.radians(vy))
    return (vx, vy, vz), (0.0, 0.0, 0.0)


def read_script(path: Path, args: argparse.Namespace) -> list[dict[str, Any]]:
    """The goals of a script file, with defaults filled in; UsageError naming the entry."""
    try:
        document = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise UsageError(f"cannot read {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise UsageError(f"{path} is not valid YAML: {str(exc).splitlines()[0]}") from None
    entries = document.get("goals") if isinstance(document, dict) else document
    if not isinstance(entries, list) or not entries:
        raise UsageError(f"{path}: expected a non-empty list of goals (goals: [{{goal: "
                         f"[x, y, z]}}, ...])")
    goals = []
    for i, entry in enumerate(entries):
        where = f"{path}: goals[{i}]"
        if not isinstance(entry, dict) or "goal" not in entry:
            raise UsageError(f"{where}: expected a mapping with 'goal: [x, y, z]'")
        xyz = entry["goal"]
        if not (isinstance(xyz, list) and len(xyz) == 3 and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in xyz)):
            raise UsageError(f"{where}.goal: expected three finite numbers, got {xyz!r}")
        unknown = set(entry) - {"goal", "frame", "timeout", "tolerance"}
        if unknown:
            raise UsageError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
        goals.append({"xyz": [float(v) for v in xyz],
                      "frame": str(entry.get("frame", args.frame)),
                      "timeout": float(entry.get("timeout", args.timeout)),
                      "tolerance": float(entry.get("tolerance", args.tolerance))})
    return goals


KEYBOARD_HELP = """tip jog from the keyboard (boom_cylindrical: the two sticks of a boom remote)
  w / s   outlet out / in          a / d   slew left / right
  r / f   outlet up / down         + / -   speed up / down
  space   stop                     q       quit (the boom brakes to rest)
hold a key (auto-repeat keeps the command alive); released for 0.5 s = stop"""
#: s without a key press after which the keyboard commands zero (a key's auto-repeat is faster).
KEY_HOLD = 0.5


@dataclass
class KeyboardTeleop:
    """Keys to jog commands in ``boom_cylindrical``, like teleop_twist_keyboard: each key sets
    a direction at the current speed; without a key for :data:`KEY_HOLD` s the command is zero.
    """

    speed: float = 0.3             # m/s radial and vertical
    slew_rate: float = math.radians(2.0)
    linear: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    last_key: float = -math.inf

    MOVES = {"w": (1, 0, 0), "s": (-1, 0, 0), "r": (0, 0, 1), "f": (0, 0, -1),
             "a": (0, 1, 0), "d": (0, -1, 0)}
    STEP = 1.25
    MAX_SPEED = 1.0

    def press(self, key: str, now: float) -> bool:
        """Handle one key at ``now`` (monotonic s); False when it asks to quit."""
        if key == "q":
            self.linear, self.angular = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
            return False
        if key in ("+", "="):
            self.speed = min(self.MAX_SPEED, self.speed * self.STEP)
            self.slew_rate *= self.STEP
        elif key == "-":
            self.speed /= self.STEP
            self.slew_rate /= self.STEP
        elif key == " ":
            self.linear, self.angular = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        elif key in self.MOVES:
            radial, slew, vertical = self.MOVES[key]
            self.linear = (radial * self.speed, 0.0, vertical * self.speed)
            self.angular = (0.0, 0.0, slew * self.slew_rate)
            self.last_key = now
        return True

    def command(self, now: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
        if now - self.last_key > KEY_HOLD:
            return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        return self.linear, self.angular


def keyboard_jog(remote: RemoteController, rate: float) -> int:
    """``--keyboard``: read keys from the terminal, stream jog commands at ``rate``."""
    import select
    import termios
    import tty
    if not sys.stdin.isatty():
        print(f"{NODE_NAME}: error: --keyboard needs a terminal on stdin", file=sys.stderr)
        return EXIT_USAGE
    missing = remote.wait_ready()
    if missing:
        print(f"not ready: {missing}", file=sys.stderr)
        return EXIT_FAILED
    print(KEYBOARD_HELP, flush=True)
    teleop = KeyboardTeleop()
    saved = termios.tcgetattr(sys.stdin)
    try:
        tty.setcbreak(sys.stdin.fileno())
        running = True
        while running and not remote.stopped:
            ready, _, _ = select.select([sys.stdin], [], [], 1.0 / rate)
            if ready:
                running = teleop.press(sys.stdin.read(1), time.monotonic())
            linear, angular = teleop.command(time.monotonic())
            remote.publish_jog(linear, angular, CYLINDRICAL)
            remote.spin_for(0.0)
            print(f"\rspeed {teleop.speed:.2f} m/s, slew {math.degrees(teleop.slew_rate):.1f} "
                  f"deg/s  ", end="", flush=True)
        remote.publish_jog((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), CYLINDRICAL)
    finally:
        termios.tcsetattr(sys.stdin, termios.TCSADRAIN, saved)
        print()
    if remote.stopped:
        print("stopped (boom/stopped)", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def run(remote: RemoteController, args: argparse.Namespace,
        goals: list[dict[str, Any]]) -> int:
    if args.keyboard:
        return keyboard_jog(remote, args.rate)
    if args.jog is not None:
        linear, angular = jog_twist(args.jog, args.frame)
        outcome = remote.jog(linear, angular, args.frame, args.duration, args.rate)
        print(outcome.describe(), file=sys.stdout if outcome.code == 0 else sys.stderr)
        return outcome.code
    if args.stop or args.resume:
        which = "stop" if args.stop else "resume"
        heard = remote.send_empty(which)
        missing = [n for n in STOP_LISTENERS if n not in heard]
        print(f"{which} sent; heard by {', '.join(heard) or 'nobody'}"
              + (f" (not seen: {', '.join(missing)})" if missing else ""))
        return EXIT_OK if not missing else EXIT_FAILED
    code = EXIT_OK
    for i, goal in enumerate(goals):
        outcome = remote.go(goal["xyz"], goal["frame"], goal["timeout"], goal["tolerance"],
                            args.settle_speed, args.settle_time)
        prefix = f"goal {i + 1}/{len(goals)} {goal['xyz']}: " if len(goals) > 1 else ""
        print(prefix + outcome.describe(), file=sys.stdout if outcome.code == 0 else sys.stderr)
        code = outcome.code
        if code != EXIT_OK:
            break
    return code


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    try:
        args = parse_args(remove_ros_args(argv)[1:])
        goals = read_script(args.script, args) if args.script else \
            ([{"xyz": args.goal, "frame": args.frame, "timeout": args.timeout,
               "tolerance": args.tolerance}] if args.goal else [])
    except UsageError as exc:
        print(f"{NODE_NAME}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    rclpy.init(args=argv)
    remote = RemoteController()
    try:
        code = run(remote, args, goals)
        remote.linger()
        return code
    except (KeyboardInterrupt, ExternalShutdownException):
        return EXIT_FAILED
    finally:
        remote.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
