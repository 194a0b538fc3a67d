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

"""Recording boom topics into a rosbag2 bag (MCAP or sqlite3) as Jazzy's ``ros2 bag`` writes it.

Messages are received serialised (``raw=True``: CDR bytes, never deserialised) and written with
:class:`.writer.JazzyWriter` (bag version 9, what Jazzy's rosbag2 writes) and type names,
definitions and ``RIHS01_`` hashes from the rosbags Jazzy typestore.  Each topic is subscribed
once a publisher is discovered, with a QoS adapted to the offered ones (see
:func:`.qos.subscription_qos`: transient_local when every publisher offers it, so that the goals
of a one-shot ``remote_controller --goal`` that came up before the recorder had matched it
reach the bag from the remote's history), and those offered profiles are stored in the bag, as
``ros2 bag record`` does.

The writer is closed in ``stop()`` (call it in ``finally``): that writes the MCAP summary and
footer / commits sqlite3, and writes ``metadata.yaml``.  Every ``flush_interval`` seconds
the pending MCAP chunk is written out / the sqlite3 transaction committed (rosbags has no public
flush; this uses its storage objects and is skipped if they change).
"""

from __future__ import annotations

import signal
import time
from datetime import datetime
from pathlib import Path
from typing import Sequence

import rclpy
import rclpy.executors
from rclpy.node import Node
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin
from rosbags.typesys import Stores, get_typestore

from .errors import BagError
from .qos import compatible, subscription_qos, to_bag_qos
from .reader import message_class
from .writer import JazzyWriter
from boom_planner.ros.topics import TOPICS

STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
#: ``zstd``: MCAP chunks compressed inside the file (rosbag2's ``mcap`` storage reads them; the
#: bag stays one uncompressed-looking ``.mcap``, unlike rosbag2's file/message compression).
COMPRESSIONS = ("none", "zstd")


def default_bag_name() -> str:
    """``rosbag2_YYYY_MM_DD-HH_MM_SS``, the name ``ros2 bag record`` picks."""
    return datetime.now().strftime("rosbag2_%Y_%m_%d-%H_%M_%S")


