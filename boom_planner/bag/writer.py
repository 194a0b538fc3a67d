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

"""The bag writer: rosbags' ``Writer`` with what Jazzy's ``ros2 bag record`` writes on top.

rosbags 0.11.9 writes the Jazzy bag format (version 9) but, unlike rosbag2 0.26 (Jazzy), it

* gives each MCAP channel only the ``offered_qos_profiles`` metadata entry; Jazzy's MCAP storage
  plugin (``rosbag2_storage_mcap/src/mcap_storage.cpp``, ``MCAPStorage::create_topic``) also
  adds ``topic_type_hash`` (the topic's ``RIHS01_`` type description hash), which is where
  rosbag2 reads a topic's type hash back from an MCAP file (``read_metadata``);
* writes ``ros_distro: rosbags`` into metadata.yaml, the MCAP ``rosbag2`` metadata record and
  the sqlite3 ``schema`` table, where rosbag2's ``SequentialWriter`` writes the distribution it
  runs on (``ROS_DISTRO``): ``jazzy``.

:class:`JazzyWriter` closes both gaps; everything else is rosbags' own writer.
"""

from __future__ import annotations

import re
from io import BytesIO
from pathlib import Path
from typing import Any

from rosbags.interfaces import Connection
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import Channel, McapWriter, write_channel, write_string
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer

#: The distribution the bags are written for (the Jazzy wheels of requirements.txt).
ROS_DISTRO = "jazzy"
#: rosbag2 metadata version written by Jazzy (rosbag2 0.26: QoS profiles as a YAML list).
BAG_VERSION = 9
_DISTRO_LINE = re.compile(r"^(\s*)ros_distro: rosbags$", re.MULTILINE)


def _jazzy_distro(metadata: str) -> str:
    return _DISTRO_LINE.sub(rf"\g<1>ros_distro: {ROS_DISTRO}", metadata)


class _McapStorage(McapWriter):
    """MCAP channels with ``offered_qos_profiles`` and ``topic_type_hash``, as Jazzy's."""

    def add_connection(self, connection: Connection, offered_qos_profiles: str) -> None:
        metadata = BytesIO()
        for key, value in (("offered_qos_profiles", offered_qos_profiles),
                           ("topic_type_hash", connection.digest)):
            write_string(metadata, key)
            write_string(metadata, value)
        self.channels.append(Channel(connection.id, connection.msgtype, connection.topic,
                                     connection.ext.serialization_format, metadata.getvalue()))
        self.channel_stats[connection.id] = 0
        write_channel(self.chunk.bio, self.channels[-1], self.schemas)

    def close(self, version: int, metadata: str) -> None:
        super().close(version, _jazzy_distro(metadata))


class _Sqlite3Storage(Sqlite3Writer):
    """sqlite3 storage whose ``schema`` table names the Jazzy distribution."""

    def __init__(self, path: Path, compression: Any) -> None:
        super().__init__(path, compression)
        self.cursor.execute("UPDATE schema SET ros_distro = ?", (ROS_DISTRO,))

    def close(self, version: int, metadata: str) -> None:
        super().close(version, _jazzy_distro(metadata))


class JazzyWriter(Writer):
    """``rosbags.rosbag2.Writer`` (version 9) writing what Jazzy's rosbag2 writes."""

    STORAGE_PLUGINS = {StoragePlugin.SQLITE3: _Sqlite3Storage, StoragePlugin.MCAP: _McapStorage}

    def __init__(self, path: str | Path, storage_plugin: StoragePlugin) -> None:
        super().__init__(path, version=BAG_VERSION, storage_plugin=storage_plugin)

    def close(self) -> None:
        super().close()
        tmp = self.metapath.with_suffix(".yaml.tmp")
        tmp.write_text(_jazzy_distro(self.metapath.read_text()), "utf8")
        tmp.replace(self.metapath)
