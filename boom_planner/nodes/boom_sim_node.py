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

"""boom_sim_node: a simulated boom driven through its hydraulic cylinders (or its joints).

Topics (relative names; QoS from ``ros/topics.py``)::

    sub  boom/cylinder_commands  trajectory_msgs/JointTrajectory  (command_source: cylinders)
    sub  boom/joint_trajectory   trajectory_msgs/JointTrajectory  joints mode; slew in cylinders
    sub  boom/stop, boom/resume  std_msgs/Empty
    sub  boom/stopped            std_msgs/Bool (latched)  true: stay stopped until boom/resume
    pub  boom/stopped            std_msgs/Bool (latched)  the sim's stop state, when it changes
    pub  boom/execution          diagnostic_msgs/DiagnosticStatus  each trajectory's fate
    pub  joint_states            sensor_msgs/JointState    state_rate_hz (50 Hz), optional noise
    pub  boom/outlet             geometry_msgs/PointStamped FK + optional gravity droop
    pub  boom/cylinder_states    sensor_msgs/JointState    cylinder_i: stroke (m), rod speed
                                                           (m/s), effort = valve current (mA)

What the sim accepts, how a newer trajectory replaces the current one (joint_trajectory_controller
semantics: a future ``header.stamp`` takes over when ROS time reaches it), the smooth stop, the
hydraulics and the events are in :mod:`boom_planner.simulation`; this node turns messages into
its commands and its events into messages.  A trajectory's ``time_from_start`` is simulated time
(``time_scale: 10.0`` runs a 110 s unfolding in 11 s of wall time); header stamps are ROS time.

Bounds (:func:`boom_planner.simulation.check_reference`): ``max_trajectory_points``,
``max_trajectory_duration``, the joint limits and stroke ranges (refused whole, never clipped),
the ground ``boom.ground_depth`` below boom_base.  A trajectory message is looked at before it is
deserialized (its stamp and point count are read from the CDR bytes): more than
``max_trajectory_points`` points is refused at once without building the message, so a huge
trajectory costs neither time nor memory.  The state is
integrated and published by a thread of its own, not an executor timer, so no command callback
delays ``joint_states``; at rest (no trajectory, nothing pending) it only publishes.

``boom/execution`` (DiagnosticStatus, one per event): ``name`` "boom_sim_node: trajectory
<stamp>", ``hardware_id`` "boom_base", ``values``: ``event`` (accepted | refused | started |
finished | aborted), ``trajectory_stamp`` (``sec.nanosec`` of the header stamp), ``source``
(cylinders | joints), ``time_scale``; ``starts_at`` and ``duration_s`` (accepted, started);
``outlet``, ``outlet_error_m``, ``joint_error_deg`` (finished); ``reason`` (refused, aborted:
stale, stopped, start_offset, limits, ground, too_long, malformed, replaced, stop, dead_man) with
the text in ``message``; ``dead_man`` on accepted (``liveliness`` when a command publisher with a
liveliness lease is alive, else ``none``).  Level OK, WARN for aborted, ERROR for refused and
dead-man aborts.

Dead-man: besides its data subscriptions the sim watches both command topics through a
subscription that requests a liveliness lease of ``dead_man_lease`` (0.5 s): it matches every
publisher that offers ``AUTOMATIC`` liveliness with a lease no longer than that (the planner's).
When such a publisher loses liveliness (killed, hung, cut off) or goes away while a trajectory
executes, the sim aborts it (``dead_man``) and stops smoothly, at the acceleration limits or
faster so that the boom is at rest ``dead_man_timeout`` after the publisher's last sign of life
(the valve ramp of the hydraulics still applies), and drops anything pending.  A publisher that
offers no lease is logged once: its trajectories run without the dead-man.  Fast DDS (Jazzy)
reports the loss one reader lease after the writer's last assertion: 0.30-0.42 s after a kill -9
with a 0.5 s lease measured here; a reader with the default infinite lease gets no events.

Stop: ``boom/stop`` aborts the trajectory and closes the valves at once (the boom holds its angles
from the next control tick) and publishes ``boom/stopped`` true; ``boom/resume`` publishes false,
and nothing moves until a new trajectory.  A latched true on ``boom/stopped`` (the planner's, or
a previous sim's) read at start-up stops the sim the same way; false there never resumes it.
"""

