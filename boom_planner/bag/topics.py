"""The boom topics: one table of (name, type, QoS) shared by the nodes and by ``boom-bag``.

Every node that publishes or subscribes a boom topic should take its QoS from here, so that the
recorder, the player and the nodes always agree::

    from boom_planner.bag.topics import TOPICS
    spec = TOPICS["/boom/obstacles"]
    node.create_publisher(MarkerArray, spec.name, spec.qos)

``latched`` topics (reliable + transient_local, depth 1) hand their last message to late joiners,
like ROS 1 latched topics; ``sensor`` topics use ``qos_profile_sensor_data`` (best effort).
"""

from __future__ import annotations

from dataclasses import dataclass

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

#: reliable, volatile, keep_last 10: commands and status.
RELIABLE_10 = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
#: reliable, transient_local, keep_last 1: the last message is kept for late subscribers.
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
#: best effort, volatile, keep_last 5 (rclpy's ``qos_profile_sensor_data``).
SENSOR_DATA = qos_profile_sensor_data


@dataclass(frozen=True)
class TopicSpec:
    """One boom topic: its name, ROS 2 type name (``pkg/msg/Name``) and publisher QoS."""

    name: str
    msgtype: str
    qos: QoSProfile

    @property
    def latched(self) -> bool:
        return self.qos.durability == DurabilityPolicy.TRANSIENT_LOCAL


_SPECS = (
    TopicSpec("/boom/goal", "geometry_msgs/msg/PointStamped", RELIABLE_10),
    TopicSpec("/joint_states", "sensor_msgs/msg/JointState", SENSOR_DATA),
    TopicSpec("/boom/obstacles", "visualization_msgs/msg/MarkerArray", LATCHED),
    # Motion commands are volatile, never latched: a latched trajectory would be replayed to a
    # sim or controller that starts (or restarts) late and move the boom without a new goal.
    TopicSpec("/boom/joint_trajectory", "trajectory_msgs/msg/JointTrajectory", RELIABLE_10),
    TopicSpec("/boom/cylinder_commands", "trajectory_msgs/msg/JointTrajectory", RELIABLE_10),
    TopicSpec("/boom/stop", "std_msgs/msg/Empty", RELIABLE_10),
    TopicSpec("/boom/resume", "std_msgs/msg/Empty", RELIABLE_10),
    TopicSpec("/boom/outlet", "geometry_msgs/msg/PointStamped", SENSOR_DATA),
    TopicSpec("/boom/plan_status", "diagnostic_msgs/msg/DiagnosticStatus", RELIABLE_10),
    TopicSpec("/boom/markers", "visualization_msgs/msg/MarkerArray", LATCHED),
)

#: name -> spec, in the order above (the default ``boom-bag record`` topic list).
TOPICS: dict[str, TopicSpec] = {spec.name: spec for spec in _SPECS}
