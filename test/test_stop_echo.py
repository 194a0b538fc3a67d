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

"""When a boom/stopped true may stop a running node (boom_planner/stop_echo.py)."""

from boom_planner.stop_echo import StopEchoes


def test_a_stop_state_is_an_echo_within_the_window_of_a_command_heard():
    echoes = StopEchoes(window=3.0)
    assert echoes.counts(100.0)                 # no command heard: the latched state counts
    echoes.commanded(200.0)                     # a resume (or a stop) acted on
    assert not echoes.counts(200.031)           # a busy node's echo of the stop before it
    assert not echoes.counts(202.9)
    assert echoes.counts(203.0)                 # later: a node that missed a stop says so
    echoes.commanded(210.0)
    assert not echoes.counts(211.0)
