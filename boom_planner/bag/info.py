"""What a bag holds (``boom-bag info``): a summary read from metadata and the storage index."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from rosbags.interfaces import ConnectionExtRosbag2, Qos

from .errors import BagError
from .qos import describe
from .reader import open_bag


@dataclass
class TopicSummary:
    name: str
    msgtype: str
    count: int
    serialization_format: str
    type_hash: str
    offered_qos: list[Qos] = field(default_factory=list)


@dataclass
class BagSummary:
    path: Path
    storage: str
    files: list[str]
    size_bytes: int
    version: int | None
    ros_distro: str | None
    start_ns: int
    end_ns: int
    message_count: int
    topics: list[TopicSummary]

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns)


def bag_info(bag_path: str | Path) -> BagSummary:
    path = Path(bag_path)
    with open_bag(path) as reader:
        topics = [
            TopicSummary(
                name=c.topic,
                msgtype=c.msgtype,
                count=c.msgcount,
                serialization_format=c.ext.serialization_format,
                type_hash=c.digest,
                offered_qos=list(c.ext.offered_qos_profiles),
            )
            for c in reader.connections
            if isinstance(c.ext, ConnectionExtRosbag2)
        ]
        count = reader.message_count
        start = reader.start_time if count else 0
        end = reader.end_time - 1 if count else 0  # rosbags' end_time is exclusive
        distro = reader.ros_distro
    storage, version, files = _storage_of(path)
    size = sum(f.stat().st_size for f in (path.iterdir() if path.is_dir() else [path]))
    return BagSummary(path, storage, files, size, version, distro, start, end, count, topics)


def _storage_of(path: Path) -> tuple[str, int | None, list[str]]:
    if not path.is_dir():
        return {".mcap": "mcap", ".db3": "sqlite3"}.get(path.suffix, "?"), None, [path.name]
    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        return meta["storage_identifier"], meta.get("version"), list(meta["relative_file_paths"])
    except Exception as exc:  # already validated by rosbags; keep the message one line anyway
        raise BagError(path / "metadata.yaml", f"invalid metadata: {exc}") from None


def _stamp(ns: int) -> str:
    sec, nsec = divmod(ns, 1_000_000_000)
    return f"{time.strftime('%b %d %Y %H:%M:%S', time.localtime(sec))}.{nsec:09d} ({sec}.{nsec:09d})"


def _size(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n} B"


def format_info(summary: BagSummary) -> str:
    """The summary laid out like ``ros2 bag info``, plus each topic's offered QoS."""
    lines = [
        f"Path:              {summary.path}",
        f"Files:             {', '.join(summary.files)}",
        f"Bag size:          {_size(summary.size_bytes)}",
        f"Storage id:        {summary.storage}",
        f"ROS Distro:        {summary.ros_distro or '-'}",
        f"Bag version:       {summary.version if summary.version is not None else '-'}",
        f"Duration:          {summary.duration_ns / 1e9:.9f}s",
        f"Start:             {_stamp(summary.start_ns) if summary.message_count else '-'}",
        f"End:               {_stamp(summary.end_ns) if summary.message_count else '-'}",
        f"Messages:          {summary.message_count}",
    ]
    if not summary.topics:
        lines.append("Topic information:")
    for i, t in enumerate(summary.topics):
        qos = "; ".join(describe(q) for q in t.offered_qos) or "-"
        head = "Topic information: " if i == 0 else " " * 19
        lines.append(
            f"{head}Topic: {t.name} | Type: {t.msgtype} | Count: {t.count} | "
            f"Serialization Format: {t.serialization_format} | QoS: {qos}"
        )
    return "\n".join(lines)
