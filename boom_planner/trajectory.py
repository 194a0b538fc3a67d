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

"""Joint trajectories: synchronised, limit-respecting timing and a fine collision check.

A motion runs through waypoints ``q_0 (start), [via points], q_k (goal)``.  Each segment is a
straight line in joint space, ``q(s) = q_a + s (q_b - q_a)``, timed by one trapezoidal profile
of the path parameter ``s``, so all joints start and arrive together and every joint's velocity is
continuous (zero at both ends).  The peak rate ``ds/dt`` is the largest that keeps every joint
under its velocity limit and, when a hydraulics model is given, every cylinder under its rod-speed
limit and all cylinders together under the pump's flow (:meth:`HydraulicsModel.max_path_rate`);
the acceleration of ``s`` keeps every joint under its acceleration limit (the hydraulics model's
valve-ramp limit, :meth:`HydraulicsModel.joint_acceleration_limits`), both asked of all
segments in one batch (:meth:`HydraulicsModel.segment_limits`).  The ``trajectory.max_*``
parameters are operator caps on top: the hydraulics decide how fast the boom can go, the caps
how fast it may.

The collision check samples each segment so finely that no point of the boom moves more than
``check_step`` between two samples: a joint's change moves the boom's points by at most the change
times the distance from that joint to the outlet end of the chain (the reach for the slew).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .config import BoomGeometry, TrajectorySettings

#: Samples along a segment at which the hydraulic limits are evaluated.
RATE_SAMPLES = 33


class RateLimit(Protocol):
    """What the hydraulics model offers the timing (:class:`HydraulicsModel`)."""

    def segment_limits(self, q_samples: np.ndarray, dq_ds: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
        """Largest admissible ds/dt along each path of a batch ``(S, K, n)`` (``(S,)``), and
        the per-joint acceleration limits (rad/s^2) at its samples ``(S, K, n)``."""


@dataclass(frozen=True)
class Trapezoid:
    """Rest-to-rest profile of ``s`` from 0 to 1 with peak rate ``rate`` and ``accel``."""

    rate: float
    accel: float

    @property
    def ramp(self) -> float:
        return min(self.rate / self.accel, np.sqrt(1.0 / self.accel))

    @property
    def peak(self) -> float:
        return self.accel * self.ramp

    @property
    def duration(self) -> float:
        cruise = max(0.0, 1.0 - self.peak * self.ramp) / self.peak
        return 2.0 * self.ramp + cruise

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``s, ds/dt, d2s/dt2`` at times ``t`` (0 <= t <= duration)."""
        ta, peak, a, total = self.ramp, self.peak, self.accel, self.duration
        t = np.clip(t, 0.0, total)
        rise = t < ta
        fall = t > total - ta
        back = total - t
        s = np.where(rise, 0.5 * a * t * t,
                     np.where(fall, 1.0 - 0.5 * a * back * back, 0.5 * a * ta * ta +
                              peak * (t - ta)))
        ds = np.where(rise, a * t, np.where(fall, a * back, peak))
        dds = np.where(rise, a, np.where(fall, -a, 0.0))
        return s, ds, dds


