"""planner_node: outlet goals in, collision-checked joint (and cylinder) trajectories out.

Topics (relative names, so ``-r __ns:=/truck_2`` moves them; QoS from ``ros/topics.py``)::

    sub  boom/goal               geometry_msgs/PointStamped       outlet goal in boom_base, z up
    sub  joint_states            sensor_msgs/JointState           slew + arms by name, any order
    sub  boom/obstacles          visualization_msgs/MarkerArray   CUBE/SPHERE/CYLINDER obstacles
    sub  boom/stop, boom/resume  std_msgs/Empty                   emergency stop / resume
    pub  boom/joint_trajectory   trajectory_msgs/JointTrajectory  the planned trajectory
    pub  boom/cylinder_commands  trajectory_msgs/JointTrajectory  cylinder_1..n: stroke (m),
                                                                  rod speed (m/s), effort = valve
                                                                  current (mA, sign = direction)
    pub  boom/plan_status        diagnostic_msgs/DiagnosticStatus one per goal (see below)
    pub  boom/markers            visualization_msgs/MarkerArray   boom, obstacles, goal, path

Obstacle markers (``boom/obstacles``): CUBE (size = scale), SPHERE (radius = scale.x / 2) and
CYLINDER (radius = scale.x / 2, length = scale.z, axis = local z) in ``frame_id`` (or an empty
frame) become FCL obstacles named ``marker/<ns>/<id>``, beside those of ``obstacles_file``.  ADD
adds or replaces, DELETE removes ``(ns, id)``, DELETEALL removes every marker obstacle.  The
clearance is read from the marker's ``text`` field as ``clearance=1.5`` (metres, surface to
surface); without it an obstacle gets ``collision.default_clearance``.

Plan status: ``level`` OK (planned and published), WARN (superseded by a newer goal or by a stop
before it finished: nothing published) or ERROR (refused or failed: nothing published);
``message`` says why; ``values``: ``goal_id`` (this node's counter), ``goal_stamp`` (the goal's
header stamp, ``sec.nanosec``: what a client matches its goal on), ``goal``, and for a plan
``position_error_m``, ``min_clearance_m``, ``plan_time_s``, ``iterations``, ``evaluations``,
``duration_s`` (motion time), ``latency_s`` (goal received to trajectory published).

Planning runs in a worker thread with one pending-goal slot: a new goal replaces a waiting one
and pre-empts the plan in progress (``Planner.plan(cancelled=...)``), so the latest goal wins and
nothing queues.  Subscriptions and the parameter services run in a ``MultiThreadedExecutor`` with
separate callback groups, so a stop is heard while the swarm runs.  Before the first goal the
worker builds the lattice for wound-in starts (``Planner.warm_up``, ~3 s; a goal that arrives
first stops it), so that the first such plan does not wait for it.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PointStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, Empty
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from boom_planner.config import ConfigError, PlannerConfig, config_from_params
from boom_planner.kinematics import joint_points, outlet
from boom_planner.planner import Planner
from boom_planner.scene import Obstacle, Scene, load_scene
from boom_planner.ros.messages import (cylinder_message, joint_vector, stamp_text,
                                      trajectory_message, update_marker_obstacles)
from boom_planner.ros.parameters import (StartupError, core_names, declare,
                                        declare_core_parameters)
from boom_planner.ros.spin import run_node
from boom_planner.ros.topics import publisher, subscription

NODE_NAME = "planner_node"
#: Re-plan when the boom moved more than this (rad, any joint) while the swarm ran.
DRIFT_TOLERANCE = math.radians(0.5)
#: Attempts at a plan whose start or scene changed under it before giving up.
MAX_ATTEMPTS = 3
#: Outlet-path points drawn in RViz.
PATH_MARKER_POINTS = 200


@dataclass
class Goal:
    id: int
    stamp: str
    xyz: np.ndarray
    received: float          # time.monotonic()


@dataclass
class JointStateSample:
    received: float          # time.monotonic()
    q: np.ndarray | None
    error: str


class PlannerNode(Node):
    """Plans outlet goals from the latest joint state; see the module docstring."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self._ready = False
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        # Registered before declaring (so declaring runs them too; they accept until ready).
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set_parameters)

        values = declare_core_parameters(self, read_only=lambda name: name.startswith("boom."))
        self.frame_id = declare(self, "frame_id", "boom_base", ParameterDescriptor(
            description="Frame of goals, obstacles and published motion", read_only=True))
        declare(self, "obstacles_file", "", ParameterDescriptor(
            description="Scene YAML with the site's obstacles ('' = none)"))
        declare(self, "max_state_age", 0.5, ParameterDescriptor(
            description="Goals are refused when the last joint state is older than this (s)",
            floating_point_range=[FloatingPointRange(from_value=0.01, to_value=60.0, step=0.0)]))
        declare(self, "seed", 0, ParameterDescriptor(
            description="Random seed of every plan (same state and goal, same plan)"))
        try:
            self._config = config_from_params(values)
        except ConfigError as exc:
            raise StartupError(f"parameter {exc.key}: {exc.reason}") from None
        self._file_scene = self._load_scene(self._config, self._param("obstacles_file"))
        self._marker_obstacles: dict[tuple[str, int], Obstacle] = {}
        self._planner = Planner(self._config, self._file_scene)
        self._scene_version = 0

        self._state: JointStateSample | None = None
        self._stopped = False
        self._pending: Goal | None = None
        self._latest_id = 0
        self._last_goal: np.ndarray | None = None
        self._last_path: np.ndarray | None = None
        self._shutdown = False

        goal_group = MutuallyExclusiveCallbackGroup()
        state_group = MutuallyExclusiveCallbackGroup()
        stop_group = MutuallyExclusiveCallbackGroup()
        self._traj_pub = publisher(self, JointTrajectory, "/boom/joint_trajectory")
        self._cyl_pub = publisher(self, JointTrajectory, "/boom/cylinder_commands")
        self._status_pub = publisher(self, DiagnosticStatus, "/boom/plan_status")
        self._marker_pub = publisher(self, MarkerArray, "/boom/markers")
        subscription(self, PointStamped, "/boom/goal", self._on_goal, callback_group=goal_group)
        subscription(self, JointState, "/joint_states", self._on_joint_state,
                     callback_group=state_group)
        subscription(self, MarkerArray, "/boom/obstacles", self._on_obstacles,
                     callback_group=state_group)
        subscription(self, Empty, "/boom/stop", self._on_stop, callback_group=stop_group)
        subscription(self, Empty, "/boom/resume", self._on_resume, callback_group=stop_group)
        self.create_timer(0.5, self._publish_markers, callback_group=state_group)
        self._worker = threading.Thread(target=self._work, name="planner", daemon=True)
        self._ready = True
        self._worker.start()
        self.get_logger().info(
            f"planning for {len(self._config.boom.joint_names)} joints, "
            f"{self._config.boom.reach:.1f} m reach, {len(self._file_scene)} scene obstacle(s); "
            f"cylinder commands {'on' if self._hydraulics else 'off (no hydraulics model)'}")

    # ---- parameters ------------------------------------------------------------------------
    @property
    def _hydraulics(self) -> Any:
        return getattr(self._config, "hydraulics", None)

    def _param(self, name: str) -> Any:
        return self.get_parameter(name).value

    def _load_scene(self, config: PlannerConfig, path: str) -> Scene:
        if not path:
            return Scene()
        try:
            return load_scene(path, config.collision.default_clearance,
                              config.collision.power_line_rule)
        except ConfigError as exc:
            raise StartupError(f"parameter obstacles_file: {exc}") from None

    def _on_set_parameters(self, params: list[Any]) -> SetParametersResult:
        """Validate the whole candidate parameter set; the old values stay on refusal."""
        if not self._ready:
            return SetParametersResult(successful=True)   # checked as a whole after declaring
        candidate = {name: self._param(name) for name in core_names()}
        changes = {p.name: p.value for p in params}
        candidate.update({k: v for k, v in changes.items() if k in candidate})
        try:
            config = config_from_params(candidate)
            if "obstacles_file" in changes:
                self._load_scene(config, changes["obstacles_file"])
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=f"{exc.key}: {exc.reason}")
        except StartupError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _after_set_parameters(self, params: list[Any]) -> None:
        if not self._ready:
            return
        config = config_from_params({name: self._param(name) for name in core_names()})
        scene = self._load_scene(config, self._param("obstacles_file"))
        with self._lock:
            self._config = config
            self._file_scene = scene
            self._rebuild_planner()
        self.get_logger().info("parameters changed: " + ", ".join(p.name for p in params))

    def _rebuild_planner(self) -> None:
        """New planner for the current config and scene (call with the lock held)."""
        scene = self._file_scene.merged(list(self._marker_obstacles.values()))
        self._planner = Planner(self._config, scene)
        self._scene_version += 1

    # ---- inputs ----------------------------------------------------------------------------
    def _on_joint_state(self, msg: JointState) -> None:
        try:
            q = joint_vector(msg.name, msg.position, self._config.boom.joint_names)
            sample = JointStateSample(time.monotonic(), q, "")
        except ValueError as exc:
            sample = JointStateSample(time.monotonic(), None, str(exc))
        with self._lock:
            self._state = sample

    def _on_obstacles(self, msg: MarkerArray) -> None:
        obstacles, changed, warnings = update_marker_obstacles(
            self._marker_obstacles, msg, self.frame_id, self._config.collision.default_clearance)
        for warning in warnings:
            self.get_logger().warning(warning)
        if changed:
            with self._lock:
                self._marker_obstacles = obstacles
                self._rebuild_planner()
            self.get_logger().info(f"{len(obstacles)} marker obstacle(s); scene now has "
                                   f"{len(self._planner.scene)}")
            self._publish_markers()

    def _on_stop(self, _msg: Empty) -> None:
        with self._lock:
            self._stopped = True
            dropped, self._pending = self._pending, None
        if dropped is not None:
            self._status(dropped, DiagnosticStatus.WARN, "cancelled by the emergency stop")
        self.get_logger().warning("EMERGENCY STOP: goals are refused until boom/resume")

    def _on_resume(self, _msg: Empty) -> None:
        with self._lock:
            was, self._stopped = self._stopped, False
        if was:
            self.get_logger().info("resumed: goals are accepted again")

    def _on_goal(self, msg: PointStamped) -> None:
        self._latest_id += 1
        goal = Goal(self._latest_id, stamp_text(msg.header.stamp),
                    np.array([msg.point.x, msg.point.y, msg.point.z], dtype=float),
                    time.monotonic())
        if self._stopped:
            return self._refuse(goal, "boom is stopped: goals are refused until boom/resume")
        if msg.header.frame_id != self.frame_id:
            return self._refuse(goal, f"goal frame '{msg.header.frame_id}' is not "
                                      f"'{self.frame_id}' (no transforms here)")
        if not np.all(np.isfinite(goal.xyz)):
            return self._refuse(goal, "goal has a non-finite coordinate")
        with self._wake:
            superseded, self._pending = self._pending, goal
            self._wake.notify()
        if superseded is not None:
            self._status(superseded, DiagnosticStatus.WARN, f"superseded by goal {goal.id}")

    # ---- planning worker -------------------------------------------------------------------
    def _work(self) -> None:
        began = time.monotonic()
        with self._lock:
            planner = self._planner
        if planner.warm_up(lambda: self._pending is not None or self._shutdown):
            self.get_logger().info(f"lattice for wound-in starts ready in "
                                   f"{time.monotonic() - began:.1f} s")
        while True:
            with self._wake:
                while self._pending is None and not self._shutdown:
                    self._wake.wait()
                if self._shutdown:
                    return
                goal, self._pending = self._pending, None
            try:
                self._plan_goal(goal)
            except Exception as exc:   # noqa: BLE001 - a bug must not kill the worker silently
                self.get_logger().error(f"goal {goal.id}: planning failed: {exc!r}")
                self._status(goal, DiagnosticStatus.ERROR, f"internal error: {exc!r}")

    def _current_start(self, goal: Goal) -> np.ndarray | str:
        """The start configuration, or why there is none."""
        with self._lock:
            state, planner = self._state, self._planner
        if state is None:
            return "no joint states received"
        age = time.monotonic() - state.received
        if age > self._param("max_state_age"):
            return (f"joint states are stale: last one {age:.2f} s old "
                    f"(max_state_age {self._param('max_state_age'):.2f} s)")
        if state.q is None:
            return f"joint states unusable: {state.error}"
        try:
            return planner.check_start(state.q)
        except ValueError as exc:
            return f"joint states outside the limits: {exc}"

    def _plan_goal(self, goal: Goal) -> None:
        def cancelled() -> bool:
            return self._latest_id != goal.id or self._stopped or self._shutdown

        for attempt in range(MAX_ATTEMPTS):
            if self._stopped:
                return self._status(goal, DiagnosticStatus.WARN, "cancelled by the emergency stop")
            start = self._current_start(goal)
            if isinstance(start, str):
                return self._refuse(goal, start)
            with self._lock:
                planner, version = self._planner, self._scene_version
            result = planner.plan(start, goal.xyz, seed=int(self._param("seed")),
                                  cancelled=cancelled)
            if cancelled():
                reason = ("cancelled by the emergency stop" if self._stopped else
                          f"superseded by goal {self._latest_id}")
                return self._status(goal, DiagnosticStatus.WARN, reason)
            if not result.success:
                return self._refuse(goal, result.message, result)
            moved = self._current_start(goal)
            with self._lock:
                same_scene = version == self._scene_version
            if same_scene and not isinstance(moved, str) and \
                    np.max(np.abs(moved - start)) <= DRIFT_TOLERANCE:
                return self._publish_plan(goal, result)
            self.get_logger().info(f"goal {goal.id}: "
                                   f"{'scene' if not same_scene else 'boom state'} changed while "
                                   f"planning; planning again ({attempt + 1}/{MAX_ATTEMPTS})")
        self._refuse(goal, "the boom or the scene kept changing while planning")

    def _publish_plan(self, goal: Goal, result: Any) -> None:
        if self._latest_id != goal.id or self._stopped:
            return self._status(goal, DiagnosticStatus.WARN, "superseded before publishing")
        stamp = self.get_clock().now().to_msg()
        traj = result.trajectory
        self._traj_pub.publish(trajectory_message(self._config, traj, stamp, self.frame_id))
        cylinders = cylinder_message(self._config, traj, stamp, self.frame_id)
        if cylinders is not None:
            self._cyl_pub.publish(cylinders)
        latency = time.monotonic() - goal.received
        self._last_goal = goal.xyz
        self._last_path = outlet(self._config.boom, traj.q)
        self._status(goal, DiagnosticStatus.OK, result.message, result,
                     duration_s=f"{traj.duration:.3f}", latency_s=f"{latency:.4f}",
                     cylinder_commands="yes" if cylinders is not None else "no")
        self.get_logger().info(
            f"goal {goal.id} {goal.xyz.round(3).tolist()}: {result.message}, "
            f"{traj.duration:.1f} s motion, planned in {result.plan_time:.3f} s "
            f"(latency {latency:.3f} s)")
        self._publish_markers()

    # ---- outputs ---------------------------------------------------------------------------
    def _refuse(self, goal: Goal, reason: str, result: Any = None) -> None:
        self.get_logger().warning(f"goal {goal.id} refused: {reason}")
        self._status(goal, DiagnosticStatus.ERROR, reason, result)

    def _status(self, goal: Goal, level: bytes, message: str, result: Any = None,
                **extra: str) -> None:
        values = {"goal_id": str(goal.id), "goal_stamp": goal.stamp,
                  "goal": " ".join(f"{v:.4f}" for v in goal.xyz)}
        if result is not None:
            if result.position_error is not None:
                values["position_error_m"] = f"{result.position_error:.6f}"
            if result.min_clearance is not None:
                values["min_clearance_m"] = f"{result.min_clearance:.4f}"
            values["plan_time_s"] = f"{result.plan_time:.4f}"
            values["iterations"] = str(result.iterations)
            values["evaluations"] = str(result.evaluations)
        values.update(extra)
        status = DiagnosticStatus(level=level, name=f"{self.get_name()}: goal {goal.id}",
                                  message=message, hardware_id=self.frame_id)
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        self._status_pub.publish(status)

    def _publish_markers(self) -> None:
        with self._lock:
            state, planner = self._state, self._planner
        stamp = self.get_clock().now().to_msg()
        markers = MarkerArray()
        markers.markers.append(Marker(action=Marker.DELETEALL))

        def marker(ns: str, mid: int, kind: int, rgba: tuple[float, ...]) -> Marker:
            m = Marker(ns=ns, id=mid, type=kind, action=Marker.ADD)
            m.header.frame_id, m.header.stamp = self.frame_id, stamp
            m.pose.orientation.w = 1.0
            m.color = ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
            markers.markers.append(m)
            return m

        fresh = state is not None and state.q is not None and \
            time.monotonic() - state.received <= self._param("max_state_age")
        if fresh:
            points = joint_points(self._config.boom, state.q)
            boom = marker("boom", 0, Marker.LINE_STRIP, (1.0, 0.6, 0.0, 1.0))
            boom.scale.x = 2.0 * self._config.boom.link_radius
            boom.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points]
        for k, obstacle in enumerate(planner.scene.obstacles):
            self._obstacle_markers(marker, k, obstacle)
        if self._last_goal is not None:
            g = marker("goal", 0, Marker.SPHERE, (0.0, 1.0, 0.0, 0.8))
            g.pose.position = Point(x=float(self._last_goal[0]), y=float(self._last_goal[1]),
                                    z=float(self._last_goal[2]))
            g.scale.x = g.scale.y = g.scale.z = 0.5
        if self._last_path is not None:
            path = marker("path", 0, Marker.LINE_STRIP, (0.2, 0.4, 1.0, 1.0))
            path.scale.x = 0.1
            step = max(1, len(self._last_path) // PATH_MARKER_POINTS)
            path.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))
                           for p in self._last_path[::step]]
        self._marker_pub.publish(markers)

    @staticmethod
    def _obstacle_markers(marker: Any, k: int, obstacle: Obstacle) -> None:
        """The obstacle (solid) and its clearance zone (translucent) as RViz markers."""
        if obstacle.kind in ("ground", "power_line"):
            line = marker("obstacles", k, Marker.LINE_LIST, (1.0, 0.0, 0.0, 1.0))
            if obstacle.kind == "ground":
                ends = [(-60.0, 0.0, obstacle.z), (60.0, 0.0, obstacle.z),
                        (0.0, -60.0, obstacle.z), (0.0, 60.0, obstacle.z)]
            else:
                ends = [tuple(obstacle.start), tuple(obstacle.end)]
            line.scale.x = 0.05
            line.points = [Point(x=float(a), y=float(b), z=float(c)) for a, b, c in ends]
            return
        kinds = {"box": Marker.CUBE, "sphere": Marker.SPHERE, "cylinder": Marker.CYLINDER}
        r = obstacle.rotation
        w = math.sqrt(max(0.0, 1.0 + r[0, 0] + r[1, 1] + r[2, 2])) / 2.0
        if w > 1e-6:
            quat = ((r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w),
                    (r[1, 0] - r[0, 1]) / (4 * w), w)
        else:   # 180 deg turn: axis from the largest diagonal element (good enough for RViz)
            axis = int(np.argmax(np.diag(r)))
            quat = tuple(1.0 if i == axis else 0.0 for i in range(3)) + (0.0,)
        for ns, pad, rgba in (("obstacles", 0.0, (0.8, 0.1, 0.1, 1.0)),
                              ("clearance", obstacle.clearance, (1.0, 0.3, 0.3, 0.25))):
            m = marker(ns, k, kinds[obstacle.kind], rgba)
            m.pose.position = Point(x=float(obstacle.position[0]), y=float(obstacle.position[1]),
                                    z=float(obstacle.position[2]))
            m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, \
                m.pose.orientation.w = (float(v) for v in quat)
            if obstacle.kind == "box":
                size = obstacle.size + 2.0 * pad
                m.scale.x, m.scale.y, m.scale.z = (float(v) for v in size)
            elif obstacle.kind == "sphere":
                m.scale.x = m.scale.y = m.scale.z = 2.0 * (obstacle.radius + pad)
            else:
                m.scale.x = m.scale.y = 2.0 * (obstacle.radius + pad)
                m.scale.z = obstacle.length + 2.0 * pad
            m.text = f"{obstacle.name} clearance={obstacle.clearance:g}"

    def destroy_node(self) -> None:
        with self._wake:
            self._shutdown = True
            self._wake.notify_all()
        if self._worker.is_alive():
            self._worker.join(timeout=2.0)
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """``ros2 run boom_planner planner_node``: exit 0 on SIGINT, 2 on bad parameters."""
    return run_node(NODE_NAME, PlannerNode, threads=3, args=args)


if __name__ == "__main__":
    sys.exit(main())
