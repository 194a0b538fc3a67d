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

"""Single-lever tip jog: an outlet velocity in, limit-respecting joint motion out (issue 15, 2).

The operator moves the hose end (:mod:`boom_planner.jog_command`: the outlet's velocity in
``boom_base``, or radial / vertical / slew rates in ``boom_cylindrical``); the controller moves
all five arms and the slew, one control period ``dt`` at a time, as MoveIt Servo does for an arm
(TwistStamped in, joint commands out, slowed near collisions and singularities, stopped on a
stale command).  Each :meth:`JogController.step`:

1. **Task.**  The command becomes rates about the slewing axis ``(dR, dz, dslew)`` at the current
   outlet; an outlet faster than ``jog.max_outlet_speed`` is scaled down along its direction.
   The slew alone gives the tangential part (dslew = tangential speed / radius).
2. **Differential IK on the redundancy.**  The five arm joints share the in-plane part
   ``(dR, dz) = J_p dtheta`` by weighted, damped least squares in normalised joint speeds
   ``x = dtheta / v_max``: ``x = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1 v`` minimises
   ``sum w_i x_i^2`` with Eq. 8's weights ``w_i = 1/(i+1)`` (the heavy inner arms move least).
   A joint within ``jog.limit_slowdown_deg`` of the limit it moves towards weighs
   ``(zone/distance)^2`` more, so the other arms take over its share before it stops (weighted
   least norm, Chan & Dubey 1995); one the solution drives into its limit is locked there (its
   column removed, the others solved again) and freed when, free, it would move away (a small
   active set), as the folded arms of the transport pose need.  Above ``jog.singular_value_stop``
   the solution is exact, so
   the outlet moves in the commanded direction; below it (where only motions away from the
   singularity go on, step 4) the damping rises to ``jog.damping`` (Nakamura's variable
   damping).  The singular value is that of ``J_p`` (m/rad) with a joint's column shrunk by its
   limit weight: a joint at its limit drops out, and it says whether the others can still move
   the outlet every way.
3. **Null space.**  ``(I - J^+ J)`` of the steepest descent (per second, in the weighted
   normalised speeds) of ``alpha_3 f3 + alpha_4 f4 + jog.joint_limit_weight * limits`` (Eq. 11
   tilt as the centre-of-gravity radius, Eq. 12 obstacle cost, a joint-range cost; the alphas of
   the configured weight profile), in proportion to the commanded speed (a released lever moves
   nothing) and saturated at ``jog.nullspace_gain`` of each joint's speed limit at full speed.
   Far from obstacles it is gentle (tilt and joint range); within the f4 influence distance it
   swings the arms away from the obstacle while the outlet goes on.
4. **One scale for all joints,** so the outlet keeps its direction: the smallest of the joint
   speed caps (``trajectory.max_velocity_deg``, the slewing gear's rate), each cylinder's rod
   speed and the pump flow shared by all cylinders
   (:class:`~boom_planner.hydraulics.HydraulicsModel`),
   braking before a joint limit, a slowdown within ``jog.slowdown_distance`` of a clearance that
   the motion approaches (down to ``jog.creep_fraction``), and a singularity slowdown when the
   motion lowers the smallest singular value; and where the solution cannot give the commanded
   direction (damped while leaving a singularity, or joints locked at their limits) the share
   ``1 - relative error``.  The smallest one is the step's reason.
5. **Acceleration.**  The joint velocity moves towards the scaled one by the largest common
   fraction that keeps every joint within its acceleration limit (the smaller of
   ``trajectory.max_acceleration_deg`` and the valve ramp's), so starting and stopping keep the
   direction too; positions integrate the velocity exactly (constant acceleration).
6. **The braking path is checked, not only the next sample.**  From the next state, braking all
   joints together at the acceleration limits runs along a straight joint-space segment of
   length ``qd T / 2``; it must keep every joint in its limits, every obstacle's clearance plus
   ``jog.stop_margin`` at samples no more than ``2 stop_margin`` of boom motion apart (so the
   clearance holds between them: no arm point moves further than the samples' spacing), and the
   arms from crossing (the path rule of :mod:`boom_planner.collision`).  A scale whose braking
   path fails is lowered (a ladder of smaller scales in one batch, down to braking at once), so
   the boom always keeps a way to stop *before* a clearance, never inside.  An obstacle already
   nearer than the margin (a boom started there) only has to be kept no nearer.  A braking path
   shorter (in that boom-motion metric) than every slack less the margin cannot reach a
   clearance and needs no distance query: far from obstacles a step makes one (its probe's).

No command, a stale one (older than ``jog.timeout``) or a zero twist brakes at once along that
path.  :meth:`JogController.horizon` returns a few steps followed by the braking to rest, which
is what a node streams: a newer trajectory replaces it before the braking part starts, and if
none comes (a dead planner) the boom comes to rest within the acceleration limits, on a path
that was checked.

The collision model is used through :class:`ClearanceView` only (distances, crossing depth,
clearances and names), so that a renamed method of :class:`~boom_planner.collision
.CollisionModel` is a one-line change there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .collision import CollisionModel
from .config import PlannerConfig
from .jog_command import JogCommand, cylindrical_rates, outlet_speed
from .jog_settings import JogSettings
from .kinematics import (centre_of_gravity_radius, outlet_and_jacobian, planar_points,
                         to_base_frame)
from .objectives import obstacle_cost
from .trajectory import Trajectory, joint_levers

#: rad: finite-difference step of the gradients of distances, tilt and singular values.
GRADIENT_STEP = 1e-3
#: rad: how far past a limit a braking path may end by rounding (positions are clamped).
LIMIT_ROUNDING = 1e-6
#: Relative in-plane error of the IK's solution beyond which the outlet is slowed by it (the
#: joints left free cannot give the commanded direction: damped near a singularity, or locked).
TRACKING_TOLERANCE = 0.01
#: rad: a joint this near the limit it moves towards is locked there (its column removed).
LOCK_DISTANCE = 1e-4
#: Scales tried, as shares of the planned one, when its braking path is not clear.
FALLBACK_SCALES = (0.5, 0.25, 0.1, 0.0)


class ClearanceView:
    """What the jog needs of a :class:`~boom_planner.collision.CollisionModel`, in one place."""

    def __init__(self, model: CollisionModel) -> None:
        self._model = model
        self.clearances = np.asarray(model.clearances, dtype=float)
        self.names = tuple(o.name for o in model.scene.obstacles)

    def distances(self, q: np.ndarray, horizon: float, planar: np.ndarray) -> np.ndarray:
        """Boom-to-obstacle surface distances ``(N, n_obstacles)``, exact within ``horizon``
        beyond each clearance (lower bounds further out); ``planar``: the planar points of
        ``q`` (:func:`.kinematics.planar_points`)."""
        return self._model.obstacle_distances(q, horizon=horizon,
                                              points=to_base_frame(q, planar))

    def crossing(self, q: np.ndarray, planar: np.ndarray) -> np.ndarray:
        """How deep non-adjacent arms cross (m, 0 when they do not), ``(N,)``."""
        return self._model.crossing_depth(q, planar=planar)


@dataclass(frozen=True)
class JogStep:
    """One control period: the next state, and how much of the command it gives and why.

    ``scale`` is the share of the commanded outlet velocity aimed at (0..1; 0 when braking);
    ``reason`` names what set it: ``"outlet speed limit"``, ``"joint velocity limit arm_2_joint"``,
    ``"rod speed cylinder_1"``, ``"pump flow"``, ``"joint limit arm_2_joint"``,
    ``"clearance building 0.80 m"`` (the distance beyond that clearance), ``"self collision"``,
    ``"singularity"``, ``"stale command"``, ``"no command"``, ``"zero command"``; empty when the
    command is given in full.  ``qdd`` is the (constant) acceleration over the period;
    ``braking_time`` (s) is how long braking from ``(q, qd)`` takes on the path the step
    checked (what :meth:`JogController.horizon` appends).
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    scale: float
    reason: str
    braking_time: float

    @property
    def halted(self) -> bool:
        return self.scale == 0.0


