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

"""The simulated boom, free of ROS: what it accepts, how it switches and stops, how it moves.

``boom_sim_node`` wraps :class:`BoomSimulation`; everything that decides what the boom does is
here, as plain code.

Commands.  A :class:`Command` is one trajectory (the ``boom/joint_trajectory`` half, plus in
cylinder mode the ``boom/cylinder_commands`` half with the same ``header.stamp``), keyed by the
stamp as ``sec.nanosec``.  Before it is accepted every half passes :func:`check_reference`: at
most ``max_points`` points and ``max_duration`` seconds, every point inside the joint limits
(joints) or the stroke range (cylinders) and every arm point of the joint half above the ground
plane (``z >= -ground_depth`` in ``boom_base``).  A command that fails is refused whole, never
clipped.

Replacement (joint_trajectory_controller semantics)::

    stamp 0, or stamp <= now    start now: from tau = (now - stamp) * time_scale when it replaces
                                an executing trajectory (time-aligned), else from its first point
    stamp > now                 pending: the current trajectory continues until ROS time reaches
                                the stamp, then the new one takes over at tau = (now - stamp) *
                                time_scale; a newer pending command replaces an older one
    no points                   hold: decelerate to rest within the acceleration limits, hold

At the start (and at a switch) the reference must lie within ``start_tolerance`` of the boom,
else the command is refused (``start_offset``); at a switch the boom then stops smoothly.  In
joints mode a start offset below the tolerance is blended out over ``BLEND_TIME``.

Smooth stop (hold, dead-man, a switch refused): from the measured joint velocity ``v`` every
joint decelerates uniformly, all reaching rest together at ``T = max_j |v_j| / a_j`` (``a`` the
``trajectory.max_acceleration`` limits), so the boom keeps its direction of motion; a dead-man
stop shortens ``T`` to its time budget when that is shorter.  In cylinder mode the stop reference
is turned into strokes and valve currents (:meth:`HydraulicsModel.cylinder_trajectory`) and driven
through the hydraulics like any trajectory.  ``stop()`` (the e-stop) instead closes the valves at
once.

Events (:class:`Event`), for ``boom/execution``: ``accepted`` and ``refused`` on arrival,
``started`` when the reference begins to be followed, ``finished`` when the reference is past its
end and the boom has settled (joint speed below ``SETTLE_SPEED``, or ``SETTLE_TIME`` after the
end), ``aborted`` on a stop, a replacement or the dead-man.

Integration (per ``step(dt)``, ``dt`` simulated seconds, in sub-steps of at most ``MAX_SUBSTEP``).
``source="cylinders"``: the state is the cylinders' strokes.  Per sub-step, with the commanded
stroke ``s_ref`` and valve current ``i_ff`` (the points' ``effort``) at the trajectory time::

    v_cmd = rod_speed(valve_flow(i_ff)) + (s_ref - s) / stroke_feedback_time     (P on stroke)
    i     = valve_current(flow(v_cmd))          the current the controller puts on the valve
    Q     = valve_flow(i)                       deadband, saturation, pump flow sharing
    Q     = Q_prev + clip(Q - Q_prev, +-Q_rated h / valve_ramp_time)   amplifier ramp
    v     = clip(rod_speed(Q), -max_retract_speed, max_extend_speed)
    s     = clip(s + v h, strokes of the joint range)

and the arm angles come from the strokes only through the inverse linkage ``theta(L)``.  The slew
(a hydraulic motor with a rate limit) follows the joint half's slew: feed-forward velocity + the
same P term, limited to ``hydraulics.slew_max_rate_deg_s``.  ``source="joints"``: positions
interpolated linearly in ``time_from_start``.  At rest (no trajectory, nothing pending) a step
does no work.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .config import PlannerConfig
from .kinematics import joint_points, outlet

#: Longest simulated sub-step of the hydraulics (s).
MAX_SUBSTEP = 0.01
#: Simulated time over which a joints-mode start offset is blended out (s).
BLEND_TIME = 1.0
#: Joint speed below which a finished reference counts as settled (rad/s).
SETTLE_SPEED = math.radians(0.02)
#: Longest settling after a reference's end before it is reported finished anyway (simulated s).
SETTLE_TIME = 10.0
#: Sample period of a smooth-stop reference (simulated s).
STOP_SAMPLE = 0.05
#: Numerical slack of the joint (rad) and stroke (m) limit checks and of the ground plane (m).
LIMIT_TOLERANCE = 1e-6

SOURCES = ("cylinders", "joints")


class Refused(ValueError):
    """A command the sim will not follow: ``reason`` is the short code of ``boom/execution``."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(message)
        self.reason = reason
        self.message = message


