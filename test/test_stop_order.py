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

"""Which boom/stopped samples may stop a node again (boom_planner/stop_order.py)."""

from boom_planner.stop_order import StopOrder


def test_a_stop_state_counts_unless_written_before_the_last_resume():
    order = StopOrder()
    assert order.counts(1_000)                  # no resume yet: a latched stop counts
    order.resumed(2_000)
    assert not order.counts(1_999)              # the stop's echo, delivered late
    assert not order.counts(2_000)
    assert order.counts(2_001)                  # a stop after the resume
    order.resumed(1_500)                        # an older resume arriving late moves nothing
    assert not order.counts(1_999)


def test_a_sample_without_a_source_timestamp_always_counts():
    order = StopOrder()
    order.resumed(2_000)
    assert order.counts(0)
    order.resumed(0)                            # a resume without one keeps the last known
    assert not order.counts(1_999)
