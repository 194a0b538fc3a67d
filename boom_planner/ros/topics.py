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

"""The boom topics: one table of (name, type, publisher QoS, subscriber QoS).

Every node, the recorder, the player and the tests take names and QoS from here, so they always
agree::

    from boom_planner.ros.topics import TOPICS
    spec = TOPICS["/boom/obstacles"]
    node.create_publisher(MarkerArray, spec.name, spec.qos)
    node.create_subscription(MarkerArray, spec.name, callback, spec.subscribe)

The QoS follow REP 2003: sensor streams are *published* reliable (the system default, so a
subscriber created the usual way, ``create_subscription(JointState, 'joint_states', cb, 10)``,
receives them) and *subscribed* best effort (``qos_profile_sensor_data``), so that both kinds of
publisher connect.  State that late joiners need (the scene, the stop state, the planner's state,
the markers) is latched: reliable + transient_local, depth 1, like ROS 1 latched topics.
Subscriptions to commands are volatile, which matches volatile and latched publishers alike and
never hands a restarted node an old command.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)
from rclpy.subscription import Subscription


def _profile(depth: int, reliable: bool = True, latched: bool = False) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


#: reliable, volatile, keep_last 10: commands, and the publishing side of sensor streams.
RELIABLE_10 = _profile(10)
#: reliable, transient_local, keep_last 1: the last message is kept for late subscribers.
LATCHED = _profile(1, latched=True)
#: best effort, volatile, keep_last 5 (rclpy's ``qos_profile_sensor_data``): subscribing to
#: sensors.
SENSOR_DATA = qos_profile_sensor_data
#: Goals are published latched with a bounded history, so that a recorder that subscribes after
#: a one-shot ``remote_controller --goal`` still receives the goal (it adapts to the publisher's
#: durability); the planner subscribes volatile and so never receives an old goal.  Both sides
#: keep 100: a flood of goals at 100 Hz is delivered whole (reliable) while the planner falls
#: less than a second behind, and every goal it receives gets a status.
GOAL_PUBLISHER = _profile(100, latched=True)
GOAL_SUBSCRIBER = _profile(100)
#: Every goal gets a status; a burst of goals (a flood at 100 Hz) must not overrun a subscriber.
STATUS = _profile(100)
#: Obstacles: a latched site model (transient local) and ``ros2 topic pub`` (volatile) must both
#: connect, so the planner subscribes both ways; a latched publisher's messages then arrive on
#: both, and the first copy of each is used.  That keeps their order only while neither
#: subscription drops one, hence a deep history on both sides of the reader.
OBSTACLES_LATCHED = _profile(100, latched=True)
OBSTACLES_VOLATILE = _profile(100)
#: Jog commands: the newest counts, a lost one is replaced by the next (10-50 Hz).
JOG_SUBSCRIBER = _profile(1, reliable=False)


@dataclass(frozen=True)
class TopicSpec:
    """One boom topic: its name, ROS 2 type name (``pkg/msg/Name``), publisher and subscriber
    QoS."""

    name: str
    msgtype: str
    qos: QoSProfile
    subscribe: QoSProfile

    @property
    def latched(self) -> bool:
        """Whether its publishers keep the last message for late subscribers."""
        return self.qos.durability == DurabilityPolicy.TRANSIENT_LOCAL


_SPECS = (
    TopicSpec("/boom/goal", "geometry_msgs/msg/PointStamped", GOAL_PUBLISHER, GOAL_SUBSCRIBER),
    TopicSpec("/boom/jog", "geometry_msgs/msg/TwistStamped", RELIABLE_10, JOG_SUBSCRIBER),
    TopicSpec("/joint_states", "sensor_msgs/msg/JointState", RELIABLE_10, SENSOR_DATA),
    # Obstacles: published latched; subscribed latched and volatile (see OBSTACLES_LATCHED).
    TopicSpec("/boom/obstacles", "visualization_msgs/msg/MarkerArray", LATCHED,
              OBSTACLES_LATCHED),
    # Motion commands are volatile, never latched: a latched trajectory would be replayed to a
    # sim or controller that starts (or restarts) late and move the boom without a new goal.
    TopicSpec("/boom/joint_trajectory", "trajectory_msgs/msg/JointTrajectory", RELIABLE_10,
              RELIABLE_10),
    TopicSpec("/boom/cylinder_commands", "trajectory_msgs/msg/JointTrajectory", RELIABLE_10,
              RELIABLE_10),
    TopicSpec("/boom/stop", "std_msgs/msg/Empty", RELIABLE_10, RELIABLE_10),
    TopicSpec("/boom/resume", "std_msgs/msg/Empty", RELIABLE_10, RELIABLE_10),
    TopicSpec("/boom/stopped", "std_msgs/msg/Bool", LATCHED, LATCHED),
    TopicSpec("/boom/outlet", "geometry_msgs/msg/PointStamped", RELIABLE_10, SENSOR_DATA),
    TopicSpec("/boom/cylinder_states", "sensor_msgs/msg/JointState", RELIABLE_10, SENSOR_DATA),
    TopicSpec("/boom/plan_status", "diagnostic_msgs/msg/DiagnosticStatus", STATUS, STATUS),
    TopicSpec("/boom/execution", "diagnostic_msgs/msg/DiagnosticStatus", STATUS, STATUS),
    TopicSpec("/boom/planner_state", "diagnostic_msgs/msg/DiagnosticStatus", LATCHED, LATCHED),
    TopicSpec("/boom/markers", "visualization_msgs/msg/MarkerArray", LATCHED, LATCHED),
)

#: name -> spec, in the order above (the default ``boom-bag record`` topic list).
TOPICS: dict[str, TopicSpec] = {spec.name: spec for spec in _SPECS}


def relative(name: str) -> str:
    """The table's topic as a relative name, so that ``--ros-args -r __ns:=/truck_2`` moves every
    boom topic into the namespace (in the root namespace it is the table's name)."""
    return TOPICS[name].name.lstrip("/")


def publisher(node: Node, msg_type: Any, name: str, **kwargs: Any) -> Publisher:
    """A publisher of the table's topic ``name`` with its publisher QoS."""
    return node.create_publisher(msg_type, relative(name), TOPICS[name].qos, **kwargs)


def subscription(node: Node, msg_type: Any, name: str, callback: Callable[..., None],
                 **kwargs: Any) -> Subscription:
    """A subscription to the table's topic ``name`` with its subscriber QoS."""
    return node.create_subscription(msg_type, relative(name), callback, TOPICS[name].subscribe,
                                    **kwargs)