@dataclass
class Reference:
    """A trajectory half ready to follow: times (K,), values (K, m), optional rates / currents."""

    t: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None = None
    effort: np.ndarray | None = None

    def at(self, tau: float, what: np.ndarray) -> np.ndarray:
        """``what`` (K, m) interpolated linearly at ``tau``; the last row beyond the end."""
        if tau >= self.t[-1]:
            return what[-1].copy()
        return np.array([np.interp(tau, self.t, what[:, j]) for j in range(what.shape[1])])

    @property
    def size(self) -> int:
        return int(self.t.size)

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if self.t.size else 0.0


@dataclass(frozen=True)
class CommandLimits:
    """What the sim accepts: points, duration (simulated s), ground, command age (s)."""

    max_points: int = 2000
    max_duration: float = 600.0
    ground_depth: float = 3.8
    max_age: float = 5.0


@dataclass
class Command:
    """One trajectory: its joint half, in cylinder mode its cylinder half, its header stamp.

    ``stamp`` is ROS time in seconds (0: unset, start now); ``key`` the stamp as ``sec.nanosec``.
    """

    key: str
    stamp: float
    joints: Reference
    cylinders: Reference | None = None

    @property
    def source(self) -> str:
        return "cylinders" if self.cylinders is not None else "joints"

    @property
    def empty(self) -> bool:
        return self.joints.size == 0 or (self.cylinders is not None and self.cylinders.size == 0)

    @property
    def duration(self) -> float:
        return self.joints.duration


@dataclass
class Event:
    """One ``boom/execution`` report (see the node for the message)."""

    kind: str                    # accepted | refused | started | finished | aborted
    key: str
    source: str
    reason: str = ""
    message: str = ""
    values: dict[str, str] = field(default_factory=dict)


def stamp_key(seconds: float) -> str:
    """ROS time in seconds as ``sec.nanosec`` (the format of the command keys)."""
    ns = int(round(seconds * 1e9))
    return f"{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}"


def check_points(n_points: int, limits: CommandLimits) -> None:
    """Refuse (``too_long``) a half with more than ``limits.max_points`` points."""
    if n_points > limits.max_points:
        raise Refused("too_long", f"{n_points} points, more than max_trajectory_points "
                                  f"{limits.max_points}")


def check_stamp(stamp: float, now: float, limits: CommandLimits) -> None:
    """Refuse (``stale``) a stamp older than ``max_age`` or further than it in the future."""
    if stamp == 0.0:
        return
    age = now - stamp
    if age > limits.max_age:
        raise Refused("stale", f"header.stamp is {age:.2f} s old (max_command_age "
                               f"{limits.max_age:g} s)")
    if -age > limits.max_age:
        raise Refused("stale", f"header.stamp is {-age:.2f} s in the future (more than "
                               f"max_command_age {limits.max_age:g} s)")