@dataclass(frozen=True)
class JogHorizon:
    """What a node streams: the steps and, after them, the braking to rest, as one trajectory
    from the current state (``t[0] = 0``)."""

    trajectory: Trajectory
    steps: list[JogStep] = field(default_factory=list)


@dataclass(frozen=True)
class _Probe:
    """The state's distances, Jacobian and the gradients the IK and the scales need."""

    slack: np.ndarray             # (n_obstacles,) distance beyond each clearance, m
    slack_gradient: np.ndarray    # (n_obstacles, n_joints) m/rad
    objective_gradient: np.ndarray  # (n_arms,) of the null-space objective
    batch: np.ndarray             # (1 + n_joints, n_joints): q, then q + h e_i
    planes: np.ndarray            # (1 + n_joints, 2, n_arms) d(R, z)/d(arm joints) there
    radius: float                 # outlet distance from the slewing axis, m


@dataclass(frozen=True)
class _Solution:
    """The differential IK's joint velocity at full scale and what the scales need of it."""

    desired: np.ndarray           # (n_joints,) rad/s
    cap: float                    # share left by the outlet speed limit
    speed: float                  # outlet speed asked for, after the cap, m/s
    sigma: float                  # smallest singular value of the weighted plane Jacobian
    sigma_gradient: np.ndarray    # (n_joints,) its forward-difference gradient
    tracking_error: float         # |J_p x - v| / |v| of the in-plane task (0: followed exactly)
    locked: str                   # the first joint locked at its limit, or ""


