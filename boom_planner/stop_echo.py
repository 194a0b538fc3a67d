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

"""When a ``boom/stopped`` true may stop a running node: not as the echo of a command it heard.

``boom/stop`` and ``boom/resume`` are the commands; every node that hears one acts on it and
publishes its state on ``boom/stopped`` (latched), so that a node started later, or one that
missed the stop, stops too.  Those echoes are late by however long each node took: the e-stop
bench saw the planner, busy, echo a stop 31 ms after the sim had already stopped and *resumed*;
the sim stopped again on the echo, and then refused the plans of a planner that had resumed
too.  An echo cannot say which command it echoes (``std_msgs/Bool``), and the echo's write time
is no help (it was written after the resume).  So a node takes ``boom/stopped`` true as a state
report only when it has heard no command itself for ``window`` seconds (:data:`ECHO_WINDOW`):
around a command it heard, the stop state it hears is that command's echo (or the one's before)
and the command decides.  A node that has heard no command (just started: the latched state) or
none for a while (it missed the stop) stops on it, the safe side.
"""

from __future__ import annotations

#: How long (s) after a command the stop states heard are taken as its echoes: longer than a
#: busy node takes to echo (31 ms seen) and than reliable DDS takes to repair a lost sample
#: (Fast DDS's default heartbeat period, 3 s).
ECHO_WINDOW = 3.0


class StopEchoes:
    """When this node last acted on ``boom/stop`` or ``boom/resume`` (any monotonic clock)."""

    def __init__(self, window: float = ECHO_WINDOW) -> None:
        self.window = window
        self._commanded_at: float | None = None

    def commanded(self, now: float) -> None:
        """A ``boom/stop`` or ``boom/resume`` was acted on at ``now``."""
        self._commanded_at = now

    def counts(self, now: float) -> bool:
        """Whether a ``boom/stopped`` true heard at ``now`` may stop this node."""
        return self._commanded_at is None or now - self._commanded_at >= self.window
