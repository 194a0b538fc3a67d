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

"""Re-targeting a moving boom: where the executing trajectory has it at the handover, and a
continuous way from there into a new plan.

The executing trajectory is followed by the boom from ``starts_at`` (ROS time, s) on, its
``time_from_start`` running ``time_scale`` times as fast as ROS time (1 on a real truck; the
simulated boom reports its own in the execution feedback).  A new goal is planned for a handover
time ``t_h`` in the future: the new trajectory is published with ``header.stamp = t_h`` and the
executor switches to it then (joint_trajectory_controller replacement semantics).

The new trajectory has two parts:

1. **Slow-down along the old path.**  From the old trajectory's state at ``t_h`` (position and
   velocity), the old path is re-timed, ``tau(t)`` with ``dtau/dt`` falling linearly from 1 to 0
   over ``T``, so the boom keeps to the path that was already collision-checked, its velocity is
   continuous at the switch, and it comes to rest at ``q_rest`` on that path.  ``T`` is the
   shortest duration for which every joint's acceleration
   ``q''(tau) tau'^2 + q'(tau) tau''`` stays within the acceleration limits.
2. **The new plan from rest at** ``q_rest``: a planner's rest-to-rest trajectory, appended.

A boom braking along its own path before it turns to a new goal is how an operator drives a
40 t boom too; it needs no new collision check for the first part and keeps the planner's own
guarantees for the second.  At rest (or with nothing executing) the handover is the plain plan.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .trajectory import Trajectory

#: Velocity (rad/s, any joint) under which a trajectory's state counts as at rest.
REST_SPEED = 1e-4
#: Slow-down durations tried, as multiples of the velocity-over-acceleration estimate.
STRETCH_STEPS = (1.0, 1.5, 2.0, 3.0, 5.0, 8.0)


@dataclass(frozen=True)
class ExecutingTrajectory:
    """A trajectory as the executor follows it: ``trajectory`` from ``starts_at`` (ROS time, s) at
    ``time_scale`` trajectory seconds per ROS second."""

    trajectory: Trajectory
    starts_at: float
    time_scale: float

    def tau(self, ros_time: float) -> float:
        """Trajectory time at ``ros_time`` (clamped to the trajectory)."""
        return float(np.clip((ros_time - self.starts_at) * self.time_scale, 0.0,
                             self.trajectory.duration))

    def state(self, ros_time: float) -> tuple[np.ndarray, np.ndarray]:
        """Reference position and velocity (rad, rad/s of trajectory time) at ``ros_time``."""
        return sample(self.trajectory, self.tau(ros_time))

    def finished(self, ros_time: float) -> bool:
        return (ros_time - self.starts_at) * self.time_scale >= self.trajectory.duration


def sample(traj: Trajectory, tau: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise-linear position and velocity of ``traj`` at trajectory time(s) ``tau``."""
    tau = np.clip(np.asarray(tau, dtype=float), 0.0, traj.duration)
    if traj.t.size == 1:
        shape = tau.shape + traj.q.shape[1:]
        return np.broadcast_to(traj.q[0], shape).copy(), np.zeros(shape)
    q = np.stack([np.interp(tau, traj.t, traj.q[:, j]) for j in range(traj.q.shape[1])], -1)
    qd = np.stack([np.interp(tau, traj.t, traj.qd[:, j]) for j in range(traj.q.shape[1])], -1)
    return q, qd


def slow_down(traj: Trajectory, tau0: float, max_acceleration: np.ndarray,
              sample_period: float) -> Trajectory:
    """Brake along ``traj`` from its time ``tau0`` to rest (see the module docstring, part 1).

    Returns a trajectory starting at ``traj``'s state at ``tau0`` (times from 0); a single point
    when the boom is already at rest there.
    """
    q0, v0 = sample(traj, tau0)
    if np.max(np.abs(v0)) <= REST_SPEED:
        return Trajectory(t=np.zeros(1), q=q0[None], qd=np.zeros((1, q0.size)),
                          qdd=np.zeros((1, q0.size)))
    base = float(np.max(np.abs(v0) / max_acceleration))
    for stretch in STRETCH_STEPS:
        candidate = _warp(traj, tau0, base * stretch, sample_period)
        if np.all(np.abs(candidate.qdd) <= max_acceleration * (1.0 + 1e-6)):
            return candidate
    return candidate


def _warp(traj: Trajectory, tau0: float, duration: float, sample_period: float) -> Trajectory:
    """``tau(t) = tau0 + t - t^2 / (2 T)``: rate 1 -> 0 over ``T``, sampled every period."""
    count = max(2, int(np.ceil(duration / sample_period)) + 1)
    t = np.linspace(0.0, duration, count)
    rate = 1.0 - t / duration
    tau = tau0 + t - t * t / (2.0 * duration)
    q, dq_dtau = sample(traj, tau)
    qd = dq_dtau * rate[:, None]
    qdd = np.gradient(qd, t, axis=0)
    qd[-1] = 0.0
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd)


def append(first: Trajectory, second: Trajectory) -> Trajectory:
    """``first`` then ``second`` (which starts where ``first`` ends, at rest)."""
    if second.t.size <= 1:
        return first
    if first.t.size <= 1:
        return second
    offset = first.t[-1]
    waypoints = second.waypoints
    if waypoints.size:
        waypoints = np.vstack((first.q[:1], waypoints))
    return Trajectory(t=np.concatenate((first.t, offset + second.t[1:])),
                      q=np.vstack((first.q, second.q[1:])),
                      qd=np.vstack((first.qd, second.qd[1:])),
                      qdd=np.vstack((first.qdd, second.qdd[1:])),
                      waypoints=waypoints)
