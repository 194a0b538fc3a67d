"""Launch the boom planner and the simulated boom with one parameter file.

::

    ros2 launch boom_planner boom.launch.py
    ros2 launch boom_planner boom.launch.py params_file:=/path/to/site.yaml time_scale:=10.0

Both nodes read ``params_file`` (default: the installed ``share/boom_planner/config/
boom_46m.yaml``), as ``boom-plan --config`` does.  Drive it with ``ros2 run boom_planner
remote_controller --goal 45.5 0 1.5``.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare


def generate_launch_description() -> LaunchDescription:
    params_file = LaunchConfiguration("params_file")
    obstacles_file = LaunchConfiguration("obstacles_file")
    time_scale = LaunchConfiguration("time_scale")
    command_source = LaunchConfiguration("command_source")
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
        Node(
            package="boom_planner",
            executable="planner_node",
            name="planner_node",
            output="screen",
            parameters=[params_file,
                        {"obstacles_file": ParameterValue(obstacles_file, value_type=str)}],
        ),
        Node(
            package="boom_planner",
            executable="boom_sim_node",
            name="boom_sim_node",
            output="screen",
            parameters=[params_file,
                        {"time_scale": ParameterValue(time_scale, value_type=float),
                         "command_source": ParameterValue(command_source, value_type=str)}],
        ),
    ])
