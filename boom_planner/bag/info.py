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

"""What a bag holds (``boom-bag info``): the storage files' topics, counts and time range.

The numbers are what the storage files hold, counted message by message (see :mod:`.reader`);
where ``metadata.yaml`` says otherwise (a count, the starting time, a topic) the summary carries
one warning line each, and an empty bag says so.
"""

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
    """One topic of a bag: name, type, stored messages, QoS."""

    name: str
    msgtype: str
    count: int
    serialization_format: str
    type_hash: str
    offered_qos: list[Qos] = field(default_factory=list)


@dataclass
class BagSummary:
    """What ``boom-bag info`` shows of a bag."""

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
    warnings: list[str] = field(default_factory=list)

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns)


def bag_info(bag_path: str | Path) -> BagSummary:
    path = Path(bag_path)
    with open_bag(path) as bag:
        try:
            bag.count_messages()
        except Exception as exc:
            raise BagError(path, f"bag is corrupt or truncated: {' '.join(str(exc).split())}") \
                from None
        topics = [
            TopicSummary(
                name=t.name,
                msgtype=t.msgtype,
                count=t.count,
                serialization_format=t.connection.ext.serialization_format,
                type_hash=t.connection.digest,
                offered_qos=list(t.connection.ext.offered_qos_profiles),
            )
            for t in bag.topics
            if isinstance(t.connection.ext, ConnectionExtRosbag2)
        ]
        warnings = bag.disagreements()
        summary = (bag.start_ns, bag.end_ns, bag.message_count, bag.ros_distro)
    storage, version, files = _storage_of(path)
    size = sum(f.stat().st_size for f in (path.iterdir() if path.is_dir() else [path]))
    start, end, count, distro = summary
    return BagSummary(path, storage, files, size, version, distro, start, end, count, topics,
                      warnings)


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
    local = time.strftime('%b %d %Y %H:%M:%S', time.localtime(sec))
    return f"{local}.{nsec:09d} ({sec}.{nsec:09d})"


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
        f"Messages:          {summary.message_count}"
        + ("" if summary.message_count else " (the bag is empty)"),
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
    lines += [f"Warning:           {w}" for w in summary.warnings]
    return "\n".join(lines)