class BagRecorder:
    """Records topics into a new bag at ``output``.

    Usable from a CLI or a test::

        rec = BagRecorder("out_bag", topics=["/boom/goal"])
        rec.start()            # rclpy must be initialised
        try:
            rec.spin(duration=5.0)
        finally:
            rec.stop()

    or add ``rec.node`` to your own executor between ``start()`` and ``stop()``.
    """

    def __init__(
        self,
        output: str | Path,
        *,
        storage: str = "mcap",
        compression: str = "none",
        topics: Sequence[str] | None = None,
        max_messages: int | None = None,
        flush_interval: float = 1.0,
        discovery_interval: float = 0.1,
        node_name: str = "boom_bag_recorder",
    ) -> None:
        if storage not in STORAGES:
            raise BagError(
                output, f"unknown storage {storage!r} (use one of {', '.join(STORAGES)})")
        if compression not in COMPRESSIONS:
            raise BagError(output, f"unknown compression {compression!r} (use none or zstd)")
        if compression != "none" and storage != "mcap":
            raise BagError(output, f"{compression} compression needs the mcap storage")
        self.output = Path(output)
        if self.output.exists():
            raise BagError(self.output, "already exists; not overwriting")
        self.storage = storage
        self.compression = compression
        self.topics = list(topics) if topics else list(TOPICS)
        self.max_messages = max_messages
        self.flush_interval = flush_interval
        self.discovery_interval = discovery_interval
        self.node_name = node_name
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        for name in self.topics:
            spec = TOPICS.get(name)
            if spec is not None:
                self._check_type(spec.msgtype)

        self.node: Node | None = None
        self.message_count = 0
        self.counts: dict[str, int] = {}
        self._writer: JazzyWriter | None = None
        self._connections: dict[str, object] = {}
        self._subscriptions: dict[str, object] = {}
        self._sub_qos: dict = {}
        self._warned: set[tuple[str, str]] = set()
        self._stop_requested = False

    # -- lifecycle -------------------------------------------------------------------------
    def start(self) -> None:
        """Open the bag and create the node (rclpy must be initialised)."""
        writer = JazzyWriter(self.output, STORAGES[self.storage])
        if self.compression == "zstd":
            writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        try:
            writer.open()
        except Exception as exc:
            raise BagError(self.output, f"cannot create bag: {exc}") from None
        self._writer = writer
        self.node = rclpy.create_node(self.node_name)
        self.node.create_timer(self.discovery_interval, self._discover)
        if self.flush_interval > 0:
            self.node.create_timer(self.flush_interval, self.flush)
        self._discover()

    def stop(self) -> None:
        """Close the bag (summary, index, metadata.yaml) and destroy the node. Idempotent."""
        writer, self._writer = self._writer, None
        if writer is not None:
            # A second Ctrl-C must not interrupt the close half-way.
            blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
            try:
                writer.close()
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        node, self.node = self.node, None
        if node is not None:
            node.destroy_node()

    def __enter__(self) -> "BagRecorder":
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    @property
    def done(self) -> bool:
        return self._stop_requested or (
            self.max_messages is not None and self.message_count >= self.max_messages
        )

    def request_stop(self) -> None:
        """Make ``spin()`` return within ~0.1 s; safe to call from a signal handler."""
        self._stop_requested = True

    def spin(self, duration: float | None = None) -> None:
        """Spin the node until ``duration`` s passed, ``max_messages`` written, or shutdown."""
        assert self.node is not None, "call start() first"
        deadline = None if duration is None else time.monotonic() + duration
        executor = rclpy.executors.SingleThreadedExecutor()
        executor.add_node(self.node)
        try:
            while rclpy.ok() and not self.done:
                timeout = 0.1
                if deadline is not None:
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        break
                    timeout = min(timeout, remaining)
                executor.spin_once(timeout_sec=timeout)
        finally:
            executor.remove_node(self.node)
            executor.shutdown(timeout_sec=0)

    def flush(self) -> None:
        """Push buffered data to disk (best effort; see the module docstring)."""
        storage = getattr(self._writer, "storage", None)
        if storage is None:
            return
        try:
            if hasattr(storage, "close_chunk") and storage.chunk.bio.tell():
                storage.close_chunk()  # MCAP: write the pending chunk and its indexes
                storage.bio.flush()
            elif hasattr(storage, "conn"):
                storage.conn.commit()  # sqlite3
        except AttributeError:
            pass

    # -- internals -------------------------------------------------------------------------
    def _check_type(self, msgtype: str) -> None:
        if msgtype not in self.typestore.fielddefs:
            raise BagError(self.output, f"type {msgtype} is not in the rosbags Jazzy typestore")
        try:
            message_class(msgtype)
        except LookupError as exc:
            raise BagError(self.output, str(exc)) from None

    def _discover(self) -> None:
        """Subscribe to requested topics whose publishers have appeared."""
        assert self.node is not None
        for name in self.topics:
            try:
                infos = self.node.get_publishers_info_by_topic(name)
            except Exception:  # RCLError if the context was shut down under us (signal)
                if self.node.context.ok():
                    raise
                return
            if not infos:
                continue
            if name in self._subscriptions:
                self._warn_incompatible(name, infos)
                continue
            spec = TOPICS.get(name)
            msgtype = spec.msgtype if spec else infos[0].topic_type
            infos = [i for i in infos if i.topic_type == msgtype]
            if not infos:
                self._warn_once(
                    name, "type", f"{name}: publishers are not of type {msgtype}; skipped")
                continue
            if spec is None:
                try:
                    self._check_type(msgtype)
                except BagError as exc:
                    self._warn_once(name, "type", f"{name}: {exc.problem}; skipped")
                    continue
            self._subscribe(name, msgtype, [i.qos_profile for i in infos])

    def _subscribe(self, name: str, msgtype: str, offered: list) -> None:
        assert self.node is not None and self._writer is not None
        self._connections[name] = self._writer.add_connection(
            name,
            msgtype,
            typestore=self.typestore,
            serialization_format="cdr",
            offered_qos_profiles=[to_bag_qos(q) for q in offered],
        )
        self.counts[name] = 0
        qos = subscription_qos(offered)
        self._sub_qos[name] = qos
        self._subscriptions[name] = self.node.create_subscription(
            message_class(msgtype),
            name,
            lambda data, info, name=name: self._on_message(name, data, info),
            qos,
            raw=True,
        )
        self.node.get_logger().info(
            f"recording {name} [{msgtype}] ({qos.reliability.name.lower()}, "
            f"{qos.durability.name.lower()})"
        )

    def _warn_incompatible(self, name: str, infos) -> None:
        qos = self._sub_qos[name]
        for info in infos:
            if not compatible(qos, info.qos_profile):
                self._warn_once(
                    name,
                    "qos",
                    f"{name}: a publisher joined with QoS incompatible with the recording "
                    f"subscription ({info.qos_profile.reliability.name.lower()}, "
                    f"{info.qos_profile.durability.name.lower()}); its messages are not recorded",
                )

    def _warn_once(self, name: str, what: str, text: str) -> None:
        if (name, what) not in self._warned and self.node is not None:
            self._warned.add((name, what))
            self.node.get_logger().warning(text)

    def _on_message(self, name: str, data: bytes, info: dict) -> None:
        if self._writer is None or self.done:
            return
        stamp = info.get("received_timestamp") or time.time_ns()
        self._writer.write(self._connections[name], stamp, data)
        self.message_count += 1
        self.counts[name] += 1
