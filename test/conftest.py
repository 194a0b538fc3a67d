"""Shared pytest setup.

DDS isolation: each test session talks on its own random ROS domain (1..100, seeded from pid and
time), localhost only, so parallel sessions (other engineers, CI jobs) on this machine never hear
each other.  Set in ``os.environ`` at import, before any test imports rclpy, so that child
processes (``boom-bag``, nodes) inherit it.
"""

import os
import random
import time

os.environ["ROS_DOMAIN_ID"] = str(random.Random(os.getpid() ^ time.time_ns()).randint(1, 100))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
