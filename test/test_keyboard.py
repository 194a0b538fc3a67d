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

"""The remote's keyboard jog (``remote_controller --keyboard``): keys to boom_cylindrical jog
commands, the way teleop_twist_keyboard maps keys to twists, with a released key stopping."""

from __future__ import annotations

import math

import pytest

from boom_planner.nodes.remote_controller import KEY_HOLD, KeyboardTeleop, jog_twist


def test_each_key_sets_its_direction_at_the_current_speed():
    keys = KeyboardTeleop()
    expected = {"w": ((0.3, 0.0, 0.0), 0.0), "s": ((-0.3, 0.0, 0.0), 0.0),
                "r": ((0.0, 0.0, 0.3), 0.0), "f": ((0.0, 0.0, -0.3), 0.0),
                "a": ((0.0, 0.0, 0.0), math.radians(2.0)),
                "d": ((0.0, 0.0, 0.0), -math.radians(2.0))}
    for key, (linear, slew) in expected.items():
        assert keys.press(key, now=10.0)
        got_linear, got_angular = keys.command(10.1)
        assert got_linear == pytest.approx(linear) and got_angular[2] == pytest.approx(slew)


def test_a_released_key_stops_and_space_stops_at_once():
    keys = KeyboardTeleop()
    keys.press("w", now=0.0)
    assert keys.command(KEY_HOLD - 0.01)[0][0] > 0.0      # auto-repeat keeps it alive
    assert keys.command(KEY_HOLD + 0.01) == ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    keys.press("w", now=1.0)
    keys.press(" ", now=1.05)
    assert keys.command(1.1) == ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def test_speed_steps_are_capped_and_q_quits_with_a_zero_command():
    keys = KeyboardTeleop()
    for _ in range(20):
        keys.press("+", now=0.0)
    assert keys.speed == KeyboardTeleop.MAX_SPEED
    keys.press("-", now=0.0)
    assert keys.speed == pytest.approx(KeyboardTeleop.MAX_SPEED / KeyboardTeleop.STEP)
    keys.press("w", now=0.0)
    assert not keys.press("q", now=0.1)
    assert keys.linear == (0.0, 0.0, 0.0)


def test_jog_arguments_in_both_frames():
    assert jog_twist((0.1, 0.2, 0.3), "boom_base") == ((0.1, 0.2, 0.3), (0.0, 0.0, 0.0))
    linear, angular = jog_twist((0.5, 3.0, -0.2), "boom_cylindrical")
    assert linear == (0.5, 0.0, -0.2) and angular[2] == pytest.approx(math.radians(3.0))


@pytest.mark.parametrize("args, words", [
    (["--jog", "0", "0", "0.3", "--frame", "world"], "--frame of a jog must be one of"),
    (["--jog", "0", "nan", "0.3"], "--jog needs three finite numbers"),
    (["--jog", "0", "0", "0.3", "--duration", "-1"], "--duration must be a positive number"),
])
def test_bad_jog_arguments_are_one_line_and_exit_2(args, words):
    import subprocess
    out = subprocess.run(["remote_controller", *args], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 2 and words in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