def check_reference(ref: Reference, half: str, config: PlannerConfig,
                    limits: CommandLimits) -> None:
    """Refuse a half that is too long, leaves the joint or stroke limits or goes below ground.

    ``half`` is ``joints`` (positions: the joint angles, rad) or ``cylinders`` (positions: the
    strokes, m).  The message names the point, the joint or cylinder and its value.
    """
    check_points(ref.size, limits)
    if ref.duration > limits.max_duration:
        raise Refused("too_long", f"{ref.duration:.1f} s long, more than "
                                  f"max_trajectory_duration {limits.max_duration:g} s")
    if not ref.size:
        return
    boom, hyd = config.boom, config.hydraulics
    if half == "cylinders":
        lo = hyd.joint_length_min - hyd.min_length
        hi = hyd.joint_length_max - hyd.min_length
        excess = np.maximum(lo - ref.positions, ref.positions - hi)
        if excess.max() > LIMIT_TOLERANCE:
            k, i = np.unravel_index(int(np.argmax(excess)), excess.shape)
            raise Refused("limits", f"point {k}: cylinder_{i + 1} stroke "
                                    f"{ref.positions[k, i]:.3f} m is outside its range "
                                    f"{lo[i]:.3f} .. {hi[i]:.3f} m")
        return
    excess = np.maximum(boom.joint_min - ref.positions, ref.positions - boom.joint_max)
    if excess.max() > LIMIT_TOLERANCE:
        k, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
        raise Refused("limits", f"point {k}: {boom.joint_names[j]} at "
                                f"{math.degrees(ref.positions[k, j]):.2f} deg is outside its "
                                f"limits {math.degrees(boom.joint_min[j]):g} .. "
                                f"{math.degrees(boom.joint_max[j]):g} deg")
    z = joint_points(boom, ref.positions)[..., 2]
    if z.min() < -limits.ground_depth - LIMIT_TOLERANCE:
        k, p = np.unravel_index(int(np.argmin(z)), z.shape)
        what = "the outlet" if p == boom.n_arms else f"the end of arm {p}"
        raise Refused("ground", f"point {k}: {what} at z = {z[k, p]:.2f} m is below the ground "
                                f"(ground_depth {limits.ground_depth:g} m below boom_base)")


class HalfPairing:
    """Cylinder mode: the two halves of one command (same stamp key) make a :class:`Command`."""

    def __init__(self) -> None:
        self._waiting: dict[str, tuple[str, float, Reference]] = {}

    def offer(self, half: str, key: str, stamp: float, ref: Reference) -> Command | None:
        """The command once both halves of ``key`` are here; a half of another key replaces any
        waiting one."""
        other = "cylinders" if half == "joints" else "joints"
        mate = self._waiting.pop(other, None)
        if mate is not None and mate[0] == key:
            self._waiting.clear()
            joints, cylinders = (ref, mate[2]) if half == "joints" else (mate[2], ref)
            return Command(key, stamp, joints, cylinders)
        self._waiting = {half: (key, stamp, ref)}
        return None

    def clear(self) -> None:
        self._waiting.clear()


