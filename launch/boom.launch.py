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

"""Launch the boom planner and the simulated boom with one parameter file.

::

    ros2 launch boom_planner boom.launch.py
    ros2 launch boom_planner boom.launch.py params_file:=/path/to/site.yaml time_scale:=10.0

Both nodes read ``params_file`` (default: the installed ``share/boom_planner/config/
boom_46m.yaml``), as ``boom-plan --config`` does.  A ``params_file`` that is not a readable
parameter file, or an ``obstacles_file`` that is not a valid scene, stops the launch with one
message before any node starts (:mod:`boom_planner.launch_checks`); when either node exits, the
launch shuts the other down (a sim must not run on without its planner, nor the reverse).  The two
nodes start together, so they announce themselves for 2 s (``config/fastdds_discovery.xml``, see
:mod:`boom_planner.ros.discovery_profile`) unless a Fast DDS profile of the integrator's is set.
Drive it with ``ros2 run boom_planner remote_controller --goal 45.5 0 1.5``.
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, LogInfo, OpaqueFunction, Shutdown
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

from boom_planner.launch_checks import check_obstacles_file, check_params_file
from boom_planner.ros import discovery_profile


def nodes(context, *args, **kwargs) -> list:
    """The two nodes, after the arguments are checked (an exception ends the launch)."""
    params_file = str(check_params_file(LaunchConfiguration("params_file").perform(context)))
    obstacles_file = LaunchConfiguration("obstacles_file").perform(context)
    check_obstacles_file(obstacles_file)
    return [
        # (context.environment: the nodes' environment since Humble, ros2/launch#601; before it
        # os.environ)
        LogInfo(msg=discovery_profile.apply(getattr(context, "environment", os.environ))),
        Node(
            package="boom_planner",
            executable="planner_node",
            name="planner_node",
            output="screen",
            parameters=[params_file, {"obstacles_file": obstacles_file}],
            on_exit=Shutdown(reason="planner_node exited"),
        ),
        Node(
            package="boom_planner",
            executable="boom_sim_node",
            name="boom_sim_node",
            output="screen",
            parameters=[params_file,
                        {"time_scale": ParameterValue(LaunchConfiguration("time_scale"),
                                                      value_type=float),
                         "command_source": LaunchConfiguration("command_source")}],
            on_exit=Shutdown(reason="boom_sim_node exited"),
        ),
    ]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument(
            "params_file",
            default_value=PathJoinSubstitution(
                [FindPackageShare("boom_planner"), "config", "boom_46m.yaml"]),
            description="ROS 2 parameter file of the boom, read by both nodes"),
        DeclareLaunchArgument(
            "obstacles_file", default_value="",
            description="Scene YAML of the site's obstacles ('' = none)"),
        DeclareLaunchArgument(
            "time_scale", default_value="1.0",
            description="Simulated seconds per wall second of the boom sim"),
        DeclareLaunchArgument(
            "command_source", default_value="cylinders",
            description="What the sim follows: cylinders or joints"),
        OpaqueFunction(function=nodes),
    ])
