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

"""The operator's latest command: one slot, the newest input wins, nothing queues.

A goal that arrives while another waits replaces it; one that arrives while a plan runs makes
that plan's ``cancelled()`` true, so the swarm stops early and the newer goal is planned next.
A jog command supersedes a waiting goal the same way.  Every command that enters the slot gets
exactly one outcome from its owner (planned, superseded, refused), which is what lets the planner
node promise a status for every goal it receives.  Thread-safe; free of ROS.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Generic, TypeVar

Item = TypeVar("Item")


@dataclass
class Entry(Generic[Item]):
    """A command with the number the slot gave it (1, 2, ...)."""

    id: int
    item: Item


class CommandSlot(Generic[Item]):
    """One pending command; see the module docstring."""

    def __init__(self) -> None:
        self._wake = threading.Condition()
        self._pending: Entry[Item] | None = None
        self._count = 0           # ids handed out
        self._latest = 0          # id of the newest input that counts (0 before the first)
        self._closed = False

    @property
    def latest(self) -> int:
        """The id of the newest command put in the slot or input that superseded it."""
        return self._latest

    def current(self, entry_id: int) -> bool:
        """Whether no newer command or input has arrived since ``entry_id``."""
        return self._latest == entry_id

    def refused(self, item: Item) -> Entry[Item]:
        """An entry for a command refused on arrival (it gets an id, but changes nothing)."""
        with self._wake:
            self._count += 1
            return Entry(self._count, item)

    def put(self, item: Item) -> tuple[Entry[Item], Entry[Item] | None]:
        """Put a new command in the slot: (its entry, the waiting one it replaced or None)."""
        with self._wake:
            self._count += 1
            self._latest = self._count
            entry = Entry(self._count, item)
            replaced, self._pending = self._pending, entry
            self._wake.notify_all()
        return entry, replaced

    def supersede(self) -> Entry[Item] | None:
        """A newer input of another kind (a jog, a stop): drop the waiting command and make the
        running one stale.  Returns the dropped entry, if any."""
        with self._wake:
            self._count += 1
            self._latest = self._count
            dropped, self._pending = self._pending, None
        return dropped

    def take(self, timeout: float | None = None) -> Entry[Item] | None:
        """Wait for a command (None on timeout or after :meth:`close`)."""
        with self._wake:
            if self._pending is None and not self._closed:
                self._wake.wait(timeout)
            entry, self._pending = self._pending, None
            return None if self._closed else entry

    def close(self) -> None:
        """Wake every waiter for good (node shutdown)."""
        with self._wake:
            self._closed = True
            self._wake.notify_all()
