"""ROS 2 nodes of boom_planner: the planner, the simulated boom, the remote controller, the demo.

The nodes only translate messages to numpy and back; planning, kinematics, collision checking and
the hydraulic model live in the core (:mod:`boom_planner.planner` and friends), which imports no
rclpy.
"""
