"""boom_sim_node: a simulated boom driven through its hydraulic cylinders (or its joints).

Topics (relative names; QoS from ``ros/topics.py``)::

    sub  boom/cylinder_commands  trajectory_msgs/JointTrajectory  (command_source: cylinders)
    sub  boom/joint_trajectory   trajectory_msgs/JointTrajectory  joints mode; slew in cylinders
    sub  boom/stop, boom/resume  std_msgs/Empty
    pub  joint_states            sensor_msgs/JointState    state_rate_hz (50 Hz), optional noise
    pub  boom/outlet             geometry_msgs/PointStamped FK + optional gravity droop
    pub  boom/cylinder_states    sensor_msgs/JointState    cylinder_i: stroke (m), rod speed
                                                           (m/s), effort = valve current (mA)

Integration (timer at ``rate_hz`` >= 100 Hz; each tick advances ``time_scale`` x the elapsed wall
time of simulated time, in sub-steps of at most 10 ms; a trajectory's ``time_from_start`` is
simulated time, so ``time_scale: 10.0`` runs a 110 s unfolding in 11 s of wall time).

``command_source: cylinders`` (default): the state is the cylinders' strokes.  Per sub-step, with
the commanded stroke ``s_ref``, valve current ``i_ff`` (the points' ``effort``) at the current
trajectory time::

    v_cmd = rod_speed(valve_flow(i_ff)) + (s_ref - s) / stroke_feedback_time     (P on stroke)
    i     = valve_current(flow(v_cmd))          the current the controller puts on the valve
    Q     = valve_flow(i)                       deadband, saturation, pump flow sharing
    Q     = Q_prev + clip(Q - Q_prev, +-Q_rated h / valve_ramp_time)   amplifier ramp
    v     = clip(rod_speed(Q), -max_retract_speed, max_extend_speed)
    s     = clip(s + v h, strokes of the joint range)

and the arm angles come from the strokes only through the hydraulics model's inverse linkage
``theta(L)``: a wrong stroke conversion in the planner ends the boom in the wrong place, a wrong
valve current shows as lag the stroke feedback has to make up.  The slew (a hydraulic motor with
a rate limit, no cylinder) follows the slew joint of the ``boom/joint_trajectory`` that carries the
same ``header.stamp`` as the cylinder commands (feed-forward velocity + the same P term, limited
to ``hydraulics.slew_max_rate_deg_s``); execution starts when both halves have arrived.

``command_source: joints``: positions interpolated linearly in ``time_from_start``.

In both modes a trajectory whose first point is more than ``start_tolerance_deg`` from the boom is
refused, a smaller offset is blended out over the first second; trajectories older than
``max_command_age`` (header stamp vs now, a dead-man rule), with unknown or missing names, ragged
or non-finite points, or received while stopped are refused with a log line.  An empty trajectory
holds the boom.  ``boom/stop`` drops the trajectory and closes the valves at once: the boom holds
its angles from the next control tick until a new trajectory arrives after ``boom/resume``.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import PointStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Empty
from trajectory_msgs.msg import JointTrajectory

from boom_planner.config import ConfigError, PlannerConfig, config_from_params
from boom_planner.kinematics import outlet

from boom_planner.ros.messages import cylinder_names, from_duration, stamp_seconds, stamp_text
from boom_planner.ros.parameters import StartupError, declare, declare_core_parameters
from boom_planner.ros.spin import run_node
from boom_planner.ros.topics import publisher, subscription

NODE_NAME = "boom_sim_node"
#: Default max_command_age (s).  Above Fast DDS's default heartbeat period (3 s): a reliable
#: sample whose first send is lost is repaired at the next heartbeat, and 1 s refused the
#: README's demo now and then (cylinder commands 2.65 s after their stamp, joint trajectory on
#: time; seen in tests at 1.14-2.44 s).  A late trajectory still starts from its first point on
#: arrival, and only if that point is where the boom is (``start_tolerance_deg``).
MAX_COMMAND_AGE = 5.0
#: Longest simulated sub-step (s).
MAX_SUBSTEP = 0.01
#: Longest wall time one tick may integrate (s): a stalled process does not jump the boom.
MAX_TICK = 0.1
#: Simulated time over which a trajectory's start offset is blended out (s).
BLEND_TIME = 1.0


@dataclass
class Reference:
    """A trajectory ready to follow: times (K,), values (K, m), optional rates / currents."""

    t: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None
    effort: np.ndarray | None
    stamp: str

    def at(self, tau: float, what: np.ndarray) -> np.ndarray:
        if tau >= self.t[-1]:
            return what[-1].copy()
        return np.array([np.interp(tau, self.t, what[:, j]) for j in range(what.shape[1])])

    @property
    def duration(self) -> float:
        return float(self.t[-1])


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
        values = np.array(rows, dtype=float)[:, order]
        if not np.all(np.isfinite(values)):
            raise ValueError(f"non-finite {field}")
        return values

    return Reference(t, column("positions", True), column("velocities", False),
                     column("effort", False), stamp_text(msg.header.stamp))


class BoomSimulation:
    """The boom's state and its integration, free of ROS (see the module docstring)."""

    def __init__(self, config: PlannerConfig, q0: np.ndarray, source: str,
                 feedback_time: float, start_tolerance: float) -> None:
        self.config = config
        self.boom = config.boom
        self.hyd = config.hydraulics
        self.source = source
        self.feedback_time = feedback_time
        self.start_tolerance = start_tolerance
        self.q = np.clip(np.asarray(q0, dtype=float), self.boom.joint_min, self.boom.joint_max)
        self.qd = np.zeros_like(self.q)
        n = self.boom.n_arms
        self.stroke = self.hyd.cylinder_lengths(self.q[1:]) - self.hyd.min_length
        self.stroke_lo = self.hyd.joint_length_min - self.hyd.min_length
        self.stroke_hi = self.hyd.joint_length_max - self.hyd.min_length
        self.flow = np.zeros(n)
        self.rod_speed = np.zeros(n)
        self.current = np.zeros(n)
        self.joints_ref: Reference | None = None     # joints mode, or the slew in cylinder mode
        self.cylinder_ref: Reference | None = None
        self.tau = 0.0
        self.offset = np.zeros_like(self.q)
        self.stopped = False

    @property
    def moving(self) -> bool:
        return self.joints_ref is not None or self.cylinder_ref is not None

    def hold(self) -> None:
        """Drop the trajectory and close the valves: the boom stays where it is."""
        self.joints_ref = self.cylinder_ref = None
        self.flow[:] = 0.0
        self.rod_speed[:] = 0.0
        self.current[:] = 0.0
        self.qd[:] = 0.0

    def start(self, joints: Reference, cylinders: Reference | None) -> None:
        """Begin following; ValueError when the trajectory starts too far from the boom."""
        if not joints.t.size:
            self.hold()
            return
        if cylinders is not None:
            q_first = np.concatenate((joints.positions[0, :1], self.hyd.joint_angles_from_lengths(
                cylinders.positions[0] + self.hyd.min_length)))
        else:
            q_first = joints.positions[0]
        gap = np.abs(q_first - self.q)
        if gap.max() > self.start_tolerance:
            j = int(np.argmax(gap))
            raise ValueError(f"trajectory starts {math.degrees(gap[j]):.2f} deg from the boom at "
                             f"{self.boom.joint_names[j]} (start_tolerance_deg "
                             f"{math.degrees(self.start_tolerance):g})")
        self.offset = self.q - q_first
        self.joints_ref, self.cylinder_ref, self.tau = joints, cylinders, 0.0

    def step(self, dt: float) -> None:
        """Advance ``dt`` seconds of simulated time."""
        if self.stopped or not self.moving:
            self.qd[:] = 0.0
            return
        steps = max(1, int(math.ceil(dt / MAX_SUBSTEP - 1e-9)))
        h = dt / steps
        q_before = self.q.copy()
        if self.cylinder_ref is None:
            self.tau += dt
            ref = self.joints_ref
            blend = max(0.0, 1.0 - self.tau / BLEND_TIME)
            self.q = np.clip(ref.at(self.tau, ref.positions) + blend * self.offset,
                             self.boom.joint_min, self.boom.joint_max)
        else:
            for _ in range(steps):
                self.tau += h
                self._hydraulic_substep(h)
            self.q[1:] = self.hyd.joint_angles_from_lengths(self.stroke + self.hyd.min_length)
        self.qd = (self.q - q_before) / dt

    def _hydraulic_substep(self, h: float) -> None:
        hyd, cyl, joints = self.hyd, self.cylinder_ref, self.joints_ref
        s_ref = cyl.at(self.tau, cyl.positions)
        past_end = self.tau >= cyl.duration
        i_ff = np.zeros_like(s_ref) if past_end or cyl.effort is None else \
            cyl.at(self.tau, cyl.effort)
        v_cmd = hyd.flow_to_rod_speed(hyd.valve_current_to_flow(i_ff)) + \
            (s_ref - self.stroke) / self.feedback_time
        self.current = hyd.flow_to_valve_current(hyd.rod_speed_to_flow(v_cmd))
        target = hyd.valve_current_to_flow(self.current)
        ramp = hyd.valve_max_flow * h / hyd.valve_ramp_time
        self.flow = self.flow + np.clip(target - self.flow, -ramp, ramp)
        self.rod_speed = np.clip(hyd.flow_to_rod_speed(self.flow), -hyd.max_retract_speed,
                                 hyd.max_extend_speed)
        self.stroke = np.clip(self.stroke + self.rod_speed * h, self.stroke_lo, self.stroke_hi)
        # The slew motor: feed-forward rate + P on the angle, within the slew rate.
        slew_ref = joints.at(self.tau, joints.positions[:, :1])[0]
        rate = 0.0
        if joints.velocities is not None and self.tau < joints.duration:
            rate = joints.at(self.tau, joints.velocities[:, :1])[0]
        rate += (slew_ref - self.q[0]) / self.feedback_time
        rate = float(np.clip(rate, -hyd.slew_max_rate, hyd.slew_max_rate))
        self.q[0] = float(np.clip(self.q[0] + rate * h, self.boom.joint_min[0],
                                  self.boom.joint_max[0]))

    def outlet(self, droop: float) -> np.ndarray:
        """FK outlet, lowered by ``droop * (horizontal reach / total reach)^2`` (static sag)."""
        p = outlet(self.boom, self.q)
        p[2] -= droop * (math.hypot(p[0], p[1]) / self.boom.reach) ** 2
        return p