from __future__ import annotations

import math
import struct
import sys
import threading
import time
from dataclasses import replace
from functools import partial

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, \
    SetParametersResult
from rclpy.duration import Duration
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty
from trajectory_msgs.msg import JointTrajectory

from boom_planner.config import ConfigError, config_from_params
from boom_planner.log_gate import LogGate
from boom_planner.stop_echo import StopEchoes
from boom_planner.simulation import (
    BoomSimulation,
    Command,
    CommandLimits,
    Event,
    HalfPairing,
    Reference,
    Refused,
    check_points,
    check_reference,
    check_stamp,
)

from boom_planner.ros.messages import cylinder_names, from_duration
from boom_planner.ros.parameters import StartupError, declare, declare_core_parameters
from boom_planner.ros.spin import run_node
from boom_planner.ros.topics import TOPICS, publisher, relative, subscription

NODE_NAME = "boom_sim_node"
#: Core parameter groups the sim declares: the boom (and its ground), its hydraulics, the
#: trajectory limits it brakes with.
SIM_PARAMETER_GROUPS = ("boom", "hydraulics", "trajectory")
#: Default max_command_age (s).  Above Fast DDS's default heartbeat period (3 s): a reliable
#: sample whose first send is lost is repaired at the next heartbeat, and 1 s refused the
#: README's demo now and then (cylinder commands 2.65 s after their stamp, joint trajectory on
#: time; seen in tests at 1.14-2.44 s).  A late trajectory still starts from its first point on
#: arrival, and only if that point is where the boom is (``start_tolerance_deg``).
MAX_COMMAND_AGE = 5.0
#: Longest wall time one tick integrates (s).  Beyond it a stalled process loses simulated
#: time; below it the hydraulics catch up in their sub-steps, so the boom stays where its
#: time-aligned reference (the planner's prediction) has it on a loaded machine.
MAX_TICK = 0.5
#: Serialized bytes a trajectory point may take per joint value beyond the fixed part (a
#: bound on ragged points: positions, velocities, accelerations, effort of 8 bytes each).
BYTES_PER_VALUE = 4 * 8
#: Fixed serialized bytes per point (four sequence lengths, time_from_start) and per message.
BYTES_PER_POINT, BYTES_PER_MESSAGE = 24, 65536

#: How the log names a command by its source.
#: Routine trajectory events (accepted, started, finished, replaced) logged per window (s): a
#: goal's or a re-target's all; a streamed jog's 60 a second become a few and one count.
ROUTINE_LOG_BURST, ROUTINE_LOG_WINDOW = 6, 2.0
HALF_NAMES = {"joints": "joint trajectory", "cylinders": "cylinder commands"}
EVENT_LEVELS = {"accepted": DiagnosticStatus.OK, "started": DiagnosticStatus.OK,
                "finished": DiagnosticStatus.OK, "refused": DiagnosticStatus.ERROR,
                "aborted": DiagnosticStatus.WARN}


def peek_trajectory(data: bytes) -> tuple[int, int, int]:
    """``(stamp.sec, stamp.nanosec, number of points)`` of a serialized JointTrajectory, read
    from its CDR bytes without deserializing the message; ValueError when they are truncated."""
    if len(data) < 8:
        raise ValueError("truncated message")
    order = "<" if data[1] & 1 else ">"
    body, pos = memoryview(data)[4:], 0

    def u32(signed: bool = False) -> int:
        nonlocal pos
        pos = (pos + 3) & ~3
        if pos + 4 > len(body):
            raise ValueError("truncated message")
        (value,) = struct.unpack_from(order + ("i" if signed else "I"), body, pos)
        pos += 4
        return value

    def skip_string() -> None:
        nonlocal pos
        n = u32()
        if pos + n > len(body):
            raise ValueError("truncated message")
        pos += n

    sec, nanosec = u32(signed=True), u32()
    skip_string()                                   # header.frame_id
    names = u32()
    if 4 * names > len(body) - pos:
        raise ValueError("truncated message")
    for _ in range(names):
        skip_string()
    return sec, nanosec, u32()


