"""Reading rosbag2 bags (MCAP or sqlite3, via rosbags) with every failure turned into BagError.

``read_raw`` yields the CDR bytes as stored (for the player); ``read_messages`` deserialises them
into rclpy message objects with ``rclpy.serialization.deserialize_message``.  Message classes are
imported from their module path (``geometry_msgs/msg/PointStamped`` -> ``geometry_msgs.msg``):
``rosidl_runtime_py`` is not part of the PyPI rclpy install.
"""

from __future__ import annotations

import importlib
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

from rclpy.serialization import deserialize_message
from rosbags.interfaces import Connection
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


@contextmanager
def open_bag(bag_path: str | Path) -> Iterator[Reader]:
    """An open rosbags ``Reader`` for a bag directory (or a single .mcap/.db3 file)."""
    path = Path(bag_path)
    if not path.exists():
        raise BagError(path, "no such bag (file or directory not found)")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise BagError(path, "not a rosbag2 bag: metadata.yaml is missing")
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:  # rosbags raises ReaderError, sqlite3/OSError/struct errors...
        text = _one_line(exc)
        if "magic" in text.lower() or "malformed" in text.lower():
            text += " (storage file truncated or corrupt)"
        raise BagError(path, f"cannot open bag: {text}") from None
    try:
        yield reader
    finally:
        try:
            reader.close()
        except Exception:
            pass


def select_connections(
    reader: Reader, path: str | Path, topics: Sequence[str] | None
) -> list[Connection]:
    """The bag's connections on ``topics`` (all if None); a requested topic missing is an error."""
    if not topics:
        return list(reader.connections)
    present = {c.topic for c in reader.connections}
    missing = [t for t in topics if t not in present]
    if missing:
        raise BagError(
            path,
            f"topic(s) not in bag: {', '.join(missing)} (bag has: {', '.join(sorted(present))})",
        )
    return [c for c in reader.connections if c.topic in set(topics)]


def check_types(connections: Iterable[Connection], path: str | Path) -> dict[str, type]:
    """Import every connection's message class; an unknown type is a BagError naming it."""
    classes: dict[str, type] = {}
    for conn in connections:
        if conn.msgtype in classes:
            continue
        try:
            classes[conn.msgtype] = message_class(conn.msgtype)
        except LookupError as exc:
            raise BagError(path, f"topic {conn.topic}: {exc}") from None
    return classes


def read_raw(
    bag_path: str | Path, topics: Sequence[str] | None = None
) -> Iterator[tuple[Connection, int, bytes]]:
    """Yield ``(connection, timestamp_ns, cdr_bytes)`` in timestamp order."""
    path = Path(bag_path)
    with open_bag(path) as reader:
        connections = select_connections(reader, path, topics)
        try:
            for conn, timestamp, data in reader.messages(connections=connections):
                yield conn, timestamp, bytes(data)
        except Exception as exc:
            raise BagError(path, f"bag is corrupt or truncated: {_one_line(exc)}") from None


def read_messages(
    bag_path: str | Path, topics: Sequence[str] | None = None
) -> Iterator[tuple[str, str, int, Any]]:
    """Yield ``(topic, msgtype, timestamp_ns, message)`` with rclpy message objects."""
    path = Path(bag_path)
    with open_bag(path) as reader:
        classes = check_types(select_connections(reader, path, topics), path)
    for conn, timestamp, data in read_raw(path, topics):
        try:
            msg = deserialize_message(data, classes[conn.msgtype])
        except Exception as exc:
            raise BagError(
                path, f"cannot deserialise a {conn.msgtype} on {conn.topic}: {_one_line(exc)}"
            ) from None
        yield conn.topic, conn.msgtype, timestamp, msg


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text
