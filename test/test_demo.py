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

"""``boom-demo``, the README's main command, as a user runs it: planner and sim as processes, a
goal re-targeted while the boom moves, then a tip jog (on the session's own ROS domain)."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from boom_planner.nodes.demo import PAPER_GOAL
from boom_planner.ros.discovery_profile import PROFILE_VARIABLES

ROOT = Path(__file__).resolve().parents[1]
NUMBER = r"(-?\d+\.\d+)"
POINT = rf"\({NUMBER}, {NUMBER}, {NUMBER}\)"

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def demo() -> subprocess.CompletedProcess:
    exe = shutil.which("boom-demo")
    assert exe, "boom-demo is not installed"
    env = {key: value for key, value in os.environ.items() if key not in PROFILE_VARIABLES}
    return subprocess.run([exe], capture_output=True, text=True, timeout=240, env=env)


def test_the_demo_reaches_the_re_targeted_goal_from_the_moving_boom(demo):
    assert demo.returncode == 0, demo.stdout + demo.stderr
    lines = [line for line in demo.stdout.splitlines() if line.startswith("boom-demo:")]
    steps = ["nodes ready after", "first goal: reached", "re-target while moving",
             "reached goal 2", "tip jog", "done in"]
    at = [next(k for k, line in enumerate(lines) if step in line) for step in steps]
    assert at == sorted(at), lines          # in the order the operator's steps happen
    reached = lines[at[3]]
    assert "(planned from the boom moving)" in reached
    outlet = [float(v) for v in re.search(rf"outlet at {POINT} m", reached).groups()]
    assert math.dist(outlet, PAPER_GOAL) <= 0.01


def test_the_demo_jogs_the_outlet_straight_up(demo):
    jog = next(line for line in demo.stdout.splitlines() if "tip jog" in line)
    found = re.search(rf"from {POINT} to {POINT} m", jog)
    before, after = ([float(v) for v in found.groups()[k:k + 3]] for k in (0, 3))
    assert math.hypot(*after[:2]) == pytest.approx(math.hypot(*before[:2]), abs=0.05)
    assert after[1] == pytest.approx(before[1], abs=0.05)
    assert after[2] - before[2] > 1.0       # 0.3 m/s for 1.5 s at the sim's 10x time


def test_the_demo_announces_its_participants_with_the_shipped_profile(demo):
    first = next(line for line in demo.stdout.splitlines() if line.startswith("boom-demo:"))
    shipped = ROOT / "config" / "fastdds_discovery.xml"
    assert first.endswith(f"Fast DDS discovery profile {shipped}")
