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

"""Which joint state to plan from, or why there is none: freshness, stamps, limits, sources.

The angle sensors' messages are checked one by one (names, arrays, finite values: see
:func:`boom_planner.ros.messages.joint_vector`); this monitor decides whether the latest usable
reading may be planned from:

- **Freshness.**  The reading's arrival (monotonic clock) is at most ``max_age`` old, and so is its
  header stamp against the receiver's ROS clock, allowing ``clock_tolerance`` for the offset
  between the two machines' clocks; a stamp further in the future than that tolerance is refused
  too (a sensor with a wrong clock).  An unset stamp (0) is judged by its arrival alone.
- **Limits.**  A reading outside a joint's limits by at most ``limit_tolerance`` (sensor
  resolution and calibration) is planned from clipped to the limit; further out it is refused.
- **One source.**  Several publishers of the same joints are told apart by their DDS publication
  sequence numbers (each writer counts its own from 1; a reading joins the stream whose last
  number is the largest below its own, within :data:`SEQUENCE_GAP`).  When two streams that are
  both fresh disagree by more than ``source_tolerance`` (beyond what the joints' velocity limits
  allow between their readings), nothing is planned until one of them goes quiet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: Largest jump of a stream's sequence numbers still taken as the same writer (lost samples).
SEQUENCE_GAP = 200


@dataclass(frozen=True)
class MonitorSettings:
    """Tolerances of :class:`JointStateMonitor` (s, s, rad, rad)."""

    max_age: float = 0.5
    clock_tolerance: float = 0.5
    limit_tolerance: float = math.radians(0.05)
    source_tolerance: float = math.radians(1.0)


@dataclass
class _Stream:
    sequence: int
    q: np.ndarray
    received: float


@dataclass
class JointStateMonitor:
    """The latest joint readings and the verdict on them (see the module docstring)."""

    names: tuple[str, ...]
    joint_min: np.ndarray
    joint_max: np.ndarray
    max_velocity: np.ndarray
    settings: MonitorSettings = field(default_factory=MonitorSettings)
    _latest: tuple[float, float, np.ndarray | None, str] | None = None
    _streams: list[_Stream] = field(default_factory=list)

    def add(self, q: np.ndarray | None, error: str, received: float, stamp: float,
            ros_now: float, sequence: int | None = None) -> None:
        """One reading: ``q`` (or None and the reason it is unusable), its arrival (monotonic),
        header stamp and the ROS time at arrival (s), and its publication sequence number."""
        if q is not None and error == "":
            error = self._stamp_error(stamp, ros_now)
        if q is not None and sequence is not None:
            self._track(int(sequence), q, received)
        self._latest = (received, stamp, q, error)

    def _stamp_error(self, stamp: float, ros_now: float) -> str:
        if stamp == 0.0:
            return ""
        skew = stamp - ros_now
        tol = self.settings.clock_tolerance
        if skew > tol:
            return (f"joint state stamped {skew:.2f} s in the future (clock tolerance "
                    f"{tol:g} s): check the sensor's clock")
        if -skew > self.settings.max_age + tol:
            return (f"joint state stamped {-skew:.2f} s ago (max_state_age "
                    f"{self.settings.max_age:g} s + clock tolerance {tol:g} s)")
        return ""

    def _track(self, sequence: int, q: np.ndarray, received: float) -> None:
        horizon = received - 2.0 * self.settings.max_age
        self._streams = [s for s in self._streams if s.received >= horizon]
        below = [s for s in self._streams if s.sequence < sequence <= s.sequence + SEQUENCE_GAP]
        if below:
            stream = max(below, key=lambda s: s.sequence)
            stream.sequence, stream.q, stream.received = sequence, q, received
        else:
            self._streams.append(_Stream(sequence, q, received))

    def disagreement(self, now: float) -> str:
        """Why the fresh sources disagree, or '' (see the module docstring)."""
        fresh = [s for s in self._streams if now - s.received <= self.settings.max_age]
        worst, where = 0.0, 0
        for i, a in enumerate(fresh):
            for b in fresh[i + 1:]:
                allowed = self.max_velocity * abs(a.received - b.received)
                excess = np.abs(a.q - b.q) - allowed
                j = int(np.argmax(excess))
                if excess[j] > worst:
                    worst, where = float(excess[j]), j
        if worst <= self.settings.source_tolerance:
            return ""
        return (f"{len(fresh)} sources of joint states disagree by {math.degrees(worst):.2f} deg "
                f"at {self.names[where]} (source tolerance "
                f"{math.degrees(self.settings.source_tolerance):g} deg)")

    def current(self, now: float) -> np.ndarray | str:
        """The configuration to plan from at ``now`` (monotonic), or why there is none."""
        if self._latest is None:
            return "no joint states received"
        received, _stamp, q, error = self._latest
        age = now - received
        if age > self.settings.max_age:
            return (f"joint states are stale: last one {age:.2f} s old "
                    f"(max_state_age {self.settings.max_age:.2f} s)")
        if q is None or error:
            return f"joint states unusable: {error}"
        conflict = self.disagreement(now)
        if conflict:
            return conflict
        tol = self.settings.limit_tolerance
        below, above = q < self.joint_min - tol, q > self.joint_max + tol
        if below.any() or above.any():
            j = int(np.argmax(below | above))
            return (f"joint states outside the limits: {self.names[j]} at "
                    f"{math.degrees(q[j]):.3f} deg, limits [{math.degrees(self.joint_min[j]):g}, "
                    f"{math.degrees(self.joint_max[j]):g}] deg (sensor tolerance "
                    f"{math.degrees(tol):g} deg)")
        return np.clip(q, self.joint_min, self.joint_max)
