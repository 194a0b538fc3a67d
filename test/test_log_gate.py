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

"""The routine-log gate (boom_planner/log_gate.py): a command stream's events become a few
lines and one count; a single trajectory's events are all logged."""

import re

import pytest

from boom_planner.log_gate import LogGate


def test_a_trajectory_and_a_re_target_are_logged_whole():
    gate = LogGate(burst=6, window=2.0)
    # accepted, started ... 30 s later finished; a re-target: accepted, replaced, started.
    times = [0.0, 0.01, 30.0, 31.0, 31.01, 31.02]
    assert all(gate.admit(t) for t in times)
    assert gate.summary(40.0) == ""


def test_a_stream_is_bounded_per_window_and_counted_once_a_window():
    gate = LogGate(burst=6, window=2.0, what="trajectory events")
    times = [i / 60.0 for i in range(600)]             # 60 events a second for 10 s
    logged, notes = 0, []
    for t in times:
        logged += gate.admit(t)
        note = gate.summary(t)
        if note:
            notes.append(note)
    assert logged <= 6 * (10 / 2.0 + 1)
    assert 4 <= len(notes) <= 5                          # one a window while lines are left out
    assert all(re.fullmatch(r"\d+ routine trajectory events not logged in 2\.0 s "
                            r"\(a command stream\)", n) for n in notes), notes
    tail = gate.summary(30.0)
    counted = sum(int(n.split()[0]) for n in notes + [tail] if n)
    assert counted + logged == len(times)                # every event logged or counted
    assert gate.summary(31.0) == ""


def test_the_gate_refuses_a_meaningless_bound():
    with pytest.raises(ValueError, match="burst >= 1"):
        LogGate(burst=0, window=1.0)
