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

"""Reading rosbag2 bags (MCAP or sqlite3, via rosbags) with every failure turned into BagError.

What a bag holds is what its storage files hold: :class:`StoredBag` takes the topics, counts and
time range from the files themselves (their channel / topics tables, statistics and messages),
not from ``metadata.yaml``.  rosbags pairs a metadata topic with a storage connection only when
their serialised QoS are identical, and bags written by rosbag2 often store different values
(``rosbag2_py/test/resources/mcap/talker``: deadline 0 in metadata.yaml, 2147483647 s in the
MCAP channel), so reading through the metadata's connections would yield nothing.  Here a
storage connection is matched to the metadata's topic by name and type only; the metadata then
only adds what the files lack (offered QoS, type hash) and is compared with them
(:meth:`StoredBag.disagreements`).  Messages of a split bag (several files) are merged into one
stream in timestamp order, whatever ``starting_time`` says.

``read_raw`` yields the CDR bytes as stored (for the player); ``read_messages`` deserialises them
into rclpy message objects with ``rclpy.serialization.deserialize_message``.  Message classes are
imported from their module path (``geometry_msgs/msg/PointStamped`` -> ``geometry_msgs.msg``):
``rosidl_runtime_py`` is not part of the PyPI rclpy install.
"""

from __future__ import annotations

import heapq
import importlib
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

from rclpy.serialization import deserialize_message
from rosbags.interfaces import Connection, ConnectionExtRosbag2
from rosbags.rosbag2 import Reader

from .errors import BagError


def message_class(msgtype: str) -> type:
    """The rclpy message class for ``pkg/msg/Name``; raises ``LookupError`` if not importable."""
    parts = msgtype.split("/")
    if len(parts) != 3 or not all(parts):
        raise LookupError(f"malformed message type {msgtype!r}")
    package, kind, name = parts
    try:
        module = importlib.import_module(f"{package}.{kind}")
        cls = getattr(module, name)
    except (ImportError, AttributeError):
        raise LookupError(f"message type {msgtype!r} is not installed") from None
    return cls


@dataclass
class StoredTopic:
    """One topic of a bag as its storage files hold it.

    ``connection`` is the metadata's (QoS, type hash) when metadata.yaml names the topic with the
    same type, else the storage file's; ``count`` is what the files hold, ``metadata_count`` what
    metadata.yaml claims (None: not in metadata.yaml).
    """

    connection: Connection
    count: int
    metadata_count: int | None
    stored: bool

    @property
    def name(self) -> str:
        return self.connection.topic

    @property
    def msgtype(self) -> str:
        return self.connection.msgtype


class StoredBag:
    """An open bag read from its storage files (see the module docstring)."""

    def __init__(self, path: Path, reader: Reader) -> None:
        self.path = path
        self.reader = reader
        storage = reader.storage
        self._files = list(getattr(storage, "storages", [storage]))
        self._message_compressed = getattr(storage.metadata, "compression_mode", None) == "message"
        described = {(c.topic, c.msgtype): c for c in reader.connections} \
            if hasattr(storage, "storages") else {}
        self.topics: list[StoredTopic] = []
        self._of: dict[tuple[int, int], StoredTopic] = {}     # (file index, conn id) -> topic
        by_key: dict[tuple[str, str], StoredTopic] = {}
        counts: dict[tuple[str, str], int] = {}
        for index, file in enumerate(self._files):
            for conn in file.connections:
                key = (conn.topic, conn.msgtype)
                counts[key] = counts.get(key, 0) + conn.msgcount
        for index, file in enumerate(self._files):
            for conn in file.connections:
                key = (conn.topic, conn.msgtype)
                if key not in by_key:
                    meta = described.get(key)
                    chosen = meta if meta is not None and _has_qos(meta) else conn
                    if meta is not None and not chosen.digest and meta.digest:
                        chosen = chosen._replace(digest=meta.digest)
                    by_key[key] = StoredTopic(chosen, counts[key],
                                              None if meta is None else meta.msgcount, True)
                    self.topics.append(by_key[key])
                self._of[(index, conn.id)] = by_key[key]
        for key, meta in described.items():
            if key not in by_key:
                by_key[key] = StoredTopic(meta, 0, meta.msgcount, False)
                self.topics.append(by_key[key])
        self.message_count = sum(t.count for t in self.topics)
        starts = [f.metadata.start_time for f in self._files if f.metadata.message_count]
        ends = [f.metadata.end_time for f in self._files if f.metadata.message_count]
        self.start_ns = min(starts) if starts else 0
        self.end_ns = max(ends) - 1 if ends else 0    # rosbags' end_time is exclusive

    @property
    def ros_distro(self) -> str | None:
        return self.reader.ros_distro

    @property
    def metadata_message_count(self) -> int | None:
        """What metadata.yaml claims (None for a bare storage file)."""
        return self.reader.message_count if hasattr(self.reader.storage, "storages") else None

    def count_messages(self) -> None:
        """Replace the files' own statistics (counts, time range) by counting every stored
        message (some writers' MCAP statistics are off: ``convert_a`` says its first message is
        at 1 ms, it is at 0)."""
        counts = {id(t): 0 for t in self.topics}
        start, end = None, None
        for topic, stamp, _ in self.messages(self.topics):
            counts[id(topic)] += 1
            start = stamp if start is None else start
            end = stamp
        for topic in self.topics:
            topic.count = counts[id(topic)]
        self.message_count = sum(counts.values())
        self.start_ns, self.end_ns = start or 0, end or 0

    def disagreements(self) -> list[str]:
        """Where metadata.yaml disagrees with the storage files, one line each."""
        if self.metadata_message_count is None:
            return []
        lines = []
        if self.metadata_message_count != self.message_count:
            lines.append(f"metadata.yaml claims {self.metadata_message_count} messages, the "
                         f"storage holds {self.message_count}")
        meta_start = self.reader.start_time if self.reader.message_count else None
        if self.message_count and meta_start is not None and meta_start != self.start_ns:
            lines.append(f"metadata.yaml starting_time {meta_start} ns, the first stored "
                         f"message is at {self.start_ns} ns")
        for topic in self.topics:
            if topic.metadata_count is None:
                lines.append(f"{topic.name} [{topic.msgtype}] is stored but not in metadata.yaml")
            elif not topic.stored and topic.metadata_count:
                lines.append(f"{topic.name} [{topic.msgtype}]: metadata.yaml claims "
                             f"{topic.metadata_count} messages, the storage has none")
            elif topic.metadata_count != topic.count:
                lines.append(f"{topic.name}: metadata.yaml claims {topic.metadata_count} "
                             f"messages, the storage holds {topic.count}")
        return lines

    def select(self, topics: Sequence[str] | None) -> list[StoredTopic]:
        """The bag's topics named in ``topics`` (all if None); a missing one is a BagError."""
        if not topics:
            return list(self.topics)
        present = {t.name for t in self.topics}
        missing = [t for t in topics if t not in present]
        if missing:
            raise BagError(self.path, f"topic(s) not in bag: {', '.join(missing)} "
                                      f"(bag has: {', '.join(sorted(present))})")
        return [t for t in self.topics if t.name in set(topics)]

    def messages(self, topics: Iterable[StoredTopic]) -> Iterator[tuple[StoredTopic, int, bytes]]:
        """``(topic, timestamp_ns, cdr_bytes)`` of every stored message of ``topics``, in
        timestamp order across all files (ties: file order, then storage order)."""
        wanted = {id(t) for t in topics}
        streams = []
        for index, file in enumerate(self._files):
            conns = [c for c in file.connections
                     if id(self._of.get((index, c.id))) in wanted]
            if conns:
                streams.append(self._stream(index, file, conns))
        for _, _, _, topic, stamp, data in heapq.merge(*streams):
            yield topic, stamp, data

    def _stream(self, index: int, file: Any, conns: list[Connection]) -> Iterator[tuple]:
        for seq, (conn, stamp, data) in enumerate(file.messages(conns)):
            if self._message_compressed:
                data = _zstd_decompress(data)
            yield stamp, index, seq, self._of[(index, conn.id)], stamp, bytes(data)