class BoomSimNode(Node):
    """ROS wrapper of :class:`BoomSimulation`."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        values = declare_core_parameters(self, read_only=lambda name: True)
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
        self.time_scale = declare(self, "time_scale", 1.0, fp(
            0.1, 100.0, "Simulated seconds per wall second (trajectory time runs this fast)"))
        rate = declare(self, "rate_hz", 100.0, fp(100.0, 1000.0, "Integration rate (Hz)", True))
        state_rate = declare(self, "state_rate_hz", 50.0, fp(
            1.0, 1000.0, "joint_states / outlet rate (Hz)", True))
        self.noise = math.radians(declare(self, "joint_noise_deg", 0.0, fp(
            0.0, 10.0, "Std-dev of gaussian noise on the published joint positions (deg)")))
        self.droop = declare(self, "gravity_droop_m", 0.0, fp(
            0.0, 5.0, "Static sag of the outlet at full horizontal reach (m), scaled by "
                      "(reach/total)^2; the paper measured 0.35 m at 46 m"))
        self.max_age = declare(self, "max_command_age", MAX_COMMAND_AGE, fp(
            0.05, 60.0, "Trajectories whose header.stamp is older than this are refused (s)"))
        tolerance = declare(self, "start_tolerance_deg", 5.0, fp(
            0.0, 90.0, "Largest gap between the boom and a trajectory's first point (deg)"))
        feedback = declare(self, "stroke_feedback_time", 0.5, fp(
            0.01, 10.0, "Time constant of the stroke (and slew) position feedback (s)", True))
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
        self.sim = BoomSimulation(config, q0, source, feedback, math.radians(tolerance))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._lock = threading.Lock()
        self._rng = np.random.default_rng()
        self._joint_names = list(config.boom.joint_names)
        self._cyl_names = cylinder_names(config.boom.n_arms)
        self._pending: dict[str, Reference] = {}     # cylinders mode: halves waiting to pair
        self._last_tick = time.monotonic()

        control = MutuallyExclusiveCallbackGroup()
        output = MutuallyExclusiveCallbackGroup()
        subscription(self, JointTrajectory, "/boom/joint_trajectory", self._on_joint_trajectory,
                     callback_group=control)
        if source == "cylinders":
            subscription(self, JointTrajectory, "/boom/cylinder_commands",
                         self._on_cylinder_commands, callback_group=control)
        subscription(self, Empty, "/boom/stop", self._on_stop, callback_group=control)
        subscription(self, Empty, "/boom/resume", self._on_resume, callback_group=control)
        self._js_pub = publisher(self, JointState, "/joint_states")
        self._outlet_pub = publisher(self, PointStamped, "/boom/outlet")
        self._cyl_pub = publisher(self, JointState, "/boom/cylinder_states")
        self.create_timer(1.0 / rate, self._tick, callback_group=control)
        self.create_timer(1.0 / state_rate, self._publish_state, callback_group=output)
        self.get_logger().info(
            f"simulating {len(self._joint_names)} joints from "
            f"{np.round(pose, 1).tolist()} deg, following {source}, time_scale "
            f"{self.time_scale:g}, {rate:g} Hz")

    def _on_set_parameters(self, params: list) -> object:
        from rcl_interfaces.msg import SetParametersResult
        for p in params:
            if p.name == "time_scale":
                self.time_scale = float(p.value)
            elif p.name == "joint_noise_deg":
                self.noise = math.radians(float(p.value))
            elif p.name == "gravity_droop_m":
                self.droop = float(p.value)
            elif p.name == "max_command_age":
                self.max_age = float(p.value)
            elif p.name == "start_tolerance_deg":
                self.sim.start_tolerance = math.radians(float(p.value))
            elif p.name == "publish_cylinder_states":
                self.publish_cylinders = bool(p.value)
        return SetParametersResult(successful=True)

    # ---- commands --------------------------------------------------------------------------
    def _check_fresh(self, msg: JointTrajectory, what: str) -> bool:
        if self.sim.stopped:
            self.get_logger().warning(f"{what} refused: stopped (send boom/resume, then a new "
                                      f"trajectory)")
            return False
        age = self.get_clock().now().nanoseconds * 1e-9 - stamp_seconds(msg.header.stamp)
        if age > self.max_age:
            self.get_logger().warning(f"{what} refused: header.stamp is {age:.2f} s old "
                                      f"(max_command_age {self.max_age:g} s)")
            return False
        return True

    def _on_joint_trajectory(self, msg: JointTrajectory) -> None:
        if not self._check_fresh(msg, "joint trajectory"):
            return
        try:
            ref = reference_from_message(msg, self._joint_names)
        except ValueError as exc:
            self.get_logger().warning(f"joint trajectory refused: {exc}")
            return
        if self.sim.source == "joints":
            self._start(ref, None)
        else:
            self._pair("joints", ref)

    def _on_cylinder_commands(self, msg: JointTrajectory) -> None:
        if not self._check_fresh(msg, "cylinder commands"):
            return
        try:
            ref = reference_from_message(msg, self._cyl_names)
        except ValueError as exc:
            self.get_logger().warning(f"cylinder commands refused: {exc}")
            return
        self._pair("cylinders", ref)

    def _pair(self, half: str, ref: Reference) -> None:
        """Cylinder mode: start when both halves of one plan (same stamp) are here."""
        other = "cylinders" if half == "joints" else "joints"
        mate = self._pending.pop(other, None)
        if mate is not None and mate.stamp == ref.stamp:
            self._pending.clear()
            joints, cylinders = (ref, mate) if half == "joints" else (mate, ref)
            self._start(joints, cylinders)
        else:
            self._pending = {half: ref}

    def _start(self, joints: Reference, cylinders: Reference | None) -> None:
        with self._lock:
            try:
                self.sim.start(joints, cylinders)
            except ValueError as exc:
                self.get_logger().warning(f"trajectory refused: {exc}")
                return
        self.get_logger().info(f"following a {joints.duration:.1f} s trajectory "
                               f"({'cylinders' if cylinders is not None else 'joints'}, "
                               f"{joints.t.size} points)")

    def _on_stop(self, _msg: Empty) -> None:
        with self._lock:
            self.sim.stopped = True
            self.sim.hold()
            self._pending.clear()
        self.get_logger().warning("EMERGENCY STOP: holding; resume, then send a new trajectory")

    def _on_resume(self, _msg: Empty) -> None:
        with self._lock:
            was, self.sim.stopped = self.sim.stopped, False
        if was:
            self.get_logger().info("resumed: waiting for a new trajectory")

    # ---- integration and state -------------------------------------------------------------
    def _tick(self) -> None:
        now = time.monotonic()
        wall, self._last_tick = min(now - self._last_tick, MAX_TICK), now
        with self._lock:
            self.sim.step(wall * self.time_scale)

    def _publish_state(self) -> None:
        with self._lock:
            q, qd = self.sim.q.copy(), self.sim.qd.copy()
            stroke, speed, current = (self.sim.stroke.copy(), self.sim.rod_speed.copy(),
                                      self.sim.current.copy())
            tip = self.sim.outlet(self.droop)
        stamp = self.get_clock().now().to_msg()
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
    return run_node(NODE_NAME, BoomSimNode, threads=2, args=args)


if __name__ == "__main__":
    sys.exit(main())