class BoomSimulation:
    """The boom's state, its commands and its integration (see the module docstring)."""

    def __init__(self, config: PlannerConfig, q0: np.ndarray, source: str,
                 feedback_time: float, start_tolerance: float,
                 limits: CommandLimits = CommandLimits(), time_scale: float = 1.0) -> None:
        if source not in SOURCES:
            raise ValueError(f"source {source!r} is not one of {', '.join(SOURCES)}")
        self.config = config
        self.boom = config.boom
        self.hyd = config.hydraulics
        self.source = source
        self.feedback_time = feedback_time
        self.start_tolerance = start_tolerance
        self.limits = limits
        self.time_scale = time_scale
        self.droop = 0.0
        self.max_acceleration = np.asarray(config.trajectory.max_acceleration, dtype=float)
        self.q = np.clip(np.asarray(q0, dtype=float), self.boom.joint_min, self.boom.joint_max)
        self.qd = np.zeros_like(self.q)
        n = self.boom.n_arms
        self.stroke = self.hyd.cylinder_lengths(self.q[1:]) - self.hyd.min_length
        self.stroke_lo = self.hyd.joint_length_min - self.hyd.min_length
        self.stroke_hi = self.hyd.joint_length_max - self.hyd.min_length
        self.flow = np.zeros(n)
        self.rod_speed = np.zeros(n)
        self.current = np.zeros(n)
        self.active: Command | None = None       # the command being followed
        self.reported = False                    # whether ``active`` reports its own events
        self.pending: Command | None = None      # future-stamped, waiting for its stamp
        self.tau = 0.0
        self._begun_at: float | None = None      # ROS time the active command was begun at
        self.offset = np.zeros_like(self.q)      # joints mode: start offset, blended out
        self._blend_from = 0.0                   # ... from this reference time on
        self.stopped = False
        self.events: list[Event] = []

    # ---- state -----------------------------------------------------------------------------
    @property
    def busy(self) -> bool:
        """Whether a step has work to do (a trajectory to follow or one waiting for its stamp)."""
        return not self.stopped and (self.active is not None or self.pending is not None)

    def outlet(self) -> np.ndarray:
        """FK outlet, lowered by ``droop * (horizontal reach / total reach)^2`` (static sag)."""
        p = outlet(self.boom, self.q)
        p[2] -= self.droop * (math.hypot(p[0], p[1]) / self.boom.reach) ** 2
        return p

    def drain_events(self) -> list[Event]:
        events, self.events = self.events, []
        return events

    # ---- commands --------------------------------------------------------------------------
    def refuse(self, key: str, source: str, reason: str, message: str) -> None:
        self.events.append(Event("refused", key, source, reason, message))

    def submit(self, command: Command, now: float) -> bool:
        """Take a command at ROS time ``now``; False (and a ``refused`` event) when refused."""
        if self.stopped:
            self.refuse(command.key, command.source, "stopped",
                        "stopped: send boom/resume, then a new trajectory")
            return False
        try:
            check_stamp(command.stamp, now, self.limits)
        except Refused as exc:
            self.refuse(command.key, command.source, exc.reason, exc.message)
            return False
        if command.empty:
            self._accept(command, now)
            self._abort_all("replaced", f"replaced by the hold {command.key}")
            self._smooth_stop(command, None, now)
            return True
        if command.stamp > now:
            self._accept(command, command.stamp)
            if self.pending is not None:
                self._abort(self.pending, "replaced", f"replaced by {command.key} before it "
                                                      f"started")
            self.pending = command
            return True
        aligned = self.active is not None and self.reported and command.stamp > 0.0
        tau0 = (now - command.stamp) * self.time_scale if aligned else 0.0
        try:
            self._check_start(command, tau0)
        except Refused as exc:
            self.refuse(command.key, command.source, exc.reason, exc.message)
            return False
        self._accept(command, now)
        self._abort_all("replaced", f"replaced by {command.key}")
        self._begin(command, tau0, now, report=True)
        return True

    def stop(self) -> None:
        """The e-stop: abort everything and close the valves at once; stay stopped."""
        self._abort_all("stop", "emergency stop")
        self.stopped = True
        self._close_valves()

    def resume(self) -> bool:
        """Leave the stopped state (nothing moves until a new trajectory); whether it was."""
        was, self.stopped = self.stopped, False
        return was

    def dead_man(self, budget: float, now: float) -> bool:
        """The command source died: abort, stop within ``budget`` simulated s (or at the
        acceleration limits when that is sooner), drop anything pending.  Whether it acted."""
        acted = False
        if self.pending is not None:
            self._abort(self.pending, "dead_man", "the command source lost liveliness")
            self.pending, acted = None, True
        if self.active is not None and self.reported:
            self._abort(self.active, "dead_man", "the command source lost liveliness: "
                                                 "stopping smoothly")
            self._smooth_stop(None, budget, now)
            acted = True
        return acted

    # ---- internals -------------------------------------------------------------------------
    def _accept(self, command: Command, starts_at: float) -> None:
        self.events.append(Event("accepted", command.key, command.source, values={
            "starts_at": stamp_key(starts_at), "duration_s": f"{command.duration:.3f}"}))

    def _abort(self, command: Command, reason: str, message: str) -> None:
        self.events.append(Event("aborted", command.key, command.source, reason, message))

    def _abort_all(self, reason: str, message: str) -> None:
        if self.pending is not None:
            self._abort(self.pending, reason, message)
            self.pending = None
        if self.active is not None and self.reported:
            self._abort(self.active, reason, message)
        self.active = None

    def _first_joint_angles(self, command: Command, tau: float) -> np.ndarray:
        q = command.joints.at(tau, command.joints.positions)
        if command.cylinders is not None:
            strokes = command.cylinders.at(tau, command.cylinders.positions)
            q[1:] = self.hyd.joint_angles_from_lengths(strokes + self.hyd.min_length)
        return q

    def _check_start(self, command: Command, tau: float) -> None:
        gap = np.abs(self._first_joint_angles(command, tau) - self.q)
        if gap.max() > self.start_tolerance:
            j = int(np.argmax(gap))
            raise Refused("start_offset", f"trajectory starts {math.degrees(gap[j]):.2f} deg "
                          f"from the boom at {self.boom.joint_names[j]} (start_tolerance_deg "
                          f"{math.degrees(self.start_tolerance):g})")

    def _joints_position(self, tau: float) -> np.ndarray:
        """Joints mode: the active reference at ``tau`` plus what is left of the start offset."""
        ref = self.active.joints
        blend = max(0.0, 1.0 - (tau - self._blend_from) / BLEND_TIME)
        return np.clip(ref.at(tau, ref.positions) + blend * self.offset, self.boom.joint_min,
                       self.boom.joint_max)

    def _begin(self, command: Command, tau0: float, now: float, report: bool,
               within_step: bool = False, offset: np.ndarray | None = None) -> None:
        """Follow ``command`` from its time ``tau0``.  Begun between steps (``within_step``
        False), the next step integrates from ``now`` on (not from the previous step).  ``offset``:
        the boom's offset from the reference at ``tau0`` (default measured now)."""
        if self.source == "cylinders" and command.cylinders is None:
            raise ValueError("cylinder mode needs the cylinder half")
        self.offset = self.q - self._first_joint_angles(command, tau0) if offset is None \
            else offset
        self._blend_from = tau0
        self.active, self.reported, self.tau = command, report, tau0
        self._begun_at = None if within_step else now
        if report:
            self.events.append(Event("started", command.key, command.source, values={
                "starts_at": stamp_key(now), "duration_s": f"{command.duration:.3f}"}))

    def _switch(self, now: float, dt: float) -> None:
        """The pending command's stamp has come within the step of ``dt`` simulated s ending at
        ``now``: it takes over, time-aligned (its time at ``now`` is ``(now - stamp) *
        time_scale``, so it starts the step ``dt`` before that)."""
        command, self.pending = self.pending, None
        tau0 = (now - command.stamp) * self.time_scale - dt
        try:
            self._check_start(command, tau0)
        except Refused as exc:
            self.refuse(command.key, command.source, exc.reason, exc.message + " at the switch")
            if self.active is not None and self.reported:
                self._abort(self.active, "replaced", f"its replacement {command.key} was "
                                                     f"refused at the switch: stopping smoothly")
                self._smooth_stop(None, None, now)
            return
        # Where the boom would be at the end of this step on the old reference, against the new
        # one there: what is left to blend out (the step itself starts the stamp in between).
        offset = None
        if self.active is not None and self.source == "joints":
            offset = self._joints_position(self.tau + dt) - \
                command.joints.at(tau0 + dt, command.joints.positions)
        if self.active is not None and self.reported:
            self._abort(self.active, "replaced", f"replaced by {command.key}")
        self._begin(command, tau0, now, report=True, within_step=True, offset=offset)
        self._blend_from = tau0 + dt

    def stop_reference(self, budget: float | None) -> tuple[np.ndarray, np.ndarray]:
        """Times (K,) and joint angles (K, n+1) of a smooth stop from the measured state."""
        v = self.qd.copy()
        stop_time = float(np.max(np.abs(v) / self.max_acceleration))
        if budget is not None:
            stop_time = min(stop_time, max(budget, STOP_SAMPLE))
        if stop_time < 1e-6:
            return np.zeros(1), self.q[None, :].copy()
        k = max(2, int(math.ceil(stop_time / STOP_SAMPLE)) + 1)
        t = np.linspace(0.0, stop_time, k)
        deceleration = v / stop_time
        q = self.q + np.outer(t, v) - 0.5 * np.outer(t ** 2, deceleration)
        return t, np.clip(q, self.boom.joint_min, self.boom.joint_max)

    def _smooth_stop(self, hold: Command | None, budget: float | None, now: float) -> None:
        """Follow a stop reference; ``hold`` (an empty command) reports on it, else silent."""
        t, q = self.stop_reference(budget)
        qd = np.gradient(q, t, axis=0) if t.size > 1 else np.zeros_like(q)
        joints = Reference(t, q, qd)
        cylinders = None
        if self.source == "cylinders":
            cyl = self.hyd.cylinder_trajectory(t, q, qd)
            cylinders = Reference(t, cyl.stroke, cyl.rod_speed, cyl.valve_current)
        key = hold.key if hold is not None else ""
        stamp = hold.stamp if hold is not None else 0.0
        self._begin(Command(key, stamp, joints, cylinders), 0.0, now, report=hold is not None)

    def _close_valves(self) -> None:
        self.flow[:] = 0.0
        self.rod_speed[:] = 0.0
        self.current[:] = 0.0
        self.qd[:] = 0.0

    def _finish(self) -> None:
        command, self.active = self.active, None
        self._close_valves()
        if not self.reported:
            return
        q_end = command.joints.positions[-1]
        measured = self.outlet()
        error = float(np.linalg.norm(measured - outlet(self.boom, q_end)))
        self.events.append(Event("finished", command.key, command.source, values={
            "outlet": " ".join(f"{v:.4f}" for v in measured),
            "outlet_error_m": f"{error:.4f}",
            "joint_error_deg": f"{math.degrees(float(np.abs(self.q - q_end).max())):.4f}"}))

    # ---- integration -----------------------------------------------------------------------
    def step(self, dt: float, now: float) -> None:
        """Advance ``dt`` seconds of simulated time ending at ROS time ``now``."""
        if self.stopped or dt <= 0.0:
            self.qd[:] = 0.0
            return
        if self.pending is not None and now >= self.pending.stamp:
            self._switch(now, dt)
        if self.active is None:
            self.qd[:] = 0.0
            return
        if self._begun_at is not None:      # the first step runs from the begin, however long
            dt = max(now - self._begun_at, 0.0) * self.time_scale
            self._begun_at = None
            if dt <= 0.0:
                return
        q_before = self.q.copy()
        command = self.active
        if command.cylinders is None:
            self.tau += dt
            self.q = self._joints_position(self.tau)
        else:
            steps = max(1, int(math.ceil(dt / MAX_SUBSTEP - 1e-9)))
            h = dt / steps
            for _ in range(steps):
                self.tau += h
                self._hydraulic_substep(command, h)
            self.q[1:] = self.hyd.joint_angles_from_lengths(self.stroke + self.hyd.min_length)
        self.qd = (self.q - q_before) / dt
        past = self.tau - command.duration
        if past >= 0.0 and (np.abs(self.qd).max() < SETTLE_SPEED or past >= SETTLE_TIME):
            self._finish()

    def _hydraulic_substep(self, command: Command, h: float) -> None:
        hyd, cyl, joints = self.hyd, command.cylinders, command.joints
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