def _has_qos(conn: Connection) -> bool:
    return isinstance(conn.ext, ConnectionExtRosbag2) and bool(conn.ext.offered_qos_profiles)


def _zstd_decompress(data: bytes) -> bytes:
    from rosbags.rosbag2.reader import zstd   # the module rosbags decompresses with

    return zstd.decompress(data)


@contextmanager
def open_bag(bag_path: str | Path) -> Iterator[StoredBag]:
    """The bag at ``bag_path`` (a directory, or a single .mcap/.db3 file), open."""
    path = Path(bag_path)
    if not path.exists():
        raise BagError(path, "no such bag (file or directory not found)")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise BagError(path, "not a rosbag2 bag: metadata.yaml is missing")
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:  # rosbags raises ReaderError, sqlite3/OSError/struct errors...
        raise BagError(path, f"cannot open bag: {_corrupt(exc)}") from None
    try:
        try:
            bag = StoredBag(path, reader)
        except Exception as exc:
            raise BagError(path, f"cannot read the storage files: {_corrupt(exc)}") from None
        yield bag
    finally:
        try:
            reader.close()
        except Exception:
            pass


def check_types(topics: Iterable[StoredTopic], path: str | Path) -> dict[str, type]:
    """Import every topic's message class; an unknown type is a BagError naming it."""
    classes: dict[str, type] = {}
    for topic in topics:
        if topic.msgtype in classes:
            continue
        try:
            classes[topic.msgtype] = message_class(topic.msgtype)
        except LookupError as exc:
            raise BagError(path, f"topic {topic.name}: {exc}") from None
    return classes


def read_raw(
    bag_path: str | Path, topics: Sequence[str] | None = None
) -> Iterator[tuple[StoredTopic, int, bytes]]:
    """Yield ``(topic, timestamp_ns, cdr_bytes)`` of every stored message, in timestamp order."""
    path = Path(bag_path)
    with open_bag(path) as bag:
        selected = bag.select(topics)
        try:
            yield from bag.messages(selected)
        except BagError:
            raise
        except Exception as exc:
            raise BagError(path, f"bag is corrupt or truncated: {_one_line(exc)}") from None


def read_messages(
    bag_path: str | Path, topics: Sequence[str] | None = None
) -> Iterator[tuple[str, str, int, Any]]:
    """Yield ``(topic, msgtype, timestamp_ns, message)`` with rclpy message objects."""
    path = Path(bag_path)
    with open_bag(path) as bag:
        classes = check_types(bag.select(topics), path)
    for topic, timestamp, data in read_raw(path, topics):
        try:
            msg = deserialize_message(data, classes[topic.msgtype])
        except Exception as exc:
            raise BagError(
                path, f"cannot deserialise a {topic.msgtype} on {topic.name}: {_one_line(exc)}"
            ) from None
        yield topic.name, topic.msgtype, timestamp, msg


def _corrupt(exc: BaseException) -> str:
    text = _one_line(exc)
    if "magic" in text.lower() or "malformed" in text.lower():
        text += " (storage file truncated or corrupt)"
    return text


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__
