"""boom_planner: collision-free, energy-saving trajectory planning for concrete-pump booms.

The planning core (kinematics, optimisation, collision, hydraulics, trajectories) imports no
rclpy; the ROS 2 nodes live in :mod:`boom_planner.nodes` and translate messages only.
"""

__version__ = "0.1.0"
