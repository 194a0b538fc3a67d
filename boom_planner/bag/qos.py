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

"""QoS conversions between rclpy, rosbags (``metadata.yaml``) and the recorder/player policies.

rclpy and rosbags number the QoS enums the same way (both mirror ``rmw/types.h``), so the
conversions go through the integer values.  Infinite durations are ``2**63 - 1`` ns in rclpy and
``{sec: 9223372036, nsec: 854775807}`` in a Jazzy ``metadata.yaml``.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

#: Keep-last depth of the recorder's subscriptions: a burst buffer, not a publisher property.
#: A keep_last reader drops its oldest sample when full, even on a reliable topic (measured:
#: ~5k small msg/s sustained on 2 busy cores; bursts up to this depth are kept).
RECORD_DEPTH = 1000


def _qos_time(duration: Duration) -> QosTime:
    sec, nsec = divmod(duration.nanoseconds, 1_000_000_000)
    return QosTime(sec, nsec)


def to_bag_qos(profile: QoSProfile) -> Qos:
    """An rclpy profile (e.g. a discovered publisher's) as rosbags writes it to metadata.yaml."""
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def subscription_qos(offered: Iterable[QoSProfile]) -> QoSProfile:
    """The recorder's subscription QoS for a topic, adapted to the publishers seen on it.

    No single profile hears everything: a reliable subscription does not match a best-effort
    publisher, and a transient_local subscription does not match a volatile one.  So, like
    ``ros2 bag record``: reliable only if every publisher is reliable (else best effort, which
    matches both), transient_local only if every publisher is (that is what delivers the latched
    message sent before we joined; else volatile, which matches both).
    """
    offered = list(offered)
    reliable = bool(offered) and all(p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered
    )
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=RECORD_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def compatible(subscription: QoSProfile, publisher: QoSProfile) -> bool:
    """Whether a publisher's offered QoS matches our subscription (reliability and durability)."""
    if (
        subscription.reliability == ReliabilityPolicy.RELIABLE
        and publisher.reliability != ReliabilityPolicy.RELIABLE
    ):
        return False
    return not (
        subscription.durability == DurabilityPolicy.TRANSIENT_LOCAL
        and publisher.durability != DurabilityPolicy.TRANSIENT_LOCAL
    )


def playback_qos(recorded: Sequence[Qos], fallback: QoSProfile | None = None) -> QoSProfile:
    """A publisher profile for replaying a topic from the QoS its publishers offered.

    Reliability and durability are kept when all recorded publishers agree (so latched topics are
    replayed transient_local); otherwise the weaker policy.  Depth: the recorded one if known (a
    discovered publisher reports history UNKNOWN, depth 0), else the fallback's, else 10.
    Deadline, lifespan and liveliness are not replayed (a lifespan would drop replayed messages).
    """
    depth = max((q.depth for q in recorded if q.history == QosHistory.KEEP_LAST), default=0)
    if depth <= 0:
        depth = fallback.depth if fallback is not None else 10
    if not recorded:
        reliable = fallback is None or fallback.reliability == ReliabilityPolicy.RELIABLE
        latched = fallback is not None and fallback.durability == DurabilityPolicy.TRANSIENT_LOCAL
    else:
        reliable = all(q.reliability == QosReliability.RELIABLE for q in recorded)
        latched = all(q.durability == QosDurability.TRANSIENT_LOCAL for q in recorded)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        liveliness=LivelinessPolicy.AUTOMATIC,
    )


def describe(qos: Qos) -> str:
    """Short text for ``boom-bag info``: ``reliable/transient_local/keep_last 1``."""
    history = qos.history.name.lower()
    if qos.history == QosHistory.KEEP_LAST:
        history = f"keep_last {qos.depth}"
    return f"{qos.reliability.name.lower()}/{qos.durability.name.lower()}/{history}"
