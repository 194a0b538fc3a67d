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

"""The Fast DDS discovery profile of nodes started together (``boom-demo``, the launch file)."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from boom_planner.ros import discovery_profile

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "config" / "fastdds_discovery.xml"
NS = {"dds": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def test_the_profile_is_set_where_no_profile_of_the_users_is():
    environ = {"ROS_DOMAIN_ID": "7"}
    note = discovery_profile.apply(environ)
    assert Path(environ["FASTRTPS_DEFAULT_PROFILES_FILE"]) == PROFILE
    assert str(PROFILE) in note
    assert environ["ROS_DOMAIN_ID"] == "7"


@pytest.mark.parametrize("variable", discovery_profile.PROFILE_VARIABLES)
def test_a_profile_of_the_users_is_kept(variable):
    environ = {variable: "/etc/site/fastdds.xml"}
    note = discovery_profile.apply(environ)
    assert environ == {variable: "/etc/site/fastdds.xml"}
    assert note == f"Fast DDS profile from {variable}=/etc/site/fastdds.xml"


def test_another_rmw_is_left_alone():
    environ = {"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}
    assert "no Fast DDS profile" in discovery_profile.apply(environ)
    assert environ == {"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}


def test_the_shipped_profile_is_the_default_participant_profile_announcing_for_2_s():
    root = ET.parse(PROFILE).getroot()
    participants = root.findall("dds:profiles/dds:participant", NS)
    assert len(participants) == 1
    assert participants[0].get("is_default_profile") == "true"
    announcements = participants[0].find(
        "dds:rtps/dds:builtin/dds:discovery_config/dds:initialAnnouncements", NS)
    count = int(announcements.find("dds:count", NS).text)
    period = announcements.find("dds:period", NS)
    seconds = int(period.find("dds:sec", NS).text) + int(period.find("dds:nanosec", NS).text) / 1e9
    assert count == 20 and seconds == pytest.approx(0.1)    # Fast DDS's: 5 x 0.1 s
    assert not participants[0].findall(".//dds:userTransports", NS)   # transports untouched


@pytest.mark.ros
def test_fast_dds_loads_the_shipped_profile_without_complaint(tmp_path):
    """A participant made with the profile set: Fast DDS parses it (a malformed or missing profile
    prints an XML parser error and falls back to its defaults)."""
    env = dict(os.environ, FASTRTPS_DEFAULT_PROFILES_FILE=str(PROFILE))
    broken = PROFILE.read_text().replace("</count>", "</cont>")
    script = ("import rclpy; rclpy.init(); node = rclpy.create_node('profile_check'); "
              "node.destroy_node(); rclpy.shutdown()")
    run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert "XMLPARSER" not in run.stderr + run.stdout
    bad = tmp_path / "broken_profile.xml"
    bad.write_text(broken)
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(bad)
    failed = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                            text=True, timeout=60)
    assert "XMLPARSER" in failed.stderr + failed.stdout     # the check can see a bad profile
