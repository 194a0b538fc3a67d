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

"""Which ``boom/stopped`` samples may stop a node again: the e-stop's order of writes.

``boom/stop`` stops every node that hears it, and each then publishes ``boom/stopped`` true
(latched), so that a node started later, or one that missed the stop, stops too;
``boom/resume`` clears it and each publishes false.  A true that was written before a resume
but arrives after it (another node's echo of the stop, slower than the resume on a loaded
machine, or repaired late by reliable DDS) must not stop again a node that has resumed: the
e-stop bench saw the sim stop again 6 ms after its resume on the planner's echo, the planner
ready and the sim refusing its plans.  So a true counts only when it was written (its DDS
source timestamp) after the last resume this node acted on was written: the operator's latest
command wins.  A sample without a source timestamp (0: the middleware gives none) always
counts, the safe side.
"""

from __future__ import annotations


class StopOrder:
    """The write time of the last ``boom/resume`` acted on; see the module docstring."""

    def __init__(self) -> None:
        self._resumed_at = 0          # ns, source timestamp; 0: no resume yet

    def resumed(self, written_ns: int) -> None:
        """A ``boom/resume`` written at ``written_ns`` (source timestamp, ns) was acted on."""
        self._resumed_at = max(self._resumed_at, int(written_ns))

    def counts(self, written_ns: int) -> bool:
        """Whether a ``boom/stopped`` true written at ``written_ns`` may stop the node."""
        return not written_ns or written_ns > self._resumed_at
