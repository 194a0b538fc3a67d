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

"""``boom-bag``: rosbag2 (Jazzy format) recording and playback of the boom topics.

One concept per module (the topic/QoS table is :mod:`boom_planner.ros.topics`): :mod:`.qos`
(QoS conversions and policies), :mod:`.reader` (what the storage files hold, validated),
:mod:`.info` (summaries), :mod:`.writer` (what Jazzy's rosbag2 writes), :mod:`.recorder`,
:mod:`.player`, :mod:`.session`, :mod:`.compare`, :mod:`.invariants`, :mod:`.replay`,
:mod:`.cli`.  Importing this package does not import rclpy nodes or init ROS.
"""

from .errors import BagError
from .info import BagSummary, bag_info, format_info
from .player import BagPlayer
from .reader import message_class, read_messages, read_raw
from .recorder import BagRecorder
from boom_planner.ros.topics import TOPICS, TopicSpec

__all__ = [
    "TOPICS",
    "BagError",
    "BagPlayer",
    "BagRecorder",
    "BagSummary",
    "TopicSpec",
    "bag_info",
    "format_info",
    "message_class",
    "read_messages",
    "read_raw",
]
