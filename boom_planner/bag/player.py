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

"""Replaying a bag: its raw CDR messages republished with the recorded spacing.

``Publisher.publish(bytes)`` publishes serialised data as is (rclpy ``publish_raw``), so the
player never deserialises.  Publisher QoS: a boom topic gets the QoS of :mod:`.topics` (what the
nodes use); any other topic, or every topic with ``qos_from_bag``, gets a profile built from
the QoS its publishers offered when it was recorded (latched topics stay transient_local).

Every message the storage files hold is played, in timestamp order (see :mod:`.reader`: neither
the metadata's QoS strings nor its ``starting_time`` decide what is played); ``start_offset``
counts from the first stored message.  A bag that holds messages of the played topics but of
which none was published is an error (:class:`NothingPlayed`), never a silent success.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from .errors import BagError
from .qos import playback_qos
from .reader import check_types, open_bag, read_raw
from boom_planner.ros.topics import TOPICS


#: Keep-last depth of the player's reliable volatile publishers: a burst buffer.
PLAY_DEPTH = 1000
#: Longest wait (s) for the readers of a reliable topic to acknowledge a full history.
ACK_TIMEOUT = 5.0


def _burst_buffered(qos: QoSProfile) -> QoSProfile:
    """``qos`` with a history of at least PLAY_DEPTH if it is reliable and volatile.

    A keep_last writer overwrites its oldest sample when its history is full, acknowledged or
    not: a burst longer than the depth (rosbag2's ``wbag``: 6 074 messages within 2 us, played
    with depth 10) lost ~5 % at a reliable subscriber.  With a deeper history, and a wait for
    the readers' acknowledgements whenever ``depth`` messages went out since the last wait, none
    is lost.  (Waiting every 10 messages instead made that bag take up to 130 s: an
    acknowledgement can take a heartbeat period.)  Latched topics keep their depth: it is what
    a late subscriber receives.
    """
    if qos.reliability != ReliabilityPolicy.RELIABLE or \
            qos.durability != DurabilityPolicy.VOLATILE or qos.depth >= PLAY_DEPTH:
        return qos
    return QoSProfile(history=qos.history, depth=PLAY_DEPTH, reliability=qos.reliability,
                      durability=qos.durability, liveliness=qos.liveliness)


class NothingPlayed(BagError):
    """The bag holds messages on the played topics, yet none was published."""


class BagPlayer:
    """Publishes a bag's messages; ``play()`` blocks until done (or shutdown).

    ``rate`` scales time (2.0 = twice as fast); ``start_offset`` skips the first seconds of the
    bag; ``loop`` repeats until shutdown; ``wait_for_subscribers`` waits up to that many seconds
    for every played topic to have a subscriber before the first message.
    """

    def __init__(
        self,
        bag_path: str | Path,
        *,
        topics: Sequence[str] | None = None,
        rate: float = 1.0,
        loop: bool = False,
        start_offset: float = 0.0,
        qos_from_bag: bool = False,
        wait_for_subscribers: float = 0.0,
        node_name: str = "boom_bag_player",
    ) -> None:
        if not rate > 0:
            raise ValueError(f"rate must be > 0, got {rate}")
        if start_offset < 0:
            raise ValueError(f"start offset must be >= 0, got {start_offset}")
        self.path = Path(bag_path)
        self.rate = rate
        self.loop = loop
        self.start_offset = start_offset
        self.wait_for_subscribers = wait_for_subscribers
        self.node_name = node_name
        self.published = 0
        self._stop_requested = False
        with open_bag(self.path) as bag:  # validate now: path, topics, types
            selected = bag.select(topics)
            self._classes = check_types(selected, self.path)
            self._start_ns = bag.start_ns
            self._plan = {}
            self.stored = 0
            for topic in selected:
                self.stored += topic.count
                if topic.name in self._plan:
                    raise BagError(self.path, f"topic {topic.name} is stored with two types "
                                              f"({self._plan[topic.name][0]}, {topic.msgtype})")
                spec = TOPICS.get(topic.name)
                if spec is not None and spec.msgtype == topic.msgtype and not qos_from_bag:
                    qos = spec.qos
                else:
                    fallback = spec.qos if spec is not None else None
                    qos = playback_qos(topic.connection.ext.offered_qos_profiles, fallback)
                self._plan[topic.name] = (topic.msgtype, _burst_buffered(qos))
        self.topics = list(self._plan)
        self.per_topic: dict[str, int] = {t: 0 for t in self.topics}
        self._unacked: dict[str, int] = {t: 0 for t in self.topics}
        self.node: Node | None = None
        self._publishers: dict = {}

    def request_stop(self) -> None:
        """Make ``play()`` return within ~0.05 s; safe to call from a signal handler."""
        self._stop_requested = True

    def _running(self) -> bool:
        return not self._stop_requested and rclpy.ok()

    def qos_for(self, topic: str) -> QoSProfile:
        return self._plan[topic][1]

    def play(self) -> int:
        """Create the node, publish everything, destroy the node; returns messages published."""
        self.node = rclpy.create_node(self.node_name)
        try:
            for topic, (msgtype, qos) in self._plan.items():
                self._publishers[topic] = self.node.create_publisher(
                    self._classes[msgtype], topic, qos
                )
            if self.wait_for_subscribers > 0:
                self._wait_for_subscribers(self.wait_for_subscribers)
            while self._running():
                self._play_once()
                if not self.loop or not self.stored:   # nothing to loop over
                    break
            self._wait_for_acks(ACK_TIMEOUT)
            if self.published == 0 and self.stored and not self._stop_requested:
                raise NothingPlayed(self.path, f"published none of the {self.stored} stored "
                                               f"message(s) of {', '.join(self.topics)}")
            return self.published
        finally:
            node, self.node = self.node, None
            self._publishers = {}
            node.destroy_node()

    def _play_once(self) -> None:
        first_ns = self._start_ns + int(self.start_offset * 1e9)
        t0_wall = None
        t0_bag = None
        for topic, stamp, data in read_raw(self.path, self.topics):
            if stamp < first_ns:
                continue
            if t0_wall is None:
                t0_wall, t0_bag = time.monotonic(), stamp
            target = t0_wall + (stamp - t0_bag) / 1e9 / self.rate
            while self._running():
                remaining = target - time.monotonic()
                if remaining <= 0:
                    break
                time.sleep(min(remaining, 0.05))
            if not self._running():
                return
            self._publish(topic.name, data)

    def _publish(self, topic: str, data: bytes) -> None:
        """Publish; on a reliable volatile topic, first let the readers acknowledge a full
        history (see :func:`_burst_buffered`)."""
        publisher, qos = self._publishers[topic], self._plan[topic][1]
        if qos.reliability == ReliabilityPolicy.RELIABLE and \
                qos.durability == DurabilityPolicy.VOLATILE:
            if self._unacked[topic] >= qos.depth:
                try:
                    publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT))
                except Exception:   # noqa: BLE001 - rclpy raises if the rmw cannot wait
                    pass
                self._unacked[topic] = 0
            self._unacked[topic] += 1
        publisher.publish(data)
        self.published += 1
        self.per_topic[topic] += 1

    def _wait_for_subscribers(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while self._running() and time.monotonic() < deadline:
            if all(p.get_subscription_count() > 0 for p in self._publishers.values()):
                return
            time.sleep(0.02)
        lonely = [t for t, p in self._publishers.items() if p.get_subscription_count() == 0]
        if lonely and self.node is not None:
            self.node.get_logger().warning(
                f"no subscriber after {timeout:g} s on: {', '.join(lonely)}; playing anyway"
            )

    def _wait_for_acks(self, timeout: float) -> None:
        """Let reliable messages reach their readers before the publishers go away."""
        deadline = time.monotonic() + timeout
        for topic, pub in self._publishers.items():
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return
            if self._plan[topic][1].reliability == ReliabilityPolicy.RELIABLE:
                try:
                    pub.wait_for_all_acked(Duration(nanoseconds=int(remaining * 1e9)))
                except Exception:
                    pass