def reference_from_message(msg: JointTrajectory, names: list[str]) -> Reference:
    """Reorder a JointTrajectory to ``names``; ValueError saying what is wrong with it."""
    if sorted(msg.joint_names) != sorted(names):
        raise ValueError(f"names {list(msg.joint_names)} are not {names}")
    order = [list(msg.joint_names).index(n) for n in names]
    m = len(names)
    t = np.array([from_duration(p.time_from_start) for p in msg.points], dtype=float)
    if np.any(np.diff(t) <= 0.0) or (t.size and t[0] < 0.0):
        raise ValueError("time_from_start must start >= 0 and increase")

    def column(field: str, required: bool) -> np.ndarray | None:
        rows = [getattr(p, field) for p in msg.points]
        if not required and all(len(r) == 0 for r in rows):
            return None
        if any(len(r) != m for r in rows):
            raise ValueError(f"a point has {field} of the wrong length (expected {m})")
        values = np.array(rows, dtype=float).reshape(len(rows), m)[:, order]
        if not np.all(np.isfinite(values)):
            raise ValueError(f"non-finite {field}")
        return values

    return Reference(t, column("positions", True), column("velocities", False),
                     column("effort", False))


def no_points(m: int) -> Reference:
    """An empty trajectory half of ``m`` joints or cylinders (a hold)."""
    return Reference(np.zeros(0), np.zeros((0, m)))


