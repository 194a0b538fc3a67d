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

Fast DDS shared memory: a participant killed with SIGKILL (the dead-man tests do that, and so
does a crashed run) leaves its shared-memory segments behind, and later participants on the
machine can lose samples through such zombie ports.  ``fastdds shm clean`` (shipped with the Fast
DDS wheels) removes only segments whose owner is gone, so it is run once per session.
"""

import os
import random
import shutil
import subprocess
import sysconfig
import time

os.environ["ROS_DOMAIN_ID"] = str(random.Random(os.getpid() ^ time.time_ns()).randint(1, 100))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["PATH"] = sysconfig.get_path("scripts") + os.pathsep + os.environ.get("PATH", "")

_fastdds = shutil.which("fastdds")
if _fastdds is not None:
    subprocess.run([_fastdds, "shm", "clean"], capture_output=True, timeout=60, check=False)