@dataclass
class Trajectory:
    """Sampled joint trajectory: times ``(K,)``, positions, velocities, accelerations ``(K,
    n)``."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if self.t.size else 0.0


def segment_profiles(waypoints: np.ndarray, settings: TrajectorySettings,
                     rate_limit: RateLimit | None = None) -> list[Trapezoid | None]:
    """The fastest admissible profile of each segment ``waypoints[i] -> waypoints[i + 1]``
    (None for one that does not move); the hydraulic limits of all segments in one batch."""
    change = np.diff(waypoints, axis=0)
    delta = np.abs(change)
    moving = delta > 1e-12
    with np.errstate(divide="ignore"):
        rates = np.where(moving, settings.max_velocity / delta, np.inf).min(axis=1)
        accels = np.where(moving, settings.max_acceleration / delta, np.inf).min(axis=1)
        if rate_limit is not None and len(delta):
            s = np.linspace(0.0, 1.0, RATE_SAMPLES)[None, :, None]
            q_samples = waypoints[:-1, None, :] + s * change[:, None, :]
            path_rates, joint_accel = rate_limit.segment_limits(
                q_samples, np.broadcast_to(change[:, None, :], q_samples.shape))
            rates = np.minimum(rates, path_rates)
            accels = np.minimum(accels, np.where(moving[:, None, :], joint_accel
                                                 / delta[:, None, :], np.inf).min(axis=(1, 2)))
    return [Trapezoid(rate=float(rate), accel=float(accel)) if row.any() else None
            for rate, accel, row in zip(rates, accels, moving)]


def time_parameterise(waypoints: np.ndarray, settings: TrajectorySettings,
                      rate_limit: RateLimit | None = None) -> Trajectory:
    """Sample the motion through ``waypoints (m, n)`` every ``sample_period`` (and at each end).

    Segments run one after the other, each from rest to rest, so the boom pauses an instant at a
    via point: a safe, predictable motion for a 40 t machine.  Every waypoint is a sample, so
    interpolating between samples never leaves the checked straight legs.  A motion that would
    need more than ``max_points`` samples is sampled more coarsely, evenly, to stay within it
    (unless it has that many segments: each keeps at least its end).
    """
    waypoints = np.atleast_2d(np.asarray(waypoints, dtype=float))
    times, qs, qds, qdds = [np.zeros(1)], [waypoints[:1]], [np.zeros_like(waypoints[:1])], \
        [np.zeros_like(waypoints[:1])]
    segments = [(q_a, q_b, profile) for q_a, q_b, profile in zip(
        waypoints[:-1], waypoints[1:], segment_profiles(waypoints, settings, rate_limit))
        if profile is not None]
    total_time = sum(profile.duration for _, _, profile in segments)
    # ceil() adds at most one sample per segment; the start is one more.
    spare = settings.max_points - 1 - len(segments)
    period = settings.sample_period if spare <= 0 else max(settings.sample_period,
                                                           total_time / spare)
    offset = 0.0
    for q_a, q_b, profile in segments:
        total = profile.duration
        count = max(1, int(np.ceil(total / period - 1e-9)))
        t = np.linspace(0.0, total, count + 1)[1:]
        s, ds, dds = profile.sample(t)
        delta = q_b - q_a
        times.append(offset + t)
        qs.append(q_a + s[:, None] * delta)
        qds.append(ds[:, None] * delta)
        qdds.append(dds[:, None] * delta)
        offset += total
    return Trajectory(t=np.concatenate(times), q=np.concatenate(qs), qd=np.concatenate(qds),
                      qdd=np.concatenate(qdds), waypoints=waypoints)


def joint_levers(boom: BoomGeometry) -> np.ndarray:
    """How far (m) a unit change of each joint can move any point of the boom, ``(n,)``.

    The slew moves points up to the full reach from the axis; an arm joint at most the length of
    the arms beyond it.
    """
    beyond = np.cumsum(boom.arm_lengths[::-1])[::-1]
    return np.concatenate(([boom.reach], beyond))


def arm_levers(boom: BoomGeometry) -> np.ndarray:
    """How far (m) a unit change of each joint can move any point of each arm, ``(n_arms, n)``.

    The slew moves arm ``a``'s points up to the length of arms ``1..a`` from the axis (the arm-1
    pivot is on it); arm joint ``k`` (at the end of arm ``k - 1``) moves arm ``a >= k`` by at
    most the length of arms ``k..a`` and arms before it not at all.  The last arm's row is
    :func:`joint_levers`; the others are smaller, so that a bound per arm is tighter.
    """
    reach = np.cumsum(np.asarray(boom.arm_lengths, dtype=float))    # arm a's end, from the pivot
    pivots = np.concatenate(([0.0], reach[:-1]))                       # arm k's pivot, from it
    return np.hstack((reach[:, None], np.tril(reach[:, None] - pivots[None, :])))


def check_samples(boom: BoomGeometry, q_a: np.ndarray, q_b: np.ndarray,
                  check_step: float) -> np.ndarray:
    """Configurations along ``q_a -> q_b`` no more than ``check_step`` of boom motion apart."""
    travel = float(np.abs(q_b - q_a) @ joint_levers(boom))
    count = max(2, int(np.ceil(travel / check_step)) + 1)
    return q_a + unit_fractions(count)[:, None] * (q_b - q_a)


def unit_fractions(count: int) -> np.ndarray:
    """``np.linspace(0, 1, count)`` (``count >= 2``), bit for bit, without its Python
    overhead (~3 us of ~5 us; the path checks ask for it ~100 times a plan)."""
    fractions = np.arange(count) * (1.0 / (count - 1))
    fractions[-1] = 1.0
    return fractions
