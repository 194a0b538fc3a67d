"""The ROS glue between the core and the nodes / bag tools: the topic and QoS table
(:mod:`.topics`), message conversions (:mod:`.messages`), parameters from the core schema
(:mod:`.parameters`), a node's process (:mod:`.spin`) and child processes (:mod:`.processes`).

Layers, nothing pointing up: core (no rclpy) <- ``ros`` <- ``nodes``, ``bag``.
"""