@dataclass(frozen=True)
class _BrakingPlan:
    """A candidate next state and the braking path from it (straight in joint space)."""

    state: tuple[np.ndarray, np.ndarray]   # (q, qd) after the period
    braking_time: float                    # s to rest from there, all joints together
    stop: np.ndarray                       # where braking from there ends
    samples: np.ndarray                    # (K, n) q -> next q -> stop
    length: float                          # boom-motion length of the path, m
    margin: float                          # slack its samples must keep, m


class JogController:
    """Turns jog commands into joint motion for one boom in one scene (module docstring)."""

    def __init__(self, config: PlannerConfig, collision: CollisionModel,
                 settings: JogSettings = JogSettings()) -> None:
        self.config = config
        self.settings = settings
        self.boom = config.boom
        self.hydraulics = config.hydraulics
        self.view = ClearanceView(collision)
        n = self.boom.n_joints
        self._names = tuple(self.boom.joint_names)
        self._levers = joint_levers(self.boom)
        self._eq8 = 1.0 / np.arange(1, n + 1)
        self._speed_caps = np.array(config.trajectory.max_velocity, dtype=float)
        self._accel_caps = np.array(config.trajectory.max_acceleration, dtype=float)
        self._low = np.asarray(self.boom.joint_min, dtype=float)
        self._high = np.asarray(self.boom.joint_max, dtype=float)
        self._middle = (self._low + self._high) / 2.0
        self._half_range = (self._high - self._low) / 2.0
        self._limit_zone = math.radians(settings.limit_slowdown_deg)
        self._tilt_weight = config.weights.tilt
        self._obstacle_weight = config.weights.obstacle
        self._influence = config.collision.influence_distance
        self._probe_offsets = np.vstack((np.zeros(n), GRADIENT_STEP * np.eye(n)))
        # The hydraulics' joint speed and acceleration limits are a cylinder's rod speed and
        # rod acceleration over its lever arm dL/dtheta (HydraulicsModel docstrings): those rod
        # values, taken once here, turn one lever-arm evaluation per step into both limits.
        lever = np.abs(self.hydraulics.length_derivative(self._middle[1:]))
        self._rod_speed = self.hydraulics.joint_velocity_limits(self._middle)[1:] * lever
        self._rod_accel = self.hydraulics.joint_acceleration_limits(self._middle)[1:] * lever
        self._speed_caps[0] = min(self._speed_caps[0], self.hydraulics.slew_max_rate)
        self._accel_caps[0] = min(self._accel_caps[0],
                                  self.hydraulics.joint_acceleration_limits(self._middle)[0])

    # ---- public API --------------------------------------------------------------------------
    def step(self, q: np.ndarray, qd: np.ndarray, command: JogCommand | None, dt: float,
             now: float | None = None) -> JogStep:
        """The state one period ``dt`` (s) after ``(q, qd)`` under ``command``.

        ``now`` (s, the clock of the commands' stamps) lets the controller find a stale command;
        ``None`` for ``command`` means none has come.  ``ValueError`` on a malformed state.
        """
        q, qd, dt = self._checked(q, qd, dt)
        speed_limits, accel_limits, lever = self._limits(q)
        idle = self._idle_reason(command, now)
        if idle:
            return self._braking(q, qd, dt, accel_limits, idle)
        probe = self._probe(q)
        solution = self._solve(q, command, speed_limits, probe)
        if solution is None:
            return self._braking(q, qd, dt, accel_limits, "zero command")
        scale, reason = self._scale(q, solution, dt, accel_limits, lever, probe)
        scale, reason, plan = self._checked_scale(q, qd, solution.desired, scale, reason, dt,
                                                  accel_limits, probe)
        q1, qd1 = self._clamped(q, *plan.state)
        if solution.cap < 1.0 and scale == 1.0:
            reason = "outlet speed limit"
        return JogStep(q1, qd1, (qd1 - qd) / dt, scale * solution.cap, reason,
                       plan.braking_time)

    def horizon(self, q: np.ndarray, qd: np.ndarray, command: JogCommand | None, dt: float,
                n: int, now: float | None = None) -> JogHorizon:
        """``n`` steps of ``command`` followed by the braking to rest from the last one, on
        the path that step checked, sampled every ``trajectory.sample_period``."""
        if n < 1:
            raise ValueError(f"horizon needs at least one step, got {n}")
        q, qd, dt = self._checked(q, qd, dt)
        steps = []
        state = (q, qd)
        for _ in range(n):
            steps.append(self.step(*state, command, dt, now))
            state = (steps[-1].q, steps[-1].qd)
        tail = self._braking_samples(*state, steps[-1].braking_time,
                                     self.config.trajectory.sample_period)
        qs = np.vstack([q] + [s.q for s in steps] + [tail.q[1:]])
        qds = np.vstack([qd] + [s.qd for s in steps] + [tail.qd[1:]])
        accels = [s.qdd for s in steps] + [tail.qdd[0]] + list(tail.qdd[1:])
        t = np.concatenate((dt * np.arange(n + 1), n * dt + tail.t[1:]))
        return JogHorizon(Trajectory(t=t, q=qs, qd=qds, qdd=np.vstack(accels)), steps)

    def stopping(self, q: np.ndarray, qd: np.ndarray,
                 period: float | None = None) -> Trajectory:
        """Braking from ``(q, qd)`` to rest, all joints together at the acceleration limits.

        Uniform deceleration keeps the direction of the joint velocity: the path is the straight
        segment ``q -> q + qd T / 2``, ``T = max_i |qd_i| / a_i`` with ``a`` the limits at both
        ends (the valve-ramp limit varies with the lever arms), sampled every ``period``
        (``trajectory.sample_period``), its end included.
        """
        q, qd, _ = self._checked(q, qd, 1.0)
        period = self.config.trajectory.sample_period if period is None else period
        accel = self._limits(q)[1]
        if qd.any():        # the valve-ramp limit varies with the lever arms: both ends count
            accel = np.minimum(accel, self._limits(q + qd * self._braking_time(qd, accel) / 2)[1])
        return self._braking_samples(q, qd, self._braking_time(qd, accel), period)

    @staticmethod
    def _braking_samples(q: np.ndarray, qd: np.ndarray, duration: float,
                         period: float) -> Trajectory:
        """Uniform deceleration from ``(q, qd)`` to rest in ``duration``, every ``period``."""
        if duration == 0.0:
            zero = np.zeros((1, q.size))
            return Trajectory(t=np.zeros(1), q=q[None].copy(), qd=zero, qdd=zero.copy())
        t = np.linspace(0.0, duration, max(1, math.ceil(duration / period - 1e-9)) + 1)
        s = t - t * t / (2.0 * duration)
        qdd = np.repeat(-qd[None] / duration, t.size, axis=0)
        qdd[-1] = 0.0
        return Trajectory(t=t, q=q + s[:, None] * qd, qd=(1.0 - t / duration)[:, None] * qd,
                          qdd=qdd)

    # ---- the steps of the module docstring -------------------------------------------------
    def _solve(self, q: np.ndarray, command: JogCommand, speed_limits: np.ndarray,
               probe: _Probe) -> _Solution | None:
        """Steps 1-3 of the module docstring (None for a command that asks for no motion).

        The singular value that slows the motion is that of ``J_p`` with each joint's column
        divided by the square root of its joint-limit weight factor: a joint at its limit drops
        out, and the value says whether the others can still move the outlet every way.  Each
        pass locks the joints the previous solution drove into their limits and solves again.
        """
        radius = probe.radius
        rates = cylindrical_rates(command, q[0], radius)
        speed = outlet_speed(rates, radius)
        if speed == 0.0:
            return None
        cap = min(1.0, self.settings.max_outlet_speed / speed)
        rates = rates * cap
        plane = probe.planes[0] * speed_limits[1:]
        inverse = 1.0 / self._eq8[1:]
        x, _, pressure = self._least_norm(plane, inverse, rates[:2],
                                          self._sigmas(probe.planes[:1])[0])
        room_up = self._high[1:] - probe.batch[:, 1:]           # (batch, arms) to each limit
        room_down = probe.batch[:, 1:] - self._low[1:]
        locked = np.zeros(x.shape, dtype=bool)
        for attempt in range(2 * x.size):
            # Active set: lock a free joint the solution drives into its limit; free a locked
            # one that the solution, were it free, would move away from its limit.
            into = np.where(x > 0.0, room_up[0], room_down[0]) < LOCK_DISTANCE
            away = np.where(pressure > 0.0, room_up[0], room_down[0]) >= LOCK_DISTANCE
            newly, release = ~locked & (x != 0.0) & into, locked & (pressure != 0.0) & away
            if attempt and not (newly.any() or release.any()):
                break
            locked = (locked | newly) & ~release
            toward = np.where(np.where(locked, pressure, x) > 0.0, room_up, room_down)
            shares = np.where(toward < self._limit_zone,
                              (np.maximum(toward, LOCK_DISTANCE) / self._limit_zone) ** 2, 1.0)
            shares[:, locked] = 0.0
            sigmas = self._sigmas(probe.planes * np.sqrt(shares)[:, None, :])
            inverse = shares[0] / self._eq8[1:]
            x, projector, pressure = self._least_norm(plane, inverse, rates[:2], sigmas[0])
        task = np.linalg.norm(rates[:2])
        error = float(np.linalg.norm(plane @ x - rates[:2]) / task) if task > 0.0 else 0.0
        locked_name = self._names[1 + int(np.argmax(locked))] if locked.any() else ""
        fraction = speed * cap / self.settings.max_outlet_speed
        limit = self.settings.nullspace_gain * fraction
        if limit > 0.0 and probe.objective_gradient.any():
            # Steepest descent (per second) in the weighted, normalised speeds, saturated.
            pull = -probe.objective_gradient * speed_limits[1:] * inverse * fraction
            pull *= min(1.0, limit / max(np.abs(pull).max(), 1e-300))
            x = x + projector @ pull
        desired = np.concatenate(([rates[2]], x * speed_limits[1:]))
        return _Solution(desired, cap, speed * cap, float(sigmas[0]),
                         (sigmas[1:] - sigmas[0]) / GRADIENT_STEP, error, locked_name)

    def _least_norm(self, plane: np.ndarray, inverse: np.ndarray, task: np.ndarray,
                    sigma: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Weighted damped least squares for ``plane @ x = task``, its null-space projector and
        each joint's pressure ``plane^T lambda`` (the sign it would move with, were it free);
        ``inverse``: the inverse joint weights (0 locks a joint)."""
        jw = plane * inverse
        gram = jw @ plane.T
        closeness = max(0.0, 1.0 - (sigma / self.settings.singular_value_stop) ** 2)
        damping = self.settings.damping ** 2 * closeness + 1e-12     # solvable when singular
        solve = np.linalg.solve(gram + damping * np.eye(2), np.column_stack((task, plane)))
        x = jw.T @ solve[:, 0]
        projector = np.eye(plane.shape[1]) - jw.T @ solve[:, 1:]
        return x, projector, plane.T @ solve[:, 0]

    def _scale(self, q: np.ndarray, solution: _Solution, dt: float, accel_limits: np.ndarray,
               lever: np.ndarray, probe: _Probe) -> tuple[float, str]:
        """The smallest of the step-4 scales (1 when none binds) and its reason."""
        desired, speed = solution.desired, solution.speed
        candidates: list[tuple[float, str]] = []
        magnitude = np.abs(desired)
        moving = magnitude > 1e-12
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(moving, self._speed_caps / magnitude, np.inf)
        i = int(np.argmin(ratio))
        candidates.append((float(ratio[i]), f"joint velocity limit {self._names[i]}"))
        candidates.extend(self._hydraulic_scales(lever, desired))
        # Braking before the joint limits: s^2 |u| tau / 2 + s |u| dt <= distance.
        tau = float(np.max(magnitude / accel_limits))
        room = np.maximum(np.where(desired > 0.0, self._high - q, q - self._low), 0.0)
        a, b = magnitude * tau / 2.0, magnitude * dt
        with np.errstate(divide="ignore", invalid="ignore"):
            limit = np.where(moving, 2.0 * room / (b + np.sqrt(b * b + 4.0 * a * room)), np.inf)
        i = int(np.argmin(limit))
        candidates.append((float(limit[i]), f"joint limit {self._names[i]}"))
        if probe.slack.size:
            approach = -(probe.slack_gradient @ desired)               # m/s at full scale
            margin, reach = self.settings.stop_margin, self.settings.slowdown_distance
            ramp = np.clip((probe.slack - margin) / (reach - margin),
                           self.settings.creep_fraction, 1.0)
            with np.errstate(divide="ignore", invalid="ignore"):
                share = np.where(approach > 1e-9, ramp * speed / approach, np.inf)
            k = int(np.argmin(share))
            candidates.append((float(share[k]),
                               f"clearance {self.view.names[k]} {probe.slack[k]:.2f} m"))
        lowering = float(solution.sigma_gradient @ desired) < 0.0
        slow, stop = self.settings.singular_value_slowdown, self.settings.singular_value_stop
        if lowering and solution.sigma < slow:
            candidates.append((max(0.0, (solution.sigma - stop) / (slow - stop)),
                               "singularity"))
        if solution.tracking_error > TRACKING_TOLERANCE:
            why = f"joint limit {solution.locked}" if solution.locked else "singularity"
            candidates.append((max(0.0, 1.0 - solution.tracking_error), why))
        scale, reason = min(candidates, key=lambda c: c[0])
        return (1.0, "") if scale >= 1.0 else (max(scale, 0.0), reason)

    def _hydraulic_scales(self, lever: np.ndarray,
                          desired: np.ndarray) -> list[tuple[float, str]]:
        """Scales of each cylinder's rod speed and of the pump flow all cylinders share
        (``lever``: dL/dtheta of every cylinder)."""
        hydraulics = self.hydraulics
        rod = lever * desired[1:]
        limit = np.where(rod > 0.0, hydraulics.max_extend_speed, hydraulics.max_retract_speed)
        speed = np.abs(rod)
        out = []
        if speed.max() > 1e-12:
            with np.errstate(divide="ignore"):
                ratio = np.where(speed > 1e-12, limit / speed, np.inf)
            i = int(np.argmin(ratio))
            out.append((float(ratio[i]), f"rod speed cylinder_{i + 1}"))
            flow = float(np.abs(hydraulics.rod_speed_to_flow(rod)).sum())
            out.append((hydraulics.pump_flow / flow, "pump flow"))
        return out

    def _checked_scale(self, q: np.ndarray, qd: np.ndarray, desired: np.ndarray, scale: float,
                       reason: str, dt: float, accel_limits: np.ndarray, probe: _Probe
                       ) -> tuple[float, str, _BrakingPlan]:
        """The planned scale if its braking path is clear, else the largest clear fallback
        (braking at once when none is), with the reason of the refusal.

        When the planned path needs the collision model (it could reach a clearance), the
        fallbacks go into the same query: a refusal is likely there.
        """
        plans = [self._braking_plan(q, qd, scale * desired, dt, accel_limits)]
        if self._needs_distances(plans[0], probe):
            plans += [self._braking_plan(q, qd, scale * f * desired, dt, accel_limits)
                      for f in FALLBACK_SCALES]
        verdicts = self._verdicts(q, plans, probe)
        if verdicts[0] == "":
            return scale, reason, plans[0]
        if len(plans) == 1:
            plans += [self._braking_plan(q, qd, scale * f * desired, dt, accel_limits)
                      for f in FALLBACK_SCALES]
            verdicts = verdicts + self._verdicts(q, plans[1:], probe)
        for f, plan, why in zip(FALLBACK_SCALES, plans[1:], verdicts[1:]):
            if why == "":
                return scale * f, verdicts[0], plan
        return 0.0, verdicts[0], plans[-1]

    def _braking_plan(self, q: np.ndarray, qd: np.ndarray, target: np.ndarray, dt: float,
                      accel_limits: np.ndarray) -> _BrakingPlan:
        """The next state moving towards ``target`` and the braking path from it, sampled."""
        q1, qd1 = self._accelerate(q, qd, target, dt, accel_limits)
        braking_time = self._braking_time(qd1, accel_limits)
        q_stop = q1 + qd1 * braking_time / 2.0
        legs = (float(np.abs(q1 - q) @ self._levers), float(np.abs(q_stop - q1) @ self._levers))
        length = legs[0] + legs[1]
        count = min(self.settings.max_check_samples,
                    max(2, math.ceil(length / (2.0 * self.settings.stop_margin)) + 1))
        if length == 0.0:
            return _BrakingPlan((q1, qd1), braking_time, q_stop, q[None].copy(), 0.0,
                                self.settings.stop_margin)
        s = np.linspace(0.0, length, count)[:, None]
        first = q + np.divide(s, legs[0], out=np.zeros_like(s), where=legs[0] > 0.0) * (q1 - q)
        second = q1 + np.divide(s - legs[0], legs[1], out=np.zeros_like(s),
                                where=legs[1] > 0.0) * (q_stop - q1)
        samples = np.where(s <= legs[0], first, second)
        margin = max(self.settings.stop_margin, length / (count - 1) / 2.0)
        return _BrakingPlan((q1, qd1), braking_time, q_stop, samples, length, margin)

    def _needs_distances(self, plan: _BrakingPlan, probe: _Probe) -> bool:
        """Whether the braking path could come within the margin of a clearance: no arm point
        moves further than the path's boom-motion length (:func:`.trajectory.joint_levers`),
        so a path shorter than every slack less the margin keeps them all."""
        return bool(probe.slack.size) and bool((probe.slack - plan.length < plan.margin).any())

    def _verdicts(self, q: np.ndarray, plans: list[_BrakingPlan], probe: _Probe) -> list[str]:
        """Why each plan's braking path is not clear ("" where it is): joint limits at its
        ends (the path is straight in joint space), arm crossings at its samples, and, for the
        plans that could reach a clearance, the obstacle distances there; one batch."""
        batch = np.vstack([plan.samples for plan in plans])
        owner = np.repeat(np.arange(len(plans)), [len(plan.samples) for plan in plans])
        planar = planar_points(self.boom, batch)
        crossing = self.view.crossing(batch, planar)
        crossing_now = crossing[0]                  # every path starts at q
        near = [c for c, plan in enumerate(plans) if self._needs_distances(plan, probe)]
        slack = None
        if near:
            rows = np.isin(owner, near)
            slack = np.full((len(batch), probe.slack.size), np.inf)
            slack[rows] = self.view.distances(batch[rows], max(plans[c].margin for c in near),
                                              planar[rows]) - self.view.clearances
        verdicts = []
        for c, plan in enumerate(plans):
            rows = owner == c
            why = self._limit_refusal(q, plan.state[0], plan.stop)
            if not why and slack is not None:
                required = np.minimum(plan.margin, probe.slack) - 1e-9
                short = (slack[rows] < required).any(axis=0)
                if short.any():
                    k = int(np.argmin(np.where(short, probe.slack, np.inf)))
                    why = f"clearance {self.view.names[k]} {probe.slack[k]:.2f} m"
            if not why and (crossing[rows] > crossing_now + 1e-9).any():
                why = "self collision"
            verdicts.append(why)
        return verdicts

    def _limit_refusal(self, q: np.ndarray, q1: np.ndarray, q_stop: np.ndarray) -> str:
        """The joint a straight path ``q -> q1 -> q_stop`` takes past its limit (further than
        it already is), or ""."""
        low = np.minimum(self._low, q) - LIMIT_ROUNDING
        high = np.maximum(self._high, q) + LIMIT_ROUNDING
        ends = np.vstack((q1, q_stop))
        outside = ((ends < low) | (ends > high)).any(axis=0)
        return f"joint limit {self._names[int(np.argmax(outside))]}" if outside.any() else ""

    # ---- helpers ------------------------------------------------------------------------------
    def _probe(self, q: np.ndarray) -> _Probe:
        """Distances at ``q`` and, by forward differences over every joint, their gradients and
        the null-space objective's; the boom-plane Jacobians there (one batch)."""
        batch = q + self._probe_offsets
        planar = planar_points(self.boom, batch)
        tip, jac = outlet_and_jacobian(self.boom, batch)
        plane = self._plane_jacobians(batch, jac)
        h = GRADIENT_STEP
        objective = self._tilt_weight * centre_of_gravity_radius(self.boom, batch, planar)
        slack = np.zeros(0)
        slack_gradient = np.zeros((0, q.size))
        if self.view.clearances.size:
            horizon = max(self._influence, self.settings.slowdown_distance)
            distances = self.view.distances(batch, horizon, planar)
            objective = objective + self._obstacle_weight * obstacle_cost(
                distances, self.view.clearances, self._influence)
            slack = distances[0] - self.view.clearances
            slack_gradient = (distances[1:] - distances[0]).T / h
        limits = 2.0 * self.settings.joint_limit_weight * (q - self._middle) \
            / self._half_range ** 2 / (q.size - 1)
        gradient = (objective[2:] - objective[0]) / h + limits[1:]
        return _Probe(slack, slack_gradient, gradient, batch, plane, math.hypot(*tip[0, :2]))

    @staticmethod
    def _sigmas(plane: np.ndarray) -> np.ndarray:
        """Smallest singular value of each ``(2, n)`` matrix of ``plane (B, 2, n)``, closed form
        from its 2 x 2 Gram matrix."""
        gram = plane @ plane.transpose(0, 2, 1)
        half_trace = (gram[:, 0, 0] + gram[:, 1, 1]) / 2.0
        det = gram[:, 0, 0] * gram[:, 1, 1] - gram[:, 0, 1] ** 2
        root = np.sqrt(np.maximum(half_trace ** 2 - det, 0.0))
        return np.sqrt(np.maximum(half_trace - root, 0.0))

    @staticmethod
    def _plane_jacobians(q: np.ndarray, jac: np.ndarray) -> np.ndarray:
        """d(R, z)/d(arm joints), ``(B, 2, n_arms)``, from the outlet Jacobians at ``q (B, n)``:
        the radial row is the Jacobian's horizontal rows turned back by the slew."""
        c, s = np.cos(q[:, :1]), np.sin(q[:, :1])
        return np.stack((c * jac[:, 0, 1:] + s * jac[:, 1, 1:], jac[:, 2, 1:]), axis=1)

    def _limits(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-joint speed and acceleration limits at ``q`` (the caps and the hydraulics'), and
        the cylinders' lever arms dL/dtheta there, from one linkage evaluation."""
        lever = self.hydraulics.length_derivative(q[1:])
        speed = self._speed_caps.copy()
        accel = self._accel_caps.copy()
        speed[1:] = np.minimum(speed[1:], self._rod_speed / np.abs(lever))
        accel[1:] = np.minimum(accel[1:], self._rod_accel / np.abs(lever))
        return speed, accel, lever

    def _braking_time(self, qd: np.ndarray, accel_limits: np.ndarray) -> float:
        """Time to rest braking all joints together at ``accel_limits``."""
        return float(np.max(np.abs(qd) / accel_limits))

    @staticmethod
    def _accelerate(q: np.ndarray, qd: np.ndarray, target: np.ndarray, dt: float,
                    accel_limits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The state after ``dt`` moving ``qd`` towards ``target`` by the largest common share
        the acceleration limits allow (constant acceleration over the period)."""
        change = target - qd
        with np.errstate(divide="ignore", invalid="ignore"):
            share = np.where(np.abs(change) > 0.0, accel_limits * dt / np.abs(change), np.inf)
        qd1 = qd + min(1.0, float(share.min())) * change
        return q + (qd + qd1) * dt / 2.0, qd1

    def _clamped(self, q: np.ndarray, q1: np.ndarray,
                 qd1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``q1`` kept within the joint limits (or no further out than ``q``), a clamped joint
        at rest: the braking bound stops a joint at its limit up to rounding, this removes it."""
        low, high = np.minimum(self._low, q), np.maximum(self._high, q)
        clamped = (q1 < low) | (q1 > high)
        if not clamped.any():
            return q1, qd1
        return np.clip(q1, low, high), np.where(clamped, 0.0, qd1)

    def _braking(self, q: np.ndarray, qd: np.ndarray, dt: float, accel_limits: np.ndarray,
                 reason: str) -> JogStep:
        q1, qd1 = self._clamped(q, *self._accelerate(q, qd, np.zeros_like(qd), dt,
                                                     accel_limits))
        return JogStep(q1, qd1, (qd1 - qd) / dt, 0.0, reason,
                       self._braking_time(qd1, accel_limits))

    def _idle_reason(self, command: JogCommand | None, now: float | None) -> str:
        if command is None:
            return "no command"
        if now is not None and command.stamp is not None and \
                now - command.stamp > self.settings.timeout:
            return "stale command"
        return "zero command" if command.is_zero else ""

    def _checked(self, q: np.ndarray, qd: np.ndarray,
                 dt: float) -> tuple[np.ndarray, np.ndarray, float]:
        n = self.boom.n_joints
        arrays = []
        for name, value in (("q", q), ("qd", qd)):
            array = np.asarray(value, dtype=float)
            if array.shape != (n,):
                raise ValueError(f"jog: {name} needs {n} joint values, got shape {array.shape}")
            if not np.isfinite(array).all():
                raise ValueError(f"jog: {name} has a non-finite value")
            arrays.append(array)
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"jog: the period must be a positive number of seconds, got {dt!r}")
        return arrays[0], arrays[1], float(dt)
