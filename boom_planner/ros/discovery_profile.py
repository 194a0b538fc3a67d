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

"""Fast DDS discovery for participants started together (``boom-demo``, ``boom.launch.py``).

Fast DDS 2.14 (Jazzy's) announces a new participant 5 times, 100 ms apart, and then every 3 s.
When ``boom-demo`` starts the planner, the sim and its own remote within the same second, a
participant that was up before another one often learns of it only at its next 3 s
announcement: a remote started with the planner and the sim was ready after 3.6-3.9 s in 8 of
10 starts here, 9 of 10 over UDPv4 alone, else in 0.7-0.9 s (``bench/discovery_bench.py``,
``bench/discovery.md``).  The shipped profile ``config/fastdds_discovery.xml`` announces 20 times
in the first 2 s: all 20 starts, over either transport, were ready in 0.72-1.18 s.

:func:`apply` sets ``FASTRTPS_DEFAULT_PROFILES_FILE`` to that profile in an environment, for the
process (before ``rclpy.init``) and the nodes it starts.  An integrator's own profile
(``FASTRTPS_DEFAULT_PROFILES_FILE`` or Fast DDS 3's ``FASTDDS_DEFAULT_PROFILES_FILE``) and
another RMW than Fast DDS are left alone.
"""

from __future__ import annotations

from typing import MutableMapping

from boom_planner.config import ConfigError, default_config_path

PROFILE_NAME = "fastdds_discovery.xml"
#: The variables Fast DDS reads its XML profiles file from (2.x, 3.x).
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
#: The RMWs that are Fast DDS ('' = unset: Jazzy's default, rmw_fastrtps_cpp).
FAST_DDS_RMWS = ("", "rmw_fastrtps_cpp", "rmw_fastrtps_dynamic_cpp")


def apply(environ: MutableMapping[str, str]) -> str:
    """Set the shipped discovery profile in ``environ`` where it is free to; what was done.

    Returns one line for the log: the profile set, or why none was."""
    own = [name for name in PROFILE_VARIABLES if environ.get(name)]
    if own:
        return f"Fast DDS profile from {own[0]}={environ[own[0]]}"
    rmw = environ.get("RMW_IMPLEMENTATION", "")
    if rmw not in FAST_DDS_RMWS:
        return f"RMW_IMPLEMENTATION={rmw}: no Fast DDS profile set"
    try:
        profile = default_config_path(PROFILE_NAME)
    except ConfigError:
        return f"no {PROFILE_NAME} found: Fast DDS's default discovery"
    environ[PROFILE_VARIABLES[0]] = str(profile)
    return f"Fast DDS discovery profile {profile}"
