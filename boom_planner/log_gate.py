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

"""A bound on routine log lines: what keeps a node's console readable under a command stream.

A streamed jog replaces the executing trajectory 20 times a second, and the sim reports each
replacement with three routine events (accepted, the old one aborted as replaced, started):
logged one line each, the operator's console scrolls 60 lines a second and the one warning that
matters is lost.  :class:`LogGate` admits up to ``burst`` routine lines per sliding ``window``
and counts the rest; :meth:`LogGate.summary` gives one line saying how many were left out, at
most once a window (call it periodically).
Warnings and errors are never gated by their callers; every event stays on its topic.

    gate = LogGate(burst=6, window=1.0)
    if gate.admit(now):
        log.info(line)
    note = gate.summary(now)
    if note:
        log.info(note)
"""

from __future__ import annotations

from collections import deque


class LogGate:
    """Admits at most ``burst`` lines per sliding ``window`` seconds; counts the others."""

    def __init__(self, burst: int, window: float, what: str = "lines") -> None:
        if burst < 1 or window <= 0.0:
            raise ValueError(f"log gate needs burst >= 1 and window > 0, got {burst}, {window}")
        self.burst, self.window, self.what = burst, window, what
        self._admitted: deque[float] = deque()
        self._left_out = 0
        self._since = 0.0          # when the first line left out since the last summary came

    def admit(self, now: float) -> bool:
        """Whether a routine line at ``now`` (s, any monotonic clock) is to be logged."""
        while self._admitted and now - self._admitted[0] >= self.window:
            self._admitted.popleft()
        if len(self._admitted) < self.burst:
            self._admitted.append(now)
            return True
        if not self._left_out:
            self._since = now
        self._left_out += 1
        return False

    def summary(self, now: float) -> str:
        """One line for the lines left out, when a ``window`` has passed since the first of them
        (so at most once a window); empty otherwise, and when none was."""
        if not self._left_out or now - self._since < self.window:
            return ""
        count, self._left_out = self._left_out, 0
        return f"{count} routine {self.what} not logged in {now - self._since:.1f} s " \
               f"(a command stream)"
