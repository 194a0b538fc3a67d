"""Replaying a bag: its raw CDR messages republished with the recorded spacing.

``Publisher.publish(bytes)`` publishes serialised data as is (rclpy ``publish_raw``), so the
player never deserialises.  Publisher QoS: a boom topic gets the QoS of :mod:`.topics` (what the
nodes use); any other topic, or every topic with ``qos_from_bag``, gets a profile built from
the QoS its publishers offered when it was recorded (latched topics stay transient_local).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from .errors import BagError
from .qos import playback_qos
from .reader import check_types, open_bag, read_raw, select_connections
from boom_planner.ros.topics import TOPICS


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
        with open_bag(self.path) as reader:  # validate now: path, topics, types
            connections = select_connections(reader, self.path, topics)
            self._classes = check_types(connections, self.path)
            self._start_ns = reader.start_time if reader.message_count else 0
            self._plan = {}
            for conn in connections:
                spec = TOPICS.get(conn.topic)
                if spec is not None and spec.msgtype == conn.msgtype and not qos_from_bag:
                    qos = spec.qos
                else:
                    fallback = spec.qos if spec is not None else None
                    qos = playback_qos(conn.ext.offered_qos_profiles, fallback)
                self._plan[conn.topic] = (conn.msgtype, qos)
        self.topics = list(self._plan)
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
                if not self.loop:
                    break
            self._wait_for_acks(1.0)
            return self.published
        finally:
            node, self.node = self.node, None
            self._publishers = {}
            node.destroy_node()

    def _play_once(self) -> None:
        first_ns = self._start_ns + int(self.start_offset * 1e9)
        t0_wall = None
        t0_bag = None
        for conn, stamp, data in read_raw(self.path, self.topics):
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
            self._publishers[conn.topic].publish(data)
            self.published += 1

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
