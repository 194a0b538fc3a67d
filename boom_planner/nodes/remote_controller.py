"""remote_controller: the operator's remote as a command line.

::

    remote_controller --goal X Y Z [--frame boom_base] [--timeout S] [--tolerance M]
    remote_controller --script goals.yaml
    remote_controller --stop | --resume

``--goal`` waits until the planner is up (subscribed to ``boom/goal`` and publishing the boom in
``boom/markers``, which it does once it has fresh joint states) and the sim's outlet is heard,
publishes the goal (header stamp = now: the key the plan status is matched on), waits for that
goal's ``boom/plan_status`` and then for the outlet to settle (slower than ``--settle-speed``,
1 cm/s, for ``--settle-time`` 1 s, within ``--tolerance`` 0.05 m of the goal).  It prints the
real outlet's error against the goal, the plan time and the motion time.

``--script FILE.yaml``: goals one after the other, stopping at the first that fails::

    goals:
      - goal: [40.0, 5.0, 3.0]
      - goal: [30.0, -10.0, 8.0]
        frame: boom_base       # optional, default --frame
        timeout: 60.0          # optional, default --timeout
        tolerance: 0.1         # optional, default --tolerance

(a bare list of such entries works too).

Exit codes: 0 reached; 1 refused or failed by the planner (its status message is printed);
2 bad arguments; 3 superseded, no status, the outlet did not settle at the goal, or timeout.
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
from geometry_msgs.msg import PointStamped
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import remove_ros_args
from std_msgs.msg import Empty
from visualization_msgs.msg import MarkerArray

from boom_planner.ros.messages import stamp_text
from boom_planner.ros.topics import publisher, relative, subscription

NODE_NAME = "remote_controller"
EXIT_OK, EXIT_REFUSED, EXIT_USAGE, EXIT_FAILED = 0, 1, 2, 3
#: Nodes that must hear a stop.
STOP_LISTENERS = ("planner_node", "boom_sim_node")


class UsageError(Exception):
    """Bad command-line arguments or script (one line, exit 2)."""


@dataclass
class Outcome:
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
            lines.append(f"plan time {float(self.status['plan_time_s']):.3f} s, goal to "
                         f"trajectory {self.latency:.3f} s through DDS")
        if self.motion_time is not None:
            lines.append(f"motion time {self.motion_time:.1f} s (wall, until settled)")
        return "; ".join(lines)


class RemoteController(Node):
    """Goal / stop / resume publisher with the waits a remote needs (usable from tests)."""

    def __init__(self, name: str = NODE_NAME) -> None:
        super().__init__(name)
        self._goal_pub = publisher(self, PointStamped, "/boom/goal")
        self._stop_pub = publisher(self, Empty, "/boom/stop")
        self._resume_pub = publisher(self, Empty, "/boom/resume")
        self.statuses: list[DiagnosticStatus] = []
        self.outlets: list[tuple[float, np.ndarray]] = []
        self.planner_has_state = False
        subscription(self, DiagnosticStatus, "/boom/plan_status", self.statuses.append)
        subscription(self, PointStamped, "/boom/outlet", self._on_outlet)
        subscription(self, MarkerArray, "/boom/markers", self._on_markers)

    def _on_outlet(self, msg: PointStamped) -> None:
        self.outlets.append((time.monotonic(), np.array([msg.point.x, msg.point.y,
                                                         msg.point.z])))
        del self.outlets[:-500]

    def _on_markers(self, msg: MarkerArray) -> None:
        if any(m.ns == "boom" and m.action == m.ADD for m in msg.markers):
            self.planner_has_state = True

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
        """'' when the planner (with fresh joint states) and the sim are up, else what is not."""
        ok = self.spin_until(lambda: self._goal_pub.get_subscription_count() > 0
                             and self.planner_has_state and (self.outlets or not need_outlet),
                             timeout)
        if ok:
            return ""
        missing = []
        if self._goal_pub.get_subscription_count() == 0:
            missing.append("no planner subscribed to boom/goal")
        elif not self.planner_has_state:
            missing.append("the planner has no fresh joint states (no boom in boom/markers)")
        if need_outlet and not self.outlets:
            missing.append("no boom/outlet heard (is boom_sim_node running?)")
        return "; ".join(missing)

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

    def publish_goal(self, xyz: Sequence[float], frame: str = "boom_base") -> str:
        """Publish one goal now; returns its stamp key (``sec.nanosec``)."""
        msg = PointStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = frame
        msg.point.x, msg.point.y, msg.point.z = (float(v) for v in xyz)
        self._goal_pub.publish(msg)
        return stamp_text(msg.header.stamp)

    def status_of(self, stamp: str) -> DiagnosticStatus | None:
        for status in reversed(self.statuses):
            if any(v.key == "goal_stamp" and v.value == stamp for v in status.values):
                return status
        return None

    def go(self, xyz: Sequence[float], frame: str = "boom_base", timeout: float = 300.0,
           tolerance: float = 0.05, settle_speed: float = 0.01, settle_time: float = 1.0,
           ready_timeout: float = 30.0) -> Outcome:
        """Send a goal and wait for its status and the settled outlet."""
        began = time.monotonic()
        missing = self.wait_ready(ready_timeout)
        if missing:
            return Outcome(EXIT_FAILED, f"not ready: {missing}")
        goal = np.asarray(xyz, dtype=float)
        sent = time.monotonic()
        stamp = self.publish_goal(goal, frame)
        if not self.spin_until(lambda: self.status_of(stamp) is not None,
                               max(1.0, timeout - (sent - began))):
            return Outcome(EXIT_FAILED, "timeout: no plan status for the goal")
        status = self.status_of(stamp)
        values = {v.key: v.value for v in status.values}
        latency = time.monotonic() - sent
        if status.level == DiagnosticStatus.ERROR:
            return Outcome(EXIT_REFUSED, f"refused: {status.message}", values, latency=latency)
        if status.level != DiagnosticStatus.OK:
            return Outcome(EXIT_FAILED, f"not executed: {status.message}", values,
                           latency=latency)
        planned = time.monotonic()
        window = settle_time

        def settled() -> bool:
            if not self.outlets or self.outlets[-1][0] - planned < window:
                return False
            recent = [p for t, p in self.outlets if t >= self.outlets[-1][0] - window]
            moved = float(np.linalg.norm(recent[-1] - recent[0]))
            return moved < settle_speed * window and \
                float(np.linalg.norm(recent[-1] - goal)) <= tolerance

        ok = self.spin_until(settled, max(1.0, timeout - (planned - began)))
        position = self.outlets[-1][1] if self.outlets else None
        error = None if position is None else float(np.linalg.norm(position - goal))
        motion = time.monotonic() - planned
        if not ok:
            return Outcome(EXIT_FAILED, f"timeout: the outlet did not settle within "
                           f"{tolerance:g} m of the goal", values, position, error, motion,
                           latency)
        return Outcome(EXIT_OK, f"reached goal {values.get('goal_id', '?')}", values, position,
                       error, max(0.0, motion - window), latency)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:   # one line, exit 2
        raise UsageError(message)


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = _Parser(prog=NODE_NAME, description="Send outlet goals, stop or resume the boom.")
    action = parser.add_mutually_exclusive_group(required=True)
    action.add_argument("--goal", nargs=3, type=float, metavar=("X", "Y", "Z"),
                        help="outlet goal (m) in --frame")
    action.add_argument("--script", type=Path, help="YAML file with a list of goals")
    action.add_argument("--stop", action="store_true", help="emergency stop")
    action.add_argument("--resume", action="store_true", help="resume after a stop")
    parser.add_argument("--frame", default="boom_base", help="goal frame (default boom_base)")
    parser.add_argument("--timeout", type=float, default=300.0,
                        help="seconds per goal until settled (default 300)")
    parser.add_argument("--tolerance", type=float, default=0.05,
                        help="outlet within this of the goal counts as reached (m, 0.05)")
    parser.add_argument("--settle-speed", type=float, default=0.01,
                        help="settled below this outlet speed (m/s, 0.01)")
    parser.add_argument("--settle-time", type=float, default=1.0,
                        help="... for this long (s, 1.0)")
    args = parser.parse_args(argv)
    for name in ("timeout", "tolerance", "settle_speed", "settle_time"):
        value = getattr(args, name)
        if not math.isfinite(value) or value <= 0:
            raise UsageError(f"--{name.replace('_', '-')} must be a positive number")
    if args.goal is not None and not all(math.isfinite(v) for v in args.goal):
        raise UsageError("--goal needs three finite numbers")
    return args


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


def run(remote: RemoteController, args: argparse.Namespace,
        goals: list[dict[str, Any]]) -> int:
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
        return run(remote, args, goals)
    except (KeyboardInterrupt, ExternalShutdownException):
        return EXIT_FAILED
    finally:
        remote.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
