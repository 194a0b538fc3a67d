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

"""Shared pytest setup.

DDS isolation: each test session talks on its own random ROS domain (1..100, seeded from pid and
time), localhost only, so parallel sessions (other engineers, CI jobs) on this machine never hear
each other.  Set in ``os.environ`` at import, before any test imports rclpy, so that child
processes (``boom-bag``, nodes) inherit it.

The tests start the installed console scripts (``planner_node``, ``boom-bag``, ...) as a user
would; the scripts directory of the interpreter running pytest (``.venv/bin``) goes first on
``PATH`` so that ``python -m pytest`` finds them without an activated venv.

Numerics: pinned to what an AVX2 CPU computes (:mod:`boom_planner.reproducible`), in this process
and the nodes and tools it starts, so that the bags in ``test/data/`` replay equal to their
recording on a CPU with AVX-512 and on one without.

Fast DDS transport: UDPv4 only (``FASTDDS_BUILTIN_TRANSPORTS``, Fast DDS >= 2.13).  The
dead-man tests SIGKILL nodes on purpose, and Fast DDS 2.14's shared-memory transport does not
recover from that for the participants left alive: their shared-memory ports can keep losing
samples (eProsima/Fast-DDS#5469, #5053).  Seen here after SIGKILLs earlier in a session: a
second run lost samples between the probe and a planner, and a CI run's jog stream moved the
boom in one test and not at all in the next.  ``fastdds shm clean`` removes only segments whose
owner is gone and did not prevent the second.  Localhost UDP exercises the same DDS, QoS and
discovery; what the tests measure of the nodes does not depend on the transport.
"""

import os
import random
import sysconfig
import time

from boom_planner import reproducible

reproducible.pin()      # (before anything imports numpy: the shipped bags replay bit for bit)
os.environ["ROS_DOMAIN_ID"] = str(random.Random(os.getpid() ^ time.time_ns()).randint(1, 100))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["FASTDDS_BUILTIN_TRANSPORTS"] = "UDPv4"
os.environ["PATH"] = sysconfig.get_path("scripts") + os.pathsep + os.environ.get("PATH", "")