class BoomSimNode(Node):
    """ROS wrapper of :class:`BoomSimulation`."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        # The machine and its drive only: the sim plans nothing (no pso.*, weights.*, jog.*).
        values = declare_core_parameters(self, read_only=lambda name: True,
                                         groups=SIM_PARAMETER_GROUPS)
        try:
            config = config_from_params(values)
        except ConfigError as exc:
            raise StartupError(f"parameter {exc.key}: {exc.reason}") from None
        self.config = config

        def fp(low: float, high: float, text: str, read_only: bool = False) -> ParameterDescriptor:
            return ParameterDescriptor(description=text, read_only=read_only,
                                       floating_point_range=[FloatingPointRange(
                                           from_value=low, to_value=high, step=0.0)])
        source = declare(self, "command_source", "cylinders", ParameterDescriptor(
            description="What the sim follows: cylinders (boom/cylinder_commands through the "
                        "hydraulics model) or joints (boom/joint_trajectory)",
            additional_constraints="one of: cylinders, joints", read_only=True))
        if source not in ("cylinders", "joints"):
            raise StartupError(f"parameter command_source: {source!r} is not cylinders or joints")
        time_scale = declare(self, "time_scale", 1.0, fp(
            0.1, 100.0, "Simulated seconds per wall second (trajectory time runs this fast)"))
        rate = declare(self, "rate_hz", 100.0, fp(100.0, 1000.0, "Integration rate (Hz)", True))
        state_rate = declare(self, "state_rate_hz", 50.0, fp(
            1.0, 1000.0, "joint_states / outlet rate (Hz)", True))
        self.noise = math.radians(declare(self, "joint_noise_deg", 0.0, fp(
            0.0, 10.0, "Std-dev of gaussian noise on the published joint positions (deg)")))
        droop = declare(self, "gravity_droop_m", 0.0, fp(
            0.0, 5.0, "Static sag of the outlet at full horizontal reach (m), scaled by "
                      "(reach/total)^2; the paper measured 0.35 m at 46 m"))
        max_age = declare(self, "max_command_age", MAX_COMMAND_AGE, fp(
            0.05, 60.0, "Trajectories whose header.stamp is older (or further in the future) "
                        "than this are refused (s)"))
        tolerance = declare(self, "start_tolerance_deg", 5.0, fp(
            0.0, 90.0, "Largest gap between the boom and a trajectory's first point (deg)"))
        feedback = declare(self, "stroke_feedback_time", 0.5, fp(
            0.01, 10.0, "Time constant of the stroke (and slew) position feedback (s)", True))
        max_points = declare(self, "max_trajectory_points", 2000, ParameterDescriptor(
            description="Trajectories with more points are refused (too_long)",
            integer_range=[IntegerRange(from_value=2, to_value=100000, step=0)]))
        max_duration = declare(self, "max_trajectory_duration", 600.0, fp(
            1.0, 3600.0, "Trajectories longer than this (simulated s) are refused (too_long)"))
        self.dead_man_lease = declare(self, "dead_man_lease", 0.5, fp(
            0.05, 10.0, "Liveliness lease the sim requests on the command topics (s): "
                        "publishers offering at most this are covered by the dead-man", True))
        self.dead_man_timeout = declare(self, "dead_man_timeout", 1.0, fp(
            0.1, 30.0, "The boom is at rest this long after a command publisher's last sign "
                       "of life, lease included (s); more than dead_man_lease"))
        if self.dead_man_timeout <= self.dead_man_lease:
            raise StartupError(f"parameter dead_man_timeout: {self.dead_man_timeout:g} s is not "
                               f"more than dead_man_lease {self.dead_man_lease:g} s")
        self.publish_cylinders = declare(self, "publish_cylinder_states", True,
                                         ParameterDescriptor(description="Publish "
                                                             "boom/cylinder_states"))
        transport = np.rad2deg(config.boom.transport_pose).tolist()
        pose = declare(self, "initial_pose_deg", transport, ParameterDescriptor(
            description="Initial joint angles [slew, arm_1 .. arm_n] (deg); default the "
                        "transport pose", read_only=True))
        q0 = np.deg2rad(np.asarray(pose, dtype=float))
        if q0.shape != (config.boom.n_joints,):
            raise StartupError(f"parameter initial_pose_deg: expected {config.boom.n_joints} "
                               f"values, got {q0.size}")
        outside = np.flatnonzero((q0 < config.boom.joint_min - 1e-9)
                                 | (q0 > config.boom.joint_max + 1e-9))
        if outside.size:
            j = int(outside[0])
            raise StartupError(f"parameter initial_pose_deg: {config.boom.joint_names[j]} at "
                               f"{pose[j]:g} deg is outside its limits")
        limits = CommandLimits(max_points=max_points, max_duration=max_duration,
                               ground_depth=config.boom.ground_depth, max_age=max_age)
        self.sim = BoomSimulation(config, q0, source, feedback, math.radians(tolerance),
                                  limits, time_scale)
        self.sim.droop = droop
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._lock = threading.Lock()
        self._rng = np.random.default_rng()
        self._joint_names = list(config.boom.joint_names)
        self._cyl_names = cylinder_names(config.boom.n_arms)
        self._pairing = HalfPairing()
        self._alive: dict[str, int] = {}           # lease-offering command publishers alive
        self._warned_no_lease: set[str] = set()
        self._routine_log = LogGate(ROUTINE_LOG_BURST, ROUTINE_LOG_WINDOW, "trajectory events")
        self._stop_echoes = StopEchoes()

        halves = {"/boom/joint_trajectory": "joints"}
        if source == "cylinders":
            halves["/boom/cylinder_commands"] = "cylinders"
        for topic, half in halves.items():
            subscription(self, JointTrajectory, topic, partial(self._on_command, half), raw=True)
            spec = TOPICS[topic].subscribe
            watch = QoSProfile(history=spec.history, depth=1, reliability=spec.reliability,
                               durability=spec.durability,
                               liveliness_lease_duration=Duration(seconds=self.dead_man_lease))
            self.create_subscription(
                JointTrajectory, relative(topic), self._ignore, watch, raw=True,
                event_callbacks=SubscriptionEventCallbacks(
                    liveliness=partial(self._on_liveliness, topic),
                    incompatible_qos=partial(self._on_no_lease, topic)))
        subscription(self, Empty, "/boom/stop", self._on_stop)
        subscription(self, Empty, "/boom/resume", self._on_resume)
        subscription(self, Bool, "/boom/stopped", self._on_stopped)
        self._stopped_pub = publisher(self, Bool, "/boom/stopped")
        self._execution_pub = publisher(self, DiagnosticStatus, "/boom/execution")
        self._js_pub = publisher(self, JointState, "/joint_states")
        self._outlet_pub = publisher(self, PointStamped, "/boom/outlet")
        self._cyl_pub = publisher(self, JointState, "/boom/cylinder_states")
        self._running = True
        self._wake = threading.Event()
        self._loop_thread = threading.Thread(target=self._loop, name="boom_sim_loop", daemon=True,
                                             args=(1.0 / rate, 1.0 / state_rate))
        self._loop_thread.start()
        self.get_logger().info(
            f"simulating {len(self._joint_names)} joints from "
            f"{np.round(pose, 1).tolist()} deg, following {source}, time_scale "
            f"{time_scale:g}, {rate:g} Hz; dead-man lease {self.dead_man_lease:g} s, "
            f"timeout {self.dead_man_timeout:g} s")

    def destroy_node(self) -> None:
        self._running = False
        self._wake.set()
        self._loop_thread.join(timeout=5.0)
        super().destroy_node()

    def _on_set_parameters(self, params: list) -> SetParametersResult:
        for p in params:
            if p.name == "dead_man_timeout" and float(p.value) <= self.dead_man_lease:
                return SetParametersResult(successful=False, reason=(
                    f"dead_man_timeout must be more than dead_man_lease "
                    f"{self.dead_man_lease:g} s"))
        with self._lock:
            sim = self.sim
            for p in params:
                if p.name == "time_scale":
                    sim.time_scale = float(p.value)
                elif p.name == "joint_noise_deg":
                    self.noise = math.radians(float(p.value))
                elif p.name == "gravity_droop_m":
                    sim.droop = float(p.value)
                elif p.name == "max_command_age":
                    sim.limits = replace(sim.limits, max_age=float(p.value))
                elif p.name == "max_trajectory_points":
                    sim.limits = replace(sim.limits, max_points=int(p.value))
                elif p.name == "max_trajectory_duration":
                    sim.limits = replace(sim.limits, max_duration=float(p.value))
                elif p.name == "start_tolerance_deg":
                    sim.start_tolerance = math.radians(float(p.value))
                elif p.name == "dead_man_timeout":
                    self.dead_man_timeout = float(p.value)
                elif p.name == "publish_cylinder_states":
                    self.publish_cylinders = bool(p.value)
        return SetParametersResult(successful=True)

    # ---- commands --------------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_command(self, half: str, data: bytes) -> None:
        now = self._now()
        names = self._joint_names if half == "joints" else self._cyl_names
        key, stamp = "?", 0.0
        try:
            sec, nanosec, n_points = peek_trajectory(data)
            key, stamp = f"{sec}.{nanosec:09d}", sec + nanosec * 1e-9
            limits = self.sim.limits
            check_points(n_points, limits)
            most = BYTES_PER_MESSAGE + limits.max_points * (
                BYTES_PER_POINT + BYTES_PER_VALUE * len(names))
            if len(data) > most:
                raise Refused("too_long", f"{len(data)} bytes, more than the {most} that "
                                          f"max_trajectory_points {limits.max_points} allow")
            check_stamp(stamp, now, limits)
            ref = reference_from_message(deserialize_message(data, JointTrajectory), names)
            check_reference(ref, half, self.config, limits)
        except Refused as exc:
            self._refuse(key, half, exc.reason, exc.message)
            return
        except Exception as exc:   # noqa: BLE001 - any undecodable message is refused
            self._refuse(key, half, "malformed", str(exc).splitlines()[0] if str(exc) else
                         type(exc).__name__)
            return
        with self._lock:
            if ref.size == 0:
                active = self.sim.active
                if active is not None and active.key == key and active.empty:
                    return      # the other half of a hold already being followed
                self._pairing.clear()
                command: Command | None = Command(
                    key, stamp, no_points(len(self._joint_names)),
                    no_points(len(self._cyl_names)) if self.sim.source == "cylinders" else None)
            elif self.sim.source == "joints":
                command = Command(key, stamp, ref)
            else:
                command = self._pairing.offer(half, key, stamp, ref)
            if command is not None:
                self.sim.submit(command, now)
            self._publish_events()
        self._wake.set()

    def _refuse(self, key: str, half: str, reason: str, message: str) -> None:
        with self._lock:
            self.sim.refuse(key, half, reason, message)
            self._publish_events()

    @staticmethod
    def _ignore(_data: bytes) -> None:
        """The watching subscriptions exist for their liveliness events only."""

    def _on_liveliness(self, topic: str, info: object) -> None:
        self._alive[topic] = int(info.alive_count)
        if info.alive_count_change >= 0:
            return
        budget = max(self.dead_man_timeout - self.dead_man_lease, 0.0)
        with self._lock:
            acted = self.sim.dead_man(budget * self.sim.time_scale, self._now())
            if acted:
                self._pairing.clear()
                self.get_logger().error(
                    f"DEAD-MAN: a publisher of {topic} lost liveliness; stopping smoothly")
            self._publish_events()
        self._wake.set()

    def _on_no_lease(self, topic: str, info: object) -> None:
        if topic in self._warned_no_lease:
            return
        self._warned_no_lease.add(topic)
        self.get_logger().warning(
            f"a publisher of {topic} offers no liveliness lease of at most "
            f"{self.dead_man_lease:g} s (incompatible: "
            f"{getattr(info.last_policy_kind, 'name', info.last_policy_kind)}): its trajectories "
            f"run without the dead-man")

    def _publish_events(self) -> None:
        """Publish the simulation's events (called with the lock held, so they stay ordered)."""
        for event in self.sim.drain_events():
            self._execution_pub.publish(self._event_message(event))
            what = HALF_NAMES.get(event.source, "trajectory")
            text = f"{what} {event.kind}" + (f": {event.message}" if event.message else "") + \
                f" [trajectory {event.key}" + (f", {event.reason}]" if event.reason else "]")
            if event.kind == "refused" or event.reason == "dead_man":
                self.get_logger().warning(text)
            elif event.kind != "aborted" or event.reason == "replaced":
                if self._routine_log.admit(time.monotonic()):
                    self.get_logger().info(text)
            else:
                self.get_logger().info(text)

    def _event_message(self, event: Event) -> DiagnosticStatus:
        level = EVENT_LEVELS[event.kind]
        if event.reason == "dead_man":
            level = DiagnosticStatus.ERROR
        values = {"event": event.kind, "trajectory_stamp": event.key, "source": event.source,
                  "time_scale": f"{self.sim.time_scale:g}", **event.values}
        if event.reason:
            values["reason"] = event.reason
        if event.kind == "accepted":
            values["dead_man"] = "liveliness" if any(self._alive.values()) else "none"
        message = event.message or {
            "accepted": "accepted", "started": "started",
            "finished": f"finished, outlet error {event.values.get('outlet_error_m', '?')} m",
        }.get(event.kind, event.kind)
        return DiagnosticStatus(
            level=level, name=f"{NODE_NAME}: trajectory {event.key}", message=message,
            hardware_id="boom_base", values=[KeyValue(key=k, value=v) for k, v in values.items()])

    # ---- stop state ------------------------------------------------------------------------
    def _stop(self, why: str) -> None:
        with self._lock:
            was = self.sim.stopped
            self.sim.stop()
            self._pairing.clear()
            self._publish_events()
        if not was:
            self._stopped_pub.publish(Bool(data=True))
        self.get_logger().warning(f"EMERGENCY STOP ({why}): holding; resume, then send a new "
                                  f"trajectory")

    def _on_stop(self, _msg: Empty) -> None:
        self._stop_echoes.commanded(time.monotonic())
        self._stop("boom/stop")

    def _on_stopped(self, msg: Bool) -> None:
        if msg.data and not self.sim.stopped and \
                self._stop_echoes.counts(time.monotonic()):
            self._stop("boom/stopped is true")

    def _on_resume(self, _msg: Empty) -> None:
        with self._lock:
            self._stop_echoes.commanded(time.monotonic())
            was = self.sim.resume()
        if was:
            self._stopped_pub.publish(Bool(data=False))
            self.get_logger().info("resumed: waiting for a new trajectory")

    # ---- integration and state -------------------------------------------------------------
    def _loop(self, step_period: float, state_period: float) -> None:
        """Integrate at ``rate_hz`` while there is work, publish the state at ``state_rate_hz``."""
        last = next_state = time.monotonic()
        while self._running:
            stamp = None
            with self._lock:
                # Wall time and ROS time of the step read together, inside the lock: the state is
                # the state of ``stamp``, however long the lock took.
                now = time.monotonic()
                lost = now - last - MAX_TICK
                wall, last = min(now - last, MAX_TICK), now
                busy = self.sim.busy
                if busy and lost > 0.0:
                    self.get_logger().warning(
                        f"control loop stalled {lost + MAX_TICK:.2f} s (a loaded machine): "
                        f"{lost * self.sim.time_scale:.2f} s of simulated motion lost, the "
                        "boom now behind its time-aligned reference and catching up")
                if busy:
                    stamp = self.get_clock().now()
                    self.sim.step(wall * self.sim.time_scale, stamp.nanoseconds * 1e-9)
                    self._publish_events()
                    busy = self.sim.busy
            if now >= next_state:
                self._publish_state(stamp or self.get_clock().now())
                next_state = max(next_state + state_period, now)
                with self._lock:           # the gate is also fed under the lock
                    note = self._routine_log.summary(now)
                if note:
                    self.get_logger().info(note)
            wake = min(next_state, now + step_period) if busy else next_state
            self._wake.wait(max(0.0, wake - time.monotonic()))
            self._wake.clear()

    def _publish_state(self, when: Time) -> None:
        """Publish the state, stamped with the time it is the state of (``when``)."""
        with self._lock:
            q, qd = self.sim.q.copy(), self.sim.qd.copy()
            stroke, speed, current = (self.sim.stroke.copy(), self.sim.rod_speed.copy(),
                                      self.sim.current.copy())
            tip = self.sim.outlet()
        stamp = when.to_msg()
        msg = JointState(name=self._joint_names)
        msg.header.stamp = stamp
        noisy = q + self._rng.normal(0.0, self.noise, q.shape) if self.noise > 0 else q
        msg.position, msg.velocity = noisy.tolist(), qd.tolist()
        self._js_pub.publish(msg)
        point = PointStamped()
        point.header.stamp, point.header.frame_id = stamp, "boom_base"
        point.point.x, point.point.y, point.point.z = (float(v) for v in tip)
        self._outlet_pub.publish(point)
        if self.publish_cylinders:
            cyl = JointState(name=self._cyl_names)
            cyl.header.stamp = stamp
            cyl.position, cyl.velocity, cyl.effort = (stroke.tolist(), speed.tolist(),
                                                      current.tolist())
            self._cyl_pub.publish(cyl)


def main(args: list[str] | None = None) -> int:
    """``ros2 run boom_planner boom_sim_node``: exit 0 on SIGINT, 2 on bad parameters."""
    return run_node(NODE_NAME, BoomSimNode, args=args)


if __name__ == "__main__":
    sys.exit(main())
