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

"""planner_node: outlet goals and tip jog in, collision-checked joint (and cylinder) commands out.

Topics (relative names, so ``-r __ns:=/truck_2`` moves them; QoS from ``ros/topics.py``)::

    sub  boom/goal               geometry_msgs/PointStamped       outlet goal in boom_base, z up
    sub  boom/jog                geometry_msgs/TwistStamped       single-lever tip jog
    sub  joint_states            sensor_msgs/JointState           slew + arms by name, any order
    sub  boom/obstacles          visualization_msgs/MarkerArray   CUBE/SPHERE/CYLINDER obstacles
    sub  boom/stop, boom/resume  std_msgs/Empty                   emergency stop / resume
    sub  boom/stopped            std_msgs/Bool (latched)          the stop state, read at start-up
    sub  boom/execution          diagnostic_msgs/DiagnosticStatus what the executor did
    pub  boom/joint_trajectory   trajectory_msgs/JointTrajectory  the planned trajectory
    pub  boom/cylinder_commands  trajectory_msgs/JointTrajectory  cylinder_1..n: stroke (m),
                                                                  rod speed (m/s), effort = valve
                                                                  current (mA, sign = direction)
    pub  boom/plan_status        diagnostic_msgs/DiagnosticStatus one per goal (see below)
    pub  boom/planner_state      diagnostic_msgs/DiagnosticStatus latched: ready/planning/...
    pub  boom/stopped            std_msgs/Bool (latched)          this node's stop state
    pub  boom/markers            visualization_msgs/MarkerArray   boom, obstacles, goal, path

Plan status: ``level`` OK (planned and published), WARN (superseded by a newer goal, a jog or a
stop before it finished: nothing published) or ERROR (refused or failed: nothing published);
``message`` says why; ``values``: ``goal_id`` (this node's counter), ``goal_stamp`` (the goal's
header stamp, ``sec.nanosec``: what a client matches its goal on), ``goal``, and for a plan
``trajectory_stamp`` (the header stamp of the published commands: what ``boom/execution``
reports on), ``handover`` (``rest`` or ``moving``), ``position_error_m``, ``min_clearance_m``,
``plan_time_s``, ``iterations``, ``evaluations``, ``duration_s`` (motion time), ``latency_s``
(goal received to trajectory published).  Every goal the node receives gets exactly one status;
goals are published and subscribed reliable with a history of 100 (``ros/topics.py``), so a
flood at 100 Hz is delivered whole while the planner falls less than a second behind.

Re-targeting while moving (:mod:`boom_planner.handover`): a goal that arrives while a trajectory
executes is planned for a handover time ``now + handover_lead_s``: the boom brakes along the
executing (already checked) path from its state then, and the new plan starts where it comes to
rest; the new commands are stamped with the handover time, so the executor switches to them
then.  A plan that overruns its handover time is planned again for a later one, with a lead of
:data:`LEAD_GROWTH` times the overrun plan's time (at most ``handover_max_lead_s``); after
``MAX_HANDOVERS`` overruns the boom is braked to rest and the goal is planned from there.

Planner state (latched, on change): ``values`` ``state`` is ``stopped``, ``waiting`` (no usable
joint state; level WARN), ``planning`` (the worker plans ``goal_stamp``), ``braking`` (it waits
for the boom to stop before planning ``goal_stamp``), ``jogging``, ``executing`` or ``ready``
(level OK), with the scene's obstacle counts.

Time: every decision takes its time from the node's ROS clock (the handover time, the executing
trajectory's state, the jog's staleness and tick, the joint states' age), so that with
``use_sim_time:=true`` the node follows ``/clock`` alone: ``boom-bag replay`` runs a recorded
session on the bag's timeline that way and holds the clock still while the node plans.  On wall
time the joint states' age is measured on the monotonic clock (a system clock step does not
make them stale); the e-stop's echo window (:mod:`boom_planner.stop_echo`) is about delivery
delays and is wall time on either clock.  On simulated time the jog's tick is re-phased to the
command that starts a jog, and the state also gives the node's clock (``clock``, published as
it moves), whether it jogs (``jogging``: yes/no), the newest jog command taken (``jog_stamp``)
and the counts of joint states and executor events received (``joint_states``,
``executions``), so that a replay can feed them one by one.

Planning runs in a worker thread on a :class:`~boom_planner.command_slot.CommandSlot`: a new goal
replaces a waiting one and pre-empts the plan in progress.  Callbacks run one at a time in a
``SingleThreadedExecutor`` (:func:`boom_planner.ros.spin.run_node` says why) and are short, so a
stop or a joint state is heard while the swarm runs.  The command publishers offer DDS
liveliness with a lease of :data:`COMMAND_LEASE` s: when this process dies, the executor hears
of it within the lease and stops the boom (its dead-man).
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PointStamped, TwistStamped
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.clock import JumpThreshold
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import LivelinessPolicy, QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, ColorRGBA, Empty
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from boom_planner.command_slot import CommandSlot, Entry
from boom_planner.config import ConfigError, PlannerConfig, config_from_params
from boom_planner.handover import ExecutingTrajectory, append, slow_down
from boom_planner.jog import JogController
from boom_planner.jog_command import JogCommand, jog_command
from boom_planner.jog_settings import jog_settings_from_params
from boom_planner.joint_state_monitor import JointStateMonitor, MonitorSettings
from boom_planner.kinematics import joint_points, outlet
from boom_planner.planner import Planner
from boom_planner.scene import Obstacle, Scene, load_scene
from boom_planner.stop_echo import StopEchoes
from boom_planner.trajectory import Trajectory
from boom_planner.workspace import reachable_scene, with_ground
from boom_planner.ros.messages import (cylinder_message, joint_vector, marker_obstacles,
                                       seconds_of_text, stamp_seconds, stamp_text, to_time,
                                       trajectory_message, update_markers)
from boom_planner.ros.parameters import (StartupError, core_names, declare,
                                         declare_core_parameters, plain)
from boom_planner.ros.spin import run_node
from boom_planner.ros.topics import (OBSTACLES_VOLATILE, TOPICS, publisher, relative,
                                     subscription)

NODE_NAME = "planner_node"
#: Re-plan from rest when the boom moved more than this (rad, any joint) while the swarm ran.
DRIFT_TOLERANCE = math.radians(0.5)
#: Plans of one goal before giving up because the boom or the scene kept changing under it.
MAX_ATTEMPTS = 3
#: Handover times a plan may overrun before the boom is braked to rest and planned from there.
MAX_HANDOVERS = 3
#: A handover's commands must be published at least this long (s) before the handover time.
PUBLISH_MARGIN = 0.02
#: A re-target that overran its handover is planned again for this many times its plan's time
#: (plans of one goal from nearby starts take similar times; twice leaves room for the noise).
LEAD_GROWTH = 2.0
#: Liveliness lease (s) of the command publishers: the executor's dead-man hears of a dead
#: planner within it.
COMMAND_LEASE = 0.5
#: Largest gap (rad) between the executing trajectory's reference and the measured boom for a
#: handover to be planned from the reference (the boom is following its command).
FOLLOWING_TOLERANCE = math.radians(5.0)
#: Outlet-path points and obstacles drawn in RViz (the scene can hold many more).
PATH_MARKER_POINTS = 200
DRAWN_OBSTACLES = 200
#: Markers are redrawn at most this often (Hz).
MARKER_RATE = 2.0
#: Control periods of the jog command in each streamed trajectory (braking to rest follows).
JOG_STEPS = 5
#: Execution events remembered to match trajectories on (their stamps).
EXECUTION_MEMORY = 64


@dataclass
class Goal:
    """An outlet goal as received: its stamp text, position and arrival time."""

    stamp: str
    xyz: np.ndarray
    received: float          # time.monotonic()


@dataclass
class Published:
    """The last commands this node published, as the executor follows them."""

    stamp: str
    executing: ExecutingTrajectory
    goal_id: int
    #: The executor said it follows them (``boom/execution``: accepted or started, with its time
    #: scale); without that, where the boom will be cannot be predicted, and a goal is planned
    #: from the measured state once the boom stands still.
    confirmed: bool = False
    #: What the boom follows until these commands' stamp (a handover stamped ahead): the
    #: commands they replace, None when nothing was executing.
    before: ExecutingTrajectory | None = None

    def following(self, ros_time: float) -> ExecutingTrajectory:
        """The trajectory the boom follows at ``ros_time``: these commands from their start,
        before it the ones they replace (a jog or a re-target before a handover took over
        starts from there, not from the handover's first point, which is still ahead)."""
        if self.before is not None and ros_time < self.executing.starts_at:
            return self.before
        return self.executing


def command_qos(base: QoSProfile) -> QoSProfile:
    """The command topics' QoS with the liveliness lease of the dead-man."""
    return QoSProfile(history=base.history, depth=base.depth, reliability=base.reliability,
                      durability=base.durability, liveliness=LivelinessPolicy.AUTOMATIC,
                      liveliness_lease_duration=Duration(seconds=COMMAND_LEASE))


class PlannerNode(Node):
    """Plans outlet goals from the latest joint state; see the module docstring."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self._ready = False
        self._lock = threading.Lock()
        # Registered before declaring (so declaring runs them too; they accept until ready).
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set_parameters)

        values = declare_core_parameters(self, read_only=lambda name: name.startswith("boom."))
        self.frame_id = declare(self, "frame_id", "boom_base", ParameterDescriptor(
            description="Frame of goals, obstacles and published motion", read_only=True))
        declare(self, "obstacles_file", "", ParameterDescriptor(
            description="Scene YAML with the site's obstacles ('' = none)"))
        declare(self, "max_state_age", 0.5, _seconds(
            "Goals are refused when the last joint state arrived longer ago than this, or is "
            "stamped longer ago than this plus clock_tolerance (s)", 0.01, 60.0))
        declare(self, "clock_tolerance", 0.5, _seconds(
            "Largest offset (s) between the sensors' clock and this node's that a joint-state "
            "stamp may show, into the past beyond max_state_age or into the future", 0.0, 10.0))
        declare(self, "limit_tolerance_deg", 0.05, _seconds(
            "A joint reading this far (deg) outside its limit is planned from the limit "
            "(sensor resolution); further out it is refused", 0.0, 2.0))
        declare(self, "source_tolerance_deg", 1.0, _seconds(
            "Two publishers of joint states that disagree by more than this (deg, beyond what "
            "the velocity limits explain) stop all planning", 0.01, 30.0))
        declare(self, "handover_lead_s", 0.3, _seconds(
            "Re-targeting while moving: the new commands take over this long (s, ROS time) "
            "after the goal arrives; a plan that takes longer is planned again for a longer "
            "lead (handover_max_lead_s), and after 3 overruns the boom is braked to rest and "
            "the goal planned from there", 0.02, 5.0))
        declare(self, "handover_max_lead_s", 2.0, _seconds(
            "Longest handover lead (s) a re-target that overran is planned again for (twice "
            "the overrun plan's time): how long the boom may go on towards the old goal before "
            "the new trajectory takes over; a plan that cannot meet it brakes the boom first",
            0.02, 10.0))
        declare(self, "jog_rate_hz", 20.0, ParameterDescriptor(
            description="Rate (Hz) at which the jog streams its short trajectories",
            read_only=True, floating_point_range=[FloatingPointRange(
                from_value=2.0, to_value=100.0, step=0.0)]))
        declare(self, "max_obstacles", 1000, ParameterDescriptor(
            description="Most obstacle markers in the scene; a MarkerArray that would exceed it "
                        "is refused whole (the scene stays as it was)",
            integer_range=[IntegerRange(from_value=1, to_value=100000, step=0)]))
        declare(self, "seed", 0, ParameterDescriptor(
            description="Random seed of every plan (same state and goal, same plan)"))
        try:
            self._config = config_from_params(values)
        except ConfigError as exc:
            raise StartupError(f"parameter {exc.key}: {exc.reason}") from None
        self._file_scene = self._load_scene(self._config, self._param("obstacles_file"))
        self._markers: dict[tuple[str, int], Marker] = {}
        self._scene_version = 0
        self._planner = self._build_planner()

        self._monitor = self._make_monitor(self._config)
        self._slot: CommandSlot[Goal] = CommandSlot()
        self._stopped = False
        self._stop_echoes = StopEchoes()
        self._published: Published | None = None
        self._time_scale = 1.0
        self._executions: dict[str, str] = {}
        self._seen_obstacle_messages: list[tuple[int, int]] = []
        self._last_goal: np.ndarray | None = None
        self._last_path: np.ndarray | None = None
        self._state_text: tuple = ()
        self._scene_note = ""
        self._jogging = False
        self._activity: tuple[str, str] = ("", "")     # (planning | braking, goal stamp)
        self._state_lock = threading.Lock()
        self._sim_time = bool(self.get_parameter("use_sim_time").value)
        self._heard = {"joint_states": 0, "executions": 0}    # counted on simulated time
        self._jog_command: JogCommand | None = None
        self._jog = self._build_jog()
        self._shutdown = False

        self._traj_pub = self.create_publisher(
            JointTrajectory, relative("/boom/joint_trajectory"),
            command_qos(TOPICS["/boom/joint_trajectory"].qos))
        self._cyl_pub = self.create_publisher(
            JointTrajectory, relative("/boom/cylinder_commands"),
            command_qos(TOPICS["/boom/cylinder_commands"].qos))
        self._status_pub = publisher(self, DiagnosticStatus, "/boom/plan_status")
        self._state_pub = publisher(self, DiagnosticStatus, "/boom/planner_state")
        self._stopped_pub = publisher(self, Bool, "/boom/stopped")
        self._marker_pub = publisher(self, MarkerArray, "/boom/markers")
        subscription(self, PointStamped, "/boom/goal", self._on_goal)
        subscription(self, TwistStamped, "/boom/jog", self._on_jog)
        subscription(self, JointState, "/joint_states", self._on_joint_state)
        subscription(self, DiagnosticStatus, "/boom/execution", self._on_execution)
        # Latched site models (transient local) and `ros2 topic pub` (volatile) both connect: a
        # latched publisher is heard on both subscriptions (one after the other), its second
        # copy is dropped (ros/topics.py, OBSTACLES_LATCHED).
        subscription(self, MarkerArray, "/boom/obstacles", self._on_obstacles)
        self.create_subscription(MarkerArray, relative("/boom/obstacles"), self._on_obstacles,
                                 OBSTACLES_VOLATILE)
        subscription(self, Empty, "/boom/stop", self._on_stop)
        subscription(self, Empty, "/boom/resume", self._on_resume)
        subscription(self, Bool, "/boom/stopped", self._on_stopped)
        self.create_timer(1.0 / MARKER_RATE, self._publish_markers)
        self._jog_timer = self.create_timer(1.0 / float(self._param("jog_rate_hz")),
                                            self._jog_tick)
        self.create_timer(0.2, self._publish_state)
        if self._sim_time:      # the state says when the clock moved (a replay waits for it)
            self._clock_jump = self.get_clock().create_jump_callback(
                JumpThreshold(min_forward=Duration(nanoseconds=1), min_backward=None),
                post_callback=lambda _jump: self._publish_state())
        self._worker = threading.Thread(target=self._work, name="planner", daemon=True)
        self._ready = True
        self._worker.start()
        self.get_logger().info(
            f"planning for {len(self._config.boom.joint_names)} joints, "
            f"{self._config.boom.reach:.1f} m reach, {len(self._file_scene)} scene obstacle(s), "
            f"ground {self._config.boom.ground_depth:g} m below {self.frame_id}")

    # ---- parameters ------------------------------------------------------------------------
    def _param(self, name: str) -> Any:
        return plain(self.get_parameter(name).value)

    def _load_scene(self, config: PlannerConfig, path: str) -> Scene:
        if not path:
            return Scene()
        try:
            return load_scene(path, config.collision.default_clearance,
                              config.collision.power_line_rule)
        except ConfigError as exc:
            raise StartupError(f"parameter obstacles_file: {exc.reason}") from None

    def _make_monitor(self, config: PlannerConfig) -> JointStateMonitor:
        settings = MonitorSettings(
            max_age=self._param("max_state_age"), clock_tolerance=self._param("clock_tolerance"),
            limit_tolerance=math.radians(self._param("limit_tolerance_deg")),
            source_tolerance=math.radians(self._param("source_tolerance_deg")))
        return JointStateMonitor(config.boom.joint_names, config.boom.joint_min,
                                 config.boom.joint_max, config.trajectory.max_velocity, settings)

    def _on_set_parameters(self, params: list[Any]) -> SetParametersResult:
        """Validate the whole candidate parameter set; the old values stay on refusal."""
        if not self._ready:
            return SetParametersResult(successful=True)   # checked as a whole after declaring
        candidate = {name: self._param(name) for name in core_names()}
        changes = {p.name: plain(p.value) for p in params}
        candidate.update({k: v for k, v in changes.items() if k in candidate})
        try:
            config = config_from_params(candidate)
            jog_settings_from_params({k: v for k, v in candidate.items() if k.startswith("jog.")})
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
            self._monitor.settings = self._make_monitor(config).settings
            self._planner = self._build_planner()
            self._jog = self._build_jog()
        self.get_logger().info("parameters changed: " + ", ".join(p.name for p in params))

    def _build_planner(self) -> Planner:
        """A planner for the current config and scene: the file's obstacles, the markers' (with
        the default clearance in force now, unless a marker sets its own), and the ground unless
        the file has one; far obstacles are left out (:mod:`boom_planner.workspace`).  Call with
        the lock held, or before the node runs."""
        config = self._config
        clearance = config.collision.default_clearance
        scene = with_ground(self._file_scene.merged(marker_obstacles(self._markers, clearance)),
                            config.boom, clearance)
        self._scene_version += 1
        self._full_scene = scene
        return Planner(config, reachable_scene(scene, config.boom, config.collision))

    def _build_jog(self) -> JogController:
        """The jog controller for the current planner's boom, scene and jog.* parameters."""
        settings = jog_settings_from_params({n: self._param(n) for n in core_names()
                                             if n.startswith("jog.")})
        return JogController(self._config, self._planner.collision, settings)

    # ---- inputs ----------------------------------------------------------------------------
    def _on_joint_state(self, msg: JointState, info: Any) -> None:
        received = self._state_clock()
        try:
            q, error = joint_vector(msg.name, msg.position, self._config.boom.joint_names), ""
        except ValueError as exc:
            q, error = None, str(exc)
        with self._lock:
            self._monitor.add(q, error, received, stamp_seconds(msg.header.stamp),
                              self._ros_now(), info.get("publication_sequence_number"))
        if self._sim_time:      # a replay's held clock fires no state timer
            self._heard["joint_states"] += 1
            self._publish_state()

    def _on_execution(self, msg: DiagnosticStatus) -> None:
        values = {kv.key: kv.value for kv in msg.values}
        stamp, event = values.get("trajectory_stamp", ""), values.get("event", "")
        try:
            self._time_scale = float(values.get("time_scale", self._time_scale))
        except ValueError:
            pass
        with self._lock:
            self._executions[stamp] = event
            while len(self._executions) > EXECUTION_MEMORY:
                self._executions.pop(next(iter(self._executions)))
            published = self._published
            ours = published is not None and published.stamp == stamp
            if ours and event in ("refused", "aborted", "finished"):
                self._published = None
            elif ours and event in ("accepted", "started"):
                old = published.executing
                starts_at = seconds_of_text(values.get("starts_at", "")) or old.starts_at
                published.executing = ExecutingTrajectory(old.trajectory, starts_at,
                                                          self._time_scale)
                published.confirmed = True
        if ours and event == "refused":
            self.get_logger().warning(f"goal {published.goal_id}: the executor refused its "
                                      f"trajectory: {msg.message}")
        self._heard_execution()

    def _heard_execution(self) -> None:
        if self._sim_time:
            self._heard["executions"] += 1
            self._publish_state()

    def _on_obstacles(self, msg: MarkerArray, info: Any) -> None:
        key = (info.get("source_timestamp", 0), info.get("publication_sequence_number", 0))
        if key in self._seen_obstacle_messages:
            return
        self._seen_obstacle_messages = \
            self._seen_obstacle_messages[1 - 2 * OBSTACLES_VOLATILE.depth:] + [key]
        markers, changed, warnings = update_markers(
            self._markers, msg, self.frame_id, self._config.collision.default_clearance)
        for warning in warnings:
            self.get_logger().warning(warning)
        limit = int(self._param("max_obstacles"))
        if len(markers) > limit:
            self._scene_note = (f"obstacle markers refused: {len(markers)} would exceed "
                                f"max_obstacles {limit}; the scene keeps its "
                                f"{len(self._markers)} marker obstacle(s)")
            self.get_logger().error(self._scene_note)
            return
        self._scene_note = ""
        if changed:
            with self._lock:
                self._markers = markers
                self._planner = self._build_planner()
                self._jog = self._build_jog()
                planner = self._planner
            self.get_logger().info(
                f"{len(markers)} marker obstacle(s); scene now has {len(self._full_scene)}, "
                f"{len(planner.scene)} within the boom's reach")

    def _set_stopped(self, stopped: bool) -> None:
        self._stopped = stopped
        self._stopped_pub.publish(Bool(data=stopped))

    def _on_stop(self, _msg: Empty) -> None:
        self._stop_echoes.commanded(time.monotonic())
        with self._lock:
            was = self._stopped
            self._published = None
            self._jogging = False
        self._set_stopped(True)
        self._cancel("cancelled by the emergency stop")
        if not was:
            self.get_logger().warning("EMERGENCY STOP: goals are refused until boom/resume")

    def _on_stopped(self, msg: Bool) -> None:
        """The latched stop state (another node's, or this node's before a restart), unless it
        is the echo of a command this node heard (:mod:`boom_planner.stop_echo`)."""
        if msg.data and not self._stopped and \
                self._stop_echoes.counts(time.monotonic()):
            self._stopped = True
            self._cancel("cancelled by the emergency stop")
            self.get_logger().warning("the boom is stopped (boom/stopped): goals are refused "
                                      "until boom/resume")

    def _on_resume(self, _msg: Empty) -> None:
        self._stop_echoes.commanded(time.monotonic())
        was = self._stopped
        self._set_stopped(False)
        if was:
            self.get_logger().info("resumed: goals are accepted again")

    def _cancel(self, reason: str) -> None:
        dropped = self._slot.supersede()
        if dropped is not None:
            self._status(dropped, DiagnosticStatus.WARN, reason)

    def _on_goal(self, msg: PointStamped) -> None:
        goal = Goal(stamp_text(msg.header.stamp),
                    np.array([msg.point.x, msg.point.y, msg.point.z], dtype=float),
                    time.monotonic())
        reason = ""
        if self._stopped:
            reason = "boom is stopped: goals are refused until boom/resume"
        elif msg.header.frame_id != self.frame_id:
            reason = (f"goal frame '{msg.header.frame_id}' is not '{self.frame_id}' "
                      f"(no transforms here)")
        elif not np.all(np.isfinite(goal.xyz)):
            reason = "goal has a non-finite coordinate"
        if reason:
            return self._refuse(self._slot.refused(goal), reason)
        with self._lock:
            self._jogging = False
        entry, superseded = self._slot.put(goal)
        if superseded is not None:
            self._status(superseded, DiagnosticStatus.WARN, f"superseded by goal {entry.id}")

    def _on_jog(self, msg: TwistStamped) -> None:
        """A jog command: checked, kept as the newest input (it ends a goal's motion)."""
        t, r = msg.twist.linear, msg.twist.angular
        stamp = stamp_seconds(msg.header.stamp) or self._ros_now()
        reason = ""
        try:
            command = jog_command(msg.header.frame_id, (t.x, t.y, t.z), (r.x, r.y, r.z), stamp,
                                  base_frame=self.frame_id)
        except ValueError as exc:
            reason = str(exc)
        if not reason and self._stopped:
            reason = "jog refused: boom is stopped until boom/resume"
        if reason:
            self.get_logger().warning(reason, throttle_duration_sec=1.0)
            return self._jog_status(DiagnosticStatus.ERROR, reason)
        with self._lock:
            self._jog_command = command
            starting = not self._jogging and not command.is_zero
            if starting:
                self._jogging = True
                if self._sim_time:      # ticks one period after the jog's start (see above)
                    self._jog_timer.reset()
        if starting:
            self._cancel("superseded by a jog command")
            self.get_logger().info(f"jogging ({command.frame})")
        if starting or self._sim_time:
            self._publish_state()

    def _jog_tick(self) -> None:
        """Stream the jog: a few control periods of the newest command, then braking to rest,
        from where the executing commands have the boom one period from now (from the measured
        boom, at rest, when it is more than ``FOLLOWING_TOLERANCE`` off those commands)."""
        if not self._jogging:
            return
        measured = self._measured()
        if isinstance(measured, str) or self._stopped:
            with self._lock:
                self._jogging = False
            if isinstance(measured, str):
                self._jog_status(DiagnosticStatus.ERROR, f"jog stopped: {measured}")
            return
        period = 1.0 / float(self._param("jog_rate_hz"))
        now = self._ros_now()
        at = now + period
        with self._lock:
            published, command, jog = self._published, self._jog_command, self._jog
        q, qd = measured, np.zeros_like(measured)
        if published is not None and not published.following(at).finished(at):
            gap = np.abs(published.following(now).state(now)[0] - measured)
            if np.max(gap) <= FOLLOWING_TOLERANCE:
                q, qd = published.following(at).state(at)
            else:   # not following (a stuck valve, refused commands): never stream from there
                j = int(np.argmax(gap))
                self.get_logger().warning(
                    f"jog: the boom is {math.degrees(gap[j]):.1f} deg from its command at "
                    f"{self._config.boom.joint_names[j]}: jogging on from the measured boom",
                    throttle_duration_sec=1.0)
        dt = period * self._time_scale
        try:
            horizon = jog.horizon(q, qd, command, dt, JOG_STEPS, now=at)
        except ValueError as exc:
            with self._lock:
                self._jogging = False
            return self._jog_status(DiagnosticStatus.ERROR, f"jog stopped: {exc}")
        steps = horizon.steps
        resting = all(s.halted for s in steps) and not np.any(np.abs(qd) > 1e-6) and \
            float(np.max(np.abs(steps[-1].qd))) <= 1e-6
        if resting:
            with self._lock:
                self._jogging = False
            self._jog_status(DiagnosticStatus.OK, f"jog ended: {steps[-1].reason or 'at rest'}")
            return
        self._publish_commands(horizon.trajectory, at, 0, confirmed=True)
        if steps[0].reason:
            self.get_logger().info(f"jog: {steps[0].scale:.0%} of the command "
                                   f"({steps[0].reason})", throttle_duration_sec=2.0)

    def _jog_status(self, level: bytes, message: str) -> None:
        self.get_logger().info(message, throttle_duration_sec=1.0)
        status = DiagnosticStatus(level=level, name=f"{self.get_name()}: jog", message=message,
                                  hardware_id=self.frame_id)
        self._status_pub.publish(status)
        if self._sim_time:
            self._publish_state()

    # ---- planning worker -------------------------------------------------------------------
    def _work(self) -> None:
        began = time.monotonic()
        with self._lock:
            planner = self._planner
        if planner.warm_up(lambda: self._slot.latest > 0 or self._shutdown):
            self.get_logger().info(f"lattice for wound-in starts ready in "
                                   f"{time.monotonic() - began:.1f} s")
        while not self._shutdown:
            entry = self._slot.take()
            if entry is None:
                continue
            self._set_activity("planning", entry.item.stamp)
            try:
                self._plan_goal(entry)
            except Exception as exc:   # noqa: BLE001 - a bug must not kill the worker silently
                self.get_logger().error(f"goal {entry.id}: planning failed: {exc!r}")
                self._status(entry, DiagnosticStatus.ERROR, f"internal error: {exc!r}")
            finally:
                self._set_activity("", "")

    def _set_activity(self, activity: str, goal_stamp: str) -> None:
        """What the worker does (planning or braking for a goal, '' idle), in the state now."""
        self._activity = (activity, goal_stamp)
        self._publish_state()

    def _ros_now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _state_clock(self) -> float:
        """The clock of the joint states' arrival and age: ROS time on simulated time (a replay's
        clock), else monotonic (a system clock step must not make them stale)."""
        return self._ros_now() if self._sim_time else time.monotonic()

    def _measured(self) -> np.ndarray | str:
        with self._lock:
            return self._monitor.current(self._state_clock())

    def _executing(self, ros_time: float) -> Published | None:
        """The commands the boom is following at ``ros_time``, if it is still moving on them."""
        with self._lock:
            published = self._published
        if published is None or not published.confirmed or \
                published.executing.finished(ros_time):
            return None
        return published

    def _plan_goal(self, entry: Entry[Goal]) -> None:
        def cancelled() -> bool:
            return not self._slot.current(entry.id) or self._stopped or self._shutdown

        handovers, overrun = 0, 0.0
        for _ in range(MAX_ATTEMPTS + MAX_HANDOVERS):
            if cancelled():
                return self._superseded(entry)
            measured = self._measured()
            if isinstance(measured, str):
                return self._refuse(entry, measured)
            # After an overrun: twice that plan's time, within handover_max_lead_s.
            lead = max(float(self._param("handover_lead_s")),
                       min(float(self._param("handover_max_lead_s")),
                           LEAD_GROWTH * overrun + PUBLISH_MARGIN))
            began = self._ros_now()
            handover_at = began + lead
            moving = self._executing(handover_at)
            prefix = None
            if moving is not None:
                now = self._ros_now()
                reference, _ = moving.following(now).state(now)
                gap = np.abs(reference - measured)
                if np.max(gap) > FOLLOWING_TOLERANCE:
                    j = int(np.argmax(gap))
                    self.get_logger().warning(
                        f"goal {entry.id}: the boom is {math.degrees(gap[j]):.1f} deg from its "
                        f"trajectory at {self._config.boom.joint_names[j]}: braking to rest "
                        f"and planning from there")
                    self._brake(moving)
                    if not self._wait_until_executed(cancelled, entry):
                        return self._superseded(entry)
                    continue
                config = self._config
                following = moving.following(handover_at)
                prefix = slow_down(following.trajectory, following.tau(handover_at),
                                   config.trajectory.max_acceleration,
                                   config.trajectory.sample_period)
                start = prefix.q[-1]
            else:
                start = measured
            with self._lock:
                planner, version = self._planner, self._scene_version
            try:
                start = planner.check_start(start)
            except ValueError as exc:
                return self._refuse(entry, f"joint states outside the limits: {exc}")
            result = planner.plan(start, entry.item.xyz, seed=int(self._param("seed")),
                                  cancelled=cancelled)
            if cancelled():
                return self._superseded(entry)
            if not result.success:
                return self._refuse(entry, result.message, result)
            with self._lock:
                same_scene = version == self._scene_version
            if not same_scene:
                self.get_logger().info(f"goal {entry.id}: scene changed while planning; "
                                       f"planning again")
                continue
            if prefix is not None:
                if self._ros_now() > handover_at - PUBLISH_MARGIN:
                    handovers += 1
                    overrun = self._ros_now() - began
                    self.get_logger().info(f"goal {entry.id}: planning took {overrun:.2f} s, "
                                           f"more than its {lead:.2f} s handover lead; planning "
                                           f"again ({handovers}/{MAX_HANDOVERS})")
                    if handovers >= MAX_HANDOVERS:
                        self._brake(moving)
                        if not self._wait_until_executed(cancelled, entry):
                            return self._superseded(entry)
                    continue
                return self._publish_plan(entry, result, append(prefix, result.trajectory),
                                          handover_at)
            moved = self._measured()
            if not isinstance(moved, str) and np.max(np.abs(moved - start)) <= DRIFT_TOLERANCE:
                return self._publish_plan(entry, result, result.trajectory, None)
            self.get_logger().info(f"goal {entry.id}: boom state changed while planning; "
                                   f"planning again")
        self._refuse(entry, "the boom or the scene kept changing while planning")

    def _wait_until_executed(self, cancelled: Any, entry: Entry[Goal]) -> bool:
        """Wait until the commands published last are done (by their own timing, or the
        executor's report); False when a newer input came first."""
        self._set_activity("braking", entry.item.stamp)
        try:
            while self._executing(self._ros_now()) is not None:
                if cancelled():
                    return False
                time.sleep(0.02)
            return True
        finally:
            self._set_activity("planning", entry.item.stamp)

    def _brake(self, moving: Published) -> None:
        """Bring the boom to rest along its path, now (planning could not keep up with it)."""
        at = self._ros_now() + PUBLISH_MARGIN * 5
        config = self._config
        following = moving.following(at)
        stop = slow_down(following.trajectory, following.tau(at),
                         config.trajectory.max_acceleration, config.trajectory.sample_period)
        # It replaces what the executor follows at its stamp (confirmed): the goal waits for it.
        self._publish_commands(stop, at, moving.goal_id, confirmed=True)
        self.get_logger().warning(f"braking the boom to rest: planning could not keep up "
                                  f"({stop.duration:.1f} s)")

    def _publish_commands(self, traj: Trajectory, at: float | None, goal_id: int,
                          confirmed: bool = False) -> str:
        """Publish ``traj`` (stamped ``at``, or now) on both command topics; its stamp text."""
        now = self.get_clock().now()
        stamp = now.to_msg() if at is None else to_time(at)
        text = stamp_text(stamp)
        starts_at = now.nanoseconds * 1e-9 if at is None else at
        with self._lock:        # before publishing: the executor's first event is about them
            previous = self._published
            before = None
            if previous is not None and previous.confirmed:
                replaced = previous.following(starts_at)
                if not replaced.finished(now.nanoseconds * 1e-9):
                    before = replaced
            self._published = Published(text, ExecutingTrajectory(traj, starts_at,
                                                                  self._time_scale), goal_id,
                                        confirmed, before)
        self._traj_pub.publish(trajectory_message(self._config, traj, stamp, self.frame_id))
        self._cyl_pub.publish(cylinder_message(self._config, traj, stamp, self.frame_id))
        return text

    def _publish_plan(self, entry: Entry[Goal], result: Any, traj: Trajectory,
                      at: float | None) -> None:
        if not self._slot.current(entry.id) or self._stopped:
            return self._superseded(entry)
        stamp = self._publish_commands(traj, at, entry.id)
        latency = time.monotonic() - entry.item.received
        self._last_goal = entry.item.xyz
        self._last_path = outlet(self._config.boom, traj.q)
        self._status(entry, DiagnosticStatus.OK, result.message, result,
                     trajectory_stamp=stamp, handover="rest" if at is None else "moving",
                     duration_s=f"{traj.duration:.3f}", latency_s=f"{latency:.4f}",
                     cylinder_commands="yes")
        self.get_logger().info(
            f"goal {entry.id} {entry.item.xyz.round(3).tolist()}: {result.message}, "
            f"{traj.duration:.1f} s motion{' (re-targeted while moving)' if at else ''}, "
            f"planned in {result.plan_time:.3f} s (latency {latency:.3f} s)")

    # ---- outputs ---------------------------------------------------------------------------
    def _superseded(self, entry: Entry[Goal]) -> None:
        reason = ("cancelled by the emergency stop" if self._stopped else
                  f"superseded by a newer command ({self._slot.latest})")
        self._status(entry, DiagnosticStatus.WARN, reason)

    def _refuse(self, entry: Entry[Goal], reason: str, result: Any = None) -> None:
        self.get_logger().warning(f"goal {entry.id} refused: {reason}")
        self._status(entry, DiagnosticStatus.ERROR, reason, result)

    def _status(self, entry: Entry[Goal], level: bytes, message: str, result: Any = None,
                **extra: str) -> None:
        goal = entry.item
        values = {"goal_id": str(entry.id), "goal_stamp": goal.stamp,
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
        status = DiagnosticStatus(level=level, name=f"{self.get_name()}: goal {entry.id}",
                                  message=message, hardware_id=self.frame_id)
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        self._status_pub.publish(status)

    def _publish_state(self) -> None:
        """The latched planner state, when it changes: what clients wait for before a goal
        (see the module docstring)."""
        measured = self._measured()
        activity, goal_stamp = self._activity
        extra = {}
        if self._stopped:
            level, state, text = DiagnosticStatus.WARN, "stopped", "stopped: send boom/resume"
        elif isinstance(measured, str):
            level, state, text = DiagnosticStatus.WARN, "waiting", measured
            if text.startswith("joint states are stale"):
                text = "waiting for fresh joint states"
        else:
            level, text = DiagnosticStatus.OK, "ready: goals are accepted"
            if activity:
                state, extra = activity, {"goal_stamp": goal_stamp}
            elif self._jogging:
                state = "jogging"
            else:
                state = "executing" if self._executing(self._ros_now()) else "ready"
        with self._lock:
            obstacles, in_reach = len(self._full_scene), len(self._planner.scene)
            command = self._jog_command
        summary = {"state": state, "obstacles": str(obstacles), "within_reach": str(in_reach),
                   "scene": self._scene_note or "ok", **extra}
        if self._sim_time:
            summary["clock"] = stamp_text(self.get_clock().now().to_msg())
            summary.update({k: str(v) for k, v in self._heard.items()})
            summary["jogging"] = "yes" if self._jogging else "no"
            if command is not None and command.stamp is not None:
                summary["jog_stamp"] = stamp_text(to_time(command.stamp))
        with self._state_lock:
            if (level, text, summary) == self._state_text:
                return
            self._state_text = (level, text, summary)
            status = DiagnosticStatus(level=level, name=f"{self.get_name()}: state",
                                      message=text, hardware_id=self.frame_id)
            status.values = [KeyValue(key=k, value=v) for k, v in summary.items()]
            self._state_pub.publish(status)

    def _publish_markers(self) -> None:
        measured = self._measured()
        with self._lock:
            scene = self._full_scene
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

        if not isinstance(measured, str):
            points = joint_points(self._config.boom, measured)
            boom = marker("boom", 0, Marker.LINE_STRIP, (1.0, 0.6, 0.0, 1.0))
            boom.scale.x = 2.0 * self._config.boom.link_radius
            boom.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points]
        for k, obstacle in enumerate(scene.obstacles[:DRAWN_OBSTACLES]):
            _obstacle_markers(marker, k, obstacle)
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

    def destroy_node(self) -> None:
        self._shutdown = True
        self._slot.close()
        if self._worker.is_alive():
            self._worker.join(timeout=2.0)
        super().destroy_node()


def _seconds(text: str, low: float, high: float) -> ParameterDescriptor:
    return ParameterDescriptor(description=text, floating_point_range=[FloatingPointRange(
        from_value=low, to_value=high, step=0.0)])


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


def main(args: list[str] | None = None) -> int:
    """``ros2 run boom_planner planner_node``: exit 0 on SIGINT, 2 on bad parameters."""
    return run_node(NODE_NAME, PlannerNode, args=args)


if __name__ == "__main__":
    import sys
    sys.exit(main())
